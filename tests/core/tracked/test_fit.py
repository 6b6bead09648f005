"""Fit check: hand-built poses with clearances derived by hand, messages, batch = single."""

import math

import numpy as np
import pytest

from app.core.tracked.fit import check_fit, check_fit_batch, fit_part_names
from app.core.tracked.mechanism import (
    JOINT_NAMES,
    Joints,
    Mechanism,
    joint_limits,
    joints_for_track_pose,
)
from app.core.tracked.pipes import Pipe

M = Mechanism()
W, H, HP = M.track_width, M.track_height, M.pivot_height
DEG = math.pi / 180


def round_pose(R, theta, e):
    """Joints for tracks tangent to a circle of radius R at ±theta from the bottom, both
    edges on the wall, the body axis e above the pipe axis (docs/mechanism.md)."""
    d = math.sqrt(R**2 - (W / 2) ** 2) - HP
    qy, qz = d * math.sin(theta), -d * math.cos(theta) - e
    f, r, a = joints_for_track_pose(M, math.atan2(qy, -qz), math.hypot(qy, qz), theta)
    return Joints.symmetric(float(f), float(r), float(a))


def duct_pose(floor, Y, hq):
    """Tracks flat on the floor (z = floor) at ±Y, the body axis hq above the pivots."""
    f, r, a = joints_for_track_pose(M, math.atan2(Y, hq), math.hypot(Y, hq), 0.0)
    return Joints.symmetric(float(f), float(r), float(a))


def parallel_pose(E):
    f, r, a = joints_for_track_pose(M, math.pi / 2, E / 2 - HP, math.pi / 2)
    return Joints.symmetric(float(f), float(r), float(a))


def clearance(fit, name):
    return next(p.clearance for p in fit.parts if p.name == name)


def test_round_pipe_tangent_pose_by_hand():
    R, theta, e = 0.13, 50 * DEG, 0.005
    fit = check_fit(M, round_pose(R, theta, e), Pipe(diameter=2 * R))
    assert fit.fits and fit.stable and fit.reasons == [] and fit.mode == "resting"
    for t in fit.tracks:
        assert abs(t.gap) < 1e-9 and abs(t.angle_error) < 1e-7 and t.wall == "lower"
    # the body axis stays e above the pipe axis, upright
    np.testing.assert_allclose(fit.body_transform[:3, 3], [0, 0, e], atol=1e-9)
    np.testing.assert_allclose(fit.body_transform[:3, :3], np.eye(3), atol=1e-9)
    assert clearance(fit, "left_front_ring") == pytest.approx(R - e - M.ring_radius, abs=1e-9)
    assert clearance(fit, "body") == pytest.approx(R - e - M.body_radius, abs=1e-9)
    # top corners of the track: radial h - H, tangential ±w/2
    h = math.sqrt(R**2 - (W / 2) ** 2)
    top = R - math.hypot(h - H, W / 2)
    assert clearance(fit, "left_track") == pytest.approx(top, abs=1e-9)
    assert fit.min_clearance <= R - e - M.ring_radius + 1e-12
    # markers on the four running-surface edges, on the wall at ±(theta ± asin(w/2R))
    assert len(fit.contact_points) == 4
    for _, p in fit.contact_points:
        assert math.hypot(p[1], p[2]) == pytest.approx(R, abs=1e-9)
    half = math.asin(W / 2 / R)
    angles = sorted(math.atan2(p[1], -p[2]) for _, p in fit.contact_points)
    np.testing.assert_allclose(
        angles, sorted([-theta - half, -theta + half, theta - half, theta + half]), atol=1e-9
    )
    assert fit.centre_of_mass[1] == pytest.approx(0, abs=1e-12) and fit.centre_of_mass[2] < 0


def test_ring_beyond_the_ceiling_is_named_with_its_amount():
    Wd, Hd = 0.26, 0.18
    Y, hq = 0.06, 0.08  # the ring top at -Hd/2 + HP + hq + r_ring = Hd/2 + 2 mm
    fit = check_fit(M, duct_pose(-Hd / 2, Y, hq), Pipe(shape="rectangular", width=Wd, height=Hd))
    assert not fit.fits
    assert clearance(fit, "left_rear_ring") == pytest.approx(-0.002, abs=1e-12)
    assert "left front ring 2.0 mm beyond the upper wall" in fit.reasons
    assert all(t.in_contact for t in fit.tracks)  # the tracks do touch the floor


