"""Symbolic (sympy) derivations for the rolling quadrupeds.

SQR (and CQR) planar rolling — :func:`sqr_equations`
    Shell: mass ``M_s``, inertia ``I_s`` about its centre O, rolling without slip on a
    plane inclined by γ (rising towards +x): ``O = R1 φ e_t + R1 n`` with
    ``e_t = (cos γ, sin γ)``, ``n = (−sin γ, cos γ)`` in the vertical (x, z) plane.
    Legs: one rigid assembly turning about the rolling axis through O (the legs' motors
    locked to each other), mass ``M``, mass centre at ``O + r (sin θ, −cos θ)`` (θ from the
    downward vertical towards +x, as θ_mc), inertia ``C`` about the rolling axis through O.
    The motors act between shell and legs on the relative angle ``α = θ + φ`` (a point
    fixed in the shell has ``θ = const − φ``), a rolling-resistance torque ``T_f`` acts on
    the shell.  Lagrange with generalized forces ``Q_φ = τ − T_f``, ``Q_θ = τ``::

        E_φ ≡ d/dt ∂L/∂φ̇ − ∂L/∂φ = τ − T_f,      E_θ ≡ d/dt ∂L/∂θ̇ − ∂L/∂θ = τ.

    ``E_φ − E_θ = −T_f`` is free of the motor torque; with a prescribed θ(t) (motors hold
    the legs relative to the vertical) or a prescribed α(t) (motors turn the legs relative
    to the shell) it is the equation of motion of φ.

CQR leg torque — :func:`cqr_leg_torque`
    Leg 1 as a point mass ``m`` at distance ``l`` from its attachment point ``p'_1``, which
    sits at distance ``R`` from the centre at the angle φ (eqs 2, 5), leg direction
    ``ψ = θ_1 + φ`` from the horizontal (eqs 1, 6), straight motion with heading β about
    the vertical (eq. 4).  ``T_1 = d/dt ∂L/∂θ̇_1 − ∂L/∂θ_1`` (eq. 14) with the *exact*
    velocities (``ψ̇ = ω_1 + ω_s``), optionally with the leg's own inertia ``J``.  Also the
    printed eqs 15 and 18, and the torque that the printed kinetic energy eq. 10 gives.

Everything here is for derivation and tests; :mod:`.dynamics` and :mod:`.cqr` evaluate the
resulting closed forms with numpy.
"""

from __future__ import annotations

from functools import lru_cache
from types import SimpleNamespace

import sympy as sp

__all__ = [
    "C",
    "cqr_eq10_leg_torque",
    "cqr_eq15",
    "cqr_eq15_corrected",
    "cqr_eq18",
    "cqr_leg_torque",
    "sqr_equations",
    "sqr_slope_limit",
]

t = sp.Symbol("t", real=True)
_pos = {"positive": True}
_real = {"real": True}

#: Symbols of the CQR leg torque (paper names).
C = SimpleNamespace(
    m=sp.Symbol("m", **_pos),
    l=sp.Symbol("l", **_pos),
    R=sp.Symbol("R", **_pos),
    R1=sp.Symbol("R_1", **_pos),
    g=sp.Symbol("g", **_pos),
    J=sp.Symbol("J", nonnegative=True),
    beta=sp.Symbol("beta", **_real),
    phi=sp.Symbol("phi", **_real),
    theta=sp.Symbol("theta_1", **_real),
    alpha_s=sp.Symbol("alpha_s", **_real),
    alpha_1=sp.Symbol("alpha_1", **_real),
    omega_s=sp.Symbol("omega_s", **_real),
    omega_1=sp.Symbol("omega_1", **_real),
)


