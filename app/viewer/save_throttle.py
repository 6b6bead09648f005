"""Throttled saving of a session's edits: at most one save per :data:`SAVE_DELAY_S` while a
slider is dragged, and the last state is always saved (also when the tab closes).

Owned by the tracked studio's Fit tab (``tracked_fit_panel.FitPanel``) and the rolling
studio: an edit is shown at once and calls
:meth:`SaveThrottle.schedule`; the first edit of a burst starts a timer, the timer's
:meth:`flush` (on the session lock, through ``session.call``) saves whatever is current
then, so one drag makes a handful of revisions instead of one per slider event. A burst
that ends inside the window is saved when the timer fires; :meth:`close` (a session
closer) saves an edit still pending.

``save`` is called on the session lock and does the actual store (it compares with the
stored design itself, so a slider moved and back stores nothing).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any

from app.viewer.callbacks import named

log = logging.getLogger(__name__)

SAVE_DELAY_S = 0.3  # at most one save per this while edits keep coming (the Fit tab's figure)


class SaveThrottle:
    """Coalesces a session's saves; ``pending`` while an edit is not saved yet.

    ``timer_factory(delay_s, fn)`` makes the timer (``threading.Timer``: a test may pass a
    timer it fires itself, so that it needs no clock)."""

    timer_factory: Callable[[float, Callable[[], None]], Any] = threading.Timer

    def __init__(
        self,
        session: Any,
        save: Callable[[], None],
        *,
        delay_s: float = SAVE_DELAY_S,
        what: str = "saving the design",
        on_schedule: Callable[[], None] | None = None,
    ) -> None:
        self.session = session
        self.delay_s = delay_s
        self._save = save
        self._what = what
        self._on_schedule = on_schedule
        self._pending = False
        self._timer: threading.Timer | None = None

    @property
    def pending(self) -> bool:
        return self._pending

    def schedule(self) -> None:
        """Save soon: within ``delay_s`` of the first unsaved edit (call on the session lock)."""
        self._pending = True
        if self._on_schedule is not None:
            self._on_schedule()
        if self._timer is None:
            timer = self.timer_factory(self.delay_s, self._from_timer)
            timer.daemon = True
            timer.name = f"studio-save-{getattr(self.session, 'client_id', '')}"
            self._timer = timer
            timer.start()

    def _from_timer(self) -> None:
        self.session.call(named(self._what, lambda: self.flush()))

    def flush(self) -> None:
        """Save the pending edit now (on the session lock); nothing if none is pending."""
        self.cancel()
        if not self._pending:
            return
        self._pending = False
        self._save()

    def save_now(self) -> None:
        """Save now whether an edit is pending or not (the store compares itself); clears
        a pending edit and its timer."""
        self.cancel()
        self._pending = False
        self._save()

    def cancel(self) -> None:
        """Stop the timer (a pending edit stays pending)."""
        timer, self._timer = self._timer, None
        if timer is not None:
            timer.cancel()

    def drop(self) -> None:
        """Forget the pending edit (the view was reloaded from the store)."""
        self.cancel()
        self._pending = False

    def close(self) -> None:
        """A session closer: save an edit still pending (a tab closed right after a drag)."""
        self.cancel()
        if self._pending and getattr(self.session, "design", None) is not None:
            try:
                self.flush()
            except Exception:
                log.exception(
                    "session %s: saving the last edit failed",
                    getattr(self.session, "client_id", "?"),
                )
