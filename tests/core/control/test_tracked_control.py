"""Speed control and heading hold of the tracked robot against hand derivations and closed
forms: the linearised plant, the placed poles' step responses, the adaptive solver, and the
disturbances of the comparison (unequal slip, a pull-force step)."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from app.core.control.tracked import TrackedController, TrackedDisturbance, plant_gains
from app.core.control.tracked_run import simulate_controlled
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipes import Pipe
from app.core.tracked.simulate import simulate
from app.core.tracked.wall_contacts import wall_check

P = TrackedParams()  # the section-8 data: no rolling or turning resistance
MODEL = TrackedModel(P)
RHO = P.r * (1 - P.s1)


def test_plant_gains_match_the_hand_derivation():
    # Equal slips: (1, 1) and (-1, 1) are eigenvectors of M (eq. 4.20 at β = 0), so
    # V' = 2 M_c / (ρ (m_t + 2 I_X/ρ²)) and β'' = H M_d / (ρ (J + I_X H²/(2ρ²))),
    # J = I_R + 2 I_Z + m H²/2 (consistent variant).
    m_t = P.m_R + 2 * P.m
    J = P.I_R + 2 * P.I_Z + P.m * P.H**2 / 2
    g = plant_gains(MODEL)
    assert g.b_V == pytest.approx(2 / (RHO * (m_t + 2 * P.I_X / RHO**2)), rel=1e-12)
    assert g.b_beta == pytest.approx(P.H / (RHO * (J + P.I_X * P.H**2 / (2 * RHO**2))), rel=1e-12)


def test_heading_step_has_the_placed_triple_pole():
    # PID with derivative on the measurement on β'' = b M_d, poles at -ω (triple):
    # β/β_r = (3ω² s + ω³)/(s + ω)³, step response 1 - e^{-ωt}(1 + ωt - (ωt)²).
    w, step = 10.0, 0.05
    ctl = TrackedController(heading_hold=True, lateral_hold=False, heading=step)
    run = simulate_controlled(MODEL, ctl, t_end=1.5, dt=0.01)
    t = run.result.t
    expected = step * (1 - np.exp(-w * t) * (1 + w * t - (w * t) ** 2))
    # the sampled loop (T = 1 ms) lags the continuous one by about T/2
    assert np.max(np.abs(run.result.beta - expected)) < 0.01 * step
    assert run.trace.beta_ref.tolist() == pytest.approx([step] * t.size)
    assert run.trace.saturation == ()


def test_speed_step_has_the_placed_double_pole():
    # PI on V' = b M_c (the feed-forward cancels the pull force): poles at -ω (double),
    # V/V_r = (2ω s + ω²)/(s + ω)², step response 1 - e^{-ωt} + ωt e^{-ωt}.
    w, v = 5.0, 0.1
    run = simulate_controlled(
        MODEL, TrackedController(speed_control=True, speed=v), t_end=2.0, dt=0.01
    )
    t = run.result.t
    expected = v * (1 - np.exp(-w * t) + w * t * np.exp(-w * t))
    assert np.max(np.abs(run.trace.speed - expected)) < 0.005 * v
    np.testing.assert_allclose(run.trace.speed, run.result.V_C, atol=1e-15)
    assert run.result.beta.tolist() == [0.0] * t.size  # equal torques, equal slips


def _adaptive_replay(model, run, ticks):
    """The same held torques through the adaptive solver (LSODA, restarted at each sample)."""
    r = run.result
    M = np.stack([r.M_n1, r.M_n2])

    def torque(i):
        return lambda t: M[i][np.clip(np.searchsorted(ticks, t, side="right") - 1, 0, None)]

    return simulate(
        model,
        torques=(torque(0), torque(1)),
        t_end=float(r.t[-1]),
        dt=float(r.t[1]),
        breakpoints=list(ticks[1:-1]),
    )


@pytest.mark.parametrize(
    "params, tol",
    [
        (P, 1e-9),
        # rolling and turning resistance: the regularised signs are stiff near zero speed
        (P.model_copy(update={"W_t1": 1.0, "W_t2": 1.0, "M_p": 0.3}), 2e-4),
    ],
)
def test_fixed_step_run_matches_the_adaptive_solver(params, tol):
    model = TrackedModel(params)
    ctl = TrackedController(heading_hold=True, speed_control=True, period=0.02)
    dist = TrackedDisturbance(s2=params.s2 + 0.01)
    run = simulate_controlled(model, ctl, t_end=1.0, dt=0.02, disturbance=dist)
    plant = TrackedModel(params.model_copy(update={"s2": params.s2 + 0.01}))
    ref = _adaptive_replay(plant, run, run.result.t)
    for name in ("x_C", "beta", "alpha_dot1", "alpha_dot2", "s_C"):
        ours, theirs = getattr(run.result, name), getattr(ref, name)
        assert np.max(np.abs(ours - theirs)) <= tol * max(1.0, np.max(np.abs(theirs))), name


PIPE = Pipe(shape="circular", diameter=0.25, orientation="horizontal")


def test_unequal_slip_open_loop_hits_the_wall_closed_loop_stays_on_the_axis():
    # 1 % more slip on track 2: the same torques turn the robot (eq. 3.2: β' ∝ ρ2α'2 - ρ1α'1)
    ctl = TrackedController(heading_hold=True, speed_control=True, speed=0.1, period=0.01)
    dist = TrackedDisturbance(s2=P.s2 + 0.01)
    closed = simulate_controlled(MODEL, ctl, t_end=30.0, dt=0.01, disturbance=dist)
    opened = simulate_controlled(MODEL, ctl, t_end=30.0, dt=0.01, disturbance=dist, feedback=False)
    mech, joints = Mechanism(), Joints()
    hit = wall_check(mech, joints, PIPE, opened.result.t, opened.result.x_C, opened.result.beta)
    assert hit.contacts and hit.contacts[0].time < 5.0
    r = closed.result
    clear = wall_check(mech, joints, PIPE, r.t, r.x_C, r.beta)
    assert clear.contacts == []
    assert np.max(np.abs(r.x_C)) < 1e-3  # m, over the whole 30 s
    assert r.s_C[-1] == pytest.approx(0.1 * 30, rel=0.02)  # it did drive the pipe
    torques = np.abs(np.stack([r.M_n1, r.M_n2]))
    assert np.max(torques) <= ctl.torque_limit
    assert closed.trace.saturation == ()


def test_pull_step_closed_loop_keeps_the_speed_open_loop_rolls_back():
    # +6 N of pull at 3 s: the open-loop torques (0.138 N·m, holding 10 N) now hold less
    # than the pull, V' = (2M/ρ - 16)/m_eff < 0; the speed loop's integral takes the step.
    ctl = TrackedController(speed_control=True, speed=0.1, period=0.01)
    dist = TrackedDisturbance(pull_step=6.0, pull_step_time=3.0)
    closed = simulate_controlled(MODEL, ctl, t_end=8.0, dt=0.01, disturbance=dist)
    opened = simulate_controlled(MODEL, ctl, t_end=8.0, dt=0.01, disturbance=dist, feedback=False)
    t = closed.result.t
    late = t > 6.0
    assert np.max(np.abs(closed.trace.speed[late] - 0.1)) < 2e-3
    # steady torque after the step: ½ (P_u + 6) ρ per track
    assert closed.result.M_n1[-1] == pytest.approx(0.5 * 16.0 * RHO, rel=1e-3)
    g = plant_gains(MODEL)
    m_eff = 2 / (RHO * g.b_V)
    a = (2 * opened.result.M_n1[-1] / RHO - 16.0) / m_eff
    v_open = np.interp(8.0, t, opened.trace.speed)
    assert v_open == pytest.approx(np.interp(3.0, t, opened.trace.speed) + a * 5.0, rel=1e-3)
    assert v_open < 0


def test_saturation_bounds_the_torques_and_is_reported():
    # 0.16 N·m is just above the 0.138 N·m holding torque: a 0.3 m/s step saturates
    ctl = TrackedController(speed_control=True, speed=0.3, torque_limit=0.16, period=0.01)
    run = simulate_controlled(MODEL, ctl, t_end=6.0, dt=0.01)
    r, tr = run.result, run.trace
    assert np.max(np.abs(np.stack([r.M_n1, r.M_n2]))) <= 0.16 + 1e-15
    assert tr.saturation and tr.saturation[0].start == 0.0
    assert {e.motor for e in tr.saturation} == {"M_n1", "M_n2"}
    assert tr.saturation[0].peak > 0.16 and "saturates" in tr.saturation[0].text
    assert tr.saturated[0] and not tr.saturated[-1]
    # at the limit the robot accelerates at (2·0.16/ρ - P_u)/m_eff until the loop lets go
    m_eff = 2 / (RHO * plant_gains(MODEL).b_V)
    accel = (2 * 0.16 / RHO - P.P_u) / m_eff
    end = tr.saturation[0].end
    assert np.interp(end, r.t, r.V_C) == pytest.approx(accel * end, rel=0.02)
    # clamping: the integral did not wind up, so the overshoot stays small
    assert np.max(tr.speed) < 0.3 * 1.1
    assert abs(tr.speed[-1] - 0.3) < 3e-3


def test_shortest_form_and_bad_input():
    ctl = TrackedController.model_validate({"heading_hold": True})
    assert ctl.heading_hold and not ctl.speed_control and ctl.active
    with pytest.raises(ValidationError) as err:
        TrackedController.model_validate({"speed": "STEP(time, 0, 0, 1"})
    assert err.value.errors()[0]["loc"] == ("speed",)
    with pytest.raises(ValidationError):
        TrackedController.model_validate({"heading_hold": True, "gain": 3})
    with pytest.raises(ValidationError):
        TrackedController.model_validate({"torque_limit": 0})


def test_noisy_and_quantised_sensors_are_seeded_and_the_loops_cope():
    def run(seed):
        ctl = TrackedController(
            heading_hold=True,
            speed_control=True,
            period=0.01,
            heading_sensor={"noise_std": 1e-3, "seed": seed},
            speed_sensor={"quantum": 1e-3},
        )
        return simulate_controlled(
            MODEL, ctl, t_end=10.0, dt=0.01, disturbance=TrackedDisturbance(s2=P.s2 + 0.01)
        )

    a, b, c = run(3), run(3), run(4)
    assert a.trace.gains.heading.sensor.noise_std == 1e-3  # derived gains, given sensor
    np.testing.assert_array_equal(a.result.beta, b.result.beta)  # reproducible from the seed
    assert not np.array_equal(a.result.beta, c.result.beta)
    r = a.result
    assert np.max(np.abs(r.x_C)) < 1e-3
    # the speed is read to 1 mm/s: the integral holds the reading, the speed stays within it
    late = r.t > 6.0
    assert abs(np.mean(r.V_C[late]) - 0.1) < 1e-3
    assert np.max(np.abs(r.beta[late])) < 0.01  # 1 mrad of noise moves β by much less


def test_a_given_loop_without_gains_is_refused():
    with pytest.raises(ValidationError) as err:
        TrackedController.model_validate({"heading_hold": True, "heading_pid": {"period": 0.01}})
    assert err.value.errors()[0]["loc"] == ("heading_pid",)
    assert "all gains are 0" in str(err.value)


def test_speed_control_climbs_a_vertical_pipe_if_the_motors_can_hold_it():
    # γ = 90°, dry: at a steady climb each sprocket gives ½ (G sin γ + P_u) r (1 − s)
    # = 0.848 N·m (eq. 4.19 at α̈ = 0): beyond the default 0.5 N·m limit, within 1 N·m
    params = P.model_copy(update={"gamma": np.pi / 2, "F_w": 0.0})
    hold = 0.5 * (P.G + P.P_u) * RHO
    ctl = TrackedController(speed_control=True, heading_hold=True, speed=0.05, period=0.01)
    strong = simulate_controlled(
        TrackedModel(params), ctl.model_copy(update={"torque_limit": 1.0}), t_end=4.0, dt=0.01
    )
    r = strong.result
    assert abs(r.V_C[-1] - 0.05) < 1e-4 and r.z_C[-1] > 0.1
    assert r.M_n1[-1] == pytest.approx(hold, rel=1e-4)
    # at 0.5 N·m the motors saturate from the start and the robot rolls back down
    weak = simulate_controlled(TrackedModel(params), ctl, t_end=2.0, dt=0.01)
    assert weak.trace.saturation[0].start == 0.0 and weak.trace.saturation[0].end == 2.0
    assert weak.result.z_C[-1] < 0 and np.all(weak.result.M_n1 == 0.5)
    g = plant_gains(TrackedModel(params))
    # V' = b_V (M − hold) with the torque at its limit: the fall is the closed form's
    assert weak.result.s_C[-1] == pytest.approx(0.5 * g.b_V * (0.5 - hold) * 2.0**2, rel=1e-6)


def test_set_points_are_motion_functions_of_time():
    # a smooth STEP from 0 to 0.1 m/s over 2 s; the heading set-point ramps at 0.01 rad/s
    ctl = TrackedController(
        speed_control=True,
        heading_hold=True,
        lateral_hold=False,
        speed="STEP(time, 0, 0, 2, 0.1)",
        heading="0.01*time",
        period=0.01,
    )
    run = simulate_controlled(MODEL, ctl, t_end=4.0, dt=0.01)
    t, tr = run.result.t, run.trace
    x = np.clip(t / 2.0, 0, 1)
    np.testing.assert_allclose(tr.speed_ref, 0.1 * x**2 * (3 - 2 * x), atol=1e-12)  # Adams STEP
    np.testing.assert_allclose(tr.beta_ref, 0.01 * t, atol=1e-12)
    late = t > 3.0
    assert np.max(np.abs(tr.speed[late] - 0.1)) < 1e-3
    # a ramp through a loop with two integrators (plant and PID) is followed without lag
    assert np.max(np.abs(tr.beta[late] - tr.beta_ref[late])) < 1e-4
