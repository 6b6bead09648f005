"""Elbow passage: pose along the bend, straight-pipe limit, monotonicity, smallest radius."""

import json
import math

import numpy as np
import pytest

from app.core.tracked.autofit import autofit
from app.core.tracked.elbow import elbow_passage, elbow_pose
from app.core.tracked.fit import check_fit
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.pipes import Pipe

M = Mechanism()
P250 = Pipe(diameter=0.25)
J250 = autofit(M, P250).joints


def test_pose_spans_the_curve_like_a_vehicle():
    """In the arc the axis is the chord between ± half a track length, i.e. parallel to the
    tangent at s, and the body centre is the chord's midpoint, Rb(1 − cos(a/Rb)) inwards."""
    Rb, a = 0.5, 0.085
    s = Rb * math.pi / 4
    T = elbow_pose(np.array([s]), (0.0, 0.0, 0.0), Rb, "horizontal", a)[0]
    c, n = math.cos(math.pi / 4), math.sin(math.pi / 4)
    p = np.array([Rb * n, Rb * (1 - c), 0.0])
    inward = np.array([-n, c, 0.0])
    np.testing.assert_allclose(T[:3, 3], p + Rb * (1 - math.cos(a / Rb)) * inward, atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [c, n, 0.0], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0, 0, 1], atol=1e-12)
    # before the bend the robot is in the straight pipe
    T = elbow_pose(np.array([-0.3]), (0.01, -0.02, 0.0), Rb, "vertical", a)[0]
    np.testing.assert_allclose(T[:3, 3], [-0.3, 0.01, -0.02], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)


def test_a_very_wide_bend_is_the_straight_pipe():
    straight = check_fit(M, J250, P250)
    res = elbow_passage(M, J250, P250, 20.0, "horizontal", find_min=False)
    assert res.passes
    # sagitta of a 170 mm track on a 20 m bend: 0.085²/(2·20) = 0.18 mm
    assert res.worst_clearance == pytest.approx(straight.min_clearance, abs=0.5e-3)


@pytest.mark.parametrize(
    "pipe,plane,fixed",
    [
        (P250, "horizontal", True),
        (P250, "vertical", True),
        (Pipe(diameter=0.3), "vertical", True),
        (Pipe(diameter=0.25, orientation="vertical"), "horizontal", False),
        (Pipe(shape="rectangular", width=0.25, height=0.22), "vertical", True),
    ],
)
def test_monotonic_in_bend_radius(pipe, plane, fixed):
    joints = autofit(M, pipe).joints if fixed else None
    radii = np.geomspace(max(pipe.half_extents) + 0.01, 3.0, 10)
    res = [elbow_passage(M, joints, pipe, r, plane, find_min=False) for r in radii]
    worst = np.array([r.worst_clearance for r in res])
    assert np.all(np.diff(worst) >= -1e-4), worst
    passes = [r.passes for r in res]
    assert passes == sorted(passes)  # False ... False True ... True


@pytest.mark.parametrize(
    "pipe,plane,joints",
    [
        (P250, "horizontal", J250),
        (Pipe(diameter=0.3), "vertical", autofit(M, Pipe(diameter=0.3)).joints),
        (Pipe(diameter=0.25, orientation="vertical"), "horizontal", None),
    ],
)
def test_smallest_bend_radius_passes_and_a_smaller_one_does_not(pipe, plane, joints):
    res = elbow_passage(M, joints, pipe, 0.5, plane)
    r_min = res.min_bend_radius
    assert r_min is not None
    assert elbow_passage(M, joints, pipe, r_min + 1e-3, plane, find_min=False).passes
    lo = max(pipe.half_extents) * (1 + 1e-6) + 1e-4
    if r_min > lo + 1e-3:
        assert not elbow_passage(M, joints, pipe, r_min - 1e-3, plane, find_min=False).passes
    assert res.passes == (0.5 >= r_min)


def test_fixed_pressing_robot_needs_a_wide_bend_adaptive_one_does_not():
    pipe = Pipe(diameter=0.25, orientation="vertical")
    fixed = elbow_passage(M, autofit(M, pipe).joints, pipe, 0.4, "horizontal")
    adapt = elbow_passage(M, None, pipe, 0.4, "horizontal")
    assert not fixed.passes and "running surface" in fixed.where["description"]
    assert adapt.passes and adapt.adaptive
    assert adapt.min_bend_radius < fixed.min_bend_radius


def test_where_names_the_part_and_the_place():
    res = elbow_passage(
        M, autofit(M, Pipe(diameter=0.3)).joints, Pipe(diameter=0.3), 0.3, "vertical"
    )
    assert not res.passes
    w = res.where
    assert w["part"] in {"left_front_ring", "right_front_ring", "left_rear_ring", "right_rear_ring"}
    assert "ring is beyond the lower wall" in w["description"]
    assert 0.0 <= w["fraction"] <= 1.0 and 0.0 <= w["angle"] <= math.pi / 2
    assert res.worst_clearance < 0
    np.testing.assert_allclose(res.worst_transform[3], [0, 0, 0, 1])
    json.dumps(res.to_dict())


def test_configuration_that_does_not_fit_the_straight_pipe():
    q = J250.as_array()
    q[[2, 5]] += 0.3  # tracks rolled off the wall
    res = elbow_passage(M, Joints.from_array(q), P250, 0.5, "horizontal")
    assert not res.passes and res.min_bend_radius is None
    assert "straight pipe" in res.message


def test_validation():
    with pytest.raises(ValueError, match="bend_radius"):
        elbow_passage(M, J250, P250, 0.12, "horizontal")
    with pytest.raises(ValueError, match="plane"):
        elbow_passage(M, J250, P250, 0.5, "sideways")
    q = J250.as_array()
    q[0] = 4.0
    with pytest.raises(ValueError, match="left_front_ring"):
        elbow_passage(M, q, P250, 0.5, "horizontal")
    with pytest.raises(ValueError, match="mode"):
        elbow_passage(M, None, Pipe(diameter=0.25, orientation="vertical"), 0.5, mode="resting")
