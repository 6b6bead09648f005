"""Validation cases of the rolling quadrupeds (paper: *Two bioinspired mobile manipulators
with rolling locomotion*, SQR and CQR).

Mass properties (eqs 26–32, with a sympy volume integral for eq. 28), the rolling
acceleration of eq. 33 beside the rigorous model and MuJoCo at several tilts (Fig. 14),
uphill (eq. 36), friction (eq. 35, steady rolling), the slope limits of eqs 38/39 with MuJoCo
runs that just hold / just roll back, the CQR's constant-speed runs (Fig. 13 a–c), the
square path (Fig. 15b) and the four circles (Fig. 15a) against MuJoCo, and the leg torque of
eqs 15/18 beside the complete derivation and d'Alembert's principle.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from app.core.rolling import analyze
from app.core.rolling.cqr import leg_parameters, torque_complete, torque_eq15, torque_eq18
from app.core.rolling.derivation import C as CS
from app.core.rolling.derivation import cqr_leg_torque
from app.core.rolling.design import get_preset
from app.core.rolling.dynamics import (
    PlanarParams,
    phi_ddot_paper,
    phi_ddot_rigorous,
    steady_rolling,
)
from app.core.rolling.mass import mass_properties, shell_inertia
from app.core.rolling.slope import slope_limits
from app.core.rolling.spatial import (
    circle_fit,
    cross_rig,
    pendulum_rig,
    simulate_cross,
    simulate_pendulum,
    sphere_params,
)
from app.core.rolling.trajectories import PAPER_TILTS_DEG, constant_speed

from . import engines
from .cases import case
from .rows import Curve, Plot, Row, Value, make_row

G = 9.81
DOC_MASS = "docs/derivations.md#mass-properties-eqs-2032"
DOC_DYN = "docs/derivations.md#rolling-dynamics-paper-and-rigorous"
DOC_SLOPE = "docs/derivations.md#slope-limits-eqs-3639"
DOC_STEADY = "docs/derivations.md#steady-rolling-and-the-undamped-oscillation"
DOC_CQR = "docs/derivations.md#cqr-leg-torque-eqs-118"
DOC_TRAJ = "docs/derivations.md#trajectories-3-d-model-and-walking-sections-35"
DOC_MJ = "docs/derivations.md#mujoco-validation-testscorerollingtest_mujoco_validationpy"
MJ_PLANAR = (
    "MuJoCo: a sphere on a stiff no-slip contact with the design's legs as bodies on motor "
    "hinges (app/core/validation/mujoco_rolling.py)"
)
INEQ_33 = (
    "eq. 33 applies τ = Iα about the centre with I of eq. 32; rolling without slip turns about "
    "the contact point: the shell and the legs' mass add (M_s + M) R1², held legs do not turn "
    "(no I_in), and the motors' reaction gives − M r R1 cos θ"
)

PROTO = "sqr-prototype"
DEFAULT = "sqr-default"


def _row(**kw) -> Row:
    return make_row(family="rolling", **kw)


def _get(result, name: str) -> float:
    """A field of a core result, whether the core returns a mapping or a typed model."""
    return float(result[name] if isinstance(result, dict) else getattr(result, name))


def _missing_value(label: str = "MuJoCo") -> Value:
    return Value(label=label, text="not installed")


def _have_mujoco() -> bool:
    return engines.mujoco() is not None


# ----------------------------------------------------------------- mass properties
def _hand_mass(design):
    """Per-leg masses and mass centres from the joint positions (rods at their middles)."""
    joints = design.joint_positions()
    m, c = [], []
    for leg, (hip, knee, foot) in zip(design.legs, joints, strict=True):
        parts = [
            (leg.m1, (hip + knee) / 2),
            (leg.m2, (knee + foot) / 2),
            (leg.m_knee, knee),
            (leg.m_end, foot),
        ]
        mass = sum(p[0] for p in parts)
        m.append(mass)
        c.append(sum(p[0] * p[1] for p in parts) / mass)
    return np.array(m), np.array(c)


def _sympy_shell_inertia(M, R1, R2) -> float:
    """I about a diameter of a hollow sphere by a volume integral (sympy)."""
    r, th, ph = sp.symbols("r theta phi", positive=True)
    rho = M / (sp.Rational(4, 3) * sp.pi * (R1**3 - R2**3))
    dist2 = (r * sp.sin(th)) ** 2  # distance² from the z axis
    integral = sp.integrate(
        rho * dist2 * r**2 * sp.sin(th), (r, R2, R1), (th, 0, sp.pi), (ph, 0, 2 * sp.pi)
    )
    return float(integral)


@case("rolling-mass", "rolling")
def mass() -> list[Row]:
    d = get_preset(DEFAULT)
    mp = mass_properties(d)
    m, c = _hand_mass(d)
    M = float(m.sum())
    mc = (m[:, None] * c).sum(0) / M
    r_mc = float(np.linalg.norm(mc))
    th31 = math.atan(mc[0] / -mc[2])  # eq. 31 with y' = −z (docs: frames)
    I_in = float((m * (c**2).sum(1)).sum())
    R1, R2, Mb = d.shell.R1, d.shell.R2, d.shell.M_ball
    I28 = 0.4 * Mb * (R1**5 - R2**5) / (R1**3 - R2**3)
    I_sym = _sympy_shell_inertia(Mb, R1, R2)
    hand = "closed form from the design's joint positions (rods at their middles, point masses)"

    def mass_row(name, source, quantity, unit, paper, studio, check, check_method=hand):
        """A row of the mass properties of sqr-default (tol 1e-12, the mass derivation)."""
        return _row(
            id=f"rolling/{name}",
            source=source,
            quantity=f"{quantity} (sqr-default)",
            unit=unit,
            paper=paper,
            studio=studio,
            check=check,
            check_method=check_method,
            tol=1e-12,
            doc=DOC_MASS,
        )

    out = [
        mass_row(
            "eq26-27/r_mc",
            "eqs 20, 21, 26, 27",
            "distance r_mc of the legs' mass centre from the centre",
            "m",
            Value(label="eqs 26–27 as printed", value=float(np.linalg.norm(c.mean(0)))),
            [Value(label="mass_properties", value=mp.r_mc)],
            Value(label="by hand", value=r_mc),
        ),
        mass_row(
            "eq31/theta_mc",
            "eq. 31",
            "tilt θ_mc of the legs' mass centre",
            "rad",
            Value(label="eq. 31 as printed (y' down)", value=th31),
            [
                Value(label="atan2 (studio)", value=mp.theta_mc),
                Value(label="eq. 31", value=mp.theta_mc_eq31, role="print"),
            ],
            Value(label="by hand", value=math.atan2(mc[0], -mc[2])),
        ),
        mass_row(
            "eq28/I_ball",
            "eq. 28",
            "inertia of the hollow spherical shell",
            "kg·m²",
            Value(label="eq. 28 as printed", value=I28),
            [Value(label="shell_inertia", value=float(shell_inertia(d)))],
            Value(label="sympy volume integral", value=I_sym),
            check_method="sympy: ∫ ρ (x² + y²) dV over R2 < r < R1",
        ),
        mass_row(
            "eq29-30/I_in",
            "eqs 29, 30",
            "equivalent inertia of the legs Σ m r_n²",
            "kg·m²",
            Value(label="eq. 29 as printed", value=I_in),
            [Value(label="mass_properties", value=mp.I_in)],
            Value(label="by hand", value=I_in),
        ),
        mass_row(
            "eq32/I",
            "eq. 32",
            "inertia of the robot I = I_ball + I_in",
            "kg·m²",
            Value(label="eq. 32 as printed", value=I28 + I_in),
            [Value(label="mass_properties", value=mp.I_eq32)],
            Value(label="sympy + by hand", value=I_sym + I_in),
            check_method="eq. 28 by the sympy integral plus eq. 29 by hand",
        ),
    ]
    return out


# ----------------------------------------------------------------- MuJoCo helpers
def _held_sim(design_name: str, kind: str = "pendulums"):
    from .mujoco_rolling import SQRSim

    d = get_preset(design_name)
    sim = SQRSim.build(d, I_ball=float(shell_inertia(d)), kind=kind)
    sim.sink = sim.settle_depth()
    return sim


def _held_acceleration(sim, theta, steps=600, kd=0.7):
    """MuJoCo's initial φ̈ with the internal masses held at θ (true vertical) by PD motors."""
    sim.set_state(theta=theta, z=sim.sink)
    out = sim.hold_world_angle(theta, steps, kp=500.0, kd=kd)
    t, _, phid = out.T
    sel = t > 0.01
    return float(np.polyfit(t[sel], phid[sel], 1)[0]), sim.theta()


