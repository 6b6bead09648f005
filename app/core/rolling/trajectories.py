"""Trajectories of the SQR (paper section 3, Figs 13–15): constant motor speed, the square
path of the four motor functions, circular paths for a lateral tilt λ, and general runs
under four motion functions.

Every run returns a :class:`Trajectory`: the x–y path of the shell centre, the heading
(direction of travel), the speed, the shell's angular velocity and the motor torques over
time, plus the warnings of the motion functions.  Level ground, rolling friction eq. 19
(``T_f = T_c sgn ω + γ_v ω``, for the 3-D runs on the angular-velocity vector).

Which model runs what (see ``docs/derivations.md``, "Trajectories, 3-D model and walking"):

* ``constant`` — straight rolling: the planar rigorous model of :mod:`.dynamics`
  (``frame="shell"``: the leg motors turn the legs relative to the shell at the motor
  speed).  The motors reach the commanded speed with a bounded acceleration
  ``motor_accel`` (rad/s²); the legs start hanging, the robot at rest.
* ``square`` and ``motors`` — the four-motor cross rig of :mod:`.spatial`: the motor values
  are the speeds (rad/s) of the legs relative to the shell about four horizontal radial
  axes at 45°, 135°, 225° and 315°.
* ``circle`` — the pendulum rig of :mod:`.spatial`: the drive motor turns the legs'
  assembly about the shell's axle at ``omega`` (rad/s, relative to the shell), the tilt
  motor holds the lateral tilt λ.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.core.errors import FieldError
from app.core.motion import MotionFunction, compile_expression

from .design import RUN_DEFAULTS, RollingDesign
from .dynamics import PlanarParams
from .dynamics import simulate as planar_simulate
from .mass import leg_elements
from .spatial import (
    SimulationTimeout,
    SpatialRun,
    _heading,
    _quat_mats,
    circle_fit,
    cross_rig,
    pendulum_rig,
    simulate_cross,
    simulate_pendulum,
    sphere_params,
    tilt_ramp,
)

__all__ = [
    "DEFAULT_GAMMA_V",
    "DEFAULT_MOTOR_ACCEL",
    "MAX_T_END",
    "RUN_T_END",
    "PAPER_SQUARE_MOTORS",
    "PAPER_TILTS_DEG",
    "SPEED_LEVELS",
    "SQUARE_SWITCH_TIMES",
    "InputError",
    "Trajectory",
    "circle_path",
    "compile_motors",
    "constant_speed",
    "motor_run",
    "square_path",
]

#: The four motor functions of the paper's square path (section 3), as printed — each with
#: one stray closing parenthesis (the sentence's full stop after motor 1 is dropped).
PAPER_SQUARE_MOTORS = (
    "IF( time-19 : 1 , 5 , IF( time-38 : -1 , 5 , IF( time-57 : -1 , 5 , IF( time-76 : 1 , 5 , 0 ) ) ) ) )",
    "IF( time-19 : 1 , 5 , IF( time-38 : 1 , 5 , IF( time-57 : -1 , 5 , IF( time-76 : -1 , 5 , 0 ) ) ) ) )",
    "IF( time-19 : -1 , 5 , IF( time-38 : 1 , 5 , IF( time-57 : 1 , 5 , IF( time-76 : -1 , 5 , 0 ) ) ) ) )",
    "IF( time-19 : -1 , 5 , IF( time-38 : -1 , 5 , IF( time-57 : 1 , 5 , IF( time-76 : 1 , 5 , 0 ) ) ) ) )",
)
SQUARE_SWITCH_TIMES = (19.0, 38.0, 57.0, 76.0)
#: The lateral tilts of the paper's circular paths, Fig. 15a (degrees).
PAPER_TILTS_DEG = (15.3, 12.1, 8.3, 5.7)
#: Motor speeds (rad/s, legs relative to the shell) of the "low", "medium" and "fast"
#: constant-speed runs (Fig. 13 gives no numbers: studio choices around the default SQR's
#: natural frequency of the legs' swing, √(M g r / I_P) = 4.17 rad/s).
SPEED_LEVELS = {"low": 1.0, "medium": 2.0, "fast": 4.0}
#: Default acceleration limit of the motors (rad/s²): the motors reach their speed in
#: |ω|/a seconds.  With a step instead, the relative fluctuation would not depend on the
#: speed (a linear oscillator); the paper's Fig. 13 shows it shrinking as the speed rises.
DEFAULT_MOTOR_ACCEL = 2.0
#: Default viscous rolling resistance γ_v (N·m·s) of the trajectory runs (T_c = 0): the
#: paper gives none; 0.01 N·m·s lets the legs' swing die out in ~10 s on the default SQR.
DEFAULT_GAMMA_V = 0.01
#: Longest run accepted (s): the paper's longest is the 80 s square.
MAX_T_END = 600.0
#: Default duration (s) of each run (the set-up's ``RUN_DEFAULTS``; ``motors``: motor functions).
RUN_T_END = {
    ("motors" if kind == "functions" else kind): d.t_end for kind, d in RUN_DEFAULTS.items()
}


class InputError(FieldError):
    """A trajectory input is wrong at ``loc`` (e.g. ``("motors", 2)``); ``kind`` is the
    error's type (``motion_syntax``, ``motion_domain``, ``value_error``)."""

    @property
    def kind(self) -> str:
        return self.type


