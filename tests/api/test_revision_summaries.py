"""The revisions list says what changed in each revision."""

from __future__ import annotations


def test_each_revision_says_what_changed(client):
    d = client.post("/api/designs", json={"name": "pipe robot", "preset": "paper-section-8"}).json()
    tracked = d["tracked"]
    tracked["pipe"]["diameter"] = 0.3
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "tracked": tracked})
    assert r.status_code == 200, r.text
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 2, "name": "pipe robot 300"})
    assert r.status_code == 200, r.text
    client.post(f"/api/designs/{d['id']}/revisions/1/restore")

    items = client.get(f"/api/designs/{d['id']}/revisions").json()["items"]
    assert [(i["revision"], i["summary"]) for i in items] == [
        (4, "pipe.diameter 300 → 250 mm; name"),
        (3, "name"),
        (2, "pipe.diameter 250 → 300 mm"),
        (1, "created"),
    ]
    page = client.get(f"/api/designs/{d['id']}/revisions", params={"limit": 1, "offset": 1})
    assert page.json()["items"] == [items[1]]
