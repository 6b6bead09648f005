"""Rolling dynamics: paper eqs 19/33/35/36 by hand, rigorous model against a Newton–Euler
solution written here, against the sympy Lagrange derivation, energy balances of the
simulation, steady rolling and the undamped oscillation."""

import math

import numpy as np
import pytest
import sympy as sp

from app.core.motion import compile_expression
from app.core.rolling import derivation as D
from app.core.rolling.design import get_preset
from app.core.rolling.dynamics import (
    PlanarParams,
    contact_inertia,
    driving_moment_eq36,
    effective_inertia,
    friction_torque_eq19,
    motor_torque,
    phi_ddot,
    phi_ddot_eq33,
    phi_ddot_eq35,
    phi_ddot_paper,
    phi_ddot_rigorous,
    phi_ddot_rigorous_shell,
    simulate,
    steady_rolling,
    undamped_oscillation,
)

P = PlanarParams.from_design(get_preset("sqr-default"))
PROTO = PlanarParams.from_design(get_preset("sqr-prototype"))
G = 9.81


# ---------------------------------------------------------------- helpers
def _cross(a, b):
    """y component of a × b for vectors in the (x, z) plane."""
    return a[1] * b[0] - a[0] * b[1]


def newton_euler(p, theta, thetad, gamma, T_f, *, thetadd=None, alphadd=None, phid=0.0):
    """Two bodies (shell, leg assembly) pinned at the centre O, rolling contact at P.

    Unknowns u = (φ̈, F_cx, F_cz, F_px, F_pz, τ); in the shell frame θ̈ = α̈ − φ̈.
    Shell: M_s a_O = F_c + F_p + M_s g,  I_s φ̈ = (P − O) × F_c + τ − T_f  (about +y).
    Legs:  M a_p = −F_p + M g,  (C − M r²)(−θ̈) = (O − p) × (−F_p) − τ  (rotation about +y
    decreases θ; the motor torque τ acts on α = θ + φ).
    """
    et = np.array([math.cos(gamma), math.sin(gamma)])
    n = np.array([-math.sin(gamma), math.cos(gamma)])
    er = np.array([math.sin(theta), -math.cos(theta)])
    eth = np.array([math.cos(theta), math.sin(theta)])
    g = np.array([0.0, -G])
    Ic = p.C - p.M * p.r**2

    def residual(u):
        phidd, fcx, fcz, fpx, fpz, tau = u
        thdd = thetadd if thetadd is not None else alphadd - phidd
        Fc, Fp = np.array([fcx, fcz]), np.array([fpx, fpz])
        aO = p.R1 * phidd * et
        ap = aO + p.r * (thdd * eth - thetad**2 * er)
        r1 = p.M_s * aO - (Fc + Fp + p.M_s * g)
        r2 = p.I_s * phidd - (_cross(-p.R1 * n, Fc) + tau - T_f)
        r3 = p.M * ap - (-Fp + p.M * g)
        r4 = Ic * (-thdd) - (_cross(-p.r * er, -Fp) - tau)
        return np.array([*r1, r2, *r3, r4])

    b = residual(np.zeros(6))
    A = np.column_stack([residual(e) - b for e in np.eye(6)])
    return np.linalg.solve(A, -b)


# ------------------------------------------------------------ paper model
def test_friction_eq19_sign_and_viscous():
    np.testing.assert_allclose(
        friction_torque_eq19([-2.0, 0.0, 3.0], 0.1, 0.02), [-0.1 - 0.04, 0.0, 0.1 + 0.06]
    )
    assert float(friction_torque_eq19(1e-4, 0.1, 0.0, smooth_eps=1e-3)) == pytest.approx(
        0.1 * math.tanh(0.1)
    )


def test_eq33_eq35_eq36_by_hand():
    assert phi_ddot_eq33(0.05, 0.6, 0.01, math.radians(30)) == pytest.approx(
        0.05 * 0.6 * G * 0.5 / 0.01
    )
    assert phi_ddot_eq35(0.05, 0.6, 0.01, math.radians(30), 0.02) == pytest.approx(
        (0.05 * 0.6 * G * 0.5 - 0.02) / 0.01
    )
    assert driving_moment_eq36(0.05, 0.6, math.pi / 2, 0.12, math.radians(10)) == pytest.approx(
        0.6 * G * (0.05 - 0.12 * math.sin(math.radians(10)))
    )
    # the paper model of a design: eq. 35 with I of eq. 32, r_mc of eq. 27, θ of eq. 31
    acc = phi_ddot(P, model="paper", T_c=0.01, gamma_v=0.002, omega=1.5)
    T_f = 0.01 + 0.003
    assert acc == pytest.approx((P.r_paper * P.M * G * math.sin(P.theta0_paper) - T_f) / P.I_paper)


