"""Tests of eqs 3.1–3.6 (body velocities) and eq. 3.3 (slip)."""

import math

import numpy as np
import pytest

from app.core.tracked.kinematics import BodyVelocities, body_velocities, track_slip
from app.core.tracked.params import TrackedParams

P8 = TrackedParams()
RK = 0.02794 * (1 - 0.011)  # r (1 - s) = 0.02763266 m/rad, by hand


def test_straight_motion():
    w = 4.0
    for beta in (0.0, 0.4, -1.2):
        bv = body_velocities(P8, w, w, beta)
        assert isinstance(bv, BodyVelocities)
        assert bv.beta_dot == 0.0
        assert bv.V_C == pytest.approx(RK * w, rel=1e-14)
        assert bv.V_C == pytest.approx(0.11053064, rel=1e-7)
        assert bv.x_dot == pytest.approx(RK * w * math.sin(beta), abs=1e-15)
        assert bv.y_dot == pytest.approx(RK * w * math.cos(beta), abs=1e-15)
        assert bv.z_dot == 0.0
        assert bv.V_F == pytest.approx(RK * w) and bv.V_G == pytest.approx(RK * w)


def test_turn_in_place():
    w = 2.5
    bv = body_velocities(P8, -w, w, 0.3)
    assert bv.V_C == pytest.approx(0.0, abs=1e-16)
    assert bv.beta_dot == pytest.approx(2 * RK * w / 0.12, rel=1e-14)
    # each track centre moves with its own track speed
    assert bv.V_F == pytest.approx(RK * w, rel=1e-14)
    assert bv.V_G == pytest.approx(RK * w, rel=1e-14)


