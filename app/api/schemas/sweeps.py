"""Request and response bodies of ``/api/sweeps``, ``/api/optimize`` and ``/api/optimize/jobs``."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from app.core.designs import NAME_MAX
from app.core.sweeps.optimize import Evaluation, OptimizeResult, OptimizeSpec, OptimizeSummary
from app.core.sweeps.spec import SweepSpec

SweepRequest = SweepSpec
OptimizeRequest = OptimizeSpec
__all__ = ["OptimizeResult"]  # the core's result model, the optimize route's response

Status = Literal["queued", "running", "done", "failed", "cancelled"]
Cell = bool | int | float | str | None
"""A row's value: an input (number, or any JSON value a `values` list gave), an output
(bool or float; null where not computed), the index or the row's error."""


class ColumnSummary(BaseModel):
    """Of one column's done rows: the count, and numeric min/max/mean/std or the fraction
    true of a boolean."""

    count: int
    min: float | None = None
    max: float | None = None
    mean: float | None = None
    std: float | None = None
    true_fraction: float | None = None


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
    spec: SweepSpec
    columns: list[str]
    rows: list[dict[str, Cell]] = Field(
        description="Rows computed so far (inputs and outputs as dotted names)."
    )
    rows_offset: int
    rows_total: int = Field(description="Rows computed so far (all pages).")
    summary: dict[str, ColumnSummary] | None = Field(
        None, description="Per column (with summary=true); `errors`: rows with an error."
    )


class SweepCancelled(BaseModel):
    id: str
    status: Status
    progress: Progress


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


# ---------------------------------------------------------------- optimisations as jobs
OptimizeStatus = Literal["running", "done", "failed", "cancelled"]


class OptimizeProgress(BaseModel):
    """How far an optimisation is: it ends at ``max_evaluations`` or at its time budget,
    whichever comes first (or earlier, when the search converges)."""

    evaluations: int = Field(description="Evaluations made so far.")
    max_evaluations: int
    elapsed_s: float
    budget_s: float = Field(description="The time budget (no evaluation starts after it).")
    fraction: float = Field(description="The larger of evaluations/max and elapsed/budget.")


class OptimizeJobCreated(BaseModel):
    id: str
    status: OptimizeStatus


class OptimizeJobStatus(BaseModel):
    """An optimisation job: its spec, progress, the evaluations so far and, once it has
    finished, its result (also after a cancel: the best feasible point found until then)."""

    id: str
    status: OptimizeStatus
    error: str | None = None
    design_id: str | None = Field(None, description="The stored design optimised.")
    design_name: str | None = None
    created: str
    spec: OptimizeSpec
    progress: OptimizeProgress
    evaluations: list[Evaluation] = Field(description="In the order they were made.")
    best: int | None = Field(
        None, description="Index in `evaluations` of the best feasible one so far (none yet)."
    )
    best_so_far: list[int | None] = Field(
        default_factory=list,
        description="After each evaluation, the index of the best feasible one until then.",
    )
    result: OptimizeSummary | None = Field(
        None, description="Once finished: the result, its evaluations being `evaluations`."
    )
    optimum_design_id: str | None = Field(
        None, description="The design made of the optimum (POST .../design), once made."
    )
