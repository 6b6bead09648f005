"""The SQR's path follower (app/core/control/sqr.py) against hand derivations.

The pair model used below (default SQR, ``docs/control_sqr.md``): one motor pair swings half
of the legs (m = M/2 at the arm r), the other half is carried along, so with
``A = I_s + (M_s + M) R1² − m r R1``, ``b = m r R1``, ``C`` half the legs' inertia about the
rolling axis, ``I_P = A − 2b + C`` and ``K = m g r``, the pair's speed response to a step in
its motor speed is ``φ̇(t) = ω0 + Δu (1 − κ cos ω_n t)`` with ``κ = 1 + (b − C)/I_P`` and
``ω_n = √(K/I_P)`` (linearised, friction neglected).

Corner of the square (the first: +x → +y; the pair 1/3 reverses from +1 to −1 rad/s while
pair 2/4 goes on).  The distance of the centre from the side ``x = L`` is
``(R1/√2) ∫ (φ̇₁ + ω0) dt``, largest when pair 1 has reached −ω0:

* open loop (the paper's step, Δu = −2ω0): ``∫ 2ω0 κ cos ω_n t dt`` up to ω_n t = π/2, so
  ``E_ol = √2 R1 ω0 κ/ω_n`` = 60 mm; the swing of 0.7 rad softens it (sin θ < θ) by ~12 %
  (the run: 53 mm);
* closed loop reacting to the present set-point (``preview = 0``): it brakes at the motor
  limit after the corner, Δu = −(u_max + ω0) = −5 rad/s until φ̇ = −ω0, i.e. after
  ``T_r = ψ/ω_n`` with ``cos ψ = (Δ − 2ω0)/(Δκ)`` (0.33 s), and
  ``E_cl = (R1/√2)(Δ κ sin ψ − (Δ − 2ω0) ψ)/ω_n`` = 39.4 mm: the closed forms' ratio is
  1.53, 1.35 with the open loop's softening; the test asks for 1.2;
* closed loop with preview (the default, 1 s): the schedule is known, so the same reversal
  can be centred on the corner: the speed along e₁ ramps from +ω0 to −ω0 over ``T_r``, the
  robot cuts inside by the ramp's deficit ``R1 ω0 T_r/4`` along e₁, a distance
  ``E_pv = R1 ω0 T_r/(4√2)`` = 6.9 mm from both sides: a factor 53/6.9 = 7.7 below the open
  loop; the test asks for 5 (and E_pv within 25 %).

After the corner the open loop's swing decays only with the rolling resistance
(ζ = γ_v/(2√(I_P K)) = 0.07, time constant 1/(ζ ω_n) = 5 s of the 19 s side) while the
closed loop damps it within a second: the RMS path error over the run drops by more than 2
(≈ E·√(τ/4T_side): 13 mm against ~5 mm reacting, less with preview).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from app.core.control.pid import PIDConfig
from app.core.control.sqr import PairModel, run_controlled
from app.core.control.sqr_paths import reference
from app.core.control.sqr_setup import SqrController
from app.core.motion import compile_expression
from app.core.rolling.design import get_preset
from app.core.rolling.mass import mass_properties
from app.core.rolling.sampled import simulate_cross_sampled
from app.core.rolling.spatial import cross_rig, simulate_cross, sphere_params
from app.core.rolling.trajectories import PAPER_SQUARE_MOTORS, square_path

DEFAULT = get_preset("sqr-default")
R1 = DEFAULT.shell.R1
SIDE = 19 * math.sqrt(2) * R1  # the paper's square: 19 s at √2 R1
TABLE = [(1, 1, -1, -1), (-1, 1, 1, -1), (-1, -1, 1, 1), (1, -1, -1, 1), (0, 0, 0, 0)]


def _paper_speeds(t: float):
    return TABLE[min(int((t + 1e-9) // 19.0), 4)]


@pytest.fixture(scope="module")
def square():
    return run_controlled(DEFAULT, SqrController(), t_end=80.0, dt=0.05)


@pytest.fixture(scope="module")
def reactive():
    return run_controlled(DEFAULT, SqrController(preview=0.0), t_end=80.0, dt=0.05, compare=False)


def _pair_closed_forms(u_max: float = 4.0, w0: float = 1.0):
    mp = mass_properties(DEFAULT)
    m, r = mp.M_mc / 2, mp.r_axis
    b = m * r * R1
    A = mp.I_ball + (mp.M_ball + mp.M_mc) * R1**2 - b
    C = mp.I_legs_axis / 2
    ip = A - 2 * b + C
    wn = math.sqrt(m * 9.81 * r / ip)
    kappa = 1 + (b - C) / ip
    e_ol = math.sqrt(2) * R1 * w0 * kappa / wn
    d = u_max + w0
    psi = math.acos((d - 2 * w0) / (d * kappa))
    e_cl = R1 / math.sqrt(2) * (d * kappa * math.sin(psi) - (d - 2 * w0) * psi) / wn
    e_pv = R1 * w0 * (psi / wn) / (4 * math.sqrt(2))
    return e_ol, e_cl, e_pv, wn


def test_sampled_runner_is_the_plant_under_held_speeds():
    sp, rig = sphere_params(DEFAULT), cross_rig(DEFAULT)
    laws = [compile_expression(m) for m in PAPER_SQUARE_MOTORS]
    ref = simulate_cross(sp, rig, laws, t_end=40.0, dt=0.05, gamma_v=0.01, rtol=1e-10, atol=1e-12)
    seen = []

    def control(t, alpha):
        seen.append((t, alpha))
        return _paper_speeds(t)

    run = simulate_cross_sampled(sp, rig, control, period=0.02, t_end=40.0, dt=0.05, gamma_v=0.01)
    assert np.max(np.hypot(run.x - ref.x, run.y - ref.y)) < 1e-6
    # the encoders read the integral of the held speeds: at 19 s motor 1 has turned 19 rad
    t19, a19 = next((t, a) for t, a in seen if abs(t - 19.0) < 1e-9)
    np.testing.assert_allclose(a19, [19.0, 19.0, -19.0, -19.0], atol=1e-9)


def test_reference_square_has_the_papers_corners():
    ref = reference(SqrController(), R1, 80.0)
    assert ref.corners == (19.0, 38.0, 57.0, 76.0)
    x, y = ref.at(np.array([19.0, 38.0, 57.0, 76.0, 80.0]))
    np.testing.assert_allclose(x, [SIDE, SIDE, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(y, [0, SIDE, SIDE, 0, 0], atol=1e-9)
    assert ref.end == pytest.approx(76.0)
    assert ref.side == pytest.approx(SIDE, rel=1e-9)
    # distance to the path, not to the moving point: the square's centre is L/2 from it
    assert ref.distance(np.array([SIDE / 2]), np.array([SIDE / 2]))[0] == pytest.approx(SIDE / 2)


def test_open_loop_feed_forward_is_the_papers_motor_functions(square):
    paper = square_path(DEFAULT, dt=0.05)
    ol = square.open_trajectory
    assert np.max(np.hypot(ol.x - paper.x, ol.y - paper.y)) < 1e-6


def test_closed_loop_corner_error_is_smaller_by_the_derived_factor(square, reactive):
    e_ol, e_cl, e_pv, _ = _pair_closed_forms()
    assert e_ol == pytest.approx(0.060, abs=1.5e-3)
    assert e_cl == pytest.approx(0.0394, abs=1e-3)
    assert e_pv == pytest.approx(0.0069, abs=3e-4)
    opened = square.open_loop
    assert 0.85 * e_ol < opened.corner_overshoot < e_ol
    # reacting to the present set-point: the saturated braking after the corner
    assert reactive.metrics.corner_overshoot < 1.1 * e_cl
    assert reactive.metrics.corner_overshoot < opened.corner_overshoot / 1.2
    # with preview (the default): the reversal centred on the corner
    closed = square.metrics
    assert closed.corner_overshoot < 1.25 * e_pv
    assert closed.corner_overshoot < opened.corner_overshoot / 5
    for c, o in zip(closed.corner_errors[:3], opened.corner_errors[:3], strict=True):
        assert c < o / 5
    for m in (closed, reactive.metrics):
        assert m.path_error_rms < opened.path_error_rms / 2
        # the motors stop after 76 s in the open loop; the closed loop holds the end point
        assert m.end_error < 0.1 * opened.end_error


def test_estimates_follow_the_plant_and_commands_stay_within_the_motor_limit(square):
    s, tr = square.series, square.trajectory
    x = np.interp(s.t, tr.t, tr.x)
    y = np.interp(s.t, tr.t, tr.y)
    # the encoders resolve R1·2π/1440 = 0.5 mm; the pair model neglects the pairs' coupling
    assert np.max(np.hypot(np.array(s.x) - x, np.array(s.y) - y)) < 5e-3
    cmd = np.array(s.commands)
    assert np.max(np.abs(cmd)) <= 4.0 + 1e-12
    assert any(s.saturated)  # the corners brake at the limit
    np.testing.assert_allclose(cmd[:, 2], -cmd[:, 0])
    np.testing.assert_allclose(cmd[:, 3], -cmd[:, 1])


def test_swing_frequency_of_the_pair_model():
    *_, wn = _pair_closed_forms()
    assert PairModel.from_design(DEFAULT, gamma_v=0.01, T_c=0.0).omega_n == pytest.approx(wn)
    # open loop: the legs swing to θ ≈ κ·2ω0/ω_n after a reversal (0.71 rad; run: 0.69)
    run = square_path(DEFAULT, t_end=25.0, dt=0.02)
    assert np.max(np.abs(run.motor_angles)) == pytest.approx(2 * 1.032 / wn, rel=0.05)


def test_circle_follows_its_radius_better_than_open_loop():
    ctrl = SqrController(path="circle", radius=1.0)
    run = run_controlled(DEFAULT, ctrl, t_end=30.0, dt=0.05)
    lap = 2 * math.pi * 1.0 / (2.0 * R1)  # one lap at R1·2 rad/s
    assert run.metrics.time_to_complete == pytest.approx(lap, abs=0.5)
    assert run.metrics.path_error_max < 0.01
    assert run.metrics.path_error_max < run.open_loop.path_error_max / 3
    assert run.open_loop_lambda is not None


def test_user_gains_and_a_low_motor_limit_saturate():
    ctrl = SqrController(
        motor_limit=1.2,
        position=PIDConfig(kp=50.0, ki=0.0),
        swing_gain=0.0,
        rate_gain=0.0,
    )
    run = run_controlled(DEFAULT, ctrl, t_end=22.0, dt=0.05, compare=False)
    assert run.gains.position.kp == 50.0 and run.gains.position.period == 0.02
    assert run.gains.position.u_max == 1.2 and not run.gains.derived
    cmd = np.array(run.series.commands)
    assert np.max(np.abs(cmd)) == pytest.approx(1.2)
    assert any(run.series.saturated)


def test_controller_is_stored_and_exported_with_the_design():
    from app.core.designs import new_design
    from app.core.documents import export_file, read_design_file

    design = new_design("sqr", "sqr-default", name="stored controller")
    data = design.rolling.model_dump()
    data["setup"]["run"]["controller"] = {"path": "circle", "radius": 0.7, "preview": 0.5}
    design = design.model_copy(update={"rolling": type(design.rolling).model_validate(data)})
    back = read_design_file(json.loads(json.dumps(export_file(design))))
    ctrl = back.rolling.setup.run.controller
    assert ctrl == SqrController(path="circle", radius=0.7, preview=0.5)
    # a design without one (every design stored before) reads as open loop
    assert new_design("sqr", "sqr-default").rolling.setup.run.controller is None