# ----------------------------------------------------------------- eq. 33 / Fig. 14
@case("rolling-eq33-fig14", "rolling")
def rolling_acceleration() -> list[Row]:
    d = get_preset(PROTO)
    p = PlanarParams.from_design(d)
    tilts = (15, 30, 60, 90)
    sim = _held_sim(PROTO) if _have_mujoco() else None
    rows = []
    curves_th = np.radians(np.linspace(0, 90, 31))
    mj_points: dict[float, list[tuple[float, float]]] = {0.0: [], 5.0: []}
    for gamma_deg in (0.0, 5.0):
        gamma = math.radians(gamma_deg)
        if sim is not None:
            sim.set_gamma(gamma)
        for deg in tilts:
            th = math.radians(deg)
            mj, th_mj = _held_acceleration(sim, th) if sim is not None else (None, th)
            if mj is not None:
                mj_points[gamma_deg].append((deg, mj))
            # eq. 33 (level) / eq. 36 driving moment over eq. 32's I (uphill), by hand
            paper = p.M * G * (p.r_paper * math.sin(th) - p.R1 * math.sin(gamma)) / p.I_paper
            studio = float(phi_ddot_rigorous(p, th_mj, gamma))
            src = "eqs 22–25, 33, Fig. 14" if gamma_deg == 0 else "eqs 33, 36, 37 (uphill)"
            rows.append(
                _row(
                    id=f"rolling/eq33/phi_ddot/{gamma_deg:g}deg/{deg}",
                    source=src,
                    quantity=f"initial rolling acceleration φ̈, legs held at θ = {deg}°, "
                    f"{'level' if gamma_deg == 0 else f'{gamma_deg:g}° uphill'} (sqr-prototype)",
                    unit="rad/s²",
                    paper=Value(label="eq. 33/36 with eq. 32's I", value=paper),
                    studio=[
                        Value(label="rigorous model", value=studio),
                        Value(
                            label="paper model",
                            value=float(phi_ddot_paper(p, th, gamma)),
                            role="print",
                        ),
                    ],
                    check=Value(label="MuJoCo", value=mj) if mj is not None else _missing_value(),
                    check_method=MJ_PLANAR
                    + "; PD motors hold the pendulums' world angle, φ̈ from a line fit over 60 ms",
                    tol=0.005,
                    paper_tol=0.005,
                    differs_because=INEQ_33
                    + (
                        "; uphill the shell's own weight M_s g R1 sin γ also resists (eq. 36 has only M_mc)"
                        if gamma_deg
                        else ""
                    ),
                    doc=DOC_DYN,
                    missing="" if sim is not None else engines.MUJOCO_MISSING,
                )
            )
    curves = [
        Curve(
            label="eq. 33 (paper)",
            x=np.degrees(curves_th).tolist(),
            y=[float(phi_ddot_paper(p, t, 0.0)) for t in curves_th],
            style="dashed",
        ),
        Curve(
            label="rigorous (studio)",
            x=np.degrees(curves_th).tolist(),
            y=[float(phi_ddot_rigorous(p, t, 0.0)) for t in curves_th],
        ),
    ]
    if mj_points[0.0]:
        curves.append(
            Curve(
                label="MuJoCo",
                x=[a for a, _ in mj_points[0.0]],
                y=[b for _, b in mj_points[0.0]],
                style="dots",
            )
        )
    rows[0].plot = Plot(
        title="Fig. 14 / eq. 33: initial rolling acceleration, level ground (sqr-prototype)",
        x_label="θ (°)",
        y_label="φ̈ (rad/s²)",
        curves=curves,
    )
    if sim is not None:
        sim.set_gamma(0.0)
    # the legged default design, one locked assembly
    dd = get_preset(DEFAULT)
    a_rig = analyze(dd)
    a_pap = analyze(dd, model="paper")
    mj = None
    if _have_mujoco():
        s2 = _held_sim(DEFAULT, kind="assembly")
        mj, _ = _held_acceleration(s2, _get(a_rig, "theta_mc"), kd=2.0)
    pp = PlanarParams.from_design(dd)
    rows.append(
        _row(
            id="rolling/eq33/phi_ddot/default",
            source="eqs 22–25, 33",
            quantity="initial rolling acceleration φ̈ at the design tilt θ_mc (sqr-default, legs locked)",
            unit="rad/s²",
            paper=Value(
                label="eq. 33 as printed",
                value=pp.M * G * pp.r_paper * math.sin(pp.theta0_paper) / pp.I_paper,
            ),
            studio=[
                Value(label="rigorous model", value=_get(a_rig, "phi_ddot")),
                Value(label="paper model", value=_get(a_pap, "phi_ddot"), role="print"),
            ],
            check=Value(label="MuJoCo", value=mj) if mj is not None else _missing_value(),
            check_method=MJ_PLANAR + "; one locked leg assembly held at θ_mc",
            tol=0.005,
            differs_because=INEQ_33,
            doc=DOC_DYN,
            missing="" if mj is not None else engines.MUJOCO_MISSING,
        )
    )
    return rows


