"""The 3D viewer on the API's port: viser's client, the websocket relay, the studio page.

* ``GET /viewer/{design_id}/`` - viser's bundled client (one self-contained HTML file);
  ``GET /viewer/`` (no design) sends the browser to the start page.
* ``WS /viewer/{design_id}`` - where that client connects (its page URL without the trailing
  slash). The relay opens ``ws://127.0.0.1:VISER_PORT/design/{design_id}`` with the client's
  ``viser-v…`` subprotocol and copies frames both ways until either side closes, then closes
  the other. The upstream path tells the viewer which design this browser shows (see
  ``app.viewer.routing``). A socket without a stored design is refused (4404), so that
  every viewer session costs memory only for a design that exists.
* Bounds: a browser's frame over :data:`~app.api.limits.MAX_VIEWER_FRAME_BYTES` closes the
  socket (1009; the server refuses it while reading, the relay checks again), and at most
  ``Settings.max_viewer_connections`` relays are open at once (1013 beyond). The Origin of
  the socket is checked by :mod:`app.api.security`. The upstream connection carries the
  viewer's secret (:mod:`app.viewer.internal_port`): viser's port answers nobody else.
* ``GET /studio/{design_id}`` - the studio page: a header with the design's name and a link
  home, and the viewer (an iframe on ``/viewer/{design_id}/``) filling the rest; the page's
  script gives the iframe its ``src`` (from ``data-src``), so that it navigates once.
"""

from __future__ import annotations

import asyncio
import contextlib
import html
import logging
from collections.abc import Iterator
from functools import lru_cache
from pathlib import Path
from typing import Any

import viser
import websockets
from fastapi import APIRouter, Request, WebSocket
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.requests import HTTPConnection
from starlette.websockets import WebSocketDisconnect, WebSocketState

from app.api.limits import MAX_VIEWER_FRAME_BYTES
from app.api.paths import STATIC_DIR
from app.api.routes.pages import vocabulary_json
from app.core.designs import Design, DesignNotFound
from app.viewer.routing import (
    SOFTWARE_WEBGL,
    WEBGL_PARAM,
    is_valid_design_id,
    upstream_path,
    viewer_page_path,
)

log = logging.getLogger(__name__)

router = APIRouter(include_in_schema=False)

VISER_CLIENT = Path(viser.__file__).resolve().parent / "client" / "build" / "index.html"

# Close codes a server may send (1005/1006/1015 are reserved for "no code"/"abnormal").
_RESERVED = {1004, 1005, 1006, 1015}


@lru_cache(maxsize=1)
def _client_html() -> bytes:
    return VISER_CLIENT.read_bytes()


def _template(name: str) -> str:
    return (STATIC_DIR / name).read_text(encoding="utf-8")


def _not_found(message: str, status: int = 404) -> HTMLResponse:
    page = _template("not-found.html").replace("{{MESSAGE}}", html.escape(message))
    return HTMLResponse(page, status_code=status)


def _design(request: HTTPConnection, design_id: str) -> Design | None:
    if not is_valid_design_id(design_id):
        return None
    try:
        return request.app.state.designs.get(design_id)
    except DesignNotFound:
        return None


def _design_name(request: HTTPConnection, design_id: str) -> str | None:
    design = _design(request, design_id)
    return None if design is None else design.name


@router.get("/studio/{design_id}", response_class=HTMLResponse)
def studio_page(design_id: str, request: Request) -> Response:
    design = _design(request, design_id)
    if design is None:
        return _not_found("There is no design with this id. It may have been deleted.")
    viewer = getattr(request.app.state, "viewer", None)
    if viewer is None:
        body = '<p class="notice">The 3D viewer is disabled on this server (STUDIO_VIEWER_ENABLED=false).</p>'
    else:
        # no ``src`` yet: the page's script sets it once, with the renderer's resolution
        # (a ``src`` here and a second one there navigated the frame twice on every open)
        src = html.escape(viewer_page_path(design_id), quote=True)
        body = f'<iframe id="viewer" title="3D studio" data-src="{src}"></iframe>'
    page = (
        _template("studio.html")
        .replace("{{DESIGN_NAME}}", html.escape(design.name))
        .replace("{{FAMILY}}", design.family)
        .replace("{{VOCABULARY}}", vocabulary_json())
        .replace("{{DESIGN_ID}}", html.escape(design_id, quote=True))
        .replace("{{VIEWER}}", body)
    )
    return HTMLResponse(page, headers={"Cache-Control": "no-store"})


def _client_page(request: Request) -> Response:
    if getattr(request.app.state, "viewer", None) is None:
        return _not_found("The 3D viewer is disabled on this server.", status=503)
    return Response(_client_html(), media_type="text/html; charset=utf-8")


