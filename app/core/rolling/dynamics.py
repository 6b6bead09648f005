"""Planar rolling dynamics of the SQR/CQR (paper section 2.2, eqs 19, 22–25, 33–36).

Two models:

``paper``
    eq. 33 ``φ̈ = r_mc M_mc g sin θ_mc / I`` and, with friction, eq. 35
    ``φ̈ = (r_mc M_mc g sin θ_mc − T_f)/I`` as printed, ``I`` of eq. 32 (about the centre),
    ``r_mc`` of eq. 27 (3-D), θ_mc of eq. 31, friction eq. 19 read as
    ``T_f = T_c sgn ω + γ_v ω``.  On an incline the driving moment is the paper's eq. 36,
    ``M_mc g (r_mc sin θ_mc − R1 sin γ)`` (= eq. 25 at γ = 0).

``rigorous`` (default)
    Planar rolling without slip of the shell (mass ``M_s = M_ball``, inertia ``I_s``
    about its centre) on a plane inclined by γ (uphill towards +x), carrying the legs as
    one assembly of mass ``M = M_mc`` whose mass centre is at distance ``r`` from the
    rolling axis at the angle θ from the downward vertical towards +x (inertia ``C`` about
    the rolling axis through the centre).  Leg motors act between shell and legs on the
    relative angle ``α = θ + φ``; T_f acts on the shell.  With
    ``A = I_s + (M_s + M) R1²``, ``B = M r R1``, ``c = cos(θ − γ)``, ``s = sin(θ − γ)``,
    ``G = (M_s + M) g R1 sin γ`` and ``D = M g r sin θ − G`` (derived with sympy,
    :func:`.derivation.sqr_equations`)::

        motors hold θ(t) (frame "world"):
            (A − B c) φ̈ = D − T_f + B s θ̇² + (C − B c) θ̈
        motors turn α(t) relative to the shell (frame "shell"), θ = α − φ:
            (A − 2 B c + C) φ̈ = D − T_f + B s θ̇² − (B c − C) α̈
        motor torque (all four legs):  τ = B c φ̈ + C θ̈ + M g r sin θ

    Steady rolling with the legs held (θ̇ = 0): ``φ̈ = (D − T_f)/(A − B c)``; the
    denominator is the inertia about the contact point of the shell plus the legs' mass
    at the centre, minus the reaction of the torque the motors need to keep the legs from
    lagging (``B c φ̈``).  Compared with eq. 33 it adds ``(M_s + M) R1² − M r R1 c`` and drops
    the legs' own ``I_in`` (held legs do not turn), and the shell's weight resists on a
    slope (``M_s`` in ``G``).

Conventions: φ is the rolling angle (positive rolling towards +x, ``x = R1 φ`` along the
plane), ω = φ̇.  ``x`` is horizontal and the mass-centre angle θ is measured from the
true vertical also on an incline.  Units SI, g = 9.81 m/s² unless given.  Forward
simulation uses scipy ``solve_ivp`` with the generalized momentum
``p = (A − B c) φ̇ + (B c − C) θ̇`` as state (``ṗ = D − T_f + B s φ̇ θ̇``), so that motor
speed laws with jumps (IF/STEP functions) give the right velocity jumps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from scipy.integrate import quad, solve_ivp

from app.core.errors import FieldError

from .design import RollingDesign
from .mass import mass_properties

__all__ = [
    "DEFAULT_SMOOTH_EPS",
    "G_STD",
    "Frame",
    "Model",
    "Oscillation",
    "PlanarParams",
    "RollingRun",
    "SteadyRolling",
    "contact_inertia",
    "driving_moment_eq25",
    "driving_moment_eq36",
    "effective_inertia",
    "friction_torque_eq19",
    "motor_torque",
    "phi_ddot",
    "phi_ddot_eq33",
    "phi_ddot_eq35",
    "phi_ddot_paper",
    "phi_ddot_rigorous",
    "phi_ddot_rigorous_shell",
    "simulate",
    "steady_rolling",
    "undamped_oscillation",
]

Model = Literal["rigorous", "paper"]
Frame = Literal["world", "shell"]
G_STD = 9.81
#: Default regularisation ε (rad/s) of sgn ω ≈ tanh(ω/ε) in forward simulation.
DEFAULT_SMOOTH_EPS = 1e-3


def _check_model(model: str) -> None:
    if model not in ("rigorous", "paper"):
        raise FieldError(("model",), f"model: must be 'rigorous' or 'paper', not {model!r}")


@dataclass(frozen=True)
class PlanarParams:
    """The planar rolling data of a design (SI).

    ``r`` distance of the legs' mass centre from the rolling axis and ``C`` the legs'
    inertia about it (rigorous); ``r_paper`` (eq. 27, 3-D) and ``I_paper`` (eq. 32)
    for the paper's model; ``theta0`` the design's θ_mc (atan2) and ``theta0_paper``
    (eq. 31).
    """

    R1: float
    M_s: float
    I_s: float
    M: float
    r: float
    C: float
    theta0: float
    r_paper: float
    I_paper: float
    theta0_paper: float
    g: float = G_STD

    @classmethod
    def from_design(cls, design: RollingDesign, g: float = G_STD) -> PlanarParams:
        mp = mass_properties(design)
        return cls(
            R1=mp.R1,
            M_s=mp.M_ball,
            I_s=mp.I_ball,
            M=mp.M_mc,
            r=mp.r_axis,
            C=mp.I_legs_axis,
            theta0=mp.theta_mc,
            r_paper=mp.r_mc,
            I_paper=mp.I_eq32,
            theta0_paper=mp.theta_mc_eq31,
            g=g,
        )

    @property
    def A(self) -> float:
        return self.I_s + (self.M_s + self.M) * self.R1**2

    @property
    def B(self) -> float:
        return self.M * self.r * self.R1


def _params(obj: RollingDesign | PlanarParams, g: float | None = None) -> PlanarParams:
    if isinstance(obj, PlanarParams):
        return obj
    return PlanarParams.from_design(obj, G_STD if g is None else g)


# ------------------------------------------------------------ friction
def _sgn(x, eps: float = 0.0):
    x = np.asarray(x, dtype=float)
    return np.sign(x) if eps <= 0 else np.tanh(x / eps)


def friction_torque_eq19(omega, T_c=0.0, gamma_v=0.0, smooth_eps: float = 0.0):
    """Rolling friction torque, eq. 19 read as ``T_f = T_c sgn ω + γ_v ω``.

    The paper prints ``T_f = T_c + γ_v ω_s`` and says T_c "can be positive or negative
    depending on the direction of the angular velocity", i.e. ``T_c sgn ω`` with a
    magnitude ``T_c ≥ 0``.  ``smooth_eps > 0`` replaces ``sgn ω`` by ``tanh(ω/ε)``.
    """
    omega = np.asarray(omega, dtype=float)
    return (
        np.asarray(T_c, dtype=float) * _sgn(omega, smooth_eps)
        + np.asarray(gamma_v, dtype=float) * omega
    )


# ---------------------------------------------------------- paper model
def driving_moment_eq25(r_mc, M_mc, theta_mc, g=G_STD):
    """Driving moment about the contact point, eq. 25: ``r_mc M_mc g sin θ_mc``."""
    return np.asarray(r_mc) * np.asarray(M_mc) * g * np.sin(np.asarray(theta_mc, dtype=float))


def driving_moment_eq36(r_mc, M_mc, theta_mc, R1, gamma, g=G_STD):
    """Driving moment on a slope, eq. 36: ``M_mc g (r_mc sin θ_mc − R1 sin γ)``."""
    return (
        np.asarray(M_mc)
        * g
        * (
            np.asarray(r_mc) * np.sin(np.asarray(theta_mc, dtype=float))
            - np.asarray(R1) * np.sin(np.asarray(gamma, dtype=float))
        )
    )


def phi_ddot_eq33(r_mc, M_mc, I, theta_mc, g=G_STD):  # noqa: E741
    """Rolling acceleration without friction, eq. 33: ``φ̈ = r_mc M_mc g sin θ_mc / I``."""
    return driving_moment_eq25(r_mc, M_mc, theta_mc, g) / np.asarray(I, dtype=float)


def phi_ddot_eq35(r_mc, M_mc, I, theta_mc, T_f, g=G_STD):  # noqa: E741
    """Rolling acceleration with friction, eq. 35: ``φ̈ = (r_mc M_mc g sin θ_mc − T_f)/I``."""
    return (driving_moment_eq25(r_mc, M_mc, theta_mc, g) - np.asarray(T_f)) / np.asarray(
        I, dtype=float
    )


def phi_ddot_paper(p: PlanarParams, theta=None, gamma=0.0, T_f=0.0):
    """The paper's model: ``φ̈ = (eq. 36 − T_f)/I`` with I of eq. 32 — eq. 35 at γ = 0
    (eq. 33 without friction).  ``theta`` defaults to the design's eq.-31 tilt."""
    theta = p.theta0_paper if theta is None else theta
    return (driving_moment_eq36(p.r_paper, p.M, theta, p.R1, gamma, p.g) - np.asarray(T_f)) / (
        p.I_paper
    )


