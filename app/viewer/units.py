"""How the studios show stored SI values (mm, degrees) and the number inputs that do so."""

from __future__ import annotations

import math
from dataclasses import dataclass

import viser

DEG = 180.0 / math.pi

#: The studios' shown units of an SI unit: (stored, shown) → factor (``shown = stored × f``).
FACTORS: dict[tuple[str, str], float] = {
    ("m", "mm"): 1e3,
    ("s", "ms"): 1e3,
    ("rad", "°"): DEG,
    ("rad/s", "°/s"): DEG,
    ("rad/s²", "°/s²"): DEG,
    ("", "%"): 100.0,
    ("1", "–"): 1.0,
    ("m³", "dm³"): 1e3,
    ("m²", "cm²"): 1e4,
}
#: Units a label leaves out (a pure number).
NO_UNIT = ("", "1", "–")


@dataclass(frozen=True)
class Display:
    """How a stored SI value is shown: ``shown = stored * factor``."""

    unit: str
    factor: float = 1.0
    step: float | None = None
    precision: int = 4

    def show(self, si: float) -> float:
        return float(si) * self.factor

    def store(self, shown: float) -> float:
        return float(shown) / self.factor


def shown_as(si_unit: str, shown: str | None = None, step: float | None = None, precision=4):
    """The :class:`Display` of a value stored in ``si_unit`` and shown in ``shown`` (None: as
    stored); the factor is the known conversion (``ValueError`` for an unknown pair)."""
    if shown is None or shown == si_unit:
        return Display(si_unit, 1.0, step, precision)
    try:
        factor = FACTORS[(si_unit, shown)]
    except KeyError:
        raise ValueError(f"no conversion from {si_unit!r} to {shown!r}") from None
    return Display(shown, factor, step, precision)


def number_input(
    gui: viser.GuiApi, label: str, value: float, display: Display, hint: str | None = None
) -> viser.GuiNumberHandle:
    """A number input showing the SI ``value`` in ``display``'s unit, step and precision."""
    handle = gui.add_number(label, display.show(value), step=display.step, hint=hint)
    handle.precision = display.precision
    return handle
