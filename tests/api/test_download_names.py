"""Files made from a design are named after it: a safe file name from the design's name,
and the name itself (UTF-8) in ``filename*``."""

from __future__ import annotations

from urllib.parse import quote

import pytest


@pytest.mark.parametrize(
    ("fmt", "suffix"), [("urdf", ".urdf"), ("mjcf", ".mjcf.xml"), ("stl", ".stl")]
)
def test_robot_exports_are_named_after_the_design(client, fmt, suffix):
    name = "Röhre Ø200 (2)"
    r = client.post(f"/api/tracked/export/{fmt}", params={"name": name}, json={})
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == (
        f"attachment; filename=\"R-hre-200-2{suffix}\"; filename*=UTF-8''{quote(name + suffix)}"
    )
    # no name: the generic one, as before
    plain = client.post(f"/api/tracked/export/{fmt}", json={})
    assert plain.headers["content-disposition"] == f'attachment; filename="tracked_robot{suffix}"'


def test_pipe_export_is_named_after_the_design(client):
    body = {"pipe": {"diameter": 0.3}, "format": "stl", "length": 0.5}
    r = client.post("/api/tracked/export/pipe", params={"name": "Line 4"}, json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"].startswith('attachment; filename="Line-4-pipe.stl"')
    plain = client.post("/api/tracked/export/pipe", json=body)
    assert plain.headers["content-disposition"] == 'attachment; filename="pipe.stl"'


def test_a_name_over_the_bound_is_refused_naming_it(client):
    r = client.post("/api/tracked/export/urdf", params={"name": "x" * 201}, json={})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["query", "name"]


def test_design_file_and_scene_are_named_after_the_design(client):
    d = client.post("/api/designs", json={"name": "SQR/ball: v2", "family": "sqr"}).json()
    r = client.get(f"/api/designs/{d['id']}/export")
    assert r.headers["content-disposition"].startswith(
        'attachment; filename="SQR-ball-v2.design.json"'
    )
    glb = client.get(f"/api/designs/{d['id']}/scene.glb")
    assert glb.headers["content-disposition"].startswith('attachment; filename="SQR-ball-v2.glb"')
