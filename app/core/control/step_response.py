"""One loop's step response of a design's controller, for either family: the set-up (loop,
step size, duration), the typed report (series with units, the metrics) and the one call the
API uses (:func:`run_step_response`).

The loops are the controllers' own: the tracked robot's ``speed``, ``heading`` and
``lateral`` (:func:`.tuning.tracked_step_response`), the SQR's ``position_13``,
``position_24`` and ``speed`` (:func:`.sqr_tuning.sqr_step_response`). The controller is
the design's (``simulation.controller``, ``setup.run.controller``) or, if it has none, the
family's default one.
"""

from __future__ import annotations

import math
import time
from typing import Literal, get_args

from pydantic import BaseModel, ConfigDict, Field, field_validator

from app.core.designs import Design, Family
from app.core.errors import FieldError
from app.core.fields import si_field

from .sqr_tuning import SQR_LOOP_UNITS, SqrLoopName
from .tuning import Loop, StepMetrics

__all__ = [
    "LOOPS",
    "LOOP_UNITS",
    "StepLoop",
    "StepResponseReport",
    "StepResponseSetup",
    "run_step_response",
]

#: The loops a step can be put on, per family (the controllers' words).
LOOPS: dict[str, tuple[str, ...]] = {"tracked": get_args(Loop), "sqr": get_args(SqrLoopName)}
#: The unit of each family's loops' set-point (SI).
LOOP_UNITS: dict[str, dict[str, str]] = {
    "tracked": {"speed": "m/s", "heading": "rad", "lateral": "m"},
    "sqr": dict(SQR_LOOP_UNITS),
}
StepLoop = Literal["speed", "heading", "lateral", "position_13", "position_24"]
"""Every family's loops (a family takes its own: :data:`LOOPS`)."""
#: Default duration of a step response per family (s): the SQR's integral settles slower.
T_END = {"tracked": 3.0, "sqr": 5.0}


class StepResponseSetup(BaseModel):
    """Which loop gets a set-point step, how large, and how long it is watched."""

    model_config = ConfigDict(extra="forbid")

    loop: StepLoop = Field(
        description="The loop stepped: tracked `speed` (m/s), `heading` (rad), `lateral` "
        "(m); SQR `position_13`, `position_24` (m: a motor pair's position) or `speed` "
        "(m/s)."
    )
    amplitude: float = Field(
        ge=-10,
        le=10,
        allow_inf_nan=False,
        description="Size of the set-point step, in the loop's unit (m/s, rad or m); not 0.",
    )
    t_end: float | None = si_field(
        None,
        "How long the response is run (s). Null: 3 s (tracked), 5 s (SQR).",
        "s",
        gt=0,
        le=60,
    )
    dt: float = si_field(0.01, "Output sample interval (s).", "s", ge=1e-3, le=0.1)
    band: float = Field(
        0.02, gt=0, lt=1, allow_inf_nan=False, description="Settling band (fraction of the step)."
    )

    @field_validator("amplitude")
    @classmethod
    def _not_zero(cls, v: float) -> float:
        if v == 0:
            raise ValueError("a step needs a size other than 0")
        return v


class StepResponseReport(BaseModel):
    """A loop's answer to a set-point step (SI units; ``unit`` is the loop's)."""

    family: Family
    loop: str
    unit: str = Field(description="Unit of the set-point, the response and the step.")
    amplitude: float = Field(description="The step (the loop's unit).")
    t: list[float] = Field(description="Output instants (s).")
    setpoint: list[float] = Field(description="The loop's set-point (the loop's unit).")
    measured: list[float] = Field(
        description="The plant's response (the loop's unit): the tracked robot's measured "
        "signal, the SQR's shell position along the pair's direction or its speed (the mean "
        "over each sample period)."
    )
    t_estimate: list[float] | None = Field(
        None, description="SQR: the controller's sample instants (s)."
    )
    estimate: list[float] | None = Field(
        None, description="SQR: what the controller estimated from the encoders (the unit)."
    )
    metrics: StepMetrics
    compute_s: float = Field(description="Wall-clock time of the run (s).")


def _controller_period(design: Design) -> float:
    if design.family == "tracked":
        from .tracked import TrackedController

        ctl = design.tracked.simulation.controller or TrackedController()
        return ctl.period
    from .sqr_setup import SqrController

    return (design.rolling.setup.run.controller or SqrController()).period


def _check(design: Design, setup: StepResponseSetup, t_end: float, max_samples: int | None):
    family = design.family
    if family not in LOOPS:
        raise FieldError(
            ("design", "family"), f"family: no controller to step for the {family} family"
        )
    if setup.loop not in LOOPS[family]:
        raise FieldError(
            ("loop",), f"loop: the {family} controller's loops are {', '.join(LOOPS[family])}"
        )
    if max_samples is None:
        return
    if int(round(t_end / setup.dt)) + 1 > max_samples:
        raise FieldError(("dt",), f"dt: t_end/dt gives more than {max_samples} samples")
    if int(math.ceil(t_end / _controller_period(design))) > max_samples:
        raise FieldError(
            ("t_end",),
            f"t_end: t_end over the controller's period gives more than {max_samples} samples",
        )


def run_step_response(
    design: Design,
    setup: StepResponseSetup,
    *,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> StepResponseReport:
    """The step response of ``setup.loop`` under the design's controller (FieldError at
    ``loop`` for a loop the family's controller has not; ``t_end``/``dt`` past
    ``max_samples``)."""
    t_end = setup.t_end if setup.t_end is not None else T_END.get(design.family, 3.0)
    _check(design, setup, t_end, max_samples)
    t0 = time.perf_counter()
    common = dict(t_end=t_end, dt=setup.dt, band=setup.band, timeout_s=timeout_s)
    extra: dict = {}
    if design.family == "tracked":
        from app.core.tracked.dynamics import TrackedModel

        from .tracked import TrackedController
        from .tuning import tracked_step_response

        d = design.tracked
        model = TrackedModel(d.params, variant=d.variant, slope_form=d.slope_form)
        ctl = d.simulation.controller or TrackedController()
        r = tracked_step_response(model, ctl, setup.loop, setup.amplitude, **common)
    else:
        from .sqr_setup import SqrController
        from .sqr_tuning import sqr_step_response

        rolling = design.rolling if design.rolling.state == "closed" else design.rolling.closed()
        run = rolling.setup.run
        ctrl = run.controller or SqrController()
        r = sqr_step_response(
            rolling, ctrl, setup.loop, setup.amplitude, T_c=run.T_c, gamma_v=run.gamma_v, **common
        )
        extra = {"t_estimate": r.t_est.tolist(), "estimate": r.estimate.tolist()}
    return StepResponseReport(
        family=design.family,
        loop=setup.loop,
        unit=LOOP_UNITS[design.family][setup.loop],
        amplitude=setup.amplitude,
        t=r.t.tolist(),
        setpoint=r.setpoint.tolist(),
        measured=r.measured.tolist(),
        metrics=r.metrics,
        compute_s=time.perf_counter() - t0,
        **extra,
    )
