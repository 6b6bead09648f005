"""Forward dynamics and profile runs, checked against hand-derived closed forms.

Notation for the hand derivations: ρ_i = r (1 − s_i) (ground speed per sprocket rate),
m_t = m_R + 2m, and for a horizontal plane (γ = 0) the kinetic energy of eqs 4.1-4.15 with
the track centres at ±H/2 (consistent variant) or ±H (published, as printed)::

    E = ½ m_t V² + ½ J β̇² + ½ I_X (α̇1² + α̇2²),   V = (v1 + v2)/2,  β̇ = (v2 − v1)/H
    J = I_R + 2 I_Z + m H²/2   (consistent)       J = I_R + 2 I_Z + 2 m H²   (published)

(the cross terms ±m V H β̇ of the two tracks cancel).  The power of the applied forces is
``P = M_n1 α̇1 + M_n2 α̇2 − P_u V − F_D|V| − W_t1|v1| − W_t2|v2| − M_p|β̇| − (G − F_w) ż``
(consistent), and with ``½ W_ti v_i`` and ``M_p β̇`` as printed in eq. 4.19 (published).
Every expected value below follows from dE/dt = P.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.params import TrackedParams
from app.core.tracked.profiles import (
    ArcProfile,
    StraightProfile,
    TurnProfile,
    profile_duration,
    profile_ground_motion,
    profile_knots,
    profile_track_motion,
)
from app.core.tracked.simulate import (
    InitialState,
    SimulationDiverged,
    SimulationResult,
    simulate,
)

P8 = TrackedParams()  # paper section 8
R = 0.02794
RHO = R * (1 - 0.011)
M_T = 3.04 + 2 * 1.1
I_X = 0.000059
H = 0.12


def J(variant: str) -> float:
    return 0.0194 + 2 * 0.000651 + (0.5 if variant == "consistent" else 2.0) * 1.1 * H**2


def _trapz_total(y, t) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


@pytest.mark.parametrize("variant", ["consistent", "published"])
def test_steady_state_torque_keeps_constant_speed(variant):
    p = P8.model_copy(update={"F_D": 0.3, "W_t1": 0.4, "W_t2": 0.4})
    # Power balance 2 M α̇ = (P_u + F_D) V + W_t (v1 + v2) (consistent), or with ½ W_t
    # (eq. 4.19 as printed): per track M = ½ (P_u + F_D) ρ + k W_t ρ.
    k = 1.0 if variant == "consistent" else 0.5
    M_ss = 0.5 * (10.0 + 0.3) * RHO + k * 0.4 * RHO
    w = 2.0
    res = simulate(
        TrackedModel(p, variant=variant),
        torques=(M_ss, M_ss),
        t_end=5.0,
        dt=0.01,
        initial=InitialState(alpha_dot1=w, alpha_dot2=w),
    )
    assert res.t.size == 501 and res.t[-1] == 5.0
    np.testing.assert_allclose(res.alpha_dot1, w, rtol=1e-9)
    np.testing.assert_allclose(res.alpha_dot2, w, rtol=1e-9)
    np.testing.assert_allclose(res.y_C, RHO * w * res.t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.V_C, RHO * w, rtol=1e-9)
    np.testing.assert_allclose(res.x_C, 0.0, atol=1e-12)
    np.testing.assert_allclose(res.beta, 0.0, atol=1e-12)
    np.testing.assert_allclose(res.alpha1, w * res.t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.M_n1, M_ss)


@pytest.mark.parametrize("variant", ["consistent", "published"])
def test_constant_acceleration_from_rest(variant):
    # Straight, β = γ = 0, equal torques M: dE/dt = P gives
    # (m_t ρ² + 2 I_X) α̈ = 2 M − P_u ρ   (section-8 data: F_D = W_t = M_p = 0).
    M = 0.3
    acc = (2 * M - 10.0 * RHO) / (M_T * RHO**2 + 2 * I_X)
    res = simulate(TrackedModel(P8, variant=variant), torques=(M, M), t_end=2.0, dt=0.001)
    np.testing.assert_allclose(res.alpha_dot1, acc * res.t, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(res.alpha_dot2, acc * res.t, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(res.alpha1, 0.5 * acc * res.t**2, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.y_C, 0.5 * RHO * acc * res.t**2, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.V_C, RHO * acc * res.t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.x_C, 0.0, atol=1e-12)


@pytest.mark.parametrize("variant", ["consistent", "published"])
def test_turn_in_place_with_opposite_torques(variant):
    # P_u = 0 (a pull would also move C).  α̇1 = −w, α̇2 = w: V = 0, β̇ = 2 ρ w / H,
    # E = ½ J (2ρw/H)² + I_X w², P = 2 τ w  →  ẇ = τ / (2 J ρ² / H² + I_X).
    p = P8.model_copy(update={"P_u": 0.0})
    tau = 0.02
    wdot = tau / (2 * J(variant) * RHO**2 / H**2 + I_X)
    res = simulate(
        TrackedModel(p, variant=variant),
        torques=(-tau, tau),
        t_end=1.5,
        dt=0.005,
        initial=InitialState(beta=0.4, x_C=1.0, y_C=2.0),
    )
    np.testing.assert_allclose(res.alpha_dot2, wdot * res.t, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(res.alpha_dot1, -wdot * res.t, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(res.beta, 0.4 + (2 * RHO / H) * 0.5 * wdot * res.t**2, rtol=1e-9)
    np.testing.assert_allclose(res.x_C, 1.0, atol=1e-12)
    np.testing.assert_allclose(res.y_C, 2.0, atol=1e-12)
    np.testing.assert_allclose(res.V_C, 0.0, atol=1e-12)


def test_energy_balance_with_all_forces():
    # Consistent variant, all resistances active, speeds kept away from 0 so that the
    # (regularised) resistance signs are all +1.  Torques are motion functions.
    p = P8.model_copy(update={"F_D": 0.4, "W_t1": 0.3, "W_t2": 0.5, "M_p": 0.01})
    model = TrackedModel(p)
    res = simulate(
        model,
        torques=("0.2 + 0.02*sin(3*time)", "0.27 + 0.02*cos(2*time)"),
        t_end=2.0,
        dt=5e-4,
        initial=InitialState(alpha_dot1=4.0, alpha_dot2=5.0),
    )
    v1, v2 = RHO * res.alpha_dot1, RHO * res.alpha_dot2
    V, bd = (v1 + v2) / 2, (v2 - v1) / H
    assert v1.min() > 0.05 and bd.min() > 0.05  # the signs never change
    E = 0.5 * M_T * V**2 + 0.5 * J("consistent") * bd**2
    E += 0.5 * I_X * (res.alpha_dot1**2 + res.alpha_dot2**2)
    np.testing.assert_allclose(
        E,
        model.kinetic_energy(np.stack([res.alpha_dot1, res.alpha_dot2], -1), res.beta),
        rtol=1e-12,
    )
    power = (
        res.M_n1 * res.alpha_dot1
        + res.M_n2 * res.alpha_dot2
        - 10.0 * V
        - 0.4 * np.abs(V)
        - 0.3 * np.abs(v1)
        - 0.5 * np.abs(v2)
        - 0.01 * np.abs(bd)
    )
    np.testing.assert_allclose(res.M_n1, 0.2 + 0.02 * np.sin(3 * res.t))
    work = _trapz_total(power, res.t)
    assert E[-1] - E[0] == pytest.approx(work, rel=1e-6)
    # and along the way (cumulative)
    cum = np.concatenate([[0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(res.t))])
    np.testing.assert_allclose(E - E[0], cum, rtol=0, atol=1e-6 * abs(work))


@pytest.mark.parametrize("slope_form", ["printed", "corrected"])
def test_energy_balance_on_a_slope(slope_form):
    # γ ≠ 0: gravity and buoyancy do work −(G − F_w) ż (no potential energy in E).
    gamma = 0.15
    p = P8.model_copy(update={"gamma": gamma})
    model = TrackedModel(p, slope_form=slope_form)
    res = simulate(model, torques=(0.45, 0.5), t_end=1.5, dt=5e-4, initial=InitialState(beta=0.3))
    ad = np.stack([res.alpha_dot1, res.alpha_dot2], axis=-1)
    E = model.kinetic_energy(ad, res.beta)
    V = RHO * (res.alpha_dot1 + res.alpha_dot2) / 2
    zdot = V * (math.sin(gamma) if slope_form == "printed" else np.cos(res.beta) * math.sin(gamma))
    power = 0.45 * res.alpha_dot1 + 0.5 * res.alpha_dot2 - 10.0 * V - (51.404 - 18.639) * zdot
    assert E[-1] - E[0] == pytest.approx(_trapz_total(power, res.t), rel=1e-6)
    # ż from the pose equals the rate used in the power balance
    assert res.z_C[-1] == pytest.approx(_trapz_total(zdot, res.t), rel=1e-6)


def test_torque_below_rolling_resistance_creeps():
    # The forward dynamics regularise sgn(α̇) as tanh(α̇/ε): a torque M below the rolling
    # resistance W_t ρ cannot start the robot properly; it settles where
    # M = W_t ρ tanh(α̇/ε), i.e. α̇ = ε atanh(M / (W_t ρ)) (P_u = 0).  Stiff near α̇ = 0.
    p = P8.model_copy(update={"P_u": 0.0, "W_t1": 2.0, "W_t2": 2.0, "M_p": 0.3})
    model = TrackedModel(p)
    M = 0.01
    res = simulate(model, torques=(M, M), t_end=3.0, dt=0.01)
    creep = model.smooth_eps * math.atanh(M / (2.0 * RHO))
    late = res.t > 0.1
    np.testing.assert_allclose(res.alpha_dot1[late], creep, rtol=1e-7)
    np.testing.assert_allclose(res.alpha_dot2[late], creep, rtol=1e-7)
    np.testing.assert_allclose(res.beta, 0.0, atol=1e-12)


def test_environment_forces_feed_the_dynamics():
    # Water, f = 0.05: W_t = f (G − F_w)/2 per track with F_w = ρ g V; the steady torque
    # is then ½ P_u ρ + W_t ρ per track (consistent variant, power balance).
    from app.core.tracked.environment import Environment, apply_environment

    p, _ = apply_environment(P8, Environment(fluid="water", rolling_coefficient=0.05))
    W_t = 0.05 * (51.404 - 998.2 * 9.81 * 0.0019) / 2
    M_ss = 0.5 * 10.0 * RHO + W_t * RHO
    res = simulate(
        TrackedModel(p),
        torques=(M_ss, M_ss),
        t_end=2.0,
        dt=0.1,
        initial=InitialState(alpha_dot1=3.0, alpha_dot2=3.0),
    )
    np.testing.assert_allclose(res.alpha_dot1, 3.0, rtol=1e-9)
    np.testing.assert_allclose(res.y_C, 3.0 * RHO * res.t, rtol=1e-9)


def test_timeout():
    from app.core.tracked.simulate import SimulationTimeout

    with pytest.raises(SimulationTimeout, match="budget"):
        simulate(TrackedModel(P8), torques=("sin(time)", 0.3), t_end=10.0, dt=0.01, timeout_s=1e-9)


def _inverse_torques(model: TrackedModel, profile):
    """Callables evaluating the profile's inverse dynamics exactly at any t."""
    p = model.params

    def M_n(t):
        t = np.asarray(t, dtype=float)
        tm = profile_track_motion(p, profile, t)
        beta = profile_ground_motion(profile, p.H, t).B
        return model.inverse_dynamics(tm.alpha_dot, tm.alpha_ddot, beta).M_n

    return (lambda t: M_n(t)[..., 0]), (lambda t: M_n(t)[..., 1])


