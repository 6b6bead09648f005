"""Designs over HTTP: paging and search, revisions, restore, fork, export/import, CSV results."""

from __future__ import annotations

import csv
import io
import json

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.designs import InMemoryDesignRepository
from app.core.documents import FILE_FORMAT


@pytest.fixture(scope="module")
def client(db_client):
    """The design store behind the API on SQLite and on PostgreSQL."""
    return db_client


def _create(client, name="Store test", **extra) -> dict:
    r = client.post("/api/designs", json={"name": name, "family": "tracked", **extra})
    assert r.status_code == 201, r.text
    return r.json()


def _put(client, design: dict, **changes) -> dict:
    r = client.put(f"/api/designs/{design['id']}", json={"revision": design["revision"], **changes})
    assert r.status_code == 200, r.text
    return r.json()


def test_stale_revision_gets_409_naming_the_current_one(client):
    d = _create(client)
    d2 = _put(client, d, notes="first")
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "notes": "stale"})
    assert r.status_code == 409
    err = r.json()["detail"][0]
    assert err["type"] == "revision_conflict" and err["loc"] == ["body", "revision"]
    assert err["ctx"]["current_revision"] == d2["revision"] == 2
    assert "revision 2" in err["msg"]
    assert client.get(f"/api/designs/{d['id']}").json()["notes"] == "first"


def test_list_pages_and_searches_by_name_and_family(client):
    ids = {_create(client, f"Paging-{i:02d} sewer")["id"] for i in range(5)}
    _create(client, "Paging duct 50%_off")
    r = client.get("/api/designs", params={"q": "PAGING-", "limit": 2})
    body = r.json()
    assert body["total"] == 5 and len(body["items"]) == 2 and body["limit"] == 2
    seen = set()
    for offset in range(0, 5, 2):
        page = client.get(
            "/api/designs", params={"q": "paging-", "limit": 2, "offset": offset}
        ).json()
        seen |= {i["id"] for i in page["items"]}
    assert seen == ids
    # LIKE wildcards in the query are taken literally
    assert client.get("/api/designs", params={"q": "50%_"}).json()["total"] == 1
    assert client.get("/api/designs", params={"q": "0%_x"}).json()["total"] == 0
    assert (
        client.get("/api/designs", params={"family": "tracked", "q": "paging"}).json()["total"] == 6
    )
    assert client.get("/api/designs", params={"family": "hovercraft"}).status_code == 422
    assert client.get("/api/designs", params={"limit": 201}).status_code == 422
    assert client.get("/api/designs", params={"offset": -1}).status_code == 422


def test_revisions_list_show_restore(client):
    d = _create(client, "History")
    d2 = _put(client, d, name="History v2", notes="two")
    _put(client, d2, notes="three")
    r = client.get(f"/api/designs/{d['id']}/revisions")
    assert r.status_code == 200
    body = r.json()
    assert body["current"] == 3 and body["total"] == 3
    assert [i["revision"] for i in body["items"]] == [3, 2, 1]
    assert [i["name"] for i in body["items"]] == ["History v2", "History v2", "History"]
    page = client.get(f"/api/designs/{d['id']}/revisions", params={"limit": 1, "offset": 1}).json()
    assert [i["revision"] for i in page["items"]] == [2] and page["total"] == 3

    old = client.get(f"/api/designs/{d['id']}/revisions/1").json()
    assert old["revision"] == 1 and old["name"] == "History" and old["notes"] == ""

    r = client.post(f"/api/designs/{d['id']}/revisions/1/restore")
    assert r.status_code == 200, r.text
    restored = r.json()
    assert restored["revision"] == 4 and restored["name"] == "History" and restored["notes"] == ""
    assert restored["created"] == d["created"]
    assert client.get(f"/api/designs/{d['id']}").json() == restored
    # the revision it replaced is still there
    assert client.get(f"/api/designs/{d['id']}/revisions/3").json()["notes"] == "three"

    assert client.get(f"/api/designs/{d['id']}/revisions/99").status_code == 404
    assert client.post(f"/api/designs/{d['id']}/revisions/99/restore").status_code == 404
    assert client.get(f"/api/designs/{d['id']}/revisions/0").status_code == 422
    assert client.get("/api/designs/nope/revisions").status_code == 404


