"""viser's own port, reachable by the studio's relay only: loopback, and a secret per viewer.

viser serves its websocket (and its client page) on a port of its own, with no Origin or
token check. Bound to 127.0.0.1 it is still open to every local user, and to any web page the
user opens (browsers let a page open a websocket to ``ws://127.0.0.1:PORT``). So each viewer
makes a random secret, and the opening handshake of every connection to viser's port must
carry it (``Authorization: Bearer <secret>``): without it viser's server answers 403 and no
websocket is opened. Only the relay (``app.api.routes.viewer``) knows it, from
:meth:`InternalPort.headers`; a browser cannot set that header on a websocket.

viser 1.1.1 has no hook for this: it starts its server with ``websockets.asyncio.server.serve``
(viser's own ``process_request`` serves the client page). :meth:`InternalPort.start_viser`
wraps that call while viser starts, putting the check in front of viser's ``process_request``,
and fails loudly if viser started its server some other way (the port would be unguarded).
"""

from __future__ import annotations

import contextlib
import hmac
import http
import secrets
import threading
from collections.abc import Callable, Iterator
from typing import Any

import viser
import websockets.asyncio.server

HOST = "127.0.0.1"
_VISER_HANDLER_MODULE = "viser.infra._infra"
_patching = threading.Lock()  # one viser start at a time swaps websockets' serve


class UnguardedViewerPort(RuntimeError):
    """viser did not start its server through the guarded call."""


class InternalPort:
    """The secret of one viewer's internal port, and the start of a viser server behind it."""

    def __init__(self) -> None:
        self._token = secrets.token_urlsafe(32)
        self._expected = f"Bearer {self._token}".encode()

    def headers(self) -> dict[str, str]:
        """What the relay's connection to viser sends (and nobody else knows)."""
        return {"Authorization": f"Bearer {self._token}"}

    def allows(self, authorization: str | None) -> bool:
        return authorization is not None and hmac.compare_digest(
            authorization.encode("latin-1", "replace"), self._expected
        )

    def start_viser(self, **kwargs: Any) -> viser.ViserServer:
        """``viser.ViserServer(host=127.0.0.1, **kwargs)`` whose port refuses every request
        without this secret."""
        guarded: list[bool] = []
        with self._serving_guarded(guarded):
            server = viser.ViserServer(host=HOST, **kwargs)
        if not guarded:
            server.stop()
            raise UnguardedViewerPort(
                "viser started its server without websockets' serve(): its port would be open "
                "to any local client (check the pinned viser version)"
            )
        return server

    @contextlib.contextmanager
    def _serving_guarded(self, guarded: list[bool]) -> Iterator[None]:
        original = websockets.asyncio.server.serve

        def serve(handler: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
            if getattr(handler, "__module__", None) == _VISER_HANDLER_MODULE:
                kwargs["process_request"] = self._check(kwargs.get("process_request"))
                guarded.append(True)
            return original(handler, *args, **kwargs)

        with _patching:
            websockets.asyncio.server.serve = serve  # type: ignore[misc,assignment]
            try:
                yield
            finally:
                websockets.asyncio.server.serve = original  # type: ignore[misc]

    def _check(self, inner: Callable[..., Any] | None) -> Callable[..., Any]:
        def process_request(connection: Any, request: Any) -> Any:
            if not self.allows(request.headers.get("Authorization")):
                return connection.respond(
                    http.HTTPStatus.FORBIDDEN,
                    "This is the studio's internal viewer port; open the studio instead.\n",
                )
            return None if inner is None else inner(connection, request)

        return process_request
