"""Closed-loop path following of the SQR on its four motor encoders (square and circles).

The plant is the four-motor cross rig of :mod:`app.core.rolling.spatial` run by
:func:`app.core.rolling.sampled.simulate_cross_sampled`: every ``period`` the controller
reads the four encoders, estimates where the robot is, and sets the four motor speeds,
held until the next sample (zero-order hold) and saturated at ±``motor_limit``.

Estimation (``docs/control_sqr.md``): motors 1/3 and 2/4 face each other, so each pair
rolls the shell about its axis ``a_j`` and moves it along ``e_j = a_j × ẑ``.  The rolling
kinematics give exactly ``s_j = R1 (ᾱ_j − θ_j)`` for the position along ``e_j``, with
``ᾱ_j = (α_j − α_{j+2})/2`` the pair's encoder angle and ``θ_j`` the legs' tilt from the
vertical, which no encoder measures.  An observer — the planar rolling model of one pair
(its half of the legs swinging, the other half carried along), driven by the commanded
speeds — predicts ``θ_j`` and the shell's rolling rate; so ``x, y`` (from ``s_1, s_2``),
``speed`` and ``heading`` are estimated from the encoders and the swing model.

Control per pair, one PID block each (:mod:`app.core.control.pid`)::

    u_j = sat( u_ff,j + PID(s_ref,j − ŝ_j) − k_s (θ̂_j − θ_ss,j) ),   u_{j+2} = −u_j

          − k_r (q̂_j/(A − b) − u_ff,j)

``u_ff`` the speed that carries the shell from the reference point now to the one a period
later, ``k_s`` the swing gain on the observer's tilt (``θ_ss`` the steady tilt at the
feed-forward speed: the pendulum is otherwise damped only by the rolling resistance),
``k_r`` the rate gain on the observer's momentum expressed as the rolling rate it would
settle at.  Null gains are derived by a discrete LQR of the linearised pair model; with
``preview`` the LQ preview of the schedule's coming speed changes is added (the corner's
manoeuvre starts before the corner).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from app.core.control.pid import (
    PIDConfig,
    PIDState,
    measure,
    pid_initial,
    pid_step,
    sensor_rng,
)
from app.core.errors import FieldError
from app.core.rolling.design import RollingDesign, RunSetup
from app.core.rolling.dynamics import G_STD
from app.core.rolling.mass import mass_properties
from app.core.rolling.sampled import simulate_cross_sampled
from app.core.rolling.spatial import SMOOTH_EPS, cross_rig, sphere_params
from app.core.rolling.trajectories import Trajectory, circle_path

from .sqr_paths import PathMetrics, Reference, path_metrics, reference
from .sqr_setup import SqrController

__all__ = [
    "ControlSeries",
    "ControlledRun",
    "Gains",
    "PairModel",
    "SqrLoop",
    "auto_gains",
    "controlled_trajectory",
    "run_controlled",
]

#: Bryson scales of the derived (LQR) gains: the position error (m) and the legs' tilt (rad)
#: that are as costly as a speed change of half the motor limit.
LQR_POSITION = 0.005
LQR_TILT = 0.5
#: Longest step of the observer's integration (s).
OBSERVER_STEP = 1e-2
#: Below this estimated speed (m/s) the heading estimate is held.
HEADING_SPEED = 1e-4


@dataclass(frozen=True)
class PairModel:
    """Planar model of one motor pair (the observer's): half of the legs (mass ``m`` at the
    arm ``r``, inertia ``C`` about the rolling axis) swing at the tilt θ, the other half is
    carried along below the centre.  Shell-frame form of :mod:`app.core.rolling.dynamics`
    with ``A = I_s + (M_s + M) R1² − m r R1`` and ``b = m r R1``."""

    R1: float
    m: float
    r: float
    A: float
    b: float
    C: float
    gamma_v: float
    T_c: float
    g: float = G_STD
    eps: float = SMOOTH_EPS

    @classmethod
    def from_design(cls, design: RollingDesign, *, gamma_v: float, T_c: float) -> PairModel:
        mp = mass_properties(design)
        m = mp.M_mc / 2
        b = m * mp.r_axis * mp.R1
        A = mp.I_ball + (mp.M_ball + mp.M_mc) * mp.R1**2 - b
        return cls(mp.R1, m, mp.r_axis, A, b, mp.I_legs_axis / 2, gamma_v, T_c)

    @property
    def inertia(self) -> float:
        """Inertia of the swing about the contact point at θ = 0: ``A − 2b + C``."""
        return self.A - 2 * self.b + self.C

    @property
    def omega_n(self) -> float:
        """Natural frequency of the legs' swing, ``√(m g r / (A − 2b + C))`` (rad/s)."""
        return math.sqrt(self.m * self.g * self.r / self.inertia)

    def rates(self, th0, th1, q0, q1, w0, w1) -> tuple[float, ...]:
        """θ̇, q̇ of both pairs and their shell rolling rates φ̇ (q: the pair's momentum),
        in plain floats (the observer steps every sample)."""
        b, C, A = self.b, self.C, self.A
        c0, c1 = math.cos(th0), math.cos(th1)
        p0 = (q0 - (b * c0 - C) * w0) / (A - 2 * b * c0 + C)
        p1 = (q1 - (b * c1 - C) * w1) / (A - 2 * b * c1 + C)
        t0, t1 = w0 - p0, w1 - p1
        f0, f1 = self.gamma_v * p0, self.gamma_v * p1
        om = math.hypot(p0, p1)
        if self.T_c and om > 0:
            k = self.T_c * math.tanh(om / self.eps) / om
            f0, f1 = f0 + k * p0, f1 + k * p1
        mgr = self.m * self.g * self.r
        s0, s1 = math.sin(th0), math.sin(th1)
        return (
            t0,
            t1,
            mgr * s0 - f0 + b * s0 * p0 * t0,
            mgr * s1 - f1 + b * s1 * p1 * t1,
            p0,
            p1,
        )

    def linear(self, period: float) -> tuple[np.ndarray, np.ndarray]:
        """The pair's model linearised about the legs hanging, sampled with a zero-order
        hold of ``period``: states (position error e, tilt δθ, momentum δq, ∫e), input δu
        (``docs/control_sqr.md``)."""
        ip, k, g, bc, R1 = (
            self.inertia,
            self.m * self.g * self.r,
            self.gamma_v,
            self.b - self.C,
            self.R1,
        )
        a = np.array(
            [[0, 0, R1 / ip, 0], [0, 0, -1 / ip, 0], [0, k, -g / ip, 0], [1, 0, 0, 0]], float
        )
        bb = np.array([-R1 * bc / ip, (self.A - self.b) / ip, g * bc / ip, 0.0])
        m = np.zeros((5, 5))
        m[:4, :4], m[:4, 4] = a, bb
        e = expm(m * period)
        return e[:4, :4], e[:4, 4:]

    def steady_tilt(self, w: np.ndarray) -> np.ndarray:
        """Tilt at which the legs' moment balances the rolling resistance at speeds ``w``."""
        om = math.hypot(float(w[0]), float(w[1]))
        tf = self.gamma_v * w
        if self.T_c and om > 0:
            tf = tf + self.T_c * math.tanh(om / self.eps) * w / om
        return np.arcsin(np.clip(tf / (self.m * self.g * self.r), -1.0, 1.0))


