"""The usual client round trips: GET → edit → PUT the whole body, and importing a design
file as a multipart upload (``curl -F file=@x.design.json``) as well as a raw JSON body."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.documents import FILE_FORMAT


@pytest.fixture(scope="module")
def client(db_client):
    """The design store behind the API on SQLite and on PostgreSQL."""
    return db_client


IGNORE = {"id", "created", "updated", "revision"}


def _create(client, **body) -> dict:
    r = client.post("/api/designs", json={"name": "Round trip", **body})
    assert r.status_code == 201, r.text
    return r.json()


def _url(design: dict) -> str:
    return f"/api/designs/{design['id']}"


# -- PUT the body a GET returned --------------------------------------------------------------


def test_get_edit_put_the_whole_body_stores_the_change(client):
    d = _create(client, preset="paper-section-8", notes="first")
    body = client.get(_url(d)).json()
    body["tracked"]["params"]["H"] = 0.1357
    body["notes"] = "second"
    r = client.put(_url(d), json=body)
    assert r.status_code == 200, r.text
    saved = r.json()
    assert saved["revision"] == 2 and saved["id"] == d["id"] and saved["created"] == d["created"]
    assert saved["tracked"]["params"]["H"] == 0.1357 and saved["notes"] == "second"
    assert client.get(_url(d)).json() == saved
    # and again from the answer of the PUT (what the studio's autosave does)
    saved["name"] = "Renamed"
    r = client.put(_url(d), json=saved)
    assert r.status_code == 200, r.text
    assert r.json()["revision"] == 3 and client.get(_url(d)).json()["name"] == "Renamed"


def test_a_rolling_fork_round_trips_with_its_read_only_fields(client):
    original = _create(client, family="sqr")
    fork = client.post(f"{_url(original)}/fork").json()
    body = client.get(_url(fork)).json()
    assert body["forked_from"] == original["id"] and body["family"] == "sqr"
    body["rolling"]["legs"][0]["l1"] = body["rolling"]["legs"][0]["l1"] * 0.9
    r = client.put(_url(fork), json=body)
    assert r.status_code == 200, r.text
    assert r.json()["rolling"] == body["rolling"] and r.json()["forked_from"] == original["id"]


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("family", "sqr", ["family", "tracked", "'sqr'", "cannot change"]),
        ("id", "0" * 32, ["id", "0" * 32, "cannot change"]),
        ("created", "2001-01-01T00:00:00Z", ["created is read-only", "2001-01-01T00:00:00+00:00"]),
        ("schema_version", 1, ["schema_version is read-only"]),
        ("forked_from", "f" * 32, ["forked_from is read-only"]),
    ],
)
def test_a_changed_read_only_field_is_422_naming_it(client, field, value, words):
    d = _create(client)
    body = client.get(_url(d)).json()
    body[field] = value
    body["name"] = "Not saved"
    r = client.put(_url(d), json=body)
    assert r.status_code == 422, r.text
    err = r.json()["detail"][0]
    assert err["loc"] == ["body", field] and err["type"] == "read_only"
    for word in words:
        assert word in err["msg"]
    assert client.get(_url(d)).json() == d  # nothing stored


def test_a_family_change_on_a_rolling_design_is_422_too(client):
    d = _create(client, family="cqr")
    body = client.get(_url(d)).json()
    body["family"] = "sqr"
    body["rolling"]["family"] = "sqr"
    r = client.put(_url(d), json=body)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "family"]
    assert client.get(_url(d)).json()["revision"] == 1


def test_updated_is_ignored_and_unknown_fields_still_refused(client):
    d = _create(client)
    body = client.get(_url(d)).json()
    body["updated"] = "2001-01-01T00:00:00Z"
    r = client.put(_url(d), json=body)
    assert r.status_code == 200, r.text
    assert r.json()["updated"] > d["updated"]

    body = {**r.json(), "colour": "red"}
    r = client.put(_url(d), json=body)
    assert r.status_code == 422
    err = r.json()["detail"][0]
    assert err["loc"] == ["body", "colour"] and err["type"] == "extra_forbidden"
    # a read-only field of the wrong type is a validation error naming it
    body = {**client.get(_url(d)).json(), "family": "hovercraft"}
    r = client.put(_url(d), json=body)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "family"]


def test_a_whole_body_from_a_stale_revision_gets_409(client):
    d = _create(client)
    mine = client.get(_url(d)).json()
    theirs = client.get(_url(d)).json()
    theirs["name"] = "Theirs"
    assert client.put(_url(d), json=theirs).status_code == 200
    mine["name"] = "Mine"
    r = client.put(_url(d), json=mine)
    assert r.status_code == 409, r.text
    err = r.json()["detail"][0]
    assert err["loc"] == ["body", "revision"] and err["ctx"]["current_revision"] == 2
    assert client.get(_url(d)).json()["name"] == "Theirs"


# -- import as a multipart upload -------------------------------------------------------------


def _exported(client, **body) -> tuple[dict, bytes]:
    d = _create(client, **body)
    r = client.get(f"{_url(d)}/export")
    assert r.status_code == 200
    return d, r.content


def _upload(client, content: bytes, filename="x.design.json"):
    return client.post(
        "/api/designs/import", files={"file": (filename, content, "application/json")}
    )


@pytest.mark.parametrize("family", ["tracked", "sqr"])
def test_a_multipart_upload_imports_as_the_raw_body_does(client, family):
    d, content = _exported(client, family=family, notes="uploaded ✓")
    raw = client.post(
        "/api/designs/import", content=content, headers={"Content-Type": "application/json"}
    )
    up = _upload(client, content)
    assert raw.status_code == up.status_code == 201, up.text
    raw, up = raw.json(), up.json()
    assert up["id"] not in (d["id"], raw["id"]) and up["revision"] == 1

    def content_of(x):
        return {k: v for k, v in x.items() if k not in IGNORE}

    assert content_of(up) == content_of(raw) == content_of(d)
    assert client.get(f"/api/designs/{up['id']}").json() == up


def test_a_text_field_and_a_byte_order_mark_are_accepted(client):
    _, content = _exported(client)
    # a part without a file name (curl -F 'file=<x.design.json')
    r = client.post("/api/designs/import", files={"file": (None, content)})
    assert r.status_code == 201, r.text
    assert _upload(client, b"\xef\xbb\xbf" + content).status_code == 201


@pytest.mark.parametrize(
    ("content", "loc", "words"),
    [
        (b"{not json", ["body", "file"], ["file 'broken.design.json'", "not valid JSON"]),
        (b"", ["body", "file"], ["file 'broken.design.json'", "empty"]),
        (b"[1]", ["body", "file"], ["file 'broken.design.json'", "JSON object"]),
        (
            b'{"format": "other", "design": {}}',
            ["body", "file", "format"],
            ["file 'broken.design.json'", "format is 'other'"],
        ),
    ],
)
def test_a_bad_uploaded_file_is_422_naming_the_file(client, content, loc, words):
    r = _upload(client, content, filename="broken.design.json")
    assert r.status_code == 422, r.text
    err = r.json()["detail"][0]
    assert err["loc"] == loc
    for word in words:
        assert word in err["msg"]


def test_bad_content_in_an_uploaded_file_names_the_field_inside_it(client):
    _, content = _exported(client)
    file = json.loads(content)
    file["design"]["tracked"]["params"]["m"] = -1
    r = _upload(client, json.dumps(file).encode())
    assert r.status_code == 422
    loc = r.json()["detail"][0]["loc"]
    assert loc[:6] == ["body", "file", "design", "tracked", "params", "m"]


def test_an_upload_without_its_one_file_field_is_422(client):
    _, content = _exported(client)
    r = client.post("/api/designs/import", files={"design": ("x.json", content)})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "design"]
    assert "one file field, 'file'" in r.json()["detail"][0]["msg"]
    r = client.post("/api/designs/import", files={"file": ("x.json", content)}, data={"a": "b"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "a"]
    r = client.post(
        "/api/designs/import",
        files=[("file", ("a.json", content)), ("file", ("b.json", content))],
    )
    assert r.status_code == 422 and "Too many files" in r.json()["detail"][0]["msg"]
    r = client.post(
        "/api/designs/import",
        content=b"--nope\r\n",
        headers={"Content-Type": "multipart/form-data"},
    )
    assert r.status_code == 422 and "multipart" in r.json()["detail"][0]["msg"]


def test_an_oversized_upload_is_422_and_an_oversized_request_413(tmp_path):
    settings = Settings(
        viewer_enabled=False, data_dir=tmp_path, max_import_bytes=4096, max_request_bytes=64 * 1024
    )
    with TestClient(create_app(settings)) as c:
        _, content = _exported(c)
        file = json.loads(content)
        assert file["format"] == FILE_FORMAT
        file["design"]["notes"] = "x" * 8000
        big = json.dumps(file).encode()
        raw = c.post("/api/designs/import", content=big)
        up = _upload(c, big, filename="big.design.json")
        assert raw.status_code == up.status_code == 422, up.text
        err = up.json()["detail"][0]
        assert err["type"] == raw.json()["detail"][0]["type"] == "too_large"
        assert err["loc"] == ["body", "file"]
        assert f"file 'big.design.json': the design file is {len(big)} bytes" in err["msg"]
        assert "at most 4096" in err["msg"]
        # as a text field: refused by the parser's bound, the same 422
        r = c.post("/api/designs/import", files={"file": (None, big)})
        assert r.status_code == 422 and r.json()["detail"][0]["type"] == "too_large"
        # a request over max_request_bytes: 413 before the upload is parsed
        file["design"]["notes"] = "x" * 100_000
        r = _upload(c, json.dumps(file).encode())
        assert r.status_code == 413
        # within the bound: imported
        file["design"]["notes"] = "small"
        assert _upload(c, json.dumps(file).encode()).status_code == 201
