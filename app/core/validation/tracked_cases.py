"""Validation cases of the tracked in-pipe robot (paper: *Virtual prototyping, design and
analysis of an in-pipe inspection mobile robot*).

Kinematics 3.1–3.6 with slip, the constraint matrix 4.18, the generalized forces 4.19, the
equations of motion 4.20 (printed vs derived, the mass matrix, against MuJoCo built from the
section-8 data), the section-8 run of Fig. 11 c–e, the operating envelope of section 6, the
positioning-drive torques of section 5 (MuJoCo's static solution on the exported MJCF) and
the HS-7950TH selection.  Each paper value is the stated figure or the printed equation
evaluated here by hand; each check is independent of the studio's code path.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.tracked.derivation import constraint_matrix as sympy_constraint_matrix
from app.core.tracked.drives import holding_torques, load_case
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.envelope import PAPER_ENVELOPE, envelope
from app.core.tracked.kinematics import body_velocities, track_slip
from app.core.tracked.mechanism import DRIVE_KINDS, JOINT_NAMES, Joints, Mechanism
from app.core.tracked.params import get_preset
from app.core.tracked.profiles import StraightProfile
from app.core.tracked.servos import DEFAULT_SERVO, KGF_CM, PAPER_PEAKS, SERVOS, rate_drives
from app.core.tracked.simulate import simulate

from . import engines
from .cases import case
from .rows import Curve, Plot, Row, Value, make_row

DOC_D = "docs/derivations.md#discrepancies"
DOC_DRIVES = "docs/derivations.md#drive-torques-appcoretrackeddrivespy"
DOC_ENV = "docs/mechanism.md#4-auto-fit-and-envelope"
MJ_PLANAR = (
    "MuJoCo: frame, track modules and sprockets built from the section-8 data "
    "(app/core/validation/mujoco_tracked.py), mj_inverse along q̇ = C ė, projected by Cᵀ"
)
MJ_EXPORT = (
    "MuJoCo: the studio's exported MJCF (closed loops as connect equalities), mj_inverse at "
    "the configured keyframe with the loop forces that leave the passive joints unloaded"
)


def _p8():
    return get_preset("paper-section-8")


def _row(**kw) -> Row:
    return make_row(family="tracked", **kw)


def _mujoco_value(fn, label: str = "MuJoCo"):
    """(Value, missing) from ``fn()`` if MuJoCo is installed."""
    if engines.mujoco() is None:
        return Value(label=label, text="not installed"), engines.MUJOCO_MISSING
    return Value(label=label, value=float(fn())), ""


# ----------------------------------------------------------------- kinematics 3.1–3.6
@case("tracked-kinematics", "tracked")
def kinematics() -> list[Row]:
    p = _p8()
    ad1, ad2, beta = 3.0, 5.0, 0.4
    bv = body_velocities(p, ad1, ad2, beta, 0.0)
    v1, v2 = p.r * (1 - p.s1) * ad1, p.r * (1 - p.s2) * ad2  # by hand
    V, bd = (v1 + v2) / 2, (v2 - v1) / p.H
    # eq. 3.5 as printed: ẋ_F = ẋ_C − ½ H β̇ sin β, ẏ_F = ẏ_C − ½ H β̇ cos β
    vf_print = math.hypot(
        V * math.sin(beta) - 0.5 * p.H * bd * math.sin(beta),
        V * math.cos(beta) - 0.5 * p.H * bd * math.cos(beta),
    )
    vg_print = math.hypot(
        V * math.sin(beta) + 0.5 * p.H * bd * math.sin(beta),
        V * math.cos(beta) + 0.5 * p.H * bd * math.cos(beta),
    )
    closed = "closed form: v_i = r(1 − s_i) α̇_i, V = (v1 + v2)/2, β̇ = (v2 − v1)/H, V_F = |v1|, V_G = |v2|"
    state = "section-8 data, α̇ = (3, 5) rad/s, β = 0.4 rad, γ = 0"

    def row(name, source, quantity, unit, printed, studio, check):
        """A row of the planar kinematics: printed form, the studio's value, closed form."""
        return _row(
            id=f"tracked/{name}",
            source=source,
            quantity=f"{quantity} ({state})",
            unit=unit,
            paper=Value(label=printed[0], value=printed[1]),
            studio=[Value(label="body_velocities", value=float(studio))],
            check=Value(label=check[0], value=check[1]),
            check_method=closed,
            tol=1e-12,
        )

    rows = [
        row(
            "eq3.1-3.2/V_C",
            "eqs 3.1, 3.2",
            "speed of C with slip",
            "m/s",
            ("eq. 3.2 as printed", V),
            bv.V_C,
            ("closed form", V),
        ),
        row(
            "eq3.2/beta_dot",
            "eq. 3.2",
            "turning rate β̇",
            "rad/s",
            ("eq. 3.2 as printed", bd),
            bv.beta_dot,
            ("closed form", bd),
        ),
        row(
            "eq3.4-3.6/V_F",
            "eqs 3.4, 3.5",
            "speed of the track centre F",
            "m/s",
            ("eq. 3.5 as printed", vf_print),
            bv.V_F,
            ("closed form |v1|", abs(v1)),
        ),
        row(
            "eq3.4-3.6/V_G",
            "eqs 3.4, 3.6",
            "speed of the track centre G",
            "m/s",
            ("eq. 3.6 as printed", vg_print),
            bv.V_G,
            ("closed form |v2|", abs(v2)),
        ),
    ]
    # D1: the printed slope kinematics along the contour line of a 30° slope
    b, g = math.pi / 2, math.radians(30.0)
    printed = math.sqrt(math.sin(b) ** 2 + (math.cos(b) * math.cos(g)) ** 2 + math.sin(g) ** 2)
    corr = body_velocities(p, 1.0, 1.0, b, g, slope_form="corrected")
    prin = body_velocities(p, 1.0, 1.0, b, g, slope_form="printed")
    Vn = p.r * (1 - p.s1)
    rows.append(
        _row(
            id="tracked/eq3.2/slope-speed",
            source="eq. 3.2 (slope), eq. 4.18 rows 1–3",
            quantity="|v_C| / V driving along the contour line of a 30° slope (β = 90°, γ = 30°)",
            unit="1",
            paper=Value(label="eq. 3.2 as printed", value=printed),
            studio=[
                Value(label="slope form corrected", value=float(corr.V_C) / Vn),
                Value(
                    label="slope form printed (default)", value=float(prin.V_C) / Vn, role="print"
                ),
            ],
            check=Value(label="motion on the inclined plane", value=1.0),
            check_method="closed form: a point moving on a plane at speed V has |v| = V",
            tol=1e-12,
            differs_because="D1: eq. 3.2 is not a motion on the inclined plane for β ≠ 0, γ ≠ 0 "
            "(|v_C|² = V²(1 + sin²β sin²γ), ż lacks cos β); the studio offers the corrected form",
            doc=DOC_D,
        )
    )
    n, dL, L = 12, 0.02e-3, 0.17
    rows.append(
        _row(
            id="tracked/eq3.3/slip",
            source="eq. 3.3",
            quantity="track slip s for n = 12 treads, dL = 0.02 mm (section 8), L = 170 mm",
            unit="1",
            paper=Value(label="eq. 3.3 as printed", value=(n - 1) * dL / L),
            studio=[Value(label="track_slip", value=float(track_slip(n, dL, L)))],
            check=Value(label="closed form (n − 1) dL / L", value=(n - 1) * dL / L),
            check_method="closed form; section 8's s = 0.011 cannot be recomputed (L and n are "
            "not given; it would need L/(n − 1) = 1.8 mm, D9), so s is a parameter",
            tol=1e-12,
        )
    )
    return rows


