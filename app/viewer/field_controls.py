"""Number inputs and sliders made from a core model's field declaration.

The core declares each field once: its default, its bounds (``ge``/``gt``/``le``/``lt``),
its SI unit and symbol (``json_schema_extra``) and what it means (``description``). A
control made here takes its range, first value, unit and hint from there, shown in a
display unit (:func:`app.viewer.units.shown_as`: mm for m, degrees for rad), so a bound or
a default changed in the core reaches the studio with no second copy. What stays the
viewer's is a :class:`Control`: the label's words, the shown unit, the step and precision.

An open bound (``gt``) is the control's limit too: the core refuses the bound itself with a
message naming the field.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, get_args

import annotated_types as at
import viser
from pydantic import BaseModel
from pydantic.fields import FieldInfo

from app.viewer.units import NO_UNIT, Display, shown_as


@dataclass(frozen=True)
class FieldSpec:
    """What a core model declares about one number field (SI)."""

    name: str
    default: Any
    lower: float | None
    upper: float | None
    unit: str
    symbol: str
    description: str


@dataclass(frozen=True)
class Control:
    """The viewer's part of a control: the label's words, the unit shown (None: the field's
    SI unit), the step and the precision (digits after the point)."""

    words: str
    shown: str | None = None
    step: float | None = None
    precision: int = 4


def _constraints(info: FieldInfo) -> list[Any]:
    """The field's own constraints and those of an annotated type it is, or may be
    (``Slope | None`` with ``Slope = Annotated[float, Field(ge=…, le=…)]``)."""
    found = list(info.metadata)
    for arm in get_args(info.annotation) or (info.annotation,):
        for m in getattr(arm, "__metadata__", ()):
            found.extend(m.metadata if isinstance(m, FieldInfo) else [m])
    return found


def field_spec(model: type[BaseModel], name: str) -> FieldSpec:
    """Default, bounds, unit, symbol and description of ``model``'s field ``name``."""
    info = model.model_fields[name]
    lower = upper = None
    for m in _constraints(info):
        if isinstance(m, at.Ge):
            lower = m.ge
        elif isinstance(m, at.Gt):
            lower = m.gt
        elif isinstance(m, at.Le):
            upper = m.le
        elif isinstance(m, at.Lt):
            upper = m.lt
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    return FieldSpec(
        name=name,
        default=info.get_default(call_default_factory=True),
        lower=None if lower is None else float(lower),
        upper=None if upper is None else float(upper),
        unit=str(extra.get("unit", "")),
        symbol=str(extra.get("symbol", name)),
        description=info.description or "",
    )


def display_of(model: type[BaseModel], name: str, control: Control) -> Display:
    """How the control shows the field: its SI unit converted to ``control.shown``."""
    return shown_as(field_spec(model, name).unit, control.shown, control.step, control.precision)


def label_of(control: Control, display: Display) -> str:
    """``words [unit]`` (the words alone for a number without a unit)."""
    return control.words if display.unit in NO_UNIT else f"{control.words} [{display.unit}]"


def shown_range(
    spec: FieldSpec, display: Display, within: tuple[float, float] | None = None
) -> tuple[float | None, float | None]:
    """The field's bounds in display units, narrowed to ``within`` (display units) if given:
    a slider shows one turn of an angle the core bounds at several."""
    # rounded off (π/4 rad is 45.00000000000001°): the control's limits read as the bound
    lo = None if spec.lower is None else round(display.show(spec.lower), 9)
    hi = None if spec.upper is None else round(display.show(spec.upper), 9)
    if within is not None:
        lo = within[0] if lo is None else max(lo, within[0])
        hi = within[1] if hi is None else min(hi, within[1])
    return lo, hi


def _typed(spec: FieldSpec, display: Display, shown: float | None) -> Any:
    """An integer field shown as stored keeps integer values (its input counts)."""
    whole = isinstance(spec.default, int) and not isinstance(spec.default, bool)
    if shown is not None and whole and display.factor == 1.0:
        return int(shown)
    return shown


def number_from_field(
    gui: viser.GuiApi,
    model: type[BaseModel],
    name: str,
    control: Control,
    hint: str | None = None,
    start: float | None = None,
    **kw: Any,
) -> viser.GuiNumberHandle:
    """A number input of ``model.name``: the core's bounds as its min/max, its default as
    the first value (``start``, SI, for a field whose default is None), its description as
    the hint (unless ``hint``)."""
    spec = field_spec(model, name)
    display = display_of(model, name, control)
    lo, hi = shown_range(spec, display)
    first = spec.default if spec.default is not None else start
    if first is None:
        raise ValueError(f"{model.__name__}.{name}: no default; give the first value")
    handle = gui.add_number(
        label_of(control, display),
        _typed(spec, display, display.show(first)),
        min=_typed(spec, display, lo),
        max=_typed(spec, display, hi),
        step=display.step,
        hint=hint if hint is not None else spec.description or None,
        **kw,
    )
    handle.precision = display.precision
    return handle


def slider_from_field(
    gui: viser.GuiApi,
    model: type[BaseModel],
    name: str,
    control: Control,
    within: tuple[float, float] | None = None,
    hint: str | None = None,
    start: float | None = None,
    **kw: Any,
) -> viser.GuiSliderHandle:
    """A slider of ``model.name``: the core's bounds (narrowed to ``within``, display units)
    as its range, its default as the first value (``start``, SI, for a field whose default
    is None), its description as the hint."""
    spec = field_spec(model, name)
    display = display_of(model, name, control)
    lo, hi = shown_range(spec, display, within)
    if lo is None or hi is None or control.step is None:
        raise ValueError(f"{model.__name__}.{name}: a slider needs both bounds and a step")
    first = spec.default if spec.default is not None else start
    if first is None:
        raise ValueError(f"{model.__name__}.{name}: no default; give the first value")
    value = min(max(round(display.show(first), 9), lo), hi)
    handle = gui.add_slider(
        label_of(control, display),
        min=lo,
        max=hi,
        step=control.step,
        initial_value=value,
        hint=hint if hint is not None else spec.description or None,
        **kw,
    )
    return handle
