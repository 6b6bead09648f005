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

A body that passes the strict check is validated once: a route whose body is one model gets
the strictly validated instance, which FastAPI takes as it is. A body over
:data:`OFF_LOOP_BYTES` is parsed and checked on a worker thread, so that a large
upload does not hold up the cheap routes (for a body that is not one model, FastAPI's own
validation of the parsed value still runs on the event loop).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from fastapi.routing import APIRoute
from pydantic import BaseModel, TypeAdapter, ValidationError
from starlette.types import Receive, Scope, Send

from app.api.errors import error_body, error_responses
from app.core.jsontext import JSONTextError, loads

#: A body this large is parsed and strictly checked on a worker thread: on the event loop
#: that work would hold up every other request, a cheap one included, for as long as it takes
#: (below it, the hop to a thread costs about as much as the work).
OFF_LOOP_BYTES = 64 * 1024


def _parse(body: bytes) -> Any:
    """The strict JSON value of ``body``; its errors as FastAPI reports them."""
    try:
        return loads(body)
    except JSONTextError as exc:
        raise json.JSONDecodeError(exc.msg, body.decode("utf-8", "replace"), exc.pos) from None


class StrictJSONRequest(Request):
    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            body = await self.body()
            if len(body) > OFF_LOOP_BYTES:
                self._json = await run_in_threadpool(_parse, body)
            else:
                self._json = _parse(body)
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


async def _check_strict(
    request: StrictJSONRequest, adapter: TypeAdapter, model_body: bool = False
) -> None:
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
    if len(body) > OFF_LOOP_BYTES:
        errors, value = await run_in_threadpool(_strict_errors, body, adapter)
    else:
        errors, value = _strict_errors(body, adapter)
    if errors:
        raise RequestValidationError(errors, body=body)
    if value is not _INVALID and model_body:
        # Validated once: FastAPI takes an instance of the body's model as it is (its
        # validation of one is an isinstance check), instead of validating the JSON again.
        request._json = value


_INVALID = object()


def _strict_errors(body: bytes, adapter: TypeAdapter) -> tuple[list[dict[str, Any]], Any]:
    """The scalars of ``body`` (valid JSON) that only strict validation refuses, as 422
    errors at ``["body", ...]``; none when the body is valid, or wrong in lax mode too
    (FastAPI then reports it as it always does). With them the strictly validated body, or
    ``_INVALID``. (Where strict validation passes, lax validation gives the same value.)"""
    try:
        return [], adapter.validate_json(body, strict=True)
    except ValidationError as strict:
        try:
            adapter.validate_json(body)
        except ValidationError:
            return [], _INVALID
        errors = [
            {**e, "loc": ("body", *e["loc"])}
            for e in strict.errors(include_url=False)
            if e["type"] in SCALAR_TYPE_ERRORS
        ]
        return errors, _INVALID


def _is_model_body(route: APIRoute) -> bool:
    """Whether the route's body is one pydantic model, not embedded in an object."""
    params = route.dependant.body_params
    if len(params) != 1 or getattr(params[0].field_info, "embed", False):
        return False
    annotation = params[0].field_info.annotation
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


_BODY_METHODS = {"POST", "PUT", "PATCH"}


def _path_methods(app: Any, path: str) -> list[str]:
    """The methods the API documents for ``path`` (its OpenAPI operations)."""
    if app is None or not hasattr(app, "openapi"):
        return []
    methods: set[str] = set()
    for template, operations in app.openapi().get("paths", {}).items():
        if re.fullmatch(re.sub(r"\\\{[^/]+?\\\}", "[^/]+", re.escape(template)), path):
            methods.update(m.upper() for m in operations)
    if "GET" in methods:
        methods.add("HEAD")
    return sorted(methods | {"OPTIONS"}) if methods else []


def _documented_errors(path: str, endpoint: Callable[..., Any], methods: set[str]) -> list[int]:
    """The error codes every route of its kind answers: 404 for a path naming something,
    413, 422 and 503 (large bodies take turns) for a body, 503 for a heavy analysis."""
    codes = [404] if "{" in path else []
    if methods & _BODY_METHODS:
        codes += [413, 422, 503]
    elif getattr(endpoint, "studio_heavy", False):
        codes.append(503)
    return codes


class StudioRoute(APIRoute):
    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        methods = {m.upper() for m in kwargs.get("methods") or ()}
        given = kwargs.get("responses") or {}
        kwargs["responses"] = {
            **error_responses(*_documented_errors(path, endpoint, methods)),
            **given,
        }
        super().__init__(path, endpoint, **kwargs)

    async def handle(self, scope: Scope, receive: Receive, send: Send) -> None:
        """A method the path does not have: 405 with ``Allow`` listing all the path's methods
        (the path's routes are separate, each knows only its own); ``OPTIONS``: 204 with
        that ``Allow``."""
        if scope["type"] != "http" or scope["method"] in self.methods:
            await super().handle(scope, receive, send)
            return
        allow = ", ".join(_path_methods(scope.get("app"), scope["path"]) or sorted(self.methods))
        if scope["method"] == "OPTIONS":
            response: Response = Response(status_code=204, headers={"Allow": allow})
        else:
            body = error_body(("method",), f"{scope['method']} is not allowed here", "method")
            response = JSONResponse(body, status_code=405, headers={"Allow": allow})
        await response(scope, receive, send)

    def get_route_handler(self) -> Callable[[Request], Any]:
        handler = super().get_route_handler()
        adapter = _strict_body(self)
        model_body = adapter is not None and _is_model_body(self)

        async def strict_handler(request: Request) -> Response:
            studio_request = StrictJSONRequest(request.scope, request.receive)
            if adapter is not None:
                await _check_strict(studio_request, adapter, model_body)
            return await handler(studio_request)

        return strict_handler