# ----------------------------------------------------------------- eq. 4.18
@case("tracked-constraints", "tracked")
def constraints() -> list[Row]:
    p = _p8()
    beta, gamma = 0.4, 0.2
    studio = TrackedModel(p).constraint_matrix(beta, gamma)
    sym = sympy_constraint_matrix("printed")
    from app.core.tracked.derivation import S

    subs = {S.r: p.r, S.s1: p.s1, S.s2: p.s2, S.H: p.H, S.beta: beta, S.gamma: gamma}
    sym_val = np.array(sym.subs(subs).evalf(), dtype=float)
    a1, a2 = 0.5 * p.r * (1 - p.s1), 0.5 * p.r * (1 - p.s2)
    sb, cb, sg, cg = math.sin(beta), math.cos(beta), math.sin(gamma), math.cos(gamma)
    printed = np.array(  # eq. 4.18 as printed, by hand
        [
            [a1 * sb, a2 * sb],
            [a1 * cb * cg, a2 * cb * cg],
            [a1 * sg, a2 * sg],
            [-p.r * (1 - p.s1) / p.H, p.r * (1 - p.s2) / p.H],
            [1, 0],
            [0, 1],
        ]
    )
    return [
        _row(
            id="tracked/eq4.18/C",
            source="eq. 4.18",
            quantity="constraint matrix C(β = 0.4, γ = 0.2), Frobenius norm (section-8 data)",
            unit="m, 1",
            paper=Value(label="eq. 4.18 as printed", value=float(np.linalg.norm(printed))),
            studio=[
                Value(label="TrackedModel.constraint_matrix", value=float(np.linalg.norm(studio)))
            ],
            check=Value(
                label="sympy derivation",
                value=float(np.linalg.norm(sym_val)),
                text=f"max |Δ| to the studio {np.max(np.abs(sym_val - studio)):.1e}",
            ),
            check_method="sympy: derivation.constraint_matrix('printed') evaluated",
            tol=1e-12,
        )
    ]


