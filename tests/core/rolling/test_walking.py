"""Walking (app/core/rolling/walking.py): leg kinematics by hand, and a crawl gait whose
stability margin is positive throughout and equals a value computed here from the geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.rolling.design import LegMass, RollingDesign, get_preset
from app.core.rolling.walking import (
    GAIT_ORDER,
    crawl_gait,
    leg_fk,
    leg_ik,
    polygon_margin,
    robot_mass_centre,
    support_polygon,
)

DEFAULT = get_preset("sqr-default")


def test_leg_kinematics_by_hand():
    """l1 = 0.07, l2 = 0.06, foot 0.1 m straight below the hip: cos q_k = (0.1² − 0.07² −
    0.06²)/(2·0.07·0.06) = 0.178571, q_k = −79.7134°, q_h = −atan2(l2 sin q_k, l1 + l2 cos q_k)
    = 36.1823°."""
    qh, qk = leg_ik(0.0, -0.1, 0.07, 0.06, -1.0)
    assert math.degrees(float(qk)) == pytest.approx(-79.7134, abs=1e-4)
    assert math.degrees(float(qh)) == pytest.approx(36.1823, abs=1e-4)
    knee, foot = leg_fk(np.zeros(3), 0.07, 0.06, qh, qk)
    np.testing.assert_allclose(foot, [0.0, 0.0, -0.1], atol=1e-15)
    assert knee[0] == pytest.approx(0.07 * math.sin(qh))
    assert np.isnan(leg_ik(0.0, -0.2, 0.07, 0.06)[0])  # out of reach


def test_polygon_margin_by_hand():
    sq = support_polygon([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
    assert len(sq) == 4
    assert polygon_margin([0.5, 0.5], sq) == pytest.approx(0.5)
    assert polygon_margin([0.5, 0.1], sq) == pytest.approx(0.1)
    assert polygon_margin([1.5, 0.5], sq) == pytest.approx(-0.5)
    tri = support_polygon([[0, 0], [4, 0], [0, 3]])
    assert polygon_margin([1, 1], tri) == pytest.approx(min(1, 1, (12 - 3 - 4) / 5))


@pytest.mark.parametrize("state", ["open", "closed"])
@pytest.mark.parametrize("shift", ["uniform", "optimal"])
def test_crawl_is_statically_stable_throughout(state, shift):
    g = crawl_gait(DEFAULT, state=state, body_shift=shift, cycles=2)
    assert g.min_margin > 0.001  # m
    assert np.all(g.stance.sum(axis=1) >= 3)  # one leg in the air at most
    # every foot advances one stride per cycle, the body too
    np.testing.assert_allclose(g.feet[-1, :, 0] - g.feet[0, :, 0], 2 * 0.06, atol=1e-12)
    assert np.all(g.feet[g.stance][:, 2] == 0.0)


def test_optimal_body_shift_widens_the_margin():
    for state in ("open", "closed"):
        u = crawl_gait(DEFAULT, state=state, body_shift="uniform").min_margin
        o = crawl_gait(DEFAULT, state=state, body_shift="optimal").min_margin
        assert o > 2 * u


def test_margin_at_the_first_lift_off_by_hand():
    """Closed, uniform shifts: at t = t_shift the rear-left foot lifts with the body at S/4.
    The mass centre and the support triangle (FL, FR, RR) are rebuilt here from the design
    (IK in closed form, links as uniform rods, the joined halves' mass at the centre)."""
    S, H = 0.06, DEFAULT.shell.R1 + 0.01
    g = crawl_gait(DEFAULT, state="closed", body_shift="uniform", stride=S, dt=0.02)
    i = int(np.argmin(np.abs(g.t - 0.5)))
    assert g.t[i] == pytest.approx(0.5) and not g.stance[i, 2] and g.stance[i, [0, 1, 3]].all()
    X = S / 4
    np.testing.assert_allclose(g.body[i], [X, 0.0, H], atol=1e-15)
    feet = g.feet[i]
    # the footprint: the j-th leg of the order stands (j − 1) S/4 further ahead of its hip
    hx = np.array([leg.hip[0] for leg in DEFAULT.legs])
    rel = feet[:, 0] - hx
    for j, k in enumerate(GAIT_ORDER):
        assert rel[k] - rel[GAIT_ORDER[0]] == pytest.approx(j * S / 4, abs=1e-12)
    # mass centre by hand
    mx = my = mz = 0.0
    mtot = DEFAULT.shell.M_ball
    mx, my, mz = mtot * X, 0.0, mtot * H
    for leg, f in zip(DEFAULT.legs, feet, strict=True):
        hip = np.array([X + leg.hip[0], leg.hip[1], H + leg.hip[2]])
        dx, dz = f[0] - hip[0], f[2] - hip[2]
        d2 = dx * dx + dz * dz
        qk = -math.acos((d2 - leg.l1**2 - leg.l2**2) / (2 * leg.l1 * leg.l2))
        qh = math.atan2(dx, -dz) - math.atan2(leg.l2 * math.sin(qk), leg.l1 + leg.l2 * math.cos(qk))
        knee = hip + leg.l1 * np.array([math.sin(qh), 0.0, -math.cos(qh)])
        for m, p in (
            (leg.m1, (hip + knee) / 2),
            (leg.m_knee, knee),
            (leg.m2, (knee + f) / 2),
            (leg.m_end, f),
        ):
            mx, my, mz = mx + m * p[0], my + m * p[1], mz + m * p[2]
            mtot += m
    cx, cy = mx / mtot, my / mtot
    np.testing.assert_allclose(g.cm[i, :2], [cx, cy], atol=1e-12)

    def dist(p, a, b, inside):
        n = np.array([-(b[1] - a[1]), b[0] - a[0]])
        n /= np.hypot(*n)
        s = n @ (np.asarray(p) - a)
        return s if n @ (inside - a) > 0 else -s

    tri = [feet[0, :2], feet[1, :2], feet[3, :2]]  # FL, FR, RR
    c = np.array([cx, cy])
    by_hand = min(dist(c, tri[a], tri[b], tri[3 - a - b]) for a, b in ((0, 1), (1, 2), (0, 2)))
    assert g.margin[i] == pytest.approx(by_hand, abs=1e-12)
    assert by_hand > 0


def test_open_lid_moves_the_mass_centre_back_by_hand():
    """The lid (M_ball/2) turns by δ about the rear hinge (−R1, 0): its centre moves from
    (0, d) to (−R1 + R1 cos δ − d sin δ, R1 sin δ + d cos δ), d = 3/8 (R1⁴ − R2⁴)/(R1³ − R2³)."""
    s = DEFAULT.shell
    d = 0.375 * (s.R1**4 - s.R2**4) / (s.R1**3 - s.R2**3)
    a = s.open_angle
    j = DEFAULT.joint_positions()
    hips, knees, feet = j[:, 0], j[:, 1], j[:, 2]
    Mo, co = robot_mass_centre(DEFAULT, "open", hips, knees, feet)
    Mc, cc = robot_mass_centre(DEFAULT, "closed", hips, knees, feet)
    assert Mo == Mc == pytest.approx(0.6 + 0.6)
    lid = np.array(
        [-s.R1 + s.R1 * math.cos(a) - d * math.sin(a), s.R1 * math.sin(a) + d * math.cos(a)]
    )
    np.testing.assert_allclose(
        (co - cc)[[0, 2]], (s.M_ball / 2) * (lid - [0.0, d]) / Mo, atol=1e-15
    )


def test_gait_errors_name_the_argument():
    point = RollingDesign(leg_masses=[LegMass()] * 4)
    with pytest.raises(ValueError, match="^legs"):
        crawl_gait(point)
    with pytest.raises(ValueError, match="^body_height"):
        crawl_gait(DEFAULT, body_height=0.1)  # below R1: the shell would be in the ground
    with pytest.raises(ValueError, match="^body_height"):
        crawl_gait(DEFAULT, body_height=0.5)  # feet cannot reach the ground
    with pytest.raises(ValueError, match="^stride"):
        crawl_gait(DEFAULT, stride=0.4)
    with pytest.raises(ValueError, match="^state"):
        crawl_gait(DEFAULT, state="half")
    with pytest.raises(ValueError, match="^dt"):
        crawl_gait(DEFAULT, dt=1e-4, max_samples=100)
