"""The relay's bounds: a browser's oversized frame closes its socket, a foreign page cannot
open one, and beyond the configured number of viewers a new one is refused."""

from __future__ import annotations

import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from app.api.limits import MAX_VIEWER_FRAME_BYTES
from app.api.routes.viewer import RelaySlots
from tests.support.live import serve_app
from tests.viewer.fake_browser import PROTOCOL, FakeBrowser, wait_for


@pytest.fixture(scope="module")
def live():
    with serve_app() as app:
        yield app


def _url(live, design_id: str) -> str:
    return f"ws://127.0.0.1:{live.port}/viewer/{design_id}"


def test_an_oversized_frame_closes_the_socket(live):
    d = live.create_design()
    with connect(_url(live, d["id"]), subprotocols=[PROTOCOL], max_size=None) as ws:
        # viser's client sends at most 512 KiB upload parts; twice the cap is refused.
        ws.send(b"\x00" * (2 * MAX_VIEWER_FRAME_BYTES))
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(1000):  # frames the viewer sent before the close
                ws.recv(timeout=10)
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 1009
    wait_for(lambda: live.viewer.sessions() == {}, what="session released")


def test_a_foreign_origin_cannot_open_the_viewer(live):
    d = live.create_design()
    with pytest.raises(InvalidStatus) as refused:
        connect(_url(live, d["id"]), subprotocols=[PROTOCOL], origin="http://evil.example")
    assert refused.value.response.status_code == 403
    # The studio page's own origin is welcome.
    browser = FakeBrowser(_url(live, d["id"]))
    try:
        wait_for(lambda: live.viewer.sessions(), what="session")
    finally:
        browser.close()
    wait_for(lambda: live.viewer.sessions() == {}, what="session released")


def test_viewers_beyond_the_limit_are_refused(live):
    d = live.create_design()
    state = live.app.state
    state.viewer_relays = RelaySlots(limit=1)
    try:
        first = FakeBrowser(_url(live, d["id"]))
        try:
            wait_for(lambda: state.viewer_relays.open == 1, what="first relay")
            with pytest.raises(InvalidStatus) as refused:  # closed before accept
                connect(_url(live, d["id"]), subprotocols=[PROTOCOL])
            assert refused.value.response.status_code == 403
        finally:
            first.close()
        wait_for(lambda: state.viewer_relays.open == 0, what="slot given back")
        again = FakeBrowser(_url(live, d["id"]))
        again.close()
    finally:
        del state.viewer_relays