# ----------------------------------------------------------------- eq. 35 (friction)
@case("rolling-eq35-friction", "rolling")
def friction() -> list[Row]:
    d = get_preset(PROTO)
    w, T_c, gv = 2.0, 0.01, 0.05
    rows = []
    for gamma_deg in (0.0, 5.0):
        gamma = math.radians(gamma_deg)
        st = steady_rolling(d, w, gamma=gamma, T_c=T_c, gamma_v=gv)
        paper_st = steady_rolling(d, w, model="paper", gamma=gamma, T_c=T_c, gamma_v=gv)
        p = PlanarParams.from_design(d)
        T_f = T_c + gv * w  # eq. 19
        paper = math.asin(
            (T_f + p.M * G * p.R1 * math.sin(gamma)) / (p.M * G * p.r_paper)
        )  # eq. 35 = 0
        mj_theta = mj_v = None
        if _have_mujoco():
            from .mujoco_rolling import SQRSim

            sim = SQRSim.build(
                d,
                I_ball=float(shell_inertia(d)),
                gamma=gamma,
                actuator="velocity",
                kv=100.0,
                damping=gv,
                frictionloss=T_c,
            )
            sink = sim.settle_depth(1000)
            sim.set_state(theta=0.0, phi_dot=0.0, theta_dot=w, z=sink)
            sim.data.ctrl[:] = w
            sim.run(60000)  # 6 s
            mj_theta, mj_v = sim.theta(), float(sim.data.qvel[0])
        where = "level" if gamma_deg == 0 else f"{gamma_deg:g}° uphill"
        rows.append(
            _row(
                id=f"rolling/eq35/steady-tilt/{gamma_deg:g}deg",
                source="eqs 19, 34, 35 (36 uphill)",
                quantity=f"steady tilt of the legs rolling at ω = 2 rad/s with T_c = 0.01 N·m, γ_v = 0.05 N·m·s, {where} (sqr-prototype)",
                unit="rad",
                paper=Value(label="eq. 35 with φ̈ = 0", value=paper),
                studio=[
                    Value(label="rigorous model", value=st.theta),
                    Value(label="paper model", value=paper_st.theta, role="print"),
                ],
                check=Value(label="MuJoCo after 6 s", value=mj_theta)
                if mj_theta is not None
                else _missing_value(),
                check_method=MJ_PLANAR
                + "; velocity servos at ω, rolling friction as hinge damping and frictionloss",
                tol=0.005,
                differs_because="uphill the rigorous balance includes the shell's weight (M_s + M) g R1 sin γ; eq. 36 has M_mc only"
                if gamma_deg
                else "",
                doc=DOC_STEADY,
                missing="" if mj_theta is not None else engines.MUJOCO_MISSING,
            )
        )
        rows.append(
            _row(
                id=f"rolling/eq35/steady-speed/{gamma_deg:g}deg",
                source="eqs 19, 34, 35",
                quantity=f"steady rolling speed at ω = 2 rad/s, {where} (sqr-prototype)",
                unit="m/s",
                paper=Value(label="v = ω R1 (rolling without slip)", value=w * d.shell.R1),
                studio=[Value(label="rigorous model", value=st.v)],
                check=Value(label="MuJoCo after 6 s", value=mj_v)
                if mj_v is not None
                else _missing_value(),
                check_method=MJ_PLANAR,
                tol=0.005,
                doc=DOC_STEADY,
                missing="" if mj_v is not None else engines.MUJOCO_MISSING,
            )
        )
    return rows


