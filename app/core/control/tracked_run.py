"""The tracked robot's run under its controller: sampled loops, zero-order hold, fixed steps.

Every loop samples its signal at multiples of its period and the sprocket torques are held
until the next sample (zero-order hold). Between two instants where anything changes — a
loop's sample, an output sample, the pull-force step — the torques are constant and the
right-hand side (eq. 4.20 for ``ë``, eq. 3.2 for the pose, as in
:func:`app.core.tracked.simulate.simulate`) is smooth, so it is integrated with the classical
fixed-step Runge-Kutta scheme (RK4) on steps that never straddle a switch. A fixed step is
cheaper here than restarting an adaptive solver at each of 30 000 samples of a 30 s run at
1 kHz; the step is at most :data:`MAX_STEP` and short enough for the stiffness of the
regularised resistance signs (``h·λ ≤ 2.5`` with ``λ`` the largest rate of
:func:`stiff_rate`, inside RK4's real stability interval of 2.78). ``docs/control.md`` gives
the reasoning and the check against the adaptive solver.

The open-loop comparison (:func:`simulate_controlled` with ``feedback=False``) runs the
same command without feedback: the speed loop's feed-forward torque only and no
differential torque, on the same plant and disturbance.
"""

from __future__ import annotations

import bisect
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from app.core.control.pid import PIDConfig, PIDState, measure, pid_initial, pid_step, sensor_rng
from app.core.control.signals import tracked_signal
from app.core.control.tracked import (
    TrackedController,
    TrackedDisturbance,
    derive_gains,
)
from app.core.control.tracked_trace import ControlTrace, saturation_events
from app.core.errors import FieldError
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.forward_rhs import state_rates
from app.core.tracked.simulate import (
    MAX_SAMPLES,
    MAX_TRACK_SPEED,
    InitialState,
    SimulationDiverged,
    SimulationResult,
    SimulationTimeout,
    TorqueSpec,
    _grid,
)

__all__ = [
    "MAX_CONTROL_SAMPLES",
    "MAX_STEP",
    "ControlledRun",
    "set_point_at",
    "simulate_controlled",
    "stiff_rate",
]

MAX_STEP = 5e-3
"""s: longest Runge-Kutta step. Accuracy: the derived loops' poles are 10 rad/s at most by
default, so h·ω ≤ 0.05 and RK4's local error (h·ω)⁵/120 is below 3e-9 of the state's
scale; a faster loop samples faster, and its period bounds the step."""
MAX_CONTROL_SAMPLES = 2_000_000
"""Bound on the instants a run visits (loop samples plus output samples)."""
V_MIN = 1e-3
"""m/s: below this speed the lateral loop cannot steer (β_ref = heading set-point)."""
_TIME_TOL = 1e-9  # s: instants closer than this are one instant


@dataclass(frozen=True)
class ControlledRun:
    result: SimulationResult
    trace: ControlTrace


def stiff_rate(model: TrackedModel) -> float:
    """Largest decay rate (1/s) of the regularised resistances in the sprocket dynamics: the
    spectral radius of ``M⁻¹ D`` with ``D = ∂(−θ)/∂α̇`` at the steepest point of
    ``tanh(u/ε)`` (slope 1/ε): ``D = diag(W_ti r(1−s_i))/ε + F_D/(r ε) a aᵀ + M_p/ε b bᵀ``
    (eq. 4.19, consistent variant; the published one has no such terms)."""
    p, eps = model.params, model.smooth_eps
    if model.variant == "published" or eps == 0:
        return 0.0
    a = 0.5 * p.r * np.array([1 - p.s1, 1 - p.s2])
    b = p.r * np.array([-(1 - p.s1), 1 - p.s2]) / p.H
    D = (
        np.diag([p.W_t1 * 2 * a[0], p.W_t2 * 2 * a[1]]) / eps
        + p.F_D / (p.r * eps) * np.outer(a, a)
        + p.M_p / eps * np.outer(b, b)
    )
    M = np.asarray(model.mass_matrix(0.0), dtype=float)
    return float(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(M, D)))))


def set_point_at(spec: TorqueSpec, t: float) -> float:
    """A set-point (number or motion function of ``time``) at one instant."""
    return _scalar(spec)(t)


