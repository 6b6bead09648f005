"""Tuning help: step-response metrics and a step-response run per loop of the tracked robot.

Metrics of a response ``y(t)`` to a set-point step from ``y0`` to ``target`` (normalised
``z = (y − y0)/(target − y0)``):

* rise time: from z = 0.1 to z = 0.9 (first crossings, linear interpolation between samples);
* overshoot: ``max(0, max z − 1)`` as a percentage of the step;
* settling time: from the step to the last instant ``|z − 1|`` exceeds the band (2 % by
  default), interpolated; ``None`` if the response is outside the band at the end;
* steady-state error: ``target − y`` at the end (signal units).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, Field

from app.core.control.tracked import TrackedController
from app.core.control.tracked_run import ControlledRun, set_point_at, simulate_controlled
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.simulate import InitialState

__all__ = [
    "Loop",
    "RunCosts",
    "StepMetrics",
    "StepResponse",
    "run_costs",
    "step_metrics",
    "tracked_step_response",
]

Loop = Literal["speed", "heading", "lateral"]
"""The tracked robot's loops (:mod:`.tracked`)."""


class StepMetrics(BaseModel):
    """How a loop answers a set-point step (module docstring)."""

    rise_time: float | None = Field(description="10 % to 90 % of the step (s); none: not reached.")
    overshoot: float = Field(description="Peak beyond the target, in % of the step.")
    settling_time: float | None = Field(
        description="Time to stay within the band around the target (s); none: not settled."
    )
    steady_state_error: float = Field(description="Target minus the final value (signal units).")
    band: float = Field(description="Settling band as a fraction of the step.")


def _crossing(t: np.ndarray, z: np.ndarray, level: float) -> float | None:
    above = np.flatnonzero(z >= level)
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(t[0])
    z0, z1 = z[i - 1], z[i]
    return float(t[i - 1] + (level - z0) / (z1 - z0) * (t[i] - t[i - 1]))


def step_metrics(
    t, y, target: float, *, initial: float | None = None, band: float = 0.02
) -> StepMetrics:
    """Metrics of ``y(t)`` answering a step to ``target`` at ``t[0]`` (from ``initial``,
    default ``y[0]``)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    y0 = float(y[0]) if initial is None else float(initial)
    step = target - y0
    if step == 0 or not math.isfinite(step):
        raise ValueError("a step response needs a target different from the initial value")
    z = (y - y0) / step
    lo, hi = _crossing(t, z, 0.1), _crossing(t, z, 0.9)
    rise = None if lo is None or hi is None else hi - lo
    outside = np.flatnonzero(np.abs(z - 1) > band)
    if outside.size == 0:
        settle = 0.0
    elif outside[-1] == z.size - 1:
        settle = None
    else:
        i = int(outside[-1])
        e0, e1 = abs(z[i] - 1), abs(z[i + 1] - 1)
        settle = float(t[i] + (e0 - band) / (e0 - e1) * (t[i + 1] - t[i]) - t[0])
    return StepMetrics(
        rise_time=rise,
        overshoot=float(max(0.0, z.max() - 1) * 100),
        settling_time=settle,
        steady_state_error=float(target - y[-1]),
        band=band,
    )


@dataclass(frozen=True)
class StepResponse:
    """One loop's response to a set-point step: the run, its series and the metrics."""

    loop: Loop
    t: np.ndarray
    setpoint: np.ndarray
    measured: np.ndarray
    metrics: StepMetrics
    run: ControlledRun


def tracked_step_response(
    model: TrackedModel,
    controller: TrackedController,
    loop: Loop,
    amplitude: float,
    *,
    t_end: float = 3.0,
    dt: float = 0.01,
    band: float = 0.02,
    timeout_s: float | None = None,
) -> StepResponse:
    """Step the set-point of one loop by ``amplitude`` at t = 0, the other loops as set up:

    * ``speed``: from rest to ``amplitude`` (m/s), speed control on;
    * ``heading``: β from 0 to ``amplitude`` (rad), heading hold on, lateral loop off;
    * ``lateral``: C from the axis to ``amplitude`` (m) off it, the robot already driving at
      the speed set-point (at t = 0) under speed control, which it needs to steer.
    """
    ctl, initial = controller, None
    if loop == "speed":
        ctl = ctl.model_copy(update={"speed_control": True, "speed": amplitude})
    elif loop == "heading":
        ctl = ctl.model_copy(
            update={"heading_hold": True, "lateral_hold": False, "heading": amplitude}
        )
    else:
        ctl = ctl.model_copy(
            update={
                "heading_hold": True,
                "lateral_hold": True,
                "speed_control": True,
                "lateral": amplitude,
            }
        )
        v = set_point_at(ctl.speed, 0.0)
        p = model.params
        initial = InitialState(alpha_dot1=v / (p.r * (1 - p.s1)), alpha_dot2=v / (p.r * (1 - p.s2)))
    run = simulate_controlled(model, ctl, t_end=t_end, dt=dt, initial=initial, timeout_s=timeout_s)
    tr = run.trace
    ref, meas = {
        "speed": (tr.speed_ref, tr.speed),
        "heading": (tr.beta_ref, tr.beta),
        "lateral": (tr.lateral_ref, tr.lateral),
    }[loop]
    metrics = step_metrics(tr.t, meas, amplitude, initial=0.0, band=band)
    return StepResponse(loop, tr.t, ref, meas, metrics, run)


class RunCosts(BaseModel):
    """What a closed-loop run cost, for a sweep or an optimisation to weigh (SI units)."""

    path_error: float = Field(description="RMS lateral offset of C from the pipe axis (m).")
    max_lateral: float = Field(description="Largest |lateral offset| (m).")
    heading_error: float = Field(description="RMS heading error β − β_ref (rad); 0 if off.")
    speed_error: float = Field(description="RMS speed error (m/s); 0 without speed control.")
    energy: float = Field(
        description="Mechanical energy the track motors deliver, ∫ Σ max(0, M_ni α̇_i) dt (J); "
        "braking is not recovered."
    )
    peak_torque: float = Field(description="Largest |sprocket torque| applied (N·m).")
    saturated_time: float = Field(description="Time with a motor asked beyond its limit (s).")


def _rms(t: np.ndarray, e: np.ndarray) -> float:
    if t.size < 2:
        return float(abs(e[0])) if e.size else 0.0
    return float(np.sqrt(np.trapezoid(e**2, t) / (t[-1] - t[0])))


def run_costs(result, trace) -> RunCosts:
    """The costs of a run (:class:`~app.core.tracked.simulate.SimulationResult`) under its
    controller's trace (:class:`~.tracked_trace.ControlTrace`), over the output samples
    (trapezoidal rule)."""
    t = np.asarray(result.t, dtype=float)
    power = np.maximum(0.0, result.M_n1 * result.alpha_dot1) + np.maximum(
        0.0, result.M_n2 * result.alpha_dot2
    )
    energy = float(np.trapezoid(power, t)) if t.size > 1 else 0.0
    heading = 0.0 if trace.beta is None else _rms(t, trace.beta - trace.beta_ref)
    speed = 0.0 if trace.speed is None else _rms(t, trace.speed - trace.speed_ref)
    dt = np.diff(t, append=t[-1])
    return RunCosts(
        path_error=_rms(t, result.x_C),
        max_lateral=float(np.max(np.abs(result.x_C))),
        heading_error=heading,
        speed_error=speed,
        energy=energy,
        peak_torque=float(np.max(np.abs(np.stack([result.M_n1, result.M_n2])))),
        saturated_time=float(np.sum(dt[trace.saturated])),
    )
