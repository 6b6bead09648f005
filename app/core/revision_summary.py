"""What changed between two revisions of a design, in one line for people:
``"pipe.diameter 250 → 300 mm; name"``.

The two documents are compared leaf by leaf (the robot's model under its field names, without
the ``tracked.`` / ``rolling.`` prefix); a number shows both values in the unit its field
declares (lengths in mm and angles in degrees, as the studio shows them); the bookkeeping
fields (id, revision, times, schema version) are left out.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pydantic import BaseModel

from app.core.designs import Design

#: At most this many changes are named; the rest are counted ("and 3 more").
MAX_NAMED = 4
_BOOKKEEPING = {"id", "revision", "created", "updated", "schema_version", "forked_from", "family"}
# the unit a field declares → (shown unit, factor from SI)
_SHOWN = {"m": ("mm", 1000.0), "rad": ("°", 180.0 / math.pi)}
_TEXT_MAX = 24


def _unit(model: type[BaseModel] | None, name: str) -> str:
    if model is None or name not in model.model_fields:
        return ""
    extra = model.model_fields[name].json_schema_extra
    return str(extra.get("unit", "")) if isinstance(extra, dict) else ""


def _number(value: float, unit: str) -> tuple[str, str]:
    """``value`` (in ``unit``, SI) as shown, and the unit shown."""
    shown, factor = _SHOWN.get(unit, (unit, 1.0))
    return f"{value * factor:.4g}", shown


def _value(value: Any) -> str:
    text = str(value)
    return text if len(text) <= _TEXT_MAX else text[: _TEXT_MAX - 1] + "…"


def _walk(path: str, old: Any, new: Any, unit: str, out: list[str]) -> None:
    if old == new:
        return
    if isinstance(old, BaseModel) and type(old) is type(new):
        for name in type(old).model_fields:
            _walk(
                f"{path}.{name}" if path else name,
                getattr(old, name),
                getattr(new, name),
                _unit(type(old), name),
                out,
            )
        return
    if isinstance(old, list | tuple) and isinstance(new, list | tuple) and len(old) == len(new):
        for i, (a, b) in enumerate(zip(old, new, strict=True)):
            key = (
                getattr(a, "name", None) if getattr(a, "name", None) == getattr(b, "name", 0) else i
            )
            _walk(f"{path}[{key}]", a, b, unit, out)
        return
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (old, new))
    if numbers:
        (before, shown), (after, _) = _number(old, unit), _number(new, unit)
        out.append(f"{path} {before} → {after} {shown}".rstrip())
    elif isinstance(old, str | bool | None) and isinstance(new, str | bool | None):
        out.append(f"{path} {_value(old)} → {_value(new)}")
    else:
        out.append(path)


def changes(old: Design, new: Design) -> list[str]:
    """The changes from ``old`` to ``new``, one text each: a number ``path a → b unit``, a
    word ``path a → b``; after the robot's, the name and the notes by their field's name."""
    robot: list[str] = []
    named: list[str] = []
    for name in type(new).model_fields:
        if name in _BOOKKEEPING or name not in type(old).model_fields:
            continue
        a, b = getattr(old, name), getattr(new, name)
        if a == b:
            continue
        if name in (old.ROBOT_FIELD, new.ROBOT_FIELD) and isinstance(a, BaseModel):
            _walk("", a, b, "", robot)
        else:
            named.append(name)
    return robot + named


def summary(old: Design | None, new: Design) -> str:
    """One line: the first ``MAX_NAMED`` changes joined by ``"; "`` ("and N more" after);
    ``"created"`` for a first revision (``old`` None), ``"no change"`` when equal."""
    if old is None:
        return "created"
    found = changes(old, new)
    if not found:
        return "no change"
    named = "; ".join(found[:MAX_NAMED])
    rest = len(found) - MAX_NAMED
    return f"{named}; and {rest} more" if rest > 0 else named


def summaries(revisions: list[int], load: Callable[[int], Design | None]) -> dict[int, str]:
    """The summary of each of ``revisions`` against the revision before it; ``load(n)`` gives
    revision ``n`` (``None`` when it is not kept: the summary is then ``""``). Each revision
    is loaded once."""
    loaded: dict[int, Design | None] = {}

    def get(n: int) -> Design | None:
        if n not in loaded:
            loaded[n] = load(n)
        return loaded[n]

    out = {}
    for n in sorted(revisions):
        new = get(n)
        if new is None:
            out[n] = ""
        elif n == 1:
            out[n] = summary(None, new)
        else:
            old = get(n - 1)
            out[n] = "" if old is None else summary(old, new)
    return out