def _scalar(spec: TorqueSpec) -> Callable[[float], float]:
    if isinstance(spec, str):
        from app.core.motion import compile_expression

        return compile_expression(spec).at
    if callable(spec):
        return lambda t: float(np.asarray(spec(np.array([t])), dtype=float).reshape(-1)[0])
    value = float(spec)
    return lambda t: value


def _rhs(model: TrackedModel) -> tuple[Callable[[float, list[float]], list[float]], list[float]]:
    """The forward run's right-hand side (:func:`~app.core.tracked.forward_rhs.state_rates`,
    the same equations as the open-loop run) under the held torques, and the two-element
    list that holds them."""
    held = [0.0, 0.0]
    return state_rates(model, lambda t, y: (held[0], held[1])), held


def _rk4(f, y: list[float], h: float, n: int) -> list[float]:
    """``n`` classical Runge-Kutta steps of ``h`` on floats (the torques are held)."""
    half, sixth = 0.5 * h, h / 6.0
    for _ in range(n):
        k1 = f(0.0, y)
        k2 = f(0.0, [a + half * b for a, b in zip(y, k1, strict=True)])
        k3 = f(0.0, [a + half * b for a, b in zip(y, k2, strict=True)])
        k4 = f(0.0, [a + h * b for a, b in zip(y, k3, strict=True)])
        y = [
            a + sixth * (b1 + 2.0 * (b2 + b3) + b4)
            for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True)
        ]
    return y


def _instants(t_out: np.ndarray, periods: list[float], extra: list[float]):
    """All instants of the run (sorted, merged within ``_TIME_TOL``), the output samples'
    indices in it and a tick mask per period."""
    t_end = float(t_out[-1])
    counts = [math.floor(t_end / T + 1e-9) + 1 for T in periods]
    count = t_out.size + sum(counts)
    if count > MAX_CONTROL_SAMPLES:  # checked before anything that size is made
        raise FieldError(
            ("controller", "period"),
            f"controller.period: {count} samples in {t_end:g} s exceed the bound of "
            f"{MAX_CONTROL_SAMPLES}: lengthen the period or shorten t_end",
        )
    ticks = [np.arange(n) * T for n, T in zip(counts, periods, strict=True)]
    allt = np.sort(np.concatenate([t_out, *ticks, [e for e in extra if 0 < e < t_end]]))
    keep = np.concatenate([[True], np.diff(allt) > _TIME_TOL])
    allt = allt[keep]

    def where(times: np.ndarray) -> np.ndarray:
        i = np.clip(np.searchsorted(allt, times - _TIME_TOL), 0, allt.size - 1)
        return i

    masks = []
    for k in ticks:
        m = np.zeros(allt.size, dtype=bool)
        m[where(k)] = True
        masks.append(m)
    return allt, where(t_out), masks


@dataclass
class _Loop:
    cfg: PIDConfig
    signal: str
    state: PIDState = field(default_factory=pid_initial)
    rng: np.random.Generator | None = None
    u: float = 0.0
    u_unsat: float = 0.0

    def __post_init__(self) -> None:
        self.rng = sensor_rng(self.cfg.sensor) if self.cfg.sensor.noise_std > 0 else None

    def read(self, y: np.ndarray, params) -> float:
        return measure(self.cfg.sensor, tracked_signal(self.signal, y, params), self.rng)

    def step(self, r: float, y_meas: float, ff: float = 0.0, limits=None) -> float:
        out, self.state = pid_step(self.cfg, self.state, r, y_meas, ff, limits)
        self.u, self.u_unsat = out.u, out.u_unsat
        return out.u


def _plants(model: TrackedModel, dist: TrackedDisturbance | None):
    if dist is None:
        return model, None
    p = model.params
    update = {k: v for k, v in (("s1", dist.s1), ("s2", dist.s2)) if v is not None}
    first = TrackedModel(
        p.model_copy(update=update), model.variant, model.slope_form, model.smooth_eps
    )
    if dist.pull_step == 0:
        return first, None
    second = TrackedModel(
        first.params.model_copy(update={"P_u": p.P_u + dist.pull_step}),
        model.variant,
        model.slope_form,
        model.smooth_eps,
    )
    return first, second


