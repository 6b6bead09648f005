"""``POST /api/sweeps/{id}/points/{index}/design``: a sweep's point as a stored design, made
by the core from the job's plan (the base design as it was swept, the fixed and the point's
values), once per point."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.designs import new_design
from app.core.sweeps import JobManager
from app.core.sweeps.points import PointError, point_design
from app.core.tracked.autofit import autofit
from app.core.tracked.pipes import Pipe
from tests.api.conftest import field_of, wait_for_sweep

PARAMETERS = {
    "pipe.diameter": {"grid": [0.22, 0.3, 3]},
    "joints.left_arm": {"values": [0.6, 0.6723]},
}
N = 6
METADATA = ("id", "name", "revision", "created", "updated", "forked_from")


def _sweep(client, design_id: str | None = None) -> dict:
    spec = {
        "family": "tracked",
        "parameters": PARAMETERS,
        "fixed": {"pipe.shape": "circular", "pipe.orientation": "vertical"},
        "analyses": ["fit"],
    }
    if design_id is not None:
        spec["design_id"] = design_id
    r = client.post("/api/sweeps", json=spec)
    assert r.status_code == 202, r.text
    body = wait_for_sweep(client, r.json()["id"])
    assert body["status"] == "done", body
    return body


def _url(sid: str, index) -> str:
    return f"/api/sweeps/{sid}/points/{index}/design"


def _content(design: dict) -> dict:
    return {k: v for k, v in design.items() if k not in METADATA}


def _assert_is_point(made: dict, base: dict, row: dict) -> None:
    """``made`` is ``base`` with the fixed values and the row's inputs, nothing else."""
    assert made["tracked"]["pipe"]["diameter"] == row["pipe.diameter"]
    assert made["tracked"]["joints"]["left_arm"] == row["joints.left_arm"]
    assert made["tracked"]["pipe"]["shape"] == "circular"
    assert made["tracked"]["pipe"]["orientation"] == "vertical"
    expected = _content(base)
    expected["tracked"] = json.loads(json.dumps(expected["tracked"]))
    expected["tracked"]["pipe"].update(
        diameter=row["pipe.diameter"], shape="circular", orientation="vertical"
    )
    expected["tracked"]["joints"]["left_arm"] = row["joints.left_arm"]
    assert _content(made) == expected


def test_a_point_opens_as_the_swept_design_with_its_values(client):
    base = client.post("/api/designs", json={"family": "tracked", "name": "points base"}).json()
    body = _sweep(client, base["id"])
    sid = body["id"]
    assert body["design_revision"] == base["revision"] == 1
    # the base design changes after the sweep: the point is made from the design as swept
    tracked = {**base["tracked"], "mechanism": {**base["tracked"]["mechanism"], "arm_length": 0.06}}
    r = client.put(f"/api/designs/{base['id']}", json={"revision": 1, "tracked": tracked})
    assert r.status_code == 200, r.text

    row = next(r for r in body["rows"] if r["index"] == 4)
    r = client.post(_url(sid, 4))
    assert r.status_code == 201, r.text
    made = r.json()
    assert made["id"] != base["id"] and made["revision"] == 1
    assert made["name"] == f"Sweep {sid[:8]} · point 4"
    assert made["forked_from"] == base["id"]
    _assert_is_point(made, base, row)
    assert made["tracked"]["mechanism"]["arm_length"] == base["tracked"]["mechanism"]["arm_length"]
    assert client.get(f"/api/designs/{made['id']}").json() == made  # stored as answered

    # every point is its row's configuration
    for row in body["rows"]:
        if row["index"] == 4:
            continue
        r = client.post(_url(sid, row["index"]), json={"name": f"p{row['index']}"})
        assert r.status_code == 201, r.text
        assert r.json()["name"] == f"p{row['index']}"
        _assert_is_point(r.json(), base, row)


