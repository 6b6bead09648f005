"""The rolling quadrupeds as a GLB scene (app/core/rolling/meshes.py), read back with trimesh
and checked by hand against the core's geometry."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

from app.core.rolling.design import RollingDesign, get_preset  # noqa: E402
from app.core.rolling.mass import mass_properties, shell_half_mass_centres  # noqa: E402
from app.core.rolling.meshes import (  # noqa: E402
    LINK_RADIUS,
    leg_node_names,
    rolling_scene,
    scene_glb,
    shell_half,
)

TOL = 1e-6  # float32 vertices in the GLB (about 1e-8 m at 0.1 m) and round-off


def _load(design: RollingDesign) -> trimesh.Scene:
    data = scene_glb(design)
    assert data[:4] == b"glTF"
    return trimesh.load(io.BytesIO(data), file_type="glb")


def _world(scene: trimesh.Scene, node: str) -> np.ndarray:
    """The node's vertices in the scene frame (its transform applied)."""
    transform, geom = scene.graph[node]
    return trimesh.transform_points(scene.geometry[geom].vertices, transform)


def _shell_vertices(scene: trimesh.Scene) -> np.ndarray:
    return np.concatenate([_world(scene, "shell_lower"), _world(scene, "shell_upper")])


def _with(design: RollingDesign, **changes) -> RollingDesign:
    data = design.model_dump()
    for key, value in changes.items():
        if key.startswith("shell_"):
            data["shell"][key.removeprefix("shell_")] = value
        else:
            data[key] = value
    return RollingDesign.model_validate(data)


def _nearest(points: np.ndarray, p) -> float:
    return float(np.min(np.linalg.norm(points - np.asarray(p, dtype=float), axis=1)))


def test_node_names():
    sqr = get_preset("sqr-default")
    names = set(_load(sqr).graph.nodes_geometry)
    legs = ("front-left", "front-right", "rear-left", "rear-right")
    expected = {"shell_lower", "shell_upper", "cm"}
    expected |= {f"leg_{n}_{part}" for n in legs for part in ("thigh", "shank", "foot")}
    assert names == expected
    assert set(_load(get_preset("cqr-default")).graph.nodes_geometry) == expected

    # the prototype's pendulums have no link 2: no shank node
    proto = set(_load(get_preset("sqr-prototype")).graph.nodes_geometry)
    assert "leg_pendulum-1_thigh" in proto and "leg_pendulum-1_foot" in proto
    assert not any(n.endswith("_shank") for n in proto)

    # legs given by their mass centres: one sphere each; odd and repeated names made safe
    masses = RollingDesign(leg_masses=[{"mass": 0.1, "position": (0.0, 0.0, -0.05)}] * 4)
    assert {f"leg_{i}_mass" for i in (1, 2, 3, 4)} <= set(_load(masses).graph.nodes_geometry)
    data = sqr.model_dump()
    data["legs"][1]["name"] = data["legs"][0]["name"] = "front leg/1"
    assert leg_node_names(RollingDesign.model_validate(data))[:2] == [
        "front_leg_1",
        "front_leg_1_2",
    ]


def test_shell_halves_are_closed_thick_shells():
    for preset in ("sqr-default", "cqr-default"):
        d = get_preset(preset)
        for half in ("lower", "upper"):
            mesh = shell_half(d, half)
            assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
        s = d.shell
        if d.family == "sqr":  # 2/3 π (R1³ − R2³)
            exact = 2 / 3 * math.pi * (s.R1**3 - s.R2**3)
        else:  # π/2 (R1² − R2²) L
            exact = math.pi / 2 * (s.R1**2 - s.R2**2) * s.length
        assert shell_half(d).volume == pytest.approx(exact, rel=0.01)