def _feedforward(model: TrackedModel) -> Callable[[float], float]:
    """Common torque holding the speed ``v`` steady on the nominal plant, straight ahead
    (eq. 4.20 at α̈ = 0, β̇ = 0; the exact resistance signs make it piecewise constant)."""
    p = model.params
    rho = p.r * np.array([1 - p.s1, 1 - p.s2])
    value = {}
    for sign in (-1.0, 0.0, 1.0):
        inv = model.inverse_dynamics(sign * 1e-3 / rho, np.zeros(2), 0.0)
        value[sign] = float(np.mean(inv.M_n))
    return lambda v: value[float(np.sign(v))]


class _Command:
    """The controller as sampled: the loops' states and the torques it holds."""

    def __init__(self, model, ctl: TrackedController, torques, replay=None) -> None:
        gains = derive_gains(model, ctl)
        self.ctl, self.gains, self.replay = ctl, gains, replay
        self.speed_on, self.heading_on = ctl.speed_control, ctl.heading_hold
        self.lateral_on = ctl.heading_hold and ctl.lateral_hold
        self.loops: dict[str, _Loop] = {}
        if self.lateral_on:
            self.loops["lateral"] = _Loop(gains.lateral, "lateral")
        if self.heading_on:
            self.loops["heading"] = _Loop(gains.heading, "beta")
        if self.speed_on:
            self.loops["speed"] = _Loop(gains.speed, ctl.speed_signal)
        self.speed_ref, self.lateral_ref, self.heading_ref = (
            _scalar(x) for x in (ctl.speed, ctl.lateral, ctl.heading)
        )
        self.tau = (_scalar(torques[0]), _scalar(torques[1]))
        self.ff = _feedforward(model)
        self.lim = ctl.torque_limit
        self.c = self.c_un = self.d = self.d_un = 0.0  # closed-loop common / differential
        self.c_open = self.d_open = 0.0  # the open-loop torques' parts
        self.u_lat = self.beta_ref = 0.0
        self.M: tuple[float, float] = (0.0, 0.0)
        self.asked: tuple[float, float] = (0.0, 0.0)
        steps = {"lateral": self._lateral, "heading": self._heading, "speed": self._speed}
        self._steps = [steps[name] for name in self.loops]
        self.samples = 0

    @property
    def periods(self) -> list[float]:
        """The loops' periods and, last, the command's (the fastest loop's)."""
        own = [lp.cfg.period for lp in self.loops.values()]
        return [*own, min(own, default=self.ctl.period)]

    def _lateral(self, t, y, params) -> None:
        lp = self.loops["lateral"]
        self.u_lat = lp.step(self.lateral_ref(t), lp.read(y, params))

    def _heading(self, t, y, params) -> None:
        ctl, lp = self.ctl, self.loops["heading"]
        base = self.heading_ref(t)
        beta_r = base
        V = tracked_signal("V_C", y, params)
        if self.lateral_on and abs(V) > V_MIN:
            top = math.sin(ctl.max_heading)
            beta_r += math.asin(max(-top, min(top, self.u_lat / V)))  # u = V sin β
        self.beta_ref = max(base - ctl.max_heading, min(base + ctl.max_heading, beta_r))
        room = self.lim if self.speed_on else max(0.0, self.lim - abs(self.c_open))
        self.d = lp.step(self.beta_ref, lp.read(y, params), 0.0, (-room, room))
        self.d_un = lp.u_unsat

    def _speed(self, t, y, params) -> None:
        lp = self.loops["speed"]
        v_r = self.speed_ref(t)
        room = max(0.0, self.lim - abs(self.d))
        self.c = lp.step(v_r, lp.read(y, params), self.ff(v_r), (-room, room))
        self.c_un = lp.u_unsat

    def sample(self, t: float, y, params, due: list[bool], command: bool) -> None:
        """Sample the loops that are due at ``t`` (``due`` in the order of ``loops``) and
        update the held torques."""
        if self.replay is not None:  # the open loop: the recorded command, no feedback
            if command:
                self.M = self.asked = self.replay(t)
                self.beta_ref = self.heading_ref(t)
            return
        if command:
            t1, t2 = self.tau[0](t), self.tau[1](t)
            self.c_open, self.d_open = 0.5 * (t1 + t2), 0.5 * (t2 - t1)
        for fn, now in zip(self._steps, due, strict=True):
            if now:
                self.samples += 1
                fn(t, y, params)
        if command:
            c, c_un = (self.c, self.c_un) if self.speed_on else (self.c_open, self.c_open)
            d, d_un = self.d_open + self.d, self.d_open + self.d_un
            lim = self.lim
            self.asked = (c_un - d_un, c_un + d_un)
            self.M = (max(-lim, min(lim, c - d)), max(-lim, min(lim, c + d)))