# ----------------------------------------------------------------- eqs 38/39
def _mujoco_slope_limit(sim, theta, guess):
    """The slope where MuJoCo's held robot turns from rolling up to rolling back: φ̈ at
    ±0.5 % of ``guess``, interpolated to zero; returns (limit, φ̈ below, φ̈ above)."""
    accs = []
    for f in (0.995, 1.005):
        sim.set_gamma(f * guess)
        accs.append(_held_acceleration(sim, theta)[0])
    sim.set_gamma(0.0)
    g1, g2 = 0.995 * guess, 1.005 * guess
    a1, a2 = accs
    return g1 - a1 * (g2 - g1) / (a2 - a1), a1, a2


@case("rolling-eq38-39-slope", "rolling")
def slope() -> list[Row]:
    d = get_preset(PROTO)
    p = PlanarParams.from_design(d)
    sim = _held_sim(PROTO) if _have_mujoco() else None
    rows = []
    for label, theta, eq in (("θ_mc = 30°", p.theta0, "eq38"), ("θ = 90°", math.pi / 2, "eq39")):
        lim = slope_limits(d, theta=None if eq == "eq38" else theta)
        rig = _get(lim, "rigorous" if eq == "eq38" else "rigorous_max")
        mj = None
        text = ""
        if sim is not None:
            mj, a_lo, a_hi = _mujoco_slope_limit(sim, theta, rig)
            text = f"φ̈ = {a_lo:+.3g} rad/s² at −0.5 % (holds, rolls up), {a_hi:+.3g} at +0.5 % (rolls back)"
        paper = math.asin(p.r_paper / p.R1 * math.sin(theta))  # eq. 38; eq. 39 at 90°
        rows.append(
            _row(
                id=f"rolling/{eq}/slope",
                source="eqs 37, 38" if eq == "eq38" else "eq. 39 (read as sin⁻¹(r_mc/R1))",
                quantity=f"steepest slope with the legs held at {label} (sqr-prototype)",
                unit="rad",
                paper=Value(label="eq. 38" if eq == "eq38" else "eq. 39", value=paper),
                studio=[
                    Value(label="rigorous model", value=rig),
                    Value(label="paper model", value=_get(lim, eq), role="print"),
                ],
                check=Value(label="MuJoCo zero crossing", value=mj, text=text)
                if mj is not None
                else _missing_value(),
                check_method=MJ_PLANAR
                + "; the slope between the runs that just hold and just roll back",
                tol=0.005,
                differs_because="the shell's weight acts at the centre, R1 sin γ behind the contact point: "
                "sin γ ≤ M_mc r sin θ / ((M_mc + M_ball) R1); eq. 39 prints T_mc for r_mc",
                doc=DOC_SLOPE,
                missing="" if mj is not None else engines.MUJOCO_MISSING,
            )
        )
    # on the eq.-39 slope the held robot rolls back
    g39 = _get(slope_limits(d), "eq39")
    mj = None
    if sim is not None:
        sim.set_gamma(g39)
        mj, _ = _held_acceleration(sim, math.pi / 2)
        sim.set_gamma(0.0)
    rows.append(
        _row(
            id="rolling/eq39/rolls-back",
            source="eq. 39",
            quantity=f"φ̈ on the eq.-39 slope ({math.degrees(g39):.2f}°) with the legs held at 90° (sqr-prototype)",
            unit="rad/s²",
            paper=Value(label="eq. 39: the robot just holds", value=0.0),
            studio=[
                Value(label="rigorous model", value=float(phi_ddot_rigorous(p, math.pi / 2, g39)))
            ],
            check=Value(label="MuJoCo", value=mj) if mj is not None else _missing_value(),
            check_method=MJ_PLANAR,
            tol=0.005,
            atol=1e-6,
            differs_because="on the slope eq. 39 promises, the robot rolls back (see the slope rows)",
            doc=DOC_SLOPE,
            missing="" if mj is not None else engines.MUJOCO_MISSING,
        )
    )
    return rows


# ----------------------------------------------------------------- Fig. 13 (CQR)
def _mujoco_constant_speed(design, w, accel, t_end):
    """MuJoCo: the CQR as one locked assembly on a speed servo whose set speed ramps at
    ``accel`` to ``w`` (an integrator actuator, MuJoCo's own stepping); φ̇ after the ramp,
    every 2 ms."""
    from .mujoco_rolling import SQRSim

    sim = SQRSim.build(
        design,
        I_ball=float(shell_inertia(design)),
        kind="assembly",
        actuator="ramp",
        kv=2000.0,
        ramp_to=w,
    )
    sink = sim.settle_depth(1000)
    sim.set_state(theta=0.0, z=sink)
    ts = sim.model.opt.timestep
    T_r = abs(w) / accel
    sim.data.ctrl[:] = math.copysign(accel, w)
    sim.run(int(round(T_r / ts)) + 1)
    k = int(round(2e-3 / ts))
    n = int(round((t_end - T_r) / 2e-3))
    out = np.empty(n)
    for i in range(n):
        sim.run(k)
        out[i] = sim.phi_dot
    return out


