from __future__ import annotations

import io

import pyarrow.parquet as pq
import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.sweeps import evaluate_point
from app.core.sweeps.spec import SweepSpec, plan
from tests.api.conftest import field_of, wait_for_sweep

SPEC = {
    "family": "tracked",
    "parameters": {
        "pipe.diameter": {"grid": [0.2, 0.3, 3]},
        "joints.left_arm": {"values": [0.6, 0.6723]},
    },
    "fixed": {"pipe.shape": "circular"},
    "analyses": ["fit", "autofit"],
}


def test_sweep_lifecycle(client):
    r = client.post("/api/sweeps", json=SPEC)
    assert r.status_code == 202, r.text
    sid = r.json()["id"]
    assert r.json()["status"] in ("queued", "running", "done") and r.json()["total"] == 6
    body = wait_for_sweep(client, sid)
    assert body["status"] == "done", body
    assert body["progress"]["done"] == body["progress"]["total"] == 6
    rows = body["rows"]
    assert len(rows) == 6 and {
        "pipe.diameter",
        "joints.left_arm",
        "fit.fits",
        "autofit.fits",
        "autofit.slack",
        "error",
    } <= set(rows[0])
    p = plan(SweepSpec.model_validate(SPEC), max_points=100)
    for row in rows:
        ref, _ = evaluate_point(p.design(row["index"]), ["fit", "autofit"])
        for k, v in ref.items():
            assert row[k] == pytest.approx(v) if isinstance(v, float) else row[k] == v
    csv = client.get(f"/api/sweeps/{sid}/result.csv")
    assert csv.status_code == 200 and csv.headers["content-type"].startswith("text/csv")
    assert len(csv.text.strip().splitlines()) == 7
    pqr = client.get(f"/api/sweeps/{sid}/result.parquet")
    assert pq.read_table(io.BytesIO(pqr.content)).num_rows == 6
    s = client.get(f"/api/sweeps/{sid}", params={"summary": True, "limit": 2}).json()
    assert len(s["rows"]) == 2 and s["rows_total"] == 6 and "fit.fits" in s["summary"]
    assert any(j["id"] == sid for j in client.get("/api/sweeps").json()["items"])
    assert client.delete(f"/api/sweeps/{sid}").json()["status"] == "done"  # nothing to cancel


def test_cancel_via_delete(client):
    spec = {"parameters": {"elbow.bend_radius": {"grid": [0.2, 0.6, 200]}}, "analyses": ["elbow"]}
    sid = client.post("/api/sweeps", json=spec).json()["id"]
    r = client.delete(f"/api/sweeps/{sid}")  # answers without waiting for the points
    assert r.json()["status"] == "cancelled"
    assert client.get(f"/api/sweeps/{sid}").json()["status"] == "cancelled"


def test_sweep_of_a_stored_design(client):
    d = client.post("/api/designs", json={"family": "sqr"}).json()
    spec = {
        "family": "sqr",
        "design_id": d["id"],
        "analyses": ["sqr"],
        "parameters": {"shell.R1": {"values": [0.1, 0.13]}},
    }
    sid = client.post("/api/sweeps", json=spec).json()["id"]
    body = wait_for_sweep(client, sid)
    assert body["status"] == "done" and body["design_id"] == d["id"]
    assert "R2" in body["rows"][0]["error"] and body["rows"][0]["sqr.phi_ddot"] is None
    assert body["rows"][1]["sqr.phi_ddot"] is not None and body["rows"][1]["error"] is None
    assert sid in [
        j["id"] for j in client.get("/api/sweeps", params={"design_id": d["id"]}).json()["items"]
    ]


