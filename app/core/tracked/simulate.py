"""Forward dynamics of the tracked robot and motion-profile runs (paper section 8, Fig. 11).

Two modes, exactly one per call:

* **Torques** (forward dynamics): the sprocket torques ``M_n1``, ``M_n2`` are given as
  numbers, motion-function strings of ``time`` (``app.core.motion``) or callables
  ``f(t_array) -> array``.  The state ``(x_C, y_C, z_C, β, α1, α2, α̇1, α̇2, s_C)`` is
  integrated with ODEPACK's ``LSODA``, ``rtol = 1e-10``, ``atol = 1e-12`` (see "Integrator"
  below).  ``ë`` comes from Maggi's equations 4.20 and the pose rates from eq. 3.2
  (honouring ``model.slope_form``), both by the pure-float right-hand side of
  :mod:`.forward_rhs` (the same numbers as ``TrackedModel.accelerations`` and
  ``body_velocities``, which give the sampled results).  The integration is restarted at
  every instant where a torque function switches (``MotionFunction.discontinuities``, an
  optional ``discontinuities(t_lo, t_hi)`` method of a callable, or ``breakpoints``), and
  within a segment the torques are evaluated strictly inside it, so a switch never falls
  inside a solver step.
* **Profile** (inverse dynamics, the structure of Fig. 11): the sprocket kinematics come
  from the profile (``profile_track_motion``), the heading from eq. 3.2 exactly
  (``β = β0 + (r(1−s2)α2 − r(1−s1)α1)/H``), the position of C from integrating eq. 3.2
  (composite 8-point Gauss-Legendre quadrature on sub-intervals split at the profile's
  knots and short enough that β changes by at most 0.1 rad in one: relative error
  ≈ 1e-13), and the torques from ``TrackedModel.inverse_dynamics``, vectorized.  At the
  instants where the profile's acceleration jumps the torques are those of the phase that
  starts there; after the profile ends the robot rests and the torques are the static
  ones of the inverse dynamics (e.g. ``½ P_u r (1 − s)`` per track against the pull).

Output is sampled on ``n = round(t_end/dt) + 1`` equally spaced instants from 0 to ``t_end``
inclusive (``np.linspace``; if ``t_end`` is not a multiple of ``dt`` the step is adjusted and
a warning says so).  ``t_end`` is 0 (one sample) or at least ``MIN_T_END`` (1 µs, the floor
of ``dt`` too): LSODA's first-step heuristic divides by ``tol·t_out²``, which overflows to
infinity for an interval below ≈ 1e-150 s and gives a zero first step, after which the
solver steps in place until the wall-clock budget runs out.  For the same reason a segment
between two switching instants shorter than ``MIN_SEGMENT`` is not integrated (the state
carries over; nothing can change in it by more than rounding).

Along the pipe.  The plane of the equations is the pipe's: its up-slope direction at β = 0 is
the pipe axis, x_C the lateral coordinate.  ``v_s = V cos β`` (V = (v1 + v2)/2, signed) is
C's velocity along the axis, ``s_C`` its integral (an extra state of the ODE; for a profile
the same quadrature as x, y, z) and ``a_s`` = dv_s/dt from the sprocket accelerations at the
samples.  With the corrected slope form ``y_C = s_C cos γ`` and ``z_C = s_C sin γ`` exactly;
the printed eq. 3.2 has ``ż = V sin γ`` without cos β (docs/derivations.md, D1).

Integrator.  LSODA (Adams for non-stiff, BDF for stiff stretches, switched automatically)
rather than DOP853: ``TrackedModel.accelerations`` regularises the signs of the Coulomb-type
resistances (W_t, F_D, M_p, consistent variant) as ``tanh(u/ε)``, ε = 0.01 rad/s, which
makes the ODE stiff (eigenvalues ≈ W_t r / (ε I) ≈ 10³-10⁴ 1/s) whenever a track speed or
β̇ is near zero, e.g. a torque below the rolling resistance (the robot creeps at
``α̇ = ε atanh(M_n / (W_t r (1 − s)))``).  Measured on such runs (10 s, W_t = 2 N),
DOP853 took 4-10 s (120 s with ε = 0.001), LSODA 0.2 s; on smooth runs both reproduce closed forms to ~1e-15
and energy balances/round trips to 1e-11, and LSODA needs fewer right-hand-side
evaluations.  ``METHOD`` holds the choice.  Each stretch between torque switches runs through
``scipy.integrate.odeint`` (LSODA in one compiled call, states at the output instants, no
Python work per step, unlike ``solve_ivp``); a stretch that diverges or
fails there is integrated again by ``solve_ivp`` (LSODA, the speed bound as a terminal
event), which says where and why.

Divergence.  The model has no motor speed limit and, with the paper's constant forces, no
velocity-dependent resistance, so an excessive torque accelerates the robot without bound.
A run whose track ground speed ``|r (1 − s_i) α̇_i|`` exceeds ``MAX_TRACK_SPEED`` (100 m/s,
far beyond any tracked vehicle, let alone a pipe-inspection robot), whose state becomes
non-finite, or whose solver fails, raises ``SimulationDiverged`` naming the time and the
quantity.
"""