def _replay(times: np.ndarray, M: np.ndarray) -> Callable[[float], tuple[float, float]]:
    """The recorded command held at ``t``: the last one at or before it (Python floats: the
    right-hand side's arithmetic stays on floats)."""
    at_times = (np.asarray(times, dtype=float) - _TIME_TOL).tolist()
    values = [(float(a), float(b)) for a, b in np.asarray(M, dtype=float)]

    def at(t: float) -> tuple[float, float]:
        return values[max(bisect.bisect_right(at_times, t) - 1, 0)]

    return at


def simulate_controlled(
    model: TrackedModel,
    controller: TrackedController,
    *,
    torques: tuple[TorqueSpec, TorqueSpec] = (0.0, 0.0),
    t_end: float,
    dt: float,
    initial: InitialState | None = None,
    disturbance: TrackedDisturbance | None = None,
    feedback: bool = True,
    max_samples: int = MAX_SAMPLES,
    max_track_speed: float = MAX_TRACK_SPEED,
    timeout_s: float | None = None,
) -> ControlledRun:
    """Run ``model`` under ``controller`` (module docstring). ``torques``: the open-loop
    torques whose common part drives the robot when ``speed_control`` is off. ``model`` is the
    design the gains and the feed-forward are derived from; ``disturbance`` changes the plant
    only. ``feedback=False`` is the open loop: the torques of the closed loop on the
    undisturbed design, played back without feedback on the disturbed plant."""
    common = dict(
        t_end=t_end,
        dt=dt,
        initial=initial,
        max_samples=max_samples,
        max_track_speed=max_track_speed,
    )
    replay = None
    if not feedback:
        deadline = None if timeout_s is None else _time.monotonic() + timeout_s
        nominal = _run(
            model, model, None, _Command(model, controller, torques), timeout_s=timeout_s, **common
        )
        replay = _replay(nominal.command_t, nominal.command_M)
        if deadline is not None:
            timeout_s = max(1e-3, deadline - _time.monotonic())
    plant, after = _plants(model, disturbance)
    step_time = disturbance.pull_step_time if after is not None else math.inf
    cmd = _Command(model, controller, torques, replay)
    run = _run(plant, after, step_time, cmd, timeout_s=timeout_s, **common)
    return run.controlled(feedback)


@dataclass
class _Run:
    result: SimulationResult
    cmd: _Command
    refs: np.ndarray
    meas: np.ndarray
    asked: np.ndarray
    command_t: np.ndarray
    command_M: np.ndarray
    command_asked: np.ndarray

    def controlled(self, feedback: bool) -> ControlledRun:
        cmd, lim = self.cmd, self.cmd.lim
        on = (
            cmd.ctl.speed_control,
            cmd.ctl.heading_hold,
            cmd.ctl.heading_hold and cmd.ctl.lateral_hold,
        )
        series = [
            (self.refs[:, i] if on[i] else None, self.meas[:, i] if on[i] else None)
            for i in range(3)
        ]
        trace = ControlTrace(
            t=self.result.t,
            speed_ref=series[0][0],
            speed=series[0][1],
            beta_ref=series[1][0],
            beta=series[1][1],
            lateral_ref=series[2][0],
            lateral=series[2][1],
            M_n1_asked=self.asked[:, 0],
            M_n2_asked=self.asked[:, 1],
            saturated=np.any(np.abs(self.asked) > lim * (1 + 1e-12), axis=1),
            torque_limit=lim,
            saturation=saturation_events(self.command_t, self.command_asked, lim),
            gains=cmd.gains,
            feedback=feedback,
            samples=cmd.samples,
        )
        return ControlledRun(result=self.result, trace=trace)


def _observe(cmd: _Command, t: float, y: np.ndarray, params) -> tuple[list, list]:
    """Set-points and measured values (speed, β, lateral) at an output sample; a loop that
    is off observes nothing (NaN)."""
    ctl = cmd.ctl
    nan = math.nan
    refs = [
        cmd.speed_ref(t) if ctl.speed_control else nan,
        cmd.beta_ref if ctl.heading_hold else nan,
        cmd.lateral_ref(t) if cmd.lateral_on else nan,
    ]
    meas = [
        tracked_signal(ctl.speed_signal, y, params) if ctl.speed_control else nan,
        y[3],
        y[0],
    ]
    return refs, meas


