from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def client(db_client):
    """The design store behind the API on SQLite and on PostgreSQL."""
    return db_client


def test_design_lifecycle(client):
    r = client.post(
        "/api/designs", json={"name": "Pipe A", "family": "tracked", "preset": "paper-section-8"}
    )
    assert r.status_code == 201, r.text
    d = r.json()
    assert len(d["id"]) == 32 and d["revision"] == 1
    assert d["tracked"]["params"]["H"] == 0.12

    got = client.get(f"/api/designs/{d['id']}").json()
    assert got == d

    tracked = d["tracked"]
    tracked["params"]["H"] = 0.15
    r = client.put(
        f"/api/designs/{d['id']}", json={"revision": 1, "name": "Pipe B", "tracked": tracked}
    )
    assert r.status_code == 200, r.text
    assert r.json()["revision"] == 2 and r.json()["name"] == "Pipe B"
    assert r.json()["tracked"]["params"]["H"] == 0.15

    stale = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "name": "Lost"})
    assert stale.status_code == 409
    assert client.get(f"/api/designs/{d['id']}").json()["name"] == "Pipe B"

    listed = client.get("/api/designs", params={"q": "pipe b"}).json()
    assert [i["id"] for i in listed["items"]] == [d["id"]]

    assert client.delete(f"/api/designs/{d['id']}").status_code == 204
    assert client.get(f"/api/designs/{d['id']}").status_code == 404


def test_design_bad_input(client):
    assert client.post("/api/designs", json={"preset": "nope"}).status_code == 422
    assert client.post("/api/designs", json={"family": "hovercraft"}).status_code == 422
    r = client.post("/api/designs", json={})
    d = r.json()
    bad = d["tracked"]
    bad["params"]["m"] = -2
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "tracked": bad})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"][:4] == ["body", "tracked", "params", "m"]


def test_rolling_families(client):
    sqr = client.post("/api/designs", json={"name": "Ball", "family": "sqr"})
    assert sqr.status_code == 201, sqr.text
    assert sqr.json()["rolling"]["family"] == "sqr"
    proto = client.post("/api/designs", json={"family": "sqr", "preset": "sqr-prototype"}).json()
    assert proto["rolling"]["family"] == "sqr"
    cqr = client.post("/api/designs", json={"family": "cqr"}).json()
    assert cqr["rolling"]["family"] == "cqr"
    # A preset of another family is refused, naming the field.
    r = client.post("/api/designs", json={"family": "cqr", "preset": "sqr-prototype"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "preset"]
    r = client.post("/api/designs", json={"family": "tracked", "preset": "sqr-default"})
    assert r.status_code == 422
    # Swapping in a cqr model on an sqr design breaks the family rule: 422, nothing stored.
    d = sqr.json()
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "rolling": cqr["rolling"]})
    assert r.status_code == 422
    assert client.get(f"/api/designs/{d['id']}").json()["revision"] == 1
    listed = client.get("/api/designs", params={"family": "cqr"}).json()
    assert cqr["id"] in [i["id"] for i in listed["items"]]
    assert all(i["family"] == "cqr" for i in listed["items"])


def test_a_rolling_design_has_no_tracked_section(client):
    d = client.post("/api/designs", json={"family": "sqr"}).json()
    got = client.get(f"/api/designs/{d['id']}").json()
    assert "tracked" not in got and got["rolling"]["family"] == "sqr"
    listed = client.get("/api/designs", params={"family": "sqr"}).json()["items"]
    assert all("tracked" not in i for i in listed)
    tracked = client.post("/api/designs", json={"family": "tracked"}).json()
    assert "rolling" not in tracked
    # Another family's model is refused, naming it; nothing is stored.
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "tracked": tracked["tracked"]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "tracked"]
    assert "no tracked section" in r.json()["detail"][0]["msg"]
    r = client.put(f"/api/designs/{tracked['id']}", json={"revision": 1, "rolling": d["rolling"]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "rolling"]
    assert client.get(f"/api/designs/{d['id']}").json()["revision"] == 1
    # ... but null (what older clients sent back) is no change, and the whole design as GET
    # returned it is a valid update.
    r = client.put(f"/api/designs/{tracked['id']}", json={**tracked, "rolling": None})
    assert r.status_code == 200, r.text
    r = client.put(f"/api/designs/{d['id']}", json={**got, "name": "Ball"})
    assert r.status_code == 200 and r.json()["name"] == "Ball" and "tracked" not in r.json()


def test_an_old_design_file_of_a_rolling_design_imports_upgraded(client):
    d = client.post("/api/designs", json={"name": "Old ball", "family": "sqr"}).json()
    old = {**d, "schema_version": 2, "tracked": {"preset": "paper-section-8"}}
    body = {"format": "locomotion-studio/design", "format_version": 1, "design": old}
    r = client.post("/api/designs/import", json=body)
    assert r.status_code == 201, r.text
    back = r.json()
    assert "tracked" not in back and back["rolling"] == d["rolling"]
    assert back["schema_version"] == d["schema_version"] > 2


def test_openapi_documents_a_design_per_family(client):
    schema = client.get("/openapi.json").json()
    get = schema["paths"]["/api/designs/{design_id}"]["get"]["responses"]["200"]
    ref = get["content"]["application/json"]["schema"]
    assert set(ref["discriminator"]["mapping"]) == {"tracked", "sqr", "cqr"}
    sqr = schema["components"]["schemas"]["SqrStudioDesign"]["properties"]
    assert "rolling" in sqr and "tracked" not in sqr


def test_rolling_design_export_import_round_trip(client):
    d = client.post("/api/designs", json={"name": "Round trip", "family": "cqr"}).json()
    exported = client.get(f"/api/designs/{d['id']}/export")
    assert exported.status_code == 200
    imported = client.post(
        "/api/designs/import",
        content=exported.content,
        headers={"content-type": "application/json"},
    )
    assert imported.status_code == 201, imported.text
    back = imported.json()
    assert back["id"] != d["id"]
    assert back["rolling"] == d["rolling"] and back["family"] == "cqr" and back["name"] == d["name"]


def test_drive_set_up_is_stored_and_bad_values_name_the_field(client):
    d = client.post("/api/designs", json={"family": "tracked"}).json()
    assert d["tracked"]["drives"]["load_case"] == "lift_track"
    assert d["tracked"]["drives"]["rated_fraction"] == 0.5
    tracked = {**d["tracked"], "drives": {**d["tracked"]["drives"], "servo": "no_such_servo"}}
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "tracked": tracked})
    assert r.status_code == 422
    first = r.json()["detail"][0]
    assert first["loc"][-2:] == ["drives", "servo"] and "unknown servo" in first["msg"]
    tracked["drives"] = {"load_case": "vertical_press", "payload": 30.0}
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "tracked": tracked})
    assert r.status_code == 200
    stored = client.get(f"/api/designs/{d['id']}").json()["tracked"]["drives"]
    assert stored["payload"] == 30.0 and stored["load_case"] == "vertical_press"