# ----------------------------------------------------------------- eq. 4.19
def _virtual_power_forces(p, ed, beta, gamma):
    """θ_i = ∂P/∂ė_i by central differences of the physical virtual power (D5, D6)."""

    def power(e):
        v1, v2 = p.r * (1 - p.s1) * e[0], p.r * (1 - p.s2) * e[1]
        V, bd = (v1 + v2) / 2, (v2 - v1) / p.H
        zdot = V * math.sin(gamma)  # printed slope form
        return (
            -p.P_u * V
            - p.F_D * abs(V)
            - (p.G - p.F_w) * zdot
            - p.W_t1 * abs(v1)
            - p.W_t2 * abs(v2)
            - p.M_p * abs(bd)
        )

    h = 1e-6
    out = []
    for i in range(2):
        e_hi, e_lo = list(ed), list(ed)
        e_hi[i] += h
        e_lo[i] -= h
        out.append((power(e_hi) - power(e_lo)) / (2 * h))
    return out


@case("tracked-forces", "tracked")
def forces() -> list[Row]:
    p = _p8().model_copy(update={"F_D": 1.5, "W_t1": 2.0, "W_t2": 3.0, "M_p": 0.4})
    ed, beta, gamma = (4.0, 6.0), 0.3, 0.2
    cons = TrackedModel(p).generalized_forces(np.array(ed), beta, gamma)
    publ = TrackedModel(p, variant="published").generalized_forces(np.array(ed), beta, gamma)
    check = _virtual_power_forces(p, ed, beta, gamma)
    rows = []
    for i in range(2):
        k = 1 - p.s1 if i == 0 else 1 - p.s2
        W = p.W_t1 if i == 0 else p.W_t2
        sign = 1 if i == 0 else -1
        printed = (  # eq. 4.19 row i as printed
            (
                -0.5 * p.P_u
                - 0.5 * p.F_D
                - 0.5 * p.G * math.sin(gamma)
                + 0.5 * p.F_w * math.sin(gamma)
                - 0.5 * W
            )
            * p.r
            * k
            + sign * p.M_p * p.r * k / p.H
        )
        rows.append(
            _row(
                id=f"tracked/eq4.19/theta{i + 1}",
                source="eq. 4.19",
                quantity=f"generalized force θ_{i + 1} without M_n (section-8 data with F_D = 1.5 N, "
                "W_t = 2 / 3 N, M_p = 0.4 N·m; α̇ = (4, 6) rad/s, β = 0.3, γ = 0.2)",
                unit="N·m",
                paper=Value(label="eq. 4.19 as printed", value=printed),
                studio=[
                    Value(label="consistent variant", value=float(cons[i])),
                    Value(label="published variant", value=float(publ[i]), role="print"),
                ],
                check=Value(label="virtual power", value=check[i]),
                check_method="closed form: ∂P/∂ė_i by central differences of the virtual power "
                "P = −P_u V − F_D|V| − (G − F_w) ż − Σ W_ti |v_i| − M_p |β̇|",
                tol=1e-7,
                differs_because="D5: eq. 4.19 halves each track's rolling resistance W_ti "
                "(its power is −W_ti v_i at that track)",
                doc=DOC_D,
            )
        )
    # eq. 4.20's right side of the second equation prints + M_p r(1 − s2)/H (4.19: −)
    k2 = p.r * (1 - p.s2)
    rhs2 = rows[1].paper.value + 2 * p.M_p * k2 / p.H
    rows.append(
        _row(
            id="tracked/eq4.20/rhs2",
            source="eq. 4.20 (right side of the second equation)",
            quantity="generalized force of the second equation without M_n (same state as eq. 4.19)",
            unit="N·m",
            paper=Value(label="eq. 4.20 as printed", value=rhs2),
            studio=[
                Value(label="consistent variant", value=float(cons[1])),
                Value(label="published variant (4.19's sign)", value=float(publ[1]), role="other"),
            ],
            check=Value(label="virtual power", value=check[1]),
            check_method="closed form: ∂P/∂ė_2 by central differences of the virtual power",
            tol=1e-7,
            differs_because="D4: eq. 4.20 prints + M_p r(1 − s2)/H where eq. 4.19 and the virtual "
            "power of −M_p β̇ give −; and D5 (½ W_t2)",
            doc=DOC_D,
        )
    )
    return rows


