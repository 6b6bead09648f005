"""Positioning-drive torques against hand statics (m·g·lever arm, virtual work, energy)."""

import math

import numpy as np
import pytest

from app.core.tracked.drives import (
    DriveMotion,
    Loads,
    TrackForce,
    Trajectory,
    demo_trajectory,
    drive_torques,
    holding_torques,
    inverse_dynamics,
    load_case,
    torque_series,
)
from app.core.tracked.geometry import combine_inertia
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    SIDES,
    Joints,
    Mechanism,
    joint_limits,
    joints_for_track_pose,
    joints_within_limits,
    link_transforms,
    robot_parts,
)

M = Mechanism()
G = 9.81
SIGN = {"left": 1.0, "right": -1.0}


def random_joints(mech, n, seed=0):
    """Random configurations inside the joint limits and the spread stops."""
    rng = np.random.default_rng(seed)
    lim = joint_limits(mech)
    out = []
    while len(out) < n:
        q = np.array([rng.uniform(*lim[name]) for name in JOINT_NAMES])
        for f in (0, 3):  # draw a valid spread and mean instead of two independent rings
            spread = rng.uniform(mech.spread_min, mech.spread_max)
            mean = rng.uniform(mech.ring_min + spread / 2, mech.ring_max - spread / 2)
            q[f], q[f + 1] = mean + spread / 2, mean - spread / 2
        if joints_within_limits(mech, q[None])[0]:
            out.append(q)
    return np.array(out)


def potential(mech, q, g=(0.0, 0.0, -G)):
    """V = −Σ m g·c over all parts (independent of drives.py: parts and their poses)."""
    return -sum(
        p.mass * np.dot(g, p.transform[:3, 3]) for p in robot_parts(mech, Joints.from_array(q))
    )


def side_parts(mech, q, side):
    return [
        p
        for p in robot_parts(mech, Joints.from_array(q))
        if p.link.startswith(side) and p.link != "body"
    ]


# ----------------------------------------------------------------------------- hand statics
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sum_of_ring_torques_is_the_side_weight_times_its_lever_arm(seed):
    """Turning both rings of a side together turns the whole side rigidly about the body
    axis: τ_front + τ_rear = s·m_side·g·y_com (the weight's moment about the ring axis)."""
    for q in random_joints(M, 4, seed):
        tau = holding_torques(M, q)
        for k, side in enumerate(SIDES):
            m, com, _ = combine_inertia(side_parts(M, q, side))
            hand = SIGN[side] * m * G * com[1]
            assert tau[3 * k] + tau[3 * k + 1] == pytest.approx(hand, rel=1e-12, abs=1e-14)


def test_arm_drive_holds_the_track_weight_about_its_pivot():
    """With the rings held, the arm drive turns the track alone about its pivot axis Q:
    τ_arm = s·m_track·g·(y_com − y_Q).  The default pivot runs through the track's centre
    (τ = 0); an offset pivot (10 mm above the running surface: the centre 20 mm off Q) loads
    the arm drive."""
    for mech, expect_zero in ((M, True), (Mechanism(pivot_height=0.010), False)):
        for q in random_joints(mech, 5, seed=7):
            tau = holding_torques(mech, q)
            poses = link_transforms(mech, Joints.from_array(q))
            for k, side in enumerate(SIDES):
                parts = [
                    p for p in robot_parts(mech, Joints.from_array(q)) if p.link == f"{side}_track"
                ]
                m, com, _ = combine_inertia(parts)
                lever = com[1] - poses[f"{side}_track"][1, 3]
                hand = SIGN[side] * m * G * lever
                assert tau[3 * k + 2] == pytest.approx(hand, rel=1e-10, abs=1e-14)
                if expect_zero:
                    assert abs(tau[3 * k + 2]) < 1e-12
    # one pose by hand: track normal straight out to the side (τ = 90°): lever = 20 mm
    mech = Mechanism(pivot_height=0.010)
    fr, rr, arm = 2.0, 2.0 - 1.1, 0.0
    from app.core.tracked.mechanism import solve_loop

    tau_n = float(solve_loop(mech, fr, rr, arm).tau)
    arm = math.pi / 2 - tau_n  # roll the track until its normal points sideways
    tau = holding_torques(mech, np.array([fr, rr, arm, fr, rr, arm]))
    # centre at Q + 20 mm·(−normal): 20 mm towards the body, i.e. y_com − y_Q = −0.020 (left)
    assert tau[2] == pytest.approx(1.1 * G * (-0.020), rel=1e-12)
    assert tau[5] == pytest.approx(1.1 * G * (-0.020), rel=1e-12)