def test_fork(client):
    d = _create(client, "Original")
    tracked = d["tracked"]
    tracked["params"]["H"] = 0.14
    d2 = _put(client, d, tracked=tracked)
    r = client.post(f"/api/designs/{d['id']}/fork")
    assert r.status_code == 201, r.text
    fork = r.json()
    assert fork["id"] != d["id"] and len(fork["id"]) == 32
    assert fork["name"] == "Original (fork)" and fork["revision"] == 1
    assert fork["forked_from"] == d["id"] and fork["tracked"] == d2["tracked"]
    # fork of an older revision, with a name
    r = client.post(f"/api/designs/{d['id']}/fork", json={"revision": 1, "name": "From r1"})
    assert r.status_code == 201
    assert r.json()["tracked"]["params"]["H"] == 0.12 and r.json()["name"] == "From r1"
    assert client.post(f"/api/designs/{d['id']}/fork", json={"revision": 9}).status_code == 404
    assert client.post("/api/designs/missing/fork").status_code == 404
    # the original is unchanged
    assert client.get(f"/api/designs/{d['id']}").json() == d2


def test_export_import_round_trip(client):
    d = _create(client, "Exported robé", notes="notes ✓", preset="paper-section-8")
    tracked = d["tracked"]
    tracked["params"]["H"] = 0.1234567890123
    tracked["simulation"] = {
        "mode": "torques",
        "torques": ["0.2*sin(time)", 0.1],
        "t_end": 2,
        "dt": 0.01,
    }
    d = _put(client, d, tracked=tracked)

    r = client.get(f"/api/designs/{d['id']}/export")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("application/json")
    disposition = r.headers["content-disposition"]
    assert disposition.startswith("attachment;") and ".design.json" in disposition
    file = r.json()
    assert file["format"] == FILE_FORMAT and file["schema_version"] == d["schema_version"]

    r = client.post(
        "/api/designs/import", content=r.content, headers={"Content-Type": "application/json"}
    )
    assert r.status_code == 201, r.text
    imported = r.json()
    assert imported["id"] != d["id"] and imported["revision"] == 1
    ignore = {"id", "created", "updated", "revision"}
    assert {k: v for k, v in imported.items() if k not in ignore} == {
        k: v for k, v in d.items() if k not in ignore
    }
    assert client.get(f"/api/designs/{imported['id']}").json() == imported


@pytest.mark.parametrize(
    ("body", "loc", "reason"),
    [
        (b"", ["body"], "empty"),
        (b"{not json", ["body"], "not valid JSON"),
        (b"[1, 2]", ["body"], "JSON object"),
        (b'{"name": "x"}', ["body", "format"], "not a design file"),
        (b'{"format": "other", "design": {}}', ["body", "format"], "format is 'other'"),
        (
            json.dumps({"format": FILE_FORMAT, "format_version": 99, "design": {}}).encode(),
            ["body", "format_version"],
            "newer",
        ),
        (
            json.dumps({"format": FILE_FORMAT, "format_version": 1}).encode(),
            ["body", "design"],
            "no 'design'",
        ),
        (
            json.dumps(
                {"format": FILE_FORMAT, "format_version": 1, "design": {"schema_version": 999}}
            ).encode(),
            ["body", "design", "schema_version"],
            "newer than this studio",
        ),
        (
            json.dumps(
                {
                    "format": FILE_FORMAT,
                    "format_version": 1,
                    "design": {"schema_version": 2, "tracked": {"params": {"m": -1}}},
                }
            ).encode(),
            ["body", "design", "tracked", "params", "m"],
            "",
        ),
        (b"[" * 100 + b"]" * 100, ["body"], "nested"),
    ],
)
def test_bad_imports_get_422_with_the_reason(client, body, loc, reason):
    r = client.post(
        "/api/designs/import", content=body, headers={"Content-Type": "application/json"}
    )
    assert r.status_code == 422, r.text
    err = r.json()["detail"][0]
    assert err["loc"] == loc
    assert reason in err["msg"]