def test_a_sweep_of_the_default_design(client):
    body = _sweep(client)
    row = body["rows"][1]
    r = client.post(_url(body["id"], 1), json={})
    assert r.status_code == 201, r.text
    made = r.json()
    assert made["forked_from"] is None and made["family"] == "tracked"
    assert body["design_revision"] is None
    _assert_is_point(made, new_design("tracked").model_dump(mode="json"), row)


def test_opening_a_point_twice_gives_one_design(client):
    sid = _sweep(client)["id"]
    first = client.post(_url(sid, 2))
    assert first.status_code == 201
    again = client.post(_url(sid, 2), json={"name": "another name"})
    assert again.status_code == 200, again.text
    assert again.json() == first.json()  # the same design, the name given is ignored
    name = f"Sweep {sid[:8]} · point 2"
    listed = client.get("/api/designs", params={"q": name, "limit": 200}).json()["items"]
    assert [d["id"] for d in listed if d["name"] == name] == [first.json()["id"]]
    other = client.post(_url(sid, 3))
    assert other.status_code == 201 and other.json()["id"] != first.json()["id"]


def test_a_deleted_point_design_is_made_again(client):
    sid = _sweep(client)["id"]
    first = client.post(_url(sid, 0)).json()
    assert client.delete(f"/api/designs/{first['id']}").status_code == 204
    second = client.post(_url(sid, 0))
    assert second.status_code == 201, second.text
    assert second.json()["id"] != first["id"]
    assert _content(second.json()) == _content(first)
    third = client.post(_url(sid, 0))
    assert third.status_code == 200 and third.json()["id"] == second.json()["id"]


@pytest.fixture(scope="module")
def sweep_id(client) -> str:
    return _sweep(client)["id"]


@pytest.mark.parametrize("index", [N, N + 1, 10**9])
def test_an_index_out_of_range_is_a_422_naming_it(client, sweep_id, index):
    r = client.post(_url(sweep_id, index))
    assert r.status_code == 422, r.text
    assert field_of(r) == ["path", "index"]
    assert f"no point {index}" in r.json()["detail"][0]["msg"]


@pytest.mark.parametrize("index", ["-1", "x", "1.5", str(10**13)])
def test_a_bad_index_is_a_422_naming_it(client, sweep_id, index):
    r = client.post(_url(sweep_id, index))
    assert r.status_code == 422, r.text
    assert field_of(r) == ["path", "index"]


def test_an_unknown_sweep_is_404(client):
    r = client.post(_url("0" * 32, 0))
    assert r.status_code == 404
    assert field_of(r) == ["path", "sweep_id"]


def test_a_bad_body_is_a_422_naming_the_field(client, sweep_id):
    r = client.post(_url(sweep_id, 0), json={"name": ""})
    assert r.status_code == 422 and field_of(r) == ["body", "name"]
    r = client.post(_url(sweep_id, 0), json={"nom": "x"})
    assert r.status_code == 422 and field_of(r) == ["body", "nom"]


# ----------------------------------------------------------------------------- persistence
def _app(data_dir) -> TestClient:
    return TestClient(create_app(Settings(viewer_enabled=False, data_dir=data_dir)))


def test_the_point_designs_survive_a_restart(tmp_path):
    with _app(tmp_path) as c:
        base = c.post("/api/designs", json={"family": "tracked"}).json()
        body = _sweep(c, base["id"])
        sid = body["id"]
        made = c.post(_url(sid, 5)).json()
    # the job file keeps the base document, its revision and the point's design
    stored = json.loads((tmp_path / "sweeps" / f"{sid}.json").read_text())
    assert stored["design_revision"] == 1
    assert stored["point_designs"] == {"5": made["id"]}
    assert _content(stored["base_doc"])["tracked"]["pipe"]["shape"] == "circular"

    job = JobManager(tmp_path).get(sid)  # a new manager reads them back
    assert job.design_revision == 1 and job.point_designs == {5: made["id"]}
    assert job.base_doc == stored["base_doc"]

    with _app(tmp_path) as c:  # a restarted server
        again = c.post(_url(sid, 5))
        assert again.status_code == 200, again.text
        assert again.json()["id"] == made["id"]
        other = c.post(_url(sid, 1))
        assert other.status_code == 201
        row = next(r for r in body["rows"] if r["index"] == 1)
        _assert_is_point(other.json(), base, row)


