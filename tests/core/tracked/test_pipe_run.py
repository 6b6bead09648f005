"""The run in the pipe: γ from the pipe, s_C / v_s / a_s along the axis, wall contacts per
sample against an independent mesh check, hold, roll back and slide."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from app.core.tracked.autofit import autofit
from app.core.tracked.design import SimulationSetup, TrackedDesign
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.fit import EPS, GAP_TOL, check_fit
from app.core.tracked.geometry import part_mesh
from app.core.tracked.mechanism import Joints, Mechanism, link_transforms, robot_parts
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipe_run import gamma_for, pipe_at, run_in_pipe
from app.core.tracked.pipes import Pipe, pipe_frame
from app.core.tracked.simulate import simulate
from app.core.tracked.simulation_run import run_simulation

MECH = Mechanism()
JOINTS = Joints()
ROUND = Pipe(diameter=0.25)
VERTICAL = Pipe(diameter=0.25, orientation="vertical")
P8 = TrackedParams()
SPIRAL = ("IF(time-1: 0, 0.3, 0.2)", 0.2)


def _vertical_joints() -> Joints:
    return autofit(MECH, VERTICAL).joints


# ------------------------------------------------------------------ an independent check


def _independent_clearance(pipe: Pipe, joints: Joints, lateral: float, beta: float) -> float:
    """Least clearance of the robot's meshes (fine trimesh polygons, not the core's points)
    turned by β about the pipe's z through the body centre and shifted by x_C to the right,
    seated on its tracks by bisection; a track's outer half may be GAP_TOL beyond."""
    fit = check_fit(MECH, joints, pipe)
    to_pipe = np.linalg.inv(pipe_frame(pipe)) @ fit.body_transform
    links = link_transforms(MECH, joints)
    pts, run = [], []
    for part in robot_parts(MECH, joints):
        v = np.asarray(part_mesh(part, sections=720).vertices)  # body frame
        pts.append(v)
        track = next(
            (f"{s}_track" for s in ("left", "right") if part.name.startswith(f"{s}_track")), None
        )
        if track is None:
            outer = np.zeros(len(v), bool)
        else:
            T = links[track]
            local_z = ((v - T[:3, 3]) @ T[:3, :3])[:, 2]
            outer = local_z <= MECH.track_height / 2 - MECH.pivot_height + 1e-9
        run.append(outer)
    P = np.concatenate(pts) @ to_pipe[:3, :3].T + to_pipe[:3, 3]
    run = np.concatenate(run)
    c = to_pipe[:3, 3]
    d = P - c
    rot = np.array([[math.cos(-beta), -math.sin(-beta)], [math.sin(-beta), math.cos(-beta)]])
    xy = d[:, :2] @ rot.T
    Y = c[1] + xy[:, 1] - lateral
    Z = P[:, 2]
    R = pipe.diameter / 2

    def below(lift):  # a running point under the lower wall
        z = Z[run] + lift
        return np.any((z < 0) & (Y[run] ** 2 + z**2 > R**2))

    lift = 0.0
    if fit.mode == "resting":
        lo, hi = -0.05, 0.1
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if below(mid) else (lo, mid)
        lift = hi
    cl = R - np.hypot(Y, Z + lift) + np.where(run, GAP_TOL, 0.0)
    return float(cl.min())


def test_straight_run_in_a_horizontal_pipe_has_no_contact():
    run = run_in_pipe(P8, ROUND, MECH, JOINTS, torques=(0.3, 0.3), t_end=3.0, dt=0.01)
    r = run.result
    assert run.contacts == [] and run.stopped_at is None and run.gamma == 0.0
    assert r.t[-1] == 3.0 and np.all(r.beta == 0) and np.all(r.x_C == 0)
    # along the axis: s_C = y_C at γ = 0, v_s = V (β = 0), a_s the closed form
    np.testing.assert_allclose(r.s_C, r.y_C, atol=1e-12)
    rho = P8.r * (1 - P8.s1)
    a = (2 * 0.3 / rho - P8.P_u) / (P8.m_R + 2 * P8.m + 2 * P8.I_X / rho**2)
    np.testing.assert_allclose(r.a_s, a, rtol=1e-9)
    np.testing.assert_allclose(r.v_s, a * r.t, rtol=1e-8, atol=1e-12)
    assert run.verdict.startswith("No wall contact")
    assert np.all(run.clearance > 0)


