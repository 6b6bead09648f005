"""Design writes (create, save): what the write answers is the design as stored (the body a
GET returns), for every family; a save applies its change to the design as stored when it
is written, and its checks (read-only fields, the family's model, the revision) still answer
as before."""

from __future__ import annotations

import threading

import pytest

from app.core.designs import FAMILIES


@pytest.mark.parametrize("family", FAMILIES)
def test_create_and_save_answer_the_stored_design(client, family):
    created = client.post("/api/designs", json={"name": f"w {family}", "family": family})
    assert created.status_code == 201
    assert created.headers["content-type"] == "application/json"
    design = created.json()
    got = client.get(f"/api/designs/{design['id']}")
    assert got.json() == design
    assert got.content == created.content  # encoded alike, byte for byte

    body = {**design, "name": "renamed", "notes": "n"}  # the whole design, as GET gave it
    saved = client.put(f"/api/designs/{design['id']}", json=body)
    assert saved.status_code == 200, saved.text
    assert saved.json()["revision"] == 2 and saved.json()["name"] == "renamed"
    assert client.get(f"/api/designs/{design['id']}").content == saved.content


def test_a_save_changes_only_what_it_gives(client):
    design = client.post("/api/designs", json={"name": "partial", "notes": "keep"}).json()
    saved = client.put(f"/api/designs/{design['id']}", json={"revision": 1, "name": "p2"})
    assert saved.status_code == 200
    after = saved.json()
    assert after["notes"] == "keep" and after["tracked"] == design["tracked"]
    assert after["created"] == design["created"] and after["updated"] >= design["updated"]


def test_a_save_checks_come_in_their_order(client):
    design = client.post("/api/designs", json={"name": "checks"}).json()
    url = f"/api/designs/{design['id']}"
    # a read-only field that differs is named even when the revision is stale too
    r = client.put(url, json={"revision": 5, "created": "2000-01-01T00:00:00Z"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "created"]
    r = client.put(url, json={"revision": 5, "name": "x"})
    assert r.status_code == 409 and r.json()["detail"][0]["ctx"]["current_revision"] == 1
    r = client.put(url, json={"revision": 1, "rolling": {"family": "sqr"}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:2] == ["body", "rolling"]
    r = client.put("/api/designs/none-such", json={"revision": 1, "name": "x"})
    assert r.status_code == 404
    assert client.get(url).json()["revision"] == 1  # none of them wrote


def test_concurrent_saves_from_one_base_one_wins(client):
    design = client.post("/api/designs", json={"name": "race"}).json()
    url = f"/api/designs/{design['id']}"
    codes: list[int] = []
    lock = threading.Lock()

    def save(i: int) -> None:
        r = client.put(url, json={"revision": 1, "notes": str(i)})
        with lock:
            codes.append(r.status_code)

    threads = [threading.Thread(target=save, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert sorted(codes) == [200] + [409] * 7
    assert client.get(url).json()["revision"] == 2
