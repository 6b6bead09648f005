"""Mechanism model: defaults, limits, the five-bar loop, kinematic tree, parts and meshes."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from app.core.tracked.geometry import combine_inertia, part_surface_points
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    Joints,
    Mechanism,
    check_joints,
    driven_links,
    joint_limits,
    joints_for_track_pose,
    joints_within_limits,
    kinematic_tree,
    link_transforms,
    loop_closures,
    robot_meshes,
    robot_parts,
    solve_loop,
)

M = Mechanism()
DEG = math.pi / 180


def hand_five_bar(rp, la, phi_f, phi_r):
    """Q as the intersection of the two arm circles, on the far side of the chord."""
    pf = rp * np.array([math.sin(phi_f), -math.cos(phi_f)])
    pr = rp * np.array([math.sin(phi_r), -math.cos(phi_r)])
    mid = 0.5 * (pf + pr)
    c = 0.5 * np.linalg.norm(pf - pr)
    h = math.sqrt(la**2 - c**2)
    q = mid + h * mid / np.linalg.norm(mid)
    return pf, pr, q


def test_defaults_are_the_paper_track_and_mass():
    assert (M.track_length, M.track_width, M.track_height) == (0.170, 0.050, 0.060)
    assert M.track_mass == 1.1 and M.sprocket_radius == 0.02794
    # section 2: the whole robot weighs 5.14 kg
    assert M.total_mass == pytest.approx(5.14, abs=1e-12)
    parts = robot_parts(M, Joints())
    assert sum(p.mass for p in parts) == pytest.approx(5.14, abs=1e-12)
    m_track, _, _ = combine_inertia(p for p in parts if p.link == "left_track")
    assert m_track == pytest.approx(1.1)


def test_joint_names_and_limits():
    assert JOINT_NAMES == (
        "left_front_ring",
        "left_rear_ring",
        "left_arm",
        "right_front_ring",
        "right_rear_ring",
        "right_arm",
    )
    lim = joint_limits(M)
    assert list(lim) == list(JOINT_NAMES)
    assert lim["left_front_ring"] == (M.ring_min, M.ring_max)
    assert lim["right_arm"] == (M.arm_min, M.arm_max)
    check_joints(M, Joints())  # the default pose is within the limits


@pytest.mark.parametrize("name", JOINT_NAMES)
def test_check_joints_names_the_joint(name):
    q = Joints().as_array()
    k = JOINT_NAMES.index(name)
    q[k] = joint_limits(M)[name][1] + 0.01
    with pytest.raises(ValueError, match=name):
        check_joints(M, q)
    q[k] = math.nan
    with pytest.raises(ValueError, match=name):
        check_joints(M, q)
    assert not joints_within_limits(M, q[None])[0]


def test_spread_limit_is_checked():
    q = Joints().as_array()
    q[1] = q[0] - M.spread_min + 0.02  # spread below the arm-ring stop
    with pytest.raises(ValueError, match="left_front_ring.*spread"):
        check_joints(M, q)


def test_joints_model_rejects_nan_and_extra():
    with pytest.raises(ValidationError):
        Joints(left_arm=float("nan"))
    with pytest.raises(ValidationError):
        Joints(left_elbow=0.1)
    j = Joints.symmetric(1.6, 0.5, 0.3)
    assert j.left_arm == j.right_arm == 0.3
    assert Joints.from_array(j.as_array()) == j


@pytest.mark.parametrize(
    "kw",
    [
        {"track_width": 0.0},
        {"body_radius": -0.01},
        {"arm_length": float("nan")},
        {"ring_pivot_radius": 0.04},  # inside the body
        {"arm_length": 0.03},  # loop cannot close at the largest spread
        {"spread_min": 1.5, "spread_max": 1.4},
        {"unknown": 1.0},
    ],
)
def test_non_physical_mechanisms_are_rejected(kw):
    with pytest.raises(ValidationError):
        Mechanism(**kw)


@pytest.mark.parametrize("phi_f,phi_r,theta", [(100, 30, 40), (140, 70, -20), (90, 50, 10)])
def test_five_bar_against_hand_construction(phi_f, phi_r, theta):
    phi_f, phi_r, theta = phi_f * DEG, phi_r * DEG, theta * DEG
    st = solve_loop(M, phi_f, phi_r, theta)
    pf, pr, q = hand_five_bar(M.ring_pivot_radius, M.arm_length, phi_f, phi_r)
    np.testing.assert_allclose(st.q, q, atol=1e-12)
    np.testing.assert_allclose(st.p_front, pf, atol=1e-12)
    # both arms keep their length
    assert np.linalg.norm(q - pf) == pytest.approx(M.arm_length)
    assert np.linalg.norm(q - pr) == pytest.approx(M.arm_length)
    # track normal = direction of the front arm (from straight down) + arm drive
    d = q - pf
    alpha_f = math.atan2(d[0], -d[1])
    assert st.tau == pytest.approx(alpha_f + theta)
    # passive joints: front arm relative to its ring, rear arm relative to its ring
    dr = q - pr
    assert st.front_pivot == pytest.approx(alpha_f - phi_f)
    assert st.rear_pivot == pytest.approx(math.atan2(dr[0], -dr[1]) - phi_r)


def test_inverse_track_pose_round_trip():
    rng = np.random.default_rng(3)
    r_lo, r_hi = M.rho_range
    mu = rng.uniform(0.6, 2.0, 50)
    rho = rng.uniform(r_lo, r_hi, 50)
    tau = rng.uniform(-1.0, 2.5, 50)
    f, r, a = joints_for_track_pose(M, mu, rho, tau)
    st = solve_loop(M, f, r, a)
    np.testing.assert_allclose(st.mu, mu, atol=1e-12)
    np.testing.assert_allclose(st.rho, rho, atol=1e-12)
    np.testing.assert_allclose(st.tau, tau, atol=1e-12)


def test_rho_range_from_spread_limits_by_hand():
    rp, la = M.ring_pivot_radius, M.arm_length
    for spread, k in ((M.spread_max, 0), (M.spread_min, 1)):
        d = spread / 2
        hand = rp * math.cos(d) + math.sqrt(la**2 - (rp * math.sin(d)) ** 2)
        assert M.rho_range[k] == pytest.approx(hand)


def test_tree_and_loop_closure():
    tree = kinematic_tree(M)
    assert len(tree) == 10
    assert {j.name for j in tree if j.actuated} == set(JOINT_NAMES)
    children = [j.child for j in tree]
    assert len(set(children)) == len(children) and "body" not in children  # a tree
    parents = {j.child: j.parent for j in tree}
    for link in children:  # every link reaches the body
        seen = 0
        while link != "body":
            link = parents[link]
            seen += 1
            assert seen < 10
    closures = loop_closures(M)
    assert [c.name for c in closures] == ["left_rear_closure", "right_rear_closure"]
    rng = np.random.default_rng(0)
    for _ in range(20):
        fr = rng.uniform(0.8, 2.2)
        rr = fr - rng.uniform(M.spread_min, M.spread_max)
        q = [fr, rr, rng.uniform(-1, 1), fr - 0.1, rr - 0.1, rng.uniform(-1, 1)]
        T = link_transforms(M, q)
        for c in closures:
            a = T[c.link_a] @ np.array([*c.point_a, 1.0])
            b = T[c.link_b] @ np.array([*c.point_b, 1.0])
            np.testing.assert_allclose(a, b, atol=1e-12)
            # the closure axis is the same line in both links
            np.testing.assert_allclose(T[c.link_a][:3, :3] @ c.axis, T[c.link_b][:3, :3] @ c.axis)


def test_track_pose_in_body_frame_and_mirror_symmetry():
    j = Joints.symmetric(100 * DEG, 40 * DEG, 30 * DEG)
    T = link_transforms(M, j)
    _, _, q = hand_five_bar(M.ring_pivot_radius, M.arm_length, 100 * DEG, 40 * DEG)
    np.testing.assert_allclose(T["left_track"][:3, 3], [0.0, q[0], q[1]], atol=1e-12)
    np.testing.assert_allclose(T["right_track"][:3, 3], [0.0, -q[0], q[1]], atol=1e-12)
    parts = {p.name: p for p in robot_parts(M, j)}
    for name in ("track", "front_arm", "rear_ring", "track_front_roller"):
        cl = parts[f"left_{name}"].centre
        cr = parts[f"right_{name}"].centre
        # mirror image in the cross-section; the arms and rings of the two sides sit in
        # adjacent axial slots (docs/mechanism.md), the tracks at the same x
        np.testing.assert_allclose([-cl[1], cl[2]], cr[1:], atol=1e-12)
        if "track" in name:
            assert cl[0] == pytest.approx(cr[0])


def test_parallel_pose_running_surfaces_by_hand():
    """Tracks facing ±y: running surfaces at ±(ρ + pivot_height)."""
    delta = 0.5 * M.spread_max
    rp, la = M.ring_pivot_radius, M.arm_length
    rho = rp * math.cos(delta) + math.sqrt(la**2 - (rp * math.sin(delta)) ** 2)
    f, r, a = joints_for_track_pose(M, math.pi / 2, rho, math.pi / 2)
    parts = {p.name: p for p in robot_parts(M, [f, r, a, f, r, a])}
    box = parts["left_track"]
    # outward normal = -z of the box frame, pointing to +y
    np.testing.assert_allclose(-box.transform[:3, 2], [0, 1, 0], atol=1e-12)
    surface_y = box.centre[1] + M.track_height / 2
    assert surface_y == pytest.approx(rho + M.pivot_height)
    assert 2 * surface_y == pytest.approx(0.2297, abs=1e-4)  # studio's smallest extension


def test_parts_inertia_and_meshes():
    parts = {p.name: p for p in robot_parts(M, Joints())}
    assert len(parts) == 15
    box = parts["left_track"]
    lx, ly, lz = 0.170 - 0.060, 0.050, 0.060
    v_box, v_roll = lx * ly * lz, math.pi * 0.03**2 * 0.05
    m_box = 1.1 * v_box / (v_box + 2 * v_roll)
    assert box.mass == pytest.approx(m_box)
    assert box.inertia[0, 0] == pytest.approx(m_box * (ly**2 + lz**2) / 12)
    ring = parts["left_front_ring"]
    # annulus about its axis: m (r_i² + r_o²) / 2
    assert ring.inertia[2, 2] == pytest.approx(
        M.ring_mass * (M.body_radius**2 + M.ring_radius**2) / 2
    )
    for p in parts.values():
        R = p.transform[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    meshes = robot_meshes(M, Joints())
    assert set(meshes) == set(parts)
    assert meshes["left_track"].volume == pytest.approx(v_box)
    # the track module (box + rollers) is 170 mm long and 60 mm high
    track = [meshes[n] for n in ("left_track", "left_track_front_roller", "left_track_rear_roller")]
    Tt = parts["left_track"].transform
    pts = np.concatenate([m.vertices for m in track])
    local = (pts - Tt[:3, 3]) @ Tt[:3, :3]
    assert np.ptp(local[:, 0]) == pytest.approx(0.170, abs=1e-9)
    assert np.ptp(local[:, 2]) == pytest.approx(0.060, abs=1e-9)
    assert np.ptp(local[:, 1]) == pytest.approx(0.050, abs=1e-9)


def test_surface_points_lie_on_the_part():
    parts = {p.name: p for p in robot_parts(M, Joints())}
    box = parts["left_track"]
    pts = part_surface_points(box, 0.01)
    half = np.array(box.size) / 2
    on_face = np.isclose(np.abs(pts), half, atol=1e-12).any(axis=1)
    assert on_face.all() and (np.abs(pts) <= half + 1e-12).all()
    roller = parts["left_track_front_roller"]
    pts = part_surface_points(roller, 0.01)
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), roller.size[0])
    assert len(pts) < 2000


def test_each_drive_turns_its_ring_or_its_track():
    # By the paper's layout: a ring drive turns its ring about the body axis; the arm drive
    # (the one servo per side on the arms) turns the track carried by the two arms.
    links = driven_links(Mechanism())
    assert dict(links) == {
        "left_front_ring": "left_front_ring",
        "left_rear_ring": "left_rear_ring",
        "left_arm": "left_track",
        "right_front_ring": "right_front_ring",
        "right_rear_ring": "right_rear_ring",
        "right_arm": "right_track",
    }
    with pytest.raises(TypeError):
        links["left_arm"] = "body"  # type: ignore[index]  # shared by every caller: read-only