# ============================================================ SQR rolling
@lru_cache(maxsize=1)
def sqr_equations() -> SimpleNamespace:
    """Lagrange equations of planar rolling with an internal leg assembly (see module doc).

    Returns a namespace with the symbols (``M_s, I_s, M, C, r, R1, g, gamma, T_f, tau``;
    state symbols ``phi, theta, phid, thetad, phidd, thetadd``), ``T`` and ``V``, the
    equations ``E_phi``, ``E_theta`` (in the state symbols), and

    * ``phidd_world``: φ̈ for prescribed θ, θ̇, θ̈ (motors relative to the vertical),
    * ``phidd_shell``: φ̈ for prescribed α̈ with ``θ̈ = α̈ − φ̈`` (motors relative to the
      shell), in terms of θ, θ̇ and ``alphadd``,
    * ``tau``: the motor torque from ``E_theta`` (in φ̈, θ̈),
    * ``p``: ``∂T/∂φ̇ − ∂T/∂θ̇`` whose rate is ``∂(L)/∂φ − ∂L/∂θ − T_f`` (``pdot``).
    """
    M_s, I_s, M, Cc, r, R1, g = sp.symbols("M_s I_s M C r R_1 g", positive=True)
    gamma, T_f, tau, alphadd = sp.symbols("gamma T_f tau alphadd", real=True)
    phi_f = sp.Function("phi", real=True)(t)
    th_f = sp.Function("theta", real=True)(t)
    et = sp.Matrix([sp.cos(gamma), sp.sin(gamma)])
    n = sp.Matrix([-sp.sin(gamma), sp.cos(gamma)])
    Oc = R1 * phi_f * et + R1 * n
    P = Oc + r * sp.Matrix([sp.sin(th_f), -sp.cos(th_f)])
    Od, Pd = Oc.diff(t), P.diff(t)
    T = (
        sp.Rational(1, 2) * M_s * (Od.T * Od)[0]
        + sp.Rational(1, 2) * I_s * phi_f.diff(t) ** 2
        + sp.Rational(1, 2) * M * (Pd.T * Pd)[0]
        + sp.Rational(1, 2) * (Cc - M * r**2) * th_f.diff(t) ** 2
    )
    V = g * (M_s * Oc[1] + M * P[1])
    L = T - V

    def lag(q):
        return sp.diff(sp.diff(L, q.diff(t)), t) - sp.diff(L, q)

    phi, th, phid, thd, phidd, thdd = sp.symbols("phi theta phid thetad phidd thetadd", real=True)

    def sym(e):
        e = e.subs({phi_f.diff(t, 2): phidd, th_f.diff(t, 2): thdd})
        e = e.subs({phi_f.diff(t): phid, th_f.diff(t): thd})
        e = e.subs({phi_f: phi, th_f: th})
        return sp.simplify(sp.expand(e))

    E_phi, E_theta = sym(lag(phi_f)), sym(lag(th_f))
    T_s, V_s = sym(T), sym(V)
    free = sp.expand(E_phi - E_theta + T_f)  # = 0
    phidd_world = sp.simplify(sp.solve(free, phidd)[0])
    phidd_shell = sp.simplify(sp.solve(free.subs(thdd, alphadd - phidd), phidd)[0])
    tau_expr = sp.simplify(E_theta)
    p = sp.simplify(sp.diff(T_s, phid) - sp.diff(T_s, thd))
    L_s = T_s - V_s
    pdot = sp.simplify(sp.diff(L_s, phi) - sp.diff(L_s, th) - T_f)
    return SimpleNamespace(
        M_s=M_s,
        I_s=I_s,
        M=M,
        C=Cc,
        r=r,
        R1=R1,
        g=g,
        gamma=gamma,
        T_f=T_f,
        tau=tau,
        alphadd=alphadd,
        phi=phi,
        theta=th,
        phid=phid,
        thetad=thd,
        phidd=phidd,
        thetadd=thdd,
        T=T_s,
        V=V_s,
        E_phi=E_phi,
        E_theta=E_theta,
        phidd_world=phidd_world,
        phidd_shell=phidd_shell,
        tau_expr=tau_expr,
        p=p,
        pdot=pdot,
    )


