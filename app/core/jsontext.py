"""Strict JSON text → value, for request bodies and design files.

Stricter than :func:`json.loads` where its leniency reaches the rest of the studio as a crash:

* a lone UTF-16 surrogate escape (``"\\ud800"``) is refused (such a string cannot be encoded
  as UTF-8: not stored, not sent back);
* nesting deeper than 200 levels is refused (``json.loads`` recurses until RecursionError);
* bytes that are not UTF-8 are refused.

Like ``json.loads`` it takes ``NaN`` / ``Infinity`` literals (a float that overflows, ``1e999``,
is ``inf``): the models' finite-number fields refuse them naming the field.  Errors are
:class:`JSONTextError` with the message, the character offset and a ``kind`` (``json_invalid``
or ``too_deep``).
"""

from __future__ import annotations

import re
from typing import Any

from pydantic_core import from_json

__all__ = ["JSONTextError", "loads"]

_POSITION = re.compile(r"^(.*) at line (\d+) column (\d+)$", re.DOTALL)


class JSONTextError(ValueError):
    def __init__(
        self, msg: str, pos: int, kind: str = "json_invalid", line: int = 1, column: int = 1
    ):
        super().__init__(msg)
        self.msg = msg
        self.pos = pos
        self.kind = kind
        self.line = line
        self.column = column


def _offset(raw: bytes, line: int, column: int) -> int:
    start = 0
    for _ in range(line - 1):
        nl = raw.find(b"\n", start)
        if nl < 0:
            break
        start = nl + 1
    return start + max(column - 1, 0)


def loads(raw: bytes | str) -> Any:
    """The value of the JSON text ``raw``; :class:`JSONTextError` if it is not strict JSON."""
    data = raw.encode("utf-8", "surrogatepass") if isinstance(raw, str) else bytes(raw)
    try:
        return from_json(data, allow_inf_nan=True)
    except ValueError as exc:
        text = str(exc)
        m = _POSITION.match(text)
        msg, line, column = (m.group(1), int(m.group(2)), int(m.group(3))) if m else (text, 1, 1)
        kind = "too_deep" if "recursion limit" in msg else "json_invalid"
        if kind == "too_deep":
            msg = "the JSON is nested too deeply"
        elif "surrogate" in msg or "hex escape" in msg:
            msg = f"invalid \\u escape (a lone UTF-16 surrogate?): {msg}"
        elif "unicode code point" in msg:
            msg = "not UTF-8 text"
        raise JSONTextError(msg, _offset(data, line, column), kind, line, column) from None
