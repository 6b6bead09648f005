"""Restores a session's view state on connect and keeps it up to date while it lives.

One :class:`ViewStateKeeper` per session, on its own daemon thread, started once the studio
is built:

1. *Restore*: read the design's record from the browser's ``localStorage`` (through viser,
   bounded wait); :func:`~app.viewer.view_state.decode` drops what it cannot trust. Then, in
   this order: the colour mode; the result (re-run, waited for) and the playback time in
   it; last the camera, so that the restored camera wins over the framing that the build
   and the re-run did (a later pipe change or run frames as always).
2. *Record*: every :data:`POLL_S` take a snapshot (camera, colour mode, result and time) on
   the session lock and write it when what the user sees changed (a rolling result is kept
   in this process besides, :mod:`app.viewer.view_state_results`). Polling, not hooks: the
   camera, the playback and the widgets all change it, and a snapshot costs microseconds.
   The write cannot wait for the tab to close (a reload closes the websocket first), so the
   record is at most one poll behind.

Nothing is written before the restore is done: a fresh session would otherwise overwrite
the record it is about to read. A design that no longer exists has its record removed
(:func:`forget`).
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

from app.viewer.view_state import ResultView, ViewState, camera_view, decode, encode, key_of
from app.viewer.view_state_families import SHOWN, family_view_state
from app.viewer.view_state_results import RESULTS

log = logging.getLogger(__name__)

POLL_S = 0.3  # s between snapshots (a reload loses at most this much)
READ_TIMEOUT_S = 3.0  # s to wait for the browser's record
RERUN_TIMEOUT_S = 60.0  # s to wait for the restored run before giving up on its time


def forget(client: Any, design_id: str) -> None:
    """Remove a design's record from the browser and its results from this process (the
    design no longer exists)."""
    RESULTS.drop(design_id)
    try:
        client.local_storage.remove_item(key_of(design_id))
    except Exception:  # a client gone already: nothing to remove from
        log.debug("could not remove the view state of %s", design_id, exc_info=True)


class ViewStateKeeper:
    def __init__(self, session: Any, studio: Any) -> None:
        self.session = session
        self.studio = studio
        self.family = session.design.family
        self.parts = family_view_state(self.family)
        self.key = key_of(session.design_id)
        self.thread: threading.Thread | None = None
        self.restored: ViewState | None = None  # the record taken back (tests read it)
        self.ready = threading.Event()  # set once restored (or nothing to restore)
        self.writes = 0
        self._written: dict | None = None

    def start(self) -> None:
        self.thread = threading.Thread(
            target=self._main, name=f"studio-view-state-{self.session.client_id}", daemon=True
        )
        self.thread.start()

    # -- the thread ----------------------------------------------------------------------

    def _main(self) -> None:
        closed = self.session.closed
        try:
            state = self._read()
            if state is not None and not closed.is_set():
                self._restore(state)
                self.restored = state
        except Exception:
            log.exception("session %s: restoring the view failed", self.session.client_id)
        finally:
            self.ready.set()
        while not closed.wait(POLL_S):
            try:
                self._record()
            except Exception:
                log.exception("session %s: keeping the view failed", self.session.client_id)

    def _read(self) -> ViewState | None:
        try:
            text = self.session.client.local_storage.get_item(self.key, timeout=READ_TIMEOUT_S)
        except (RuntimeError, TimeoutError):  # gone, storage off, or no answer
            return None
        return decode(text, family=self.family)

    # -- restore -------------------------------------------------------------------------

    def _restore(self, state: ViewState) -> None:
        call = self.session.call
        call(self.parts.set_colour_mode, self.studio, state.colour_mode)
        if state.result is not None and self._rerun(state.result):
            call(self._seek, state.result)
        if state.camera is not None:
            call(self._place_camera, state)

    def _rerun(self, result: ResultView) -> bool:
        """Show the stored result again (at once, or asked for and waited for): whether it
        is shown."""
        worker, closed = self.studio.worker, self.session.closed
        with worker.done:
            before = worker.completed
        outcome = self.session.call(self.parts.rerun, self.studio, result, self.session.design_id)
        if outcome is None:
            return False
        if outcome == SHOWN:
            return bool(self.session.call(self.parts.shows, self.studio, result))
        deadline = time.monotonic() + RERUN_TIMEOUT_S
        with worker.done:
            while worker.completed <= before and not closed.is_set():
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                worker.done.wait(min(left, 0.5))
        return bool(self.session.call(self.parts.shows, self.studio, result))

    def _seek(self, result: ResultView) -> None:
        playback = self.studio.playback
        if playback.trajectory is not None and result.time > 0:
            playback.seek(min(result.time, playback.trajectory.t_end))

    def _place_camera(self, state: ViewState) -> None:
        camera, studio = state.camera, self.studio
        if camera is None or studio.scene is None:
            return
        with self.session.client.atomic():
            self.session.client.camera.up_direction = camera.up
            studio.camera.place(studio.scene.robot_position(), camera.position, camera.look_at)

    # -- record --------------------------------------------------------------------------

    def snapshot(self) -> ViewState | None:
        """What the user sees now (on the session lock); ``None`` once the studio is gone."""
        studio = self.studio
        if self.session.closed.is_set() or studio.scene is None or studio.gui is None:
            return None
        return ViewState(
            family=self.family,
            saved=time.time(),
            camera=camera_view(self.session.client.camera),
            colour_mode=self.parts.colour_mode(studio),
            result=self.parts.result(studio),
        )

    def _record(self) -> None:
        with self.session.lock:
            state = self.snapshot()
            if state is not None:
                self.parts.remember(self.studio, self.session.design_id)
        if state is None or state.content() == self._written:
            return
        try:
            text = encode(state)
        except ValueError:
            return
        self.session.client.local_storage.set_item(self.key, text)
        self._written = state.content()
        self.writes += 1