# ----------------------------------------------------------------- eq. 4.20
def _printed_mass_matrix(p, beta=0.0, gamma=0.0):
    """The 2×2 matrix of ë in eq. 4.20 as printed (the second row's β̈ term with its sign)."""
    mt = p.m_R + 2 * p.m
    J = p.I_R + 2 * p.I_Z + 2 * p.m * p.H**2
    k1, k2 = p.r * (1 - p.s1), p.r * (1 - p.s2)
    dd = math.sin(beta) ** 2 + (math.cos(beta) * math.cos(gamma)) ** 2 + math.sin(gamma) ** 2
    a1, a2 = k1 / 2, k2 / 2
    # β̈ = (k2 α̈2 − k1 α̈1)/H;  row 1: − β̈ J k1/H;  row 2 (printed): − β̈ J k2/H
    return np.array(
        [
            [
                mt * dd * a1 * a1 + J * k1 * k1 / p.H**2 + p.I_X,
                mt * dd * a1 * a2 - J * k1 * k2 / p.H**2,
            ],
            [
                mt * dd * a2 * a1 + J * k2 * k1 / p.H**2,
                mt * dd * a2 * a2 - J * k2 * k2 / p.H**2 + p.I_X,
            ],
        ]
    )


@case("tracked-eom", "tracked")
def equations_of_motion() -> list[Row]:
    p = _p8()
    cons = TrackedModel(p).mass_matrix(0.0, 0.0)
    publ = TrackedModel(p, variant="published").mass_matrix(0.0, 0.0)
    printed = _printed_mass_matrix(p)
    mj = None
    if engines.mujoco() is not None:
        from .mujoco_tracked import PlanarTracks

        mj = PlanarTracks(p).mass_matrix(0.0)
    missing = "" if mj is not None else engines.MUJOCO_MISSING

    def mjv(x, label="MuJoCo"):
        return (
            Value(label=label, value=float(x))
            if mj is not None
            else Value(label=label, text="not installed")
        )

    data = "section-8 data, β = γ = 0"

    def matrix_row(name, source, quantity, of, published_role, check_method, tol, **kw):
        """A combination ``of(M)`` of the mass matrix: printed, both variants, MuJoCo."""
        return _row(
            id=f"tracked/eq4.20/{name}",
            source=source,
            quantity=f"{quantity} ({data})",
            unit="kg·m²",
            paper=Value(label="eq. 4.20 as printed", value=float(of(printed))),
            studio=[
                Value(label="consistent variant", value=float(of(cons))),
                Value(label="published variant", value=float(of(publ)), role=published_role),
            ],
            check=mjv(0.0 if mj is None else of(mj)),
            check_method=check_method,
            tol=tol,
            doc=DOC_D,
            missing=missing,
            **kw,
        )

    rows = [
        matrix_row(
            "symmetry",
            "eqs 4.16–4.18 (Maggi), 4.20",
            "mass matrix asymmetry M₁₂ − M₂₁",
            lambda M: M[0, 1] - M[1, 0],
            "other",
            MJ_PLANAR,
            1e-12,
            paper_tol=1e-9,
            differs_because="D3: the second equation's rotational term is printed with −; "
            "Maggi's summand C₄₂ J β̈ has + (C₄₂ = +r(1 − s2)/H), so the printed matrix is not "
            "symmetric and an antisymmetric torque pair drives both tracks forwards",
        ),
        matrix_row(
            "turn-inertia",
            "eqs 4.14–4.17 (Maggi), 4.20",
            "turn-in-place inertia per sprocket M₁₁ − M₁₂ = 2J(r(1 − s)/H)² + I_X",
            lambda M: M[0, 0] - M[0, 1],
            "print",
            MJ_PLANAR + " (tracks at ±H/2)",
            1e-8,  # the sprockets carry 1e-12 kg·m² (MuJoCo needs a positive inertia)
            differs_because="D2: eqs 4.14–4.15 offset each track by H instead of H/2 (eqs 3.5–3.6), "
            "so the turning inertia is I_R + 2I_Z + 2mH² instead of I_R + 2I_Z + mH²/2",
        ),
        matrix_row(
            "straight-inertia",
            "eq. 4.20, section 8",
            "straight-line inertia per sprocket M₁₁ + M₁₂ = (m_R + 2m) r²(1 − s)²/2 + I_X",
            lambda M: M[0, 0] + M[0, 1],
            "print",
            MJ_PLANAR,
            1e-8,  # the sprockets carry 1e-12 kg·m² (MuJoCo needs a positive inertia)
        ),
    ]
    rows.append(_kinetic_energy_row(p))
    return rows