@dataclass(frozen=True)
class Gains:
    """The gains a run used: the position loops' PID block, the swing and rate gains."""

    position: PIDConfig
    swing: float
    rate: float
    derived: bool

    def as_dict(self) -> dict[str, Any]:
        return {
            "position": self.position.model_dump(),
            "swing_gain": self.swing,
            "rate_gain": self.rate,
            "derived": self.derived,
        }


def _lqr(model: PairModel, period: float, motor_limit: float):
    """The pair's discrete LQR: sampled model, Riccati solution, gain and input weight."""
    ad, bd = model.linear(period)
    q = np.diag([LQR_POSITION**-2, LQR_TILT**-2, 0.0, (2 * LQR_POSITION) ** -2])
    r = np.array([[(0.5 * motor_limit) ** -2]])
    p = solve_discrete_are(ad, bd, q, r)
    k = np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)
    return ad, bd, p, k, r


def auto_gains(model: PairModel, period: float, motor_limit: float) -> tuple[float, ...]:
    """Derived gains ``kp`` ((rad/s)/m), ``ki`` ((rad/s)/(m·s)), swing gain (rad/s per rad)
    and rate gain (rad/s per rad/s): the discrete LQR of the pair's linearised model
    (:meth:`PairModel.linear`) with Bryson's weights — position error
    :data:`LQR_POSITION`, tilt :data:`LQR_TILT`, a speed change of half the motor limit,
    the integral weighted as twice the position scale (``docs/control_sqr.md``)."""
    k = _lqr(model, period, motor_limit)[3].ravel()
    return float(k[0]), float(k[3]), float(k[1]), float(k[2] * (model.A - model.b))


