"""Domain errors that say which input is wrong, and one sentence for any domain error.

:class:`FieldError` is the core's bad-input error: a ``ValueError`` that carries the location
of the field at fault (``("pipe", "diameter")``, ``("legs", 2)``), relative to the inputs of
the call that raised it or to the model whose validator raised it. Callers (the API, the
viewer, the CLI) read ``loc`` instead of parsing the message; the message still reads
``"<field>: <why>"`` for a person.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError


class FieldError(ValueError):
    """A bad input at ``loc`` (field names and item indices), with a readable ``msg``."""

    def __init__(self, loc: tuple[str | int, ...], msg: str, type_: str = "value_error"):
        super().__init__(msg)
        self.loc = tuple(loc)
        self.msg = msg
        self.type = type_

    def __reduce__(self):  # pickled with its location (process pools, Dask)
        return (type(self), (self.loc, self.msg, self.type))


def field_error_of(err: dict[str, Any]) -> FieldError | None:
    """The :class:`FieldError` a core validator raised behind a pydantic error entry, if any."""
    cause = (err.get("ctx") or {}).get("error")
    return cause if isinstance(cause, FieldError) else None


def error_loc(exc: ValueError) -> tuple[str | int, ...] | None:
    """Where a domain error lies: a :class:`FieldError`'s ``loc``; for a ``ValidationError``
    its first error's location (below it the field a validator named); else ``None``."""
    if isinstance(exc, FieldError):
        return exc.loc
    if isinstance(exc, ValidationError):
        errors = exc.errors(include_url=False)
        if not errors:
            return None
        loc = tuple(errors[0].get("loc", ()))
        inner = field_error_of(errors[0])
        return (*loc, *inner.loc) if inner is not None else loc
    return None


def error_message(exc: ValueError) -> str:
    """Core errors read "<field>: <why>"; a ``ValidationError`` raised while a core model is
    built inside a call gives its first error in that form (without pydantic's framing)."""
    if isinstance(exc, ValidationError):
        err = exc.errors(include_url=False)[0]
        msg = str(err["msg"]).removeprefix("Value error, ")
        loc = ".".join(str(p) for p in err.get("loc", ()))
        return msg if not loc or msg.startswith(loc.split(".")[-1] + ":") else f"{loc}: {msg}"
    return str(exc)
