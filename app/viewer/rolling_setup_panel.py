"""The rolling studio's set-up inputs for one session: the *Rolling* tab's incline and
friction, the *Runs* tab's run kind, speeds, tilt and motor functions, the *Walk* tab's gait.

They are the design's ``setup`` (:class:`~app.core.rolling.design.RollingSetup`): an edit is
validated by the core (:meth:`RollingHost.edit_setup`); a refused value shows a message
naming the field and the widget shows the stored value again.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from app.core.rolling.design import RUN_DEFAULTS
from app.viewer import rolling_run as rr
from app.viewer.callbacks import named, same_value
from app.viewer.expressions import check_feedback
from app.viewer.rolling_gui import RUN_KINDS, RUN_LABELS, SETUP_FIELDS, tilt_degrees
from app.viewer.rolling_host import RollingHost


class SetupPanel:
    """The set-up widgets' callbacks and the motor functions being typed."""

    def __init__(self, host: RollingHost) -> None:
        self.host = host
        self.texts = list(rr.PAPER_SQUARE_MOTORS)  # the motor functions as typed

    def wire(self, guard: Callable[[Any], Any]) -> None:
        g = self.host.gui
        for (part, name), handle in g.setup_inputs.items():
            handle.on_update(guard(self._setup_callback(part, name)))
        g.run_kind.on_update(guard(self._on_run_kind))
        g.speed_choice.on_update(guard(self._on_speed_choice))
        g.tilt.on_update(guard(named("changing the tilt", self._on_tilt)))
        g.walk_state.on_update(guard(named("changing the gait state", self._on_walk_state)))
        for i, handle in enumerate(g.function_texts):
            handle.on_update(guard(self._function_callback(i)))
        g.load_square.on_click(guard(named("loading the square path", self._on_load_square)))

    def show(self) -> None:
        """The stored set-up in every widget."""
        setup = self.host.rolling.setup
        self.host.gui.set_setup(setup)
        self.texts = list(setup.run.functions)  # stored ones parse: no error to show
        for i in range(len(self.texts)):
            self.host.gui.set_function_message(i, "")

    def _setup_callback(self, part: str, name: str):
        label, display = SETUP_FIELDS[(part, name)]
        host = self.host

        def on_setup(event: Any) -> None:
            shown = event.target.value
            value = display.store(shown)
            stored = getattr(getattr(host.rolling.setup, part), name)
            if same_value(value, stored):
                return

            def revert() -> None:
                event.target.value = host.gui.setup_shown(part, name, stored)

            unit = f" {display.unit}" if display.unit else ""
            if not host.edit_setup(part, f"{label} = {shown:g}{unit}", {name: value}, revert):
                return
            if part == "analysis":
                host.refresh()
            elif (part, name) == ("run", "omega"):
                host.gui.show_speed_choice(value)

        on_setup.__name__ = f"updating setup.{part}.{name}"
        return on_setup

    def _on_run_kind(self, event: Any) -> None:
        host = self.host
        stored = host.rolling.setup.run.kind
        kind = RUN_KINDS.get(event.target.value)
        if kind is None or kind == stored:
            return
        t_end, dt = RUN_DEFAULTS[kind]  # the kind's duration and step (the core's)

        def revert() -> None:
            event.target.value = RUN_LABELS[stored]

        if not host.edit_setup(
            "run", f"run {kind}", {"kind": kind, "t_end": t_end, "dt": dt}, revert
        ):
            return
        host.gui.show_run_kind(kind)
        host.gui.t_end.value = t_end
        host.gui.dt.value = dt

    def _on_speed_choice(self, event: Any) -> None:
        choice = event.target.value
        if choice not in rr.CONSTANT_SPEEDS:  # "custom": type the speed below
            return
        value = rr.CONSTANT_SPEEDS[choice]
        stored = self.host.rolling.setup.run.omega

        def revert() -> None:
            self.host.gui.show_speed_choice(stored)

        if self.host.edit_setup("run", f"speed {choice}", {"omega": value}, revert):
            self.host.gui.motor_speed.value = value

    def _on_tilt(self, event: Any) -> None:
        stored = self.host.rolling.setup.run.lam
        try:
            lam = math.radians(tilt_degrees(event.target.value))
        except ValueError:
            lam = math.nan  # refused by the core below
        if same_value(lam, stored):
            return

        def revert() -> None:
            event.target.value = self.host.gui._tilt_option(stored)

        self.host.edit_setup("run", f"tilt λ = {event.target.value}", {"lam": lam}, revert)

    def _on_walk_state(self, event: Any) -> None:
        stored = self.host.rolling.setup.gait.state
        state = event.target.value
        if state == stored:
            return

        def revert() -> None:
            event.target.value = stored

        self.host.edit_setup("gait", f"gait state {state}", {"state": state}, revert)

    # -- motor functions -----------------------------------------------------------------

    def save_functions(self) -> None:
        """Store the motor functions shown that parse (one that does not keeps its stored
        text; its message under the input says why)."""
        stored = self.host.rolling.setup.run.functions
        texts = tuple(
            text if rr.check_expression(text).ok else old
            for text, old in zip(self.texts, stored, strict=True)
        )
        if texts != stored:
            self.host.edit_setup("run", "motor functions", {"functions": texts}, lambda: None)

    def _function_callback(self, index: int):
        def on_text(event: Any) -> None:
            self.texts[index] = event.target.value
            if self.check_function(index):
                self.save_functions()

        on_text.__name__ = f"checking motor {index + 1}'s function"
        return on_text

    def check_function(self, index: int) -> bool:
        """Check motor ``index``'s function as typed; its message says what is wrong."""
        text = self.texts[index]
        check = rr.check_expression(text)
        # not the advice to prefer STEP to IF: the paper's motor functions are IFs by design
        self.host.gui.set_function_message(
            index, check_feedback(text, check, skip=("STEP for smooth",))
        )
        return check.ok

    def _on_load_square(self, _event: Any) -> None:
        for i, text in enumerate(rr.PAPER_SQUARE_MOTORS):
            self.texts[i] = text
            self.host.gui.function_texts[i].value = text
            self.check_function(i)
        self.save_functions()
