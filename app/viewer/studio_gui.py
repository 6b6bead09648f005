"""What both studios' GUIs show above their tabs: the design's name, its save state, errors."""

from __future__ import annotations

import viser

from app.viewer.markdown import md_escape, set_message


class StudioGui:
    """Base of :class:`~app.viewer.tracked_gui.TrackedGui` and
    :class:`~app.viewer.rolling_gui.RollingGui`: the header lines and their setters."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.gui = gui

    def _build_header(self, title: str) -> None:
        """The title (Markdown), the save state and the (hidden) error line, in this order."""
        gui = self.gui
        self.title = gui.add_markdown(title)
        self.save_state = gui.add_markdown("")  # saved / saving / not saved (autosave)
        self.status = gui.add_markdown("", visible=False)

    def set_status(self, text: str) -> None:
        set_message(self.status, text)

    def set_save_state(self, state: str, revision: int | None = None, detail: str = "") -> None:
        """``saving``, ``saved`` (with the stored revision) or ``error`` (with why)."""
        if state == "saving":
            text = "<small>… Saving</small>"
        elif state == "saved":
            text = f"<small>✓ Saved · revision {revision}</small>"
        else:
            text = f"<small>⚠ Not saved{': ' + md_escape(detail) if detail else ''}</small>"
        self.save_state.content = text