def _kinetic_energy_row(p) -> Row:
    """eq. 4.15 at a turning state: the print (offset H), the studio, MuJoCo's own energy."""
    ed, beta = (3.0, 5.0), 0.4
    v1, v2 = p.r * (1 - p.s1) * ed[0], p.r * (1 - p.s2) * ed[1]
    V, bd = (v1 + v2) / 2, (v2 - v1) / p.H
    xd, yd = V * math.sin(beta), V * math.cos(beta)  # γ = 0
    hs, hc = bd * p.H * math.sin(beta), bd * p.H * math.cos(beta)
    printed = (  # eq. 4.15 as printed
        0.5 * p.m_R * (xd**2 + yd**2)
        + 0.5 * p.I_R * bd**2
        + 0.5 * p.m * ((xd - hs) ** 2 + (yd - hc) ** 2)
        + 0.5 * p.I_X * ed[0] ** 2
        + p.I_Z * bd**2
        + 0.5 * p.m * ((xd + hs) ** 2 + (yd + hc) ** 2)
        + 0.5 * p.I_X * ed[1] ** 2
    )
    have = engines.mujoco() is not None
    mj = None
    if have:
        from .mujoco_tracked import PlanarTracks

        mj = PlanarTracks(p).kinetic_energy(beta, ed)
    e = np.array(ed)
    return _row(
        id="tracked/eq4.15/energy",
        source="eqs 4.1–4.15",
        quantity="kinetic energy of the robot turning (section-8 data, α̇ = (3, 5) rad/s, β = 0.4)",
        unit="J",
        paper=Value(label="eq. 4.15 as printed", value=printed),
        studio=[
            Value(
                label="consistent variant",
                value=float(TrackedModel(p).kinetic_energy(e, beta, 0.0)),
            ),
            Value(
                label="published variant",
                value=float(TrackedModel(p, variant="published").kinetic_energy(e, beta, 0.0)),
                role="print",
            ),
        ],
        check=Value(label="MuJoCo mj_energyVel", value=mj)
        if mj is not None
        else Value(label="MuJoCo", text="not installed"),
        check_method=MJ_PLANAR.replace(
            "mj_inverse along q̇ = C ė, projected by Cᵀ", "its kinetic energy at q̇ = C ė"
        ),
        tol=1e-8,
        differs_because="D2: eqs 4.14–4.15 offset each track by H from C instead of H/2 (eqs 3.5–3.6)",
        doc=DOC_D,
        missing="" if have else engines.MUJOCO_MISSING,
    )


# ----------------------------------------------------------------- Fig. 11 (section 8)
def _trapezoid(D, v, a, t):
    """Closed-form position, speed and acceleration of a trapezoidal run."""
    ta = v / a
    if a * ta * ta > D:  # triangular
        ta = math.sqrt(D / a)
        v = a * ta
    tc = (D - a * ta * ta) / v
    T = 2 * ta + tc
    t = np.asarray(t, float)
    s = np.where(
        t < ta,
        0.5 * a * t**2,
        np.where(
            t < ta + tc, 0.5 * a * ta**2 + v * (t - ta), D - 0.5 * a * np.clip(T - t, 0, None) ** 2
        ),
    )
    vel = np.where(t < ta, a * t, np.where(t < ta + tc, v, a * np.clip(T - t, 0, None)))
    acc = np.where(t < ta, a, np.where(t < ta + tc, 0.0, np.where(t < T, -a, 0.0)))
    return s, vel, acc, (ta, tc, T)


