"""Sampled-data runs of the SQR's four-motor cross rig: a digital controller sets the motor
speeds every sample period and holds them until the next sample (zero-order hold).

The plant is the 3-D model of :mod:`.spatial` (its :class:`~.spatial.CrossRig`, same
equations and state); only the inputs differ: instead of motion functions of time, a
callback ``control(t_k, alpha_k)`` returns the speeds ``u_k`` (rad/s, legs relative to the
shell) at each sample instant ``t_k = k·T``.  ``alpha_k`` are the four motor angles the
encoders would read — the legs' angles relative to the shell about their axes,
``α = α(0) + ∫ u dt`` for the studio's speed-servoed (kinematic) motors; the callback never
sees the shell's position or the legs' tilt.

Between samples the equations are integrated by the classical fourth-order Runge–Kutta
method with steps of at most ``h_max`` that end on every sample and output instant (the
held speeds make the right-hand side smooth on each interval; the state ``p`` is the
angular momentum about the ground point, continuous across a speed jump).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from typing import Any

import numpy as np

from app.core.errors import FieldError

from .spatial import (
    SMOOTH_EPS,
    CrossRig,
    SimulationFailed,
    SimulationTimeout,
    SpatialRun,
    SphereParams,
    _CrossModel,
    _Piece,
    _t_eval,
)

__all__ = ["Control", "simulate_cross_sampled"]

#: ``control(t, alpha) -> speeds``: the sample instant (s), the k encoder angles (rad) →
#: the k motor speeds (rad/s) held until the next sample.
Control = Callable[[float, np.ndarray], Any]
#: Most sample periods in one run (a 600 s run at 1 kHz is 6·10⁵).
MAX_SAMPLES = 600_000


def _rk4(model: _CrossModel, t: float, y: np.ndarray, h: float, u: list[float]) -> np.ndarray:
    k1 = model.rhs(t, y, u)
    k2 = model.rhs(t + 0.5 * h, y + 0.5 * h * k1, u)
    k3 = model.rhs(t + 0.5 * h, y + 0.5 * h * k2, u)
    k4 = model.rhs(t + h, y + h * k3, u)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def simulate_cross_sampled(
    sp: SphereParams,
    rig: CrossRig,
    control: Control,
    *,
    period: float,
    t_end: float,
    dt: float | None = None,
    n_out: int | None = None,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    smooth_eps: float = SMOOTH_EPS,
    h_max: float = 1e-2,
    timeout_s: float | None = None,
) -> SpatialRun:
    """Run the cross rig under a sampled controller (see the module docstring).

    Starts at rest at the origin with the legs hanging (θ = 0, encoders at 0).  Outputs at
    ``n = round(t_end/dt) + 1`` uniform instants, as :func:`.spatial.simulate_cross`; the
    ``motor_speeds`` are the held values.  Raises :class:`~.spatial.SimulationTimeout` past
    ``timeout_s`` (wall clock) and :class:`~.spatial.SimulationFailed` if the state stops
    being finite."""
    if not (math.isfinite(period) and period > 0):
        raise FieldError(("period",), "period: must be positive and finite")
    if not (math.isfinite(h_max) and h_max > 0):
        raise FieldError(("h_max",), "h_max: must be positive and finite")
    t_out = _t_eval(t_end, n_out, dt)
    n_samples = int(math.ceil(t_end / period - 1e-9))
    if n_samples > MAX_SAMPLES:
        raise FieldError(
            ("period",), f"period: t_end/period gives {n_samples} samples; at most {MAX_SAMPLES}"
        )
    deadline = None if timeout_s is None else _time.monotonic() + timeout_s
    model = _CrossModel(sp, rig, T_c, gamma_v, smooth_eps)
    k = rig.n
    y = np.concatenate([[0.0, 0.0], np.zeros(3), [1.0, 0.0, 0.0, 0.0], np.zeros(k)])
    alpha = np.zeros(k)
    ys = np.empty((t_out.size, y.size))
    seg_of = np.empty(t_out.size, dtype=int)
    segs: list[tuple[float, float]] = []
    pieces: list[list[_Piece]] = []
    j = 0  # next output sample
    n = t_out.size
    for s in range(n_samples):
        if deadline is not None and _time.monotonic() > deadline:
            raise SimulationTimeout(
                f"simulation exceeded its time budget of {timeout_s:g} s at t = {s * period:.6g} s"
            )
        a, b = s * period, min((s + 1) * period, t_end)
        u = np.asarray(control(a, alpha.copy()), dtype=float).reshape(-1)
        if u.shape != (k,) or not np.isfinite(u).all():
            raise SimulationFailed(f"the controller gave {u!r} at t = {a:g} s, not {k} speeds")
        ul = u.tolist()
        if s == 0:  # the shell at rest with the legs moving at the first speeds
            y[2:5] = model._mat(y[9:], u)[1]
        if j < n and t_out[j] <= b:
            segs.append((a, b))
            pieces.append([_Piece(v) for v in ul])
        if j < n and t_out[j] <= a:  # t = 0
            ys[j], seg_of[j] = y, len(segs) - 1
            j += 1
        t = a
        last = s == n_samples - 1
        while t < b:
            out = j < n and (t_out[j] <= b or last)
            stop = min(float(t_out[j]), b) if out else b
            n_sub = max(int(math.ceil((stop - t) / h_max - 1e-9)), 1)
            h = (stop - t) / n_sub
            for i in range(n_sub):
                y = _rk4(model, t + i * h, y, h, ul)
            t = stop
            if out and t_out[j] <= t:
                ys[j], seg_of[j] = y, len(segs) - 1
                j += 1
        if not np.isfinite(y).all():
            raise SimulationFailed(f"the state stopped being finite in [{a:g}, {b:g}] s")
        alpha += u * (b - a)
    if j < t_out.size:  # pragma: no cover - the grid ends at t_end
        raise SimulationFailed("the output grid was not filled")
    names = rig.names or tuple(f"motor {i + 1}" for i in range(k))
    return model.finish("cross", t_out, ys, seg_of, segs, pieces, 0, names)
