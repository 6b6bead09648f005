"""A save that meets a newer revision (the design was saved from another window) asks the
user what to do instead of dropping the change: the view already shows the stored design;
a dialog says what each window changed (the core's revision summary) and offers

* **Reload and re-apply my change** - what this window changed applied to the stored
  design (the core's three-way ``reapply``), saved;
* **Keep mine** - this window's design saved over the other (a new revision: the other
  window's stays in the history);
* **Keep theirs** - nothing saved (the stored design stays shown).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import viser

from app.core.design_merge import reapply
from app.core.designs import Design
from app.core.revision_summary import summary
from app.viewer.markdown import md_escape

RE_APPLY = "Reload and re-apply my change"
KEEP_MINE = "Keep mine"
KEEP_THEIRS = "Keep theirs"
TITLE = "Design changed in another window"


class ConflictChoice:
    """The conflict dialog of one session (at most one open)."""

    def __init__(self, session: Any) -> None:
        self.session = session
        self.modal: viser.GuiModalHandle | None = None
        self.buttons: dict[str, viser.GuiButtonHandle] = {}  # the open dialog's, by label

    def offer(self, base: Design, mine: Design) -> None:
        """``base``: the design this window's change was made on; ``mine``: the design with
        the change; the session holds the stored one, already shown."""
        s = self.session
        if s.closed.is_set():
            return
        self.close()
        stored = s.design
        theirs = summary(base, stored)
        yours = summary(base, mine)
        gui = s.client.gui
        self.modal = gui.add_modal(TITLE)
        with self.modal:
            gui.add_markdown(
                f"This design was saved from another window (now revision {stored.revision}): "
                f"**{md_escape(theirs)}**.\n\nYour change, not saved yet: "
                f"**{md_escape(yours)}**.\n\nThis window shows the stored design now."
            )
            self.buttons = {
                RE_APPLY: gui.add_button(
                    RE_APPLY, hint="Apply your change to the stored design and save it."
                ),
                KEEP_MINE: gui.add_button(
                    KEEP_MINE,
                    hint="Save this window's design over the other window's (that one stays "
                    "in the revisions).",
                ),
                KEEP_THEIRS: gui.add_button(KEEP_THEIRS, color="gray"),
            }
        self.buttons[RE_APPLY].on_click(
            s.guard(lambda _e: self._save(lambda stored: reapply(base, mine, stored)))
        )
        self.buttons[KEEP_MINE].on_click(s.guard(lambda _e: self._save(lambda _stored: mine)))
        self.buttons[KEEP_THEIRS].on_click(s.guard(lambda _e: self.close()))

    def _save(self, change: Callable[[Design], Design]) -> None:
        self.close()
        s = self.session
        try:
            saved = s.save(change)
        except ValueError as exc:  # the change does not fit the stored design
            s.report_error(f"your change could not be applied to the stored design: {exc}")
            return
        if saved and s.view is not None:
            s.view.reload()

    def close(self) -> None:
        if self.modal is not None and not self.modal.closed:
            self.modal.close()
        self.modal = None
        self.buttons = {}