def preview_gains(model: PairModel, period: float, motor_limit: float, n: int) -> np.ndarray:
    """Weights ``L_j`` (j = 0 … n−1) of the LQ preview of a known change of the feed-forward
    speed ``w_k = u_ff,k+1 − u_ff,k``: ``δu_k = −Σ_j L_j w_{k+j}`` with
    ``L_j = (R + BᵀPB)⁻¹ Bᵀ (A − BK)ᵀʲ P E``; ``E`` is how the change moves the deviation
    state (the steady momentum and tilt jump with the speed, ``docs/control_sqr.md``)."""
    ad, bd, p, k, r = _lqr(model, period, motor_limit)
    e = np.array([0.0, -model.gamma_v / (model.m * model.g * model.r), -(model.A - model.b), 0.0])
    acl_t = (ad - bd @ k).T
    g = np.linalg.solve(r + bd.T @ p @ bd, bd.T).ravel()
    out = np.empty(n)
    v = p @ e
    for j in range(n):
        out[j] = g @ v
        v = acl_t @ v
    return out


def gains_for(ctrl: SqrController, model: PairModel) -> Gains:
    """The controller's gains, derived where the set-up leaves them out (null)."""
    kp, ki, ks, kr = auto_gains(model, ctrl.period, ctrl.motor_limit)
    limits = {"period": ctrl.period, "u_min": -ctrl.motor_limit, "u_max": ctrl.motor_limit}
    if ctrl.position is None:
        cfg = PIDConfig(kp=kp, ki=ki, **limits)
    else:
        cfg = ctrl.position.model_copy(update=limits)
    swing = ks if ctrl.swing_gain is None else ctrl.swing_gain
    rate = kr if ctrl.rate_gain is None else ctrl.rate_gain
    derived = ctrl.position is None or ctrl.swing_gain is None or ctrl.rate_gain is None
    return Gains(cfg, swing, rate, derived)


@dataclass
class ControlSeries:
    """Per sample instant ``t`` (s): set-point and measured (estimated from the encoders)
    ``x, y`` (m), ``heading`` (rad, unwrapped), ``speed`` (m/s); ``commands (4, n)`` the
    motor speeds set (rad/s), ``saturated`` whether a command hit ±motor_limit,
    ``tilt (2, n)`` the observer's leg tilt per pair (rad)."""

    t: list[float] = field(default_factory=list)
    x_set: list[float] = field(default_factory=list)
    y_set: list[float] = field(default_factory=list)
    heading_set: list[float] = field(default_factory=list)
    speed_set: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)
    heading: list[float] = field(default_factory=list)
    speed: list[float] = field(default_factory=list)
    commands: list[list[float]] = field(default_factory=list)
    saturated: list[bool] = field(default_factory=list)
    tilt: list[list[float]] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            name: list(getattr(self, name))
            for name in ("t", "x_set", "y_set", "speed_set", "x", "y", "speed", "saturated")
        }
        out["heading_set"] = np.unwrap(np.asarray(self.heading_set, dtype=float)).tolist()
        out["heading"] = np.unwrap(np.asarray(self.heading, dtype=float)).tolist()
        out["commands"] = np.asarray(self.commands, dtype=float).T.tolist()
        out["tilt"] = np.asarray(self.tilt, dtype=float).T.tolist()
        return out


