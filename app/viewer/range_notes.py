"""A number typed into a control beyond its range is not taken silently: the tab says why.

The number box beside a viser slider (and a number input) clamps a typed value to the
control's range when it loses focus: the server sees the typed value, then the bound. An
:func:`explain_range` callback watches a control made from a core field (``field_controls``)
and, for such a value, shows in the tab's message line what was typed, the range, the
value kept and, where the control shows only a part of it, the core field's own bounds.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pydantic import BaseModel

from app.viewer.field_controls import Control, display_of, field_spec, shown_range
from app.viewer.units import NO_UNIT


def _number(value: float, unit: str) -> str:
    text = f"{value:.6g}"
    return text if unit in NO_UNIT else f"{text} {unit}"


def range_text(
    words: str,
    typed: float,
    kept: float,
    bounds: tuple[float | None, float | None],
    core: tuple[float | None, float | None],
    unit: str,
) -> str:
    """``"Ø 5000 mm is above the largest value here, 1000 mm: set to 1000 mm (the design
    allows up to 10000 mm)."``: the design's own bounds when the control shows less."""
    lo, hi = bounds
    side = (
        f"below the smallest value here, {_number(lo, unit)}"
        if lo is not None and typed < lo
        else f"above the largest value here, {_number(hi, unit)}"  # type: ignore[arg-type]
    )
    text = f"{words} {_number(typed, unit)} is {side}: set to {_number(kept, unit)}"
    if core != bounds:
        low, high = core
        if high is None:
            allowed = f"from {_number(low, unit)} up" if low is not None else "any value"
        elif not low:  # none, or zero (a length: above it)
            allowed = f"up to {_number(high, unit)}"
        else:
            allowed = f"{_number(low, unit)} to {_number(high, unit)}"
        text += f" (the design allows {allowed})"
    return text + "."


def explain_range(
    handle: Any,
    model: type[BaseModel],
    name: str,
    control: Control,
    show: Callable[[str], None],
    within: tuple[float, float] | None = None,
) -> Callable[[Any], None]:
    """The ``on_update`` callback of ``handle`` (made by ``slider_from_field`` /
    ``number_from_field`` with the same ``model``, ``name``, ``control`` and ``within``),
    to register after the tab's own: a value beyond the range shows :func:`range_text`
    through ``show`` (the tab's message), and again when the clamped value follows (the
    tab's handler clears its message on a good value)."""
    spec = field_spec(model, name)
    display = display_of(model, name, control)
    bounds = shown_range(spec, display, within)
    core = shown_range(spec, display)
    lo, hi = bounds
    pending: list[tuple[float, str]] = []  # the clamp expected next, and the note shown

    def on_update(_event: Any) -> None:
        value = float(handle.value)
        below = lo is not None and value < lo
        above = hi is not None and value > hi
        if below or above:
            kept = float(lo if below else hi)  # type: ignore[arg-type]
            text = range_text(control.words, value, kept, bounds, core, display.unit)
            pending[:] = [(kept, text)]
            show(text)
        elif pending and value == pending[0][0]:
            show(pending.pop()[1])
        else:
            pending.clear()

    return on_update


def then_note(
    fn: Callable[[Any], None], note: Callable[[Any], None] | None
) -> Callable[[Any], None]:
    """``fn`` and then ``note`` (if any) in one callback: viser runs a handle's callbacks on a
    thread pool, so only one callback orders the note after the tab's own message."""
    if note is None:
        return fn

    def both(event: Any) -> None:
        try:
            fn(event)
        finally:
            note(event)

    both.__name__ = getattr(fn, "__name__", "a callback")
    return both
