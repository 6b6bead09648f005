"""A minimal stand-in for viser's browser client: enough to open a session without Chromium.

It speaks viser's wire protocol: plain msgpack messages to the server (what the bundled client
sends), and it drains what the server sends without decoding it. Sending one
``ViewerCameraMessage`` is what makes viser announce the client (``on_client_connect``).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import msgspec
import viser
from viser import _messages
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

PROTOCOL = f"viser-v{viser.__version__}"


def wait_for(predicate: Callable[[], Any], timeout: float = 10.0, what: str = "condition") -> Any:
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.02)


class FakeBrowser:
    def __init__(self, url: str) -> None:
        self.ws: ClientConnection = connect(
            url, subprotocols=[PROTOCOL], max_size=None, compression=None, open_timeout=10
        )
        self.received = 0
        self.closed = threading.Event()
        self._thread = threading.Thread(target=self._drain, daemon=True)
        self._thread.start()
        self.send(
            _messages.ViewerCameraMessage(
                wxyz=(1.0, 0.0, 0.0, 0.0),
                position=(0.5, -0.8, 0.5),
                fov=1.0,
                near=0.01,
                far=100.0,
                image_height=600,
                image_width=800,
                look_at=(0.0, 0.0, 0.0),
                up_direction=(0.0, 0.0, 1.0),
            )
        )

    def send(self, message: _messages.Message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set_value(self, handle: Any, value: Any) -> None:
        """What the browser sends when the user changes an input (or clicks a button)."""
        self.send(_messages.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def click(self, handle: Any) -> None:
        self.set_value(handle, True)

    def close(self) -> None:
        self.ws.close()
        self._thread.join(5)

    def _drain(self) -> None:
        try:
            for _ in self.ws:
                self.received += 1
        except ConnectionClosed:
            pass
        finally:
            self.closed.set()