from __future__ import annotations

import math
import numbers
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numpy as np
from pydantic import BaseModel, ConfigDict
from scipy.integrate import odeint, solve_ivp

from app.core.errors import FieldError
from app.core.fields import si_field
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.forward_rhs import TorquePair, state_rates
from app.core.tracked.kinematics import body_velocities
from app.core.tracked.profiles import (
    ArcProfile,
    StraightProfile,
    TurnProfile,
    profile_duration,
    profile_ground_motion,
    profile_knots,
    profile_track_motion,
)

__all__ = [
    "MAX_SAMPLES",
    "MIN_T_END",
    "MAX_TRACK_SPEED",
    "METHOD",
    "RTOL",
    "ATOL",
    "InitialState",
    "SimulationDiverged",
    "SimulationResult",
    "SimulationTimeout",
    "TorqueSpec",
    "simulate",
]

MAX_SAMPLES = 200_000
MAX_TRACK_SPEED = 100.0
"""m/s: bound on the track ground speeds; beyond it a run counts as diverged."""
MIN_T_END = 1e-6
"""s: shortest run (the floor of ``dt`` too); 0 gives the initial state alone."""
MIN_SEGMENT = 1e-12
"""s: shortest stretch between two torque switches that is integrated."""
METHOD = "LSODA"
RTOL = 1e-10
ATOL = 1e-12
_MXSTEP = 2**31 - 1  # no step-count limit per output interval: the deadline bounds a run
_ODEINT_OK = "Integration successful."

TorqueSpec = float | str | Callable[[np.ndarray], np.ndarray]

_POS = 1e6  # m, bound of the initial position
_ANG = 1e6  # rad, bound of the initial angles
_SPD = 1e5  # rad/s, bound of the initial sprocket speeds (MAX_TRACK_SPEED is checked too)


class InitialState(BaseModel):
    """State at t = 0.  A profile run starts at rest: α̇1 = α̇2 = 0."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    x_C: float = si_field(0.0, "x coordinate of point C.", "m", ge=-_POS, le=_POS)
    y_C: float = si_field(0.0, "y coordinate of point C.", "m", ge=-_POS, le=_POS)
    z_C: float = si_field(0.0, "z coordinate of point C.", "m", ge=-_POS, le=_POS)
    beta: float = si_field(0.0, "Heading angle β (positive towards x).", "rad", ge=-_ANG, le=_ANG)
    alpha1: float = si_field(0.0, "Angle of sprocket 1.", "rad", ge=-_ANG, le=_ANG)
    alpha2: float = si_field(0.0, "Angle of sprocket 2.", "rad", ge=-_ANG, le=_ANG)
    alpha_dot1: float = si_field(0.0, "Angular velocity of sprocket 1.", "rad/s", ge=-_SPD, le=_SPD)
    alpha_dot2: float = si_field(0.0, "Angular velocity of sprocket 2.", "rad/s", ge=-_SPD, le=_SPD)


class SimulationDiverged(RuntimeError):
    """The run left the model's range: non-finite state, runaway speed or solver failure."""


