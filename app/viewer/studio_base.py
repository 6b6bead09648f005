"""What the tracked and the rolling studio do alike for their session.

:class:`StudioBase` holds the session and its client, the camera that follows the robot, the
playback clock (in the group of clocks that move the robot, ``clocks``), the save-state and error display, and the teardown; each studio adds its own
:class:`~app.viewer.run_worker.RunWorker` (``self.worker``) and fills in the hooks
``_show_time`` (a playback frame), ``_forget_results`` (on close) and the widgets.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from app.core.designs import Design
from app.viewer.callbacks import named
from app.viewer.camera import CameraFollower
from app.viewer.markdown import md_escape
from app.viewer.playback import ClockGroup, Playback
from app.viewer.playback_panel import PlaybackPanel, speed_factor
from app.viewer.run_worker import RunWorker


class StudioBase:
    """A family's studio for one session; ``gui`` and ``scene`` exist once built."""

    gui: Any
    scene: Any
    worker: RunWorker

    def __init__(self, session: Any, camera_offset: np.ndarray, camera_target: np.ndarray) -> None:
        self.session = session
        self.client = session.client
        self.gui = None
        self.scene = None
        self.camera = CameraFollower(self.client, camera_offset, camera_target)
        self.clocks = ClockGroup()  # the clocks that move the robot: one at a time
        self.playback = Playback(
            self._frame_from_thread,
            name=f"studio-playback-{session.client_id}",
            lock=session.lock,
            group=self.clocks,
        )
        self.view_keeper: Any = None  # restores and keeps the view state (session.py)

    @property
    def design(self) -> Design:
        return self.session.design

    # -- playback ------------------------------------------------------------------------

    def _wire_playback(
        self,
        panel: PlaybackPanel,
        *,
        shown: Callable[[], bool] = lambda: True,
        show: Callable[[], None] = lambda: None,
    ) -> None:
        """Wire a playback panel to the clock. ``shown()``: the clock plays this panel's
        result; ``show()`` makes it do so (the rolling studio's run and gait share the clock).
        """
        guard = self.session.guard

        def play(_e: Any) -> None:
            if not shown():
                show()
            # the speed and loop widgets may have been set from Python (no callback)
            self.playback.set_speed(panel.speed_factor)
            self.playback.set_loop(panel.loop.value)
            self.playback.play()

        def pause(_e: Any) -> None:
            self.playback.pause()

        def scrub(e: Any) -> None:
            if not shown():
                show()
            self.playback.pause()
            self.playback.seek(e.target.value)

        def speed(e: Any) -> None:
            if shown():
                self.playback.set_speed(speed_factor(e.target.value))

        def loop(e: Any) -> None:
            if shown():
                self.playback.set_loop(e.target.value)

        panel.play.on_click(guard(named("play", play)))
        panel.pause.on_click(guard(named("pause", pause)))
        panel.time.on_update(guard(named("scrubbing", scrub)))
        panel.speed.on_update(guard(named("playback speed", speed)))
        panel.loop.on_update(guard(named("loop", loop)))

    def _frame_from_thread(self, t: float) -> None:
        self.session.call(self._show_frame, t)

    def _show_frame(self, t: float) -> None:
        """One playback frame as one update (pose, colours, camera, time slider): the
        browser draws a 3D frame per batch of scene changes."""
        with self.client.atomic():
            self._show_time(t)

    def _show_time(self, t: float) -> None:
        raise NotImplementedError

    # -- view ----------------------------------------------------------------------------

    def _on_follow(self, event: Any) -> None:
        self.camera.forget_offsets()
        if event.target.value:
            self._follow_camera()

    def reset_camera(self) -> None:
        """Frame the robot (and the pipe around it): the "Frame robot" button, a reload, a
        pipe change, a run, an elbow animation."""
        centre, radius = self.scene.view_sphere()
        self.camera.frame(self.scene.robot_position(), centre, radius, self.scene.ground_z())

    def frame_if_lost(self) -> None:
        """Frame the robot if the camera does not show it whole (the user's view is kept
        while it does)."""
        centre, radius = self.scene.view_sphere()
        if not self.camera.sees(centre, radius):
            self.reset_camera()

    def watch_camera(self) -> None:
        """Keep the user's orbit above the ground (a camera below it is lifted)."""
        self.camera.keep_above(lambda: None if self.scene is None else self.scene.ground_z())

    def _follow_camera(self) -> None:
        self.camera.follow(self.scene.robot_position(), bool(self.gui.follow.value))

    def show_save_state(self, state: str, detail: str = "") -> None:
        if self.gui is not None:
            self.gui.set_save_state(state, self.design.revision if self.design else None, detail)

    def show_error(self, message: str) -> None:
        if self.gui is not None:
            self.gui.set_status("⚠ " + md_escape(message))

    # -- teardown ------------------------------------------------------------------------

    def _close(self) -> None:
        self.playback.close()
        self.worker.wake()
        if self.scene is not None:
            self.scene.release()
        self._forget_results()

    def _forget_results(self) -> None:
        raise NotImplementedError

    def threads(self) -> list[threading.Thread]:
        """The session's threads that this studio started (tests check they end on close)."""
        keeper = self.view_keeper.thread if self.view_keeper is not None else None
        return [t for t in (self.playback.thread, self.worker.thread, keeper) if t is not None]
