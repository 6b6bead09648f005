"""Symbolic derivation of the tracked robot's equations of motion (paper section 4).

Maggi's formalism (eq. 4.16) with the generalized coordinates
``q = (x_C, y_C, z_C, β, α1, α2)``, the kinematic parameters ``e = (α1, α2)`` and the
constraint matrix of eq. 4.18, ``q̇ = C(q) ė``:

    Σ_j C_ji [d/dt ∂E/∂q̇_j − ∂E/∂q_j] = θ_i,

evaluated with ``q̇ = C ė`` and ``q̈ = C ë + Ċ ė``, which gives
``M(q) ë + c(q, ė) = θ(q, ė)``.  The kinetic energy ``E(q, q̇)`` is built from eqs
4.1–4.13:

* variant ``"consistent"``: track centres offset by ±H/2 (eqs 3.5–3.6),
* variant ``"published"``: the energies exactly as printed in eqs 4.14–4.15 (offset H).

The generalized forces come from the virtual power of the applied forces
(``θ_i = ∂P/∂ė_i``): for ``"published"`` the power whose derivative reproduces eq. 4.19
as printed, for ``"consistent"`` the studio's power (rolling resistance at each track,
dissipative resistances with frozen signs ``σ``).

This module also transcribes eqs 4.19 and 4.20 *as printed* and compares them term by
term with a derivation (:func:`compare_with_printed`).  The differences are documented
in ``docs/derivations.md`` (a test keeps document and code in sync).

sympy is only needed here and in the tests; :mod:`.dynamics` is pure numpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from types import SimpleNamespace

import sympy as sp

from .params import SlopeForm, Variant

__all__ = [
    "Derivation",
    "Discrepancy",
    "Lambdified",
    "PrintedEquation",
    "S",
    "compare_with_printed",
    "constraint_matrix",
    "derive",
    "kinetic_energy_q",
    "canonical",
    "lambdified",
    "printed_eq_4_19",
    "printed_eq_4_20",
    "virtual_power",
]

_real = {"real": True}
_pos = {"positive": True}

#: All symbols of the derivation.
S = SimpleNamespace(
    # parameters (TrackedParams field names)
    r=sp.Symbol("r", **_pos),
    H=sp.Symbol("H", **_pos),
    s1=sp.Symbol("s_1", **_real),
    s2=sp.Symbol("s_2", **_real),
    # internal abbreviations kappa_i = 1 - s_i (keep the expressions small)
    k1=sp.Symbol("kappa_1", **_real),
    k2=sp.Symbol("kappa_2", **_real),
    m=sp.Symbol("m", **_pos),
    m_R=sp.Symbol("m_R", **_pos),
    G=sp.Symbol("G", **_real),
    I_R=sp.Symbol("I_R", **_real),
    I_Z=sp.Symbol("I_Z", **_real),
    I_X=sp.Symbol("I_X", **_real),
    P_u=sp.Symbol("P_u", **_real),
    F_D=sp.Symbol("F_D", **_real),
    F_w=sp.Symbol("F_w", **_real),
    W_t1=sp.Symbol("W_t1", **_real),
    W_t2=sp.Symbol("W_t2", **_real),
    M_p=sp.Symbol("M_p", **_real),
    gamma=sp.Symbol("gamma", **_real),
    # drive torques
    M_n1=sp.Symbol("M_n1", **_real),
    M_n2=sp.Symbol("M_n2", **_real),
    # frozen signs of the dissipative resistances (consistent variant)
    sig_V=sp.Symbol("sigma_V", **_real),  # sign of V_C (F_D)
    sig_1=sp.Symbol("sigma_1", **_real),  # sign of v_1 (W_t1)
    sig_2=sp.Symbol("sigma_2", **_real),  # sign of v_2 (W_t2)
    sig_b=sp.Symbol("sigma_beta", **_real),  # sign of beta_dot (M_p)
    # generalized coordinates, velocities, accelerations
    x=sp.Symbol("x_C", **_real),
    y=sp.Symbol("y_C", **_real),
    z=sp.Symbol("z_C", **_real),
    beta=sp.Symbol("beta", **_real),
    a1=sp.Symbol("alpha_1", **_real),
    a2=sp.Symbol("alpha_2", **_real),
    xd=sp.Symbol("xdot_C", **_real),
    yd=sp.Symbol("ydot_C", **_real),
    zd=sp.Symbol("zdot_C", **_real),
    bd=sp.Symbol("betadot", **_real),
    ad1=sp.Symbol("alphadot_1", **_real),
    ad2=sp.Symbol("alphadot_2", **_real),
    add1=sp.Symbol("alphaddot_1", **_real),
    add2=sp.Symbol("alphaddot_2", **_real),
)

Q = (S.x, S.y, S.z, S.beta, S.a1, S.a2)
QD = (S.xd, S.yd, S.zd, S.bd, S.ad1, S.ad2)
ED = (S.ad1, S.ad2)
EDD = (S.add1, S.add2)
COORD_NAMES = ("x", "y", "z", "beta", "alpha1", "alpha2")
#: Parameter symbols in the order of the lambdified functions' ``params`` argument.
PARAM_NAMES = (
    "r", "H", "s1", "s2", "m", "m_R", "G", "I_R", "I_Z", "I_X",
    "P_u", "F_D", "F_w", "W_t1", "W_t2", "M_p",
)  # fmt: skip
PARAM_SYMBOLS = tuple(getattr(S, n) for n in PARAM_NAMES)
#: Force symbols used to split the right-hand side term by term.
FORCE_NAMES = ("M_n1", "M_n2", "P_u", "F_D", "G", "F_w", "W_t1", "W_t2", "M_p")
SIGN_SYMBOLS = (S.sig_V, S.sig_1, S.sig_2, S.sig_b)


def _check(variant: str, slope_form: str) -> None:
    if variant not in ("consistent", "published"):
        raise ValueError(f"variant must be 'consistent' or 'published', got {variant!r}")
    if slope_form not in ("printed", "corrected"):
        raise ValueError(f"slope_form must be 'printed' or 'corrected', got {slope_form!r}")


def _direction(slope_form: SlopeForm) -> sp.Matrix:
    b, g = S.beta, S.gamma
    if slope_form == "printed":  # eq. 3.2 / 4.18 as printed
        return sp.Matrix([sp.sin(b), sp.cos(b) * sp.cos(g), sp.sin(g)])
    return sp.Matrix([sp.sin(b), sp.cos(b) * sp.cos(g), sp.cos(b) * sp.sin(g)])


def constraint_matrix(slope_form: SlopeForm = "printed", *, kappa: bool = False) -> sp.Matrix:
    """The 6×2 matrix ``C`` of eq. 4.18 (``q̇ = C ė``); ``corrected`` replaces row z.

    ``kappa=True`` writes ``κ_i`` for ``1 − s_i`` (internal form).
    """
    k1, k2 = (S.k1, S.k2) if kappa else (1 - S.s1, 1 - S.s2)
    d = _direction(slope_form)
    C = sp.zeros(6, 2)
    for row in range(3):
        C[row, 0] = S.r * k1 * d[row] / 2
        C[row, 1] = S.r * k2 * d[row] / 2
    C[3, 0] = -S.r * k1 / S.H
    C[3, 1] = S.r * k2 / S.H
    C[4, 0] = 1
    C[5, 1] = 1
    return C


def kinetic_energy_q(
    variant: Variant = "consistent",
    slope_form: SlopeForm = "printed",
    m_F: sp.Expr | None = None,
    m_G: sp.Expr | None = None,
) -> sp.Expr:
    """Kinetic energy ``E(q, q̇)`` of eq. 4.1 (eqs 4.3, 4.13/4.14, 4.15).

    ``consistent``: track centres at ±H/2 with the offset velocities of eqs 3.5–3.6
    (``corrected`` slope: offsets in the inclined plane, ``∓ ½ H β̇ h``).
    ``published``: eq. 4.15 as printed (offset H, eq. 3.5 directions).
    ``m_F``/``m_G`` (default ``m``) allow unequal track masses to show that the
    offset cross terms only cancel for ``m_F = m_G``.
    """
    _check(variant, slope_form)
    m_F = S.m if m_F is None else m_F
    m_G = S.m if m_G is None else m_G
    vC = sp.Matrix([S.xd, S.yd, S.zd])
    if variant == "published":
        off = S.H * S.bd * sp.Matrix([sp.sin(S.beta), sp.cos(S.beta), 0])
    elif slope_form == "printed":
        off = S.H / 2 * S.bd * sp.Matrix([sp.sin(S.beta), sp.cos(S.beta), 0])
    else:
        off = S.H / 2 * S.bd * _direction("corrected")
    vF, vG = vC - off, vC + off
    E_R = sp.Rational(1, 2) * S.m_R * vC.dot(vC) + sp.Rational(1, 2) * S.I_R * S.bd**2
    E_M1 = m_F * vF.dot(vF) / 2 + S.I_X * S.ad1**2 / 2 + S.I_Z * S.bd**2 / 2
    E_M2 = m_G * vG.dot(vG) / 2 + S.I_X * S.ad2**2 / 2 + S.I_Z * S.bd**2 / 2
    return E_R + E_M1 + E_M2


def virtual_power(
    variant: Variant = "consistent", slope_form: SlopeForm = "printed", *, kappa: bool = False
) -> sp.Expr:
    """Power ``P(q, ė)`` of the applied forces; ``θ_i = ∂P/∂ė_i`` (signs σ frozen).

    ``published`` (its derivative is eq. 4.19 as printed)::

        P = Σ M_ni α̇_i − (P_u + F_D) V − (G − F_w) ż − ½ Σ W_ti v_i − M_p β̇

    ``consistent``::

        P = Σ M_ni α̇_i − P_u V − σ_V F_D V − (G − F_w) ż − Σ σ_i W_ti v_i − σ_β M_p β̇

    with ``v_i = r (1 − s_i) α̇_i``, ``V = (v1 + v2)/2``, ``β̇`` and ``ż`` from eq. 4.18
    (``ż = V sin γ`` printed, ``V cos β sin γ`` corrected).
    """
    _check(variant, slope_form)
    C = constraint_matrix(slope_form, kappa=kappa)
    ed = sp.Matrix(ED)
    k1, k2 = (S.k1, S.k2) if kappa else (1 - S.s1, 1 - S.s2)
    v1 = S.r * k1 * S.ad1
    v2 = S.r * k2 * S.ad2
    V = (v1 + v2) / 2
    zd = (C[2, :] * ed)[0]
    bd = (C[3, :] * ed)[0]
    P = S.M_n1 * S.ad1 + S.M_n2 * S.ad2 - (S.G - S.F_w) * zd - S.P_u * V
    if variant == "published":
        P += -S.F_D * V - (S.W_t1 * v1 + S.W_t2 * v2) / 2 - S.M_p * bd
    else:
        P += -S.sig_V * S.F_D * V - S.sig_1 * S.W_t1 * v1 - S.sig_2 * S.W_t2 * v2
        P += -S.sig_b * S.M_p * bd
    return P


@dataclass(frozen=True)
class Derivation:
    """Result of :func:`derive` for one variant and slope form."""

    variant: str
    slope_form: str
    C: sp.Matrix  # 6×2, eq. 4.18
    E_q: sp.Expr  # E(q, q̇)
    E_e: sp.Expr  # E(q, ė) = ½ ėᵀ M ė
    M: sp.Matrix  # 2×2 mass matrix
    c: sp.Matrix  # 2×1 velocity terms
    theta: sp.Matrix  # 2×1 generalized forces (incl. M_n, signs σ)
    #: lhs_terms[i][name]: contribution C_ji [d/dt ∂E/∂q̇_j − ∂E/∂q_j] of coordinate j
    lhs_terms: tuple[dict[str, sp.Expr], dict[str, sp.Expr]]


_sb, _cb, _sg, _cg = sp.symbols("sb cb sg cg", real=True)
_TRIG = {sp.sin(S.beta): _sb, sp.cos(S.beta): _cb, sp.sin(S.gamma): _sg, sp.cos(S.gamma): _cg}
_UNTRIG = {v: k for k, v in _TRIG.items()}
_TO_KAPPA = {S.s1: 1 - S.k1, S.s2: 1 - S.k2}
_FROM_KAPPA = {S.k1: 1 - S.s1, S.k2: 1 - S.s2}


def canonical(e: sp.Expr) -> sp.Expr:
    """Canonical form of a polynomial in sin/cos of β and γ (rational in the rest).

    ``s_i`` is written as ``1 − κ_i``; the result is expanded and reduced with
    ``cos² = 1 − sin²`` so that two expressions are equal iff their canonical forms are
    identical (much faster than ``trigsimp``).
    """
    e = sp.expand(sp.sympify(e).subs(_TO_KAPPA).xreplace(_TRIG))
    poly = sp.Poly(e, _cb, _cg)
    out = sp.Integer(0)
    for (i, j), coef in poly.terms():
        out += (
            coef
            * _cb ** (i % 2)
            * (1 - _sb**2) ** (i // 2)
            * _cg ** (j % 2)
            * (1 - _sg**2) ** (j // 2)
        )
    return sp.expand(out).xreplace(_UNTRIG)


def _simp(e: sp.Expr) -> sp.Expr:
    """Canonical form, written back with ``1 − s_i`` (factored for readability)."""
    return sp.factor_terms(canonical(e)).xreplace(_FROM_KAPPA)


@lru_cache(maxsize=8)
def derive(variant: Variant = "consistent", slope_form: SlopeForm = "printed") -> Derivation:
    """Derive ``M ë + c = θ`` by Maggi's formalism (eq. 4.16) with C of eq. 4.18."""
    _check(variant, slope_form)
    C = constraint_matrix(slope_form, kappa=True)
    E = kinetic_energy_q(variant, slope_form)
    ed, edd = sp.Matrix(ED), sp.Matrix(EDD)
    qd_e = C * ed  # q̇ = C ė
    Cdot = sum((sp.diff(C, qk) * qd_e[k] for k, qk in enumerate(Q)), sp.zeros(6, 2))
    qdd_e = C * edd + Cdot * ed  # q̈ = C ë + Ċ ė
    qdd_sym = sp.symbols("qdd0:6", real=True)
    sub_qd = dict(zip(QD, qd_e, strict=True))
    sub_qdd = dict(zip(qdd_sym, qdd_e, strict=True))
    bracket = []
    for j in range(6):
        p_j = sp.diff(E, QD[j])
        dt_p_j = sum(
            sp.diff(p_j, Q[k]) * QD[k] + sp.diff(p_j, QD[k]) * qdd_sym[k] for k in range(6)
        )
        bracket.append((dt_p_j - sp.diff(E, Q[j])).subs(sub_qdd).subs(sub_qd))
    terms_k = [[sp.expand(C[j, i] * bracket[j]) for j in range(6)] for i in range(2)]
    lhs = [sum(row) for row in terms_k]
    M = sp.Matrix(2, 2, lambda i, k: _simp(sp.diff(lhs[i], edd[k])))
    c = sp.Matrix([_simp(lhs[i].subs({S.add1: 0, S.add2: 0})) for i in range(2)])
    lhs_terms = tuple({COORD_NAMES[j]: _simp(terms_k[i][j]) for j in range(6)} for i in range(2))
    P = virtual_power(variant, slope_form)
    theta = sp.Matrix([sp.expand(sp.diff(P, e)) for e in ED])
    E_e = _simp(E.subs(sub_qd))
    return Derivation(variant, slope_form, C.xreplace(_FROM_KAPPA), E, E_e, M, c, theta, lhs_terms)


