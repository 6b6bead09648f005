"""Traction in vertical and inclined pipes against closed forms (Coulomb friction, statics)."""

import math

import pytest

from app.core.tracked.autofit import autofit
from app.core.tracked.environment import Environment
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipes import Pipe
from app.core.tracked.servos import SERVOS
from app.core.tracked.traction import FRICTION, friction_coefficient, traction

M = Mechanism()
G = 9.81
W = M.total_mass * G  # 50.4234 N: the design's weight (params omitted)
VERTICAL = Pipe(diameter=0.25, orientation="vertical")
STRONG = "dynamixel_xh540_w270"  # enough torque that friction alone decides


def rho_prime(mech, delta):
    rp, la = mech.ring_pivot_radius, mech.arm_length
    h = rp * math.sin(delta)
    return -rp * math.sin(delta) - rp * h * math.cos(delta) / math.sqrt(la**2 - h**2)


def test_vertical_hold_needs_mu_times_total_press_to_carry_the_weight():
    for mu, sf in ((0.6, 1.5), (0.35, 2.0), (1.0, 1.0)):
        r = traction(M, VERTICAL, mu=mu, safety_factor=sf, servo=STRONG, rated_fraction=1.0)
        assert r.mode == "pressing"
        # μ · N_total ≥ W · SF with N_total = 2P (gravity along the axis: no cross weight)
        assert r.press_force_hold == pytest.approx(sf * W / (2 * mu), rel=1e-12)
        assert mu * 2 * r.press_force_hold == pytest.approx(sf * W, rel=1e-12)
        assert r.press_force_climb == pytest.approx(
            r.press_force_hold, rel=1e-12
        )  # no rolling loss
        assert r.normal_forces["left"] == pytest.approx(r.press_force_climb)
        assert r.can_hold and r.can_climb and r.limited_by is None


def test_the_drive_torque_that_produces_the_press_force():
    """Parallel pose: τ_front = −τ_rear = P ρ'(Δ)/2, arm drives 0 (virtual work, by hand);
    the servo limit is reached at P_max = rated / |ρ'/2|."""
    r = traction(M, VERTICAL, mu=0.6)
    q = r.joints.as_array()
    half = rho_prime(M, 0.5 * (q[0] - q[1])) / 2
    P = r.required_press_force
    assert r.drive_torques["left_front_ring"] == pytest.approx(P * half, rel=1e-9)
    assert r.drive_torques["right_rear_ring"] == pytest.approx(-P * half, rel=1e-9)
    assert abs(r.drive_torques["left_arm"]) < 1e-9
    assert r.required_drive_torque == pytest.approx(abs(P * half), rel=1e-9)
    rated = SERVOS["hitec_hs7950th"].rated_torque
    assert r.max_press_force == pytest.approx(rated / abs(half), rel=1e-9)
    # 63 N needs 2.44 N·m: more than 50 % of the HS-7950TH's stall, less than its stall
    assert r.required_drive_torque > rated and not r.can_hold and r.limited_by == "servo"
    assert traction(M, VERTICAL, mu=0.6, rated_fraction=1.0).can_hold


def test_rolling_resistance_and_the_sprocket_torque_to_climb():
    f, mu, sf = 0.05, 0.6, 1.5
    env = Environment(rolling_coefficient=f)
    r = traction(M, VERTICAL, mu=mu, safety_factor=sf, environment=env, servo=STRONG)
    # μ 2P = SF (W + f·2P)  ⇒  P = SF W / (2 (μ − SF f))
    P = sf * W / (2 * (mu - sf * f))
    assert r.press_force_climb == pytest.approx(P, rel=1e-12)
    assert r.press_force_hold == pytest.approx(sf * W / (2 * mu), rel=1e-12)
    # consistent eq. 4.19 at a steady climb (γ = 90°): M_n = r(1−s)(W/2 + f N)
    p = TrackedParams()
    assert r.sprocket_torque == pytest.approx(p.r * (1 - p.s1) * (W / 2 + f * P), rel=1e-12)
    assert r.can_climb
    # friction can never win when μ ≤ SF·f: the rolling loss grows as fast as the grip
    sticky = Environment(rolling_coefficient=0.2)  # 0.25 ≤ 1.5·0.2
    weak = traction(
        M, VERTICAL, mu=0.25, safety_factor=sf, environment=sticky, servo=STRONG, rated_fraction=1.0
    )
    assert weak.can_hold and not weak.can_climb and weak.limited_by == "friction"
    assert weak.press_force_climb is None