def test_velocity_along_the_axis_is_signed():
    run = run_in_pipe(P8, ROUND, MECH, JOINTS, torques=(-0.3, -0.3), t_end=1.0, dt=0.01)
    r = run.result
    assert np.all(r.v_s[1:] < 0) and np.all(r.V_C[1:] > 0)
    np.testing.assert_allclose(r.v_s, -r.V_C, atol=1e-12)
    assert r.s_C[-1] < 0


def test_spiral_contact_is_the_first_sample_the_independent_check_fails():
    run = run_in_pipe(
        P8, ROUND, MECH, JOINTS, torques=SPIRAL, t_end=0.5, dt=0.01, contact_policy="continue"
    )
    r = run.result
    independent = np.array(
        [_independent_clearance(ROUND, JOINTS, x, b) for x, b in zip(r.x_C, r.beta, strict=True)]
    )
    fails = np.flatnonzero(independent < -EPS)
    assert fails.size and run.contacts[0].index == fails[0]
    # sample by sample up to the contact, within the polygons' and the seat's discretization
    k = fails[0]
    np.testing.assert_allclose(run.wall.min_clearance[:k], independent[:k], atol=1e-4)
    # beyond the wall the core keeps its coarse figure (rims of 32 points): ≤ 0.35 mm
    assert run.wall.min_clearance[k] == pytest.approx(independent[k], abs=4e-4)
    signs = (run.wall.min_clearance < -EPS) == (independent < -EPS)
    assert np.all(signs), np.flatnonzero(~signs)
    first = run.contacts[0]
    assert first.time == pytest.approx(r.t[fails[0]])
    assert first.clearance < -EPS and first.part.endswith(("track", "ring", "arm", "body"))
    assert f"{math.degrees(r.beta[fails[0]]):.1f}°" in first.text
    # stop (default): the run ends at that sample
    stopped = run_in_pipe(P8, ROUND, MECH, JOINTS, torques=SPIRAL, t_end=0.5, dt=0.01)
    assert stopped.result.t.size == fails[0] + 1 and stopped.stopped_at == first.time
    assert stopped.contacts[0].part == first.part and "stops there" in stopped.verdict


def test_drifting_heading_contact_is_the_first_sample_the_independent_check_fails():
    # a slow torque ripple on one track: the heading drifts a few degrees and C slides
    # sideways until a track end reaches the wall
    drift = ("0.3 + 0.02*sin(time)", 0.3)
    run = run_in_pipe(
        P8, ROUND, MECH, JOINTS, torques=drift, t_end=1.0, dt=0.02, contact_policy="continue"
    )
    r = run.result
    assert np.all(np.diff(r.beta[1:]) < 0) and len(np.unique(r.beta)) == r.t.size
    independent = np.array(
        [_independent_clearance(ROUND, JOINTS, x, b) for x, b in zip(r.x_C, r.beta, strict=True)]
    )
    fails = np.flatnonzero(independent < -EPS)
    assert 0 < fails[0] < r.t.size - 1 and run.contacts[0].index == fails[0]
    k = fails[0]
    np.testing.assert_allclose(run.wall.min_clearance[:k], independent[:k], atol=1e-4)
    signs = (run.wall.min_clearance < -EPS) == (independent < -EPS)
    assert np.all(signs), np.flatnonzero(~signs)
    first = run.contacts[0]
    assert first.part.endswith("track") and f"{math.degrees(r.beta[k]):.1f}°" in first.text


