"""Deleting a design is recoverable (undelete brings it back with its revisions); a new
design without a name gets its preset's name, kept unique."""

from __future__ import annotations


def test_delete_then_undelete_gives_the_design_back_with_its_history(client):
    d = client.post("/api/designs", json={"name": "keep me", "family": "sqr"}).json()
    saved = client.put(
        f"/api/designs/{d['id']}", json={"revision": 1, "name": "keep me, renamed"}
    ).json()
    assert client.delete(f"/api/designs/{d['id']}").status_code == 204
    assert client.get(f"/api/designs/{d['id']}").status_code == 404

    r = client.post(f"/api/designs/{d['id']}/undelete")
    assert r.status_code == 200
    assert r.json() == saved
    assert client.get(f"/api/designs/{d['id']}").json() == saved
    revisions = client.get(f"/api/designs/{d['id']}/revisions").json()
    assert [i["name"] for i in revisions["items"]] == ["keep me, renamed", "keep me"]

    again = client.post(f"/api/designs/{d['id']}/undelete")
    assert again.status_code == 404
    assert again.json()["detail"][0]["loc"] == ["path", "design_id"]
    assert "no deleted design" in again.json()["detail"][0]["msg"]


def test_a_design_without_a_name_gets_a_unique_default_name(client):
    def create(**body):
        r = client.post("/api/designs", json=body)
        assert r.status_code == 201
        return r.json()["name"]

    first = create(family="cqr")
    assert first.startswith("CQR default")
    second = create(family="cqr", preset="cqr-default")
    assert second != first and second.startswith("CQR default (")
    # a name given is kept as given, even when another design has it
    assert create(family="cqr", name=first) == first
    # a deleted design's name is free again; its undelete keeps its own name
    listed = client.get("/api/designs", params={"q": "CQR default", "limit": 200}).json()
    for item in listed["items"]:
        client.delete(f"/api/designs/{item['id']}")
    assert create(family="cqr") == "CQR default"
    assert create(family="tracked").startswith("Tracked paper section 8")


def test_forks_without_a_name_get_unique_names(client):
    d = client.post("/api/designs", json={"name": "Forked often", "family": "sqr"}).json()
    names = [client.post(f"/api/designs/{d['id']}/fork").json()["name"] for _ in range(3)]
    assert names == ["Forked often (fork)", "Forked often (fork) (2)", "Forked often (fork) (3)"]
    named = client.post(f"/api/designs/{d['id']}/fork", json={"name": "Forked often (fork)"})
    assert named.json()["name"] == "Forked often (fork)"  # a name given is kept
    assert client.post("/api/designs/nope/fork").status_code == 404


def test_the_deleted_designs_are_listed_newest_first_until_brought_back(client):
    made = [client.post("/api/designs", json={"name": f"gone {i}"}).json() for i in range(2)]
    for d in made:
        assert client.delete(f"/api/designs/{d['id']}").status_code == 204
    listed = client.get("/api/designs/deleted", params={"limit": 200}).json()
    ids = [i["id"] for i in listed["items"]]
    assert ids.index(made[1]["id"]) < ids.index(made[0]["id"])  # newest deleted first
    first = next(i for i in listed["items"] if i["id"] == made[0]["id"])
    assert first["name"] == "gone 0" and first["family"] == "tracked" and first["revision"] == 1
    client.post(f"/api/designs/{made[0]['id']}/undelete")
    after = client.get("/api/designs/deleted", params={"limit": 200}).json()
    assert made[0]["id"] not in [i["id"] for i in after["items"]]
    assert after["total"] == listed["total"] - 1
