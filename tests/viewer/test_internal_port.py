"""viser's own port answers the relay only: a connection without the viewer's secret (a
local process, a web page opening ``ws://127.0.0.1:PORT``) is refused in the handshake and
opens no session; the relay, which sends the secret, still opens the design's session."""

from __future__ import annotations

import urllib.error
import urllib.request

import psutil
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.core.config import Settings
from app.core.designs import InMemoryDesignRepository
from app.viewer.internal_port import InternalPort
from app.viewer.routing import upstream_path
from app.viewer.server import StudioViewer
from tests.support.live import serve_app
from tests.viewer.fake_browser import PROTOCOL, FakeBrowser, wait_for


@pytest.fixture(scope="module")
def live():
    with serve_app() as app:
        yield app


def _refused(url: str, **kwargs) -> int:
    with pytest.raises(InvalidStatus) as refused:
        connect(url, subprotocols=[PROTOCOL], open_timeout=10, **kwargs).close()
    return refused.value.response.status_code


def test_a_direct_connection_without_the_secret_is_refused(live):
    d = live.create_design()
    url = f"ws://127.0.0.1:{live.viewer.port}{upstream_path(d['id'])}"
    assert _refused(url) == 403
    assert _refused(url, origin="http://evil.example") == 403
    assert _refused(url, additional_headers={"Authorization": "Bearer guessed"}) == 403
    other = StudioViewer(settings=Settings(viser_port=0), designs=InMemoryDesignRepository())
    assert _refused(url, additional_headers=other.upstream_headers()) == 403  # not its secret
    with pytest.raises(urllib.error.HTTPError) as page:  # viser's client page too
        urllib.request.urlopen(f"http://127.0.0.1:{live.viewer.port}/", timeout=10)
    assert page.value.code == 403
    assert live.viewer.sessions() == {} and live.viewer.server.get_clients() == {}


def test_the_relay_still_opens_the_session(live):
    d = live.create_design("through the relay")
    browser = FakeBrowser(f"ws://127.0.0.1:{live.port}/viewer/{d['id']}")
    try:
        (session,) = wait_for(lambda: list(live.viewer.sessions().values()), what="session")
        assert session.built.wait(10) and session.design_id == d["id"]
        wait_for(lambda: browser.received > 0, what="frames relayed to the browser")
    finally:
        browser.close()
    wait_for(lambda: live.viewer.sessions() == {}, what="session released")


def test_the_port_is_bound_to_loopback_only(live):
    port = live.viewer.port
    listening = [
        c.laddr
        for c in psutil.Process().net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN and c.laddr.port == port
    ]
    assert listening and all(addr.ip == "127.0.0.1" for addr in listening)


def test_a_viser_that_starts_its_server_otherwise_fails_loudly(monkeypatch):
    from app.viewer import internal_port

    monkeypatch.setattr(internal_port, "_VISER_HANDLER_MODULE", "not.viser")
    with pytest.raises(internal_port.UnguardedViewerPort):
        InternalPort().start_viser(port=0, verbose=False)


def test_secrets_differ_per_viewer_and_compare_exactly():
    a, b = InternalPort(), InternalPort()
    assert a.headers() != b.headers()
    assert a.allows(a.headers()["Authorization"])
    assert not a.allows(b.headers()["Authorization"])
    assert not a.allows(None) and not a.allows("") and not a.allows("Bearer ")
