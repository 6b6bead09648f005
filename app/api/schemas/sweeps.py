"""Request and response bodies of ``/api/sweeps`` and ``/api/optimize`` (issue 7)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from app.core.designs import NAME_MAX
from app.core.sweeps.optimize import OptimizeSpec
from app.core.sweeps.spec import SweepSpec

SweepRequest = SweepSpec
OptimizeRequest = OptimizeSpec

Status = Literal["queued", "running", "done", "failed", "cancelled"]


class SweepCreated(BaseModel):
    id: str
    status: Status
    total: int = Field(description="Number of points.")


class Progress(BaseModel):
    done: int
    total: int
    fraction: float
    elapsed_s: float
    eta_s: float | None


class SweepStatus(BaseModel):
    id: str
    status: Status
    error: str | None = None
    design_id: str | None = None
    design_revision: int | None = Field(
        None, description="The revision of the stored design swept (None without design_id)."
    )
    progress: Progress
    spec: dict[str, Any]
    columns: list[str]
    rows: list[dict[str, Any]] = Field(
        description="Rows computed so far (inputs and outputs as dotted names)."
    )
    rows_offset: int
    rows_total: int = Field(description="Rows computed so far (all pages).")
    summary: dict[str, Any] | None = None


class SweepInfo(BaseModel):
    id: str
    status: Status
    design_id: str | None
    created: str
    progress: Progress


class SweepList(BaseModel):
    items: list[SweepInfo]


class AnalysisInfo(BaseModel):
    name: str
    families: list[str] = Field(description="Design families the analysis runs for.")
    description: str
    outputs: dict[str, Literal["bool", "float"]] = Field(
        description="Output columns (dotted names) and their kinds."
    )
    vectorized: bool = Field(description="Computed over all points at once (no executor).")


class AnalysisList(BaseModel):
    items: list[AnalysisInfo]


class PointDesignRequest(BaseModel):
    """Body of ``POST /api/sweeps/{id}/points/{index}/design`` (optional)."""

    model_config = ConfigDict(extra="forbid")

    name: str | None = Field(
        None,
        min_length=1,
        max_length=NAME_MAX,
        description="Name of the design made for the point (default "
        "'Sweep <id8> · point <index>'); ignored when the point's design exists already.",
    )