class SimulationTimeout(RuntimeError):
    """The run took longer than the wall-clock budget ``timeout_s``."""


@dataclass(frozen=True)
class SimulationResult:
    """Sampled run: arrays of shape (n,), SI units (s, m, rad, rad/s, m/s, N·m)."""

    t: np.ndarray
    x_C: np.ndarray  # lateral in the plane (towards track 1, the right track)
    y_C: np.ndarray
    z_C: np.ndarray
    beta: np.ndarray
    alpha1: np.ndarray
    alpha2: np.ndarray
    alpha_dot1: np.ndarray
    alpha_dot2: np.ndarray
    V_C: np.ndarray
    M_n1: np.ndarray
    M_n2: np.ndarray
    s_C: np.ndarray
    v_s: np.ndarray
    a_s: np.ndarray
    warnings: tuple[str, ...] = ()

    @classmethod
    def from_states(cls, model, t, Y, M_n: np.ndarray, acc: np.ndarray, slope_form, warnings):
        """The result of sampled states ``Y`` (9, n: x, y, z, β, α1, α2, α̇1, α̇2, s_C) under
        the torques ``M_n`` (n, 2) with the sprocket accelerations ``acc`` (n, 2)."""
        bv = body_velocities(model.params, Y[6], Y[7], Y[3], slope_form=slope_form)
        v_s, a_s = _along_axis(model, Y[6:8].T, acc, Y[3])
        return cls(
            t=t,
            x_C=Y[0],
            y_C=Y[1],
            z_C=Y[2],
            beta=Y[3],
            alpha1=Y[4],
            alpha2=Y[5],
            alpha_dot1=Y[6],
            alpha_dot2=Y[7],
            V_C=np.asarray(bv.V_C, dtype=float),
            M_n1=np.array(M_n[:, 0], dtype=float),
            M_n2=np.array(M_n[:, 1], dtype=float),
            s_C=Y[8],
            v_s=v_s,
            a_s=a_s,
            warnings=tuple(warnings),
        )

    def cut(self, n: int) -> SimulationResult:
        """The first ``n`` samples (a run stopped early)."""
        arrays = {f.name: getattr(self, f.name)[:n] for f in fields(self) if f.name != "warnings"}
        return SimulationResult(**arrays, warnings=self.warnings)

    def as_dict(self) -> dict[str, list[float] | list[str]]:
        out: dict[str, list[float] | list[str]] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = list(value) if f.name == "warnings" else np.asarray(value, float).tolist()
        return out


# --------------------------------------------------------------------------------------
# Torques.


@dataclass
class _Torque:
    fn: Callable[[np.ndarray], np.ndarray]
    label: str
    is_motion: bool = False
    constant: float | None = None

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        out = np.broadcast_to(np.asarray(self.fn(t), dtype=float), t.shape)
        if not np.all(np.isfinite(out)):
            bad = float(np.atleast_1d(t)[~np.isfinite(np.atleast_1d(out))][0])
            raise ValueError(f"torque {self.label} is not finite at t = {bad:.9g} s")
        return out

    def scalar(self) -> Callable[[float], float]:
        """The value at one time as a function of a float: a constant, a compiled motion
        function's scalar closure, or the callable on a one-element array."""
        if self.constant is not None:
            value = self.constant
            return lambda t: value
        if self.is_motion:
            return self.fn.at  # type: ignore[attr-defined]
        return lambda t: float(self(np.array([t]))[0])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, list[str]]:
        """Values on the output grid and, for motion functions, their warnings (parse
        warnings and the IF switches found on the grid)."""
        if self.is_motion:
            values, warnings = self.fn.evaluate(t)  # type: ignore[attr-defined]
            return np.array(values, dtype=float), [f"{self.label}: {w}" for w in warnings]
        return np.array(self(t), dtype=float), []


