"""A headless viser client: drives a studio session without a browser; used by the viewer tests
and the benchmarks.

:class:`HeadlessClient` connects to the viser port (with the viewer's secret headers, as the
relay does) or to the studio's relay, as viser's bundled browser client does, and speaks its
wire protocol (viser 1.1.1):

- to the server: plain msgpack of a message's ``as_serializable_dict()``. The first message is
  a ``ViewerCameraMessage``: it is what makes viser announce the client (``on_client_connect``),
  so the studio builds the session's scene and GUI only after it;
- from the server: windows of messages, each one binary frame laid out as
  ``[8 bytes msgpack size][8 bytes compressed size][zstd msgpack][padding][binary buffers]``
  (see ``viser.infra._infra``). By default they are only counted (cheap: the tests need the
  session, not the frames); with ``record=True`` every window is decoded and each message kept
  as ``(arrival time, type, name or uuid)``, which is how a benchmark times a redraw.

What the user does in a browser maps to :meth:`HeadlessClient.set_value` (an input changes)
and :meth:`HeadlessClient.click` (a button). :func:`open_session` connects one client to a
:class:`~app.viewer.server.StudioViewer` and returns it with the session it opened, built.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import msgspec
import viser
import zstandard
from viser import _messages
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

if TYPE_CHECKING:
    from app.viewer.server import StudioViewer
    from app.viewer.session import StudioSession

# the subprotocol viser's server accepts: its own version, so a client of another one is refused
PROTOCOL = f"viser-v{viser.__version__}"

# A received message as recorded: (time.perf_counter() at arrival, message type, its scene
# node name or, for GUI messages, the handle's uuid; "" when it has neither).
Received = tuple[float, str, str]


def wait_for(predicate: Callable[[], Any], timeout: float = 30.0, what: str = "condition") -> Any:
    """Poll ``predicate`` until it returns something truthy and return that; raise
    ``AssertionError`` naming ``what`` after ``timeout`` seconds (the server answers on its own
    threads, so there is nothing to join). The bound is what a loaded machine may take (the
    whole suite beside a software-rendering browser on two cores), not a timing check."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.02)


def initial_camera() -> _messages.ViewerCameraMessage:
    """The camera a browser reports when it opens the page (an 800 × 600 view of the origin)."""
    return _messages.ViewerCameraMessage(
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


def decode_window(raw: bytes | bytearray, zstd: zstandard.ZstdDecompressor) -> list[dict[str, Any]]:
    """The messages of one window the server sent (their binary buffers are left out)."""
    if len(raw) < 16:
        return []
    size = int.from_bytes(raw[0:8], "little")
    csize = int.from_bytes(raw[8:16], "little")
    window = msgspec.msgpack.decode(zstd.decompress(raw[16 : 16 + csize], max_output_size=size))
    return list(window.get("messages", ()))


class HeadlessClient:
    """One browser tab without a browser (see the module docstring).

    ``received`` counts the frames the server sent, ``closed`` is set once the connection is
    gone; with ``record=True``, ``events`` lists every message received (:data:`Received`).
    """

    def __init__(
        self,
        url: str,
        *,
        record: bool = False,
        open_timeout: float = 10.0,
        headers: dict[str, str] | None = None,
    ) -> None:
        self.ws: ClientConnection = connect(
            url,
            subprotocols=[PROTOCOL],
            max_size=None,
            compression=None,
            open_timeout=open_timeout,
            additional_headers=headers,
        )
        self.received = 0
        self.closed = threading.Event()
        self.events: list[Received] = []
        self._record = record
        self._lock = threading.Lock()  # events grow on the drain thread while callers read
        self._zstd = zstandard.ZstdDecompressor()
        self._thread = threading.Thread(target=self._drain, daemon=True)
        self._thread.start()
        self.send(initial_camera())

    def send(self, message: _messages.Message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def set_value(self, handle: Any, value: Any) -> None:
        """What the browser sends when the user changes an input (or clicks a button)."""
        self.send(_messages.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def click(self, handle: Any) -> None:
        self.set_value(handle, True)

    def first_after(self, t0: float, pred: Callable[[str, str], bool]) -> float | None:
        """Arrival time of the first recorded message at or after ``t0`` (a
        ``time.perf_counter()`` value) for which ``pred(type, name or uuid)`` holds."""
        with self._lock:
            for t, kind, key in self.events:
                if t >= t0 and pred(kind, key):
                    return t
        return None

    def close(self) -> None:
        self.ws.close()
        self._thread.join(5)

    def __enter__(self) -> HeadlessClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _drain(self) -> None:
        # Reading every frame keeps the server's send queue moving, as a browser would.
        try:
            for raw in self.ws:
                now = time.perf_counter()
                self.received += 1
                if self._record and isinstance(raw, bytes | bytearray):
                    messages = decode_window(raw, self._zstd)
                    with self._lock:
                        self.events.extend(
                            (now, m.get("type", ""), str(m.get("name") or m.get("uuid") or ""))
                            for m in messages
                        )
        except ConnectionClosed:
            pass
        finally:
            self.closed.set()


def open_session(
    viewer: StudioViewer, path: str, *, record: bool = False, timeout: float = 30.0
) -> tuple[HeadlessClient, StudioSession]:
    """Connect a client to ``viewer``'s port at ``path`` (e.g.
    :func:`app.viewer.routing.upstream_path` of a design) and return it with the session it
    opened, once that session is built (its scene and GUI exist)."""
    before = set(viewer.sessions())
    client = HeadlessClient(
        f"ws://127.0.0.1:{viewer.port}{path}", record=record, headers=viewer.upstream_headers()
    )
    try:
        new = wait_for(
            lambda: set(viewer.sessions()) - before, timeout=timeout, what="the session to open"
        )
        session = viewer.session(next(iter(new)))
        if session is None:
            raise RuntimeError("the session closed as it opened")
        if not session.built.wait(timeout):
            raise TimeoutError(f"the session was not built within {timeout} s")
    except BaseException:
        client.close()
        raise
    return client, session