class SqrLoop:
    """The controller of one run: ``step(t, alpha)`` every period (encoder angles in,
    four motor speeds out).  The same object drives the studio's plant and MuJoCo's."""

    def __init__(
        self,
        design: RollingDesign,
        ctrl: SqrController,
        ref: Reference,
        *,
        gamma_v: float,
        T_c: float = 0.0,
        feedback: bool = True,
    ) -> None:
        self.ctrl = ctrl
        self.ref = ref
        self.model = PairModel.from_design(design, gamma_v=gamma_v, T_c=T_c)
        self.gains = gains_for(ctrl, self.model)
        self.feedback = feedback
        axes = cross_rig(design).axes
        # pair j rolls along e_j = a_j × ẑ (motors 1/3: j = 0, motors 2/4: j = 1)
        self.e = np.array([[axes[j, 1], -axes[j, 0]] for j in (0, 1)])
        self.R1 = self.model.R1
        self.rng = sensor_rng(ctrl.encoder) if ctrl.encoder.noise_std > 0 else None
        self.pid: list[PIDState] = [pid_initial(), pid_initial()]
        self.th = np.zeros(2)
        self.q: np.ndarray | None = None
        self.u = np.zeros(2)
        self.phid = np.zeros(2)
        self.heading = 0.0
        self.series = ControlSeries()
        self.preview = self._preview() if ctrl.preview > 0 and feedback else None

    def _preview(self) -> np.ndarray:
        """The preview feed-forward of every sample (pairs × samples) from the path ahead."""
        T = self.ctrl.period
        h = max(int(round(self.ctrl.preview / T)), 1)
        n = int(math.floor(self.ref.t[-1] / T + 1e-9))
        tk = np.arange(n + 1) * T
        x, y = self.ref.at(tk)
        ff = self.e @ np.vstack([np.diff(x), np.diff(y)]) / (T * self.R1)  # (2, n)
        w = np.concatenate([np.diff(ff, axis=1), np.zeros((2, h))], axis=1)
        lj = preview_gains(self.model, T, self.ctrl.motor_limit, h)
        pre = np.empty((2, n))
        for j in (0, 1):
            # δu_k = −Σ_j L_j w_{k+j}: a correlation of the changes ahead with the weights
            pre[j] = -np.correlate(w[j], lj, mode="valid")[:n]
        return pre

    # -- estimation --------------------------------------------------------------------
    def _propagate(self, T: float) -> None:
        """Advance the observer over one period with the speeds held (RK4)."""
        n = max(int(math.ceil(T / OBSERVER_STEP)), 1)
        h = T / n
        (t0, t1), (q0, q1) = self.th.tolist(), self.q.tolist()
        w0, w1 = self.u.tolist()
        f = self.model.rates
        for _ in range(n):
            a = f(t0, t1, q0, q1, w0, w1)
            b = f(
                t0 + 0.5 * h * a[0],
                t1 + 0.5 * h * a[1],
                q0 + 0.5 * h * a[2],
                q1 + 0.5 * h * a[3],
                w0,
                w1,
            )
            c = f(
                t0 + 0.5 * h * b[0],
                t1 + 0.5 * h * b[1],
                q0 + 0.5 * h * b[2],
                q1 + 0.5 * h * b[3],
                w0,
                w1,
            )
            d = f(t0 + h * c[0], t1 + h * c[1], q0 + h * c[2], q1 + h * c[3], w0, w1)
            t0 += h / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
            t1 += h / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
            q0 += h / 6 * (a[2] + 2 * b[2] + 2 * c[2] + d[2])
            q1 += h / 6 * (a[3] + 2 * b[3] + 2 * c[3] + d[3])
        self.th, self.q = np.array([t0, t1]), np.array([q0, q1])
        self.phid = np.array(f(t0, t1, q0, q1, w0, w1)[4:])

    def read(self, alpha: np.ndarray) -> np.ndarray:
        """The pairs' encoder angles ᾱ_j = (α_j − α_{j+2})/2 as the encoders read them."""
        enc = self.ctrl.encoder
        a = [measure(enc, float(v), self.rng) for v in alpha]
        return np.array([(a[0] - a[2]) / 2, (a[1] - a[3]) / 2])

    # -- one sample ----------------------------------------------------------------------
    def step(self, t: float, alpha: np.ndarray) -> list[float]:
        T = self.ctrl.period
        abar = self.read(np.asarray(alpha, dtype=float))
        if self.q is not None:
            self._propagate(T)
        s_hat = self.R1 * (abar - self.th)
        xy = s_hat @ self.e
        v = self.R1 * (self.phid @ self.e)
        speed = float(math.hypot(v[0], v[1]))
        if speed > HEADING_SPEED:
            self.heading = math.atan2(v[1], v[0])
        rx, ry = self.ref.at(np.array([t, t + T]))
        r_now = np.array([rx[0], ry[0]])
        ff = self.e @ (np.array([rx[1], ry[1]]) - r_now) / (T * self.R1)
        s_ref = self.e @ r_now
        u = np.empty(2)
        sat = False
        if self.feedback:
            g, m = self.gains, self.model
            q = (m.b - m.C) * self.u if self.q is None else self.q
            inner = ff - g.swing * (self.th - m.steady_tilt(ff))
            inner = inner - g.rate * (q / (m.A - m.b) - ff)
            if self.preview is not None:
                k = min(int(round(t / T)), self.preview.shape[1] - 1)
                inner = inner + self.preview[:, k]
            for j in (0, 1):
                out, self.pid[j] = pid_step(
                    g.position, self.pid[j], float(s_ref[j]), float(s_hat[j]), float(inner[j])
                )
                u[j] = out.u
                sat = sat or out.saturated
        else:
            lim = self.ctrl.motor_limit
            u = np.clip(ff, -lim, lim)
            sat = bool(np.any(np.abs(ff) > lim))
        if self.q is None:  # the shell at rest, the legs moving at the first speeds
            self.q = (self.model.b - self.model.C) * u
            self.phid = np.zeros(2)
        self.u = u
        i = min(int(np.searchsorted(self.ref.t, t, side="right")) - 1, self.ref.t.size - 1)
        s = self.series
        s.t.append(t)
        s.x_set.append(float(r_now[0]))
        s.y_set.append(float(r_now[1]))
        s.heading_set.append(float(self.ref.heading[max(i, 0)]))
        s.speed_set.append(float(abs(self.ref.speed[max(i, 0)])))
        s.x.append(float(xy[0]))
        s.y.append(float(xy[1]))
        s.heading.append(self.heading)
        s.speed.append(speed)
        cmd = [float(u[0]), float(u[1]), float(-u[0]), float(-u[1])]
        s.commands.append(cmd)
        s.saturated.append(bool(sat))
        s.tilt.append([float(self.th[0]), float(self.th[1])])
        return cmd