@router.get("/viewer/")
@router.get("/viewer")
def viewer_without_design() -> Response:
    """No design, no viewer: the start page lists the designs to open."""
    return RedirectResponse("/", status_code=303)


@router.get("/viewer/{design_id}/")
@router.get("/viewer/{design_id}")
def viewer_client(design_id: str, request: Request) -> Response:
    if _design_name(request, design_id) is None:
        return _not_found("There is no design with this id.")
    return _client_page(request)


@router.websocket("/viewer")
async def viewer_socket_without_design(websocket: WebSocket) -> None:
    await websocket.close(code=4404, reason="open a design first")


@router.websocket("/viewer/{design_id}")
async def viewer_socket(websocket: WebSocket, design_id: str) -> None:
    # a store read may wait on the database: on a worker thread, not the event loop
    if await run_in_threadpool(_design_name, websocket, design_id) is None:
        await websocket.close(code=4404, reason="unknown design")
        return
    # the studio page's "no GPU" flag travels on to the viewer (it draws that scene cheaper)
    software = websocket.query_params.get(WEBGL_PARAM) == SOFTWARE_WEBGL
    await _open_relay(websocket, upstream_path(design_id, software_webgl=software))


class RelaySlots:
    """How many relays are open; a new one beyond ``limit`` is refused."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.open = 0

    @contextlib.contextmanager
    def hold(self) -> Iterator[None]:
        self.open += 1
        try:
            yield
        finally:
            self.open -= 1


def _slots(websocket: WebSocket) -> RelaySlots:
    state = websocket.app.state
    slots = getattr(state, "viewer_relays", None)
    if slots is None:
        slots = state.viewer_relays = RelaySlots(state.settings.max_viewer_connections)
    return slots


async def _open_relay(websocket: WebSocket, path: str) -> None:
    viewer = getattr(websocket.app.state, "viewer", None)
    if viewer is None or not viewer.running:
        await websocket.close(code=1013, reason="viewer not running")
        return
    slots = _slots(websocket)
    if slots.open >= slots.limit:
        await websocket.close(code=1013, reason="too many viewers open; try again later")
        return
    with slots.hold():
        await _connect_and_relay(websocket, viewer, path)


async def _connect_and_relay(websocket: WebSocket, viewer: Any, path: str) -> None:
    offered = websocket.scope.get("subprotocols") or []
    protocols = [p for p in offered if p.startswith("viser-v")]
    uri = f"ws://127.0.0.1:{viewer.port}{path}"
    try:
        upstream = await websockets.connect(
            uri,
            additional_headers=viewer.upstream_headers(),  # viser's port refuses any other
            subprotocols=protocols or None,
            max_size=None,
            compression=None,
            open_timeout=10,
        )
    except (OSError, websockets.WebSocketException, TimeoutError) as exc:
        log.warning("viewer relay: cannot reach the viewer at %s: %s", uri, exc)
        await websocket.close(code=1011, reason="viewer unreachable")
        return
    await websocket.accept(subprotocol=upstream.subprotocol)
    await _relay(websocket, upstream)


async def _relay(websocket: WebSocket, upstream: websockets.ClientConnection) -> None:
    async def browser_to_viewer() -> None:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                return
            data = message.get("bytes")
            if data is None:
                data = message.get("text")
            if data is None:
                continue
            size = len(data) if isinstance(data, bytes) else len(data.encode())
            if size > MAX_VIEWER_FRAME_BYTES:
                await websocket.close(code=1009, reason="message too big")
                return
            await upstream.send(data)

    async def viewer_to_browser() -> None:
        async for data in upstream:
            if isinstance(data, bytes):
                await websocket.send_bytes(data)
            else:
                await websocket.send_text(data)

    tasks = {
        asyncio.create_task(browser_to_viewer(), name="relay-browser-to-viewer"),
        asyncio.create_task(viewer_to_browser(), name="relay-viewer-to-browser"),
    }
    try:
        done, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        for task in pending:
            task.cancel()
        await asyncio.gather(*pending, return_exceptions=True)
        for task in done:
            exc = task.exception()
            if exc is not None and not isinstance(
                exc, WebSocketDisconnect | websockets.ConnectionClosed | RuntimeError
            ):
                log.warning("viewer relay: %s ended with %r", task.get_name(), exc)
    finally:
        for task in tasks:
            task.cancel()
        with contextlib.suppress(Exception):
            await upstream.close()
        if websocket.client_state == WebSocketState.CONNECTED:
            code = upstream.close_code
            if code is None or code in _RESERVED or not (1000 <= code < 5000):
                code = 1001 if code in (None, 1005, 1006) else 1011
            with contextlib.suppress(Exception):
                await websocket.close(code=code, reason=(upstream.close_reason or "")[:120])
