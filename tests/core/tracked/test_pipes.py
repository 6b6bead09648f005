"""Pipe and elbow models, frames, wall distances and meshes."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from app.core.tracked.pipes import (
    SURFACES,
    Elbow,
    Pipe,
    check_pipe_for_track,
    elbow_centreline,
    elbow_clearance,
    elbow_local,
    elbow_mesh,
    pipe_frame,
    pipe_mesh,
    point_clearance,
)


def test_valid_pipes_and_defaults():
    p = Pipe(diameter=0.25)
    assert p.shape == "circular" and p.orientation == "horizontal" and p.surface == "steel"
    assert p.half_extents == (0.125, 0.125) and p.default_mode == "resting"
    d = Pipe(
        shape="rectangular", width=0.3, height=0.2, orientation="vertical", surface="concrete_wet"
    )
    assert d.half_extents == (0.15, 0.1) and d.default_mode == "pressing"
    assert Pipe(diameter=0.3, orientation="inclined", inclination=0.3).gamma == 0.3
    for base in ("steel", "pvc", "concrete"):
        assert {base, f"{base}_wet", f"{base}_oily"} <= set(SURFACES)


@pytest.mark.parametrize(
    "kw,field",
    [
        ({"shape": "circular"}, "diameter"),
        ({"diameter": 0.25, "width": 0.3}, "width"),
        ({"shape": "rectangular", "width": 0.3}, "height"),
        ({"shape": "rectangular", "width": 0.3, "height": 0.2, "diameter": 0.2}, "diameter"),
        ({"diameter": 0.0}, "diameter"),
        ({"diameter": -0.2}, "diameter"),
        ({"diameter": float("nan")}, "diameter"),
        ({"diameter": 0.07}, "diameter"),  # smaller than a Microtrac section (Ø78.1 mm)
        ({"shape": "rectangular", "width": 0.04, "height": 0.3}, "width"),
        ({"diameter": 0.25, "inclination": 0.2}, "inclination"),
        ({"diameter": 0.25, "orientation": "inclined", "inclination": 2.0}, "inclination"),
        ({"diameter": 0.25, "surface": "ice"}, "surface"),
        ({"diameter": 0.25, "colour": "red"}, "colour"),
    ],
)
def test_non_physical_pipes_name_the_field(kw, field):
    with pytest.raises(ValidationError, match=field):
        Pipe(**kw)


def test_pipe_smaller_than_custom_track():
    with pytest.raises(ValueError, match="width"):
        check_pipe_for_track(Pipe(shape="rectangular", width=0.06, height=0.3), 0.07, 0.08)


def test_pipe_frames():
    np.testing.assert_allclose(pipe_frame(Pipe(diameter=0.25)), np.eye(4))
    g = math.radians(30)
    T = pipe_frame(Pipe(diameter=0.25, orientation="inclined", inclination=g))
    np.testing.assert_allclose(T[:3, 0], [math.cos(g), 0, math.sin(g)], atol=1e-15)
    np.testing.assert_allclose(T[:3, 2], [-math.sin(g), 0, math.cos(g)], atol=1e-15)
    T = pipe_frame(Pipe(diameter=0.25, orientation="vertical"))
    np.testing.assert_allclose(T[:3, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(np.cross(T[:3, 0], T[:3, 1]), T[:3, 2], atol=1e-15)


def test_point_clearance_by_hand():
    c = point_clearance(Pipe(diameter=0.25), np.array([[0.03, -0.1], [0.0, 0.13]]))
    np.testing.assert_allclose(c, [0.125 - math.hypot(0.03, 0.1), -0.005])
    d = Pipe(shape="rectangular", width=0.3, height=0.2)
    c = point_clearance(d, np.array([[0.1, -0.08], [-0.149, 0.0], [0.0, 0.11]]))
    np.testing.assert_allclose(c, [0.02, 0.001, -0.01])


def test_elbow_validation():
    with pytest.raises(ValidationError, match="bend_radius"):
        Elbow(pipe=Pipe(diameter=0.25), bend_radius=0.12)
    d = Pipe(shape="rectangular", width=0.4, height=0.2)
    Elbow(pipe=d, bend_radius=0.15, plane="vertical")  # height/2 = 0.1 in the vertical plane
    with pytest.raises(ValidationError, match="bend_radius"):
        Elbow(pipe=d, bend_radius=0.15, plane="horizontal")  # width/2 = 0.2
    with pytest.raises(ValidationError, match="plane"):
        Elbow(pipe=d, bend_radius=0.5, plane="diagonal")


def test_elbow_local_coordinates_by_hand():
    Rb, a = 0.5, math.pi / 4
    # horizontal plane: centre of the bend at (0, Rb, 0), turning towards +y
    c = np.array([Rb * math.sin(a), Rb * (1 - math.cos(a)), 0.0])
    outward = np.array([math.sin(a), -math.cos(a), 0.0])
    p = np.stack(
        [c, c + 0.1 * outward, c + [0, 0, 0.05], [-0.2, 0.03, 0.01], [Rb + 0.01, Rb + 0.2, 0.03]]
    )
    y, z, s = elbow_local(p, Rb, "horizontal")
    np.testing.assert_allclose(y, [0, -0.1, 0, 0.03, -0.01], atol=1e-12)
    np.testing.assert_allclose(z, [0, 0, 0.05, 0.01, 0.03], atol=1e-12)
    np.testing.assert_allclose(s, [Rb * a] * 3 + [-0.2, Rb * math.pi / 2 + 0.2], atol=1e-12)
    # vertical plane: centre at (0, 0, Rb), turning up; the robot's up points to the centre
    c = np.array([Rb * math.sin(a), 0.02, Rb * (1 - math.cos(a))])
    up = np.array([-math.sin(a), 0.0, math.cos(a)])
    y, z, s = elbow_local(np.stack([c, c + 0.05 * up]), Rb, "vertical")
    np.testing.assert_allclose(y, [0.02, 0.02], atol=1e-12)
    np.testing.assert_allclose(z, [0.0, 0.05], atol=1e-12)


def test_chord_end_is_outside_by_the_sagitta():
    """A straight segment tangent to the centreline at 45°: its ends are further from the
    bend centre, sqrt(Rb² + a²), so their inward coordinate is Rb − sqrt(Rb² + a²)."""
    Rb, a, h = 0.4, 0.085, 0.1
    p, t, left, up = elbow_centreline(np.array([Rb * math.pi / 4]), Rb, "horizontal")
    end = p[0] + a * t[0] - h * left[0]  # 0.1 m towards the outer wall
    y, z, s = elbow_local(end[None], Rb, "horizontal")
    assert y[0] == pytest.approx(Rb - math.hypot(Rb + h, a), abs=1e-12)
    cl, *_ = elbow_clearance(Pipe(diameter=0.25), end[None], Rb, "horizontal")
    assert cl[0] == pytest.approx(0.125 - (math.hypot(Rb + h, a) - Rb), abs=1e-12)


def test_centreline_frames_are_orthonormal_and_continuous():
    for plane in ("horizontal", "vertical"):
        s = np.linspace(-0.3, 0.5 * math.pi / 2 + 0.3, 200)
        p, t, left, up = elbow_centreline(s, 0.5, plane)
        for u, v in ((t, left), (t, up), (left, up)):
            np.testing.assert_allclose((u * v).sum(-1), 0, atol=1e-12)
        np.testing.assert_allclose(np.cross(t, left), up, atol=1e-12)
        step = np.linalg.norm(np.diff(p, axis=0), axis=-1)
        np.testing.assert_allclose(step, np.diff(s), rtol=1e-3)  # unit speed
        y, z, ss = elbow_local(p, 0.5, plane)
        np.testing.assert_allclose(np.stack([y, z]), 0, atol=1e-12)
        np.testing.assert_allclose(ss, s, atol=1e-12)


def test_meshes():
    m = pipe_mesh(Pipe(diameter=0.25), length=1.0, sections=64, wall=0.004)
    np.testing.assert_allclose(m.bounds, [[-0.5, -0.129, -0.129], [0.5, 0.129, 0.129]], atol=1e-12)
    m = pipe_mesh(Pipe(shape="rectangular", width=0.3, height=0.2, orientation="vertical"), 2.0)
    np.testing.assert_allclose(m.bounds[:, 2], [-1.0, 1.0], atol=1e-12)
    assert m.bounds[1, 1] == pytest.approx(0.154)
    Rb = 0.5
    m = elbow_mesh(Pipe(diameter=0.25), Rb, "horizontal", straight=0.3, wall=0.004)
    assert m.bounds[0, 0] == pytest.approx(-0.3)
    assert m.bounds[1, 0] == pytest.approx(Rb + 0.129, abs=1e-9)
    assert m.bounds[1, 1] == pytest.approx(Rb + 0.3, abs=1e-9)
    with pytest.raises(ValidationError):
        elbow_mesh(Pipe(diameter=0.25), 0.1)