# -------------------------------------------------------------------- result
@dataclass
class Trajectory:
    """A run over time (SI, rad).  Arrays over ``t``:

    ``x, y`` shell-centre position (m), ``heading`` direction of travel (rad, from +x
    towards +y, unwrapped), ``speed`` (m/s), ``omega (n, 3)`` shell angular velocity
    (world, rad/s), ``omega_shell`` its rolling rate (signed φ̇ for ``constant``, the
    magnitude of the horizontal part otherwise), ``quat (n, 4)`` shell orientation,
    ``com (n, 3)`` legs' mass centre relative to the centre (world axes).  Per motor
    ``(k, n)``: ``motor_speeds`` (the laws, rad/s), ``motor_angles`` (constant: the legs'
    angle relative to the shell α; square/motors: the legs' angle θ_k from the vertical;
    circle: α and λ), ``motor_torques`` (N·m, conjugate to those angles).
    """

    kind: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    omega: np.ndarray
    omega_shell: np.ndarray
    quat: np.ndarray
    com: np.ndarray
    motor_names: tuple[str, ...]
    motor_speeds: np.ndarray
    motor_angles: np.ndarray
    motor_torques: np.ndarray
    warnings: list[str] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)
    compute_s: float = 0.0
    #: Per sample and design leg (n, 4, 4): the rotation (w, x, y, z) of the leg's design pose
    #: about the shell centre (:func:`.leg_poses.leg_rotations`; set by ``runs.run_rolling``,
    #: None until then). Not in :meth:`as_dict`: it follows from the motor angles and would
    #: more than double a response.
    leg_quat: np.ndarray | None = None
    #: A closed-loop run's controller record (``app.core.control.sqr.ControlledRun``:
    #: set-point and measured series, gains, path measures); None for an open-loop run.
    control: dict[str, Any] | None = None

    @classmethod
    def from_spatial(
        cls,
        kind: str,
        run: SpatialRun,
        *,
        warnings: list[str],
        summary: dict[str, Any],
        started: float,
    ) -> Trajectory:
        """A 3-D run (open or closed loop) as a Trajectory: the run's series unchanged, its
        rolling rate the horizontal part of ω, ``compute_s`` the time since ``started`` (a
        ``time.perf_counter()`` reading)."""
        return cls(
            kind=kind,
            t=run.t,
            x=run.x,
            y=run.y,
            heading=run.heading,
            speed=run.speed,
            omega=run.omega,
            omega_shell=np.hypot(run.omega[:, 0], run.omega[:, 1]),
            quat=run.quat,
            com=run.com,
            motor_names=run.motor_names,
            motor_speeds=run.motor_speeds,
            motor_angles=run.motor_angles,
            motor_torques=run.motor_torques,
            warnings=warnings,
            summary=summary,
            compute_s=_time.perf_counter() - started,
        )

    def is_finite(self) -> bool:
        """All arrays finite (a diverged run is not)."""
        arrays = (self.x, self.y, self.heading, self.speed, self.omega, self.omega_shell)
        arrays += (self.quat, self.com, self.motor_speeds, self.motor_angles, self.motor_torques)
        return all(np.isfinite(np.asarray(a, dtype=float)).all() for a in arrays)

    def as_dict(self) -> dict[str, Any]:
        """Plain lists and numbers (JSON-ready; non-finite summary values become None)."""

        def lst(a):
            return np.asarray(a, dtype=float).tolist()

        def clean(v):
            if isinstance(v, float | np.floating):
                return float(v) if math.isfinite(v) else None
            if isinstance(v, list | tuple):
                return [clean(x) for x in v]
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            return v

        return {
            "kind": self.kind,
            "t": lst(self.t),
            "x": lst(self.x),
            "y": lst(self.y),
            "heading": lst(self.heading),
            "speed": lst(self.speed),
            "omega": lst(self.omega),
            "omega_shell": lst(self.omega_shell),
            "quat": lst(self.quat),
            "com": lst(self.com),
            "motor_names": list(self.motor_names),
            "motor_speeds": lst(self.motor_speeds),
            "motor_angles": lst(self.motor_angles),
            "motor_torques": lst(self.motor_torques),
            "warnings": list(self.warnings),
            "summary": clean(self.summary),
            "compute_s": self.compute_s,
            "control": None if self.control is None else clean(self.control),
        }