@case("tracked-fig11", "tracked")
def section_8_run() -> list[Row]:
    p = _p8()
    prof = StraightProfile()
    dt = 0.02
    run = simulate(TrackedModel(p), profile=prof, dt=dt)
    pub = simulate(TrackedModel(p, variant="published"), profile=prof, dt=dt)
    t = np.asarray(run.t)
    s, vel, acc, (ta, tc, T) = _trapezoid(prof.distance, prof.v_max, prof.a_max, t)
    k = p.r * (1 - p.s1)
    static = 0.5 * p.P_u * k
    I_eff = (p.m_R + 2 * p.m) * k * k / 2 + p.I_X
    closed_M = static + I_eff * acc / k
    mj_M = None
    if engines.mujoco() is not None:
        from .mujoco_tracked import PlanarTracks

        sim = PlanarTracks(p)
        mj_M = np.array(
            [
                sim.sprocket_torques(0.0, np.array([w, w]), np.array([a / k, a / k]))[0]
                for w, a in zip(vel / k, acc, strict=True)
            ]
        )
    missing = "" if mj_M is not None else engines.MUJOCO_MISSING
    trajectory = (
        f"the paper's trajectory (Fig. 11a) has no numbers in the text; the studio's straight "
        f"profile: {prof.distance:g} m at {prof.v_max:g} m/s, {prof.a_max:g} m/s²"
    )
    i_acc = int(np.argmin(np.abs(t - ta / 2)))  # mid acceleration
    i_cruise = int(np.argmin(np.abs(t - (ta + tc / 2))))
    paper_fig = Value(
        label="Fig. 11", text="curves only: simulation and measurement 'coincide considerably well'"
    )
    mj_curves = (
        [] if mj_M is None else [Curve(label="MuJoCo", x=t.tolist(), y=mj_M.tolist(), style="dots")]
    )

    def against_closed_form(title, y_label, studio, closed):
        return Plot(
            title=title,
            x_label="t (s)",
            y_label=y_label,
            curves=[
                Curve(label="studio", x=t.tolist(), y=np.asarray(studio).tolist()),
                Curve(
                    label="closed form", x=t.tolist(), y=np.asarray(closed).tolist(), style="dashed"
                ),
            ],
        )

    def mujoco_at(i):
        if mj_M is None:
            return Value(label="MuJoCo", text="not installed")
        return Value(label="MuJoCo", value=float(mj_M[i]))

    rows = [
        _row(
            id="tracked/fig11c/displacement",
            source="Fig. 11c, section 8",
            quantity=f"displacement of C at the end of the run ({trajectory})",
            unit="m",
            paper=paper_fig,
            studio=[
                Value(label="consistent variant", value=float(np.asarray(run.y_C)[-1])),
                Value(
                    label="published variant", value=float(np.asarray(pub.y_C)[-1]), role="other"
                ),
            ],
            check=Value(label="closed form", value=float(s[-1])),
            check_method="closed form of the trapezoidal profile",
            tol=1e-9,
            plot=against_closed_form("Fig. 11c: displacement of C", "y_C (m)", run.y_C, s),
        ),
        _row(
            id="tracked/fig11d/velocity",
            source="Fig. 11d, section 8",
            quantity="largest speed of C",
            unit="m/s",
            paper=paper_fig,
            studio=[Value(label="consistent variant", value=float(np.max(run.V_C)))],
            check=Value(label="closed form", value=float(np.max(vel))),
            check_method="closed form of the trapezoidal profile",
            tol=1e-9,
            plot=against_closed_form("Fig. 11d: velocity of C", "V_C (m/s)", run.V_C, vel),
        ),
        _row(
            id="tracked/fig11e/torque-accelerating",
            source="Fig. 11e, eq. 4.20, section 8",
            quantity="sprocket torque M_n1 while accelerating (½ P_u r(1 − s) + I_eff α̈, D9)",
            unit="N·m",
            paper=paper_fig,
            studio=[
                Value(label="consistent variant", value=float(np.asarray(run.M_n1)[i_acc])),
                Value(
                    label="published variant",
                    value=float(np.asarray(pub.M_n1)[i_acc]),
                    role="other",
                ),
                Value(label="closed form", value=float(closed_M[i_acc]), role="other"),
            ],
            check=mujoco_at(i_acc),
            check_method=MJ_PLANAR + ", along the studio's profile",
            tol=1e-9,
            note="the same in both variants: the rectilinear run (s1 = s2, β = γ = 0, no "
            "resistances) exercises only ½ P_u r(1 − s) + I_eff α̈, so it validates none of D1–D6 (D9)",
            doc=DOC_D,
            missing=missing,
            plot=Plot(
                title="Fig. 11e: drive sprocket torque of track 1",
                x_label="t (s)",
                y_label="M_n1 (N·m)",
                curves=[
                    Curve(
                        label="studio (consistent)", x=t.tolist(), y=np.asarray(run.M_n1).tolist()
                    ),
                    Curve(
                        label="studio (published)",
                        x=t.tolist(),
                        y=np.asarray(pub.M_n1).tolist(),
                        style="dashed",
                    ),
                    *mj_curves,
                ],
            ),
        ),
        _row(
            id="tracked/fig11e/torque-cruising",
            source="Fig. 11e, eq. 4.19, section 8",
            quantity="sprocket torque M_n1 at constant speed (½ P_u r(1 − s))",
            unit="N·m",
            paper=Value(label="eq. 4.19 as printed", value=static),
            studio=[Value(label="consistent variant", value=float(np.asarray(run.M_n1)[i_cruise]))],
            check=mujoco_at(i_cruise),
            check_method=MJ_PLANAR + ", along the studio's profile",
            tol=1e-9,
            missing=missing,
        ),
    ]
    return rows


