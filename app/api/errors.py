"""One error shape for the whole API: FastAPI's ``{"detail": [{"loc", "msg", "type"}]}``.

Domain errors from ``app.core`` (bad expressions, diverging runs, infeasible inputs) become 422
with the field they concern, so that a client never sees a 500 for a bad input.
"""

from __future__ import annotations

import itertools
import logging
import math
import re
from collections.abc import Mapping
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from app.core.errors import error_message
from app.core.tracked.mechanism import JOINT_NAMES

log = logging.getLogger(__name__)


class FieldError(Exception):
    """A request that validated structurally but is wrong for the domain: 422 naming ``loc``."""

    def __init__(
        self,
        loc: tuple[str | int, ...],
        msg: str,
        type_: str = "value_error",
        status: int = 422,
        ctx: dict[str, Any] | None = None,
    ):
        super().__init__(msg)
        self.loc = loc
        self.msg = msg
        self.type = type_
        self.status = status
        self.ctx = ctx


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


# Core validators raise "<field>: <why>" for cross-field rules (a model-level error, whose loc
# pydantic gives as the model): move the named field into loc so the 422 names it.
# "legs[0] (front-left): ..." names legs[0] too.
_NAMED = re.compile(r"^(?:Value error, )?([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?(?: \([^():]*\))?: ")

# Fields a model's validator names by their own name although they live one level down:
# a tracked design's joint limits are checked on the design, the joints are `joints.<name>`.
_CHILD_OF: dict[str, dict[str, str]] = {"tracked": dict.fromkeys(JOINT_NAMES, "joints")}


def named_loc(loc: tuple[str | int, ...], msg: str) -> tuple[str | int, ...]:
    m = _NAMED.match(msg)
    if not m:
        return loc
    name, index = m.group(1), m.group(2)
    tail: tuple[str | int, ...] = (name,) if index is None else (name, int(index))
    via = _CHILD_OF.get(loc[-1], {}).get(name) if loc and isinstance(loc[-1], str) else None
    if via is not None:
        tail = (via, *tail)
    if loc[-len(tail) :] == tail:
        return loc
    return (*loc, *tail)


def core_field_error(
    exc: ValueError,
    *,
    parents: Mapping[str, tuple[str, ...]] | None = None,
    default: tuple[str | int, ...] = ("body",),
) -> FieldError:
    """A core error "<field>: <why>" (also "<field>[i]: ..." and "<field>[i] (label): ...") as
    a 422 at that field of the request body.  ``parents`` says under which entries a field
    lives (a joint under ``joints``); any other field is a top-level one; a message that names
    no field gets ``default``."""
    msg = error_message(exc)
    m = _NAMED.match(msg)
    if m is None:
        return FieldError(default, msg)
    name, index = m.group(1), m.group(2)
    under = (parents or {}).get(name, ())
    loc = ("body", *under, name) if index is None else ("body", *under, name, int(index))
    return FieldError(loc, msg)


# Where the tracked robot's core fields live in the fit, drive and traction requests.
PIPE_FIELDS = ("diameter", "width", "height", "inclination", "shape", "orientation")
TRACKED_PARENTS = {
    **dict.fromkeys(JOINT_NAMES, ("joints",)),
    **dict.fromkeys(PIPE_FIELDS, ("pipe",)),
}


def tracked_field_error(exc: ValueError) -> FieldError:
    """A tracked core error "<field>: <why>" at the field's place in the request (a joint
    under ``joints``, a pipe field under ``pipe``)."""
    return core_field_error(exc, parents=TRACKED_PARENTS)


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
            if "input" in err:
                err["input"] = _brief(err["input"])
            ctx = err.get("ctx")
            if ctx:
                err["ctx"] = {k: str(v) if isinstance(v, Exception) else v for k, v in ctx.items()}
            err["loc"] = named_loc(tuple(err.get("loc", ())), str(err.get("msg", "")))
            errors.append(err)
        return JSONResponse(status_code=422, content=_clean(jsonable_encoder({"detail": errors})))

    @app.exception_handler(FieldError)
    async def _field(_: Request, exc: FieldError) -> JSONResponse:
        return JSONResponse(
            status_code=exc.status, content=error_body(exc.loc, exc.msg, exc.type, exc.ctx)
        )
