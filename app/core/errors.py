"""One sentence for a domain error, whether it is a plain ``ValueError`` or pydantic's."""

from __future__ import annotations

from pydantic import ValidationError


def error_message(exc: ValueError) -> str:
    """Core errors read "<field>: <why>"; a ``ValidationError`` raised while a core model is
    built inside a call gives its first error in that form (without pydantic's framing)."""
    if isinstance(exc, ValidationError):
        err = exc.errors(include_url=False)[0]
        msg = str(err["msg"]).removeprefix("Value error, ")
        loc = ".".join(str(p) for p in err.get("loc", ()))
        return msg if not loc or msg.startswith(loc.split(".")[-1] + ":") else f"{loc}: {msg}"
    return str(exc)
