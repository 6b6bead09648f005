"""The viewer behind FastAPI's port: client page, websocket relay, studio page."""

from __future__ import annotations

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.viewer.routing import upstream_path
from tests.support.live import serve_app
from tests.viewer.fake_browser import PROTOCOL, FakeBrowser, wait_for


@pytest.fixture(scope="module")
def live():
    with serve_app() as app:
        yield app


def test_pages(live):
    status, body = live.request("GET", "/")
    assert status == 200 and "Rolling quadrupeds" in body and "landing.js" in body
    design = live.create_design("A <b>bold</b> name")
    status, body = live.request("GET", f"/studio/{design['id']}")
    assert status == 200
    assert "A &lt;b&gt;bold&lt;/b&gt; name" in body and "<b>bold</b>" not in body
    assert f'src="/viewer/{design["id"]}/"' in body and 'href="/"' in body
    status, body = live.request("GET", "/studio/does-not-exist")
    assert status == 404 and "no design" in body.lower()
    status, body = live.request("GET", f"/viewer/{design['id']}/")
    assert status == 200 and body.startswith("<!doctype html>")
    assert live.request("GET", "/viewer/unknown/")[0] == 404


def test_relay_maps_the_websocket_to_its_design(live):
    a, b = live.create_design("Relay A"), live.create_design("Relay B")
    viewer = live.viewer
    browsers = []
    try:
        for d in (a, b):
            before = set(viewer.sessions())
            browsers.append(FakeBrowser(f"ws://127.0.0.1:{live.port}/viewer/{d['id']}"))
            new = wait_for(lambda before=before: set(viewer.sessions()) - before, what="session")
            session = viewer.session(next(iter(new)))
            assert session.built.wait(10)
            assert session.design_id == d["id"] and session.view is not None
            assert session.view.gui.title.content.startswith(f"**Relay {d['name'][-1]}**")
        wait_for(lambda: browsers[0].received > 0, what="frames relayed to the browser")
        assert browsers[0].ws.subprotocol == PROTOCOL
        assert len(viewer.server.get_clients()) == 2
    finally:
        for br in browsers:
            br.close()
    # closing the browser side closes the upstream side: viser drops the clients
    wait_for(lambda: viewer.server.get_clients() == {}, what="upstream closed")
    wait_for(lambda: viewer.sessions() == {}, what="sessions released")


def test_relay_refuses_unknown_designs(live):
    with pytest.raises(InvalidStatus):
        connect(f"ws://127.0.0.1:{live.port}/viewer/0123456789abcdef", subprotocols=[PROTOCOL])


def test_upstream_path_is_what_viser_sees(live):
    d = live.create_design()
    browser = FakeBrowser(f"ws://127.0.0.1:{live.port}/viewer/{d['id']}")
    try:
        wait_for(lambda: live.viewer.sessions(), what="session")
        from app.viewer.routing import request_path_of

        (cid,) = live.viewer.server.get_clients()
        assert request_path_of(live.viewer.server, cid) == upstream_path(d["id"])
    finally:
        browser.close()
    wait_for(lambda: live.viewer.sessions() == {}, what="session released")


def test_bare_viewer_sends_the_browser_to_the_start_page(live):
    # A viewer session costs memory: none is opened without a stored design.
    status, body = live.request("GET", "/viewer/")  # the redirect is followed
    assert status == 200 and "Rolling quadrupeds" in body
    before = set(live.viewer.sessions())
    with pytest.raises(InvalidStatus) as refused:  # closed before accept: HTTP 403
        connect(f"ws://127.0.0.1:{live.port}/viewer", subprotocols=[PROTOCOL])
    assert refused.value.response.status_code == 403
    assert set(live.viewer.sessions()) <= before
