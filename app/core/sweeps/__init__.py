"""Design-space sweeps and optimisation.

:mod:`.spec` (sweep specification, points, applying a point), :mod:`.registry` (the analyses
each family registers: ``app.core.tracked.sweep_analyses``, ``app.core.rolling.sweep_analyses``),
:mod:`.analyses` (evaluating a point, per-point chunks), :mod:`.executor` (local process pool or Dask),
:mod:`.jobs` (background jobs, limits, expiry), :mod:`.job_store` (their files, shared
by the studio processes), :mod:`.points` (a point as a stored design),
:mod:`.results` (table, CSV, Parquet, summary), :mod:`.optimize` (scipy.optimize over design
parameters).
"""

from app.core.sweeps.analyses import ANALYSES, evaluate_point
from app.core.sweeps.jobs import JobManager, JobNotFound, JobsFull
from app.core.sweeps.spec import SweepPlan, SweepSpec, SweepSpecError, plan

__all__ = [
    "ANALYSES",
    "JobManager",
    "JobNotFound",
    "JobsFull",
    "SweepPlan",
    "SweepSpec",
    "SweepSpecError",
    "evaluate_point",
    "plan",
]