# ------------------------------------------------------- rigorous model
def effective_inertia(p: PlanarParams, theta=None, gamma=0.0):
    """Inertia of the held-legs equation ``A − B cos(θ − γ)`` (rigorous model)."""
    theta = p.theta0 if theta is None else theta
    return p.A - p.B * np.cos(np.asarray(theta, dtype=float) - np.asarray(gamma, dtype=float))


def contact_inertia(p: PlanarParams, theta=None, gamma=0.0):
    """Inertia about the contact point of the rigid robot (legs locked to the shell):
    ``A − 2 B cos(θ − γ) + C`` = ``I_s + M_s R1² + C + M (R1² − 2 r R1 cos(θ − γ))``."""
    theta = p.theta0 if theta is None else theta
    return p.A - 2 * p.B * np.cos(np.asarray(theta, float) - np.asarray(gamma, float)) + p.C


def _drive(p: PlanarParams, theta, gamma):
    theta = np.asarray(theta, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    return p.M * p.g * p.r * np.sin(theta) - (p.M_s + p.M) * p.g * p.R1 * np.sin(gamma)


def phi_ddot_rigorous(
    p: PlanarParams, theta=None, gamma=0.0, T_f=0.0, theta_dot=0.0, theta_ddot=0.0
):
    """φ̈ with the legs' mass-centre angle θ(t) prescribed relative to the vertical::

        (A − B c) φ̈ = M g r sin θ − (M_s + M) g R1 sin γ − T_f + B s θ̇² + (C − B c) θ̈

    (rigorous counterpart of eqs 33/35; see the module docstring).  Vectorized."""
    theta = p.theta0 if theta is None else np.asarray(theta, dtype=float)
    d = np.asarray(theta, float) - np.asarray(gamma, float)
    c, s = np.cos(d), np.sin(d)
    num = _drive(p, theta, gamma) - np.asarray(T_f) + p.B * s * np.asarray(theta_dot) ** 2
    num = num + (p.C - p.B * c) * np.asarray(theta_ddot)
    return num / (p.A - p.B * c)


def phi_ddot_rigorous_shell(
    p: PlanarParams, theta, gamma=0.0, T_f=0.0, theta_dot=0.0, alpha_ddot=0.0
):
    """φ̈ with the legs' angle relative to the shell α(t) prescribed (θ = α − φ)::

    (A − 2 B c + C) φ̈ = M g r sin θ − (M_s + M) g R1 sin γ − T_f + B s θ̇² − (B c − C) α̈
    """
    d = np.asarray(theta, float) - np.asarray(gamma, float)
    c, s = np.cos(d), np.sin(d)
    num = _drive(p, theta, gamma) - np.asarray(T_f) + p.B * s * np.asarray(theta_dot) ** 2
    num = num - (p.B * c - p.C) * np.asarray(alpha_ddot)
    return num / (p.A - 2 * p.B * c + p.C)


def motor_torque(p: PlanarParams, theta, phi_ddot, theta_ddot=0.0, gamma=0.0):
    """Total torque of the leg motors on the legs (rigorous):
    ``τ = M r R1 cos(θ − γ) φ̈ + C θ̈ + M g r sin θ``."""
    theta = np.asarray(theta, dtype=float)
    return (
        p.B * np.cos(theta - np.asarray(gamma, float)) * np.asarray(phi_ddot)
        + p.C * np.asarray(theta_ddot)
        + p.M * p.g * p.r * np.sin(theta)
    )


def phi_ddot(
    design: RollingDesign | PlanarParams,
    *,
    model: Model = "rigorous",
    theta=None,
    gamma=0.0,
    T_c=0.0,
    gamma_v=0.0,
    omega=0.0,
):
    """φ̈ for a state: legs held at θ (default: the design's θ_mc) relative to the vertical,
    shell speed ω, incline γ, friction eq. 19.

    ``paper``: eq. 35 (eq. 36 moment on a slope), ``T_f = T_c sgn ω + γ_v ω`` with
    ``sgn 0 = 0``.  ``rigorous``: the held-legs equation; at ω = 0 the Coulomb part acts as
    static friction (φ̈ = 0 while ``|D| ≤ T_c``, else ``T_c`` opposes D).  Vectorized.
    """
    _check_model(model)
    p = _params(design)
    omega = np.asarray(omega, dtype=float)
    if model == "paper":
        T_f = friction_torque_eq19(omega, T_c, gamma_v)
        return phi_ddot_paper(p, theta, gamma, T_f)
    th = p.theta0 if theta is None else np.asarray(theta, dtype=float)
    D = _drive(p, th, gamma)
    T_c = np.asarray(T_c, dtype=float)
    moving = friction_torque_eq19(omega, T_c, gamma_v)
    static = np.where(np.abs(D) <= T_c, D, T_c * np.sign(D))
    T_f = np.where(omega == 0, static, moving)
    return phi_ddot_rigorous(p, th, gamma, T_f)


# --------------------------------------------------------- simulation
MotorLaw = float | Callable[[Any], Any] | Any


def _motor_callable(law: MotorLaw) -> Callable[[float], float]:
    if hasattr(law, "evaluate"):

        def f(t):
            res = law.evaluate(np.asarray([t], dtype=float))
            if isinstance(res, tuple):  # motion.MotionFunction.evaluate → (values, warnings)
                res = res[0]
            return float(np.asarray(res, dtype=float).ravel()[0])

        return f
    if callable(law):
        return lambda t: float(law(t))
    value = float(law)
    if not math.isfinite(value):
        raise FieldError(("motor_speed",), "motor_speed: must be finite")
    return lambda t: value


@dataclass(frozen=True)
class RollingRun:
    """Result of :func:`simulate` (arrays over ``t``, SI).

    ``phi`` rolling angle, ``phi_dot``/``phi_ddot``, ``theta`` legs' mass-centre angle from
    the vertical, ``alpha = θ + φ`` legs' angle relative to the shell (the motor angle),
    ``x = R1 φ`` distance along the plane, ``v = R1 φ̇``, ``tau`` total motor torque
    (rigorous; for ``paper`` the static ``M g r sin θ``), ``T_f`` friction torque.
    """

    model: str
    frame: str
    t: np.ndarray
    phi: np.ndarray
    phi_dot: np.ndarray
    phi_ddot: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    alpha: np.ndarray
    x: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    T_f: np.ndarray
    success: bool
    message: str


def simulate(
    design: RollingDesign | PlanarParams,
    *,
    model: Model = "rigorous",
    frame: Frame = "shell",
    motor_speed: MotorLaw = 0.0,
    t_end: float = 5.0,
    n_out: int = 501,
    gamma: float = 0.0,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    phi0: float = 0.0,
    omega0: float = 0.0,
    theta0: float | None = None,
    smooth_eps: float = DEFAULT_SMOOTH_EPS,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    max_step: float = np.inf,
) -> RollingRun:
    """Forward simulation of planar rolling under a motor-speed law (solve_ivp, DOP853).

    ``frame="shell"``: the leg motors turn the legs relative to the shell at
    ``α̇ = motor_speed(t)`` (``α = θ + φ``; 0 = motors locked, the robot is a rigid body);
    ``frame="world"``: the motors keep the legs' mass centre at an angle θ from the
    vertical that changes at ``θ̇ = motor_speed(t)`` (0 = held at θ0, steady rolling).
    ``motor_speed``: a number (rad/s), a callable of t, or a motion function (an object
    with ``evaluate``, e.g. :func:`app.core.motion.compile_expression`).  ``theta0`` is
    the initial mass-centre angle (default: the design's θ_mc), ``omega0`` the initial
    φ̇; in the shell frame the initial θ̇ is ``motor_speed(0) − omega0``.

    ``paper``: eq. 35 (eq. 36 on a slope) with θ from the motor law.  ``rigorous``: the
    equations of the module docstring.  Friction eq. 19 with ``sgn ≈ tanh(ω/ε)``,
    ``ε = smooth_eps`` (0: exact sign).
    """
    _check_model(model)
    if frame not in ("world", "shell"):
        raise FieldError(("frame",), f"frame: must be 'world' or 'shell', not {frame!r}")
    if not (t_end > 0 and math.isfinite(t_end)):
        raise FieldError(("t_end",), "t_end: must be positive and finite")
    p = _params(design)
    w = _motor_callable(motor_speed)
    paper = model == "paper"
    r = p.r_paper if paper else p.r
    th0 = (p.theta0_paper if paper else p.theta0) if theta0 is None else float(theta0)
    a0 = th0 if frame == "world" else th0 + phi0
    sg = math.sin(gamma)
    A, B, Cc = p.A, p.M * r * p.R1, p.C
    Mgr = p.M * p.g * r
    Gs = (p.M_s + p.M) * p.g * p.R1 * sg

    def friction(phid):
        return float(friction_torque_eq19(phid, T_c, gamma_v, smooth_eps))

    def kin(t, y):
        """θ, θ̇, φ̇ from the state (rigorous: y = φ, p, angle)."""
        phi, q, ang = y
        wm = w(t)
        if paper:
            phid = q
            if frame == "world":
                return ang, wm, phid
            return ang - phi, wm - phid, phid
        if frame == "world":
            th = ang
            c = math.cos(th - gamma)
            phid = (q - (B * c - Cc) * wm) / (A - B * c)
            return th, wm, phid
        th = ang - phi
        c = math.cos(th - gamma)
        phid = (q - (B * c - Cc) * wm) / (A - 2 * B * c + Cc)
        return th, wm - phid, phid

    def rhs(t, y):
        th, thd, phid = kin(t, y)
        Tf = friction(phid)
        if paper:
            acc = (p.M * p.g * (r * math.sin(th) - p.R1 * sg) - Tf) / p.I_paper
            return [phid, acc, w(t)]
        qdot = Mgr * math.sin(th) - Gs - Tf + B * math.sin(th - gamma) * phid * thd
        return [phid, qdot, w(t)]

    if paper:
        q0 = omega0
    else:
        thd0 = w(0.0) if frame == "world" else w(0.0) - omega0
        c0 = math.cos(th0 - gamma)
        q0 = (A - B * c0) * omega0 + (B * c0 - Cc) * thd0
    t_eval = np.linspace(0.0, t_end, int(n_out))
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        [phi0, q0, a0],
        method="DOP853",
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
    )
    n = sol.t.size
    th = np.empty(n)
    thd = np.empty(n)
    phid = np.empty(n)
    for i in range(n):
        th[i], thd[i], phid[i] = kin(sol.t[i], sol.y[:, i])
    Tf = friction_torque_eq19(phid, T_c, gamma_v, smooth_eps)
    h = 1e-6
    wdot = np.array(
        [(w(ti + h) - w(max(ti - h, 0.0))) / (ti + h - max(ti - h, 0.0)) for ti in sol.t]
    )
    if paper:
        phidd = (p.M * p.g * (r * np.sin(th) - p.R1 * sg) - Tf) / p.I_paper
        tau = Mgr * np.sin(th)
    elif frame == "world":
        phidd = phi_ddot_rigorous(p, th, gamma, Tf, thd, wdot)
        tau = motor_torque(p, th, phidd, wdot, gamma)
    else:
        phidd = phi_ddot_rigorous_shell(p, th, gamma, Tf, thd, wdot)
        tau = motor_torque(p, th, phidd, wdot - phidd, gamma)
    phi = sol.y[0]
    return RollingRun(
        model=model,
        frame=frame,
        t=sol.t,
        phi=phi,
        phi_dot=phid,
        phi_ddot=phidd,
        theta=th,
        theta_dot=thd,
        alpha=th + phi,
        x=p.R1 * phi,
        v=p.R1 * phid,
        tau=tau,
        T_f=Tf,
        success=bool(sol.success),
        message=str(sol.message),
    )