@pytest.mark.parametrize(
    ("params", "variant", "profile", "eps"),
    [
        (P8, "consistent", ArcProfile(radius=0.4, angle=1.0, v_max=0.1, a_max=0.2), None),
        (P8, "published", ArcProfile(radius=-0.3, angle=-0.8, v_max=0.1, a_max=0.2), None),
        (P8, "consistent", TurnProfile(angle=1.0, omega_max=0.8, alpha_max=1.5), None),
        (
            P8.model_copy(update={"F_D": 0.5, "W_t1": 0.3, "W_t2": 0.6, "M_p": 0.05}),
            "consistent",
            ArcProfile(radius=0.5, angle=0.6, v_max=0.08, a_max=0.3),
            0.0,  # exact resistance signs, as in the inverse dynamics
        ),
    ],
)
def test_inverse_then_forward_round_trip(params, variant, profile, eps):
    kw = {} if eps is None else {"smooth_eps": eps}
    model = TrackedModel(params, variant=variant, **kw)
    T = profile_duration(profile)
    ref = simulate(model, profile=profile, dt=0.01)
    assert ref.t[-1] == pytest.approx(T)
    tau1, tau2 = _inverse_torques(model, profile)
    fwd = simulate(
        model, torques=(tau1, tau2), t_end=ref.t[-1], dt=0.01, breakpoints=profile_knots(profile)
    )
    np.testing.assert_allclose(fwd.M_n1, ref.M_n1, rtol=1e-12, atol=1e-14)
    scale = np.abs(ref.alpha_dot1).max() + np.abs(ref.alpha_dot2).max()
    for name in ("alpha_dot1", "alpha_dot2"):
        np.testing.assert_allclose(getattr(fwd, name), getattr(ref, name), atol=1e-7 * scale)
    for name in ("x_C", "y_C", "beta", "alpha1", "alpha2"):
        np.testing.assert_allclose(getattr(fwd, name), getattr(ref, name), atol=1e-7)


