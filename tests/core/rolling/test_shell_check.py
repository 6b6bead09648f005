"""Legs through a half-shell: the links against the shell's wall, against hand-derived cases."""

import math

import numpy as np
import pytest

from app.core.rolling.design import LEG_NAMES, RollingDesign
from app.core.rolling.runs import GaitRun, run_gait
from app.core.rolling.shell_check import gait_crossings, pose_crossings, segment_in_wall

R1, R2 = 0.12, 0.117


def _straight_down_legs(**leg) -> list[dict]:
    """Four legs hanging straight down (q_h = 0, q_k = 0) from (±0.03, ±0.04, −0.02)."""
    legs = []
    for name in LEG_NAMES:
        sx = 1 if name.startswith("front") else -1
        sy = 1 if name.endswith("left") else -1
        legs.append(
            dict(name=name, hip=(0.03 * sx, 0.04 * sy, -0.02), hip_angle=0, knee_angle=0, **leg)
        )
    return legs


def test_a_leg_hanging_straight_down_crosses_the_lower_wall_where_the_hand_says():
    # Hand derivation: the leg is the vertical line x = 0.03, y = 0.04 from z = −0.02 (hip)
    # via the knee at −0.09 to the foot at −0.15 (l1 = 0.07, l2 = 0.06). On it
    # |p|² = 0.03² + 0.04² + z² = 0.0025 + z², so it meets the inner surface (R2) at
    # z = −√(R2² − 0.0025) = −0.1057781 and the outer (R1) at −√(R1² − 0.0025) = −0.1090871:
    # link 2 (z from −0.09 to −0.15) runs 3.3090 mm inside the lower wall; link 1 is inside.
    design = RollingDesign(state="open", legs=_straight_down_legs())
    found = pose_crossings(design)
    assert [(c.leg, c.link, c.half) for c in found] == [(i, 2, "lower") for i in range(4)]
    z_in, z_out = -math.sqrt(R2**2 - 0.0025), -math.sqrt(R1**2 - 0.0025)
    c = found[0]
    assert c.name == "front-left"
    assert c.entry == pytest.approx((0.03, 0.04, z_in), abs=1e-12)
    assert c.inside == pytest.approx(z_in - z_out, abs=1e-12)
    assert c.inside == pytest.approx(3.3090e-3, abs=1e-7)
    assert found[3].entry == pytest.approx((-0.03, -0.04, z_in), abs=1e-12)
    assert "front-left (leg 1) passes through the lower half-shell (link 2, 3.3 mm" in c.words()


def test_short_legs_and_the_closed_robot_stay_clear():
    # l1 + l2 = 0.07: the foot at z = −0.09, |foot| = √(0.0025 + 0.0081) = 0.103 < R2
    short = RollingDesign(state="open", legs=_straight_down_legs(l1=0.04, l2=0.03))
    assert pose_crossings(short) == []
    assert pose_crossings(RollingDesign()) == []  # closed: validated inside R2


def test_a_leg_through_the_front_opening_is_not_a_crossing_but_one_through_the_lid_is():
    # a link along +x at z = 0.05 from x = 0 to x = 0.2: |p|² = x² + 0.0025 crosses the wall
    # between x = √(R2² − 0.0025) = 0.10578 and √(R1² − 0.0025) = 0.10909, in z > 0.
    a, b = (0.0, 0.0, 0.05), (0.2, 0.0, 0.05)
    upper = segment_in_wall(a, b, R_in=R2, R_out=R1, lower=False)
    assert upper == [
        pytest.approx((math.sqrt(R2**2 - 0.0025) / 0.2, math.sqrt(R1**2 - 0.0025) / 0.2))
    ]
    assert segment_in_wall(a, b, R_in=R2, R_out=R1, lower=True) == []
    # the lid turned up by 90° about the rear hinge h = (−R1, ·, 0): a point p is in the
    # lid's frame at h + R_y(+90°)(p − h) = (0.05 − R1, 0, −(x + R1)) for p = (x, 0, 0.05),
    # below the lid's plane z = 0: the link leaves through the opening.
    legs = _straight_down_legs()
    legs[0].update(hip=(0.0, 0.0, 0.05), hip_angle=math.pi / 2, l1=0.2, l2=0.0, knee_angle=0)
    open_90 = RollingDesign(state="open", legs=legs, shell=dict(open_angle=math.pi / 2))
    assert [c for c in pose_crossings(open_90) if c.leg == 0] == []
    lid_shut = pose_crossings(open_90, open_angle=0.0)  # the lid closed over it
    assert [(c.leg, c.link, c.half) for c in lid_shut if c.leg == 0] == [(0, 1, "upper")]
    entry = next(c for c in lid_shut if c.leg == 0).entry
    assert entry == pytest.approx((math.sqrt(R2**2 - 0.0025), 0.0, 0.05), abs=1e-12)