def _torque_pair(tau1: _Torque, tau2: _Torque) -> TorquePair:
    """Both torques at one time in one call (the right-hand side's hot path).  Open loop: the
    state is not read, and the last instant's pair is reused (LSODA evaluates the
    right-hand side twice per step at the same time, predictor and corrector)."""
    if tau1.constant is not None and tau2.constant is not None:
        both = (tau1.constant, tau2.constant)
        return lambda _t, _y: both
    f1, f2 = tau1.scalar(), tau2.scalar()
    same = tau1.fn is tau2.fn  # one motion function on both tracks (a straight run)
    last_t, last = math.nan, (0.0, 0.0)

    def pair(t: float, _y: Sequence[float]) -> tuple[float, float]:
        nonlocal last_t, last
        if t != last_t:
            if same:
                value = f1(t)
                last = (value, value)
            else:
                last = (f1(t), f2(t))
            last_t = t
        return last

    return pair


def _constant(value: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda t: np.full(np.shape(t), value)


def _torque(spec: TorqueSpec, label: str, t_end: float) -> tuple[_Torque, list[float]]:
    """Torque function and its switching instants in (0, t_end)."""
    if isinstance(spec, numbers.Real) and not isinstance(spec, bool):
        value = float(spec)
        if not math.isfinite(value):
            raise ValueError(f"torque {label} must be finite, got {value}")
        return _Torque(_constant(value), label, constant=value), []
    if isinstance(spec, str):
        from app.core.motion import compile_expression

        fn = compile_expression(spec)
        torque = _Torque(fn, label, is_motion=True)
    elif callable(spec):
        fn = spec
        torque = _Torque(fn, label)
    else:
        raise TypeError(f"torque {label} must be a number, a motion function or a callable")
    knots: list[float] = []
    disc = getattr(fn, "discontinuities", None)
    if callable(disc):
        knots = [float(k) for k in disc(0.0, t_end)]
    return torque, knots


# --------------------------------------------------------------------------------------
# Helpers.


def _grid(t_end: float, dt: float, max_samples: int) -> tuple[np.ndarray, list[str]]:
    if not (isinstance(dt, numbers.Real) and math.isfinite(dt) and dt > 0):
        raise FieldError(("dt",), f"dt: must be finite and > 0, got {dt!r}")
    if not (isinstance(t_end, numbers.Real) and math.isfinite(t_end) and t_end >= 0):
        raise FieldError(("t_end",), f"t_end: must be finite and >= 0, got {t_end!r}")
    if 0 < t_end < MIN_T_END:
        raise FieldError(("t_end",), f"t_end: must be 0 or at least {MIN_T_END:g} s, got {t_end!r}")
    steps = round(t_end / dt)
    if t_end > 0:
        steps = max(steps, 1)
    n = steps + 1
    if n > max_samples:
        raise FieldError(
            ("dt",),
            f"dt: t_end = {t_end:g} s with dt = {dt:g} s gives {n} output samples; at most "
            f"{max_samples} are allowed: increase dt or shorten t_end",
        )
    if steps == 0:
        return np.zeros(1), []
    t = np.linspace(0.0, float(t_end), n)
    warnings = []
    step = t_end / steps
    if abs(step - dt) > 1e-9 * dt:
        warnings.append(
            f"t_end = {t_end:g} s is not a multiple of dt = {dt:g} s: output step adjusted "
            f"to {step:.9g} s"
        )
    return t, warnings


def _rho(model: TrackedModel) -> np.ndarray:
    p = model.params
    return np.array([p.r * (1 - p.s1), p.r * (1 - p.s2)])


def _check_initial_speed(model: TrackedModel, initial: InitialState, bound: float) -> None:
    v = _rho(model) * np.array([initial.alpha_dot1, initial.alpha_dot2])
    if np.max(np.abs(v)) > bound:
        raise ValueError(f"initial track speeds {v.tolist()} m/s exceed the bound of {bound:g} m/s")


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


# --------------------------------------------------------------------------------------


def simulate(
    model: TrackedModel,
    *,
    torques: tuple[TorqueSpec, TorqueSpec] | None = None,
    profile: StraightProfile | TurnProfile | ArcProfile | None = None,
    t_end: float | None = None,
    dt: float,
    initial: InitialState | None = None,
    max_samples: int = MAX_SAMPLES,
    breakpoints: Sequence[float] = (),
    max_track_speed: float = MAX_TRACK_SPEED,
    timeout_s: float | None = None,
) -> SimulationResult:
    """Run the robot under ``torques`` (forward dynamics) or along ``profile``.

    ``t_end`` is required with torques; with a profile it defaults to the profile's
    duration (longer: the robot rests at the end; shorter: the profile is cut, with a
    warning).  ``breakpoints``: extra instants where callable torques switch.
    ``timeout_s``: wall-clock budget (``SimulationTimeout`` when exceeded).

    Raises ``ValueError`` for bad inputs (including too many samples),
    ``SimulationDiverged`` when the run blows up, and the motion module's errors for bad
    torque expressions.
    """
    if (torques is None) == (profile is None):
        raise ValueError("give exactly one of 'torques' or 'profile'")
    initial = initial if initial is not None else InitialState()
    if not (math.isfinite(max_track_speed) and max_track_speed > 0):
        raise ValueError("max_track_speed must be finite and > 0")
    _check_initial_speed(model, initial, max_track_speed)
    if profile is not None:
        return _simulate_profile(model, profile, t_end, dt, initial, max_samples)
    if t_end is None:
        raise ValueError("t_end is required when simulating under torques")
    if len(torques) != 2:
        raise ValueError("torques must be a pair (M_n1, M_n2)")
    return _simulate_torques(
        model,
        torques,
        t_end,
        dt,
        initial,
        max_samples,
        breakpoints,
        max_track_speed,
        timeout_s,
    )


class _Blowup(Exception):
    def __init__(self, t: float, what: str) -> None:
        super().__init__(what)
        self.t = t
        self.what = what


class _Segment:
    """Integration of the forward run between two torque switches (module docstring,
    "Integrator").

    ``fast``: ODEPACK's LSODA through ``odeint``, the whole stretch in one compiled call
    (no Python work per step), giving the state at ``times``; ``None`` when the run leaves
    the model's range or the solver fails.  ``traced``: the same LSODA through
    ``solve_ivp`` with the speed bound as a terminal event, which locates where the run
    diverged and raises ``SimulationDiverged`` saying so.  Torques are evaluated strictly
    inside the stretch (``times[0] < t < times[-1]``).
    """

    def __init__(
        self,
        rates: Callable[[float, Sequence[float]], list[float]],
        rho: np.ndarray,
        max_track_speed: float,
        deadline: float | None,
        timeout_s: float | None,
    ) -> None:
        self.rates, self.rho, self.bound = rates, rho, max_track_speed
        self.deadline, self.timeout_s = deadline, timeout_s

    def _rhs(self, a: float, b: float, guard_speed: bool) -> Callable[[float, np.ndarray], list]:
        rates, deadline, timeout_s = self.rates, self.deadline, self.timeout_s
        lo, hi = float(np.nextafter(a, b)), float(np.nextafter(b, a))
        # the fast path hands a run near the speed bound to the traced one, which decides
        lim1, lim2 = (float(lim) for lim in self.bound / self.rho)
        monotonic, isfinite = _time.monotonic, math.isfinite

        def rhs(t: float, y: np.ndarray) -> list[float]:
            if deadline is not None and monotonic() > deadline:
                raise SimulationTimeout(
                    f"simulation exceeded its time budget of {timeout_s:g} s at t = {t:.6g} s"
                )
            ys = y.tolist()
            if not isfinite(sum(ys)):  # a NaN or an infinity anywhere in the state
                raise _Blowup(t, "the state became non-finite")
            if guard_speed and (abs(ys[6]) > lim1 or abs(ys[7]) > lim2):
                raise _Blowup(t, "the track speed bound was crossed")
            out = rates(t if lo <= t <= hi else (lo if t < lo else hi), ys)
            if not isfinite(out[6] + out[7]):
                raise _Blowup(
                    t, f"the sprocket accelerations became non-finite ({[out[6], out[7]]})"
                )
            return out

        return rhs

    def fast(self, state: np.ndarray, times: np.ndarray) -> np.ndarray | None:
        """States at ``times`` (rows), or ``None`` (class docstring)."""
        rhs = self._rhs(times[0], times[-1], guard_speed=True)
        try:
            rows, info = odeint(
                rhs,
                state,
                times,
                rtol=RTOL,
                atol=ATOL,
                tcrit=times[-1:],
                mxstep=_MXSTEP,
                full_output=True,
                tfirst=True,
            )
        except _Blowup:
            return None
        if info["message"] != _ODEINT_OK or not np.all(np.isfinite(rows)):
            return None
        return rows

    def traced(self, state: np.ndarray, times: np.ndarray) -> np.ndarray:
        """States at ``times`` by ``solve_ivp``; raises ``SimulationDiverged`` where the run
        blows up, outruns the speed bound or the solver fails."""
        rho, bound = self.rho, self.bound

        def speed_event(_t: float, y: np.ndarray) -> float:
            return bound - max(abs(rho[0] * y[6]), abs(rho[1] * y[7]))

        speed_event.terminal = True  # type: ignore[attr-defined]
        speed_event.direction = -1  # type: ignore[attr-defined]
        a, b = float(times[0]), float(times[-1])
        try:
            sol = solve_ivp(
                self._rhs(a, b, guard_speed=False),
                (a, b),
                state,
                method=METHOD,
                rtol=RTOL,
                atol=ATOL,
                dense_output=True,
                events=speed_event,
            )
        except _Blowup as exc:
            raise SimulationDiverged(f"at t = {exc.t:.6g} s {exc.what}") from None
        if sol.status == 1:  # the speed event fired
            te = float(sol.t_events[0][0])
            v = rho * sol.y_events[0][0][6:8]
            raise SimulationDiverged(
                f"at t = {te:.6g} s the track ground speeds reached "
                f"[{v[0]:.4g}, {v[1]:.4g}] m/s, beyond the bound of {bound:g} m/s "
                "(the model has no motor speed limit: the torques are far too large)"
            )
        if sol.status != 0:
            raise SimulationDiverged(
                f"at t = {float(sol.t[-1]):.6g} s the ODE solver failed: {sol.message}"
            )
        rows = sol.sol(times).T
        rows[-1] = sol.y[:, -1]
        return rows


def _simulate_torques(
    model: TrackedModel,
    torques: tuple[TorqueSpec, TorqueSpec],
    t_end: float,
    dt: float,
    initial: InitialState,
    max_samples: int,
    breakpoints: Sequence[float],
    max_track_speed: float,
    timeout_s: float | None,
) -> SimulationResult:
    t_out, warnings = _grid(t_end, dt, max_samples)
    t_end = float(t_out[-1])
    tau1, k1 = _torque(torques[0], "M_n1", t_end)
    tau2, k2 = _torque(torques[1], "M_n2", t_end)
    extra = [float(b) for b in breakpoints]
    if not all(math.isfinite(b) for b in extra):
        raise ValueError("breakpoints must be finite")
    edges = sorted({0.0, t_end, *(k for k in (*k1, *k2, *extra) if 0.0 < k < t_end)})

    rho = _rho(model)
    slope_form = model.slope_form
    deadline = None if timeout_s is None else _time.monotonic() + timeout_s
    rates = state_rates(model, _torque_pair(tau1, tau2))
    state = np.array(
        [
            initial.x_C,
            initial.y_C,
            initial.z_C,
            initial.beta,
            initial.alpha1,
            initial.alpha2,
            initial.alpha_dot1,
            initial.alpha_dot2,
            0.0,  # s_C: along the pipe axis, from the start
        ],
        dtype=float,
    )
    Y = np.empty((9, t_out.size))
    Y[:, 0] = state

    segment = _Segment(rates, rho, max_track_speed, deadline, timeout_s)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b - a < MIN_SEGMENT:  # too short to integrate (module docstring)
            Y[:, (t_out > a) & (t_out <= b)] = state[:, None]
            continue
        inside = np.flatnonzero((t_out > a) & (t_out < b))
        times = np.concatenate(([a], t_out[inside], [b]))
        rows = segment.fast(state, times)
        if rows is None:  # diverging or failing: retrace with solve_ivp, which says why
            rows = segment.traced(state, times)
        Y[:, inside] = rows[1:-1].T
        state = rows[-1].copy()
        Y[:, t_out == b] = state[:, None]
        if not np.all(np.isfinite(state)):
            raise SimulationDiverged(f"at t = {b:.6g} s the state became non-finite")

    if not np.all(np.isfinite(Y)):
        raise SimulationDiverged("the sampled state is non-finite")
    M_n1, w1 = tau1.sample(t_out)
    M_n2, w2 = tau2.sample(t_out)
    warnings += w1 + w2
    M_n = np.stack([M_n1, M_n2], axis=-1)
    acc = np.asarray(model.accelerations(alpha_dot=Y[6:8].T, beta=Y[3], M_n=M_n), dtype=float)
    return SimulationResult.from_states(model, t_out, Y, M_n, acc, slope_form, warnings)


def _along_axis(
    model: TrackedModel, alpha_dot: np.ndarray, alpha_ddot: np.ndarray, beta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``v_s = V cos β`` and ``a_s = V̇ cos β − V β̇ sin β`` (module docstring) from the
    sprocket rates and accelerations ``(n, 2)``, β̇ by eq. 3.2."""
    v = alpha_dot * _rho(model)
    V = 0.5 * (v[:, 0] + v[:, 1])
    beta_dot = (v[:, 1] - v[:, 0]) / model.params.H
    a = alpha_ddot * _rho(model)
    V_dot = 0.5 * (a[:, 0] + a[:, 1])
    return V * np.cos(beta), V_dot * np.cos(beta) - V * beta_dot * np.sin(beta)


def _simulate_profile(
    model: TrackedModel,
    profile: StraightProfile | TurnProfile | ArcProfile,
    t_end: float | None,
    dt: float,
    initial: InitialState,
    max_samples: int,
) -> SimulationResult:
    if initial.alpha_dot1 != 0 or initial.alpha_dot2 != 0:
        raise ValueError("a profile run starts at rest: initial alpha_dot1/alpha_dot2 must be 0")
    p = model.params
    duration = profile_duration(profile)
    warnings: list[str] = []
    if t_end is None:
        t_end = duration
    elif t_end < duration * (1 - 1e-12):
        warnings.append(
            f"t_end = {t_end:g} s is shorter than the profile ({duration:.6g} s): the profile "
            "is cut at t_end"
        )
    t, grid_warnings = _grid(t_end, dt, max_samples)
    warnings += grid_warnings
    tm = profile_track_motion(p, profile, t)
    g = profile_ground_motion(profile, p.H, t)
    beta = initial.beta + g.B
    alpha = tm.alpha + np.array([initial.alpha1, initial.alpha2])
    x, y, z, s_C = _integrate_pose(model, profile, t, initial.beta)
    inv = model.inverse_dynamics(tm.alpha_dot, tm.alpha_ddot, beta)
    M_n = np.asarray(inv.M_n, dtype=float)
    if not np.all(np.isfinite(M_n)):
        raise SimulationDiverged("the inverse-dynamics torques are non-finite")
    bv = body_velocities(
        p, tm.alpha_dot[:, 0], tm.alpha_dot[:, 1], beta, slope_form=model.slope_form
    )
    v_s, a_s = _along_axis(model, tm.alpha_dot, tm.alpha_ddot, beta)
    return SimulationResult(
        t=t,
        x_C=initial.x_C + x,
        y_C=initial.y_C + y,
        z_C=initial.z_C + z,
        beta=beta,
        alpha1=alpha[:, 0],
        alpha2=alpha[:, 1],
        alpha_dot1=tm.alpha_dot[:, 0].copy(),
        alpha_dot2=tm.alpha_dot[:, 1].copy(),
        V_C=np.asarray(bv.V_C, dtype=float),
        M_n1=M_n[:, 0].copy(),
        M_n2=M_n[:, 1].copy(),
        s_C=s_C,
        v_s=v_s,
        a_s=a_s,
        warnings=tuple(warnings),
    )


_MAX_DBETA = 0.1  # rad: largest heading change within one quadrature sub-interval
_CHUNK = 16_384  # quadrature pieces evaluated at once


def _integrate_pose(
    model: TrackedModel,
    profile: StraightProfile | TurnProfile | ArcProfile,
    t: np.ndarray,
    beta0: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Displacement of C from t = 0 at the instants ``t`` by integrating eq. 3.2: x, y, z and
    s (along the pipe axis, rate V cos β).

    Composite Gauss-Legendre quadrature (8 nodes, exact for polynomials of degree 15) on
    the output intervals split at the profile's knots, where the integrand's derivatives
    jump.  Between knots V is linear and β quadratic in t, so ``V sin β`` etc. are
    polynomials in t times analytic functions of β; each interval is subdivided so that β
    changes by at most ``_MAX_DBETA`` in one piece (β is monotonic in a profile), which
    bounds the relative quadrature error by about ``_MAX_DBETA**8 / 8! ≈ 2.5e-13``.
    """
    p = model.params
    if t.size == 1:
        return np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1)
    t_end = float(t[-1])
    knots = [k for k in profile_knots(profile) if 0.0 < k < t_end]
    pts = np.union1d(t, knots)
    lengths = np.diff(pts)
    # After the profile's end the robot rests (V = 0): only earlier intervals contribute.
    active = np.flatnonzero(pts[:-1] < profile_duration(profile))
    dB = np.abs(np.diff(profile_ground_motion(profile, p.H, pts).B))[active]
    m = np.maximum(1, np.ceil(dB / _MAX_DBETA)).astype(np.int64)
    # Piece j of interval i: [pts[i] + L_i j/m_i, pts[i] + L_i (j+1)/m_i].
    idx = np.repeat(active, m)
    first = np.repeat(np.cumsum(m) - m, m)
    j = np.arange(idx.size) - first
    m_piece = np.repeat(m, m)
    per_interval = np.zeros((4, lengths.size))
    for lo in range(0, idx.size, _CHUNK):  # bounded memory for long, fine runs
        ii, jj = idx[lo : lo + _CHUNK], j[lo : lo + _CHUNK]
        mi = m_piece[lo : lo + _CHUNK]
        h = lengths[ii] / mi
        mid = pts[ii] + h * (jj + 0.5)
        nodes = mid[:, None] + 0.5 * h[:, None] * _GL_X[None, :]
        tm = profile_track_motion(p, profile, nodes)
        g = profile_ground_motion(profile, p.H, nodes)
        bv = body_velocities(
            p, tm.alpha_dot[..., 0], tm.alpha_dot[..., 1], beta0 + g.B, slope_form=model.slope_form
        )
        v_s = 0.5 * (tm.alpha_dot @ _rho(model)) * np.cos(beta0 + g.B)
        for k, rate in enumerate((bv.x_dot, bv.y_dot, bv.z_dot, v_s)):
            piece = 0.5 * h * (np.asarray(rate) @ _GL_W)
            per_interval[k] += np.bincount(ii, weights=piece, minlength=lengths.size)
    at = np.searchsorted(pts, t)
    out = []
    for k in range(4):
        cum = np.concatenate([[0.0], np.cumsum(per_interval[k])])
        out.append(cum[at])
    return out[0], out[1], out[2], out[3]