def test_a_run_that_stops_checks_its_samples_up_to_the_contact_only():
    kw = {"torques": SPIRAL, "t_end": 5.0, "dt": 0.005}
    full = run_in_pipe(P8, ROUND, MECH, JOINTS, contact_policy="continue", **kw)
    stopped = run_in_pipe(P8, ROUND, MECH, JOINTS, **kw)
    first = full.contacts[0]
    assert stopped.contacts[0] == first and stopped.result.t.size == first.index + 1
    n = stopped.wall.t.size  # the chunks checked: the first holds the contact
    assert first.index < n < full.wall.t.size == 1001
    np.testing.assert_array_equal(stopped.wall.clearance, full.wall.clearance[:n])
    np.testing.assert_array_equal(stopped.wall.lift, full.wall.lift[:n])
    np.testing.assert_array_equal(stopped.clearance, full.clearance[: first.index + 1])


def test_turn_in_place_in_a_narrow_pipe_hits_the_wall():
    from app.core.tracked.profiles import TurnProfile

    run = run_in_pipe(P8, ROUND, MECH, JOINTS, profile=TurnProfile(), dt=0.01)
    assert run.contacts and run.stopped_at is not None
    assert abs(run.result.beta[-1]) < math.radians(45)


def test_gamma_comes_from_the_pipe_unless_overridden():
    inclined = Pipe(diameter=0.25, orientation="inclined", inclination=0.3)
    assert gamma_for(ROUND) == (0.0, "pipe")
    assert gamma_for(VERTICAL) == (math.pi / 2, "pipe")
    assert gamma_for(inclined) == (0.3, "pipe")
    assert gamma_for(ROUND, 0.2) == (0.2, "override")
    tilted = pipe_at(ROUND, 0.2)
    assert tilted.orientation == "inclined" and tilted.inclination == 0.2
    assert pipe_at(ROUND, math.pi / 2).orientation == "vertical"
    run = run_in_pipe(
        P8.model_copy(update={"gamma": 1.0}),
        inclined,
        MECH,
        JOINTS,
        torques=(0.3, 0.3),
        t_end=0.2,
        dt=0.01,
    )
    assert run.gamma == 0.3 and run.gamma_source == "pipe"
    run = run_in_pipe(P8, ROUND, MECH, JOINTS, torques=(0.3, 0.3), t_end=0.2, dt=0.01, gamma=0.2)
    assert run.gamma == 0.2 and run.pipe.inclination == 0.2


