"""Localhost defences: trusted Host names, same-origin writes, the optional token, and the
refusal to bind a non-loopback address without one."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from app.__main__ import is_loopback, main
from app.api.main import create_app
from app.api.security import COOKIE, host_name
from app.core.config import Settings


def _app(**settings) -> TestClient:
    defaults = {"viewer_enabled": False, "storage": "memory"}
    return TestClient(create_app(Settings(**{**defaults, **settings})))


@pytest.fixture(scope="module")
def guarded():
    with _app() as c:
        yield c


@pytest.fixture(scope="module")
def design_file(guarded) -> bytes:
    """A design file as the studio exports it."""
    made = guarded.post("/api/designs", json={"name": "Exported", "family": "tracked"}).json()
    return guarded.get(f"/api/designs/{made['id']}/export").content


def test_host_names_are_parsed_without_their_port():
    assert host_name("LocalHost:8000") == "localhost"
    assert host_name("[::1]:8000") == "::1"
    assert host_name("127.0.0.1") == "127.0.0.1"
    assert host_name("::1") == "::1"


def test_a_foreign_host_header_is_refused(guarded):
    # DNS rebinding: a page on evil.example that resolves to 127.0.0.1 sends its own name.
    r = guarded.get("/api/health", headers={"Host": "evil.example"})
    assert r.status_code == 400
    assert r.json()["detail"][0]["loc"] == ["header", "host"]
    assert guarded.get("/api/presets", headers={"Host": "evil.example:8000"}).status_code == 400
    for host in ("localhost:8000", "127.0.0.1:8000", "[::1]:8000", "testserver"):
        assert guarded.get("/api/health", headers={"Host": host}).status_code == 200, host


def test_trusted_hosts_are_configurable():
    with _app(trusted_hosts=["studio.lan"]) as c:
        assert c.get("/api/health", headers={"Host": "studio.lan:8000"}).status_code == 200
        assert c.get("/api/health", headers={"Host": "localhost"}).status_code == 400
    with _app(trusted_hosts=["*"]) as c:
        assert c.get("/api/health", headers={"Host": "anything.example"}).status_code == 200


def test_a_cross_site_multipart_import_is_refused(guarded, design_file):
    files = {"file": ("d.json", design_file, "application/json")}
    before = len(guarded.get("/api/designs").json()["items"])
    for origin in ("http://evil.example", "null", "http://localhost:3000"):
        r = guarded.post("/api/designs/import", files=files, headers={"Origin": origin})
        assert r.status_code == 403, origin
        assert r.json()["detail"][0]["loc"] == ["header", "origin"]
    r = guarded.post("/api/designs/import", files=files, headers={"Sec-Fetch-Site": "cross-site"})
    assert r.status_code == 403
    assert len(guarded.get("/api/designs").json()["items"]) == before  # nothing was created


def test_same_origin_writes_and_scripts_pass(guarded, design_file):
    files = {"file": ("d.json", design_file, "application/json")}
    r = guarded.post(
        "/api/designs/import",
        files=files,
        headers={"Host": "127.0.0.1:8000", "Origin": "http://127.0.0.1:8000"},
    )
    assert r.status_code == 201, r.text
    # No Origin at all (curl, the CLI, scripts): not a browser's cross-site request.
    assert guarded.post("/api/designs/import", files=files).status_code == 201
    # Reads are not writes: a cross-origin GET is answered (the browser keeps it from the page).
    assert guarded.get("/api/health", headers={"Origin": "http://evil.example"}).status_code == 200


def test_allowed_origins_may_write():
    with _app(allowed_origins=["http://localhost:3000/"]) as c:
        body = {"name": "From the dev server", "family": "tracked"}
        r = c.post("/api/designs", json=body, headers={"Origin": "http://localhost:3000"})
        assert r.status_code == 201, r.text
        r = c.post("/api/designs", json=body, headers={"Origin": "http://localhost:3001"})
        assert r.status_code == 403


def test_a_foreign_websocket_origin_is_refused(guarded):
    from starlette.websockets import WebSocketDisconnect

    with pytest.raises(WebSocketDisconnect) as refused:
        with guarded.websocket_connect("/viewer/abc", headers={"Origin": "http://evil.example"}):
            pass
    assert refused.value.code == 4403


def test_with_a_token_every_request_needs_it():
    with _app(token="s3cret-token") as c:
        r = c.get("/api/presets")
        assert r.status_code == 401 and r.headers["www-authenticate"].startswith("Bearer")
        assert c.get("/", follow_redirects=False).status_code == 401
        assert c.get("/api/presets", headers={"Authorization": "Bearer nope"}).status_code == 401
        ok = c.get("/api/presets", headers={"Authorization": "Bearer s3cret-token"})
        assert ok.status_code == 200
        assert c.get("/api/health").status_code == 200  # container health checks stay open
        # The login link sets the cookie; later requests (and the viewer's socket) carry it.
        assert c.get("/login?token=wrong", follow_redirects=False).status_code == 401
        r = c.get("/login?token=s3cret-token", follow_redirects=False)
        assert r.status_code == 303 and r.headers["location"] == "/"
        cookie = r.headers["set-cookie"]
        assert f"{COOKIE}=s3cret-token" in cookie and "HttpOnly" in cookie
        assert "SameSite=Strict" in cookie
        assert c.get("/api/presets").status_code == 200  # the client kept the cookie
    with _app(token="s3cret-token") as c:
        from starlette.websockets import WebSocketDisconnect

        with pytest.raises(WebSocketDisconnect) as refused:
            with c.websocket_connect("/viewer/abc"):
                pass
        assert refused.value.code == 4401


def test_no_token_means_no_login_route(guarded):
    assert guarded.get("/login?token=x", follow_redirects=False).status_code == 404


def test_loopback_addresses():
    for host in ("127.0.0.1", "127.0.0.2", "::1", "[::1]", "localhost"):
        assert is_loopback(host), host
    for host in ("0.0.0.0", "::", "192.0.2.7", "studio.example"):
        assert not is_loopback(host), host


def test_binding_all_interfaces_without_a_token_refuses_to_start(monkeypatch, capsys):
    from app.core.config import get_settings

    monkeypatch.delenv("STUDIO_TOKEN", raising=False)
    monkeypatch.setenv("STUDIO_HOST", "127.0.0.1")  # restored afterwards: serve() sets both
    monkeypatch.setenv("STUDIO_PORT", "8000")
    try:
        assert main(["--host", "0.0.0.0"]) == 2  # returns before any socket is bound
    finally:
        get_settings.cache_clear()
    assert "STUDIO_TOKEN" in capsys.readouterr().err