def test_closed_sqr_shell_is_the_sphere_of_radius_R1_resting_on_the_ground():
    d = get_preset("sqr-default")
    R1 = d.shell.R1
    v = _shell_vertices(_load(d))
    lo, hi = v.min(axis=0), v.max(axis=0)
    # by hand: the sphere of radius R1 centred at (0, 0, R1): box [−R1, R1]² × [0, 2 R1]
    np.testing.assert_allclose(lo, [-R1, -R1, 0.0], atol=TOL)
    np.testing.assert_allclose(hi, [R1, R1, 2 * R1], atol=TOL)
    r = np.linalg.norm(v - [0.0, 0.0, R1], axis=1)
    assert r.max() == pytest.approx(R1, abs=TOL)  # outer surface on the sphere
    assert r.min() == pytest.approx(d.shell.R2, abs=TOL)  # inner surface at R2
    # every vertex on one of the two spheres or on the rim (z = R1)
    on_sphere = (np.abs(r - R1) < TOL) | (np.abs(r - d.shell.R2) < TOL)
    assert np.all(on_sphere | (np.abs(v[:, 2] - R1) < TOL))


def test_closed_cqr_shell_is_the_cylinder_R1_by_length():
    d = get_preset("cqr-default")
    R1, L = d.shell.R1, d.shell.length
    v = _shell_vertices(_load(d))
    np.testing.assert_allclose(v.min(axis=0), [-R1, -L / 2, 0.0], atol=TOL)
    np.testing.assert_allclose(v.max(axis=0), [R1, L / 2, 2 * R1], atol=TOL)
    radial = np.hypot(v[:, 0], v[:, 2] - R1)  # distance from the rolling axis (along y)
    assert radial.max() == pytest.approx(R1, abs=TOL)
    assert radial.min() == pytest.approx(d.shell.R2, abs=TOL)


def test_every_node_is_placed_at_the_shell_centre_height():
    d = get_preset("sqr-default")
    scene = _load(d)
    for node in scene.graph.nodes_geometry:
        transform, _ = scene.graph[node]
        np.testing.assert_allclose(transform[:3, 3], [0.0, 0.0, d.shell.R1], atol=TOL)
        if node != "shell_upper":
            np.testing.assert_allclose(transform[:3, :3], np.eye(3), atol=TOL)


@pytest.mark.parametrize("preset,state", [("sqr-default", "closed"), ("cqr-default", "open")])
def test_leg_links_end_at_the_core_joint_positions(preset, state):
    d = _with(get_preset(preset), state=state)
    scene = _load(d)
    centre = np.array([0.0, 0.0, d.shell.R1])
    joints = d.joint_positions() + centre  # (4, 3, 3) hip, knee, foot in the scene frame
    for name, (hip, knee, foot) in zip(leg_node_names(d), joints, strict=True):
        for part, a, b in (("thigh", hip, knee), ("shank", knee, foot)):
            v = _world(scene, f"leg_{name}_{part}")
            axis = b - a
            length = float(np.linalg.norm(axis))
            u = axis / length
            t = (v - a) @ u
            perp = np.linalg.norm((v - a) - np.outer(t, u), axis=1)
            # a cylinder of the link radius whose end faces are centred on the joints
            assert t.min() == pytest.approx(0.0, abs=TOL)
            assert t.max() == pytest.approx(length, abs=TOL)
            assert perp.max() == pytest.approx(LINK_RADIUS, abs=TOL)
            for end, where in ((0.0, a), (length, b)):
                cap = v[np.abs(t - end) < TOL]
                np.testing.assert_allclose(cap.mean(axis=0), where, atol=TOL)
        # the end weight's ball is centred on the foot
        ball = _world(scene, f"leg_{name}_foot")
        np.testing.assert_allclose(ball.mean(axis=0), foot, atol=TOL)
    # the cm marker is the legs' mass centre (eq. 26)
    cm = _world(scene, "cm").mean(axis=0)
    np.testing.assert_allclose(cm, mass_properties(d).mc + centre, atol=TOL)