# ----------------------------------------------------------------- section 6
@case("tracked-envelope", "tracked")
def operating_envelope() -> list[Row]:
    from app.core.tracked.autofit import autofit
    from app.core.tracked.pipes import Pipe

    mech = Mechanism()
    env = envelope(mech)
    eps = 0.5e-3

    def fits(pipe):
        res = autofit(mech, pipe)
        return res.joints is not None and res.fit.fits

    def confirmed_mm(value, make):
        """The fit checker's confirmation of a limit ``value`` (m), in mm."""
        ok = fits(make(value + eps)) and not fits(make(value - eps))
        return Value(
            label="fit checker ±0.5 mm",
            value=value * mm if ok else None,
            text="" if ok else "not confirmed",
        )

    def env_row(name, figure, quantity, paper, studio, check, check_method, tol, **kw):
        """One envelope row: paper and studio limits in m, shown in mm."""
        return _row(
            id=f"tracked/sec6/{name}",
            source=f"section 6, Fig. {figure}",
            quantity=quantity,
            unit="mm",
            paper=Value(label="section 6", value=paper * mm),
            studio=[Value(label="envelope", value=studio * mm)],
            check=check,
            check_method=check_method,
            tol=tol,
            paper_tol=0.015,
            doc=DOC_ENV,
            **kw,
        )

    w = mech.track_width
    e_lo, e_hi = env.parallel_extension_range
    rp, la, hp = mech.ring_pivot_radius, mech.arm_length, mech.pivot_height

    def extension(spread):
        d = spread / 2
        return 2 * (rp * math.cos(d) + math.sqrt(la**2 - (rp * math.sin(d)) ** 2) + hp)

    def edge_contact(E):
        return 2 * math.hypot(E / 2, w / 2)

    mm = 1e3
    pe = PAPER_ENVELOPE
    by_checker = (
        "the fit checker on the drawn geometry: auto-fit fits 0.5 mm above and not 0.5 mm below"
    )
    by_extension = "closed form: E = 2(r_p cos Δ + √(L_a² − r_p² sin² Δ) + h_p) at the spread stop"
    by_edges = "closed form: a flat track of width w presses a round wall with its edges"
    at_stop = "closed form at the spread stop"
    edges = "edge contact 2√((E/2)² + (w/2)²)"
    half_w = w * mm / 2
    rows = [
        env_row(
            "round-min",
            "7a",
            "smallest round pipe, most compact alignment",
            pe["round_min_diameter"],
            env.round_min_diameter,
            confirmed_mm(env.round_min_diameter, lambda d: Pipe(diameter=d)),
            by_checker,
            1e-9,
        ),
        env_row(
            "extension-min",
            "8c",
            "parallel extension, minimum (spread stop)",
            pe["parallel_extension_range"][0],
            e_lo,
            Value(label=at_stop, value=extension(mech.spread_max) * mm),
            by_extension,
            1e-6,
        ),
        env_row(
            "extension-max",
            "8d",
            "parallel extension, maximum (spread stop)",
            pe["parallel_extension_range"][1],
            e_hi,
            Value(label=at_stop, value=extension(mech.spread_min) * mm),
            by_extension,
            1e-6,
        ),
        env_row(
            "vertical-max",
            "8b",
            "vertical pipe, largest diameter",
            pe["vertical_diameter_range"][1],
            env.vertical_diameter_range[1],
            Value(label=edges, value=edge_contact(e_hi) * mm),
            by_edges,
            1e-6,
        ),
        env_row(
            "vertical-min",
            "8a",
            "vertical pipe, smallest diameter",
            pe["vertical_diameter_range"][0],
            env.vertical_diameter_range[0],
            Value(label=edges, value=edge_contact(e_lo) * mm),
            by_edges,
            1e-6,
            differs_because=(
                "conflict A: the paper's pair (extension 230 mm, Ø225) is inconsistent: "
                f"E = 230 → D = 2√(115² + {half_w:.0f}²) = {edge_contact(0.230) * mm:.1f} mm, and "
                f"Ø225 needs E = 2√(112.5² − {half_w:.0f}²) = "
                f"{2 * math.sqrt(0.1125**2 - (w / 2) ** 2) * mm:.1f} mm; the studio keeps the extension"
            ),
        ),
        env_row(
            "duct-min",
            "7c",
            "smallest square duct width",
            pe["duct_min_width"],
            env.duct_min_width,
            confirmed_mm(
                env.duct_min_width, lambda d: Pipe(shape="rectangular", width=d, height=d)
            ),
            by_checker,
            1e-9,
            differs_because=(
                "conflict B: tracks flat beside the body need body width + 2 × 50 mm, the parallel "
                "extension body width + 2 × 60 mm, so a body that extends to 230 mm fits a 210 mm "
                "duct; a round body lets flat tracks tuck under its flanks"
            ),
        ),
    ]
    return rows


