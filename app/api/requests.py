"""Request bodies are parsed as strict JSON (:mod:`app.core.jsontext`) and validated with
strict types.

FastAPI parses JSON bodies with ``json.loads``, which takes ``NaN`` literals, lone UTF-16
surrogates (a string that cannot be encoded again: a 500 when it is echoed or stored) and
recurses on deep nesting until RecursionError (a bare 400). :class:`StudioRoute` gives the
routes a request whose ``json()`` is strict; its errors are ``json.JSONDecodeError``, which
FastAPI turns into the usual 422 ``json_invalid`` at ``["body", <offset>]``.

FastAPI then validates the body in pydantic's lax mode, where ``true`` and ``"1.5"`` are
numbers. :class:`StudioRoute` first validates the body against the same model in strict JSON
mode (a number is a JSON number, a boolean a JSON boolean): a scalar that only the strict
check refuses is a 422 naming the field, whatever lax validation would have made of it.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import Request, Response
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from pydantic import TypeAdapter, ValidationError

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


#: What strict validation refuses and lax takes: a ``true`` or a ``"1.5"`` as a number, a number
#: as a boolean. (Strictness about containers - a list for a tuple - is not a client's error:
#: a model's own before-validator may hand its fields on as Python lists.)
SCALAR_TYPE_ERRORS = frozenset({"float_type", "int_type", "bool_type", "string_type"})


def _strict_body(route: APIRoute) -> TypeAdapter | None:
    """The route's JSON body type, to validate strictly (None: no JSON body)."""
    field = route.body_field
    if field is None or route.dependant.body_params and _is_form(route):
        return None
    info = field.field_info
    return TypeAdapter(Annotated[info.annotation, info])


def _is_form(route: APIRoute) -> bool:
    from fastapi.params import Form

    return any(isinstance(p.field_info, Form) for p in route.dependant.body_params)


async def _check_strict(request: StrictJSONRequest, adapter: TypeAdapter) -> None:
    content_type = request.headers.get("content-type", "")
    if content_type and "json" not in content_type:
        return
    body = await request.body()
    if not body:
        return
    try:
        await request.json()  # strict parsing first: its errors are FastAPI's to report
    except json.JSONDecodeError:
        return
    try:
        adapter.validate_json(body, strict=True)
    except ValidationError as strict:
        try:
            adapter.validate_json(body)
        except ValidationError:
            return  # wrong either way: FastAPI reports it as it always does
        errors = [e for e in strict.errors(include_url=False) if e["type"] in SCALAR_TYPE_ERRORS]
        if not errors:
            return
        raise RequestValidationError(
            [{**e, "loc": ("body", *e["loc"])} for e in errors], body=body
        ) from None


class StudioRoute(APIRoute):
    def get_route_handler(self) -> Callable[[Request], Any]:
        handler = super().get_route_handler()
        adapter = _strict_body(self)

        async def strict_handler(request: Request) -> Response:
            studio_request = StrictJSONRequest(request.scope, request.receive)
            if adapter is not None:
                await _check_strict(studio_request, adapter)
            return await handler(studio_request)

        return strict_handler