def _run(
    plant,
    after,
    step_time,
    cmd: _Command,
    *,
    t_end,
    dt,
    initial,
    max_samples,
    max_track_speed,
    timeout_s,
) -> _Run:
    t_out, warnings = _grid(t_end, dt, max_samples)
    step_time = math.inf if step_time is None else step_time
    periods = cmd.periods
    allt, out_idx, masks = _instants(t_out, periods, [step_time])
    due_at = [m.tolist() for m in masks[:-1]]
    command_tick = masks[-1].tolist()
    initial = initial or InitialState()
    y = [*(float(getattr(initial, k)) for k in InitialState.model_fields), 0.0]
    p0 = plant.params
    rho = np.array([p0.r * (1 - p0.s1), p0.r * (1 - p0.s2)])
    (f, held), params = _rhs(plant), p0
    rate = max(stiff_rate(plant), stiff_rate(after) if after is not None else 0.0)
    h_max = MAX_STEP if rate == 0 else min(MAX_STEP, 2.5 / rate)
    deadline = None if timeout_s is None else _time.monotonic() + timeout_s

    n_out = t_out.size
    Y = np.empty((9, n_out))
    applied, asked = np.empty((n_out, 2)), np.empty((n_out, 2))
    refs, meas = np.empty((n_out, 3)), np.empty((n_out, 3))
    out_of = np.full(allt.size, -1)
    out_of[out_idx] = np.arange(n_out)
    ticks = np.flatnonzero(command_tick)
    cmd_M, cmd_asked = np.empty((ticks.size, 2)), np.empty((ticks.size, 2))
    i_cmd = 0
    for k in range(allt.size):
        t = float(allt[k])
        if after is not None and params is p0 and t >= step_time - _TIME_TOL:
            (f, held), params = _rhs(after), after.params
        cmd.sample(t, y, params, [d[k] for d in due_at], command_tick[k])
        if command_tick[k]:
            cmd_M[i_cmd], cmd_asked[i_cmd] = cmd.M, cmd.asked
            i_cmd += 1
        j = out_of[k]
        if j >= 0:
            Y[:, j], applied[j], asked[j] = y, cmd.M, cmd.asked
            refs[j], meas[j] = _observe(cmd, t, y, params)
        if k + 1 == allt.size:
            break
        h = float(allt[k + 1]) - t
        n = max(1, math.ceil(h / h_max - 1e-9))
        held[0], held[1] = cmd.M
        y = _rk4(f, y, h / n, n)
        _check(y, rho, float(allt[k + 1]), max_track_speed)
        if deadline is not None and k % 256 == 0 and _time.monotonic() > deadline:
            raise SimulationTimeout(
                f"simulation exceeded its time budget of {timeout_s:g} s at t = {t:.6g} s"
            )
    result = _result(plant, after, step_time, t_out, Y, applied, warnings)
    return _Run(result, cmd, refs, meas, asked, allt[ticks], cmd_M, cmd_asked)


def _check(y: list[float], rho: np.ndarray, t: float, bound: float) -> None:
    if not all(math.isfinite(v) for v in y):
        raise SimulationDiverged(f"at t = {t:.6g} s the state became non-finite")
    v1, v2 = rho[0] * y[6], rho[1] * y[7]
    if max(abs(v1), abs(v2)) > bound:
        raise SimulationDiverged(
            f"at t = {t:.6g} s the track ground speeds reached [{v1:.4g}, {v2:.4g}] m/s, "
            f"beyond the bound of {bound:g} m/s"
        )


def _result(plant, plant_after, step_time, t, Y, applied, warnings) -> SimulationResult:
    acc = np.asarray(plant.accelerations(Y[6:8].T, Y[3], applied), dtype=float)
    if plant_after is not None:
        late = t >= step_time - _TIME_TOL
        acc[late] = plant_after.accelerations(Y[6:8, late].T, Y[3, late], applied[late])
    return SimulationResult.from_states(plant, t, Y, applied, acc, plant.slope_form, warnings)