@pytest.mark.parametrize("seed", [11, 12])
def test_holding_torques_are_the_gradient_of_the_potential_energy(seed):
    """Virtual work: τ = ∂V/∂q, V from the parts' poses (central differences)."""
    h = 1e-6
    for gvec in ((0.0, 0.0, -G), (-G, 0.0, 0.0), (0.0, 3.0, -8.0)):
        loads = Loads(gravity=gvec)
        for q in random_joints(M, 3, seed):
            tau = holding_torques(M, q, loads)
            fd = [
                (potential(M, q + h * e, gvec) - potential(M, q - h * e, gvec)) / (2 * h)
                for e in np.eye(6)
            ]
            assert np.allclose(tau, fd, rtol=1e-6, atol=1e-8)


def rho_prime(mech, delta):
    rp, la = mech.ring_pivot_radius, mech.arm_length
    h = rp * math.sin(delta)
    return -rp * math.sin(delta) - rp * h * math.cos(delta) / math.sqrt(la**2 - h**2)


@pytest.mark.parametrize("case", ["vertical_press", "axial_gravity"])
def test_press_in_the_parallel_pose_by_hand(case):
    """Parallel extension (track pivot and normal straight out, μ = τ = 90°): the press N on
    the running-surface centre acts along the line through Q, so the arm drive holds nothing
    and the rings hold the extension ρ(Δ): τ_f δφ_f + τ_r δφ_r = N δρ ⇒ τ_f = −τ_r = N ρ'/2."""
    fr, rr, arm = joints_for_track_pose(M, math.pi / 2, 0.0925, math.pi / 2)
    q = np.array([fr, rr, arm, fr, rr, arm], dtype=float)
    for N in (10.0, 50.4234, 120.0):
        tau = holding_torques(M, q, load_case(case, M, N))
        d = 0.5 * (q[0] - q[1])
        hand = N * rho_prime(M, d) / 2
        for k in (0, 3):
            assert tau[k] == pytest.approx(hand, rel=1e-12)
            assert tau[k + 1] == pytest.approx(-hand, rel=1e-12)
            assert abs(tau[k + 2]) < 1e-12 * N


def test_axial_loads_give_no_drive_torque_and_the_cases_agree():
    """All joint axes are parallel to the body axis: gravity along it and the wall friction
    produce no drive torque; vertical_press = axial_gravity; the torque is linear in N."""
    q = random_joints(M, 20, seed=5)
    zero = holding_torques(M, q, Loads(gravity=(-G, 0.0, 0.0)))
    assert np.max(np.abs(zero)) < 1e-14
    a = holding_torques(M, q, load_case("vertical_press", M, 40.0))
    b = holding_torques(M, q, load_case("axial_gravity", M, 40.0))
    c = holding_torques(M, q, load_case("axial_gravity", M, 80.0))
    assert np.allclose(a, b, rtol=0, atol=1e-12)
    assert np.allclose(c, 2 * b, rtol=1e-12, atol=1e-13)


def test_a_force_by_virtual_work():
    """A force F at a track point: τ = −Jᵀ F, J by central differences of the point."""
    f = TrackForce(side="right", force=(3.0, -20.0, 7.0), point=(0.04, 0.02, -0.03), frame="body")
    loads = Loads(gravity=(0.0, 0.0, 0.0), track_forces=(f,))
    h = 1e-7
    for q in random_joints(M, 4, seed=9):

        def point(qq):
            return (
                link_transforms(M, Joints.from_array(qq))["right_track"]
                @ np.array([0.04, 0.02, -0.03, 1.0])
            )[:3]

        J = np.column_stack([(point(q + h * e) - point(q - h * e)) / (2 * h) for e in np.eye(6)])
        assert np.allclose(holding_torques(M, q, loads), -J.T @ np.array(f.force), atol=1e-7)


