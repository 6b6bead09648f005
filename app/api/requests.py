"""Request bodies are parsed as strict JSON (:mod:`app.core.jsontext`).

FastAPI parses JSON bodies with ``json.loads``, which takes ``NaN`` literals, lone UTF-16
surrogates (a string that cannot be encoded again: a 500 when it is echoed or stored) and
recurses on deep nesting until RecursionError (a bare 400). :class:`StudioRoute` gives the
routes a request whose ``json()`` is strict; its errors are ``json.JSONDecodeError``, which
FastAPI turns into the usual 422 ``json_invalid`` at ``["body", <offset>]``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from fastapi import Request, Response
from fastapi.routing import APIRoute

from app.core.jsontext import JSONTextError, loads


class StrictJSONRequest(Request):
    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            body = await self.body()
            try:
                self._json = loads(body)
            except JSONTextError as exc:
                raise json.JSONDecodeError(
                    exc.msg, body.decode("utf-8", "replace"), exc.pos
                ) from None
        return self._json


class StudioRoute(APIRoute):
    def get_route_handler(self) -> Callable[[Request], Any]:
        handler = super().get_route_handler()

        async def strict_handler(request: Request) -> Response:
            return await handler(StrictJSONRequest(request.scope, request.receive))

        return strict_handler