def test_profile_run_straight_fig_11_structure():
    # Rectilinear run as in Fig. 11: the torque per track is
    # M = ½ [(m_t ρ² + 2 I_X) α̈ + P_u ρ] with α̈ = ±a/ρ or 0.
    prof = StraightProfile(distance=0.5, v_max=0.1, a_max=0.2)
    T = 0.5 / 0.1 + 0.1 / 0.2
    res = simulate(TrackedModel(P8), profile=prof, dt=0.01, t_end=T + 1.0)
    assert res.t[-1] == pytest.approx(T + 1.0) and res.warnings == ()
    acc_phase = res.t < 0.5 - 1e-9
    cruise = (res.t > 0.5 + 1e-9) & (res.t < T - 0.5 - 1e-9)
    dec = (res.t > T - 0.5 + 1e-9) & (res.t < T - 1e-9)
    rest = res.t >= T
    hold = 0.5 * 10.0 * RHO
    push = 0.5 * (M_T * RHO**2 + 2 * I_X) * (0.2 / RHO)
    np.testing.assert_allclose(res.M_n1[acc_phase], hold + push, rtol=1e-12)
    np.testing.assert_allclose(res.M_n2[cruise], hold, rtol=1e-12)
    np.testing.assert_allclose(res.M_n1[dec], hold - push, rtol=1e-12)
    np.testing.assert_allclose(res.M_n1[rest], hold, rtol=1e-12)  # holding against the pull
    assert res.y_C[-1] == pytest.approx(0.5, abs=1e-12)
    np.testing.assert_allclose(res.y_C[rest], 0.5, atol=1e-12)
    np.testing.assert_allclose(res.alpha_dot1[rest], 0.0)
    np.testing.assert_allclose(res.V_C.max(), 0.1, rtol=1e-12)


