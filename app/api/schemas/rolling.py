"""Request/response schemas of the rolling quadrupeds' endpoints (SI units, radians).

A request's ``design`` is a full :class:`~app.core.rolling.design.RollingDesign`; omitted,
the ``preset`` named (default ``sqr-default``, ``cqr-default`` for the CQR leg torque) is
used.  Design errors are 422s whose ``loc`` names the field: ``design.shell.R2``,
``design.legs.<i>`` (a leg outside the closed shell), ``design.leg_masses.<i>``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import (
    BaseModel,
    Field,
    ValidationError,
    WrapValidator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from app.core.control.sqr_result import ControlRecord
from app.core.errors import FieldError
from app.core.rolling.cqr import LegTorqueSetup
from app.core.rolling.design import AnalysisSetup, RollingDesign
from app.core.rolling.dynamics import Model
from app.core.rolling.reports import AnalysisReport, GaitReport, LegTorqueReport
from app.core.rolling.runs import GaitRun, RollingRun, kind_defaults
from app.core.rolling.trajectories import SPEED_LEVELS

_HALF_PI = math.pi / 2


def _design_errors(value: Any, handler, _info) -> RollingDesign | None:
    """Validate a design (a leg outside the shell is an error at ``legs.<i>``: the design's
    :class:`~app.core.errors.FieldError` says so), and reject ``R2 ≥ R1`` also when R2 is
    left at its default (the shell model only checks an R2 that is given)."""
    design = handler(value)
    if design is not None and design.shell.R2 >= design.shell.R1:
        raise ValidationError.from_exception_data(
            "RollingDesign",
            [
                InitErrorDetails(
                    type=PydanticCustomError(
                        "value_error",
                        "R2 ({r2} m) must be smaller than R1 ({r1} m)",
                        {"r2": design.shell.R2, "r1": design.shell.R1},
                    ),
                    loc=("shell", "R2"),
                    input=design.shell.R2,
                )
            ],
        )
    return design


DesignIn = Annotated[RollingDesign | None, WrapValidator(_design_errors)]

_DESIGN = Field(
    None,
    description="The robot (shell R1, R2, M_ball; legs with joint angles or `leg_masses`). "
    "Omitted: the `preset`.",
)


# ------------------------------------------------------------------ analyze
class AnalyzeRequest(AnalysisSetup):
    """The design's analysis set-up (γ, T_c, γ_v, ω: the fields, bounds and defaults a design
    stores) for a design or a preset."""

    design: DesignIn = _DESIGN
    preset: str = Field("sqr-default", description="Preset used when `design` is omitted.")
    model: Model = Field(
        "rigorous", description="`rigorous` (planar rolling without slip) or `paper` (eqs 33/35)."
    )


AnalyzeResponse = AnalysisReport  # the core's result model


# ----------------------------------------------------------------- simulate
class RollingSimulateRequest(RollingRun):
    """The design's run set-up (``kind``: constant, square, circle or functions; ``omega``,
    ``lam``, ``drive``, ``functions``, ``t_end``, ``dt``, ``T_c``, ``gamma_v``: the fields,
    bounds and defaults a design stores; an omitted ``t_end`` / ``dt`` is the kind's) for a
    design or a preset.

    Older clients' shapes are still read: ``motors`` (four laws) is a ``functions`` run,
    ``trajectory`` ``{kind, omega (rad/s or low / medium / fast), motor_accel}`` a constant
    run, ``{kind: square}`` the square, ``{kind: circle, lam, omega, t_ramp}`` a circle
    (its ``omega`` is the ``drive``)."""

    design: DesignIn = _DESIGN
    preset: str = Field("sqr-default", description="Preset used when `design` is omitted.")

    @model_validator(mode="before")
    @classmethod
    def _kind_defaults(cls, data: Any) -> Any:  # RollingRun's, after the older shapes
        return kind_defaults(_older_shape(data))


def _older_shape(data: Any) -> Any:
    """A request in the older ``motors`` / ``trajectory`` shape as a run set-up."""
    if not isinstance(data, dict) or ("motors" not in data and "trajectory" not in data):
        return data
    data = dict(data)
    motors, spec = data.pop("motors", None), data.pop("trajectory", None)
    if (motors is None) == (spec is None):
        raise FieldError(("motors",), "give exactly one of 'motors' or 'trajectory'")
    if motors is not None:
        laws = motors
        if isinstance(motors, list):
            laws = [
                str(v) if isinstance(v, int | float) and not isinstance(v, bool) else v
                for v in motors
            ]
        return {**data, "kind": "functions", "functions": laws}
    if not isinstance(spec, dict):
        return {**data, "trajectory": spec}  # refused as an unknown field
    spec = dict(spec)
    kind = spec.pop("kind", None)
    if kind == "circle" and "omega" in spec:
        spec["drive"] = spec.pop("omega")
    elif kind == "constant" and spec.get("omega") in SPEED_LEVELS:
        spec["omega"] = SPEED_LEVELS[spec["omega"]]
    return {**data, "kind": kind, **spec}


class RollingSimulateResponse(BaseModel):
    kind: str
    t: list[float]
    x: list[float]
    y: list[float]
    heading: list[float] = Field(description="Direction of travel (rad, +x towards +y).")
    speed: list[float]
    omega_shell: list[float] = Field(description="Shell rolling rate (rad/s).")
    omega: list[list[float]] = Field(description="Shell angular velocity [ωx, ωy, ωz] (rad/s).")
    quat: list[list[float]] = Field(description="Shell orientation [w, x, y, z].")
    com: list[list[float]] = Field(description="Legs' mass centre relative to the centre (m).")
    motor_names: list[str]
    motor_speeds: list[list[float]] = Field(description="Per motor: the law's values (rad/s).")
    motor_angles: list[list[float]] = Field(description="Per motor: its angle (rad).")
    motor_torques: list[list[float]] = Field(description="Per motor: its torque (N·m).")
    warnings: list[str]
    summary: dict[str, float | list[float | None] | list[list[float | None]] | str | None] = Field(
        description="Run-specific figures (SI), e.g. the steady speed `v_steady` (m/s), the "
        "square's `corners` [[x, y], ...] (m)."
    )
    compute_s: float = Field(description="Wall-clock time of the run (s).")
    control: ControlRecord | None = Field(
        None,
        description="A run with a `controller`: its set-point vs measured series, gains and "
        "path measures, with the open-loop comparison's (null: an open-loop run).",
    )


# ---------------------------------------------------------------- leg torque
class LegTorqueRequest(LegTorqueSetup):
    """The leg torque's inputs (the core's) for a design or a preset."""

    design: DesignIn = _DESIGN
    preset: str = Field("cqr-default", description="Preset used when `design` is omitted.")


LegTorqueResponse = LegTorqueReport  # the core's result model


# ---------------------------------------------------------------------- gait
class GaitRequest(GaitRun):
    """The design's gait set-up (state, stride, step height, phase durations, cycles: the
    fields, bounds and defaults a design stores), what only a gait run sets (body height,
    clearance, dt, body shift), for a design or a preset."""

    design: DesignIn = _DESIGN
    preset: str = Field("sqr-default", description="Preset used when `design` is omitted.")


GaitResponse = GaitReport  # the core's result model
