"""A point of a sweep as a design of its own ("open this point in the studio").

The design of point ``i`` is the job's plan applied to that point: ``SweepPlan.design(i)`` of
the base design document the job stored when it started (the stored design as it was swept,
or the family's default, with ``fixed`` applied) and the point's values.  The values are the
row's inputs when the point was computed; otherwise they are generated again from the spec
(grid sampling, or random / lhs with a seed).

An analysis that chooses part of the configuration itself gives the point that part too, so
that the design opens as the row describes it: a sweep running ``autofit`` opens a tracked
point with the joints auto-fit found in the point's pipe (the ``autofit.*`` columns are of
that pose; a point where auto-fit finds none keeps the swept joints).

:func:`open_point` stores that design once per point (a new design, ``forked_from`` the
swept design when there is one) and remembers the design's id in the job, so that opening
the point again gives the same design while it exists.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable

from pydantic import ValidationError

from app.core.designs import Design, DesignNotFound, DesignRepository
from app.core.errors import error_message
from app.core.sweeps.jobs import JobManager, SweepJob
from app.core.sweeps.results import Table
from app.core.sweeps.spec import SweepPlan, sample_inputs


class PointError(ValueError):
    """A point that cannot be opened; ``loc`` names the request field (``("index",)``,
    ``("sweep_id",)``)."""

    def __init__(self, loc: tuple[str, ...], msg: str):
        super().__init__(msg)
        self.loc = loc
        self.msg = msg


def point_name(job: SweepJob, index: int) -> str:
    """The default name of the design made for point ``index``."""
    return f"Sweep {job.id[:8]} · point {index}"


def job_plan(job: SweepJob, table: Table | None, index: int) -> SweepPlan:
    """The job's plan (its stored base document, paths and inputs), able to give point
    ``index``; PointError for an index out of range, an old job without a base document or
    a point whose values are neither in the table nor reproducible."""
    if not 0 <= index < job.total:
        raise PointError(
            ("index",),
            f"index: the sweep has {job.total} points (0 to {job.total - 1}); no point {index}",
        )
    if job.base_doc is None:
        raise PointError(
            ("sweep_id",),
            "this sweep was stored before sweeps kept the design they swept: its points "
            "cannot be opened as designs (run the sweep again)",
        )
    try:
        base = Design.model_validate(job.base_doc)
    except ValidationError as exc:  # stored under older rules than today's
        raise PointError(
            ("sweep_id",),
            f"the design this sweep ran on is no longer valid ({error_message(exc)}): "
            "run the sweep again on the current design",
        ) from None
    if table is not None and index < table.n and table.done[index]:
        inputs = table.inputs
    elif job.spec.sampling == "grid" or job.spec.seed is not None:
        inputs = sample_inputs(job.spec)
    else:
        raise PointError(
            ("index",),
            f"index: point {index} was not computed (the sweep is {job.status}) and its "
            f"values cannot be drawn again ({job.spec.sampling} sampling without a seed)",
        )
    return SweepPlan(job.spec, base, inputs)


def with_autofit_joints(design: Design) -> Design:
    """The tracked ``design`` at the joints :func:`~app.core.tracked.autofit.autofit` finds
    in its pipe (the sweep's ``autofit`` analysis calls it alike); unchanged if none fits."""
    from app.core.tracked.autofit import autofit

    t = design.tracked
    found = autofit(t.mechanism, t.pipe)
    if found.joints is None or found.fit is None or not found.fit.fits:
        return design
    tracked = type(t).model_validate(t.model_dump() | {"joints": found.joints.model_dump()})
    return design.model_copy(update={"tracked": tracked})


CONFIGURING_ANALYSES: dict[str, Callable[[Design], Design]] = {"autofit": with_autofit_joints}
"""Analyses that choose part of a point's configuration: name → the design as they set it."""


def point_design(job: SweepJob, table: Table | None, index: int) -> Design:
    """The design of point ``index`` (not stored: it still has the base design's id), with
    what the sweep's configuring analyses choose (:data:`CONFIGURING_ANALYSES`)."""
    p = job_plan(job, table, index)
    try:
        design = p.design(index)
        for name in job.spec.analyses:
            if name in CONFIGURING_ANALYSES:
                design = CONFIGURING_ANALYSES[name](design)
        return design
    except ValueError as exc:  # an invalid point (its row has the same error)
        raise PointError(("index",), f"index: point {index} is not a valid design: {exc}") from None


def open_point(
    manager: JobManager,
    job: SweepJob,
    index: int,
    designs: DesignRepository,
    *,
    name: str | None = None,
) -> tuple[Design, bool]:
    """The stored design of point ``index`` and whether it was made now: the design made by
    an earlier call while it exists (``name`` is then ignored), else a new one (named
    ``name`` or :func:`point_name`, ``forked_from`` the job's design) remembered in the job.
    PointError as :func:`point_design`; the repository's errors (StoreFull) pass through."""
    with job.points_lock:
        known = job.point_designs.get(index)
        if known is not None:
            try:
                return designs.get(known), False
            except DesignNotFound:
                pass  # deleted since: made again below
        design = point_design(job, manager.table(job), index)
        fresh = design.model_copy(
            update={
                "id": uuid.uuid4().hex,
                "name": name or point_name(job, index),
                "forked_from": job.design_id,
            }
        )
        stored = designs.create(fresh)
        manager.remember_point(job, index, stored.id)
        return stored, True
