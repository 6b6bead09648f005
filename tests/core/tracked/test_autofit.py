"""Auto-fit: both tracks on the wall within tolerance, tangent within 1°, or a reason."""

import math

import numpy as np
import pytest

from app.core.tracked.autofit import MAX_WALL_ANGLE, autofit, pose_family, slack
from app.core.tracked.fit import GAP_TOL, check_fit_batch
from app.core.tracked.mechanism import Mechanism, check_joints
from app.core.tracked.pipes import Pipe

M = Mechanism()
W, H, HP = M.track_width, M.track_height, M.pivot_height


def hand_edges(q, side):
    """Running-surface edges (2, 2) of a track in the body cross-section, by hand: the
    five-bar closed as the intersection of the arm circles, normal = front arm + arm drive."""
    fr, rr, arm = q[0:3] if side == "left" else q[3:6]
    rp, la = M.ring_pivot_radius, M.arm_length
    pf = rp * np.array([math.sin(fr), -math.cos(fr)])
    pr = rp * np.array([math.sin(rr), -math.cos(rr)])
    mid = 0.5 * (pf + pr)
    c = 0.5 * np.linalg.norm(pf - pr)
    Q = mid + math.sqrt(la**2 - c**2) * mid / np.linalg.norm(mid)
    d = Q - pf
    tau = math.atan2(d[0], -d[1]) + arm
    n = np.array([math.sin(tau), -math.cos(tau)])
    t = np.array([math.cos(tau), math.sin(tau)])
    m = Q + HP * n
    edges = np.stack([m - W / 2 * t, m + W / 2 * t])
    if side == "right":
        edges[:, 0] *= -1
    return edges


def to_pipe(fit, pts):
    T = fit.body_transform
    yz = T[1:3, 1:3] @ pts.T + T[1:3, 3:4]
    return yz.T


ROUND = [0.212, 0.25, 0.3, 0.35, 0.45]
DUCTS = [(0.18, 0.18), (0.23, 0.23), (0.3, 0.22), (0.4, 0.3)]


def assert_good(res, tol=GAP_TOL):
    assert res.joints is not None, res.message
    check_joints(M, res.joints)
    fit = res.fit
    assert fit.fits and fit.stable, fit.reasons
    for t in fit.tracks:
        assert abs(t.gap) <= tol
        assert abs(t.angle_error) <= math.radians(1.0)
    return fit


@pytest.mark.parametrize("D", ROUND)
def test_round_pipes(D):
    res = autofit(M, Pipe(diameter=D))
    fit = assert_good(res)
    assert {t.wall for t in fit.tracks} == {"lower"}
    q = res.joints.as_array()
    for side in ("left", "right"):
        edges = to_pipe(fit, hand_edges(q, side))
        # both running-surface edges on the wall: flat track tangent to the circle
        np.testing.assert_allclose(np.hypot(edges[:, 0], edges[:, 1]), D / 2, atol=1e-6)
    assert 0 < res.stance <= MAX_WALL_ANGLE + 1e-9
    # mirror-symmetric pose
    np.testing.assert_allclose(q[:3], q[3:], atol=1e-12)


@pytest.mark.parametrize("Wd,Hd", DUCTS)
def test_ducts(Wd, Hd):
    res = autofit(M, Pipe(shape="rectangular", width=Wd, height=Hd))
    fit = assert_good(res)
    q = res.joints.as_array()
    for side in ("left", "right"):
        edges = to_pipe(fit, hand_edges(q, side))
        np.testing.assert_allclose(edges[:, 1], -Hd / 2, atol=1e-9)  # flat on the floor
        assert np.all(np.abs(edges[:, 0]) <= Wd / 2 + 1e-12)


def test_widest_stance_keeps_the_margin_when_it_can():
    res = autofit(M, Pipe(diameter=0.3), margin=0.002)
    assert res.slack >= 0.002 - 1e-9
    assert res.fit.min_clearance >= 0.002 - 1e-9
    assert min(p.clearance for p in res.fit.self_clearance) >= 0.002 - 1e-9
    # no wider stance has that margin: scan the body height finely at θ + 0.01 rad
    R = 0.15
    d = math.sqrt(R**2 - (W / 2) ** 2) - HP
    th = res.stance + 0.01
    r_lo, r_hi = M.rho_range  # |q|² = d² + e² + 2 d e cos θ within the spread stops
    e_lo = -d * math.cos(th) + math.sqrt(max(r_lo**2 - (d * math.sin(th)) ** 2, 0.0))
    e_hi = -d * math.cos(th) + math.sqrt(r_hi**2 - (d * math.sin(th)) ** 2)
    e = np.linspace(e_lo, e_hi, 400)
    q = pose_family(M, Pipe(diameter=2 * R), "resting", np.full_like(e, th), e)
    batch = check_fit_batch(M, q, Pipe(diameter=2 * R))
    assert np.max(np.where(batch["fits"], slack(M, q, batch), -1.0)) < 0.002


def test_inclined_pipe_rests_like_a_horizontal_one():
    flat = autofit(M, Pipe(diameter=0.28))
    incl = autofit(M, Pipe(diameter=0.28, orientation="inclined", inclination=0.4))
    assert_good(incl)
    np.testing.assert_allclose(incl.joints.as_array(), flat.joints.as_array())


@pytest.mark.parametrize("D", [0.237, 0.25, 0.27])
def test_vertical_pipes_parallel_extension(D):
    res = autofit(M, Pipe(diameter=D, orientation="vertical"))
    fit = assert_good(res)
    assert {t.wall for t in fit.tracks} == {"left", "right"}
    E = 2 * math.sqrt((D / 2) ** 2 - (W / 2) ** 2)
    assert res.stance == pytest.approx(E)
    q = res.joints.as_array()
    edges = hand_edges(q, "left")
    np.testing.assert_allclose(edges[:, 0], E / 2, atol=1e-12)  # facing +y, at E/2
    np.testing.assert_allclose(edges[:, 1], [-W / 2, W / 2], atol=1e-12)


def test_vertical_duct():
    res = autofit(M, Pipe(shape="rectangular", width=0.24, height=0.3, orientation="vertical"))
    assert_good(res)
    assert res.stance == pytest.approx(0.24)


@pytest.mark.parametrize("D", [0.22, 0.29])
def test_vertical_pipe_out_of_range_explains(D):
    res = autofit(M, Pipe(diameter=D, orientation="vertical"))
    assert res.joints is None and res.fit is None
    assert "parallel extension" in res.message and "mm" in res.message


def test_too_small_round_pipe_explains():
    res = autofit(M, Pipe(diameter=0.2))
    assert res.joints is None
    assert res.message.startswith("no resting pose")


def test_arguments_and_dict():
    with pytest.raises(ValueError, match="margin"):
        autofit(M, Pipe(diameter=0.25), margin=-1)
    with pytest.raises(ValueError, match="mode"):
        autofit(M, Pipe(diameter=0.25, orientation="vertical"), mode="resting")
    d = autofit(M, Pipe(diameter=0.25)).to_dict()
    assert set(d["joints"]) == {
        "left_front_ring",
        "left_rear_ring",
        "left_arm",
        "right_front_ring",
        "right_rear_ring",
        "right_arm",
    }
    assert d["fits"] is True