def printed_eq_4_19() -> sp.Matrix:
    """Eq. 4.19 transcribed exactly as printed (θ_1, θ_2)."""
    half = sp.Rational(1, 2)
    sg = sp.sin(S.gamma)
    rows = []
    for Mn, s, Wt, sgn in ((S.M_n1, S.s1, S.W_t1, 1), (S.M_n2, S.s2, S.W_t2, -1)):
        bracket = -half * S.P_u - half * S.F_D - half * S.G * sg + half * S.F_w * sg - half * Wt
        rows.append(Mn + bracket * S.r * (1 - s) + sgn * S.M_p * S.r * (1 - s) / S.H)
    return sp.Matrix(rows)


@dataclass(frozen=True)
class PrintedEquation:
    """One row of eq. 4.20 as printed, split into its printed terms."""

    lhs: dict[str, sp.Expr]  # keyed by coordinate name (COORD_NAMES)
    rhs: sp.Expr


def printed_eq_4_20() -> tuple[PrintedEquation, PrintedEquation]:
    """Eq. 4.20 transcribed exactly as printed (both rows, term by term)."""
    r, H, s1, s2 = S.r, S.H, S.s1, S.s2
    b, g = S.beta, S.gamma
    half = sp.Rational(1, 2)
    acc = r / 2 * (S.add1 * (1 - s1) + S.add2 * (1 - s2))
    vel = r / 2 * (S.ad1 * (1 - s1) + S.ad2 * (1 - s2))
    turn = (r * S.ad2 * (1 - s2) - r * S.ad1 * (1 - s1)) / H
    turn_acc = (r * S.add2 * (1 - s2) - r * S.add1 * (1 - s1)) / H
    mt = S.m_R + 2 * S.m
    J = S.I_R + 2 * S.I_Z + 2 * S.m * H**2
    sg = sp.sin(g)
    rows = []
    # the printed M_p sign is "+" in both rows of 4.20
    for s, add, Mn, Wt in ((s1, S.add1, S.M_n1, S.W_t1), (s2, S.add2, S.M_n2, S.W_t2)):
        lhs = {
            "x": (acc * sp.sin(b) + vel * turn * sp.cos(b)) * mt * half * r * (1 - s) * sp.sin(b),
            "y": (acc * sp.cos(b) * sp.cos(g) - vel * turn * sp.sin(b) * sp.cos(g))
            * mt
            * half
            * r
            * (1 - s)
            * sp.cos(b)
            * sp.cos(g),
            "z": (acc * sg) * mt * half * r * (1 - s) * sg,
            # the printed "−" in front of the rotational term, in both rows
            "beta": -turn_acc * J * r * (1 - s) / H,
            "alpha1": S.I_X * add if s is s1 else sp.Integer(0),
            "alpha2": S.I_X * add if s is s2 else sp.Integer(0),
        }
        bracket = -half * S.P_u - half * S.F_D - half * S.G * sg + half * S.F_w * sg - half * Wt
        rhs = Mn + bracket * r * (1 - s) + S.M_p * r * (1 - s) / H
        rows.append(PrintedEquation(lhs=lhs, rhs=rhs))
    return rows[0], rows[1]