def test_track_motor_limit():
    r = traction(M, VERTICAL, mu=0.6, servo=STRONG)
    limited = traction(
        M, VERTICAL, mu=0.6, servo=STRONG, sprocket_torque_limit=0.5 * r.sprocket_torque
    )
    assert limited.can_hold and not limited.can_climb and limited.limited_by == "track_motor"
    # vertical, no losses: each sprocket carries half the weight
    assert r.sprocket_torque == pytest.approx(TrackedParams().r * (1 - 0.011) * W / 2, rel=1e-12)
    assert any("track motor not checked" in n for n in r.notes)


def test_tether_pull_adds_to_the_hold_load():
    params = TrackedParams(G=W, F_w=0.0, P_u=10.0)
    r = traction(M, VERTICAL, mu=0.6, safety_factor=1.0, params=params, servo=STRONG)
    assert r.axial_load_hold == pytest.approx(W + 10.0)
    assert r.press_force_hold == pytest.approx((W + 10.0) / 1.2, rel=1e-12)


@pytest.mark.parametrize("gamma_deg", [10.0, 30.0])
def test_inclined_resting_the_wedge_presses_by_the_weight_alone(gamma_deg):
    """Tracks at ±θ from the bottom: N_total = W cos γ / cos θ (each N = W cos γ/(2 cos θ))."""
    pipe = Pipe(diameter=0.25, orientation="inclined", inclination=math.radians(gamma_deg))
    theta = autofit(M, pipe).stance
    r = traction(M, pipe, mu=0.6, servo=STRONG)
    assert r.mode == "resting" and r.required_press_force == 0.0
    g = math.radians(gamma_deg)
    for side in ("left", "right"):
        assert r.normal_forces[side] == pytest.approx(
            W * math.cos(g) / (2 * math.cos(theta)), rel=1e-6
        )
    assert r.axial_load_hold == pytest.approx(W * math.sin(g), rel=1e-12)


def test_inclined_resting_limit_angle():
    """Hold iff μ W cos γ / cos θ ≥ SF W sin γ, i.e. tan γ ≤ μ / (SF cos θ)."""
    mu, sf = 0.6, 1.5
    theta = autofit(M, Pipe(diameter=0.25)).stance
    g_star = math.atan(mu / (sf * math.cos(theta)))
    for d, expect in ((-0.01, True), (0.01, False)):
        pipe = Pipe(diameter=0.25, orientation="inclined", inclination=g_star + d)
        assert autofit(M, pipe).stance == pytest.approx(theta)
        r = traction(M, pipe, mu=mu, safety_factor=sf, servo=STRONG)
        assert r.can_hold is expect
        if not expect:
            assert r.limited_by == "friction" and r.hold_limited_by == "friction"


def test_inclined_pressing_carries_the_cross_weight_by_friction():
    """Tracks pressing the side walls of an inclined pipe: the weight's cross component is
    across the press axis, so friction carries √((W sin γ)² + (W cos γ)²) = W."""
    g = 0.5
    pipe = Pipe(diameter=0.25, orientation="inclined", inclination=g)
    r = traction(M, pipe, mu=0.6, safety_factor=1.5, mode="pressing", servo=STRONG)
    assert r.mode == "pressing"
    assert r.press_force_hold == pytest.approx(1.5 * W / (2 * 0.6), rel=1e-9)
    # the transverse friction loads the arm drives (it acts off the pivot axis)
    assert abs(r.drive_torques["left_arm"]) > 0.01


def test_no_contact_is_a_fit_limit_and_surfaces():
    r = traction(M, VERTICAL, joints=Joints(), mu=0.6)  # the resting pose does not press
    assert not r.can_hold and r.limited_by == "fit" and r.notes
    assert friction_coefficient("concrete_oily")[0] == FRICTION["concrete_oily"][0]
    assert friction_coefficient(None, 0.42) == (0.42, "given")
    oily = traction(M, Pipe(diameter=0.25, orientation="vertical", surface="steel_oily"))
    assert oily.mu == FRICTION["steel_oily"][0] and "steel_oily" in oily.mu_source
    assert traction(M, VERTICAL, surface="pvc_wet").mu == FRICTION["pvc_wet"][0]
    assert set(FRICTION) == {
        f"{m}{v}" for m in ("steel", "pvc", "concrete") for v in ("", "_wet", "_oily")
    }
    for v, _ in FRICTION.values():
        assert 0 < v < 1.5
    with pytest.raises(ValueError, match="mu: give either"):
        traction(M, VERTICAL, surface="pvc", mu=0.5)
    with pytest.raises(ValueError, match="safety_factor"):
        traction(M, VERTICAL, mu=0.5, safety_factor=0.5)
    with pytest.raises(ValueError, match="surface"):
        friction_coefficient("glass")