def test_an_old_job_without_its_base_design_is_a_clear_422(tmp_path):
    with _app(tmp_path) as c:
        sid = _sweep(c)["id"]
    path = tmp_path / "sweeps" / f"{sid}.json"
    old = json.loads(path.read_text())
    for key in ("base_doc", "design_revision", "point_designs"):
        del old[key]  # as written before the job kept them
    path.write_text(json.dumps(old))
    job = JobManager(tmp_path).get(sid)
    assert job.status == "done" and job.base_doc is None and job.point_designs == {}
    with pytest.raises(PointError) as err:
        point_design(job, None, 0)
    assert err.value.loc == ("sweep_id",)
    with _app(tmp_path) as c:
        assert c.get(f"/api/sweeps/{sid}").json()["status"] == "done"  # still listed
        r = c.post(_url(sid, 0))
        assert r.status_code == 422, r.text
        assert field_of(r) == ["path", "sweep_id"]
        assert "stored before sweeps kept the design" in r.json()["detail"][0]["msg"]


def test_a_base_design_that_no_longer_validates_is_a_clear_422(tmp_path):
    # e.g. a rule added since the sweep ran: the stored document is refused today
    with _app(tmp_path) as c:
        sid = _sweep(c)["id"]
    path = tmp_path / "sweeps" / f"{sid}.json"
    stored = json.loads(path.read_text())
    stored["base_doc"]["tracked"]["params"]["H"] = -1.0  # H > 0 is required
    path.write_text(json.dumps(stored))
    with _app(tmp_path) as c:
        r = c.post(_url(sid, 0))
        assert r.status_code == 422, r.text
        assert field_of(r) == ["path", "sweep_id"]
        assert "no longer valid" in r.json()["detail"][0]["msg"]


# ----------------------------------------------------------------------------- auto-fit
def test_a_point_of_an_autofit_sweep_opens_with_the_joints_autofit_found(client):
    """A row plotted as ``autofit.fits`` opens at auto-fit's pose: the studio's fit check of
    the opened design fits, also where the swept (base) joints do not (``fit.fits`` false)."""
    spec = {
        "family": "tracked",
        "parameters": {"pipe.diameter": {"values": [0.2, 0.22, 0.28, 0.35]}},
        "analyses": ["fit", "autofit"],
    }
    r = client.post("/api/sweeps", json=spec)
    assert r.status_code == 202, r.text
    body = wait_for_sweep(client, r.json()["id"])
    assert body["status"] == "done", body
    rows = {row["index"]: row for row in body["rows"]}
    base = new_design("tracked").tracked
    fitting = [i for i, row in rows.items() if row["autofit.fits"]]
    assert any(not rows[i]["fit.fits"] for i in fitting)  # the base joints do not fit there
    for i in fitting:
        made = client.post(_url(body["id"], i))
        assert made.status_code == 201, made.text
        tracked = made.json()["tracked"]
        pipe = Pipe.model_validate(tracked["pipe"])
        assert pipe.diameter == rows[i]["pipe.diameter"]
        expected = autofit(base.mechanism, pipe).joints
        assert tracked["joints"] == pytest.approx(expected.model_dump(), abs=0)
        fit = client.post(
            "/api/tracked/fit",
            json={
                "mechanism": tracked["mechanism"],
                "joints": tracked["joints"],
                "pipe": pipe.model_dump(),
            },
        )
        assert fit.status_code == 200, fit.text
        assert fit.json()["fits"] is True
    # a point where auto-fit finds no pose keeps the swept joints
    (none,) = [i for i, row in rows.items() if not row["autofit.fits"]]
    made = client.post(_url(body["id"], none)).json()
    assert made["tracked"]["joints"] == base.joints.model_dump()
