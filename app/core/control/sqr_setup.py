"""Set-up model of the SQR's path-following controller (stored with the design's run set-up).

What the controller follows (``path``) and how (sample period, motor limit, encoder model,
gains). ``None`` gains are derived from the design when the run starts
(:func:`app.core.control.sqr.auto_gains`). The runtime is :mod:`app.core.control.sqr`;
the physics and the derivation of the defaults are in ``docs/control_sqr.md``.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from app.core.control.pid import PIDConfig, Sensor
from app.core.fields import si_field
from app.core.motion import MotionSyntaxError, compile_expression

__all__ = [
    "ENCODER_COUNTS",
    "PathKind",
    "SQUARE_HEADING",
    "SQUARE_RATE",
    "SqrController",
]

PathKind = Literal["schedule", "circle"]
"""``schedule``: heading and rolling rate as motion functions of time (default: the paper's
square); ``circle``: a circle of a given radius at a constant rolling rate."""

#: The paper's square as a heading schedule: +x, +y, −x, −y for 19 s each (its motor
#: functions switch at 19, 38, 57 and 76 s; each side turns 90° to the left).
SQUARE_HEADING = "IF(time-19: 0, 0, IF(time-38: PI/2, PI/2, IF(time-57: PI, PI, 3*PI/2)))"
#: The paper's square's rolling rate: both motor pairs at ±1 rad/s roll the shell at √2 rad/s
#: (speed √2·R1) until the motors stop at 76 s.
SQUARE_RATE = "IF(time-76: SQRT(2), 0, 0)"
#: Counts per revolution of the default encoder (a 360-line quadrature encoder on the motor
#: output): the angle is read in steps of 2π/1440 rad.
ENCODER_COUNTS = 1440

MotionText = Annotated[str, Field(min_length=1, max_length=4000)]


#: Physical floors: below them the path or the LQR's input weight (1/limit²) is degenerate
#: (a radius or a limit of 5e-324 overflowed to a server error).
MIN_RADIUS = 0.01  # m
MIN_MOTOR_LIMIT = 0.01  # rad/s


class SqrController(BaseModel):
    """Closed-loop path following of the SQR's four-motor rig on its encoders' signals."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    path: PathKind = Field(
        "schedule",
        description="Target path: `schedule` (heading and rolling rate as motion functions of "
        "`time`; default the paper's square) or `circle` (radius `radius` at `circle_rate`).",
    )
    heading: MotionText = Field(
        SQUARE_HEADING,
        description="Schedule path: target heading (rad, from +x towards +y) as a motion "
        "function of `time`. Default the paper's square: 0, π/2, π, 3π/2, switching at "
        "19, 38 and 57 s.",
        json_schema_extra={"unit": "rad"},
    )
    rate: MotionText = Field(
        SQUARE_RATE,
        description="Schedule path: target rolling rate of the shell (rad/s; speed = R1·rate) "
        "as a motion function of `time`. Default √2 rad/s until 76 s, then 0 (the paper's "
        "motor pairs at ±1 rad/s).",
        json_schema_extra={"unit": "rad/s"},
    )
    radius: float = si_field(
        1.0,
        "Circle path: radius, turning left (counter-clockwise) from the origin towards +x. "
        "Default 1 m; at least 1 cm.",
        "m",
        ge=MIN_RADIUS,
        le=1000,
    )
    circle_rate: float = si_field(
        2.0,
        "Circle path: rolling rate of the shell (speed = R1·rate). Default 2 rad/s (the "
        "paper's circles' drive speed).",
        "rad/s",
        gt=0,
        le=100,
    )
    period: float = si_field(
        0.02,
        "Sample period: the encoders are read and the motor speeds set every period, held in "
        "between. Default 0.02 s (50 Hz, a small microcontroller board's loop); at least "
        "1 ms.",
        "s",
        ge=1e-3,
        le=1.0,
    )
    motor_limit: float = si_field(
        4.0,
        "Speed limit of each leg motor (relative to the shell): the controller saturates its "
        "commands at ±motor_limit. Default 4 rad/s (38 rpm; the paper's square needs 1); at "
        "least 0.01 rad/s.",
        "rad/s",
        ge=MIN_MOTOR_LIMIT,
        le=100,
    )
    position: PIDConfig | None = Field(
        None,
        description="Gains of the two position loops (one per motor pair: speed in rad/s per "
        "m of position error). Their period and output limits are the controller's `period` "
        "and ±`motor_limit`. Null: derived from the design (docs/control_sqr.md).",
    )
    swing_gain: float | None = si_field(
        None,
        "Swing gain: the motor speed is lowered by swing_gain × the estimated leg tilt "
        "beyond its steady value (rad/s per rad). Null: derived from the design (LQR).",
        "rad/s/rad",
        ge=-1e4,
        le=1e4,
    )
    rate_gain: float | None = si_field(
        None,
        "Rate gain: the motor speed is lowered by rate_gain × the excess of the estimated "
        "rolling rate over the feed-forward one (rad/s per rad/s). Null: derived from the "
        "design (LQR).",
        "1",
        ge=-1e4,
        le=1e4,
    )
    preview: float = si_field(
        1.0,
        "How far ahead the controller reads the path's set-points (LQ preview: it starts a "
        "corner's manoeuvre before the corner; the schedule is known in advance). Default "
        "1 s (the swing's time scale; longer changes nothing); 0: it reacts to the present "
        "set-point only.",
        "s",
        ge=0,
        le=10,
    )
    encoder: Sensor = Field(
        Sensor(quantum=2 * math.pi / ENCODER_COUNTS),
        description="What each of the four motor encoders reads of its motor angle (rad): "
        "noise and resolution. Default 1440 counts per revolution, no noise.",
    )

    @field_validator("heading", "rate")
    @classmethod
    def _motion_text(cls, v: str) -> str:
        try:
            compile_expression(v)
        except MotionSyntaxError as exc:
            raise ValueError(str(exc)) from None
        return v
