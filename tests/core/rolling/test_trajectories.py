"""Trajectories (app/core/rolling/trajectories.py) against values worked by hand.

Test robot for the closed forms: shell R1 = 0.1 m, R2 = 0.097 m, M_s = 0.5 kg; four point
legs of 0.1 kg at x = 0, z = −0.06 m (y = ±0.02, ±0.04 m): M = 0.4 kg, r = 0.06 m,
C = M r² = 0.00144 kg·m², I_s = 0.4 M_s (R1⁵ − R2⁵)/(R1³ − R2³) (eq. 28).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.rolling.design import LegMass, RollingDesign, Shell, get_preset
from app.core.rolling.spatial import SimulationTimeout
from app.core.rolling.trajectories import (
    PAPER_SQUARE_MOTORS,
    PAPER_TILTS_DEG,
    SQUARE_SWITCH_TIMES,
    InputError,
    circle_path,
    constant_speed,
    motor_run,
    square_path,
)

G = 9.81
R1, R2, MS = 0.1, 0.097, 0.5
M, r = 0.4, 0.06
POINT = RollingDesign(
    shell=Shell(R1=R1, R2=R2, M_ball=MS),
    leg_masses=[LegMass(mass=0.1, position=(0.0, y, -r)) for y in (0.02, -0.02, 0.04, -0.04)],
)
I_S = 0.4 * MS * (R1**5 - R2**5) / (R1**3 - R2**3)
A = I_S + (MS + M) * R1**2
B = M * r * R1
C = M * r**2
I_P = A - 2 * B + C  # inertia about the contact point, legs hanging
W_N = math.sqrt(M * G * r / I_P)
DEFAULT = get_preset("sqr-default")


# ------------------------------------------------------------ constant speed
@pytest.mark.parametrize("level,omega", [("low", 1.0), ("medium", 2.0), ("fast", 4.0)])
def test_constant_speed_rolls_at_omega_R1(level, omega):
    tr = constant_speed(POINT, level, t_end=20.0, dt=0.01, gamma_v=0.02)
    assert tr.summary["omega"] == omega
    assert tr.speed[-1] == pytest.approx(omega * R1, rel=1e-4)
    assert tr.omega_shell[-1] == pytest.approx(omega, rel=1e-4)
    assert np.all(tr.y == 0) and tr.heading[-1] == 0.0
    assert np.min(tr.x) < 0  # the shell first rolls back as the motors swing the legs forward
    # steady state: the motors hold the legs against friction, τ_total = γ_v ω = 4 τ_k
    np.testing.assert_allclose(tr.motor_torques[:, -1], 0.02 * omega / 4, rtol=1e-3)


def test_constant_speed_fluctuation_after_a_ramp_linear_closed_form():
    """Small amplitude, no friction: I_P θ̈ + M g r θ = (A − B) α̈.  A ramp α̈ = a for T_r
    leaves θ̇ oscillating with the amplitude 2 θ_p ω_n |sin(ω_n T_r/2)|, θ_p = (A − B) a/(M g r);
    φ̇ = α̇ − θ̇ swings by twice that peak to peak."""
    w, a = 0.5, 0.5
    T_r = w / a
    tr = constant_speed(POINT, w, motor_accel=a, t_end=8.0, dt=0.002, gamma_v=0.0)
    theta_p = (A - B) * a / (M * G * r)
    ptp = 4 * theta_p * W_N * abs(math.sin(W_N * T_r / 2))
    assert tr.summary["omega_shell_ptp_after_ramp"] == pytest.approx(ptp, rel=2e-3)
    assert tr.summary["natural_frequency"] == pytest.approx(W_N, rel=1e-9)
    # the mean rolling rate over whole periods is the motor speed
    after = tr.t >= T_r
    period = 2 * math.pi / W_N
    span = after & (tr.t <= T_r + 5 * period)
    assert np.trapezoid(tr.omega_shell[span], tr.t[span]) / (5 * period) == pytest.approx(
        w, rel=2e-3
    )


def test_fluctuations_shrink_as_the_speed_rises_only_with_bounded_motor_acceleration():
    """Fig. 13: fluctuations decrease from low to fast.  With bounded motor acceleration the
    relative fluctuation falls ~1/ω (longer ramps); after a step it stays nearly the same."""
    ramp = [
        constant_speed(DEFAULT, lv, t_end=10.0).summary["fluctuation_after_ramp"]
        for lv in ("low", "medium", "fast")
    ]
    assert ramp[0] > 1.5 * ramp[1] > 2.25 * ramp[2]
    step = [
        constant_speed(DEFAULT, w, motor_accel=None, t_end=6.0, gamma_v=0.0).summary[
            "fluctuation_after_ramp"
        ]
        for w in (0.5, 1.0)
    ]
    assert step[0] == pytest.approx(step[1], rel=0.05)


# -------------------------------------------------------------------- square
@pytest.fixture(scope="module")
def square():
    return square_path(DEFAULT, dt=0.02, gamma_v=0.05)


def test_square_path_turns_90_degrees_at_each_switch(square):
    tr = square
    h = np.degrees(tr.heading)
    for k, ts in enumerate(SQUARE_SWITCH_TIMES):
        before = (tr.t > ts - 4) & (tr.t < ts)
        after = (tr.t > ts + 8) & (tr.t < ts + 18)
        assert np.mean(h[before]) == pytest.approx(90 * k, abs=0.3)
        if k < 3:
            assert np.mean(h[after]) == pytest.approx(90 * (k + 1), abs=0.3)


def test_square_path_speed_sides_and_corners_by_hand(square):
    tr = square
    v = math.sqrt(2) * DEFAULT.shell.R1  # |Ω_h| = √(1² + 1²) rad/s, v = R1 |Ω_h|
    mid = (tr.t > 10) & (tr.t < 19)
    assert np.mean(tr.speed[mid]) == pytest.approx(v, rel=1e-3)
    pts = np.array(
        [[np.interp(ts, tr.t, tr.x), np.interp(ts, tr.t, tr.y)] for ts in SQUARE_SWITCH_TIMES]
    )
    side = v * 19.0  # 3.2245 m: each side is a bit shorter (the legs' swing after a switch)
    sides = np.hypot(*np.diff(np.vstack([[0.0, 0.0], pts]), axis=0).T)
    np.testing.assert_allclose(sides, side, rtol=0.02)
    # after each switch the same motion, turned by 90°: the last three sides are equal
    np.testing.assert_allclose(sides[1:], sides[1], rtol=1e-4)
    # corners: the switch points are the vertices of a square (right angles, equal sides)
    d1, d2, d3 = pts[1] - pts[0], pts[2] - pts[1], pts[3] - pts[2]
    assert math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], d1 @ d2)) == pytest.approx(
        90.0, abs=0.5
    )
    assert math.degrees(math.atan2(d2[0] * d3[1] - d2[1] * d3[0], d2 @ d3)) == pytest.approx(
        90.0, abs=0.5
    )
    assert np.hypot(*pts[3]) < 0.02 * side  # back near the start after four sides
    np.testing.assert_allclose(tr.summary["corners"], pts, atol=1e-12)


def test_square_path_steady_motor_torques_by_hand(square):
    """Each axis carries half of the legs' mass: (M/2) g r sin θ = γ_v u, and each leg's
    torque m g r sin θ = γ_v u_k / 2 (= ±0.025 N·m for γ_v = 0.05)."""
    tr = square
    sel = (tr.t > 14) & (tr.t < 19)
    u = np.array([1.0, 1.0, -1.0, -1.0])
    np.testing.assert_allclose(tr.motor_torques[:, sel].mean(axis=1), 0.05 * u / 2, rtol=5e-3)


def test_square_path_reports_the_stray_parentheses(square):
    for i, text in enumerate(PAPER_SQUARE_MOTORS):
        assert text.count(")") == text.count("(") + 1
        assert any(w.startswith(f"motors[{i}]") and "trailing ')'" in w for w in square.warnings)
    assert any("'= 0' branch gives 5" in w for w in square.warnings)


def test_motor_values_are_speeds_relative_to_the_shell():
    """One pair only (u₁ = −u₃ = 2 rad/s): steady rolling about axis a₁ (45°) at 2 rad/s, so
    v = 2 R1 towards a₁ × ẑ = (sin 45°, −cos 45°), heading −45°."""
    tr = motor_run(DEFAULT, ["2", 0, "-2", 0], t_end=25.0, dt=0.05, gamma_v=0.05)
    assert tr.speed[-1] == pytest.approx(2 * DEFAULT.shell.R1, rel=1e-4)
    assert math.degrees(tr.heading[-1]) == pytest.approx(-45.0, abs=1e-3)


# -------------------------------------------------------------------- circle
def test_circles_for_the_paper_tilts():
    radii = []
    for lam_deg in PAPER_TILTS_DEG:
        tr = circle_path(DEFAULT, math.radians(lam_deg), t_end=30.0, gamma_v=0.03)
        s = tr.summary
        assert s["radius"] == pytest.approx(s["radius_kinematic"], rel=1e-4)
        # V = R1 |Ω_h| = R1 s cos β with the spin s equal to the motor speed
        assert s["mean_speed_fit"] == pytest.approx(
            DEFAULT.shell.R1 * 2.0 * math.cos(s["axle_tilt"]), rel=1e-3
        )
        assert 0 < s["axle_tilt"] < math.radians(lam_deg)
        radii.append(s["radius"])
    assert radii == sorted(radii)  # smaller tilt, wider circle
    assert radii[0] > DEFAULT.shell.R1 / math.tan(math.radians(PAPER_TILTS_DEG[0]))


# -------------------------------------------------------------------- errors
def test_input_errors_name_the_field():
    cases = [
        (lambda: motor_run(DEFAULT, ["1", "1", "IF(time: 1, 2)", "1"]), ("motors", 2)),
        (lambda: motor_run(DEFAULT, ["1", "1", "1"]), ("motors",)),
        (lambda: square_path(get_preset("cqr-default")), ("design", "family")),
        (lambda: constant_speed(DEFAULT, 1.0, t_end=601.0), ("t_end",)),
        (lambda: constant_speed(DEFAULT, 1.0, t_end=100.0, dt=1e-3, max_samples=1000), ("dt",)),
        (lambda: constant_speed(DEFAULT, "warp"), ("omega",)),
        (lambda: circle_path(DEFAULT, float("nan")), ("lam",)),
        (lambda: motor_run(DEFAULT, ["log(time-1)", 0, 0, 0], t_end=2.0), ("motors", 0)),
    ]
    for fn, loc in cases:
        with pytest.raises(InputError) as exc:
            fn()
        assert exc.value.loc == loc, exc.value.msg


def test_wall_clock_budget():
    with pytest.raises(SimulationTimeout):
        square_path(DEFAULT, timeout_s=1e-4)
    with pytest.raises(SimulationTimeout):
        constant_speed(DEFAULT, "fast", t_end=600.0, timeout_s=1e-4)
