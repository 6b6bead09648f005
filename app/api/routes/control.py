"""Closed-loop control: one loop's step response of a design's controller (tuning help).

``POST /api/control/step-response``: the loop, the step and the design (stored, by
``design_id``; given in full, ``design``; or the family's default), run by the core's
:func:`~app.core.control.step_response.run_step_response` in the heavy pool; the answer is
the core's :class:`~app.core.control.step_response.StepResponseReport`.
"""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import Field

from app.api.deps import DesignsDep, SettingsDep
from app.api.errors import FieldError, core_field_error
from app.api.heavy import heavy
from app.api.requests import StudioRoute
from app.core.control.step_response import (
    LOOPS,
    StepResponseReport,
    StepResponseSetup,
    run_step_response,
)
from app.core.designs import AnyDesign, Design, DesignNotFound, DesignRepository, Family, new_design
from app.core.rolling.spatial import SimulationFailed
from app.core.rolling.spatial import SimulationTimeout as RollingTimeout
from app.core.tracked.simulate import SimulationTimeout as TrackedTimeout

router = APIRouter(prefix="/control", tags=["control"], route_class=StudioRoute)


class StepResponseRequest(StepResponseSetup):
    """The step (:class:`StepResponseSetup`) and the design whose controller answers it."""

    design_id: str | None = Field(
        None, max_length=100, description="A stored design (its controller and plant)."
    )
    design: AnyDesign | None = Field(
        None, description="A design document in full (as exported), instead of a stored one."
    )
    family: Family = Field(
        "tracked",
        description="Without `design_id` or `design`: the family whose default design (and "
        "default controller) answers.",
    )


def _design(req: StepResponseRequest, designs: DesignRepository) -> Design:
    if req.design_id is not None and req.design is not None:
        raise FieldError(("body", "design"), "design: give a design or a design_id, not both")
    if req.design is not None:
        return req.design
    if req.design_id is None:
        if req.family not in LOOPS:
            raise FieldError(
                ("body", "family"), f"family: no controller to step for the {req.family} family"
            )
        return new_design(req.family)
    try:
        return designs.get(req.design_id)
    except DesignNotFound:
        raise FieldError(
            ("body", "design_id"), f"no design with id {req.design_id!r}", "not_found", 404
        ) from None


@router.post("/step-response", response_model=StepResponseReport)
@heavy
def step_response(
    req: StepResponseRequest, settings: SettingsDep, designs: DesignsDep
) -> StepResponseReport:
    """A set-point step on one loop of the design's controller (its own, or the family's
    default if it has none): tracked ``speed`` (m/s), ``heading`` (rad), ``lateral`` (m);
    SQR ``position_13``, ``position_24`` (m) or ``speed`` (m/s). Returns the set-point and
    the response (SQR: the encoders' estimate beside the plant's), and the rise time
    (10→90 %), overshoot (%), settling time (s) and steady-state error. A loop the family's
    controller has not is a 422 at ``loop``; bounded by ``max_samples`` and the simulation's
    time budget."""
    design = _design(req, designs)
    setup = StepResponseSetup.model_validate(
        req.model_dump(include=set(StepResponseSetup.model_fields))
    )
    try:
        return run_step_response(
            design,
            setup,
            max_samples=settings.max_samples,
            timeout_s=settings.simulation_timeout_s,
        )
    except ValueError as exc:
        raise core_field_error(exc) from None
    except (TrackedTimeout, RollingTimeout) as exc:
        raise FieldError(("body", "t_end"), f"t_end: {exc}", "timeout") from None
    except SimulationFailed as exc:
        raise FieldError(("body", "amplitude"), f"amplitude: {exc}") from None
