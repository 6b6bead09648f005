"""Re-apply one window's change to a design saved meanwhile from another (a three-way
merge of the documents): what this window changed from the revision it started on wins, the
rest is the stored design's."""

from __future__ import annotations

from typing import Any

from app.core.designs import Design

_BOOKKEEPING = ("id", "revision", "created", "updated", "schema_version", "forked_from")


def _merge(base: Any, mine: Any, theirs: Any) -> Any:
    if mine == base:
        return theirs
    if isinstance(base, dict) and isinstance(mine, dict) and isinstance(theirs, dict):
        keys = [*theirs, *(k for k in mine if k not in theirs)]
        return {k: _merge(base.get(k), mine.get(k), theirs.get(k)) for k in keys if k in mine}
    return mine  # a changed leaf (number, word, list): this window's value


def reapply(base: Design, mine: Design, stored: Design) -> Design:
    """``stored`` with the changes from ``base`` to ``mine`` applied, field by field (a field
    both changed takes ``mine``'s value); validated again as a whole (a ``ValueError`` when
    the result breaks a rule of the design)."""
    merged = _merge(base.model_dump(), mine.model_dump(), stored.model_dump())
    for name in _BOOKKEEPING:
        merged[name] = getattr(stored, name)
    return type(stored).model_validate(merged)