def test_paper_model_at_rest_has_no_coulomb_term():
    """Eq. 19 read literally: sgn 0 = 0."""
    assert phi_ddot(P, model="paper", T_c=5.0) == pytest.approx(float(phi_ddot_paper(P)))


# --------------------------------------------------------- rigorous model
STATES = [
    # theta, thetad, thetadd/alphadd, gamma, T_f
    (0.3, 0.0, 0.0, 0.0, 0.0),
    (0.6, 1.3, -2.0, 0.1, 0.02),
    (-1.0, -0.7, 3.0, -0.2, -0.01),
    (2.5, 2.0, 0.5, 0.3, 0.05),
]


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("p", [P, PROTO], ids=["default", "prototype"])
def test_rigorous_world_frame_matches_newton_euler(p, state):
    th, thd, thdd, gam, Tf = state
    u = newton_euler(p, th, thd, gam, Tf, thetadd=thdd)
    assert phi_ddot_rigorous(p, th, gam, Tf, thd, thdd) == pytest.approx(u[0], rel=1e-12)
    assert motor_torque(p, th, u[0], thdd, gam) == pytest.approx(u[5], rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("state", STATES)
def test_rigorous_shell_frame_matches_newton_euler(state):
    th, thd, add, gam, Tf = state
    u = newton_euler(P, th, thd, gam, Tf, alphadd=add)
    assert phi_ddot_rigorous_shell(P, th, gam, Tf, thd, add) == pytest.approx(u[0], rel=1e-12)
    assert motor_torque(P, th, u[0], add - u[0], gam) == pytest.approx(u[5], rel=1e-12)


def _lamb(expr, e):
    syms = (e.M_s, e.I_s, e.M, e.C, e.r, e.R1, e.g, e.gamma, e.T_f, e.theta, e.thetad)
    return sp.lambdify((*syms, e.thetadd, e.alphadd), expr, "math")


def test_rigorous_equations_match_the_sympy_lagrange_derivation():
    e = D.sqr_equations()
    fw, fs = _lamb(e.phidd_world, e), _lamb(e.phidd_shell, e)
    for th, thd, acc, gam, Tf in STATES:
        args = (P.M_s, P.I_s, P.M, P.C, P.r, P.R1, G, gam, Tf, th, thd)
        assert phi_ddot_rigorous(P, th, gam, Tf, thd, acc) == pytest.approx(
            fw(*args, acc, 0.0), rel=1e-12
        )
        assert phi_ddot_rigorous_shell(P, th, gam, Tf, thd, acc) == pytest.approx(
            fs(*args, 0.0, acc), rel=1e-12
        )


def test_held_legs_inertia_and_contact_inertia_by_hand():
    th, gam = 0.4, 0.1
    R1, M, Ms, r = P.R1, P.M, P.M_s, P.r
    assert effective_inertia(P, th, gam) == pytest.approx(
        P.I_s + (Ms + M) * R1**2 - M * r * R1 * math.cos(th - gam)
    )
    # rigid robot about the contact point: shell (parallel axis) + legs about P
    dist2 = R1**2 + r**2 - 2 * R1 * r * math.cos(th - gam)  # |p − P|²
    I_legs_cm = P.C - M * r**2
    assert contact_inertia(P, th, gam) == pytest.approx(P.I_s + Ms * R1**2 + I_legs_cm + M * dist2)


def test_rigorous_phi_ddot_with_static_friction():
    D_ = P.M * G * P.r * math.sin(P.theta0)
    inertia = P.A - P.B * math.cos(P.theta0)
    assert phi_ddot(P) == pytest.approx(D_ / inertia)
    assert phi_ddot(P, T_c=D_ * 1.01) == 0.0  # stiction holds the robot
    assert phi_ddot(P, T_c=0.5 * D_) == pytest.approx(0.5 * D_ / inertia)
    assert phi_ddot(P, T_c=0.5 * D_, omega=-1.0) == pytest.approx(1.5 * D_ / inertia)
    # vectorized over theta
    th = np.array([0.1, 0.2])
    np.testing.assert_allclose(
        phi_ddot(P, theta=th), P.M * G * P.r * np.sin(th) / (P.A - P.B * np.cos(th))
    )


def test_rigorous_and_paper_differ_for_the_defaults():
    """Reported in docs/derivations.md: the rigorous φ̈ is less than half of eq. 33's."""
    ratio = float(phi_ddot(P)) / float(phi_ddot(P, model="paper"))
    by_hand = P.I_paper / (P.A - P.B * math.cos(P.theta0))  # same r, θ for the default legs
    assert P.r_paper == pytest.approx(P.r) and P.theta0 == pytest.approx(P.theta0_paper)
    assert ratio == pytest.approx(by_hand)
    assert 0.4 < ratio < 0.5


# -------------------------------------------------------------- simulation
def _energy(p, phi, phid, theta, thetad, gamma):
    et = np.array([math.cos(gamma), math.sin(gamma)])
    vO = p.R1 * phid * et
    vp = vO + p.r * thetad * np.array([math.cos(theta), math.sin(theta)])
    zO = p.R1 * phi * math.sin(gamma)
    zp = zO - p.r * math.cos(theta)
    T = 0.5 * p.I_s * phid**2 + 0.5 * p.M_s * vO @ vO + 0.5 * p.M * vp @ vp
    T += 0.5 * (p.C - p.M * p.r**2) * thetad**2
    return T + G * (p.M_s * zO + p.M * zp)


def test_locked_motors_conserve_energy_on_a_slope():
    gam = math.radians(8)
    run = simulate(P, frame="shell", motor_speed=0.0, t_end=2.0, n_out=201, gamma=gam, theta0=1.2)
    assert run.success
    E = [
        _energy(P, *v, gam)
        for v in zip(run.phi, run.phi_dot, run.theta, run.theta_dot, strict=True)
    ]
    assert np.ptp(E) < 1e-8 * abs(E[0])  # integration tolerance rtol = 1e-9
    np.testing.assert_allclose(run.alpha, run.alpha[0], atol=1e-12)  # motors locked


def test_world_frame_power_balance():
    """dE/dt = τ α̇ − T_f φ̇ with the legs turned at θ̇ = 0.8 rad/s, viscous friction."""
    gam, gv = math.radians(4), 0.01
    run = simulate(
        P, frame="world", motor_speed=0.8, t_end=1.5, n_out=3001, gamma=gam, gamma_v=gv, theta0=0.2
    )
    E = np.array(
        [
            _energy(P, *v, gam)
            for v in zip(run.phi, run.phi_dot, run.theta, run.theta_dot, strict=True)
        ]
    )
    power = run.tau * (run.theta_dot + run.phi_dot) - run.T_f * run.phi_dot
    dE = np.gradient(E, run.t)
    np.testing.assert_allclose(dE[5:-5], power[5:-5], atol=2e-6 * np.abs(power).max())
    np.testing.assert_allclose(run.theta, 0.2 + 0.8 * run.t, atol=1e-9)


def test_held_legs_roll_with_constant_acceleration():
    run = simulate(P, frame="world", motor_speed=0.0, t_end=1.0, n_out=11)
    acc = float(phi_ddot(P))
    np.testing.assert_allclose(run.phi, 0.5 * acc * run.t**2, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(run.x, P.R1 * run.phi)
    # the motors hold the legs against gravity and the acceleration reaction
    tau = P.M * G * P.r * math.sin(P.theta0) + P.B * math.cos(P.theta0) * acc
    np.testing.assert_allclose(run.tau, tau, rtol=1e-9)


def test_paper_model_simulation_is_eq33():
    run = simulate(P, model="paper", frame="world", t_end=1.0, n_out=5)
    acc = P.r_paper * P.M * G * math.sin(P.theta0_paper) / P.I_paper
    np.testing.assert_allclose(run.phi, 0.5 * acc * run.t**2, rtol=1e-9, atol=1e-12)


def test_motor_speed_jump_keeps_the_generalized_momentum():
    """A step of the motor speed Δω (shell frame) changes φ̇ by −(B c − C) Δω/(A − 2 B c + C)."""
    law = compile_expression("IF(time-0.5: 0, 0, 3)")
    run = simulate(
        PROTO, frame="shell", motor_speed=law, t_end=0.52, n_out=521, theta0=0.0, max_step=1e-3
    )
    i = np.searchsorted(run.t, 0.5)
    c = math.cos(run.theta[i])
    jump = -(PROTO.B * c - PROTO.C) * 3.0 / (PROTO.A - 2 * PROTO.B * c + PROTO.C)
    assert run.phi_dot[i + 2] - run.phi_dot[i - 2] == pytest.approx(jump, rel=2e-3)


def test_callable_and_motion_function_laws_agree():
    a = simulate(PROTO, motor_speed=lambda t: 2 * t, t_end=1.0, n_out=11)
    b = simulate(PROTO, motor_speed=compile_expression("2*time"), t_end=1.0, n_out=11)
    np.testing.assert_allclose(a.phi, b.phi, rtol=1e-12, atol=1e-14)


def test_bad_arguments():
    with pytest.raises(ValueError, match="model"):
        phi_ddot(P, model="exact")
    with pytest.raises(ValueError, match="frame"):
        simulate(P, frame="body")
    with pytest.raises(ValueError, match="t_end"):
        simulate(P, t_end=0.0)


# ------------------------------------------------------- steady rolling
def test_steady_rolling_tilt_by_hand():
    w, Tc, gv, gam = 2.0, 0.01, 0.02, math.radians(3)
    st = steady_rolling(P, w, gamma=gam, T_c=Tc, gamma_v=gv)
    T_f = Tc + gv * w
    s = (T_f + (P.M + P.M_s) * G * P.R1 * math.sin(gam)) / (P.M * G * P.r)
    assert st.feasible and st.v == pytest.approx(w * P.R1)
    assert st.theta == pytest.approx(math.asin(s))
    assert st.tau == pytest.approx(P.M * G * P.r * s)
    sp_ = steady_rolling(P, w, model="paper", gamma=gam, T_c=Tc, gamma_v=gv)
    assert sp_.theta == pytest.approx(
        math.asin((T_f + P.M * G * P.R1 * math.sin(gam)) / (P.M * G * P.r_paper))
    )
    assert not steady_rolling(P, w, gamma=math.radians(30)).feasible
    # vectorized
    v = steady_rolling(P, np.array([1.0, 2.0]), gamma_v=gv)
    assert v.theta.shape == (2,)


def test_simulation_converges_to_steady_rolling():
    w, Tc, gv, gam = 2.0, 0.01, 0.05, math.radians(2)
    run = simulate(
        PROTO, motor_speed=w, t_end=12.0, n_out=121, gamma=gam, T_c=Tc, gamma_v=gv, theta0=0.0
    )
    st = steady_rolling(PROTO, w, gamma=gam, T_c=Tc, gamma_v=gv)
    assert run.phi_dot[-1] == pytest.approx(w, rel=1e-5)
    assert run.v[-1] == pytest.approx(w * PROTO.R1, rel=1e-5)
    assert run.theta[-1] == pytest.approx(st.theta, rel=1e-5)


# ------------------------------------------------- undamped oscillation
@pytest.mark.parametrize("model", ["rigorous", "paper"])
def test_undamped_oscillation_matches_the_simulation(model):
    w = 2.0
    osc = undamped_oscillation(P, w, model=model)
    run = simulate(
        P,
        model=model,
        motor_speed=w,
        t_end=3 * osc.period,
        n_out=30001,
        theta0=0.0,
        rtol=1e-11,
        atol=1e-13,
    )
    assert run.theta.max() == pytest.approx(osc.amplitude, rel=1e-6)
    assert run.phi_dot.min() == pytest.approx(osc.speed_min, abs=1e-6)
    assert run.phi_dot.max() == pytest.approx(osc.speed_max, rel=1e-6)
    th = run.theta
    k = np.where((th[:-1] < 0) & (th[1:] >= 0))[0]
    tc = run.t[k] - th[k] * (run.t[k + 1] - run.t[k]) / (th[k + 1] - th[k])
    assert np.diff(tc).mean() == pytest.approx(osc.period, rel=1e-6)
    # mean speed over whole periods is ω R1 even without friction
    i = np.searchsorted(run.t, tc[-1])
    assert (run.phi[i] - run.phi[np.searchsorted(run.t, tc[0])]) / (
        run.t[i] - run.t[np.searchsorted(run.t, tc[0])]
    ) == pytest.approx(w, rel=1e-3)


def test_oscillation_closed_forms_by_hand():
    w = 0.5
    osc = undamped_oscillation(P, w)
    I0 = P.I_s + P.M_s * P.R1**2 + P.C + P.M * (P.R1**2 - 2 * P.R1 * P.r)
    assert osc.inertia == pytest.approx(I0)
    assert osc.omega_n == pytest.approx(math.sqrt(P.M * G * P.r / I0))
    assert math.cos(osc.amplitude) == pytest.approx(1 - I0 * w**2 / (2 * P.M * G * P.r))
    small = undamped_oscillation(P, 1e-3)
    assert small.period == pytest.approx(2 * math.pi / small.omega_n, rel=1e-6)
    # paper: simple pendulum with I of eq. 32; period from the complete elliptic integral
    pap = undamped_oscillation(P, w, model="paper")
    wn = math.sqrt(P.M * G * P.r_paper / P.I_paper)
    k = math.sin(pap.amplitude / 2)
    from scipy.special import ellipk

    assert pap.period == pytest.approx(4 / wn * ellipk(k**2), rel=1e-10)
    # fast enough to go over the top: no oscillation
    assert math.isnan(undamped_oscillation(P, 50.0).amplitude)


# ------------------------------------------------------- documentation
def _defaults_table() -> str:
    from app.core.rolling import analyze
    from app.core.rolling.slope import slope_limits

    names = ("sqr-default", "sqr-prototype", "cqr-default")
    ds = [get_preset(n) for n in names]
    pap = [analyze(d, model="paper") for d in ds]
    rig = [analyze(d) for d in ds]
    lim = [slope_limits(d) for d in ds]
    osc_r = [undamped_oscillation(d, 2.0) for d in ds]
    osc_p = [undamped_oscillation(d, 2.0, model="paper") for d in ds]
    up = math.radians(5)
    st_r = [steady_rolling(d, 2.0, gamma=up, T_c=0.01, gamma_v=0.05) for d in ds]
    st_p = [steady_rolling(d, 2.0, model="paper", gamma=up, T_c=0.01, gamma_v=0.05) for d in ds]
    deg = math.degrees
    rows = ["| quantity | " + " | ".join(names) + " |", "|---|---|---|---|"]

    def row(label, vals, fmt="{}"):
        rows.append(f"| {label} | " + " | ".join(fmt.format(v) for v in vals) + " |")

    row(
        "M_ball / M_mc (kg)",
        [f"{d.shell.M_ball:g} / {a['M_mc']:g}" for d, a in zip(ds, rig, strict=True)],
    )
    row("r_mc (m), θ_mc (°)", [f"{a['r_mc']:.5f}, {deg(a['theta_mc']):.2f}" for a in rig])
    row("I_ball, eq. 28 / cylinder (kg·m²)", [a["I_ball"] for a in rig], "{:.6f}")
    row("I_in, eq. 29 (kg·m²)", [a["I_legs"] for a in pap], "{:.6f}")
    row("legs about the axis (kg·m²)", [a["I_legs"] for a in rig], "{:.6f}")
    row("I, eq. 32 (kg·m²)", [a["I"] for a in pap], "{:.6f}")
    row("I, rigorous `A − B cos θ` (kg·m²)", [a["I"] for a in rig], "{:.6f}")
    row("φ̈ eq. 33 (rad/s²)", [a["phi_ddot"] for a in pap], "{:.4f}")
    row("φ̈ rigorous (rad/s²)", [a["phi_ddot"] for a in rig], "{:.4f}")
    row(
        "rigorous / eq. 33",
        [r["phi_ddot"] / p["phi_ddot"] for r, p in zip(rig, pap, strict=True)],
        "{:.4f}",
    )
    row("slope eq. 38 at θ_mc (°)", [deg(x["eq38"]) for x in lim], "{:.2f}")
    row("slope rigorous at θ_mc (°)", [deg(x["rigorous"]) for x in lim], "{:.2f}")
    row("slope eq. 39, sin⁻¹(r_mc/R1) (°)", [deg(x["eq39"]) for x in lim], "{:.2f}")
    row("slope rigorous max, θ = 90° (°)", [deg(x["rigorous_max"]) for x in lim], "{:.2f}")
    row(
        "steady tilt at ω = 2 rad/s, 5° uphill, T_c = 0.01, γ_v = 0.05: paper / rigorous (°)",
        [f"{deg(p.theta):.2f} / {deg(r.theta):.2f}" for p, r in zip(st_p, st_r, strict=True)],
    )
    row(
        "oscillation period at ω = 2 rad/s: paper / rigorous (s)",
        [f"{p.period:.4f} / {r.period:.4f}" for p, r in zip(osc_p, osc_r, strict=True)],
    )
    return "\n".join(rows)


def test_docs_table_matches_the_code():
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[3] / "docs" / "derivations.md").read_text()
    block = doc.split("<!-- rolling:defaults -->\n", 1)[1].split("\n<!-- /rolling:defaults -->", 1)[
        0
    ]
    assert block == _defaults_table()


# ------------------------------------------------------------- analyze
def test_analyze_returns_exactly_the_rest_fields_by_hand():
    from app.core.rolling import ANALYZE_FIELDS, analyze
    from app.core.rolling.design import LegMass, RollingDesign, Shell

    lm = [LegMass(mass=0.1, position=(0.02, s * 0.03, -0.04)) for s in (1, -1, 1, -1)]
    d = RollingDesign(leg_masses=lm, shell=Shell(R1=0.1, R2=0.09, M_ball=0.4))
    gam, Tc, gv, w = math.radians(2), 0.002, 0.001, 1.5
    rig = analyze(d, gamma=gam, T_c=Tc, gamma_v=gv, omega=w)
    pap = analyze(d.model_dump(), model="paper", gamma=gam, T_c=Tc, gamma_v=gv, omega=w)
    assert tuple(rig) == tuple(pap) == ANALYZE_FIELDS
    I_ball = 0.4 * 0.4 * (0.1**5 - 0.09**5) / (0.1**3 - 0.09**3)
    M, r3, ra = 0.4, math.sqrt(0.02**2 + 0.04**2), math.hypot(0.02, 0.04)
    th = math.atan2(0.02, 0.04)
    I_in = 0.4 * (0.02**2 + 0.03**2 + 0.04**2)
    T_f = Tc + gv * w
    assert pap["I_ball"] == rig["I_ball"] == pytest.approx(I_ball)
    assert pap["I_legs"] == pytest.approx(I_in)
    assert pap["I"] == pytest.approx(I_ball + I_in)
    assert pap["r_mc"] == pytest.approx(math.sqrt(0.02**2 + 0.04**2))  # y parts cancel
    assert pap["theta_mc"] == rig["theta_mc"] == pytest.approx(th)
    assert pap["phi_ddot"] == pytest.approx(
        (M * G * (r3 * math.sin(th) - 0.1 * math.sin(gam)) - T_f) / (I_ball + I_in)
    )
    assert pap["max_slope"] == pytest.approx(math.asin(r3 / 0.1))
    assert rig["I_legs"] == pytest.approx(0.4 * (0.02**2 + 0.04**2))
    I = I_ball + (0.4 + M) * 0.01 - M * ra * 0.1 * math.cos(th - gam)  # noqa: E741
    assert rig["I"] == pytest.approx(I)
    assert rig["r_mc"] == pytest.approx(ra)
    assert rig["phi_ddot"] == pytest.approx(
        (M * G * ra * math.sin(th) - 0.8 * G * 0.1 * math.sin(gam) - T_f) / I
    )
    assert rig["max_slope"] == pytest.approx(math.asin((M * G * ra - T_f) / (0.8 * G * 0.1)))
    assert all(isinstance(v, float) for v in rig.values())


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"model": "exact"}, "model"),
        ({"gamma": float("nan")}, "gamma"),
        ({"gamma": math.pi / 2}, "gamma"),
        ({"T_c": -1.0}, "T_c"),
        ({"gamma_v": -0.1}, "gamma_v"),
        ({"omega": float("inf")}, "omega"),
    ],
)
def test_analyze_bad_arguments_name_the_field(kwargs, field):
    from app.core.rolling import analyze

    with pytest.raises(ValueError, match=f"^{field}:"):
        analyze(get_preset("sqr-default"), **kwargs)


def test_analyze_needs_the_closed_state():
    from app.core.rolling import analyze

    with pytest.raises(ValueError, match="^state:"):
        analyze(get_preset("sqr-default").opened())