# ---------------------------------------------------------------- checks
def _num(name: str, v: Any, lo: float | None = None, hi: float | None = None, *, open_lo=False):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise InputError((name,), f"{name}: must be a number") from None
    if not math.isfinite(x):
        raise InputError((name,), f"{name}: must be finite")
    if lo is not None and (x < lo or (open_lo and x == lo)):
        raise InputError((name,), f"{name}: must be {'>' if open_lo else '≥'} {lo:g}")
    if hi is not None and x > hi:
        raise InputError((name,), f"{name}: must be ≤ {hi:g}")
    return x


def _grid(t_end: Any, dt: Any, max_samples: int | None) -> tuple[float, float, int]:
    t_end = _num("t_end", t_end, 0.0, MAX_T_END, open_lo=True)
    dt = _num("dt", dt, 0.0, None, open_lo=True)
    n = max(int(round(t_end / dt)), 1) + 1
    if max_samples is not None and n > max_samples:
        raise InputError(("dt",), f"t_end/dt gives {n} samples; at most {max_samples}")
    return t_end, dt, n


def _sphere_design(design: RollingDesign) -> None:
    if design.family != "sqr":
        raise InputError(
            ("design", "family"),
            "family: the 3-D runs (square, circle, motors) are for the spherical robot (sqr)",
        )
    if design.state != "closed":
        raise InputError(("design", "state"), "state: the robot rolls only when closed")


def compile_motors(motors: Sequence[Any], n: int = 4) -> tuple[list[Any], list[str]]:
    """Motion functions (text) or numbers → laws, and their parse warnings prefixed with
    ``motors[i]``.  Raises :class:`InputError` at ``("motors", i)`` for a syntax error."""
    from app.core.motion import MotionSyntaxError

    if len(motors) != n:
        raise InputError(("motors",), f"motors: give {n} motor laws, not {len(motors)}")
    laws, warnings = [], []
    for i, m in enumerate(motors):
        if isinstance(m, str):
            try:
                f = compile_expression(m)
            except MotionSyntaxError as exc:
                raise InputError(("motors", i), f"motors[{i}]: {exc}", "motion_syntax") from None
            laws.append(f)
            warnings.extend(f"motors[{i}]: {w}" for w in f.warnings)
        elif isinstance(m, MotionFunction):
            laws.append(m)
            warnings.extend(f"motors[{i}]: {w}" for w in m.warnings)
        else:
            laws.append(_num(f"motors[{i}]", m))
    return laws, warnings


def _switch_warnings(laws: Sequence[Any], t: np.ndarray) -> list[str]:
    out = []
    for i, f in enumerate(laws):
        if isinstance(f, MotionFunction):
            _, ws = f.evaluate(t)
            out.extend(f"motors[{i}]: {w}" for w in ws[len(f.warnings) :])
    return out