@dataclass(frozen=True)
class Discrepancy:
    """A term where the print differs from the derivation.

    ``id`` is ``"<eq>/eq<row>/<part>"``: ``4.19/eq1/W_t1``, ``4.20/eq2/lhs/beta``,
    ``4.20/eq2/rhs/M_p`` …
    """

    id: str
    equation: str
    row: int
    term: str
    printed: sp.Expr
    derived: sp.Expr
    #: True if the difference vanishes when every frozen sign σ is +1 (forward motion,
    #: positive turning rate), i.e. only the direction dependence differs.
    sign_only: bool = False

    def __str__(self) -> str:
        return f"{self.id}: printed {self.printed}  vs  derived {self.derived}"


def _force_split(expr: sp.Expr) -> dict[str, sp.Expr]:
    """Split a generalized force (linear in the force symbols) term by term."""
    expr = sp.expand(expr)
    out = {}
    for name in FORCE_NAMES:
        sym = getattr(S, name)
        out[name] = sp.expand(sym * sp.diff(expr, sym))
    rest = canonical(expr - sum(out.values()))
    if rest != 0:  # pragma: no cover - guards the transcription
        out["other"] = rest
    return out


def _differs(a: sp.Expr, b: sp.Expr) -> bool:
    return canonical(a - b) != 0