def test_profile_pose_closed_forms():
    beta0, x0, y0 = 0.3, 1.0, -2.0
    init = InitialState(beta=beta0, x_C=x0, y_C=y0, alpha1=5.0)
    prof = StraightProfile(distance=-0.4, v_max=0.1, a_max=0.2)
    res = simulate(TrackedModel(P8), profile=prof, dt=0.05, initial=init)
    S = profile_ground_motion(prof, H, res.t).S
    np.testing.assert_allclose(res.x_C, x0 + S * math.sin(beta0), atol=1e-13)
    np.testing.assert_allclose(res.y_C, y0 + S * math.cos(beta0), atol=1e-13)
    np.testing.assert_allclose(res.alpha1, 5.0 + S / RHO, atol=1e-12)
    # Arc: β = β0 + S/R, x = x0 + R [cos β0 − cos β], y = y0 + R [sin β − sin β0] cos γ,
    # z = S sin γ (printed slope form); coarse output step, exact integration.
    gamma, Rad = 0.2, -0.35
    p = P8.model_copy(update={"gamma": gamma})
    arc = ArcProfile(radius=Rad, angle=2.5, v_max=0.12, a_max=0.3)
    res = simulate(TrackedModel(p), profile=arc, dt=0.5, initial=init, t_end=10.2)
    assert any("not a multiple" in w for w in res.warnings)
    S = profile_ground_motion(arc, H, res.t).S
    beta = beta0 + S / Rad
    np.testing.assert_allclose(res.beta, beta, atol=1e-13)
    np.testing.assert_allclose(res.x_C, x0 + Rad * (math.cos(beta0) - np.cos(beta)), atol=1e-11)
    np.testing.assert_allclose(
        res.y_C, y0 + Rad * (np.sin(beta) - math.sin(beta0)) * math.cos(gamma), atol=1e-11
    )
    np.testing.assert_allclose(res.z_C, S * math.sin(gamma), atol=1e-12)
    assert res.beta[-1] == pytest.approx(beta0 - 2.5)