def test_thigh_by_hand():
    # front-left leg of the sqr-default, closed: hip (0.03, 0.04, −0.02), q_h = 30°, l1 = 0.07
    d = get_preset("sqr-default")
    v = _world(_load(d), "leg_front-left_thigh")
    R1, s, c = 0.12, math.sin(math.radians(30)), math.cos(math.radians(30))
    hip = np.array([0.03, 0.04, -0.02 + R1])
    knee = hip + 0.07 * np.array([s, 0.0, -c])
    u = (knee - hip) / 0.07
    t = (v - hip) @ u
    for end, where in ((0.0, hip), (0.07, knee)):
        face = v[np.abs(t - end) < TOL]  # the end face: a ring of the link radius round it
        assert len(face) >= 8
        np.testing.assert_allclose(face.mean(axis=0), where, atol=TOL)
        np.testing.assert_allclose(
            np.linalg.norm(face - where, axis=1).max(), LINK_RADIUS, atol=TOL
        )


def test_opening_turns_the_upper_half_about_the_hinge_line():
    closed = get_preset("sqr-default")
    R1 = closed.shell.R1
    for delta in (math.radians(90.0), math.radians(60.0)):
        opened = _with(closed, state="open", shell_open_angle=delta)
        before, after = _load(closed), _load(opened)
        up0, up1 = _world(before, "shell_upper"), _world(after, "shell_upper")
        # by hand: the top pole (0, 0, 2 R1) relative to the hinge (−R1, ·, R1) is (R1, 0, R1);
        # turned about −y by δ (front edge up): (R1 cos δ − R1 sin δ, 0, R1 sin δ + R1 cos δ)
        c, s = math.cos(delta), math.sin(delta)
        assert _nearest(up0, (0.0, 0.0, 2 * R1)) < TOL
        pole = (-R1 + R1 * c - R1 * s, 0.0, R1 + R1 * s + R1 * c)
        assert _nearest(up1, pole) < TOL
        # the front rim point (R1, 0, R1): relative (2 R1, 0, 0) → (2 R1 cos δ, 0, 2 R1 sin δ)
        assert _nearest(up1, (-R1 + 2 * R1 * c, 0.0, R1 + 2 * R1 * s)) < TOL
        # every vertex: the rigid turn about the hinge line; the hinge line itself stays
        h = np.array([-R1, 0.0, R1])
        rot = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
        np.testing.assert_allclose(up1, (up0 - h) @ rot.T + h, atol=TOL)
        assert _nearest(up1, (-R1, R1 * 0.0, R1)) < TOL
        # the lower half does not move
        np.testing.assert_allclose(
            _world(after, "shell_lower"), _world(before, "shell_lower"), atol=TOL
        )
    # δ = 90°: the pole is behind the hinge, the front edge straight above it
    opened = _with(closed, state="open", shell_open_angle=math.pi / 2)
    up = _world(_load(opened), "shell_upper")
    assert _nearest(up, (-2 * R1, 0.0, 2 * R1)) < TOL
    assert _nearest(up, (-R1, 0.0, 3 * R1)) < TOL


def test_lid_mass_centre_matches_the_mass_model():
    # the meshes' volume centres are the thick halves' mass centres of mass.py (tessellation)
    for preset in ("sqr-default", "cqr-default"):
        d = _with(get_preset(preset), state="open")
        scene = rolling_scene(d)
        expected = shell_half_mass_centres(d) + [0.0, 0.0, d.shell.R1]
        for i, node in enumerate(("shell_lower", "shell_upper")):
            transform, geom = scene.graph[node]
            centre = trimesh.transform_points([scene.geometry[geom].center_mass], transform)[0]
            np.testing.assert_allclose(centre, expected[i], atol=2e-4)


def test_closed_state_ignores_the_open_angle():
    d = get_preset("sqr-default")
    assert d.state == "closed" and d.shell.open_angle > 0
    transform, _ = _load(d).graph["shell_upper"]
    np.testing.assert_allclose(transform[:3, :3], np.eye(3), atol=TOL)


def test_bad_link_radius():
    with pytest.raises(ValueError, match="link_radius"):
        rolling_scene(get_preset("sqr-default"), link_radius=0.0)