def test_oversized_import_is_422_and_oversized_body_413(tmp_path):
    settings = Settings(
        viewer_enabled=False, data_dir=tmp_path, max_import_bytes=4096, max_request_bytes=64 * 1024
    )
    with TestClient(create_app(settings)) as c:
        d = c.post("/api/designs", json={"name": "big"}).json()
        file = c.get(f"/api/designs/{d['id']}/export").json()
        file["design"]["notes"] = "x" * 8000
        r = c.post("/api/designs/import", content=json.dumps(file))
        assert r.status_code == 422 and r.json()["detail"][0]["type"] == "too_large"
        assert "at most 4096" in r.json()["detail"][0]["msg"]
        file["design"]["notes"] = "x" * 100_000
        r = c.post("/api/designs/import", content=json.dumps(file))
        assert r.status_code == 413


def test_simulate_as_csv_matches_json(client):
    req = {"torques": [0.2, "0.1*sin(time)"], "t_end": 1.0, "dt": 0.1}
    as_json = client.post("/api/tracked/simulate", json=req).json()
    r = client.post("/api/tracked/simulate", params={"format": "csv"}, json=req)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(r.text)))
    header, data = rows[0], rows[1:]
    # the CSV holds the per-sample series (the scalars and events stay in the JSON)
    n = len(as_json["t"])
    series = [
        k for k, v in as_json.items() if isinstance(v, list) and len(v) == n and k != "warnings"
    ]
    assert header == series and {"t", "x_C", "s_C", "v_s"} <= set(header)
    assert len(data) == n == 11
    for j, name in enumerate(header):
        assert [float(row[j]) for row in data] == as_json[name]  # exact
    assert json.loads(r.headers["x-studio-warnings"]) == as_json["warnings"]
    assert (
        client.post("/api/tracked/simulate", params={"format": "xml"}, json=req).status_code == 422
    )


def test_memory_store_is_selectable(tmp_path):
    with TestClient(
        create_app(Settings(viewer_enabled=False, storage="memory", data_dir=tmp_path))
    ) as c:
        d = c.post("/api/designs", json={"name": "volatile"}).json()
        assert c.post(f"/api/designs/{d['id']}/fork").status_code == 201
    assert not (tmp_path / "studio.db").exists()
    repo = InMemoryDesignRepository()
    with TestClient(
        create_app(Settings(viewer_enabled=False, data_dir=tmp_path), repository=repo)
    ) as c:
        d = c.post("/api/designs", json={"name": "given"}).json()
    assert repo.get(d["id"]).name == "given"


def test_designs_survive_a_restart(tmp_path):
    settings = Settings(viewer_enabled=False, data_dir=tmp_path)
    with TestClient(create_app(settings)) as c:
        d = c.post("/api/designs", json={"name": "lasting"}).json()
        d = c.put(f"/api/designs/{d['id']}", json={"revision": 1, "notes": "kept"}).json()
    assert (tmp_path / "studio.db").is_file()
    with TestClient(create_app(settings)) as c:
        assert c.get(f"/api/designs/{d['id']}").json() == d
        assert c.get(f"/api/designs/{d['id']}/revisions").json()["total"] == 2


def test_openapi_lists_the_design_routes(client):
    paths = client.get("/openapi.json").json()["paths"]
    for path in (
        "/api/designs/import",
        "/api/designs/{design_id}/export",
        "/api/designs/{design_id}/fork",
        "/api/designs/{design_id}/revisions",
        "/api/designs/{design_id}/revisions/{revision}",
        "/api/designs/{design_id}/revisions/{revision}/restore",
    ):
        assert path in paths, path