def test_unequal_slip_and_track_centre_speeds_on_level_ground():
    p = TrackedParams(s1=0.02, s2=0.1)
    rng = np.random.default_rng(1)
    a1, a2 = rng.normal(size=(2, 20)) * 5
    beta = rng.uniform(-3, 3, 20)
    bv = body_velocities(p, a1, a2, beta, 0.0)
    v1, v2 = p.r * 0.98 * a1, p.r * 0.9 * a2
    np.testing.assert_allclose(bv.beta_dot, (v2 - v1) / p.H, rtol=1e-13)
    np.testing.assert_allclose(bv.V_C, np.abs(v1 + v2) / 2, rtol=1e-12, atol=1e-15)
    # eq. 3.4-3.6 with offsets ±H/2: V_F = |v1|, V_G = |v2|
    np.testing.assert_allclose(bv.V_F, np.abs(v1), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(bv.V_G, np.abs(v2), rtol=1e-12, atol=1e-15)


def test_printed_slope_form_track_centres():
    p = TrackedParams(s1=0.02, s2=0.05)
    a1, a2, beta, gamma = 3.0, 5.0, 0.7, 0.4
    bv = body_velocities(p, a1, a2, beta, gamma)
    v1, v2 = p.r * 0.98 * a1, p.r * 0.95 * a2
    V, bd = (v1 + v2) / 2, (v2 - v1) / p.H
    sb, cb, sg, cg = math.sin(beta), math.cos(beta), math.sin(gamma), math.cos(gamma)
    # eq. 3.5 as printed: x_F = x_C - H/2 bd sin b, y_F = y_C - H/2 bd cos b, z_F = z_C
    vf2 = (V * sb - p.H / 2 * bd * sb) ** 2 + (V * cb * cg - p.H / 2 * bd * cb) ** 2 + (V * sg) ** 2
    vg2 = (V * sb + p.H / 2 * bd * sb) ** 2 + (V * cb * cg + p.H / 2 * bd * cb) ** 2 + (V * sg) ** 2
    assert bv.V_F == pytest.approx(math.sqrt(vf2), rel=1e-14)
    assert bv.V_G == pytest.approx(math.sqrt(vg2), rel=1e-14)
    # ... which is not the track speed on a slope (printed form)
    assert bv.V_F != pytest.approx(v1, rel=1e-3)
    bc = body_velocities(p, a1, a2, beta, gamma, slope_form="corrected")
    assert bc.V_F == pytest.approx(v1, rel=1e-14)
    assert bc.V_G == pytest.approx(v2, rel=1e-14)
    assert bc.V_C == pytest.approx(V, rel=1e-14)


def test_printed_vs_corrected_slope_form():
    w = 3.0
    V = RK * w
    beta, gamma = math.pi / 2, math.pi / 6
    pr = body_velocities(P8, w, w, beta, gamma)
    co = body_velocities(P8, w, w, beta, gamma, slope_form="corrected")
    # printed eq. 3.2: z = V sin(g) although the robot drives along the contour line
    assert pr.z_dot == pytest.approx(V / 2, rel=1e-14)
    assert pr.x_dot == pytest.approx(V, rel=1e-14)
    assert pr.V_C == pytest.approx(V * math.sqrt(1.25), rel=1e-14)  # 1.118 V, not V
    assert co.z_dot == pytest.approx(0.0, abs=1e-16)
    assert co.x_dot == pytest.approx(V, rel=1e-14)
    assert co.V_C == pytest.approx(V, rel=1e-14)
    # heading straight up the slope (beta = 0) both forms agree
    for form in ("printed", "corrected"):
        b0 = body_velocities(P8, w, w, 0.0, gamma, slope_form=form)
        assert b0.y_dot == pytest.approx(V * math.cos(gamma), rel=1e-14)
        assert b0.z_dot == pytest.approx(V * math.sin(gamma), rel=1e-14)
        assert b0.V_C == pytest.approx(V, rel=1e-14)
    # general corrected form
    beta = 0.6
    co = body_velocities(P8, w, w, beta, gamma, slope_form="corrected")
    assert co.z_dot == pytest.approx(V * math.cos(beta) * math.sin(gamma), rel=1e-14)
    assert co.y_dot == pytest.approx(V * math.cos(beta) * math.cos(gamma), rel=1e-14)


def test_gamma_default_and_broadcasting():
    p = TrackedParams(gamma=0.3)
    assert body_velocities(p, 2.0, 2.0, 0.0).z_dot == pytest.approx(RK * 2 * math.sin(0.3))
    a = np.linspace(1, 3, 3)[:, None]
    beta = np.linspace(-1, 1, 4)
    bv = body_velocities(p, a, 2 * a, beta)
    for field in ("x_dot", "y_dot", "z_dot", "beta_dot", "V_C", "V_F", "V_G"):
        assert getattr(bv, field).shape == (3, 4), field
    single = body_velocities(p, 2.0, 4.0, 0.0 + beta[2])
    assert bv.V_F[1, 2] == pytest.approx(float(single.V_F), rel=1e-15)


def test_invalid_slope_form():
    with pytest.raises(ValueError):
        body_velocities(P8, 1.0, 1.0, 0.0, slope_form="flat")


def test_track_slip_formula():
    assert track_slip(5, 0.02, 10.0) == pytest.approx(4 * 0.02 / 10.0, rel=1e-15)
    assert track_slip(1, 0.5, 2.0) == 0.0
    assert track_slip(np.int64(3), 1, 4) == pytest.approx(0.5)
    assert track_slip(3.0, 1, 4) == pytest.approx(0.5)  # integral float accepted
    assert isinstance(track_slip(2, 1, 4), float)


@pytest.mark.parametrize(
    ("n", "dL", "L"),
    [
        (0, 0.1, 1.0),
        (-2, 0.1, 1.0),
        (2.5, 0.1, 1.0),
        (True, 0.1, 1.0),
        ("3", 0.1, 1.0),
        (3, -0.1, 1.0),
        (3, 0.1, 0.0),
        (3, 0.1, -1.0),
        (3, math.nan, 1.0),
        (3, 0.1, math.inf),
        (11, 0.1, 1.0),  # s = 1
        (30, 0.1, 1.0),  # s > 1
    ],
)
def test_track_slip_invalid(n, dL, L):
    with pytest.raises(ValueError):
        track_slip(n, dL, L)
