"""One studio session per connected browser client.

A session owns everything of one client: its design copy (loaded from the repository on
connect, saved back on every edit), its scene and GUI (``client.scene`` / ``client.gui``,
never the server's), its threads. It is built when viser announces the client and closed
when the client disconnects (tab closed, reload): closing stops its threads and drops its
state, so nothing of a closed tab stays alive.

Isolation: every viser callback of a session goes through :meth:`StudioSession.guard`,
which serializes the session's callbacks (one lock per session, never a global one), drops
programmatic echoes (``event.client is None``: setting ``handle.value`` from Python fires
the handle's own callbacks), and catches exceptions: the traceback goes to the log, the
message to this session's GUI, and no other session notices.
"""

from __future__ import annotations

import functools
import logging
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

import viser

from app.core.config import Settings
from app.core.designs import (
    ROLLING_FAMILIES,
    Design,
    DesignNotFound,
    DesignRepository,
    RevisionConflict,
)
from app.viewer.conflict_choice import ConflictChoice

log = logging.getLogger(__name__)


class StudioSession:
    def __init__(
        self,
        client: viser.ClientHandle,
        *,
        designs: DesignRepository,
        settings: Settings,
        design_id: str | None,
    ) -> None:
        self.client = client
        self.client_id = client.client_id
        self.designs = designs
        self.settings = settings
        self.design_id = design_id
        self.design: Design | None = None
        self.lock = threading.RLock()
        self.closed = threading.Event()
        self.built = threading.Event()
        self.disposed = threading.Event()
        self.errors: list[str] = []  # messages shown to this client (for tests and logs)
        self.build_s = 0.0  # wall time of build(): loading the design, scene and GUI
        self.view: Any = None  # the family's studio (TrackedStudio, RollingStudio)
        self._closers: list[Callable[[], None]] = []
        self._message: viser.GuiMarkdownHandle | None = None
        self.conflict_choice = ConflictChoice(self)

    # -- life cycle ----------------------------------------------------------------------

    def build(self) -> None:
        """Load the design and build the client's scene and GUI (on a worker thread)."""
        started = time.perf_counter()
        try:
            with self.lock:
                if self.closed.is_set():
                    return
                self.client.gui.configure_theme(
                    control_width="large", show_share_button=False, show_logo=False
                )
                # docked: the 3D view ends where the panel begins (the robot is framed in
                # what is visible, no pixels drawn under the panel; the user can resize it)
                self.client.gui.main_panel.dock_right()
                if self.design_id is None:
                    self._show_page_message(
                        "**No design selected.** Open a design from the "
                        "[Locomotion Studio start page](/)."
                    )
                    return
                try:
                    self.design = self.designs.get(self.design_id)
                except DesignNotFound:
                    from app.viewer.view_state_keeper import forget

                    forget(self.client, self.design_id)  # its view state goes with it
                    self._show_page_message(
                        "**This design does not exist (any more).** Go back to the "
                        "[start page](/) to open or create one."
                    )
                    return
                if self.design.family == "tracked":
                    from app.viewer.tracked_studio import TrackedStudio

                    self.view = TrackedStudio(self)
                    self.view.build()
                elif self.design.family in ROLLING_FAMILIES:
                    from app.viewer.rolling_studio import RollingStudio

                    self.view = RollingStudio(self)
                    self.view.build()
                else:  # pragma: no cover - every family has a studio
                    self._show_page_message(f"The {self.design.family} family has no studio yet.")
                    return
                self._keep_view_state()
        except Exception as exc:
            self.report_error("building the studio failed", exc)
        finally:
            self.build_s = time.perf_counter() - started
            self.built.set()

    def _keep_view_state(self) -> None:
        """Restore the view of the last visit (camera, colour mode, result, playback time)
        and keep it up to date (:mod:`app.viewer.view_state_keeper`)."""
        from app.viewer.view_state_keeper import ViewStateKeeper

        if self.closed.is_set() or self.view is None or self.view.scene is None:
            return
        self.view.view_keeper = keeper = ViewStateKeeper(self, self.view)
        keeper.start()

    def close(self) -> None:
        """Release the session: stop its threads and drop its state.

        Called on viser's event loop, so it must not wait: it marks the session closed
        (every guarded callback and thread checks that) and disposes of the state on a
        short-lived thread once a callback that may still be running has let go of the lock.
        """
        if self.closed.is_set():
            return
        self.closed.set()
        threading.Thread(
            target=self._dispose, name=f"studio-close-{self.client_id}", daemon=True
        ).start()

    def _dispose(self) -> None:
        with self.lock:
            for fn in reversed(self._closers):
                try:
                    fn()
                except Exception:
                    log.exception("closing session %s: a cleanup step failed", self.client_id)
            self._closers.clear()
            self.view = None
            self.design = None
            self._message = None
        self.disposed.set()

    def add_closer(self, fn: Callable[[], None]) -> None:
        self._closers.append(fn)

    # -- isolation -----------------------------------------------------------------------

    def guard(self, fn: Callable[[Any], None]) -> Callable[[Any], None]:
        """Wrap a viser GUI/scene callback: per-session lock, echo filter, error isolation."""

        @functools.wraps(fn)
        def wrapper(event: Any) -> None:
            if self.closed.is_set():
                return
            if getattr(event, "client", self.client) is None:
                return  # our own programmatic update echoing back
            self.call(fn, event)

        return wrapper

    def call(self, fn: Callable[..., Any], *args: Any) -> Any:
        """Run ``fn`` under the session lock; report (not raise) what it raises."""
        if self.closed.is_set():
            return None
        try:
            with self.lock:
                if self.closed.is_set():
                    return None
                return fn(*args)
        except Exception as exc:
            self.report_error(getattr(fn, "__name__", "a callback") + " failed", exc)
            return None

    def report_error(self, what: str, exc: BaseException | None = None) -> None:
        """Log the traceback; show the message in this client's GUI only."""
        detail = f"{type(exc).__name__}: {exc}" if exc is not None else ""
        if exc is not None:
            log.error(
                "session %s (design %s): %s\n%s",
                self.client_id,
                self.design_id,
                what,
                "".join(traceback.format_exception(exc)),
            )
        else:
            log.error("session %s (design %s): %s", self.client_id, self.design_id, what)
        message = f"{what}: {detail}" if detail else what
        self.errors.append(message)
        if self.closed.is_set():
            return
        try:
            self.client.add_notification(
                "Something went wrong", message, color="red", auto_close_seconds=10.0
            )
            if self.view is not None and hasattr(self.view, "show_error"):
                self.view.show_error(message)
        except Exception:
            log.exception("session %s: could not show the error", self.client_id)

    def notify(self, title: str, body: str, *, color: str = "blue") -> None:
        if self.closed.is_set():
            return
        self.client.add_notification(title, body, color=color, auto_close_seconds=8.0)

    # -- persistence ---------------------------------------------------------------------

    def save(self, change: Callable[[Design], Design]) -> bool:
        """Apply ``change`` to the design and store it.

        On a revision conflict (the design was saved elsewhere meanwhile, e.g. in another
        tab) the stored design is reloaded, the view refreshed and ``False`` returned; a
        dialog offers to re-apply the change to it or to keep this window's design
        (:mod:`app.viewer.conflict_choice`).
        """
        assert self.design is not None
        new = change(self.design)
        self._save_state("saving")
        try:
            self.design = self.designs.update(new, base_revision=self.design.revision)
            self._save_state("saved")
            return True
        except RevisionConflict:
            base = self.design
            self.design = self.designs.get(self.design.id)
            if self.view is not None:
                self.view.reload()
            self._save_state("saved")
            self.conflict_choice.offer(base, new)  # re-apply, keep mine or theirs
            return False
        except DesignNotFound:
            self._save_state("error", "the design was deleted")
            self.report_error("this design was deleted; the change was not saved")
            return False
        except Exception:
            self._save_state("error", "the store failed, see the message")
            raise

    def _save_state(self, state: str, detail: str = "") -> None:
        show = getattr(self.view, "show_save_state", None)
        if show is not None and not self.closed.is_set():
            show(state, detail)

    # -- helpers -------------------------------------------------------------------------

    def _show_page_message(self, text: str) -> None:
        if self._message is None:
            self._message = self.client.gui.add_markdown(text)
        else:
            self._message.content = text
