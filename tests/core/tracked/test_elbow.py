"""Elbow passage: pose along the bend, straight-pipe limit, monotonicity, smallest radius."""

import json
import math
import re

import numpy as np
import pytest

from app.core.tracked.autofit import autofit
from app.core.tracked.elbow import (
    _min_radius,
    _Passage,
    _Robot,
    _settle_shift,
    elbow_passage,
    elbow_pose,
)
from app.core.tracked.fit import GAP_TOL, check_fit
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.pipes import Pipe, elbow_local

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
    wall = min(p.clearance for p in straight.parts)  # the elbow checks the wall clearances
    assert res.worst_clearance == pytest.approx(wall, abs=0.5e-3)


@pytest.mark.parametrize(
    "pipe,plane,fixed,start",
    [
        (P250, "horizontal", True, 0.01),
        (P250, "vertical", True, 0.01),
        (Pipe(diameter=0.3), "vertical", True, 0.01),
        (Pipe(diameter=0.25, orientation="vertical"), "horizontal", False, 0.01),
        (Pipe(shape="rectangular", width=0.25, height=0.22), "vertical", True, 0.01),
        # tight bends, down to 1 mm above half the section (the audit's cases)
        (P250, "horizontal", True, 0.001),
        (P250, "vertical", True, 0.001),
        (Pipe(diameter=0.3), "horizontal", True, 0.001),
        (Pipe(diameter=0.21), "horizontal", False, 0.001),
    ],
)
def test_monotonic_in_bend_radius(pipe, plane, fixed, start):
    joints = autofit(M, pipe).joints if fixed else None
    radii = np.geomspace(max(pipe.half_extents) + start, 3.0, 10)
    res = [elbow_passage(M, joints, pipe, r, plane, find_min=False) for r in radii]
    worst = np.array([r.worst_clearance for r in res])
    assert np.all(np.diff(worst) >= -1e-4), worst
    passes = [r.passes for r in res]
    assert passes == sorted(passes)  # False ... False True ... True
    size = 2 * max(pipe.half_extents)
    assert np.all(-worst <= size), worst  # a penetration, bounded by the section


def test_a_point_behind_the_bend_centre_belongs_to_the_nearer_run():
    """A point 4 mm behind the start of the arc and 50 mm beyond the bend centre: 176 mm
    from the incoming centreline (c = 0), Rb + 4 mm = 130 mm from the outgoing one (x = Rb);
    the nearer one counts."""
    Rb = 0.126
    y, z, s = elbow_local(np.array([[-0.004, Rb + 0.05, -0.04]]), Rb, "horizontal")
    assert y[0] == pytest.approx(Rb + 0.004) and z[0] == pytest.approx(-0.04)
    assert s[0] == pytest.approx(Rb * math.pi / 2 + 0.05)
    y, z, _ = elbow_local(np.array([[-0.004, 0.03, Rb + 0.05]]), Rb, "vertical")
    assert z[0] == pytest.approx(Rb + 0.004) and y[0] == pytest.approx(0.03)
    # in front of the centre, or nearer the incoming run: unchanged
    y, _, s = elbow_local(np.array([[-0.06, Rb + 0.05, 0.0]]), Rb, "horizontal")
    assert y[0] == pytest.approx(Rb + 0.05) and s[0] == pytest.approx(-0.06)


def test_settling_rests_on_the_wall_or_reports_that_it_cannot():
    R = 0.1
    pipe = Pipe(diameter=2 * R)
    # two points 2b apart at one height: the lowest pose puts both on the wall
    b = 0.06
    dy, dz, ok = _settle_shift(pipe, np.array([[-b, b]]), np.array([[0.0, 0.0]]))
    assert ok[0] and dy[0] == pytest.approx(0.0, abs=1e-6)
    assert dz[0] == pytest.approx(-math.sqrt(R**2 - b**2), abs=1e-7)
    # 2a apart with a > R: no pose holds both; centred, each is a − R beyond the wall
    a = 0.13
    y, z = np.array([[-a + 0.02, a + 0.02]]), np.array([[0.01, 0.01]])
    dy, dz, ok = _settle_shift(pipe, y, z)
    assert not ok[0]
    r = np.hypot(y + dy[:, None], z + dz[:, None])
    assert r.max() - R == pytest.approx(a - R, abs=1e-5)
    # a tall set (one point above the other, 2.4 R apart): also reported
    _, _, ok = _settle_shift(pipe, np.array([[0.0, 0.0]]), np.array([[-0.12, 0.12]]))
    assert not ok[0]
    # duct: wider than the duct -> centred, not pushed against one side
    duct = Pipe(shape="rectangular", width=0.2, height=0.1)
    dy, dz, ok = _settle_shift(duct, np.array([[0.0, 0.24]]), np.array([[0.0, 0.0]]))
    assert not ok[0] and dy[0] == pytest.approx(-0.12) and dz[0] == pytest.approx(-0.05)