@case("rolling-fig13-cqr", "rolling")
def cqr_constant_speed() -> list[Row]:
    d = get_preset("cqr-default")
    p = PlanarParams.from_design(d)
    accel, t_end = 2.0, 6.0
    I_P = p.A - 2 * p.B + p.C
    wn = math.sqrt(p.M * G * p.r / I_P)
    theta_p = (p.A - p.B) * accel / (p.M * G * p.r)
    rows, speeds, studio_f, mj_f = [], (1.0, 2.0, 4.0), [], []
    curves = []
    for level, w in zip(("a", "b", "c"), speeds, strict=True):
        run = constant_speed(d, w, motor_accel=accel, t_end=t_end, dt=0.005, gamma_v=0.0)
        f = _get(run.summary, "fluctuation_after_ramp")
        closed = 2 * theta_p * wn * abs(math.sin(wn * (w / accel) / 2)) / w  # small-amplitude
        mj = None
        if _have_mujoco():
            phid = _mujoco_constant_speed(d, w, accel, t_end)
            mj = float(np.ptp(phid) / (2 * w))
        studio_f.append(f)
        mj_f.append(mj)
        curves.append(
            Curve(
                label=f"studio ω = {w:g} rad/s",
                x=np.asarray(run.t).tolist()[::4],
                y=(np.asarray(run.omega_shell) / w).tolist()[::4],
            )
        )
        rows.append(
            _row(
                id=f"rolling/fig13{level}/fluctuation",
                source=f"Fig. 13{level}",
                quantity=f"fluctuation of the shell speed ptp(φ̇)/(2ω) after the motors reach ω = {w:g} rad/s "
                f"(cqr-default, motors ramped at {accel:g} rad/s², no friction)",
                unit="1",
                paper=Value(
                    label=f"Fig. 13{level}", text="fluctuations decrease as the speed increases"
                ),
                studio=[
                    Value(label="rigorous model", value=f),
                    Value(label="small-amplitude closed form", value=closed, role="other"),
                ],
                check=Value(label="MuJoCo", value=mj) if mj is not None else _missing_value(),
                check_method=MJ_PLANAR + "; velocity servo ramped like the studio's motor",
                tol=0.02,
                doc=DOC_TRAJ,
                missing="" if mj is not None else engines.MUJOCO_MISSING,
            )
        )
    decreasing = all(a > b for a, b in zip(studio_f, studio_f[1:], strict=False))
    mj_dec = (
        None if None in mj_f else float(all(a > b for a, b in zip(mj_f, mj_f[1:], strict=False)))
    )
    rows.append(
        _row(
            id="rolling/fig13/decreasing",
            source="Fig. 13 a–c",
            quantity="the fluctuation decreases with speed (1 = yes) for 1 / 2 / 4 rad/s",
            unit="1",
            paper=Value(
                label="section 3",
                value=1.0,
                text="'these fluctuations decrease as the velocity increases'",
            ),
            studio=[Value(label="rigorous model", value=float(decreasing))],
            check=Value(label="MuJoCo", value=mj_dec) if mj_dec is not None else _missing_value(),
            check_method=MJ_PLANAR,
            tol=0.0,
            doc=DOC_TRAJ,
            missing="" if mj_dec is not None else engines.MUJOCO_MISSING,
            plot=Plot(
                title="Fig. 13: shell speed / motor speed, CQR at constant motor speeds",
                x_label="t (s)",
                y_label="φ̇ / ω",
                curves=curves,
            ),
        )
    )
    return rows


# ----------------------------------------------------------------- Fig. 15b
def _square_laws(sides):
    from app.core.motion import compile_expression

    table = [(1, 1, -1, -1), (-1, 1, 1, -1), (-1, -1, 1, 1), (1, -1, -1, 1)]
    sw = [sides * (k + 1) for k in range(4)]
    laws = [
        compile_expression(
            "IF(time-{}: {}, 5, IF(time-{}: {}, 5, IF(time-{}: {}, 5, IF(time-{}: {}, 5, 0))))".format(
                *[v for s, row in zip(sw, table, strict=True) for v in (f"{s:g}", row[k])]
            )
        )
        for k in range(4)
    ]

    def speeds(t):
        i = sum(t > s for s in sw)
        return table[i] if i < 4 else (0, 0, 0, 0)

    return laws, speeds, sw