def _make(id_: str, eq: str, row: int, term: str, printed: sp.Expr, derived: sp.Expr):
    forward = {sig: 1 for sig in SIGN_SYMBOLS}
    sign_only = not _differs(printed, derived.subs(forward))
    return Discrepancy(id_, eq, row, term, printed, derived, sign_only)


def compare_with_printed(
    variant: Variant = "published", slope_form: SlopeForm = "printed"
) -> list[Discrepancy]:
    """Compare eqs 4.19 and 4.20 as printed with :func:`derive` term by term.

    Left side of 4.20: one term per generalized coordinate (x, y, z, β, α_i), i.e. the
    Maggi summand ``C_ji [d/dt ∂E/∂q̇_j − ∂E/∂q_j]``.  Right side of 4.20 and eq. 4.19:
    one term per force symbol (M_n, P_u, F_D, G, F_w, W_t1, W_t2, M_p).  Returns the
    terms that differ, in a stable order.
    """
    d = derive(variant, slope_form)
    out: list[Discrepancy] = []
    derived_theta = [_force_split(d.theta[i]) for i in range(2)]
    printed_419 = printed_eq_4_19()
    for i in range(2):
        pr = _force_split(printed_419[i])
        for name in FORCE_NAMES:
            if _differs(pr[name], derived_theta[i][name]):
                out.append(
                    _make(
                        f"4.19/eq{i + 1}/{name}",
                        "4.19",
                        i + 1,
                        name,
                        pr[name],
                        derived_theta[i][name],
                    )
                )
    printed_420 = printed_eq_4_20()
    for i in range(2):
        row = printed_420[i]
        for name in COORD_NAMES:
            if _differs(row.lhs[name], d.lhs_terms[i][name]):
                out.append(
                    _make(
                        f"4.20/eq{i + 1}/lhs/{name}",
                        "4.20",
                        i + 1,
                        f"lhs/{name}",
                        row.lhs[name],
                        d.lhs_terms[i][name],
                    )
                )
        pr = _force_split(row.rhs)
        for name in FORCE_NAMES:
            if _differs(pr[name], derived_theta[i][name]):
                out.append(
                    _make(
                        f"4.20/eq{i + 1}/rhs/{name}",
                        "4.20",
                        i + 1,
                        f"rhs/{name}",
                        pr[name],
                        derived_theta[i][name],
                    )
                )
    return out