# ------------------------------------------------------ steady rolling
@dataclass(frozen=True)
class SteadyRolling:
    """Steady rolling at a constant motor speed (relative to the shell) ``omega``.

    ``v = ω R1``; ``theta`` the legs' steady tilt (the stable one, |θ| ≤ 90°) at which the
    driving moment balances friction (and the slope); ``tau`` the total motor torque;
    ``feasible`` False if the legs cannot produce the moment (then θ is NaN).
    """

    omega: float
    v: float
    theta: float
    tau: float
    T_f: float
    feasible: bool


def steady_rolling(
    design: RollingDesign | PlanarParams,
    omega,
    *,
    model: Model = "rigorous",
    gamma=0.0,
    T_c=0.0,
    gamma_v=0.0,
) -> SteadyRolling:
    """Steady rolling with the motors turning the legs relative to the shell at ω.

    In steady state θ̇ = 0, so φ̇ = α̇ = ω and ``v = ω R1``; φ̈ = 0 gives the tilt
    ``sin θ = (T_f + (M_s + M) g R1 sin γ)/(M g r)`` (rigorous) or, from eq. 35/36,
    ``sin θ = (T_f + M_mc g R1 sin γ)/(M_mc g r_mc)`` (paper), ``T_f`` of eq. 19 at ω.
    Motor torque ``τ = M g r sin θ``.  Vectorized over ω, γ, T_c, γ_v (then the fields
    are arrays).
    """
    _check_model(model)
    p = _params(design)
    omega = np.asarray(omega, dtype=float)
    Tf = friction_torque_eq19(omega, T_c, gamma_v)
    sg = np.sin(np.asarray(gamma, dtype=float))
    if model == "paper":
        r, Mw = p.r_paper, p.M
    else:
        r, Mw = p.r, p.M + p.M_s
    s = (Tf + Mw * p.g * p.R1 * sg) / (p.M * p.g * r)
    feasible = np.abs(s) <= 1.0
    theta = np.where(feasible, np.arcsin(np.clip(s, -1, 1)), np.nan)
    tau = p.M * p.g * r * np.sin(theta)

    def out(x):
        x = np.asarray(x)
        return float(x) if x.ndim == 0 else x

    return SteadyRolling(
        omega=out(omega),
        v=out(p.R1 * omega),
        theta=out(theta),
        tau=out(tau),
        T_f=out(Tf),
        feasible=bool(feasible) if np.ndim(feasible) == 0 else feasible,
    )