def _square_rows(side_s: float, slow: bool) -> list[Row]:
    from dataclasses import replace

    d = get_preset(DEFAULT)
    sp_ = sphere_params(d)
    rig = replace(cross_rig(d), inertia=np.zeros(4))  # point-mass legs, as in MuJoCo
    gv = 0.01
    laws, speeds, sw = _square_laws(side_s)
    # the paper's run (slow) to its end; the compressed one to the middle of its second side
    t_end = sw[-1] + side_s / 2 if slow else sw[0] + side_s / 2
    run = simulate_cross(sp_, rig, laws, t_end=t_end, dt=0.01 if not slow else 0.02, gamma_v=gv)
    mj = None
    if _have_mujoco():
        from .mujoco_rolling import run_cross_mujoco

        mj = run_cross_mujoco(sp_, rig, speeds, t_end, gamma_v=gv, ts=2e-4, every=50)
    t = np.asarray(run.t)
    x, y = np.asarray(run.x), np.asarray(run.y)
    xa = float(np.interp(sw[0], t, x))
    if mj is not None:
        xi, yi = np.interp(t, mj[:, 0], mj[:, 1]), np.interp(t, mj[:, 0], mj[:, 2])
        err = float(np.max(np.hypot(xi - x, yi - y)))
        mj_side = float(np.interp(sw[0], mj[:, 0], mj[:, 1]))
    bound = math.sqrt(2) * d.shell.R1 * side_s
    curves = [Curve(label="studio", x=x.tolist(), y=y.tolist())]
    if mj is not None:
        step = max(1, len(mj) // 800)
        curves.append(
            Curve(
                label="MuJoCo", x=mj[::step, 1].tolist(), y=mj[::step, 2].tolist(), style="dashed"
            )
        )
    tag = "full" if slow else "compressed"
    what = "the paper's 19 s sides" if slow else f"the paper's pattern with {side_s:g} s sides"
    return [
        _row(
            id=f"rolling/fig15b/{tag}/side",
            source="Fig. 15b (motor functions)",
            quantity=f"length of the first side of the square path, {what} (sqr-default, γ_v = 0.01)",
            unit="m",
            paper=Value(
                label="Fig. 15b",
                value=bound if slow else None,
                text=f"√2 R1 × {side_s:g} s = {bound:.4g} m if the legs settled at once"
                + ("" if slow else " (the paper's sides last 19 s)"),
            ),
            studio=[Value(label="3-D model (cross rig)", value=xa)],
            check=Value(
                label="MuJoCo", value=mj_side, text=f"largest path difference {err * 1e3:.3f} mm"
            )
            if mj is not None
            else _missing_value(),
            check_method="MuJoCo: the sphere with four point-mass legs pushed along the motor law by "
            "internal forces (a PD controller), stiff no-slip contact",
            tol=2e-3,
            paper_tol=0.02,
            note="after each switch the legs swing before they settle, so a side is a little "
            "shorter than √2 R1 T"
            if slow
            else "",
            doc=DOC_TRAJ,
            missing="" if mj is not None else engines.MUJOCO_MISSING,
            plot=Plot(
                title=f"Fig. 15b: square path ({what})",
                x_label="x (m)",
                y_label="y (m)",
                curves=curves,
            ),
        )
    ]


@case("rolling-fig15b-square-compressed", "rolling")
def square_compressed() -> list[Row]:
    return _square_rows(2.0, slow=False)


@case("rolling-fig15b-square", "rolling", slow=True)
def square_full() -> list[Row]:
    return _square_rows(19.0, slow=True)


# ----------------------------------------------------------------- Fig. 15a
@case("rolling-fig15a-circles", "rolling", slow=True)
def circles() -> list[Row]:
    d = get_preset(DEFAULT)
    gv, w, t_end = 0.03, 2.0, 20.0
    rows = []
    curves = []
    for lam_deg in PAPER_TILTS_DEG:
        lam = math.radians(lam_deg)
        run = simulate_pendulum(
            sphere_params(d), pendulum_rig(d), w, lam, t_end=t_end, dt=0.01, gamma_v=gv
        )
        sel = np.asarray(run.t) >= 12
        R = circle_fit(np.asarray(run.x)[sel], np.asarray(run.y)[sel])[2]
        R_mj = None
        text = ""
        if _have_mujoco():
            from .mujoco_rolling import run_pendulum_mujoco

            out, _ = run_pendulum_mujoco(d, lam, w, t_end, gamma_v=gv)
            sm = out[:, 0] >= 12
            R_mj = float(circle_fit(out[sm, 1], out[sm, 2])[2])
            xi, yi = np.interp(run.t, out[:, 0], out[:, 1]), np.interp(run.t, out[:, 0], out[:, 2])
            text = f"largest path difference {np.max(np.hypot(xi - run.x, yi - run.y)) * 1e3:.2f} mm over {t_end:g} s"
            curves.append(
                Curve(
                    label=f"MuJoCo λ = {lam_deg}°",
                    x=out[::20, 1].tolist(),
                    y=out[::20, 2].tolist(),
                    style="dashed",
                )
            )
        curves.append(
            Curve(
                label=f"studio λ = {lam_deg}°",
                x=np.asarray(run.x).tolist(),
                y=np.asarray(run.y).tolist(),
            )
        )
        rows.append(
            _row(
                id=f"rolling/fig15a/radius/{lam_deg}",
                source="Fig. 15a",
                quantity=f"circle radius for λ = {lam_deg}° (sqr-default, ω = 2 rad/s, γ_v = 0.03, fitted over 12–20 s)",
                unit="m",
                paper=Value(
                    label="Fig. 15a",
                    text=f"circle; quasi-static R1/tan λ = {d.shell.R1 / math.tan(lam):.4f} m",
                ),
                studio=[Value(label="3-D model (pendulum rig)", value=float(R))],
                check=Value(label="MuJoCo", value=R_mj, text=text)
                if R_mj is not None
                else _missing_value(),
                check_method="MuJoCo: the sphere on a ball joint with the legs on a drive hinge (velocity servo) "
                "and a tilt hinge (position servo), MuJoCo's own stepping",
                tol=2e-4,
                doc=DOC_TRAJ,
                missing="" if R_mj is not None else engines.MUJOCO_MISSING,
            )
        )
    rows[0].plot = Plot(
        title="Fig. 15a: circular paths for the paper's four λ",
        x_label="x (m)",
        y_label="y (m)",
        curves=curves,
    )
    return rows


# ----------------------------------------------------------------- eqs 15/18
def _position(b, R1, R, ell, phi, theta):
    """Leg-1 mass centre (paper frame, Y up): rolling, attachment point, leg (eqs 1–6)."""
    eh = np.array([math.cos(b), 0.0, math.sin(b)])
    ey = np.array([0.0, 1.0, 0.0])
    psi = theta + phi
    return (
        R1 * phi * eh
        + R * (math.cos(phi) * eh - math.sin(phi) * ey)
        + ell * (math.cos(psi) * eh - math.sin(psi) * ey)
    )


def _dalembert(lp, st, beta=0.0):
    """T_1 = m (a + g Ŷ)·∂r/∂θ_1 + J ψ̈ with finite-difference accelerations."""
    m, ell, R, R1, J = lp["m"], lp["l"], lp["R"], lp["R1"], lp["J"]

    def phi(t):
        return lp["phi"] + st["omega_s"] * t + 0.5 * st["alpha_s"] * t**2

    def th(t):
        return lp["theta1"] + st["omega_1"] * t + 0.5 * st["alpha_1"] * t**2

    h = 1e-4
    pos = [_position(beta, R1, R, ell, phi(t), th(t)) for t in (-h, 0.0, h)]
    acc = (pos[0] - 2 * pos[1] + pos[2]) / h**2
    e = 1e-6
    dr = (
        _position(beta, R1, R, ell, lp["phi"], lp["theta1"] + e)
        - _position(beta, R1, R, ell, lp["phi"], lp["theta1"] - e)
    ) / (2 * e)
    return float(m * (acc + np.array([0.0, G, 0.0])) @ dr + J * (st["alpha_1"] + st["alpha_s"]))


def _eq18_by_hand(lp, st):
    m, l, R, R1, ph, th = (lp[k] for k in ("m", "l", "R", "R1", "phi", "theta1"))  # noqa: E741
    a_s, a_1, w_s, w_1 = (st[k] for k in ("alpha_s", "alpha_1", "omega_s", "omega_1"))
    v = th + ph
    S, Cc = math.sin, math.cos
    return (
        m
        * l
        * (
            a_s * (R1 * S(v) - R * S(ph) * S(v) - R * Cc(ph) * Cc(v))
            + a_1 * l
            + G * Cc(v)
            - w_s * w_1 * (R1 * Cc(v) - R * S(ph) * Cc(v) + R * Cc(ph) * S(v))
        )
    )


def _eq15_by_hand(lp, st, beta):
    m, l, R, R1, ph, th = (lp[k] for k in ("m", "l", "R", "R1", "phi", "theta1"))  # noqa: E741
    a_s, a_1, w_s, w_1 = (st[k] for k in ("alpha_s", "alpha_1", "omega_s", "omega_1"))
    v = th + ph
    S, Cc = math.sin, math.cos
    Sb, Cb = S(beta), Cc(beta)
    return (
        m
        * l
        * (
            a_s
            * (
                R1 * Cb**2 * S(v)
                - R * Cb**2 * S(ph) * S(v)
                - R * Cc(ph) * Cc(v)
                + R1 * Sb * Cb * S(v)
                - R * Sb * S(ph) * Cb * S(v)
            )
            + a_1 * l
            + G * Cc(v)
            - w_s
            * w_1
            * (
                R1 * Cb**2 * Cc(v)
                - R * Cb**2 * S(ph) * Cc(v)
                + R * Cc(ph) * S(v)
                + R1 * Sb * Cb * Cc(v)
                - R * Cb**2 * S(ph) * Cc(v)
            )
        )
    )


@case("rolling-cqr-leg-torque", "rolling")
def cqr_leg_torque_rows() -> list[Row]:
    d = get_preset("cqr-default")
    lp = leg_parameters(d, 0)
    geo = {k: lp[k] for k in ("m", "l", "R", "R1", "phi", "theta1")}
    moving = dict(alpha_s=2.0, alpha_1=-3.0, omega_s=2.0, omega_1=1.0)
    rest = dict(alpha_s=0.0, alpha_1=0.0, omega_s=0.0, omega_1=0.0)
    leg = f"leg 1 of cqr-default (m = {lp['m']:.3g} kg, l = {lp['l']:.4g} m, ϑ = {math.degrees(lp['theta1'] + lp['phi']):.1f}°)"
    st_text = "α_s = 2, α_1 = −3 rad/s², ω_s = 2, ω_1 = 1 rad/s"
    dal = "closed form: d'Alembert's principle T_1 = m (a + g Ŷ)·∂r/∂θ_1 + J ψ̈ with finite-difference accelerations of the leg's mass centre"

    def eq18_row(name, source, quantity, state, differs_because):
        """Eq. 18 as printed, the complete derivation and d'Alembert at one leg state."""
        return _row(
            id=f"rolling/eq18/{name}",
            source=source,
            quantity=f"{quantity}, {leg}",
            unit="N·m",
            paper=Value(label="eq. 18 as printed", value=_eq18_by_hand(geo, state)),
            studio=[
                Value(
                    label="complete derivation",
                    value=float(torque_complete(**geo, **state, J=lp["J"])),
                ),
                Value(label="eq. 18", value=float(torque_eq18(**geo, **state)), role="print"),
            ],
            check=Value(label="d'Alembert", value=_dalembert(lp, state)),
            check_method=dal,
            tol=1e-5,
            atol=1e-9,
            differs_because=differs_because,
            doc=DOC_CQR,
        )

    rows = [
        eq18_row(
            "static",
            "eqs 2, 18",
            "holding torque at rest",
            rest,
            "C5: eq. 18 prints + g cos ϑ; eq. 2 gives ∂U/∂θ_1 = −m g l cos ϑ (the static torque has the wrong sign)",
        ),
        eq18_row(
            "moving",
            "eqs 1–14, 18",
            f"leg motor torque in straight rolling ({st_text})",
            moving,
            "C3–C5: eq. 8 is inconsistent, eq. 18 does not follow from eqs 2, 10, 14 and has the gravity sign wrong",
        ),
        _row(
            id="rolling/eq15/beta0",
            source="eqs 15–18",
            quantity=f"eq. 15 at β = 0 minus eq. 18 ({st_text}), {leg}",
            unit="N·m",
            paper=Value(
                label="eq. 15 − eq. 18 as printed",
                value=_eq15_by_hand(geo, moving, 0.0) - _eq18_by_hand(geo, moving),
            ),
            studio=[
                Value(
                    label="complete derivation (β does not enter: eq. 15 at β = 0 is eq. 18)",
                    value=0.0,
                ),
                Value(
                    label="eq. 15 − eq. 18",
                    value=float(
                        torque_eq15(**geo, **moving, beta=0.0) - torque_eq18(**geo, **moving)
                    ),
                    role="print",
                ),
            ],
            check=Value(
                label="d'Alembert at β = 0 minus straight rolling",
                value=_dalembert(lp, moving, 0.0) - _dalembert(lp, moving, 0.0),
            ),
            check_method="eq. 18 is eq. 15 for β = 0 (eqs 16, 17): the difference must vanish",
            tol=1e-6,
            atol=1e-9,
            differs_because="C1: eq. 15's last velocity term repeats − R Cβ² Sφ Cϑ, which survives at β = 0 "
            "(m l R ω_s ω_1 sin φ cos ϑ)",
            doc=DOC_CQR,
        ),
        _row(
            id="rolling/eq15/heading",
            source="eq. 15",
            quantity=f"change of the torque with the heading, T_1(β = 0.8) − T_1(β = 0) ({st_text}), {leg}",
            unit="N·m",
            paper=Value(
                label="eq. 15 as printed",
                value=_eq15_by_hand(geo, moving, 0.8) - _eq15_by_hand(geo, moving, 0.0),
            ),
            studio=[
                Value(label="complete derivation (β does not enter)", value=0.0),
                Value(
                    label="eq. 15",
                    value=float(
                        torque_eq15(**geo, **moving, beta=0.8)
                        - torque_eq15(**geo, **moving, beta=0.0)
                    ),
                    role="print",
                ),
            ],
            check=Value(
                label="d'Alembert", value=_dalembert(lp, moving, 0.8) - _dalembert(lp, moving, 0.0)
            ),
            check_method=dal + ", at both headings",
            tol=1e-5,
            atol=1e-8,
            differs_because="C2: eq. 15 has Sβ Cβ where Sβ² belongs; for a constant heading the torque cannot depend on β",
            doc=DOC_CQR,
        ),
    ]
    return rows


@case("rolling-cqr-sympy", "rolling", slow=True)
def cqr_sympy_derivation() -> list[Row]:
    """The complete leg torque derived by sympy (eq. 14 with exact velocities, ~20 s)."""
    d = get_preset("cqr-default")
    lp = leg_parameters(d, 0)
    geo = {k: lp[k] for k in ("m", "l", "R", "R1", "phi", "theta1")}
    moving = dict(alpha_s=2.0, alpha_1=-3.0, omega_s=2.0, omega_1=1.0)
    sym = sp.lambdify(
        (
            CS.m,
            CS.l,
            CS.R,
            CS.R1,
            CS.phi,
            CS.theta,
            CS.alpha_s,
            CS.alpha_1,
            CS.omega_s,
            CS.omega_1,
            CS.beta,
            CS.g,
            CS.J,
        ),
        cqr_leg_torque(True),
        "math",
    )

    def sympy_T(st, beta=0.0):
        return float(
            sym(
                *(geo[k] for k in ("m", "l", "R", "R1", "phi", "theta1")),
                *(st[k] for k in ("alpha_s", "alpha_1", "omega_s", "omega_1")),
                beta,
                G,
                lp["J"],
            )
        )

    leg = f"leg 1 of cqr-default (m = {lp['m']:.3g} kg, l = {lp['l']:.4g} m, ϑ = {math.degrees(lp['theta1'] + lp['phi']):.1f}°)"
    st_text = "α_s = 2, α_1 = −3 rad/s², ω_s = 2, ω_1 = 1 rad/s"
    dal = "closed form: d'Alembert's principle T_1 = m (a + g Ŷ)·∂r/∂θ_1 + J ψ̈ with finite-difference accelerations of the leg's mass centre"
    return [
        _row(
            id="rolling/eq14/complete",
            source="eqs 1–14 (the complete derivation)",
            quantity=f"leg motor torque from eq. 14 with exact velocities, sympy ({st_text}, β = 0.8), {leg}",
            unit="N·m",
            paper=Value(
                label="eq. 14 (procedure only)",
                text="the paper derives eq. 15 from eq. 14; see the rows above",
            ),
            studio=[Value(label="sympy: derivation.cqr_leg_torque", value=sympy_T(moving, 0.8))],
            check=Value(label="d'Alembert", value=_dalembert(lp, moving, 0.8)),
            check_method=dal,
            tol=1e-5,
            doc=DOC_CQR,
        ),
    ]
