"""Request-size and memory bounds at the edge.

* A body over ``Settings.max_request_bytes`` gets 413 before it is read whole (streamed
  bodies without Content-Length too).
* A *large* body (over ``Settings.large_body_bytes``) is read and handled only while it holds
  one of ``Settings.max_large_bodies`` slots: sixteen clients sending 8 MB each at once would
  otherwise hold sixteen bodies and their parsed JSON in memory together. A request that
  cannot get a slot within :data:`LARGE_BODY_WAIT_S` gets 503 with ``Retry-After``.
* :func:`server_limits` gives uvicorn the connection cap and the websocket frame cap
  (:data:`MAX_VIEWER_FRAME_BYTES`), so that the server that runs the app enforces them while
  reading, before a frame or connection costs memory (and names its HTTP parser and loop).
"""

from __future__ import annotations

import asyncio
import json
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.core.config import Settings

#: Largest websocket message a browser may send to the viewer. viser's client sends small
#: msgpack messages (GUI values, camera moves, a few hundred bytes) and file uploads in
#: 512 KiB parts (``UploadButton.tsx``); 1 MiB leaves room for the part's envelope and is
#: 1/50 of viser's own 50 MiB limit.
MAX_VIEWER_FRAME_BYTES = 1024 * 1024
#: How long a large body waits for a slot before it is refused with 503 (s).
LARGE_BODY_WAIT_S = 5.0


def server_limits(settings: Settings) -> dict[str, Any]:
    """uvicorn options from the settings: the HTTP parser and event loop, the connection cap,
    the websocket frame cap and the access log (``python -m app`` and the test servers run
    with them)."""
    return {
        "http": "httptools",  # pinned: the C parser; h11 (pure Python) cost 0.1 ms per request
        # pinned, not "auto" (which falls back silently): asyncio's own socket transport and
        # selector were a fifth of the event loop's time under load on the design writes
        "loop": "uvloop",
        "ws_max_size": MAX_VIEWER_FRAME_BYTES,
        "limit_concurrency": settings.max_connections,
        "access_log": settings.access_log,
    }


class BodySizeLimitMiddleware:
    """Pure ASGI middleware, so it also guards streamed bodies without Content-Length."""

    def __init__(
        self,
        app: ASGIApp,
        max_bytes: int,
        large_bytes: int | None = None,
        max_large: int = 2,
        wait_s: float = LARGE_BODY_WAIT_S,
    ) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.large_bytes = max_bytes if large_bytes is None else min(large_bytes, max_bytes)
        self.slots = asyncio.Semaphore(max_large)
        self.wait_s = wait_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length, chunked = _body_framing(scope)
        if chunked:
            await self._streamed(scope, receive, send)
            return
        if length > self.max_bytes:
            await _reject(send, 413, self.max_bytes)
            return
        if length <= self.large_bytes:
            # The server delivers exactly Content-Length bytes: nothing to count.
            await self.app(scope, receive, send)
            return
        if not await self._acquire():  # large: wait for a slot before reading a byte
            await _reject(send, 503, self.max_bytes)
            return
        try:
            await self.app(scope, receive, send)
        finally:
            self.slots.release()

    async def _streamed(self, scope: Scope, receive: Receive, send: Send) -> None:
        """A chunked body, read here up to the limit (413 past it, a slot once it is large)
        and handed on whole, so that the app never sees a body cut short."""
        chunks: list[bytes] = []
        received = 0
        holding = False
        try:
            while True:
                message = await receive()
                if message["type"] != "http.request":
                    return  # the client went away
                body = message.get("body", b"")
                received += len(body)
                if received > self.max_bytes:
                    await _reject(send, 413, self.max_bytes)
                    return
                if received > self.large_bytes and not holding:
                    if not await self._acquire():
                        await _reject(send, 503, self.max_bytes)
                        return
                    holding = True
                chunks.append(body)
                if not message.get("more_body", False):
                    break
            whole: Message = {"type": "http.request", "body": b"".join(chunks), "more_body": False}
            chunks.clear()
            delivered = False

            async def replay() -> Message:
                nonlocal delivered
                if not delivered:
                    delivered = True
                    return whole
                return await receive()

            await self.app(scope, replay, send)
        finally:
            if holding:
                self.slots.release()

    async def _acquire(self) -> bool:
        try:
            await asyncio.wait_for(self.slots.acquire(), self.wait_s)
        except TimeoutError:
            return False
        return True


def _body_framing(scope: Scope) -> tuple[int, bool]:
    """(Content-Length or 0, whether the body is chunked)."""
    length, chunked = 0, False
    for name, value in scope.get("headers", []):
        if name == b"content-length":
            try:
                length = int(value)
            except ValueError:
                chunked = True  # unknown length: read and count it
        elif name == b"transfer-encoding":
            chunked = True
    return length, chunked


async def _reject(send: Send, status: int, max_bytes: int) -> None:
    if status == 413:
        msg, kind = f"request body larger than {max_bytes} bytes", "too_large"
    else:
        msg, kind = "too many large requests at once; retry shortly", "busy"
    body = json.dumps({"detail": [{"loc": ["body"], "msg": msg, "type": kind}]}).encode()
    headers = [(b"content-type", b"application/json"), (b"content-length", b"%d" % len(body))]
    if status == 503:
        headers.append((b"retry-after", b"1"))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})