@pytest.mark.parametrize(
    ("patch", "loc"),
    [
        (
            {"parameters": {"pipe.diametre": {"values": [0.2]}}},
            ["body", "parameters", "pipe.diametre"],
        ),
        ({"analyses": ["warp"]}, ["body", "analyses", 0]),
        ({"fixed": {"pipe.nothing": 1}}, ["body", "fixed", "pipe.nothing"]),
        (
            {"sampling": "lhs", "parameters": {"pipe.diameter": {"range": [0.2, 0.3]}}},
            ["body", "n"],
        ),
        (
            {"parameters": {"pipe.diameter": {"grid": [0.2, 0.3, 3], "values": [1]}}},
            ["body", "parameters", "pipe.diameter"],
        ),
        ({"design_id": "nope"}, ["body", "design_id"]),
    ],
)
def test_bad_sweeps_name_the_field(client, patch, loc):
    r = client.post("/api/sweeps", json={**SPEC, **patch})
    assert r.status_code in (404, 422), r.text
    assert field_of(r)[: len(loc)] == loc


def test_too_many_points_without_dask_is_refused(tmp_path):
    s = Settings(viewer_enabled=False, data_dir=tmp_path, max_sweep_points=10, storage="memory")
    with TestClient(create_app(s)) as c:
        r = c.post(
            "/api/sweeps", json={**SPEC, "parameters": {"pipe.diameter": {"grid": [0.2, 0.3, 11]}}}
        )
        assert r.status_code == 422
        assert field_of(r) == ["body", "parameters"]
        assert (
            "11 points" in r.json()["detail"][0]["msg"] and "Dask" in r.json()["detail"][0]["msg"]
        )
        assert c.get("/api/sweeps").json()["items"] == []


def test_unknown_sweep_is_404(client):
    assert client.get("/api/sweeps/nope").status_code == 404
    assert client.delete("/api/sweeps/nope").status_code == 404
    assert client.get("/api/sweeps/nope/result.csv").status_code == 404


def test_optimize(client):
    r = client.post(
        "/api/optimize",
        json={
            "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.1}},
            "objective": "envelope.round_min_diameter",
            "constraints": [{"output": "envelope.vertical_range", "op": ">=", "value": 0.01}],
            "max_evaluations": 8,
        },
    )
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["success"] and 1 <= body["n_evaluations"] <= 8
    assert set(body["optimum"]) == {"mechanism.arm_length"}
    assert body["constraints"][0]["output"] == "envelope.vertical_range"


@pytest.mark.parametrize(
    ("patch", "loc"),
    [
        ({"objective": "envelope.nothing"}, ["body", "objective"]),
        (
            {"variables": {"mechanism.nope": {"lo": 0, "hi": 1}}},
            ["body", "variables", "mechanism.nope"],
        ),
        (
            {"constraints": [{"output": "sqr.phi_ddot", "value": 1}]},
            ["body", "constraints", 0, "output"],
        ),
    ],
)
def test_bad_optimize_names_the_field(client, patch, loc):
    base = {
        "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.1}},
        "objective": "envelope.round_min_diameter",
        "max_evaluations": 4,
    }
    r = client.post("/api/optimize", json={**base, **patch})
    assert r.status_code == 422, r.text
    assert field_of(r) == loc


def test_analyses_are_listed_with_descriptions(client):
    r = client.get("/api/sweeps/analyses", params={"family": "tracked"})
    assert r.status_code == 200, r.text
    items = {a["name"]: a for a in r.json()["items"]}
    assert {
        "fit",
        "autofit",
        "envelope",
        "elbow",
        "simulate",
        "drives",
        "traction",
        "control",
    } == set(items)
    assert all(a["description"] and a["families"] == ["tracked"] for a in items.values())
    assert items["drives"]["vectorized"] and not items["traction"]["vectorized"]
    assert items["drives"]["outputs"]["drives.ok"] == "bool"
    assert items["drives"]["outputs"]["drives.limiting_drive_index"] == "float"
    assert items["traction"]["outputs"]["traction.can_hold"] == "bool"
    every = {a["name"] for a in client.get("/api/sweeps/analyses").json()["items"]}
    assert {"sqr", "cqr", "drives"} <= every
    # the sweep page lists them from this endpoint (names are not hard-coded there only)
    assert "/api/sweeps/analyses" in client.get("/static/js/sweeps.js").text


