"""The rolling studio's Design tab for one session: preset, state, lid, legs, shell, links.

Each widget's change becomes a change of the design's data that the studio validates with
the core and shows at once (:meth:`RollingHost.edit`); a value the core refuses puts the
widget back to the stored value, and the tab says why.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from app.viewer import rolling_run as rr
from app.viewer.markdown import md_escape
from app.viewer.range_notes import then_note
from app.viewer.rolling_gui import CUSTOM, DEG, LINK_FIELDS, SHELL_FIELDS
from app.viewer.rolling_host import RollingHost


def _set_in_legs(field: str, value: float) -> Callable[[dict], None]:
    """A design data change: ``field`` of every leg set to ``value``."""

    def change(data: dict) -> None:
        for leg in data["legs"]:
            leg[field] = value

    return change


class DesignPanel:
    """The Design tab's callbacks and the preset it shows."""

    def __init__(self, host: RollingHost) -> None:
        self.host = host
        self.presets = rr.presets_for(host.rolling.family)

    def wire(self, guard: Callable[[Any], Any]) -> None:
        g = self.host.gui
        notes = {id(handle): note for handle, note in g.range_notes()}

        def noted(handle: Any, fn: Any) -> Any:  # the handler, then its range note
            return guard(then_note(fn, notes.get(id(handle))))

        g.preset.on_update(guard(self._on_preset))
        g.state.on_update(guard(self._on_state))
        g.opening.on_update(noted(g.opening, self._on_opening))
        g.all_hips.on_update(noted(g.all_hips, self._on_all_hips))
        for i, handle in enumerate(g.hips):
            handle.on_update(noted(handle, self._joint_callback(i, "hip_angle")))
        for i, handle in enumerate(g.knees):
            handle.on_update(noted(handle, self._joint_callback(i, "knee_angle")))
        for name, handle in g.shell_inputs.items():
            handle.on_update(guard(self._shell_callback(name)))
        for name, handle in g.link_inputs.items():
            handle.on_update(guard(self._link_callback(name)))

    # -- the preset shown ----------------------------------------------------------------

    def show_preset(self) -> None:
        """The design in the Design tab, with the preset it equals (or "(modified)")."""
        rolling = self.host.rolling
        self.host.gui.set_design(rolling, rr.matching_preset(rolling))
        self.show_preset_label()

    def show_preset_label(self) -> None:
        g = self.host.gui
        name = rr.matching_preset(self.host.rolling)
        g.preset.value = name or CUSTOM
        note = self.presets.get(name, "") if name else "The design differs from every preset."
        g.preset_note.content = f"<small>{md_escape(note)}</small>"

    def _on_preset(self, event: Any) -> None:
        name = event.target.value
        if name not in self.presets:  # "(modified)" is a state, not a choice
            self.show_preset_label()
            return
        # a preset replaces the robot, not the set-up of the Rolling, Runs and Walk tabs
        self.host.edit(
            f"preset {name}",
            lambda d: rr.preset(name).model_dump() | {"setup": d["setup"]},
            lambda: None,
        )
        self.show_preset()

    # -- one widget, one field -----------------------------------------------------------

    def _edit_widget(
        self, event: Any, what: str, change: Callable[[dict], None], shown: Any
    ) -> bool:
        """An edit of one widget's value: ``change(data)`` puts it into the design's data;
        if the core refuses it, the widget shows ``shown`` (the stored value) again."""

        def changed(data: dict) -> dict:
            change(data)
            return data

        def revert() -> None:
            event.target.value = shown

        if not self.host.edit(what, changed, revert):
            return False
        self.show_preset_label()
        return True

    def _on_state(self, event: Any) -> None:
        state = event.target.value
        self._edit_widget(
            event, f"state {state}", lambda d: d.update(state=state), self.host.rolling.state
        )

    def _on_opening(self, event: Any) -> None:
        value = math.radians(float(event.target.value))
        stored = self.host.rolling.shell.open_angle
        self._edit_widget(
            event, "lid opening", lambda d: d["shell"].update(open_angle=value), stored * DEG
        )

    def _on_all_hips(self, event: Any) -> None:
        value = math.radians(float(event.target.value))
        stored = self.host.rolling.legs[0].hip_angle
        what = f"all hips = {event.target.value:g}°"
        if self._edit_widget(event, what, _set_in_legs("hip_angle", value), stored * DEG):
            for handle in self.host.gui.hips:
                handle.value = float(event.target.value)

    def _joint_callback(self, index: int, field: str):
        label = "hip" if field == "hip_angle" else "knee"

        def on_joint(event: Any) -> None:
            rolling = self.host.rolling
            value = math.radians(float(event.target.value))
            stored = getattr(rolling.legs[index], field)
            if math.isclose(value, stored, abs_tol=1e-12):
                return
            what = f"{rolling.legs[index].name} {label} = {event.target.value:g}°"
            self._edit_widget(
                event, what, lambda d: d["legs"][index].update({field: value}), stored * DEG
            )

        on_joint.__name__ = f"moving leg {index + 1}'s {label}"
        return on_joint

    def _shell_callback(self, name: str):
        label, display = SHELL_FIELDS[name]

        def on_shell(event: Any) -> None:
            value = display.store(event.target.value)
            stored = getattr(self.host.rolling.shell, name)
            if math.isclose(value, stored, rel_tol=1e-12):
                return
            self._edit_widget(
                event,
                f"{label} = {event.target.value:g}",
                lambda d: d["shell"].update({name: value}),
                display.show(stored),
            )

        on_shell.__name__ = f"updating {name}"
        return on_shell

    def _link_callback(self, name: str):
        label, display = LINK_FIELDS[name]

        def on_link(event: Any) -> None:
            value = display.store(event.target.value)
            stored = getattr(self.host.rolling.legs[0], name)
            self._edit_widget(
                event,
                f"{label} = {event.target.value:g}",
                _set_in_legs(name, value),
                display.show(stored),
            )

        on_link.__name__ = f"updating {name}"
        return on_link
