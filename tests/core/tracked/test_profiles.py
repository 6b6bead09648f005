"""Motion profiles: closed-form trapezoids and the inverse of eq. 3.2."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from app.core.tracked.kinematics import body_velocities
from app.core.tracked.params import TrackedParams
from app.core.tracked.profiles import (
    ArcProfile,
    Profile,
    StraightProfile,
    TurnProfile,
    profile_duration,
    profile_ground_motion,
    profile_knots,
    profile_track_motion,
)

P = TrackedParams()
RHO = P.r * (1 - P.s1)  # s1 = s2 in the section-8 data


def _trapz(y, t):
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])


def test_trapezoid_duration_and_distance():
    prof = StraightProfile(distance=1.0, v_max=0.1, a_max=0.2)
    # |D|/v + v/a
    assert profile_duration(prof) == pytest.approx(1.0 / 0.1 + 0.1 / 0.2)
    t1, T = 0.1 / 0.2, 10.5
    assert profile_knots(prof) == pytest.approx((0.0, t1, T - t1, T))
    t = np.array([0.0, 0.25, t1, 5.0, T - 0.25, T, T + 3])
    g = profile_ground_motion(prof, P.H, t)
    S_expected = [
        0.0,
        0.5 * 0.2 * 0.25**2,
        0.5 * 0.1**2 / 0.2,
        0.025 + 0.1 * (5.0 - t1),
        1.0 - 0.5 * 0.2 * 0.25**2,
        1.0,
        1.0,
    ]
    np.testing.assert_allclose(g.S, S_expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(g.V, [0, 0.05, 0.1, 0.1, 0.05, 0, 0], atol=1e-14)
    np.testing.assert_allclose(g.A, [0.2, 0.2, 0, 0, -0.2, 0, 0], atol=1e-14)
    np.testing.assert_array_equal(g.B, 0.0)


def test_triangular_when_distance_is_short():
    D, v, a = 0.02, 0.1, 0.2  # v²/a = 0.05 > D: v_max is never reached
    prof = StraightProfile(distance=D, v_max=v, a_max=a)
    T = 2 * math.sqrt(D / a)
    assert profile_duration(prof) == pytest.approx(T)
    assert profile_knots(prof) == pytest.approx((0.0, T / 2, T))
    t = np.linspace(0, T, 2001)
    g = profile_ground_motion(prof, P.H, t)
    assert g.V.max() == pytest.approx(math.sqrt(D * a), rel=1e-6)
    assert g.S[-1] == pytest.approx(D)
    np.testing.assert_allclose(_trapz(g.V, t)[-1], D, rtol=1e-6)


def test_negative_and_zero_distance():
    fwd = StraightProfile(distance=0.7, v_max=0.2, a_max=0.5)
    back = StraightProfile(distance=-0.7, v_max=0.2, a_max=0.5)
    t = np.linspace(0, profile_duration(fwd), 101)
    assert profile_duration(back) == profile_duration(fwd)
    np.testing.assert_allclose(
        profile_track_motion(P, back, t).alpha, -profile_track_motion(P, fwd, t).alpha
    )
    zero = StraightProfile(distance=0.0)
    assert profile_duration(zero) == 0.0
    tm = profile_track_motion(P, zero, np.array([0.0, 1.0]))
    assert not tm.alpha.any() and not tm.alpha_dot.any() and not tm.alpha_ddot.any()


def test_straight_track_motion_inverts_eq_3_2():
    p = P.model_copy(update={"s1": 0.02, "s2": 0.05})  # unequal slip
    prof = StraightProfile(distance=0.5, v_max=0.1, a_max=0.3)
    t = np.linspace(0, profile_duration(prof), 501)
    tm = profile_track_motion(p, prof, t)
    assert tm.alpha.shape == tm.alpha_dot.shape == tm.alpha_ddot.shape == (501, 2)
    bv = body_velocities(p, tm.alpha_dot[:, 0], tm.alpha_dot[:, 1], 0.0)
    g = profile_ground_motion(prof, p.H, t)
    np.testing.assert_allclose(bv.y_dot, g.V, atol=1e-15)
    np.testing.assert_allclose(bv.beta_dot, 0.0, atol=1e-15)
    # sprocket angle = ground distance / (r (1 - s))
    assert tm.alpha[-1, 0] == pytest.approx(0.5 / (p.r * (1 - 0.02)))
    assert tm.alpha[-1, 1] == pytest.approx(0.5 / (p.r * (1 - 0.05)))


def test_turn_in_place():
    angle, w, al = -2.0, 0.8, 2.0  # a trapezoid in β: 2.0 ≥ w²/al
    prof = TurnProfile(angle=angle, omega_max=w, alpha_max=al)
    T = abs(angle) / w + w / al
    assert profile_duration(prof) == pytest.approx(T)
    t = np.linspace(0, T, 4001)
    tm = profile_track_motion(P, prof, t)
    bv = body_velocities(P, tm.alpha_dot[:, 0], tm.alpha_dot[:, 1], 0.3)
    np.testing.assert_allclose(bv.V_C, 0.0, atol=1e-15)  # C stays put
    np.testing.assert_allclose(tm.alpha_dot[:, 0], -tm.alpha_dot[:, 1])
    assert np.abs(bv.beta_dot).max() == pytest.approx(w)
    # β from eq. 3.2 applied to the sprocket angles, and from integrating β̇
    beta_end = (RHO * tm.alpha[-1, 1] - RHO * tm.alpha[-1, 0]) / P.H
    assert beta_end == pytest.approx(angle)
    assert _trapz(bv.beta_dot, t)[-1] == pytest.approx(angle, rel=1e-6)
    # track ground speeds ∓ H β̇ / 2
    assert np.abs(RHO * tm.alpha_dot).max() == pytest.approx(P.H * w / 2)


@pytest.mark.parametrize("radius", [0.4, -0.4, 0.06, -2.0])
@pytest.mark.parametrize("angle", [1.2, -0.5])
def test_arc_radius_and_heading(radius, angle):
    prof = ArcProfile(radius=radius, angle=angle, v_max=0.1, a_max=0.2)
    L = abs(radius * angle)
    T = L / 0.1 + 0.1 / 0.2 if L * 0.2 >= 0.01 else 2 * math.sqrt(L / 0.2)
    assert profile_duration(prof) == pytest.approx(T)
    t = np.linspace(0, T, 3001)
    tm = profile_track_motion(P, prof, t)
    bv = body_velocities(P, tm.alpha_dot[:, 0], tm.alpha_dot[:, 1], 0.0)
    V = (RHO * tm.alpha_dot[:, 0] + RHO * tm.alpha_dot[:, 1]) / 2
    moving = np.abs(V) > 1e-6
    np.testing.assert_allclose(V[moving] / bv.beta_dot[moving], radius, rtol=1e-12)
    assert np.sign(V[moving]).tolist() == [math.copysign(1, angle)] * int(moving.sum())
    beta_end = (RHO * tm.alpha[-1, 1] - RHO * tm.alpha[-1, 0]) / P.H
    assert beta_end == pytest.approx(angle * math.copysign(1, radius))
    path = _trapz(np.abs(V), t)[-1]
    assert path == pytest.approx(L, rel=1e-5)
    # positive radius: track 2 is the outer track when driving forwards
    outer = 1 if radius > 0 else 0
    if angle > 0:
        assert np.all(np.abs(tm.alpha_dot[:, outer]) >= np.abs(tm.alpha_dot[:, 1 - outer]))


def test_arc_radius_limits():
    pivot = ArcProfile(radius=P.H / 2, angle=1.0)  # inner track at rest
    t = np.linspace(0, profile_duration(pivot), 101)
    tm = profile_track_motion(P, pivot, t)
    np.testing.assert_allclose(tm.alpha_dot[:, 0], 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="H/2"):
        profile_track_motion(P, ArcProfile(radius=-0.05, angle=1.0), t)
    with pytest.raises(ValidationError, match="turn"):
        ArcProfile(radius=0.0, angle=1.0)


def test_accelerations_are_derivatives_of_speeds():
    prof = ArcProfile(radius=0.3, angle=2.0, v_max=0.15, a_max=0.4)
    t = np.linspace(0, profile_duration(prof), 20001)
    tm = profile_track_motion(P, prof, t)
    dt = t[1] - t[0]
    knots = np.array(profile_knots(prof))
    away = np.min(np.abs(t[1:-1, None] - knots[None, :]), axis=1) > 2 * dt
    fd = (tm.alpha_dot[2:] - tm.alpha_dot[:-2]) / (2 * dt)
    np.testing.assert_allclose(fd[away], tm.alpha_ddot[1:-1][away], rtol=1e-6, atol=1e-9)
    fd = (tm.alpha[2:] - tm.alpha[:-2]) / (2 * dt)
    np.testing.assert_allclose(fd[away], tm.alpha_dot[1:-1][away], rtol=1e-6, atol=1e-9)


def test_discriminated_union():
    ta = TypeAdapter(Profile)
    assert isinstance(ta.validate_python({"kind": "turn", "angle": 1.0}), TurnProfile)
    arc = ta.validate_json('{"kind": "arc", "radius": -1.5, "angle": 0.3}')
    assert isinstance(arc, ArcProfile) and arc.radius == -1.5
    with pytest.raises(ValidationError):
        ta.validate_python({"kind": "spiral"})
    with pytest.raises(ValidationError):
        ta.validate_python({"distance": 1.0})  # no kind


@pytest.mark.parametrize(
    ("cls", "kwargs"),
    [
        (StraightProfile, {"v_max": 0.0}),
        (StraightProfile, {"a_max": -1.0}),
        (StraightProfile, {"distance": float("inf")}),
        (StraightProfile, {"distance": float("nan")}),
        (StraightProfile, {"speed": 1.0}),
        (TurnProfile, {"omega_max": 0.0}),
        (TurnProfile, {"alpha_max": float("inf")}),
        (TurnProfile, {"angle": 1e9}),
        (ArcProfile, {"v_max": -0.1}),
        (ArcProfile, {"radius": float("nan")}),
    ],
)
def test_profile_bounds(cls, kwargs):
    with pytest.raises(ValidationError):
        cls(**kwargs)


def test_non_finite_times_rejected():
    with pytest.raises(ValueError, match="finite"):
        profile_track_motion(P, StraightProfile(), np.array([0.0, np.nan]))


def test_schema_units():
    for cls in (StraightProfile, TurnProfile, ArcProfile):
        props = cls.model_json_schema()["properties"]
        for name, prop in props.items():
            if name != "kind":
                assert "unit" in prop and prop.get("description"), (cls, name)
