"""How the studios show stored SI values (mm, degrees) and the number inputs that do so."""

from __future__ import annotations

from dataclasses import dataclass

import viser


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


def number_input(
    gui: viser.GuiApi, label: str, value: float, display: Display, hint: str | None = None
) -> viser.GuiNumberHandle:
    """A number input showing the SI ``value`` in ``display``'s unit, step and precision."""
    handle = gui.add_number(label, display.show(value), step=display.step, hint=hint)
    handle.precision = display.precision
    return handle