def _box_robot(length, half_width, height, step=0.001):
    """Sample points of a rigid box on the axis (no tracks): its long faces and ends."""
    x = np.linspace(-length / 2, length / 2, int(round(length / step)) + 1)
    z = np.linspace(-height / 2, height / 2, 5)
    y = np.linspace(-half_width, half_width, 9)
    X, Z = np.meshgrid(x, z)
    sides = [np.stack([X.ravel(), np.full(X.size, sy), Z.ravel()], -1) for sy in (-1, 1)]
    sides = [p * [1, half_width, 1] for p in sides]
    X, Y = np.meshgrid(x, y)
    tops = [
        np.stack([X.ravel(), Y.ravel(), np.full(X.size, sz * height / 2)], -1) for sz in (-1, 1)
    ]
    pts = np.concatenate(sides + tops)
    k = len(pts)
    return _Robot(
        pts,
        np.zeros(k, dtype=int),
        np.zeros(k, dtype=bool),
        np.zeros(k, dtype=bool),
        np.full(k, -1),
        np.zeros((2, 3)),
        ("box",),
        ("box",),
        np.zeros(3),
        np.zeros(6),
    )


def test_rigid_box_passes_from_the_bend_radius_derived_by_hand():
    """A rigid box of length 2h (h = half a track length: its axis is the chord between the
    centreline points at ± h, its ends on the centreline) and half-width w in a duct of
    half-width a, horizontal bend of radius Rb.  In the arc the chord's midpoint lies
    Rb(1 − cos(h/Rb)) inside the centreline, so the middle of the inner side is that much
    plus w from the centreline; the corners stay inside (their distance from the bend centre,
    √(Rb² ± 2wRb cos(h/Rb) + w²), is within Rb ± a for w < a).  Passes iff
    Rb(1 − cos(h/Rb)) ≤ a − w."""
    h, w, a = M.track_length / 2, 0.09, 0.1
    duct = Pipe(shape="rectangular", width=2 * a, height=0.2)
    run = _Passage(
        M, [_box_robot(2 * h, w, 0.04)], duct, "horizontal", "resting", GAP_TOL, None, 33
    )

    def sag(rb):
        return rb * (1 - math.cos(h / rb))

    lo, hi = a + 1e-3, 5.0  # sag decreases with rb: bisection on sag(rb) = a − w
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if sag(mid) > a - w else (lo, mid)
    r_star = hi  # ≈ 0.361 m
    margin, _ = run.worst(0.5)
    assert margin == pytest.approx(a - w - sag(0.5), abs=2e-6)
    r_min = _min_radius(run, duct, "horizontal", 0.5, True)
    assert r_min == pytest.approx(r_star, abs=3e-4)
    assert run.passes(r_star + 1e-3) and not run.passes(r_star - 1e-3)


@pytest.mark.parametrize(
    "pipe,joints,radius,plane",
    [
        (P250, Joints(), 0.126, "horizontal"),
        (Pipe(diameter=0.21), None, 0.106, "horizontal"),
        (P250, Joints(), 0.126, "vertical"),
        (Pipe(diameter=0.3), None, 0.151, "horizontal"),
    ],
)
def test_tight_bend_reports_a_bounded_penetration(pipe, joints, radius, plane):
    """The audit's cases: the worst clearance is a penetration within the section (the
    settling no longer lifts the robot out of the pipe) and the verdict agrees with it."""
    res = elbow_passage(M, joints, pipe, radius, plane, find_min=False)
    assert -res.worst_clearance <= pipe.diameter
    assert res.passes == (res.worst_clearance >= -1e-7)
    m = re.search(r"([+-]\d+\.\d) mm up, ([+-]\d+\.\d) mm left", res.where["description"])
    if m:  # the settling / centring shift stays inside the section
        assert math.hypot(float(m[1]), float(m[2])) <= pipe.diameter / 2 * 1e3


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
