"""Closed-loop control of the tracked robot: speed control and heading hold along the pipe axis.

:class:`TrackedController` is the set-up a design stores (``simulation.controller``). Three
discrete loops (:mod:`.pid`), sampled every period and held in between:

* **speed** (``speed_control``): common torque ``M_c`` on both sprockets from the error of
  the speed signal (``V_C`` or ``v_s``) to the set-point ``speed``, plus the feed-forward
  torque that holds that speed on the nominal plant (inverse dynamics, eq. 4.20 at α̈ = 0);
* **heading** (``heading_hold``): differential torque ``M_d`` (``M_n1 = M_c − M_d``,
  ``M_n2 = M_c + M_d``; ``M_d > 0`` turns towards +x) from the error of β to its set-point;
* **lateral** (``lateral_hold``, outer loop of the heading): the lateral offset of C from
  the pipe axis commands a lateral velocity ``u``, which the heading set-point turns into
  ``β_ref = heading + asin(u / V)`` (eq. 3.2: ``ẋ_C = V sin β``), clipped to
  ``±max_heading``.

The torques saturate at ``torque_limit`` per sprocket: the heading loop gets the range
first, the speed loop what is left (``|M_c| ≤ limit − |M_d|``), each with its own
anti-windup. Without ``speed_control`` the common and differential parts of the set-up's
open-loop torques are kept and the heading loop adds to the differential part.

Default gains (a loop left ``null``) come from the plant, linearised at straight motion
(β = β̇ = 0) with the design's parameters (:func:`plant_gains`; derivation and pole
placement in ``docs/control.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from app.core.control.pid import MIN_PERIOD, PIDConfig, Sensor
from app.core.fields import si_field
from app.core.tracked.dynamics import TrackedModel

__all__ = [
    "DEFAULT_TORQUE_LIMIT",
    "LoopGains",
    "PlantGains",
    "SetPoint",
    "SpeedSignal",
    "TrackedController",
    "TrackedDisturbance",
    "derive_gains",
    "plant_gains",
]

DEFAULT_TORQUE_LIMIT = 0.5
"""N·m per sprocket. The paper gives no figure for the Microtrac track motor; 0.5 N·m is
3.6 times the section-8 run's steady torque (½ P_u r (1 − s) = 0.138 N·m), an editable
assumption like the servos' rated fraction."""

SpeedSignal = Literal["V_C", "v_s"]
"""Signals the speed loop can close on (:data:`.signals.TRACKED_SIGNALS`)."""

SetPoint = Annotated[
    float | Annotated[str, Field(min_length=1, max_length=4000)],
    Field(description="A constant or a motion function of `time` (the motion language)."),
]


class TrackedController(BaseModel):
    """Speed control and heading hold of the tracked robot (module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    heading_hold: bool = Field(
        False,
        description="Hold the heading along the pipe axis by a differential sprocket torque "
        "from β (and, with lateral_hold, the lateral offset).",
    )
    speed_control: bool = Field(
        False,
        description="Control the speed by the common sprocket torque (else the set-up's "
        "open-loop torques drive the robot).",
    )
    speed: SetPoint = Field(
        0.1, description="Speed set-point (m/s): a number or a motion function of `time`."
    )
    speed_signal: SpeedSignal = Field(
        "V_C",
        description="Speed the loop measures: `V_C` along the heading or `v_s` along the axis.",
    )
    lateral_hold: bool = Field(
        True,
        description="With heading_hold: steer C back to the lateral set-point (outer loop); "
        "off: hold the heading set-point only.",
    )
    lateral: SetPoint = Field(
        0.0, description="Lateral offset set-point (m) of C from the pipe axis."
    )
    heading: SetPoint = Field(
        0.0, description="Heading set-point β (rad) the lateral loop adds to."
    )
    max_heading: float = si_field(
        0.2, "Largest heading the lateral loop commands (rad).", "rad", gt=0, le=1.2
    )
    torque_limit: float = si_field(
        DEFAULT_TORQUE_LIMIT,
        "Track motor torque limit per sprocket; the controller's torques saturate here "
        "(an assumption: no published figure for the track motor).",
        "N·m",
        gt=0,
        le=1e3,
    )
    period: float = si_field(
        1e-3,
        "Sample period of the loops whose gains are derived (a loop given explicitly samples "
        "at its own period).",
        "s",
        ge=MIN_PERIOD,
        le=0.1,
    )
    speed_bandwidth: float = si_field(
        5.0, "Closed-loop pole of the derived speed loop (double pole).", "rad/s", gt=0, le=1e3
    )
    heading_bandwidth: float = si_field(
        10.0, "Closed-loop pole of the derived heading loop (triple pole).", "rad/s", gt=0, le=1e3
    )
    lateral_bandwidth: float = si_field(
        2.0,
        "Closed-loop pole of the derived lateral loop (keep it a few times below the heading's).",
        "rad/s",
        gt=0,
        le=1e3,
    )
    compare_open_loop: bool = Field(
        False,
        description="Also run the same command without feedback on the same plant and "
        "disturbance (the open loop of the comparison).",
    )
    speed_pid: PIDConfig | None = Field(
        None, description="Speed loop (output N·m per m/s); null: derived from the plant."
    )
    heading_pid: PIDConfig | None = Field(
        None, description="Heading loop (output N·m per rad); null: derived from the plant."
    )
    lateral_pid: PIDConfig | None = Field(
        None,
        description="Lateral loop (output lateral velocity, m/s per m); null: derived.",
    )
    speed_sensor: Sensor | None = Field(
        None,
        description="Noise and resolution of the speed signal for a derived speed loop (a "
        "loop given explicitly has its own sensor); null: exact.",
    )
    heading_sensor: Sensor | None = Field(
        None,
        description="Noise and resolution of β for a derived heading loop; null: exact.",
    )
    lateral_sensor: Sensor | None = Field(
        None,
        description="Noise and resolution of the lateral offset for a derived lateral loop; "
        "null: exact.",
    )

    @field_validator("speed_pid", "heading_pid", "lateral_pid")
    @classmethod
    def _some_gain(cls, value: PIDConfig | None):
        # a loop given explicitly replaces the derived one whole: without a gain it does nothing
        if value is not None and value.kp == value.ki == value.kd == 0:
            raise ValueError(
                "all gains are 0: give kp, ki or kd, or leave the loop null for the gains "
                "derived from the plant"
            )
        return value

    @field_validator("speed", "lateral", "heading")
    @classmethod
    def _motion_function(cls, value):
        if isinstance(value, str):
            from app.core.motion import compile_expression

            compile_expression(value)  # MotionSyntaxError is a ValueError: a 422 at the field
        elif not math.isfinite(value):
            raise ValueError("must be a finite number")
        return value

    @property
    def active(self) -> bool:
        """Whether any loop is closed."""
        return self.heading_hold or self.speed_control


class TrackedDisturbance(BaseModel):
    """What the plant does differently from the design the controller was tuned for."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    s1: float | None = si_field(
        None, "Slip of track 1 of the plant (null: the design's).", "1", ge=0, lt=1
    )
    s2: float | None = si_field(
        None, "Slip of track 2 of the plant (null: the design's).", "1", ge=0, lt=1
    )
    pull_step: float = si_field(
        0.0, "Step in the pull force P_u (added from pull_step_time on).", "N", ge=-1e4, le=1e4
    )
    pull_step_time: float = si_field(0.0, "Time of the pull-force step.", "s", ge=0, le=3600)

    @property
    def active(self) -> bool:
        return self.s1 is not None or self.s2 is not None or self.pull_step != 0