def test_cylinder_walls_have_open_ends():
    # CQR: the wall is R2 ≤ √(x² + z²) ≤ R1 with |y| ≤ L/2 (no end caps). A link along +y at
    # x = 0, z = −0.118 lies in the wall for |y| ≤ 0.1 only: 0.1 m of a 0.3 m link.
    parts = segment_in_wall(
        (0.0, -0.15, -0.118), (0.0, 0.15, -0.118), R_in=R2, R_out=R1, lower=True, half_length=0.1
    )
    assert parts == [pytest.approx((0.05 / 0.3, 0.25 / 0.3))]


def test_the_default_gait_walks_through_the_lower_shell():
    # the open default legs reach the ground through the lower half (the model has no
    # openings for them): every leg, from the first sample
    design = RollingDesign()
    gait = run_gait(design, GaitRun(cycles=1))
    found = gait_crossings(design, gait)
    assert found.clash.shape == (len(gait.t), 4)
    assert [c.leg for _, c in found.first] == [0, 1, 2, 3]
    assert all(c.half == "lower" for _, c in found.first)
    assert found.first[0][0] == gait.t[0]
    # the first sample's crossings are those of its pose
    body = gait.body[0]
    joints = np.stack([gait.hips[0] - body, gait.knees[0] - body, gait.feet[0] - body], axis=1)
    first = pose_crossings(design, joints, design.shell.open_angle)
    assert {c.leg for c in first} == {0, 1, 2, 3}


def test_a_swinging_leg_crosses_by_the_hand_rule_at_every_sample():
    # straight legs of 0.2 m from (±0.03, ±0.04, −0.02) swung once around their hips, lid
    # shut. |hip| < 0.055, so the foot (|foot| ≥ 0.145 > R1) is always outside: each leg
    # crosses the wall once, between s2 and s1 where |hip + s u|² = R² (s = −hip·u +
    # √((hip·u)² − |hip|² + R²)); z is linear in s, so the crossing is in the lower half when
    # z < 0 at s2 or at s1.
    from types import SimpleNamespace

    from app.core.rolling.design import leg_joint_positions

    design = RollingDesign()
    angles = np.linspace(0.0, 2 * np.pi, 73)
    hips = np.array([leg.hip for leg in design.legs])
    n = len(angles)
    h, k, f = leg_joint_positions(
        np.broadcast_to(hips, (n, 4, 3)), 0.1, 0.1, np.broadcast_to(angles[:, None], (n, 4)), 0.0
    )
    gait = SimpleNamespace(t=angles, body=np.zeros((n, 3)), hips=h, knees=k, feet=f, state="closed")
    found = gait_crossings(design, gait)
    lowers = 0
    for i in range(n):
        for leg in range(4):
            hip = hips[leg]
            u = (f[i, leg] - hip) / 0.2

            def wall(R, hip=hip, u=u):
                return -hip @ u + math.sqrt((hip @ u) ** 2 - hip @ hip + R**2)

            z2, z1 = (hip + wall(R2) * u)[2], (hip + wall(R1) * u)[2]
            lower, upper = z2 < 0 or z1 < 0, z2 > 0 or z1 > 0
            lowers += lower
            pose = np.stack([h[i], k[i], f[i]], 1)
            halves = {c.half for c in pose_crossings(design, pose, 0.0) if c.leg == leg}
            expected = {half for half, hit in (("lower", lower), ("upper", upper)) if hit}
            assert halves == expected, (i, leg)
    assert found.clash.all()  # the wall is whole with the lid shut: every sample crosses it
    assert 0 < lowers < 4 * n  # some through the lower half, the others through the lid