# ----------------------------------------------------------------- section 5
@case("tracked-drives", "tracked")
def positioning_drives() -> list[Row]:
    mech = Mechanism()
    joints = Joints()
    q = joints.as_array()
    have = engines.mujoco() is not None
    sim = None
    if have:
        from .mujoco_tracked import ExportedMJCF

        sim = ExportedMJCF(mech, joints)
    rows = []
    for case_name in ("lift_track", "vertical_press"):
        loads = load_case(case_name, mech)
        studio = np.abs(holding_torques(mech, q, loads))
        mj = np.abs(sim.drive_torques(loads)) if sim is not None else None
        for kind, label in (("arm", "arm drives"), ("ring", "body (ring) drives")):
            idx = [k for k, n in enumerate(JOINT_NAMES) if DRIVE_KINDS[n] == kind]
            peak = float(np.max(studio[idx]))
            paper = PAPER_PEAKS[kind]
            over = peak > paper
            because = ""
            if over:
                because = (
                    "the paper's payload is not given; the studio presses each track with the "
                    "robot's weight (50.4 N), the order of force a vertical pipe needs"
                )
            elif kind == "arm":
                because = (
                    "within the paper's bound; the studio's track pivot axis passes through the "
                    "track's centre of mass and a normal force at the running surface acts "
                    "through it, so the arm drives hold nothing (the paper's arm geometry is not given)"
                )
            rows.append(
                _row(
                    id=f"tracked/sec5/{case_name}/{kind}",
                    source="section 5, Fig. 6",
                    quantity=f"peak holding torque of the {label}, load case {case_name}, default pose",
                    unit="N·m",
                    paper=Value(
                        label="section 5: does not exceed", value=paper, text=f"≤ {paper:g} N·m"
                    ),
                    studio=[Value(label="holding_torques (virtual work)", value=peak)],
                    check=Value(label="MuJoCo", value=float(np.max(mj[idx])))
                    if mj is not None
                    else Value(label="MuJoCo", text="not installed"),
                    check_method=MJ_EXPORT,
                    tol=1e-6,
                    paper_tol=math.inf if not over else 0.0,
                    differs_because=because if over else "",
                    note="" if over else because,
                    doc=DOC_DRIVES,
                    missing="" if have else engines.MUJOCO_MISSING,
                )
            )
    return rows


@case("tracked-servo", "tracked")
def servo_selection() -> list[Row]:
    sv = SERVOS[DEFAULT_SERVO]
    stall = 35 * KGF_CM  # 35 kg·cm at 7.4 V (Hitec), by hand
    ring_peak = PAPER_PEAKS["ring"]
    ratings = rate_drives([ring_peak] * 6)
    ring = next(r for r in ratings if r.kind == "ring")
    return [
        _row(
            id="tracked/sec2/hs7950th-stall",
            source="section 2 (HS-7950TH), section 5",
            quantity="HS-7950TH stall torque beside the paper's body-drive peak",
            unit="N·m",
            paper=Value(
                label="section 5 body drives",
                value=ring_peak,
                text="selected for the rings: 'high holding torque'",
            ),
            studio=[Value(label="servo table", value=sv.stall_torque)],
            check=Value(label="35 kgf·cm × 0.0980665", value=stall),
            check_method="closed form from the datasheet figure",
            tol=1e-12,
            paper_tol=math.inf,
            doc=DOC_DRIVES,
        ),
        _row(
            id="tracked/sec2/hs7950th-margin",
            source="section 2 (HS-7950TH), section 5",
            quantity="ring-drive margin 1 − peak/rated at the paper's 2 N·m (rated = ½ stall, a studio assumption)",
            unit="1",
            paper=Value(label="section 2", text="the paper selects the servo without a rating"),
            studio=[Value(label="rate_drives", value=ring.margin)],
            check=Value(label="closed form", value=1 - ring_peak / (0.5 * stall)),
            check_method="closed form 1 − 2 / (0.5 × 3.432)",
            tol=1e-12,
            differs_because="the paper's 2 N·m is 58 % of stall, over the studio's continuous-duty "
            "rule of 50 % (an editable assumption); within stall",
            doc=DOC_DRIVES,
        ),
    ]