def test_duct_flat_tracks_by_hand():
    Wd = Hd = 0.26
    Y, hq = 0.08, 0.06
    fit = check_fit(M, duct_pose(-Hd / 2, Y, hq), Pipe(shape="rectangular", width=Wd, height=Hd))
    assert fit.fits and fit.stable
    for t in fit.tracks:
        assert abs(t.gap) < 1e-12 and abs(t.angle_error) < 1e-9 and t.wall == "lower"
    z_axis = -Hd / 2 + HP + hq
    np.testing.assert_allclose(fit.body_transform[:3, 3], [0, 0, z_axis], atol=1e-12)
    assert clearance(fit, "right_track") == pytest.approx(Wd / 2 - (Y + W / 2), abs=1e-12)
    assert clearance(fit, "left_rear_ring") == pytest.approx(
        Hd / 2 + z_axis - M.ring_radius, abs=1e-12
    )
    # flat tracks touch the floor with both edges
    zs = [p[2] for _, p in fit.contact_points]
    np.testing.assert_allclose(zs, [-Hd / 2] * 4, atol=1e-12)


def test_vertical_pipe_pressing_gap_by_hand():
    D = 0.25
    E = 2 * math.sqrt((D / 2) ** 2 - (W / 2) ** 2)  # flat tracks touch with their edges
    j = parallel_pose(E)
    fit = check_fit(M, j, Pipe(diameter=D, orientation="vertical"))
    assert fit.mode == "pressing" and fit.fits and fit.stable
    assert {t.wall for t in fit.tracks} == {"left", "right"}
    assert all(abs(t.gap) < 1e-9 for t in fit.tracks)
    # the same pose in a pipe 4 mm larger: gap R' - sqrt((E/2)² + (w/2)²) = 2 mm
    fit = check_fit(M, j, Pipe(diameter=D + 0.004, orientation="vertical"))
    assert not fit.fits
    for t in fit.tracks:
        assert t.gap == pytest.approx(0.002, abs=1e-9)
    assert "left track 2.0 mm off the left wall" in fit.reasons
    # 1.5 mm smaller: pressed 0.75 mm into the wall, within the 1 mm tread allowance
    fit = check_fit(M, j, Pipe(diameter=D - 0.0015, orientation="vertical"))
    assert fit.fits and fit.tracks[0].gap == pytest.approx(-0.00075, abs=1e-9)
    fit = check_fit(M, j, Pipe(diameter=D - 0.004, orientation="vertical"))
    assert not fit.fits
    assert (
        "right track running surface 2.0 mm beyond the right wall, 1.0 mm more than the treads "
        "allow (1.0 mm)" in fit.reasons
    )


def test_rectangular_vertical_duct_pressing():
    E = 0.25
    fit = check_fit(
        M, parallel_pose(E), Pipe(shape="rectangular", width=E, height=0.3, orientation="vertical")
    )
    assert fit.fits and fit.stable
    assert all(abs(t.gap) < 1e-12 and abs(t.angle_error) < 1e-12 for t in fit.tracks)


def test_tilted_track_is_reported():
    j = round_pose(0.13, 50 * DEG, 0.005).as_array()
    j[[2, 5]] += 2.5 * DEG  # roll both tracks 2.5° away from tangency
    fit = check_fit(M, Joints.from_array(j), Pipe(diameter=0.26))
    assert not fit.fits
    for t in fit.tracks:
        assert 1.5 * DEG < abs(t.angle_error) < 3.5 * DEG
    assert any("tilted" in r and "edge only" in r for r in fit.reasons)


def test_track_overlapping_the_body_by_hand():
    """Smallest extension, track rolled so that its inner top corner points at the body
    axis (tan τ = (H/2)/(w/2)): the corner is half a diagonal closer than the pivot."""
    delta = M.spread_max / 2
    rp, la = M.ring_pivot_radius, M.arm_length
    rho = rp * math.cos(delta) + math.sqrt(la**2 - (rp * math.sin(delta)) ** 2)
    tau = math.atan2(H / 2, W / 2)
    f, r, a = joints_for_track_pose(M, math.pi / 2, rho, tau)
    good = parallel_pose(2 * (rho + HP)).as_array()
    q = np.concatenate([[f, r, a], good[3:]])
    fit = check_fit(M, Joints.from_array(q), Pipe(diameter=0.26, orientation="vertical"))
    overlap = M.body_radius - (rho - math.hypot(W / 2, H / 2))
    sc = {p.name: p.clearance for p in fit.self_clearance}
    assert sc["left_track/body"] == pytest.approx(-overlap, abs=1e-12)
    assert sc["right_track/body"] > 0
    assert f"left track overlaps the body by {overlap * 1e3:.1f} mm" in fit.reasons
    assert not fit.fits