def _check_values(laws: Sequence[Any], t: np.ndarray) -> None:
    from app.core.motion import MotionEvaluationError

    for i, f in enumerate(laws):
        if isinstance(f, MotionFunction):
            try:
                f(t)
            except MotionEvaluationError as exc:
                raise InputError(("motors", i), f"motors[{i}]: {exc}", "motion_domain") from None


# ------------------------------------------------------------- constant speed
def _leg_split(design: RollingDesign):
    """Per leg: mass, mass-centre distance from the rolling axis, its tilt, and inertia
    about the rolling axis through the centre."""
    el = leg_elements(design)
    m, c = el.mass_centres(4)
    C = np.zeros(4)
    for k in range(4):
        C[k] = el.of_leg(k).inertia_about_axis()
    r = np.hypot(c[:, 0], c[:, 2])
    th = np.arctan2(c[:, 0], -c[:, 2])
    return m, r, th, C


def constant_speed(
    design: RollingDesign,
    omega: float | str = "medium",
    *,
    motor_accel: float | None = DEFAULT_MOTOR_ACCEL,
    t_end: float = RUN_T_END["constant"],
    dt: float = 0.01,
    T_c: float = 0.0,
    gamma_v: float = DEFAULT_GAMMA_V,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> Trajectory:
    """Straight rolling at a constant motor speed (Fig. 13): ``omega`` in rad/s (legs
    relative to the shell) or one of :data:`SPEED_LEVELS`.  The legs start hanging with
    the robot at rest; the motors accelerate at ``motor_accel`` (None or 0: a step).

    Steady state (θ̇ = 0) rolls at exactly ``v = ω R1``; the summary gives the speed
    expected, the mean speed and the fluctuation of φ̇ after the motors reach speed."""
    t0c = _time.perf_counter()
    if isinstance(omega, str):
        if omega not in SPEED_LEVELS:
            raise InputError(("omega",), f"omega: a speed in rad/s or one of {list(SPEED_LEVELS)}")
        omega = SPEED_LEVELS[omega]
    w = _num("omega", omega, -1e3, 1e3)
    a = 0.0 if motor_accel is None else _num("motor_accel", motor_accel, 0.0, 1e6)
    T_c = _num("T_c", T_c, 0.0)
    gamma_v = _num("gamma_v", gamma_v, 0.0)
    t_end, dt, n = _grid(t_end, dt, max_samples)
    if design.state != "closed":
        raise InputError(("design", "state"), "state: the robot rolls only when closed")
    T_r = abs(w) / a if a > 0 else 0.0
    deadline = None if timeout_s is None else _time.monotonic() + timeout_s

    def law(t):
        if deadline is not None and _time.monotonic() > deadline:
            raise SimulationTimeout(
                f"simulation exceeded its time budget of {timeout_s:g} s at t = {t:.6g} s"
            )
        return w if t >= T_r else w * t / T_r

    run = planar_simulate(
        design,
        frame="shell",
        motor_speed=law if T_r > 0 else w,
        t_end=t_end,
        n_out=n,
        T_c=T_c,
        gamma_v=gamma_v,
        theta0=0.0,
        max_step=T_r / 4 if T_r > 0 else np.inf,
    )
    p = PlanarParams.from_design(design)
    t = run.t
    u = np.where(t >= T_r, w, w * t / T_r) if T_r > 0 else np.full(t.shape, w)
    ud = np.where(t < T_r, math.copysign(a, w), 0.0) if T_r > 0 else np.zeros(t.shape)
    thdd = ud - run.phi_ddot
    m, r, th0, C = _leg_split(design)
    th_k = run.theta[None, :] + (th0 - p.theta0)[:, None]
    tau = (
        (m * r * p.R1)[:, None] * np.cos(th_k) * run.phi_ddot
        + C[:, None] * thdd
        + (m * p.g * r)[:, None] * np.sin(th_k)
    )
    zeros = np.zeros_like(t)
    omega_vec = np.stack([zeros, run.phi_dot, zeros], -1)
    quat = np.stack([np.cos(run.phi / 2), zeros, np.sin(run.phi / 2), zeros], -1)
    com = np.stack([p.r * np.sin(run.theta), zeros, -p.r * np.cos(run.theta)], -1)
    after = t >= T_r
    tail = t >= max(T_r, t_end / 2)
    summary = {
        "omega": w,
        "motor_accel": a,
        "t_ramp": T_r,
        "v_steady": w * p.R1,
        "mean_speed_tail": float(np.mean(run.v[tail])) if tail.any() else math.nan,
        "omega_shell_ptp_after_ramp": float(np.ptp(run.phi_dot[after])) if after.any() else 0.0,
        "fluctuation_after_ramp": float(np.ptp(run.phi_dot[after]) / (2 * abs(w)))
        if after.any() and w
        else 0.0,
        "natural_frequency": math.sqrt(p.M * p.g * p.r / (p.A - 2 * p.B + p.C)),
    }
    v = run.v
    return Trajectory(
        kind="constant",
        t=t,
        x=run.x,
        y=zeros.copy(),
        heading=_heading(v, zeros, 1e-12),
        speed=np.abs(v),
        omega=omega_vec,
        omega_shell=run.phi_dot,
        quat=quat,
        com=com,
        motor_names=tuple(leg.name for leg in design.legs)
        if design.legs
        else tuple(f"leg {i + 1}" for i in range(4)),
        motor_speeds=np.tile(u, (4, 1)),
        motor_angles=np.tile(run.alpha, (4, 1)),
        motor_torques=tau,
        warnings=[],
        summary=summary,
        compute_s=_time.perf_counter() - t0c,
    )


# ------------------------------------------------------------ cross-rig runs
def motor_run(
    design: RollingDesign,
    motors: Sequence[Any],
    *,
    t_end: float = RUN_T_END["motors"],
    dt: float = 0.01,
    T_c: float = 0.0,
    gamma_v: float = DEFAULT_GAMMA_V,
    max_samples: int | None = None,
    timeout_s: float | None = None,
    kind: str = "motors",
) -> Trajectory:
    """Run the cross rig under four motor laws (motion-function text, numbers, or
    compiled motion functions): the speeds (rad/s) of the four legs relative to the shell
    about the radial axes at 45°, 135°, 225°, 315° (motors 1–4).  Opposite motors face
    each other, so ``u₃ = −u₁`` and ``u₄ = −u₂`` turn their legs the same way; the shell
    then rolls steadily with ``Ω_h = u₁ a₁ + u₂ a₂`` (a_k the axes), at the speed
    ``R1 √(u₁² + u₂²)`` perpendicular to Ω_h."""
    t0c = _time.perf_counter()
    _sphere_design(design)
    T_c = _num("T_c", T_c, 0.0)
    gamma_v = _num("gamma_v", gamma_v, 0.0)
    t_end, dt, n = _grid(t_end, dt, max_samples)
    laws, warnings = compile_motors(motors)
    t = np.linspace(0.0, t_end, n)
    _check_values(laws, t)
    warnings.extend(_switch_warnings(laws, t))
    if any(isinstance(f, MotionFunction) for f in laws):
        warnings.append(
            "motor values are read as speeds (rad/s) of the legs relative to the shell; an "
            "IF's '= 0' branch applies only at the switch instant itself and is not used by "
            "the integrator"
        )
    run = simulate_cross(
        sphere_params(design),
        cross_rig(design),
        laws,
        t_end=t_end,
        dt=dt,
        T_c=T_c,
        gamma_v=gamma_v,
        rtol=1e-8,
        atol=1e-10,
        timeout_s=timeout_s,
    )
    summary = {"R1": design.shell.R1}
    return Trajectory.from_spatial(kind, run, warnings=warnings, summary=summary, started=t0c)


def square_path(
    design: RollingDesign,
    *,
    motors: Sequence[Any] = PAPER_SQUARE_MOTORS,
    t_end: float = RUN_T_END["square"],
    dt: float = 0.02,
    T_c: float = 0.0,
    gamma_v: float = DEFAULT_GAMMA_V,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> Trajectory:
    """The paper's square path (Fig. 15b): its four motor functions on the cross rig.

    Between the switches (19, 38, 57, 76 s) the pairs turn at ±1 rad/s, so the robot
    rolls at ``√2 R1`` along +x, +y, −x, −y in turn (90° left turns); after 76 s the
    motors stop (legs locked to the shell) and friction brings the robot to rest."""
    traj = motor_run(
        design,
        motors,
        t_end=t_end,
        dt=dt,
        T_c=T_c,
        gamma_v=gamma_v,
        max_samples=max_samples,
        timeout_s=timeout_s,
        kind="square",
    )
    t = traj.t
    corners = []
    for ts in SQUARE_SWITCH_TIMES:
        if ts <= t[-1]:
            corners.append([float(np.interp(ts, t, traj.x)), float(np.interp(ts, t, traj.y))])
    traj.summary.update(
        switch_times=list(SQUARE_SWITCH_TIMES),
        corners=corners,
        v_steady=math.sqrt(2.0) * design.shell.R1,
    )
    return traj


# --------------------------------------------------------------------- circle
def circle_path(
    design: RollingDesign,
    lam: float,
    *,
    omega: float = 2.0,
    t_ramp: float = 0.0,
    t_end: float = RUN_T_END["circle"],
    dt: float = 0.02,
    T_c: float = 0.0,
    gamma_v: float = DEFAULT_GAMMA_V,
    fit_from: float | None = None,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> Trajectory:
    """A circular path (Fig. 15a): the drive motor turns the legs' assembly about the
    shell's axle at ``omega`` (rad/s), the tilt motor holds the lateral tilt ``lam`` (rad;
    the paper's λ = 15.3°, 12.1°, 8.3°, 5.7°), reached over ``t_ramp`` s (0: from the
    start).  Starts at rest with the legs hanging.

    The summary fits a circle to the path after ``fit_from`` (default: the second half)
    and decomposes the final shell angular velocity as ``Ω = s a + Ψ̇ ẑ`` (spin s about the
    axle a, tilted by β below the horizontal, precessing at Ψ̇): rolling without slip
    then moves the centre on a circle of radius ``R1 |Ω_h| / |Ψ̇|`` (``radius_kinematic``).
    At low speed the legs hang straight down, the axle tilts by λ and the spin about the
    vertical vanishes, so ``R → R1/tan λ`` (``radius_quasi_static``)."""
    t0c = _time.perf_counter()
    _sphere_design(design)
    lam = _num("lam", lam, -math.radians(80.0), math.radians(80.0))
    omega = _num("omega", omega, -1e3, 1e3)
    t_ramp = _num("t_ramp", t_ramp, 0.0, MAX_T_END)
    T_c = _num("T_c", T_c, 0.0)
    gamma_v = _num("gamma_v", gamma_v, 0.0)
    t_end, dt, n = _grid(t_end, dt, max_samples)
    f0 = t_end / 2 if fit_from is None else _num("fit_from", fit_from, 0.0, t_end)
    rig = pendulum_rig(design)
    run = simulate_pendulum(
        sphere_params(design),
        rig,
        omega,
        tilt_ramp(lam, t_ramp),
        t_end=t_end,
        dt=dt,
        T_c=T_c,
        gamma_v=gamma_v,
        rtol=1e-8,
        atol=1e-10,
        timeout_s=timeout_s,
    )
    sel = run.t >= f0
    summary: dict[str, Any] = {"lam": lam, "omega": omega, "R1": design.shell.R1}
    if sel.sum() >= 3 and lam != 0:
        xc, yc, R, rms = circle_fit(run.x[sel], run.y[sel])
        axle = _quat_mats(run.quat[-1])[:, 1]
        Om = run.omega[-1]
        wh = math.hypot(Om[0], Om[1])
        ah = math.hypot(axle[0], axle[1])
        spin = math.copysign(wh / ah, Om[0] * axle[0] + Om[1] * axle[1]) if ah > 0 else 0.0
        precession = Om[2] - spin * axle[2]
        summary.update(
            radius=R,
            centre=[xc, yc],
            fit_rms=rms,
            fit_from=f0,
            axle_tilt=math.asin(max(-1.0, min(1.0, -axle[2]))),
            axle_spin=spin,
            precession_rate=precession,
            radius_kinematic=design.shell.R1 * wh / abs(precession) if precession else math.inf,
            radius_quasi_static=design.shell.R1 / math.tan(abs(lam)),
            mean_speed_fit=float(np.mean(run.speed[sel])),
        )
    return Trajectory.from_spatial("circle", run, warnings=[], summary=summary, started=t0c)
