"""Strict JSON text → value, for request bodies and design files.

Stricter than :func:`json.loads` where its leniency reaches the rest of the studio as a crash:

* a lone UTF-16 surrogate escape (``"\\ud800"``) is refused (such a string cannot be encoded
  as UTF-8: not stored, not sent back);
* nesting deeper than 200 levels is refused (``json.loads`` recurses until RecursionError);
* bytes that are not UTF-8 are refused (``not UTF-8 text``), wherever they are.

Like ``json.loads`` it takes ``NaN`` / ``Infinity`` literals (a float that overflows, ``1e999``,
is ``inf``): the models' finite-number fields refuse them naming the field.  Errors are
:class:`JSONTextError` with the message, the character offset ``pos`` (into the text decoded
as UTF-8), its ``line`` and 1-based character ``column``, and a ``kind`` (``json_invalid`` or
``too_deep``).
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


def _char_position(data: bytes, line: int, column: int) -> tuple[int, int]:
    """Character offset and 1-based character column of pydantic's (line, byte column)."""
    start = 0
    for _ in range(line - 1):
        nl = data.find(b"\n", start)
        if nl < 0:
            break
        start = nl + 1
    prefix = data[: start + max(column - 1, 0)].decode("utf-8", "replace")
    return len(prefix), len(prefix) - (prefix.rfind("\n") + 1) + 1


def loads(raw: bytes | str) -> Any:
    """The value of the JSON text ``raw``; :class:`JSONTextError` if it is not strict JSON."""
    data = raw.encode("utf-8", "surrogatepass") if isinstance(raw, str) else bytes(raw)
    try:
        data.decode("utf-8")  # anywhere, not only inside strings (a UTF-16 file, say)
    except UnicodeDecodeError as exc:
        pos, column = _char_position(data, 1, exc.start + 1)
        line = data.count(b"\n", 0, exc.start) + 1
        raise JSONTextError("not UTF-8 text", pos, "json_invalid", line, column) from None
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
        pos, column = _char_position(data, line, column)
        raise JSONTextError(msg, pos, kind, line, column) from None