def test_asymmetric_pose_rolls_until_the_centre_of_mass_is_below_the_axis():
    a = round_pose(0.13, 50 * DEG, 0.005).as_array()
    b = round_pose(0.13, 40 * DEG, -0.01).as_array()
    q = np.concatenate([a[:3], b[3:]])
    fit = check_fit(M, Joints.from_array(q), Pipe(diameter=0.26))
    com = fit.centre_of_mass
    assert com[1] == pytest.approx(0.0, abs=1e-12) and com[2] < 0
    roll = math.atan2(fit.body_transform[2, 1], fit.body_transform[1, 1])
    assert abs(roll) > 1e-3  # the body rolled


def test_inclined_pipe_is_the_horizontal_section_tilted():
    j = round_pose(0.13, 50 * DEG, 0.005)
    g = 20 * DEG
    flat = check_fit(M, j, Pipe(diameter=0.26))
    incl = check_fit(M, j, Pipe(diameter=0.26, orientation="inclined", inclination=g))
    assert incl.fits == flat.fits and incl.min_clearance == pytest.approx(flat.min_clearance)
    np.testing.assert_allclose(
        incl.body_transform[:3, 0], [math.cos(g), 0, math.sin(g)], atol=1e-12
    )


def test_batch_equals_single_for_random_configurations():
    rng = np.random.default_rng(11)
    lim = joint_limits(M)
    n = 300
    q = np.empty((n, 6))
    for k, name in enumerate(JOINT_NAMES):
        lo, hi = lim[name]
        q[:, k] = rng.uniform(lo, hi, n)
    for f, r in ((0, 1), (3, 4)):  # respect the spread stops
        q[:, r] = q[:, f] - rng.uniform(M.spread_min, M.spread_max, n)
        q[:, r] = np.clip(q[:, r], M.ring_min, M.ring_max)
        q[:, f] = np.clip(
            q[:, r] + rng.uniform(M.spread_min, M.spread_max, n), M.ring_min, M.ring_max
        )
    pipes = [
        Pipe(diameter=0.3),
        Pipe(shape="rectangular", width=0.3, height=0.25),
        Pipe(diameter=0.26, orientation="vertical"),
    ]
    for pipe in pipes:
        batch = check_fit_batch(M, q, pipe)
        assert list(batch["part_names"]) == list(fit_part_names())
        for i in range(n):
            if not batch["valid"][i]:
                with pytest.raises(ValueError):
                    check_fit(M, Joints.from_array(q[i]), pipe)
                continue
            one = check_fit(M, Joints.from_array(q[i]), pipe)
            assert one.fits == bool(batch["fits"][i])
            assert one.stable == bool(batch["stable"][i])
            assert one.min_clearance == pytest.approx(batch["min_clearance"][i], abs=1e-12)
            for k, t in enumerate(one.tracks):
                assert t.gap == pytest.approx(batch["track_gap"][i, k], abs=1e-12)
                assert t.angle_error == pytest.approx(batch["track_angle_error"][i, k], abs=1e-12)
        assert batch["valid"].sum() > n / 2


def test_batch_some_fit_some_do_not():
    good = round_pose(0.13, 50 * DEG, 0.005).as_array()
    bad = round_pose(0.13, 50 * DEG, 0.005).as_array()
    bad[2] += 0.2
    res = check_fit_batch(M, np.stack([good, bad, good]), Pipe(diameter=0.26))
    assert list(res["fits"]) == [True, False, True]


@pytest.mark.parametrize("name", JOINT_NAMES)
def test_joints_outside_limits_raise_naming_the_joint(name):
    q = Joints().as_array()
    q[JOINT_NAMES.index(name)] = 5.0
    with pytest.raises(ValueError, match=name):
        check_fit(M, q, Pipe(diameter=0.25))


def test_bad_arguments():
    j = Joints()
    with pytest.raises(ValueError, match="tol"):
        check_fit(M, j, Pipe(diameter=0.25), tol=-1)
    with pytest.raises(ValueError, match="angle_tol"):
        check_fit(M, j, Pipe(diameter=0.25), angle_tol=float("nan"))
    with pytest.raises(ValueError, match="mode"):
        check_fit(M, j, Pipe(diameter=0.25, orientation="vertical"), mode="resting")
    with pytest.raises(ValueError, match="mode"):
        check_fit(M, j, Pipe(diameter=0.25), mode="floating")
    big_track = Mechanism(
        track_width=0.09, track_height=0.1, sprocket_radius=0.03, pivot_height=0.05
    )
    with pytest.raises(ValueError, match="width"):
        check_fit(big_track, j, Pipe(shape="rectangular", width=0.08, height=0.3))


def test_to_dict_is_json_ready():
    import json

    d = check_fit(M, Joints(), Pipe(diameter=0.25)).to_dict()
    assert set(d) >= {"fits", "min_clearance", "parts", "tracks", "reasons"}
    json.dumps(d)
    assert {t["side"] for t in d["tracks"]} == {"left", "right"}
