"""Discrete PID block: a set-up model, a small state and pure step functions.

The block follows the model + state + free functions split (as MuJoCo's ``mjModel`` /
``mjData``): :class:`PIDConfig` is the frozen, validated set-up a design stores (gains,
output limits, sample period, anti-windup scheme, derivative filter, sensor model),
:class:`PIDState` is what changes from sample to sample, and :func:`pid_step` maps
``(config, state, set-point, measurement)`` to the output and the next state without
touching either argument. The caller owns the clock: it calls :func:`pid_step` once
every ``config.period`` and holds the output until the next sample (zero-order hold).

Discretisation (derived in ``docs/control.md``):

* proportional on the error ``e = r - y``;
* integral by forward Euler, ``I[k+1] = I[k] + T·ki·e[k]`` (the output at sample ``k``
  uses ``I[k]``, so a first-order plant under PI has a closed-form discrete response);
* derivative on the measurement (no kick on a set-point step), with an optional first-order
  filter of time constant ``derivative_filter`` discretised by backward Euler;
* output saturation at ``[u_min, u_max]`` and one of two anti-windup schemes:
  ``clamping`` (conditional integration: the integral is frozen while the output is
  saturated and the error drives it further into saturation) or ``back_calculation``
  (the integral is fed back ``kt·(u_sat - u)``, with ``kt`` from
  :func:`back_calculation_gain`); ``none`` integrates regardless (to show windup).

The measured value can carry sensor noise (Gaussian, seeded) and quantisation (an
encoder's count): :func:`measure` applies the :class:`Sensor` model with an explicit RNG
from :func:`sensor_rng`, so a run is reproducible from the stored seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.core.fields import si_field

__all__ = [
    "AntiWindup",
    "MAX_GAIN",
    "MAX_OUTPUT",
    "PIDConfig",
    "PIDOutput",
    "PIDState",
    "Sensor",
    "back_calculation_gain",
    "measure",
    "pid_initial",
    "pid_step",
    "sensor_rng",
]

AntiWindup = Literal["clamping", "back_calculation", "none"]
"""How the integral is kept from winding up while the output is saturated."""

MAX_GAIN = 1e6
MAX_OUTPUT = 1e8  # output units (N·m for a torque loop)
MIN_PERIOD = 1e-5  # s (100 kHz)
MAX_PERIOD = 1.0  # s


class Sensor(BaseModel):
    """What the controller sees of a signal: the true value plus Gaussian noise, rounded to
    the sensor's resolution (an encoder's count, in the signal's unit)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    noise_std: float = si_field(
        0.0, "Standard deviation of the additive Gaussian sensor noise.", "signal", ge=0, le=1e6
    )
    quantum: float = si_field(
        0.0,
        "Sensor resolution: the measured value is rounded to a multiple of this step "
        "(0 = continuous).",
        "signal",
        ge=0,
        le=1e6,
    )
    seed: int = Field(
        default=0, ge=0, le=2**32 - 1, description="Seed of the sensor-noise generator."
    )