def test_analyses_of_an_unknown_family_is_a_422_naming_it(client):
    r = client.get("/api/sweeps/analyses", params={"family": "hovercraft"})
    assert r.status_code == 422
    assert field_of(r) == ["query", "family"]
    rolling = client.get("/api/sweeps/analyses", params={"family": "sqr"}).json()["items"]
    assert rolling and all("sqr" in a["families"] for a in rolling)


def test_drives_and_traction_sweep_end_to_end(client):
    from app.core.designs import new_design
    from app.core.tracked.drives import drive_torques
    from app.core.tracked.mechanism import JOINT_NAMES
    from app.core.tracked.sweep_analyses import LIMITED_BY_CODES
    from app.core.tracked.traction import traction

    spec = {
        "family": "tracked",
        "parameters": {
            "drives.payload": {"values": [0.0, 20.0, 40.0]},
            "pipe.surface": {"values": ["steel", "steel_oily"]},
        },
        "fixed": {"drives.load_case": "vertical_press"},
        "analyses": ["drives", "traction"],
    }
    r = client.post("/api/sweeps", json=spec)
    assert r.status_code == 202, r.text
    sid = r.json()["id"]
    assert r.json()["total"] == 6
    body = wait_for_sweep(client, sid)
    assert body["status"] == "done", body
    rows = body["rows"]
    assert len(rows) == 6 and not any(row["error"] for row in rows)
    assert {"drives.left_front_ring_torque", "drives.min_margin", "traction.can_hold"} <= set(
        body["columns"]
    )
    t = new_design("tracked").tracked
    for row in rows:
        ref = drive_torques(
            t.mechanism,
            t.joints,
            "vertical_press",
            payload=row["drives.payload"],
            servo=t.drives.servo,
        )
        for k, name in enumerate(JOINT_NAMES):
            assert row[f"drives.{name}_torque"] == pytest.approx(ref.peak[k], abs=1e-12)
            assert row[f"drives.{name}_margin"] == pytest.approx(ref.ratings[k].margin, abs=1e-12)
        assert row["drives.ok"] == all(x.ok for x in ref.ratings)
        tr = traction(
            t.mechanism,
            t.pipe.model_copy(update={"surface": row["pipe.surface"]}),
            joints=t.joints,
            safety_factor=t.drives.safety_factor,
            servo=t.drives.servo,
            rated_fraction=t.drives.rated_fraction,
            params=t.params,
        )
        assert row["traction.can_hold"] == tr.can_hold
        assert row["traction.can_climb"] == tr.can_climb
        assert row["traction.limited_by_code"] == LIMITED_BY_CODES[tr.limited_by]
    assert {row["traction.can_hold"] for row in rows} == {True, False}  # oily steel slips
    csv = client.get(f"/api/sweeps/{sid}/result.csv")
    header = csv.text.splitlines()[0]
    assert "drives.limiting_drive_index" in header and "traction.limited_by_code" in header
    table = pq.read_table(io.BytesIO(client.get(f"/api/sweeps/{sid}/result.parquet").content))
    assert table.num_rows == 6
    assert str(table.schema.field("drives.ok").type) == "bool"
    assert str(table.schema.field("traction.required_press_force").type) == "double"
    s = client.get(f"/api/sweeps/{sid}", params={"summary": True}).json()["summary"]
    assert s["traction.can_hold"]["true_fraction"] == pytest.approx(0.5)


def test_non_finite_values_and_bad_fixed_values_name_the_field(client):
    # the JSON literal NaN is accepted by the parser: the sweep spec refuses it by name
    raw = b'{"parameters": {"pipe.diameter": {"values": [NaN, 0.3]}}, "analyses": ["fit"]}'
    r = client.post("/api/sweeps", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    first = r.json()["detail"][0]
    assert "pipe.diameter" in first["loc"] and "finite" in first["msg"]
    spec = {
        "parameters": {"pipe.diameter": {"values": [0.25, 0.3]}},
        "fixed": {"joints.left_arm": 9.0},  # outside the joint limits
        "analyses": ["fit"],
    }
    r = client.post("/api/sweeps", json=spec)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][-2:] == ["fixed", "joints.left_arm"]