@lru_cache(maxsize=1)
def sqr_slope_limit() -> SimpleNamespace:
    """Steepest slope for steady (or just starting) uphill rolling, from φ̈ = 0.

    With θ held (θ̇ = θ̈ = 0) the numerator of ``phidd_world`` vanishes at
    ``sin γ = (M g r sin θ − T_f)/((M + M_s) g R1)``; returns ``sin_gamma`` (general θ)
    and ``sin_gamma_max`` (θ = 90°).
    """
    e = sqr_equations()
    num = sp.numer(sp.together(e.phidd_world.subs({e.thetad: 0, e.thetadd: 0})))
    s = sp.Symbol("s", real=True)
    num_s = sp.expand(sp.expand_trig(num)).subs(sp.sin(e.gamma), s)
    sol = sp.solve(num_s, s)
    assert len(sol) == 1, sol
    sin_g = sp.simplify(sol[0])
    return SimpleNamespace(
        sin_gamma=sin_g, sin_gamma_max=sp.simplify(sin_g.subs(e.theta, sp.pi / 2)), eq=e
    )


# ============================================================= CQR torque
def _cqr_lagrangian(velocity: str, with_J: bool):
    """Lagrangian of leg 1 (the only part that depends on θ_1) in time functions."""
    phi_f = sp.Function("phi", real=True)(t)
    th_f = sp.Function("theta_1", real=True)(t)
    b = C.beta
    eh = sp.Matrix([sp.cos(b), 0, sp.sin(b)])
    ey = sp.Matrix([0, 1, 0])
    psi = th_f + phi_f
    if velocity == "exact":
        pos = (
            C.R1 * phi_f * eh
            + C.R * (sp.cos(phi_f) * eh - sp.sin(phi_f) * ey)
            + C.l * (sp.cos(psi) * eh - sp.sin(psi) * ey)
        )
        v = pos.diff(t)
        psid = psi.diff(t)
    else:  # eq. 9 as printed (ω_s = φ̇, ω_1 = θ̇_1)
        ws, w1 = phi_f.diff(t), th_f.diff(t)
        v = sp.Matrix(
            [
                ws * C.R1 * sp.cos(b)
                - ws * C.R * sp.sin(phi_f) * sp.cos(b)
                + C.l * w1 * sp.cos(b) * sp.sin(psi),
                -ws * C.R * sp.cos(phi_f) - C.l * w1 * sp.cos(psi),
                ws * C.R1 * sp.sin(b)
                - ws * C.R * sp.sin(phi_f) * sp.sin(b)
                + C.l * w1 * sp.sin(b) * sp.sin(psi),
            ]
        )
        psid = th_f.diff(t)
    K = sp.Rational(1, 2) * C.m * (v.T * v)[0]
    if with_J:
        K += sp.Rational(1, 2) * C.J * psid**2
    # eq. 2: U_1 = −g m (R1 sin φ + l sin ψ)   (the exact geometry uses R for p'_1)
    Rp = C.R if velocity == "exact" else C.R1
    U = -C.g * C.m * (Rp * sp.sin(phi_f) + C.l * sp.sin(psi))
    return K - U, phi_f, th_f


def _cqr_torque(velocity: str, with_J: bool) -> sp.Expr:
    L, phi_f, th_f = _cqr_lagrangian(velocity, with_J)
    T1 = sp.diff(sp.diff(L, th_f.diff(t)), t) - sp.diff(L, th_f)
    T1 = T1.subs({phi_f.diff(t, 2): C.alpha_s, th_f.diff(t, 2): C.alpha_1})
    T1 = T1.subs({phi_f.diff(t): C.omega_s, th_f.diff(t): C.omega_1})
    T1 = T1.subs({phi_f: C.phi, th_f: C.theta})
    return sp.simplify(sp.expand_trig(sp.expand(T1)))