@dataclass
class ControlledRun:
    """A closed-loop run: the plant's trajectory, the controller's series, the gains used,
    the path measures (``metrics``) and the same measures of the open-loop run the
    comparison makes (``open_loop``: the feed-forward motor speeds alone — for the paper's
    square exactly its four motor functions — and, for a circle, ``open_loop_lambda``: the
    paper's pendulum rig at the tilt ``λ = atan(R1/R)`` of the quasi-static radius)."""

    trajectory: Trajectory
    series: ControlSeries
    gains: Gains
    reference: Reference
    metrics: PathMetrics
    open_loop: PathMetrics | None = None
    open_loop_lambda: PathMetrics | None = None
    open_trajectory: Trajectory | None = None
    compute_s: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return {
            "series": self.series.as_dict(),
            "gains": self.gains.as_dict(),
            "metrics": self.metrics.as_dict(),
            "open_loop": None if self.open_loop is None else self.open_loop.as_dict(),
            "open_loop_lambda": None
            if self.open_loop_lambda is None
            else self.open_loop_lambda.as_dict(),
            "corners": list(self.reference.corners),
            "compute_s": self.compute_s,
        }


def _run(design, ctrl, ref, *, feedback, t_end, dt, T_c, gamma_v, timeout_s):
    t0 = _time.perf_counter()
    loop = SqrLoop(design, ctrl, ref, gamma_v=gamma_v, T_c=T_c, feedback=feedback)
    run = simulate_cross_sampled(
        sphere_params(design),
        cross_rig(design),
        loop.step,
        period=ctrl.period,
        t_end=t_end,
        dt=dt,
        T_c=T_c,
        gamma_v=gamma_v,
        timeout_s=timeout_s,
    )
    summary = {"R1": design.shell.R1, "period": ctrl.period}
    traj = Trajectory.from_spatial(
        "controlled", run, warnings=list(ref.warnings), summary=summary, started=t0
    )
    return loop, traj


