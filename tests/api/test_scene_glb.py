"""GET /api/designs/{id}/scene.glb: the design's 3D scene as a GLB download."""

from __future__ import annotations

import io

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

from app.core.designs import Design  # noqa: E402
from app.core.rolling.meshes import scene_glb  # noqa: E402
from app.core.tracked.export import robot_glb  # noqa: E402


def _scene(response) -> trimesh.Scene:
    assert response.content[:4] == b"glTF"
    return trimesh.load(io.BytesIO(response.content), file_type="glb")


def test_tracked_design_scene_is_the_robot_in_its_pipe(client):
    d = client.post("/api/designs", json={"name": "Pipe robot", "family": "tracked"}).json()
    r = client.get(f"/api/designs/{d['id']}/scene.glb")
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "model/gltf-binary"
    assert r.headers["content-disposition"].startswith('attachment; filename="Pipe-robot.glb"')
    scene = _scene(r)
    nodes = set(scene.graph.nodes_geometry)
    assert {"pipe", "body", "left_track", "right_track", "left_front_ring"} <= nodes
    # the same scene as robot_glb of the design's mechanism and joints placed in its pipe
    t = Design.model_validate(d).tracked
    direct = trimesh.load(io.BytesIO(robot_glb(t.mechanism, t.joints, t.pipe)), file_type="glb")
    assert nodes == set(direct.graph.nodes_geometry)
    np.testing.assert_allclose(scene.bounds, direct.bounds, atol=1e-7)
    # Placed in its pipe (axis x): the pipe's bore is the design's diameter, every part is
    # inside it and both tracks of the default design rest on the wall (float32 meshes).
    radius = d["tracked"]["pipe"]["diameter"] / 2
    reach = {}
    for name in nodes:
        transform, geometry = scene.graph[name]
        v = trimesh.transform_points(scene.geometry[geometry].vertices, transform)
        r = np.hypot(v[:, 1], v[:, 2])
        reach[name] = (r.min(), r.max())
    assert reach.pop("pipe")[0] == pytest.approx(radius, abs=1e-6)
    assert max(hi for _, hi in reach.values()) <= radius + 1e-6
    for track in ("left_track", "right_track"):
        assert reach[track][1] == pytest.approx(radius, abs=1e-6)


def test_sqr_design_scene(client):
    d = client.post("/api/designs", json={"name": "Ball ü/1", "family": "sqr"}).json()
    r = client.get(f"/api/designs/{d['id']}/scene.glb")
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "model/gltf-binary"
    disposition = r.headers["content-disposition"]
    assert disposition.startswith('attachment; filename="Ball-1.glb"')
    assert "filename*=UTF-8''Ball%20%C3%BC%2F1.glb" in disposition
    scene = _scene(r)
    nodes = set(scene.graph.nodes_geometry)
    assert {
        "shell_lower",
        "shell_upper",
        "cm",
        "leg_front-left_thigh",
        "leg_rear-right_shank",
    } <= nodes
    direct = trimesh.load(io.BytesIO(scene_glb(Design.model_validate(d).rolling)), file_type="glb")
    assert nodes == set(direct.graph.nodes_geometry)
    R1 = d["rolling"]["shell"]["R1"]
    np.testing.assert_allclose(scene.bounds, [[-R1, -R1, 0.0], [R1, R1, 2 * R1]], atol=1e-6)


def test_cqr_design_scene_follows_the_saved_revision(client):
    d = client.post("/api/designs", json={"name": "Tube", "family": "cqr"}).json()
    rolling = d["rolling"]
    rolling["shell"]["length"] = 0.3
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "rolling": rolling})
    assert r.status_code == 200, r.text
    scene = _scene(client.get(f"/api/designs/{d['id']}/scene.glb"))
    assert scene.bounds[:, 1] == pytest.approx([-0.15, 0.15], abs=1e-6)


def test_unknown_or_deleted_design_is_404(client):
    r = client.get("/api/designs/no-such-design/scene.glb")
    assert r.status_code == 404
    assert r.json()["detail"][0]["loc"] == ["path", "design_id"]
    d = client.post("/api/designs", json={"family": "sqr"}).json()
    assert client.delete(f"/api/designs/{d['id']}").status_code == 204
    assert client.get(f"/api/designs/{d['id']}/scene.glb").status_code == 404