class PIDConfig(BaseModel):
    """Gains, limits and sample period of one discrete PID loop."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kp: float = si_field(0.0, "Proportional gain.", "output/signal", ge=0, le=MAX_GAIN)
    ki: float = si_field(0.0, "Integral gain.", "output/(signal·s)", ge=0, le=MAX_GAIN)
    kd: float = si_field(
        0.0, "Derivative gain (on the measurement).", "output·s/signal", ge=0, le=MAX_GAIN
    )
    period: float = si_field(
        1e-3,
        "Sample period: the loop samples its signal and updates its output every period "
        "and holds the output in between.",
        "s",
        ge=MIN_PERIOD,
        le=MAX_PERIOD,
    )
    u_min: float | None = si_field(
        None, "Lower output limit (null = unbounded).", "output", ge=-MAX_OUTPUT, le=MAX_OUTPUT
    )
    u_max: float | None = si_field(
        None, "Upper output limit (null = unbounded).", "output", ge=-MAX_OUTPUT, le=MAX_OUTPUT
    )
    anti_windup: AntiWindup = Field(
        default="clamping",
        description="Anti-windup scheme: clamping (conditional integration), "
        "back_calculation (integral tracks the saturated output) or none.",
    )
    tracking_gain: float | None = si_field(
        None,
        "Back-calculation gain kt (null = 1/sqrt(Ti·Td), or 1/Ti without derivative).",
        "1/s",
        gt=0,
        le=MAX_GAIN,
    )
    derivative_filter: float = si_field(
        0.0,
        "Time constant of the first-order filter on the derivative term (0 = unfiltered).",
        "s",
        ge=0,
        le=10.0,
    )
    sensor: Sensor = Field(default_factory=Sensor, description="Sensor noise and resolution.")

    @model_validator(mode="after")
    def _limits_ordered(self) -> PIDConfig:
        if self.u_min is not None and self.u_max is not None and self.u_min > self.u_max:
            raise ValueError(f"u_min ({self.u_min}) must not exceed u_max ({self.u_max})")
        return self


@dataclass(frozen=True, slots=True)
class PIDState:
    """What a PID loop remembers between samples."""

    integral: float = 0.0  # integral term, in output units
    derivative: float = 0.0  # (filtered) derivative term, in output units
    previous: float | None = None  # last measurement (None before the first sample)


class PIDOutput(NamedTuple):
    """One sample's output: the saturated value sent to the actuator, the value before
    saturation, and whether the limits cut it."""

    u: float
    u_unsat: float
    saturated: bool


def pid_initial(integral: float = 0.0) -> PIDState:
    """The state before the first sample (``integral`` pre-loads the integrator, e.g. for a
    bumpless start at a known operating torque)."""
    return PIDState(integral=float(integral))


def back_calculation_gain(cfg: PIDConfig) -> float:
    """Tracking gain kt of the back-calculation scheme: the configured one, else Åström's
    rule ``1/Tt`` with ``Tt = sqrt(Ti·Td)`` (``Tt = Ti`` without derivative action), where
    ``Ti = kp/ki`` and ``Td = kd/kp``; a pure integral controller uses ``kt = 1/T``."""
    if cfg.tracking_gain is not None:
        return cfg.tracking_gain
    if cfg.kp > 0 and cfg.ki > 0:
        ti = cfg.kp / cfg.ki
        tt = math.sqrt(ti * cfg.kd / cfg.kp) if cfg.kd > 0 else ti
        return 1.0 / tt
    return 1.0 / cfg.period


def _bounds(cfg: PIDConfig, limits: tuple[float, float] | None) -> tuple[float, float]:
    lo = -math.inf if cfg.u_min is None else cfg.u_min
    hi = math.inf if cfg.u_max is None else cfg.u_max
    if limits is not None:
        lo, hi = max(lo, limits[0]), min(hi, limits[1])
        if lo > hi:
            raise ValueError(
                f"empty output range: limits {limits} outside [{cfg.u_min}, {cfg.u_max}]"
            )
    return lo, hi


def pid_step(
    cfg: PIDConfig,
    state: PIDState,
    setpoint: float,
    measurement: float,
    feedforward: float = 0.0,
    limits: tuple[float, float] | None = None,
) -> tuple[PIDOutput, PIDState]:
    """One sample of the loop: ``u = sat(ff + kp·e + I + D)`` and the next state.

    ``feedforward`` is added before saturation (e.g. the torque that holds a steady speed
    against the pull force), so the integral only has to make up the model error.
    ``limits`` narrows ``[u_min, u_max]`` for this sample (an actuator another loop already
    uses in part); the anti-windup acts on the narrowed range.
    """
    t = cfg.period
    e = setpoint - measurement
    prev = measurement if state.previous is None else state.previous
    tf = cfg.derivative_filter
    # D = -kd·dy/dt through 1/(tf·s + 1), backward Euler: (tf + T)·D[k] = tf·D[k-1] - kd·Δy
    d = (tf * state.derivative - cfg.kd * (measurement - prev)) / (tf + t)
    u_unsat = feedforward + cfg.kp * e + state.integral + d
    lo, hi = _bounds(cfg, limits)
    u = min(max(u_unsat, lo), hi)
    saturated = u != u_unsat
    increment = t * cfg.ki * e
    if cfg.anti_windup == "clamping":
        if saturated and increment * (u_unsat - u) > 0:
            increment = 0.0  # the error pushes further into the limit: hold the integral
    elif cfg.anti_windup == "back_calculation":
        increment += t * back_calculation_gain(cfg) * (u - u_unsat)
    nxt = PIDState(state.integral + increment, d, measurement)
    return PIDOutput(u, u_unsat, saturated), nxt


def sensor_rng(sensor: Sensor) -> np.random.Generator:
    """The sensor's noise generator, seeded from the set-up (a run is reproducible)."""
    return np.random.default_rng(sensor.seed)


def measure(sensor: Sensor, value: float, rng: np.random.Generator | None = None) -> float:
    """The value the controller reads: ``value`` plus noise, rounded to ``sensor.quantum``.

    ``rng`` is needed only when the sensor is noisy (then it advances by one draw)."""
    if sensor.noise_std > 0:
        if rng is None:
            raise ValueError("a noisy sensor needs a random generator (sensor_rng)")
        value = value + sensor.noise_std * float(rng.standard_normal())
    if sensor.quantum > 0:
        value = sensor.quantum * round(value / sensor.quantum)
    return float(value)