# ------------------------------------------------ undamped oscillation
@dataclass(frozen=True)
class Oscillation:
    """Undamped oscillation of the legs' tilt about the bottom at constant motor speed.

    ``omega_n`` small-amplitude angular frequency, ``amplitude`` θ_max (NaN if the legs go
    over the top), ``period`` exact period, ``speed_min``/``speed_max`` range of φ̇,
    ``mean_speed`` mean of φ̇ over a period (= ω: θ is periodic), ``inertia`` the inertia
    that sets ``omega_n``.
    """

    omega: float
    omega_n: float
    inertia: float
    amplitude: float
    period: float
    speed_min: float
    speed_max: float
    mean_speed: float


def undamped_oscillation(
    design: RollingDesign | PlanarParams,
    omega,
    *,
    model: Model = "rigorous",
    theta0: float = 0.0,
    omega0: float = 0.0,
) -> Oscillation:
    """The oscillation about the bottom on level ground without friction.

    The motors turn the legs at the constant speed ω relative to the shell from the
    initial state θ0, φ̇ = omega0 (default: at rest with the legs hanging, then the motors
    start at ω).  Rigorous: with ``I_P(θ) = A − 2 B cos θ + C`` (inertia about the contact
    point) the Jacobi integral ``½ I_P(θ) θ̇² − M g r cos θ`` is conserved, so
    ``cos θ_max = cos θ0 − I_P(θ0) θ̇0²/(2 M g r)``, ``ω_n² = M g r / I_P(0)`` and the period
    is ``4 ∫₀^{π/2} √(I_P(θ(u))/(M g r)) / cos(θ/2) du`` with ``sin(θ/2) = sin(θ_max/2) sin u``.
    Paper (eq. 33 with θ = α − φ): a pendulum ``I θ̈ = −M_mc g r_mc sin θ`` with I of eq. 32.
    """
    _check_model(model)
    p = _params(design)
    omega = float(omega)
    thd0 = omega - omega0
    if model == "paper":
        Mgr = p.M * p.g * p.r_paper

        def inertia(th):
            return p.I_paper + 0.0 * th
    else:
        Mgr = p.M * p.g * p.r

        def inertia(th):
            return p.A - 2 * p.B * np.cos(th) + p.C

    E0 = 0.5 * inertia(theta0) * thd0**2 - Mgr * math.cos(theta0)
    cos_max = -E0 / Mgr
    I0 = float(inertia(0.0))
    omega_n = math.sqrt(Mgr / I0)
    thd_max = math.sqrt(max(2 * (E0 + Mgr) / I0, 0.0))
    if cos_max <= -1.0:
        amplitude = period = math.nan
    else:
        amplitude = math.acos(min(cos_max, 1.0))
        k = math.sin(amplitude / 2)

        def integrand(u):
            th = 2 * math.asin(k * math.sin(u))
            return math.sqrt(float(inertia(th)) / Mgr) / math.cos(th / 2)

        period = 4 * quad(integrand, 0.0, math.pi / 2, epsabs=0, epsrel=1e-12)[0]
    return Oscillation(
        omega=omega,
        omega_n=omega_n,
        inertia=I0,
        amplitude=amplitude,
        period=period,
        speed_min=omega - thd_max,
        speed_max=omega + thd_max,
        mean_speed=omega if math.isfinite(period) else math.nan,
    )