@lru_cache(maxsize=4)
def cqr_leg_torque(with_J: bool = False) -> sp.Expr:
    """Complete torque of motor 1 from eq. 14 with the exact velocities (see module doc).

    Result (tested)::

        T_1 = m l [l (α_1 + α_s) − R1 α_s sin ϑ + R α_s cos θ_1 + R ω_s² sin θ_1 − g cos ϑ]
              + J (α_1 + α_s),            ϑ = θ_1 + φ,

    independent of the heading β.
    """
    return _cqr_torque("exact", with_J)


@lru_cache(maxsize=1)
def cqr_eq10_leg_torque() -> sp.Expr:
    """The torque that eq. 14 gives from the printed velocities eq. 9 / energy eq. 10 and
    the printed potential eq. 2 (with φ a function of time)."""
    return _cqr_torque("printed", False)


def _s(x):
    return sp.sin(x)


def _c(x):
    return sp.cos(x)


def _eq15_form(k_a1, k_a2, k_w1, k_w2) -> sp.Expr:
    """Eq. 15's form, with the β factors ``k`` of the last two terms of each bracket (where
    the printed and the corrected eq. 15 differ)::

        m l [α_s (R1 Cβ² Sϑ − R Cβ² Sφ Sϑ − R Cφ Cϑ + k_a1 R1 Sϑ − k_a2 R Sφ Sϑ) + α_1 l + g Cϑ
             − ω_s ω_1 (R1 Cβ² Cϑ − R Cβ² Sφ Cϑ + R Cφ Sϑ + k_w1 R1 Cϑ − k_w2 R Sφ Cϑ)]
    """
    m, l, R, R1, g, b, ph = C.m, C.l, C.R, C.R1, C.g, C.beta, C.phi  # noqa: E741
    vt = C.theta + ph
    a_s, a_1, w_s, w_1 = C.alpha_s, C.alpha_1, C.omega_s, C.omega_1
    Cb = _c(b)
    return (
        m
        * l
        * (
            a_s
            * (
                R1 * Cb**2 * _s(vt)
                - R * Cb**2 * _s(ph) * _s(vt)
                - R * _c(ph) * _c(vt)
                + k_a1 * R1 * _s(vt)
                - k_a2 * R * _s(ph) * _s(vt)
            )
            + a_1 * l
            + g * _c(vt)
            - w_s
            * w_1
            * (
                R1 * Cb**2 * _c(vt)
                - R * Cb**2 * _s(ph) * _c(vt)
                + R * _c(ph) * _s(vt)
                + k_w1 * R1 * _c(vt)
                - k_w2 * R * _s(ph) * _c(vt)
            )
        )
    )


def cqr_eq15() -> sp.Expr:
    """Eq. 15 as printed (ϑ = θ_1 + φ)."""
    Cb, Sb = _c(C.beta), _s(C.beta)
    return _eq15_form(Sb * Cb, Sb * Cb, Sb * Cb, Cb**2)


def cqr_eq15_corrected() -> sp.Expr:
    """Eq. 15 with ``Sβ Cβ → Sβ²`` in the α_s and ω_sω_1 brackets and the last term read as
    ``− R Sβ² Sφ Cϑ`` (the pattern of the α_s bracket): equals eq. 18 for every β."""
    Sb2 = _s(C.beta) ** 2
    return _eq15_form(Sb2, Sb2, Sb2, Sb2)


def cqr_eq18() -> sp.Expr:
    """Eq. 18 as printed (straight motion, β = 0, all φ_n = φ)."""
    m, l, R, R1, g, ph = C.m, C.l, C.R, C.R1, C.g, C.phi  # noqa: E741
    vt = C.theta + ph
    a_s, a_1, w_s, w_1 = C.alpha_s, C.alpha_1, C.omega_s, C.omega_1
    return (
        m
        * l
        * (
            a_s * (R1 * _s(vt) - R * _s(ph) * _s(vt) - R * _c(ph) * _c(vt))
            + a_1 * l
            + g * _c(vt)
            - w_s * w_1 * (R1 * _c(vt) - R * _s(ph) * _c(vt) + R * _c(ph) * _s(vt))
        )
    )