@dataclass(frozen=True)
class PlantGains:
    """The linearised plant at straight motion (β = β̇ = 0): ``V̇ = b_V M_c`` and
    ``β̈ = b_beta M_d`` (plus the resistances, which the loops' integrals take)."""

    b_V: float  # m/s² per N·m of common torque
    b_beta: float  # rad/s² per N·m of differential torque


def plant_gains(model: TrackedModel) -> PlantGains:
    """Input gains of the linearised plant from the mass matrix of eq. 4.20 at β = 0:
    ``ë = M⁻¹ M_n``, ``V = a·α̇``, ``β̇ = b·α̇`` (eq. 3.2), so ``b_V = a·M⁻¹(1, 1)`` and
    ``b_beta = b·M⁻¹(−1, 1)``."""
    p = model.params
    M = np.asarray(model.mass_matrix(0.0), dtype=float)
    a = 0.5 * p.r * np.array([1 - p.s1, 1 - p.s2])
    b = p.r * np.array([-(1 - p.s1), 1 - p.s2]) / p.H
    b_V = float(a @ np.linalg.solve(M, [1.0, 1.0]))
    b_beta = float(b @ np.linalg.solve(M, [-1.0, 1.0]))
    return PlantGains(b_V=b_V, b_beta=b_beta)


@dataclass(frozen=True)
class LoopGains:
    """The three loops as run: given or derived (:func:`derive_gains`)."""

    speed: PIDConfig
    heading: PIDConfig
    lateral: PIDConfig


def derive_gains(model: TrackedModel, ctl: TrackedController) -> LoopGains:
    """The loops of ``ctl``, each the given one or derived by pole placement
    (``docs/control.md``):

    * speed, PI on ``V̇ = b_V M_c``: ``(s + ω_V)²`` → ``kp = 2ω_V/b_V``, ``ki = ω_V²/b_V``;
    * heading, PID on ``β̈ = b_β M_d``: ``(s + ω_β)³`` → ``kd = 3ω_β/b_β``,
      ``kp = 3ω_β²/b_β``, ``ki = ω_β³/b_β``;
    * lateral, P on ``ẋ_C = u`` (the heading loop inverts ``u = V sin β``): ``kp = ω_x``.

    Torque loops saturate at ``±torque_limit``; the lateral one is left unbounded (its
    output is bounded through ``max_heading``).
    """
    g = plant_gains(model)
    lim = ctl.torque_limit
    common = {"period": ctl.period, "u_min": -lim, "u_max": lim}
    w_v, w_b, w_x = ctl.speed_bandwidth, ctl.heading_bandwidth, ctl.lateral_bandwidth

    def sensed(name: str) -> dict:
        sensor = getattr(ctl, f"{name}_sensor")
        return {} if sensor is None else {"sensor": sensor}

    speed = ctl.speed_pid or PIDConfig(
        kp=2 * w_v / g.b_V, ki=w_v**2 / g.b_V, **common, **sensed("speed")
    )
    heading = ctl.heading_pid or PIDConfig(
        kp=3 * w_b**2 / g.b_beta,
        ki=w_b**3 / g.b_beta,
        kd=3 * w_b / g.b_beta,
        **common,
        **sensed("heading"),
    )
    lateral = ctl.lateral_pid or PIDConfig(kp=w_x, period=ctl.period, **sensed("lateral"))
    return LoopGains(speed=speed, heading=heading, lateral=lateral)