def test_profile_run_options():
    prof = TurnProfile(angle=1.0)
    T = profile_duration(prof)
    res = simulate(TrackedModel(P8), profile=prof, dt=0.01, t_end=T / 2)
    assert any("cut" in w for w in res.warnings)
    with pytest.raises(ValueError, match="rest"):
        simulate(TrackedModel(P8), profile=prof, dt=0.01, initial=InitialState(alpha_dot1=1.0))
    with pytest.raises(ValueError, match="H/2"):
        simulate(TrackedModel(P8), profile=ArcProfile(radius=0.01), dt=0.01)
    zero = simulate(TrackedModel(P8), profile=StraightProfile(distance=0.0), dt=0.01)
    assert zero.t.tolist() == [0.0]


def test_motion_function_torque_with_if_step():
    # Hold against the pull until t = 1 s, then M = 0.3 N·m:
    # α̇ = α̈ (t − 1)⁺ with α̈ = (2·0.3 − P_u ρ) / (m_t ρ² + 2 I_X).
    hold = 0.5 * 10.0 * RHO
    expr = f"IF(time-1: {hold!r}, {hold!r}, 0.3)"
    acc = (2 * 0.3 - 10.0 * RHO) / (M_T * RHO**2 + 2 * I_X)
    res = simulate(TrackedModel(P8), torques=(expr, expr), t_end=2.0, dt=0.01)
    late = np.clip(res.t - 1.0, 0.0, None)
    np.testing.assert_allclose(res.alpha_dot1, acc * late, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(res.y_C, 0.5 * RHO * acc * late**2, rtol=1e-9, atol=1e-11)
    assert res.M_n1[0] == pytest.approx(hold) and res.M_n1[-1] == 0.3
    assert any("IF" in w for w in res.warnings)
    # a callable with a switch declared through ``breakpoints`` gives the same run
    step = lambda t: np.where(np.asarray(t) < 1.0, hold, 0.3)  # noqa: E731
    res2 = simulate(TrackedModel(P8), torques=(step, step), t_end=2.0, dt=0.01, breakpoints=[1.0])
    np.testing.assert_allclose(res2.alpha_dot1, res.alpha_dot1, rtol=1e-9, atol=1e-10)


def test_divergence_is_detected():
    with pytest.raises(SimulationDiverged, match=r"t = .*track ground speeds"):
        simulate(TrackedModel(P8), torques=(1e4, 1e4), t_end=10.0, dt=0.01)

    class Broken(TrackedModel):
        def accelerations(self, alpha_dot, beta, M_n, gamma=None):
            out = super().accelerations(alpha_dot, beta, M_n, gamma)
            return np.where(np.abs(alpha_dot) > 1.0, np.nan, out)

    with pytest.raises(SimulationDiverged, match="non-finite"):
        simulate(Broken(P8), torques=(0.3, 0.3), t_end=5.0, dt=0.01)


def test_motion_function_run_matches_an_independent_integration():
    """The spiral (a motion function on one track) against DOP853 at rtol 1e-12 on the numpy
    equations, with the torque written out by hand: the scalar right-hand side, the compiled
    motion function and the LSODA run agree with it."""
    from scipy.integrate import solve_ivp

    from app.core.tracked.kinematics import body_velocities

    model = TrackedModel(P8)

    def rates(t, y):
        M_n = np.array([0.15 + 0.01 * np.sin(2 * np.pi * t), 0.15])
        acc = model.accelerations(y[6:8], y[3], M_n)
        bv = body_velocities(P8, y[6], y[7], y[3])
        return [bv.x_dot, bv.y_dot, bv.z_dot, bv.beta_dot, y[6], y[7], acc[0], acc[1], 0.0]

    t = np.linspace(0.0, 3.0, 31)
    ref = solve_ivp(rates, (0.0, 3.0), np.zeros(9), "DOP853", t, rtol=1e-12, atol=1e-14).y
    res = simulate(model, torques=("0.15 + 0.01*sin(2*pi*time)", 0.15), t_end=3.0, dt=0.1)
    assert abs(res.beta[-1]) > 0.1  # it turns
    names = {"x_C": 0, "y_C": 1, "beta": 3, "alpha1": 4, "alpha_dot1": 6, "alpha_dot2": 7}
    for name, k in names.items():
        np.testing.assert_allclose(getattr(res, name), ref[k], rtol=1e-8, atol=1e-10)


def test_input_errors():
    model = TrackedModel(P8)
    with pytest.raises(ValueError, match="exactly one"):
        simulate(model, dt=0.01, t_end=1.0)
    with pytest.raises(ValueError, match="exactly one"):
        simulate(model, torques=(0, 0), profile=StraightProfile(), dt=0.01, t_end=1.0)
    with pytest.raises(ValueError, match="t_end"):
        simulate(model, torques=(0, 0), dt=0.01)
    with pytest.raises(ValueError, match=r"dt .*t_end|t_end.*dt"):
        simulate(model, torques=(0, 0), dt=1e-6, t_end=1.0)
    with pytest.raises(ValueError, match="samples"):
        simulate(model, torques=(0, 0), dt=0.01, t_end=1.0, max_samples=50)
    with pytest.raises(ValueError, match="dt"):
        simulate(model, torques=(0, 0), dt=0.0, t_end=1.0)
    with pytest.raises(ValueError, match="finite"):
        simulate(model, torques=(float("nan"), 0), dt=0.01, t_end=1.0)
    with pytest.raises(ValueError, match="not finite"):
        simulate(model, torques=(lambda t: np.full(np.shape(t), np.inf), 0), dt=0.01, t_end=1.0)
    with pytest.raises(ValueError, match="bound"):
        simulate(model, torques=(0, 0), dt=0.01, t_end=1.0, initial=InitialState(alpha_dot1=1e5))
    from app.core.motion import MotionSyntaxError

    with pytest.raises(MotionSyntaxError):
        simulate(model, torques=("0.3 +", 0), dt=0.01, t_end=1.0)
    with pytest.raises(ValueError):
        InitialState(beta=float("inf"))
    with pytest.raises(ValueError):
        InitialState(speed=1.0)


def test_result_as_dict_is_json_ready():
    res = simulate(TrackedModel(P8), torques=(0.2, 0.2), t_end=0.1, dt=0.05)
    assert isinstance(res, SimulationResult)
    d = res.as_dict()
    assert set(d) == {
        "t", "x_C", "y_C", "z_C", "beta", "alpha1", "alpha2",
        "alpha_dot1", "alpha_dot2", "V_C", "M_n1", "M_n2", "s_C", "v_s", "a_s",
        "warnings",
    }  # fmt: skip
    assert d["t"] == [0.0, 0.05, 0.1] and d["warnings"] == []
    json.dumps(d)
