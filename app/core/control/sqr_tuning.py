"""Tuning help for the SQR's path follower: a step response per loop of :mod:`.sqr`.

The controller has one position loop per motor pair (pair 1/3 moves the shell along
``e_1``, pair 2/4 along ``e_2``; PID on the encoders' position estimate with the swing and
rate feedback inside) and, through the feed-forward, follows a rolling speed.  Each loop's
step, the other pair held at rest:

* ``position_13`` / ``position_24``: the set-point jumps at t = 0 from the start to
  ``amplitude`` (m) along the pair's direction ``e_j`` and stays there (no feed-forward: a
  pure feedback step, from rest with the legs hanging);
* ``speed``: the reference point starts at t = 0 along ``e_1`` at ``amplitude`` (m/s), so
  pair 1/3's speed set-point steps from 0 (feed-forward plus the position loop); the
  speed is the mean over each sample period (:func:`period_mean_speed`).

The response is the plant's (the 3-D rig of :mod:`app.core.rolling.sampled`): the
position of the shell centre along ``e_j`` or its speed along ``e_1``; the encoders'
estimate is kept beside it.  The metrics are :func:`.tuning.step_metrics`'.  The linear
pair model closes to the poles of the discrete LQR (``docs/control_sqr.md``, "Step
responses"), which the tests compare with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.core.rolling.design import RollingDesign
from app.core.rolling.spatial import cross_rig
from app.core.rolling.trajectories import Trajectory

from . import sqr
from .sqr_paths import Reference
from .sqr_setup import SqrController
from .tuning import StepMetrics, step_metrics

__all__ = [
    "SQR_LOOP_UNITS",
    "SqrLoopName",
    "SqrStepResponse",
    "motor_energy",
    "period_mean_speed",
    "sqr_step_response",
]

SqrLoopName = Literal["position_13", "position_24", "speed"]
"""The SQR controller's loops a step can be put on (module docstring)."""

#: The unit of each loop's set-point (SI).
SQR_LOOP_UNITS: dict[str, str] = {"position_13": "m", "position_24": "m", "speed": "m/s"}

#: Grid step of the step's reference (s): the reference is linear between its points.
_REF_STEP = 1e-3


@dataclass(frozen=True)
class SqrStepResponse:
    """One loop's response to a set-point step: the plant's ``t, setpoint, measured`` on
    the output grid, the encoders' estimate on the controller's samples (``t_est``,
    ``estimate``), the metrics of the plant's response, the gains used and the run."""

    loop: str
    t: np.ndarray
    setpoint: np.ndarray
    measured: np.ndarray
    t_est: np.ndarray
    estimate: np.ndarray
    metrics: StepMetrics
    gains: sqr.Gains
    direction: np.ndarray
    trajectory: Trajectory


def _direction(design: RollingDesign, loop: str) -> np.ndarray:
    """The pair's direction of motion ``e_j = a_j × ẑ`` (as :class:`.sqr.SqrLoop`'s)."""
    a = cross_rig(design).axes[0 if loop in ("position_13", "speed") else 1]
    return np.array([a[1], -a[0]])


def _reference(loop: str, amplitude: float, e: np.ndarray, t_end: float) -> Reference:
    n = max(int(math.ceil(t_end / _REF_STEP)), 1)
    t = np.linspace(0.0, t_end, n + 1)
    if loop == "speed":
        s, v = amplitude * t, np.full(t.shape, abs(amplitude))
        side = abs(amplitude) * t_end
    else:
        s, v = np.full(t.shape, amplitude), np.zeros(t.shape)
        side = abs(amplitude)
    heading = math.atan2(e[1], e[0]) + (math.pi if amplitude < 0 else 0.0)
    return Reference(
        kind="schedule",
        t=t,
        x=s * e[0],
        y=s * e[1],
        heading=np.full(t.shape, heading),
        speed=v,
        corners=(),
        end=None if loop == "speed" else 0.0,
        side=side,
    )


def motor_energy(t, speeds, torques) -> float:
    """Mechanical energy the leg motors deliver, ``∫ Σ_k max(0, τ_k u_k) dt`` (J; trapezoidal
    rule over the samples ``t``, speeds and torques ``(motors, samples)``): braking is not
    recovered (as the tracked robot's :func:`.tuning.run_costs`)."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return 0.0
    power = np.maximum(0.0, np.asarray(torques) * np.asarray(speeds)).sum(axis=0)
    return float(np.trapezoid(power, t))


def period_mean_speed(t: np.ndarray, s: np.ndarray, period: float) -> np.ndarray:
    """The speed as the mean over the last sample period, ``(s(t) − s(t − T))/T``
    (``s(0)`` before the first period ends): the held speeds jump at every sample (the
    shell answers a speed step at once), so the instantaneous speed carries a saw-tooth of
    the period that the mean removes."""
    return (s - np.interp(np.maximum(t - period, 0.0), t, s)) / period


def sqr_step_response(
    design: RollingDesign,
    ctrl: SqrController,
    loop: SqrLoopName,
    amplitude: float,
    *,
    t_end: float = 5.0,
    dt: float = 0.01,
    T_c: float = 0.0,
    gamma_v: float = 0.01,
    band: float = 0.02,
    timeout_s: float | None = None,
) -> SqrStepResponse:
    """Step the set-point of one loop by ``amplitude`` (m or m/s) at t = 0 under ``ctrl``'s
    gains, period, limit and encoders (its path is not used) on the closed ``design``."""
    if loop not in SQR_LOOP_UNITS:
        raise ValueError(f"unknown SQR loop {loop!r}; known: {', '.join(SQR_LOOP_UNITS)}")
    e = _direction(design, loop)
    ref = _reference(loop, amplitude, e, t_end + ctrl.period)
    # the controller's own run (the module's private runner: the same loop object and plant)
    loop_obj, traj = sqr._run(
        design,
        ctrl,
        ref,
        feedback=True,
        t_end=t_end,
        dt=dt,
        T_c=T_c,
        gamma_v=gamma_v,
        timeout_s=timeout_s,
    )
    t = np.asarray(traj.t, dtype=float)
    pos = np.asarray(traj.x) * e[0] + np.asarray(traj.y) * e[1]
    s = loop_obj.series
    t_est = np.asarray(s.t, dtype=float)
    est_pos = np.asarray(s.x) * e[0] + np.asarray(s.y) * e[1]
    if loop == "speed":
        measured = period_mean_speed(t, pos, ctrl.period)
        setpoint = np.full(t.shape, amplitude)
        estimate = np.asarray(s.speed, dtype=float) * math.copysign(1.0, amplitude)
    else:
        measured = pos
        setpoint = np.full(t.shape, amplitude)
        estimate = est_pos
    metrics = step_metrics(t, measured, amplitude, initial=0.0, band=band)
    return SqrStepResponse(
        loop, t, setpoint, measured, t_est, estimate, metrics, loop_obj.gains, e, traj
    )