def test_vectorized_equals_single():
    q = random_joints(M, 300, seed=3)
    loads = load_case("vertical_press", M, 30.0)
    batch = holding_torques(M, q, loads)
    single = np.array([holding_torques(M, row, loads) for row in q])
    assert batch.shape == (300, 6)
    assert np.array_equal(batch, single) or np.allclose(batch, single, rtol=1e-15, atol=1e-15)
    grid = holding_torques(M, q.reshape(10, 30, 6), loads)
    assert np.allclose(grid.reshape(300, 6), batch, rtol=1e-15, atol=1e-15)


# ----------------------------------------------------------------------------- dynamics
def test_rigid_swing_of_a_side_needs_its_moment_of_inertia_about_the_axis():
    """Both rings of a side accelerated together (α, no gravity): the side turns rigidly, so
    τ_f + τ_r = J_axis α with J_axis = Σ (I_xx + m (y² + z²)) about the body axis."""
    q = random_joints(M, 3, seed=21)
    alpha = 2.5
    qdd = np.array([alpha, alpha, 0.0, -alpha, -alpha, 0.0])
    tau = inverse_dynamics(M, q, np.zeros(6), qdd, Loads(gravity=(0, 0, 0)))
    for i, row in enumerate(q):
        for k, side in enumerate(SIDES):
            m, com, inertia = combine_inertia(side_parts(M, row, side))
            J_axis = inertia[0, 0] + m * (com[1] ** 2 + com[2] ** 2)
            a = alpha if side == "left" else -alpha
            assert tau[i, 3 * k] + tau[i, 3 * k + 1] == pytest.approx(J_axis * a, rel=1e-12)


def test_power_balance_along_a_trajectory():
    """dE/dt = τ·q̇ (E kinetic + potential, both from the parts' poses by differences)."""
    traj = Trajectory(
        t_end=1.0,
        dt=0.05,
        drives={
            "left_front_ring": DriveMotion(expression="1.75 + 0.25*sin(2*time)"),
            "left_rear_ring": DriveMotion(expression="0.60 + 0.25*sin(2*time) + 0.1*sin(3*time)"),
            "left_arm": DriveMotion(expression="0.3*cos(time)"),
        },
    )
    series = torque_series(M, Joints(), traj)
    fns = [
        lambda t: 1.75 + 0.25 * math.sin(2 * t),
        lambda t: 0.60 + 0.25 * math.sin(2 * t) + 0.1 * math.sin(3 * t),
        lambda t: 0.3 * math.cos(t),
    ]

    def q_at(t):
        q = Joints().as_array()
        q[:3] = [f(t) for f in fns]
        return q

    def energy(t, h=1e-5):
        before = {p.name: p for p in robot_parts(M, Joints.from_array(q_at(t - h)))}
        now = robot_parts(M, Joints.from_array(q_at(t)))
        after = {p.name: p for p in robot_parts(M, Joints.from_array(q_at(t + h)))}
        E = 0.0
        for p in now:
            v = (after[p.name].transform[:3, 3] - before[p.name].transform[:3, 3]) / (2 * h)
            dR = (after[p.name].transform[:3, :3] - before[p.name].transform[:3, :3]) / (2 * h)
            W = dR @ p.transform[:3, :3].T
            w = np.array([W[2, 1], W[0, 2], W[1, 0]])
            I_world = p.transform[:3, :3] @ p.inertia @ p.transform[:3, :3].T
            E += 0.5 * p.mass * v @ v + 0.5 * w @ I_world @ w + p.mass * G * p.transform[2, 3]
        return E

    H = 1e-3
    for i in (3, 9, 15):
        t = series.t[i]
        dEdt = (energy(t + H) - energy(t - H)) / (2 * H)
        assert series.torque[i] @ series.qd[i] == pytest.approx(dEdt, rel=2e-4, abs=1e-6)


def test_table_and_expression_give_the_same_motion():
    """A motion at rest at both ends: the clamped spline of a dense table reproduces the
    expression (positions, rates, accelerations, torques); PCHIP roughly (C¹ only)."""
    ts = np.linspace(0, 2, 401)
    expr = "0.6723 + 0.4*sin(pi*time/2)**2"
    table = [(float(t), 0.6723 + 0.4 * math.sin(math.pi * t / 2) ** 2) for t in ts]

    def run(motion):
        return torque_series(M, Joints(), Trajectory(t_end=2, dt=0.1, drives={"left_arm": motion}))

    a = run(DriveMotion(expression=expr))
    b = run(DriveMotion(table=table))
    c = run(DriveMotion(table=table, interpolation="pchip"))
    assert np.allclose(a.q, b.q, atol=1e-9) and np.allclose(a.qd, b.qd, atol=1e-6)
    assert np.allclose(a.qdd, b.qdd, atol=1e-3)
    assert np.allclose(a.torque, b.torque, atol=1e-6)
    assert np.allclose(a.torque, c.torque, atol=1e-3)


