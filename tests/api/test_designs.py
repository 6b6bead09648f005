def test_design_lifecycle(client):
    r = client.post("/api/designs", json={"name": "Pipe A", "family": "tracked", "preset": "paper-section-8"})
    assert r.status_code == 201, r.text
    d = r.json()
    assert len(d["id"]) == 32 and d["revision"] == 1
    assert d["tracked"]["params"]["H"] == 0.12

    got = client.get(f"/api/designs/{d['id']}").json()
    assert got == d

    tracked = d["tracked"]
    tracked["params"]["H"] = 0.15
    r = client.put(f"/api/designs/{d['id']}", json={"revision": 1, "name": "Pipe B", "tracked": tracked})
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