def run_controlled(
    design: RollingDesign,
    ctrl: SqrController,
    *,
    t_end: float,
    dt: float = 0.05,
    T_c: float = 0.0,
    gamma_v: float = 0.01,
    compare: bool = True,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> ControlledRun:
    """Run the closed loop on the 3-D plant and, with ``compare``, the open-loop runs of
    :class:`ControlledRun` on the same path; measures for each.  ``max_samples`` bounds
    both the output samples (``t_end/dt``) and the controller's (``t_end/period``)."""
    t0 = _time.perf_counter()
    if max_samples is not None:
        if int(round(t_end / dt)) + 1 > max_samples:
            raise FieldError(("dt",), f"t_end/dt gives more than {max_samples} samples")
        if int(math.ceil(t_end / ctrl.period)) > max_samples:
            raise FieldError(
                ("controller", "period"),
                f"period: t_end/period gives more than {max_samples} controller samples",
            )
    ref = reference(ctrl, design.shell.R1, t_end + ctrl.period)
    deadline = None if timeout_s is None else _time.monotonic() + timeout_s

    def left() -> float | None:
        return None if deadline is None else max(deadline - _time.monotonic(), 1e-3)

    common = dict(t_end=t_end, dt=dt, T_c=T_c, gamma_v=gamma_v)
    loop, traj = _run(design, ctrl, ref, feedback=True, timeout_s=left(), **common)
    out = ControlledRun(
        trajectory=traj,
        series=loop.series,
        gains=loop.gains,
        reference=ref,
        metrics=path_metrics(ref, traj.t, traj.x, traj.y, traj.motor_torques),
    )
    if compare:
        _, ol = _run(design, ctrl, ref, feedback=False, timeout_s=left(), **common)
        out.open_trajectory = ol
        out.open_loop = path_metrics(ref, ol.t, ol.x, ol.y, ol.motor_torques)
        if ctrl.path == "circle":
            lam = math.atan(design.shell.R1 / ctrl.radius)
            cp = circle_path(design, lam, omega=ctrl.circle_rate, timeout_s=left(), **common)
            out.open_loop_lambda = path_metrics(ref, cp.t, cp.x, cp.y, cp.motor_torques)
    out.compute_s = _time.perf_counter() - t0
    return out


#: The measures a controlled run's summary carries, closed loop and (``open_loop_…``) open.
SUMMARY_MEASURES = (
    "path_error_max",
    "path_error_rms",
    "corner_overshoot",
    "time_to_complete",
    "peak_torque",
)


def controlled_trajectory(
    design: RollingDesign,
    run: RunSetup,
    *,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> Trajectory:
    """A run set-up with a controller (``run.controller``; its ``t_end``, ``dt``, ``T_c``,
    ``gamma_v``): the closed-loop run as a :class:`Trajectory` of kind ``controlled``
    whose ``control`` is the :class:`ControlledRun` record and whose summary carries the
    path measures of both loops.  The run's ``kind`` and motor functions are not used:
    the controller sets the four motors."""
    if run.controller is None:
        raise FieldError(("controller",), "controller: this run has none")
    if design.family != "sqr":
        raise FieldError(
            ("controller",), "controller: path following is for the spherical robot (sqr)"
        )
    res = run_controlled(
        design,
        run.controller,
        t_end=run.t_end,
        dt=run.dt,
        T_c=run.T_c,
        gamma_v=run.gamma_v,
        max_samples=max_samples,
        timeout_s=timeout_s,
    )
    traj = res.trajectory
    traj.control = res.as_dict()
    for name in SUMMARY_MEASURES:
        traj.summary[name] = getattr(res.metrics, name)
        if res.open_loop is not None:
            traj.summary[f"open_loop_{name}"] = getattr(res.open_loop, name)
    traj.summary["corners"] = list(res.reference.corners)
    traj.compute_s = res.compute_s
    return traj