@dataclass(frozen=True)
class Lambdified:
    """numpy callables of a derivation.

    ``M(beta, gamma, *params)``, ``c(ad1, ad2, beta, gamma, *params)``,
    ``theta(ad1, ad2, beta, gamma, M_n1, M_n2, sig_V, sig_1, sig_2, sig_b, *params)``,
    ``E(ad1, ad2, beta, gamma, *params)``; ``params`` in :data:`PARAM_NAMES` order.
    Each returns nested lists (M: 2×2, c/theta: 2) of arrays.
    """

    M: object
    c: object
    theta: object
    E: object


@lru_cache(maxsize=8)
def lambdified(variant: Variant = "consistent", slope_form: SlopeForm = "printed") -> Lambdified:
    """Lambdify :func:`derive` (cached) for numeric comparisons."""
    d = derive(variant, slope_form)
    geo = (S.beta, S.gamma)
    vel = (S.ad1, S.ad2)
    return Lambdified(
        M=sp.lambdify((*geo, *PARAM_SYMBOLS), d.M.tolist(), "numpy"),
        c=sp.lambdify((*vel, *geo, *PARAM_SYMBOLS), list(d.c), "numpy"),
        theta=sp.lambdify(
            (*vel, *geo, S.M_n1, S.M_n2, *SIGN_SYMBOLS, *PARAM_SYMBOLS), list(d.theta), "numpy"
        ),
        E=sp.lambdify((*vel, *geo, *PARAM_SYMBOLS), d.E_e, "numpy"),
    )
