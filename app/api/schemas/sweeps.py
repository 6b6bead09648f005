"""Request and response bodies of ``/api/sweeps`` and ``/api/optimize`` (issue 7)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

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
