"""One error shape for the whole API: FastAPI's ``{"detail": [{"loc", "msg", "type"}]}``.

Domain errors from ``app.core`` (bad expressions, diverging runs, infeasible inputs) become 422
with the field they concern, so that a client never sees a 500 for a bad input: the core's
:class:`~app.core.errors.FieldError` carries that field's location, nothing parses a message.
"""

from __future__ import annotations

import itertools
import logging
import math
from collections.abc import Mapping
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field

from app.core.errors import FieldError as CoreFieldError
from app.core.errors import error_loc, error_message, field_error_of

log = logging.getLogger(__name__)


class FieldError(CoreFieldError):
    """An error of a request: a core :class:`~app.core.errors.FieldError` whose ``loc`` is the
    request's (``("body", "pipe", "diameter")``, ``("path", "design_id")``), with the HTTP
    ``status`` it answers (422 unless said otherwise) and an optional ``ctx``."""

    def __init__(
        self,
        loc: tuple[str | int, ...],
        msg: str,
        type_: str = "value_error",
        status: int = 422,
        ctx: dict[str, Any] | None = None,
    ):
        super().__init__(loc, msg, type_)
        self.status = status
        self.ctx = ctx

    def __reduce__(self):  # pickled whole: heavy routes raise it in a worker process
        return (type(self), (self.loc, self.msg, self.type, self.status, self.ctx))


class ErrorDetail(BaseModel):
    loc: list[str | int] = Field(description="Where the error is: body/path/query, then fields.")
    msg: str
    type: str


class ErrorBody(BaseModel):
    """Every error of the API: FastAPI's shape."""

    detail: list[ErrorDetail]


ERROR_DESCRIPTIONS = {
    404: "Not found: the path names no such design, revision, sweep or point.",
    409: "Conflict: the design was saved since the revision this change was based on.",
    413: "The request body is larger than the server's limit.",
    422: "Invalid input: `loc` names the field.",
    429: "Too many requests: try again after Retry-After seconds.",
    503: "The server is busy (heavy analyses or large bodies): retry after Retry-After seconds.",
    507: "The store is full (designs, revisions or sweep points).",
}


def error_responses(*codes: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` entries of the error codes a route answers."""
    return {c: {"model": ErrorBody, "description": ERROR_DESCRIPTIONS[c]} for c in codes}


def error_body(
    loc: tuple[str | int, ...], msg: str, type_: str, ctx: dict[str, Any] | None = None
) -> dict[str, Any]:
    error: dict[str, Any] = {"loc": list(loc), "msg": msg, "type": type_}
    if ctx:
        error["ctx"] = ctx
    return {"detail": [error]}


def _clean(value: Any) -> Any:
    # Validation errors echo the offending input; NaN/inf are not valid JSON.
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    return value


# An error echoes the input at fault, cut to this size: a 10⁶-item array echoed whole (and
# encoded item by item) took seconds and megabytes.
MAX_ECHO_ITEMS = 20
MAX_ECHO_CHARS = 200
MAX_ECHO_DEPTH = 4


def _brief(value: Any, depth: int = 0) -> Any:
    """``value`` (an error's ``input``) with long strings, lists and objects cut short."""
    if isinstance(value, str):
        return value if len(value) <= MAX_ECHO_CHARS else value[:MAX_ECHO_CHARS] + "…"
    if isinstance(value, dict):
        if depth >= MAX_ECHO_DEPTH:
            return "{…}"
        out = {
            _brief(str(k)): _brief(v, depth + 1)
            for k, v in itertools.islice(value.items(), MAX_ECHO_ITEMS)
        }
        if len(value) > MAX_ECHO_ITEMS:
            out["…"] = f"{len(value) - MAX_ECHO_ITEMS} more entries"
        return out
    if isinstance(value, list | tuple):
        if depth >= MAX_ECHO_DEPTH:
            return "[…]"
        items = [_brief(v, depth + 1) for v in value[:MAX_ECHO_ITEMS]]
        if len(value) > MAX_ECHO_ITEMS:
            items.append(f"… {len(value) - MAX_ECHO_ITEMS} more items")
        return items
    return value


def _with_cause(loc: tuple[str | int, ...], err: Mapping[str, Any]) -> tuple[str | int, ...]:
    """A pydantic error's ``loc``, extended by the location a core validator's
    :class:`~app.core.errors.FieldError` carries (a model's own rule names its field)."""
    inner = field_error_of(dict(err))
    if inner is None or not inner.loc or loc[-len(inner.loc) :] == inner.loc:
        return loc
    return (*loc, *inner.loc)


def core_field_error(
    exc: ValueError,
    *,
    under: tuple[str | int, ...] = ("body",),
    default: tuple[str | int, ...] = ("body",),
) -> FieldError:
    """A core error as a 422 at its field: a :class:`~app.core.errors.FieldError`'s ``loc``
    (relative to the core call's inputs, which the request names alike) below ``under``; a
    ``ValidationError`` at its first error's location; any other error at ``default``."""
    msg = error_message(exc)
    loc = error_loc(exc)
    if loc is None:
        return FieldError(default, msg, getattr(exc, "type", "value_error"))
    return FieldError((*under, *loc), msg, getattr(exc, "type", "value_error"))


def store_full_error(exc: Exception) -> FieldError:
    """The design store refused a new design or revision (StoreFull): 507, not a 500."""
    return FieldError(("body",), str(exc), "store_full", 507)


# A 422 lists at most this many errors (an array of 10⁶ bad items would otherwise echo 10⁶).
MAX_ERRORS = 50


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _validation(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = []
        for err in exc.errors()[:MAX_ERRORS]:
            err = dict(err)
            err.pop("url", None)
            err["loc"] = _with_cause(tuple(err.get("loc", ())), err)
            if "input" in err:
                err["input"] = _brief(err["input"])
            ctx = err.get("ctx")
            if ctx:
                err["ctx"] = {k: str(v) if isinstance(v, Exception) else v for k, v in ctx.items()}
            errors.append(err)
        return JSONResponse(status_code=422, content=_clean(jsonable_encoder({"detail": errors})))

    @app.exception_handler(FieldError)
    async def _field(_: Request, exc: FieldError) -> JSONResponse:
        return JSONResponse(
            status_code=exc.status, content=error_body(exc.loc, exc.msg, exc.type, exc.ctx)
        )

    @app.exception_handler(CoreFieldError)
    async def _core_field(_: Request, exc: CoreFieldError) -> JSONResponse:
        # A core call's inputs are the request body's fields of the same names.
        return JSONResponse(
            status_code=422, content=error_body(("body", *exc.loc), exc.msg, exc.type)
        )
