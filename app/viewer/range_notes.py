"""A number typed into a control beyond its range is not taken silently: the tab says why.

The number box beside a viser slider (and a number input) clamps a typed value to the
control's range when it loses focus: the server sees the typed value, then the bound. An
:func:`explain_range` callback watches a control made from a core field (``field_controls``)
and, for such a value, shows in the tab's message line what was typed, the range, the
value kept and, where the control shows only a part of it, the core field's own bounds.
A plain number box (no slider) is wired with :func:`keep_in_range`: its tab's handler never
sees the value typed beyond the range, only the bound the box keeps.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pydantic import BaseModel

from app.viewer.field_controls import Control, display_of, field_spec, shown_range
from app.viewer.markdown import md_escape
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


class RangeNote:
    """The note of one control made from a core field (see :func:`explain_range`)."""

    def __init__(
        self,
        handle: Any,
        model: type[BaseModel],
        name: str,
        control: Control,
        show: Callable[[str], None],
        within: tuple[float, float] | None = None,
    ) -> None:
        spec = field_spec(model, name)
        self.handle = handle
        self.words = control.words
        self.show = show
        display = display_of(model, name, control)
        self.unit = display.unit
        self.bounds = shown_range(spec, display, within)
        self.core = shown_range(spec, display)
        self._pending: list[tuple[float, str]] = []  # the clamp expected next, the note shown

    def beyond(self, value: float) -> float | None:
        """The bound the control keeps for ``value`` beyond its range (None: within it)."""
        lo, hi = self.bounds
        if lo is not None and value < lo:
            return float(lo)
        if hi is not None and value > hi:
            return float(hi)
        return None

    def __call__(self, _event: Any) -> None:
        self.seen(float(self.handle.value))

    def seen(self, value: float) -> None:
        """The control took ``value``: beyond the range, the note; the bound kept after it,
        the note again (the tab's handler clears its message on a good value)."""
        kept = self.beyond(value)
        if kept is not None:
            text = range_text(self.words, value, kept, self.bounds, self.core, self.unit)
            self._pending[:] = [(kept, text)]
            self.show(text)
        elif self._pending and value == self._pending[0][0]:
            self.show(self._pending.pop()[1])
        else:
            self._pending.clear()


def explain_range(
    handle: Any,
    model: type[BaseModel],
    name: str,
    control: Control,
    show: Callable[[str], None],
    within: tuple[float, float] | None = None,
) -> RangeNote:
    """The ``on_update`` callback of ``handle`` (made by ``slider_from_field`` /
    ``number_from_field`` with the same ``model``, ``name``, ``control`` and ``within``),
    to register after the tab's own: a value beyond the range shows :func:`range_text`
    through ``show`` (the tab's message), and again when the clamped value follows (the
    tab's handler clears its message on a good value)."""
    return RangeNote(handle, model, name, control, show, within)


def keep_in_range(
    fn: Callable[[Any], None] | None, note: RangeNote | None
) -> Callable[[Any], None]:
    """For a plain number box: a value beyond the box's range is set to the bound the box
    keeps (as the browser's box does when it loses focus; also for a client that does not)
    before ``fn`` (the tab's handler, if any) takes it, and the note says why; a value within
    the range goes to ``fn`` as it is.  ``fn`` alone without a note."""
    if note is None:
        return fn if fn is not None else (lambda _event: None)

    def checked(event: Any) -> None:
        handle = note.handle
        value = float(handle.value)
        kept = note.beyond(value)
        try:
            if kept is not None:
                handle.value = int(kept) if isinstance(handle.value, int) else kept
            if fn is not None:
                fn(event)
        finally:
            note.seen(value)

    checked.__name__ = getattr(fn, "__name__", "keeping a number in its range")
    return checked


def warned(show: Callable[[str], None]) -> Callable[[str], None]:
    """A tab's message line showing a note as its refusals (``⚠`` and the text, escaped)."""
    return lambda text: show("⚠ " + md_escape(text))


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