def test_spline_table_is_at_rest_at_its_ends_and_held_outside():
    traj = Trajectory(
        t_end=3.0,
        dt=0.5,
        drives={"right_arm": DriveMotion(table=[(0.5, 0.0), (1.5, 0.5), (2.5, 0.2)])},
    )
    s = torque_series(M, Joints(), traj)
    k = JOINT_NAMES.index("right_arm")
    assert s.q[0, k] == 0.0 and s.q[-1, k] == pytest.approx(0.2)
    assert s.qd[0, k] == 0.0 and s.qd[-1, k] == 0.0
    assert s.qd[1, k] == pytest.approx(0.0, abs=1e-12)  # clamped end at t = 0.5


def test_trajectory_errors_name_the_drive():
    with pytest.raises(ValueError, match="left_arm: .*outside the joint limits.*at time"):
        torque_series(
            M, Joints(), Trajectory(t_end=2, drives={"left_arm": DriveMotion(expression="2*time")})
        )
    with pytest.raises(ValueError, match="left_front_ring: .*spread"):
        torque_series(
            M,
            Joints(),
            Trajectory(
                t_end=1, drives={"left_front_ring": DriveMotion(expression="1.7777 + time")}
            ),
        )
    with pytest.raises(ValueError, match="right_arm: column"):
        torque_series(
            M, Joints(), Trajectory(t_end=1, drives={"right_arm": DriveMotion(expression="sin(")})
        )
    with pytest.raises(ValueError, match="dt: .*samples"):
        torque_series(
            M,
            Joints(),
            Trajectory(t_end=10, dt=0.001, drives={"left_arm": DriveMotion(expression="0")}),
            max_samples=1000,
        )
    with pytest.raises(ValueError, match="expression"):
        DriveMotion()
    with pytest.raises(ValueError, match="strictly increasing"):
        DriveMotion(table=[(0, 0), (0, 1)])


# ----------------------------------------------------------------------------- the result
def test_drive_torques_result_peaks_and_limit():
    j = Joints()
    static = drive_torques(M, j, "lift_track")
    assert np.allclose(static.torque, holding_torques(M, j.as_array()))
    assert np.allclose(static.peak, np.abs(static.torque))
    assert static.total_mass == pytest.approx(5.14)
    margins = {r.name: r.margin for r in static.ratings}
    assert static.limiting_drive == min(margins, key=margins.get)
    traj = demo_trajectory(M, j)
    moving = drive_torques(M, j, "lift_track", trajectory=traj)
    assert np.all(moving.peak >= np.abs(moving.torque) - 1e-12)
    assert np.allclose(moving.peak, np.max(np.abs(moving.series.torque), axis=0))
    d = moving.to_dict()
    assert [x["name"] for x in d["drives"]] == list(JOINT_NAMES)
    assert len(d["time_series"]["t"]) == traj.samples
    # the right side does not move: its torques stay the static ones
    assert np.allclose(moving.series.torque[:, 3:], static.torque[3:], atol=1e-12)
    press = drive_torques(M, j, "vertical_press")
    assert press.payload == pytest.approx(5.14 * G)


def test_drive_torques_input_errors():
    with pytest.raises(ValueError, match="payload"):
        drive_torques(M, Joints(), "lift_track", payload=10.0)
    with pytest.raises(ValueError, match="load_case"):
        drive_torques(M, Joints(), "hanging")
    with pytest.raises(ValueError, match="loads"):
        drive_torques(M, Joints(), "lift_track", loads=Loads())
    with pytest.raises(ValueError, match="left_arm"):
        drive_torques(M, Joints(left_arm=2.0), "lift_track")
    custom = drive_torques(M, Joints(), "custom", loads=Loads(gravity=(0, 0, 0)))
    assert np.max(np.abs(custom.torque)) == 0.0