def test_vertical_pipe_zero_torque_acceleration_is_the_closed_form():
    p = P8  # F_D = W_t = M_p = 0: eq. 4.20 at γ = 90°, β = 0, s1 = s2
    run = run_in_pipe(p, VERTICAL, MECH, _vertical_joints(), torques=(0, 0), t_end=0.5, dt=0.01)
    r = run.result
    rho = p.r * (1 - p.s1)
    # (m_R + 2m) ρ²/2 α̈ + I_X α̈ = −½ (G − F_w + P_u) ρ per sprocket
    a = -(p.G - p.F_w + p.P_u) / (p.m_R + 2 * p.m + 2 * p.I_X / rho**2)
    np.testing.assert_allclose(r.a_s, a, rtol=1e-9)
    np.testing.assert_allclose(r.s_C, 0.5 * a * r.t**2, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(r.z_C, r.s_C, atol=1e-12)  # nothing vanishes at γ = 90°
    assert abs(a) < 9.81
    assert run.gamma == math.pi / 2
    assert run.traction.motion == "rolls_back" and "back-driven" in run.traction.text
    assert run.contacts == []


def test_holding_torque_holds():
    for pipe, joints in (
        (VERTICAL, _vertical_joints()),
        (Pipe(diameter=0.25, orientation="inclined", inclination=0.4), JOINTS),
    ):
        run = run_in_pipe(P8, pipe, MECH, joints, hold=True, t_end=2.0, dt=0.01)
        r = run.result
        g = pipe.gamma
        rho = P8.r * (1 - P8.s1)
        M = 0.5 * ((P8.G - P8.F_w) * math.sin(g) + P8.P_u) * rho
        np.testing.assert_allclose(r.M_n1, M, rtol=1e-12)
        np.testing.assert_allclose(r.M_n2, M, rtol=1e-12)
        assert np.max(np.abs(r.a_s)) < 1e-9 and np.max(np.abs(r.s_C)) < 1e-9
        assert run.traction.motion == "holds"
        assert run.traction.holding_torques == pytest.approx((M, M))
        # the wall carries the weight and the pull by friction
        need = (P8.G - P8.F_w) * math.sin(g) + P8.P_u
        assert run.traction.friction_needed == pytest.approx(need, rel=1e-6)


def test_climb_and_slide_in_a_vertical_pipe():
    joints = _vertical_joints()
    climb = run_in_pipe(P8, VERTICAL, MECH, joints, torques=(0.7, 0.7), t_end=0.5, dt=0.01)
    assert climb.traction.motion == "climbs" and climb.result.s_C[-1] > 0
    # μ = 0.15 (oily steel) × 2 × 50.4 N press force = 15.1 N < 42.8 N to hold
    oily = VERTICAL.model_copy(update={"surface": "steel_oily"})
    slide = run_in_pipe(P8, oily, MECH, joints, hold=True, t_end=0.5, dt=0.01)
    tv = slide.traction
    assert tv.motion == "slides" and tv.slip_time == 0.0
    assert tv.friction_capacity == pytest.approx(0.15 * 2 * MECH.total_mass * 9.81)
    # a larger press force holds
    held = run_in_pipe(P8, oily, MECH, joints, hold=True, t_end=0.5, dt=0.01, press_force=200.0)
    assert held.traction.motion == "holds"


def test_design_runs_in_its_pipe():
    design = TrackedDesign(
        pipe=VERTICAL, joints=_vertical_joints(), simulation=SimulationSetup(mode="hold", t_end=1.0)
    )
    run = run_simulation(design).pipe_run
    assert run.gamma == math.pi / 2 and run.traction.motion == "holds"
    d2 = design.model_copy(update={"simulation": SimulationSetup(torques=(0, 0), t_end=0.2)})
    assert run_simulation(d2).pipe_run.traction.motion == "rolls_back"


def test_t_end_has_a_floor_and_tiny_runs_return_at_once():
    # a spinning integrator would end in simulate's own time-out error (5 s), not these results
    model = TrackedModel(P8)
    for t_end in (5e-324, 1e-154, 1e-9):
        with pytest.raises(ValueError, match="t_end"):
            simulate(model, torques=(0, 0), t_end=t_end, dt=0.01, timeout_s=5)
        with pytest.raises(ValidationError):
            SimulationSetup(t_end=t_end)
    r = simulate(model, torques=(0, 0), t_end=1e-6, dt=0.01, timeout_s=5)
    assert r.t.size == 2
    # a switch a hair after the start: the sliver is not integrated
    r = simulate(
        model,
        torques=(lambda t: 0.3 + 0 * t, 0.3),
        t_end=0.1,
        dt=0.01,
        breakpoints=(1e-200,),
        timeout_s=5,
    )
    assert r.v_s[-1] > 0


def test_the_simulate_sweep_analysis_runs_in_the_pipe():
    from app.core.designs import TrackedStudioDesign
    from app.core.sweeps.analyses import evaluate_point

    hold = TrackedDesign(
        pipe=VERTICAL, joints=_vertical_joints(), simulation=SimulationSetup(mode="hold", t_end=0.5)
    )
    out, err = evaluate_point(TrackedStudioDesign(name="hold", tracked=hold), ["simulate"])
    assert not err, err
    assert out["simulate.gamma"] == pytest.approx(math.pi / 2)
    assert abs(out["simulate.s_C_end"]) < 1e-9 and not out["simulate.contact"]
    spiral = TrackedDesign(simulation=SimulationSetup(torques=SPIRAL, t_end=1.0))
    out, err = evaluate_point(TrackedStudioDesign(name="spiral", tracked=spiral), ["simulate"])
    assert out["simulate.contact"] and 0 < out["simulate.first_contact_time"] < 1.0
