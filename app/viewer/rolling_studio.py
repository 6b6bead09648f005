"""The rolling quadrupeds' studio for one session: builds GUI and scene, owns the design
shown and its save path, and hands the tabs to their panels.

Flow of an edit (a slider, a dropdown, a number; guarded by the session): the new design
is validated by the core (``RollingDesign``), the core's geometry and ``analyze`` (both
models) are shown (the legs, the CM marker, the readout and the table) at once, then its
save is scheduled: a :class:`~app.viewer.save_throttle.SaveThrottle` stores the design
shown (``designs.update(..., base_revision=...)``; a conflict reloads the stored design)
at most once per ``SAVE_DELAY_S`` while a slider is dragged, and the last value is always
saved — when the timer fires, or when the tab closes. So a drag makes a few revisions, not
one per slider event, and the disk never delays what the user sees (the timings are shown
in the *Rolling* tab and kept in :attr:`RollingStudio.last_timing`).

The panels: :class:`~app.viewer.rolling_design_panel.DesignPanel` (the Design tab),
:class:`~app.viewer.rolling_setup_panel.SetupPanel` (the set-up inputs of the *Rolling*,
*Runs* and *Walk* tabs: a set-up edit leaves the results alone, they belong to the robot)
and :class:`~app.viewer.rolling_runs_panel.RunsPanel` (runs, gaits and their playback).
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.rolling.design import RollingDesign
from app.viewer import rolling_run as rr
from app.viewer.callbacks import named
from app.viewer.markdown import md_escape
from app.viewer.part_labels_rolling import RollingPartNames
from app.viewer.rolling_control_panel import ControlPanel
from app.viewer.rolling_design_panel import DesignPanel
from app.viewer.rolling_gui import RUN_LABELS, RollingGui
from app.viewer.rolling_runs_panel import RunsPanel
from app.viewer.rolling_scene import RollingScene
from app.viewer.rolling_setup_panel import SetupPanel
from app.viewer.rolling_shell_flag import ShellFlag
from app.viewer.rolling_torque_panel import TorquePanel
from app.viewer.save_throttle import SaveThrottle
from app.viewer.studio_base import StudioBase

log = logging.getLogger(__name__)

CAMERA_OFFSET = np.array([0.26, -0.40, 0.20])  # camera relative to the shell centre
CAMERA_TARGET = np.array([0.0, 0.0, -0.02])


@dataclass(frozen=True)
class Timing:
    """Wall-clock times (s) of the last design edit: validate, save, analyze, redraw.
    What the user waits for is validate + analyze + redraw (the save comes after, throttled:
    ``save`` is 0 until the save that stores the edit is done)."""

    validate: float
    save: float
    analyze: float
    redraw: float

    @property
    def shown(self) -> float:
        """From the callback to the new design drawn and analysed."""
        return self.validate + self.analyze + self.redraw

    @property
    def total(self) -> float:
        return self.shown + self.save


class RollingStudio(StudioBase):
    gui: RollingGui | None
    scene: RollingScene | None

    def __init__(self, session: Any) -> None:
        super().__init__(session, CAMERA_OFFSET, CAMERA_TARGET)
        self.geometry: rr.Geometry | None = None
        self.analysis: rr.Analysis | None = None
        self.last_timing: Timing | None = None
        self.shell_flag: ShellFlag | None = None
        self._redraw_s = 0.0
        self.names: RollingPartNames | None = None
        # what the widgets and the scene show: the stored design plus the edits whose
        # (throttled) save is still pending
        self.current: RollingDesign | None = None
        self.saves = 0  # saves done (tests count them)
        self.saver = SaveThrottle(
            session,
            self._save_now,
            what="saving the design",
            on_schedule=lambda: self.show_save_state("saving"),
        )
        self.design_panel = DesignPanel(self)
        self.setup_panel = SetupPanel(self)
        self.runs = RunsPanel(self, self.setup_panel, CAMERA_OFFSET)
        self.worker = self.runs.worker
        self.control_panel = ControlPanel(self, play=self.runs.show_result)
        self.torque_panel = TorquePanel(self)

    @property
    def jobs(self) -> int:
        """Completed runs and gaits (tests wait on it)."""
        return self.worker.completed

    @property
    def job_done(self) -> threading.Condition:
        """Notified after every run and gait."""
        return self.worker.done

    @property
    def run_result(self) -> rr.RunResult | None:
        return self.runs.run_result

    @property
    def walk_result(self) -> rr.WalkResult | None:
        return self.runs.walk_result

    @property
    def loaded(self) -> str | None:
        """ "run" | "walk": what the playback plays."""
        return self.runs.loaded

    @property
    def rolling(self) -> RollingDesign:
        """The design shown (the stored one plus any edit not saved yet)."""
        return self.current if self.current is not None else self.stored

    @property
    def stored(self) -> RollingDesign:
        """The design as stored (the session's copy of the last save)."""
        return self.session.design.rolling

    # -- construction ----------------------------------------------------------------------

    def build(self) -> None:
        s = self.session
        s.add_closer(self._close)
        d = self.rolling
        leg_names = [leg.name for leg in d.legs] if d.legs is not None else []
        self.gui = RollingGui(self.client.gui)
        self.gui.build(self.design.name, d.family, self.design_panel.presets, leg_names)
        self.control_panel.build(self.gui.tabs)
        self.torque_panel.build(self.gui.tab_rolling)
        if s.closed.is_set():
            return
        self.geometry = rr.geometry(d)
        self.scene = RollingScene(self.client.scene, self.geometry)
        self.shell_flag = ShellFlag(self.client.gui, self.client.scene, self.gui.readout.order)
        self.names = RollingPartNames(self)  # click a part: its name and numbers
        self.reload()
        self._wire()
        self.show_save_state("saved")  # last: the widgets show the design and answer edits
        self.reset_camera()
        self.watch_camera()

    def _wire(self) -> None:
        g = self.gui
        guard = self.session.guard
        self.design_panel.wire(guard)
        self.setup_panel.wire(guard)
        self.runs.wire(guard)
        self.control_panel.wire(guard)
        self.torque_panel.wire(guard)
        for kind, panel in (("run", g.run_playback), ("walk", g.walk_playback)):
            self._wire_playback(
                panel,
                shown=lambda kind=kind: self.runs.loaded == kind,
                show=lambda kind=kind: self.runs.load(kind),
            )
        g.follow.on_update(guard(named("following", self._on_follow)))
        g.reset_camera.on_click(
            guard(named("resetting the camera", lambda _e: self.reset_camera()))
        )

    def reload(self) -> None:
        """Show the stored design in every widget and in the scene (connect, conflict): an
        edit whose save was pending is dropped (the conflict notice says so)."""
        self.saver.drop()
        self.current = self.stored
        self.design_panel.show_preset()
        self.gui.set_design_message("")
        self.setup_panel.show()
        self.control_panel.show()
        self.runs.leave_results()
        self._show_design(self.rolling)
        self._show_timing(Timing(0.0, 0.0, self.analysis.elapsed_s, self._redraw_s), None)

    # -- the design shown and its save -----------------------------------------------------

    def edit(self, what: str, change: Callable[[dict], dict], revert: Callable[[], None]) -> bool:
        """Validate ``change(data)`` of the shown design with the core, show it, save it soon.

        The new design is drawn and analysed at once; its save is throttled
        (:meth:`_save_now`). A save that fails reloads the stored design (the session's
        conflict handling) or reports the error, so the view never keeps a design that
        the store refused without saying so."""
        started = time.perf_counter()
        data = self.rolling.model_dump()
        try:
            new = rr.validate(change(data))
        except rr.DesignError as exc:
            revert()  # before the message: it says the stored design is kept
            self.gui.set_design_message(
                "⚠ " + md_escape(f"{what}: {exc}") + " — kept the stored design."
            )
            return False
        validated = time.perf_counter()
        self.gui.set_design_message("")
        self.runs.leave_results()
        self._show_design(new)
        self.current = new
        self.saver.schedule()
        self._show_timing(
            Timing(validated - started, 0.0, self.analysis.elapsed_s, self._redraw_s), None
        )
        return True

    def edit_setup(
        self, part: str, what: str, updates: dict[str, Any], revert: Callable[[], None]
    ) -> bool:
        """Validate a change of the set-up's ``part`` (analysis, run, gait) with the core,
        keep it and save it soon; refused: ``revert()`` and a message naming the field."""
        data = self.rolling.model_dump()
        data["setup"][part].update(updates)
        try:
            new = rr.validate(data)
        except rr.DesignError as exc:
            revert()
            self.gui.set_setup_message(
                part, "⚠ " + md_escape(f"{what}: {exc}") + " — kept the stored value."
            )
            return False
        self.gui.set_setup_message(part, "")
        self.current = new
        self.saver.schedule()
        return True

    def _save_now(self) -> None:
        """Store the shown design (the throttle's save; on the session lock)."""
        new = self.current
        closed = self.session.closed.is_set()
        if new is None or self.session.design is None:
            return
        if new.model_dump() == self.stored.model_dump():  # e.g. a slider moved and back
            if not closed:
                self.show_save_state("saved")
            return
        started = time.perf_counter()
        if not self.session.save(lambda design: design.model_copy(update={"rolling": new})):
            return
        self.saves += 1
        save_s = time.perf_counter() - started
        if self.last_timing is not None:
            self.last_timing = dataclasses.replace(self.last_timing, save=save_s)
            if not closed:
                self._show_timing(self.last_timing, save_s)

    def _show_design(self, rolling: RollingDesign) -> None:
        """Geometry and analysis of ``rolling`` → scene, readout, table."""
        a = self._analyze(rolling)
        t0 = time.perf_counter()
        with self.client.atomic():
            self.geometry = rr.geometry(rolling)
            self.scene.geometry = self.geometry
            self.scene.incline = rolling.setup.analysis.gamma
            self.scene.show_design()
            self.shell_flag.show_pose(rolling, self.scene)
            self.torque_panel.show(rolling)
            if self.names is not None:
                self.names.refresh(rolling)
            self.gui.show_analysis(self.geometry, a)
            self.gui.show_state(rolling.state)
        self._redraw_s = time.perf_counter() - t0

    def _show_timing(self, timing: Timing, save_s: float | None) -> None:
        self.last_timing = timing
        self.gui.set_timing(
            timing.analyze * 1e3, timing.redraw * 1e3, None if save_s is None else save_s * 1e3
        )

    def _analyze(self, rolling: RollingDesign | None = None) -> rr.Analysis:
        rolling = self.rolling if rolling is None else rolling
        a = rolling.setup.analysis
        self.analysis = rr.analyze_both(
            rolling, gamma=a.gamma, T_c=a.T_c, gamma_v=a.gamma_v, omega=a.omega
        )
        return self.analysis

    def refresh(self) -> None:
        """Re-analyze for new incline/friction inputs (the design's ``setup.analysis``)."""
        a = self._analyze()
        t0 = time.perf_counter()
        self.scene.set_incline(self.rolling.setup.analysis.gamma)
        self.gui.show_analysis(self.geometry, a)
        self.gui.set_timing(a.elapsed_s * 1e3, (time.perf_counter() - t0) * 1e3, None)

    # -- runs, playback, view --------------------------------------------------------------

    def request_run(self) -> None:
        self.runs.request_run()

    def request_walk(self) -> None:
        self.runs.request_walk()

    def _show_time(self, t: float) -> None:
        self.runs.show_time(t)

    def follow_camera(self) -> None:
        self._follow_camera()

    # -- teardown --------------------------------------------------------------------------

    def _close(self) -> None:
        """Save an edit still pending (a tab closed right after a drag), then stop."""
        self.saver.close()
        super()._close()

    def _forget_results(self) -> None:
        self.runs.forget()


__all__ = ["RUN_LABELS", "RollingStudio", "Timing"]
