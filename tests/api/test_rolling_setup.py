"""A rolling design's analysis, run and gait set-up (``rolling.setup``) over the API: carried
by GET and PUT, validated with the field named, and defaulted for designs stored before it."""

from __future__ import annotations

import json
import math
import sqlite3

from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.rolling.design import RollingSetup
from tests.api.conftest import field_of

SETUP = {
    "analysis": {"gamma": 0.1, "T_c": 0.002, "gamma_v": 0.001, "omega": 1.5},
    "run": {
        "kind": "circle",
        "omega": 3.5,
        "lam": math.radians(8.3),
        "drive": 1.5,
        "functions": ["2*sin(time)", "1", "-1", "STEP(time, 0, 0, 2, 1)"],
        "t_end": 12.0,
        "dt": 0.04,
        "T_c": 0.001,
        "gamma_v": 0.02,
        "controller": None,
    },
    "gait": {
        "state": "closed",
        "stride": 0.08,
        "step_height": 0.025,
        "t_shift": 0.4,
        "t_swing": 0.7,
        "cycles": 3,
    },
}


def _create(client, family="sqr"):
    res = client.post("/api/designs", json={"name": "Set-up", "family": family})
    assert res.status_code == 201, res.text
    return res.json()


def test_new_design_carries_the_default_setup(client):
    d = _create(client)
    assert d["rolling"]["setup"] == RollingSetup().model_dump(mode="json")
    got = client.get(f"/api/designs/{d['id']}").json()
    assert got["rolling"]["setup"] == d["rolling"]["setup"]


def test_put_and_get_carry_the_setup(client):
    d = _create(client)
    rolling = d["rolling"] | {"setup": SETUP}
    res = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "rolling": rolling})
    assert res.status_code == 200, res.text
    assert res.json()["revision"] == 2
    got = client.get(f"/api/designs/{d['id']}").json()
    assert got["rolling"]["setup"] == SETUP
    # the revision history keeps it too
    rev = client.get(f"/api/designs/{d['id']}/revisions/2").json()
    assert rev["rolling"]["setup"] == SETUP
    # export → import keeps it
    exported = client.get(f"/api/designs/{d['id']}/export")
    imported = client.post(
        "/api/designs/import",
        content=exported.content,
        headers={"content-type": "application/json"},
    )
    assert imported.status_code == 201, imported.text
    assert imported.json()["rolling"]["setup"] == SETUP


def test_a_bad_setup_is_refused_naming_the_field(client):
    d = _create(client)
    bad = json.loads(json.dumps(SETUP))
    bad["run"]["t_end"] = -1
    res = client.put(
        f"/api/designs/{d['id']}", json={"revision": 1, "rolling": d["rolling"] | {"setup": bad}}
    )
    assert res.status_code == 422
    assert field_of(res)[-3:] == ["setup", "run", "t_end"]
    cqr = _create(client, "cqr")
    res = client.put(
        f"/api/designs/{cqr['id']}",
        json={"revision": 1, "rolling": cqr["rolling"] | {"setup": SETUP}},  # a circle
    )
    assert res.status_code == 422
    assert "setup.run.kind" in res.text
    assert client.get(f"/api/designs/{d['id']}").json()["revision"] == 1  # nothing stored


def test_a_design_stored_before_the_setup_loads_with_the_defaults(tmp_path):
    settings = Settings(viewer_enabled=False, data_dir=tmp_path / "data")
    with TestClient(create_app(settings)) as client:
        d = _create(client)
        # the stored document as an older studio wrote it: no rolling.setup
        db = sqlite3.connect(tmp_path / "data" / "studio.db")
        try:
            (text,) = db.execute("SELECT document FROM designs WHERE id = ?", (d["id"],)).fetchone()
            document = json.loads(text)
            design = document.get("design", document)
            del design["rolling"]["setup"]
            with db:
                db.execute(
                    "UPDATE designs SET document = ? WHERE id = ?", (json.dumps(document), d["id"])
                )
        finally:
            db.close()
        got = client.get(f"/api/designs/{d['id']}")
        assert got.status_code == 200, got.text
        assert got.json()["rolling"]["setup"] == RollingSetup().model_dump(mode="json")
        # and it saves on top of it
        rolling = got.json()["rolling"] | {"setup": SETUP}
        res = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "rolling": rolling})
        assert res.status_code == 200, res.text
        assert client.get(f"/api/designs/{d['id']}").json()["rolling"]["setup"] == SETUP
