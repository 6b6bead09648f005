"""Localhost defences at the edge: trusted Host names, same-origin writes, optional token.

A studio on ``127.0.0.1`` is still reachable from any web page the user opens:

* **DNS rebinding** - a page on ``evil.example`` whose name then resolves to 127.0.0.1 talks
  to the studio as its own origin. Its requests carry ``Host: evil.example``: only the names
  in ``Settings.trusted_hosts`` are answered (400 otherwise).
* **Cross-site writes** - a form or ``fetch`` on another site can POST (a multipart import
  needs no preflight). A state-changing request (any method but GET/HEAD/OPTIONS) and every
  viewer websocket must come from the server's own origin or one of
  ``Settings.allowed_origins`` (403 otherwise); a request without ``Origin`` (curl, scripts)
  passes unless the browser marks it ``Sec-Fetch-Site: cross-site``.
* **Other machines** - bound to a non-loopback address the studio needs ``STUDIO_TOKEN``
  (``python -m app`` refuses to start without it, and with a blank one on any address):
  ``Authorization: Bearer <token>``, or the ``studio_token`` cookie that
  ``GET /login?token=<token>`` sets (the server prints that link). ``/api/health`` stays
  open for container health checks.

One pure ASGI middleware, so it costs a few header comparisons per request.
"""

from __future__ import annotations

import hmac
import json
from collections.abc import Iterable
from http.cookies import CookieError, SimpleCookie
from urllib.parse import parse_qs, urlsplit

from starlette.types import ASGIApp, Receive, Scope, Send

from app.core.config import Settings

COOKIE = "studio_token"
LOGIN_PATH = "/login"
#: Reachable without the token: the health check (containers probe it) and the login link.
OPEN_PATHS = frozenset({"/api/health", LOGIN_PATH})
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


def host_name(host_header: str) -> str:
    """``example.org:8000`` -> ``example.org``; ``[::1]:8000`` -> ``::1`` (lower case)."""
    host = host_header.strip().lower()
    if host.startswith("["):
        return host[1 : host.find("]")] if "]" in host else host
    if host.count(":") == 1:
        return host.split(":", 1)[0]
    return host


class EdgeGuard:
    """Host check, Origin check on writes and websockets, and the optional token."""

    def __init__(self, app: ASGIApp, settings: Settings) -> None:
        self.app = app
        self.any_host = "*" in settings.trusted_hosts
        self.hosts = frozenset(h.lower() for h in settings.trusted_hosts)
        self.origins = frozenset(o.rstrip("/").lower() for o in settings.allowed_origins)
        token = configured_token(settings)
        self.token = token.encode() if token is not None else None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        kind = scope["type"]
        if kind not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        headers = _headers(scope["headers"])
        host = headers.get(b"host", b"").decode("latin-1")
        if not self.any_host and host_name(host) not in self.hosts:
            await _deny(scope, send, 400, "host", f"untrusted host {host!r}", "untrusted_host")
            return
        if (kind == "websocket" or scope["method"] not in SAFE_METHODS) and not self._same_origin(
            headers, host
        ):
            await _deny(scope, send, 403, "origin", "cross-origin request refused", "origin")
            return
        if self.token is not None and scope["path"] not in OPEN_PATHS:
            if not self._authenticated(headers):
                await _deny(
                    scope, send, 401, "authorization", "a valid studio token is needed", "token"
                )
                return
        if self.token is not None and scope["path"] == LOGIN_PATH and kind == "http":
            await self._login(scope, send)
            return
        await self.app(scope, receive, send)

    def _same_origin(self, headers: dict[bytes, bytes], host: str) -> bool:
        origin = headers.get(b"origin")
        if origin is None:
            return headers.get(b"sec-fetch-site") != b"cross-site"
        text = origin.decode("latin-1").rstrip("/").lower()
        if text in self.origins:
            return True
        parts = urlsplit(text)
        return parts.scheme in ("http", "https") and parts.netloc == host.strip().lower()

    def _authenticated(self, headers: dict[bytes, bytes]) -> bool:
        auth = headers.get(b"authorization", b"")
        if auth[:7].lower() == b"bearer " and self._matches(auth[7:].strip()):
            return True
        cookie = headers.get(b"cookie")
        if cookie is None:
            return False
        try:
            jar = SimpleCookie(cookie.decode("latin-1"))
        except CookieError:
            return False
        morsel = jar.get(COOKIE)
        return morsel is not None and self._matches(morsel.value.encode("latin-1", "replace"))

    def _matches(self, candidate: bytes) -> bool:
        return self.token is not None and hmac.compare_digest(candidate, self.token)

    async def _login(self, scope: Scope, send: Send) -> None:
        """``/login?token=...`` (already checked or carried by the cookie): set the cookie and
        go to the start page."""
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        given = (query.get("token") or [""])[0].encode()
        if given and not self._matches(given):
            await _deny(scope, send, 401, "token", "wrong studio token", "token")
            return
        headers = [(b"location", b"/"), (b"content-length", b"0")]
        if given:
            cookie = f"{COOKIE}={given.decode()}; Path=/; HttpOnly; SameSite=Strict"
            headers.append((b"set-cookie", cookie.encode()))
        await send({"type": "http.response.start", "status": 303, "headers": headers})
        await send({"type": "http.response.body", "body": b""})


class BlankToken(ValueError):
    """``STUDIO_TOKEN`` is set but blank: no request could be told apart by it."""


def configured_token(settings: Settings) -> str | None:
    """The token requests must carry, or None when none is set. A blank token (``""``, or
    only spaces) guards nothing: ``BlankToken``, which ``python -m app`` reports before it
    starts (an app built with one directly answers as without a token, as it always did)."""
    if settings.token is None:
        return None
    token = settings.token.get_secret_value()
    return token if token.strip() else None


def check_token(settings: Settings) -> None:
    """Refuse a blank ``STUDIO_TOKEN`` (``BlankToken``): set, it must guard something."""
    if settings.token is not None and configured_token(settings) is None:
        raise BlankToken(
            "STUDIO_TOKEN is set but empty: unset it (loopback only) or set it to a long "
            "random string, e.g. STUDIO_TOKEN=$(openssl rand -hex 24)"
        )


def login_url(base_url: str, settings: Settings) -> str | None:
    """The link that logs a browser in (printed by ``python -m app``), or None without a
    token (a blank one included: there is nothing to log in with)."""
    token = configured_token(settings)
    if token is None:
        return None
    return f"{base_url.rstrip('/')}{LOGIN_PATH}?token={token}"


def _headers(raw: Iterable[tuple[bytes, bytes]]) -> dict[bytes, bytes]:
    return {name: value for name, value in raw}


async def _deny(scope: Scope, send: Send, status: int, field: str, msg: str, kind: str) -> None:
    # Named like the API's 422s: the header at fault.
    if scope["type"] == "websocket":
        # Before accept, a close is answered with HTTP 403 by the server.
        await send({"type": "websocket.close", "code": 4000 + status, "reason": msg[:100]})
        return
    detail = {"loc": ["header", field], "msg": msg, "type": kind}
    body = json.dumps({"detail": [detail]}).encode()
    headers = [(b"content-type", b"application/json"), (b"content-length", b"%d" % len(body))]
    if status == 401:
        headers.append((b"www-authenticate", b'Bearer realm="studio"'))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})
