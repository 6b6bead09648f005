"""Section 5's positioning trajectory played in the 3D scene, in sync with its torque plot.

The Fit tab's *Drive margins* folder gets a *Positioning trajectory* folder: *Play* runs the
core's trajectory (``drives.demo_trajectory``: the left track swung up and out, extended and
rolled, in the spirit of Fig. 4, from the shown joints) under the drive set-up's load case and
force placement (``drives.drive_torques`` with the trajectory: inverse dynamics at every
sample), then plays it back: the mechanism moves through the sampled joints, each driven link
is coloured by its drive's margin at that instant (green ≥ 20 %, amber, red over rated), and
the torque plot's cursor (a vertical mark at the shown time, moved by a
:class:`~app.viewer.plots.PlotCursor`) follows the same clock.  That
clock and the run's playback share the studio's :class:`~app.viewer.playback.ClockGroup`:
playing (or scrubbing) one pauses the other, and the mechanism returns to the shown joints
when the run's playback takes over.  No physics here: the samples, torques and ratings are
the core's.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from app.core.tracked.design import DriveSetup
from app.core.tracked.drives import DriveTorqueResult, demo_trajectory, drive_torques
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism, robot_parts
from app.viewer.callbacks import named
from app.viewer.markdown import md_escape
from app.viewer.playback import Playback, Trajectory
from app.viewer.plots import PlotCursor, add_plot, later_on, marks
from app.viewer.tracked_fit_scene import drive_colours
from app.viewer.tracked_run import driven_links

__all__ = ["PositioningPanel", "positioning_run"]

_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
CURSOR = "now"


def positioning_run(mech: Mechanism, joints: Joints, setup: DriveSetup) -> DriveTorqueResult:
    """Torques and ratings along the section-5 trajectory from ``joints`` (core calls)."""
    return drive_torques(
        mech,
        joints,
        setup.load_case,
        payload=setup.case_payload,
        trajectory=demo_trajectory(mech, joints),
        servo=setup.servo,
        rated_fraction=setup.rated_fraction,
        placement=setup.placement,
    )


class PositioningPanel:
    """Widgets, clock and frames of the positioning-trajectory playback of one session."""

    def __init__(self, studio: Any) -> None:
        self.studio = studio
        self.session = studio.session
        self.result: DriveTorqueResult | None = None
        self.plot = None
        self.frames = 0  # frames shown (tests wait on it)
        self.shown_time = 0.0
        self.cursor = PlotCursor(later_on(studio.session))  # the plot's "now" mark
        self.clock = Playback(
            self._frame_from_thread,
            name=f"studio-positioning-{studio.session.client_id}",
            lock=studio.session.lock,
            group=studio.clocks,
            on_yield=self._restore,
        )

    def build(self) -> None:
        gui = self.studio.client.gui
        fit = self.studio.gui.fit
        with fit.drives_folder:
            self.folder = gui.add_folder("Positioning trajectory", expand_by_default=False)
        with self.folder:
            self.play = gui.add_button(
                "Play trajectory",
                hint="Paper section 5: the drives move the left track up and out of the pipe "
                "stance; the torques are the inverse dynamics of the load case above.",
            )
            self.message = gui.add_markdown("")

    def wire(self) -> None:
        self.play.on_click(self.session.guard(named("playing the trajectory", self._on_play)))

    def _on_play(self, _event: Any) -> None:
        d = self.studio.tracked
        fitting = self.studio.fitting
        joints = fitting.joints if fitting.joints is not None else d.joints
        try:
            result = positioning_run(d.mechanism, joints, fitting.drives)
        except ValueError as exc:
            self.message.content = f"⚠ {md_escape(str(exc))}"
            return
        self.result = result
        s = result.series
        peak = {r.name: r for r in result.ratings}
        limiting = min(result.ratings, key=lambda r: r.margin)
        self.message.content = (
            f"{len(s.t)} samples over {s.t[-1]:.3g} s, load case {md_escape(result.load_case)}: "
            f"peak {limiting.peak:.3f} N·m at **{limiting.name}** (rated "
            f"{limiting.rated_torque:.2f} N·m, margin {limiting.margin:.0%}); arm drives up to "
            f"{max(peak[n].peak for n in ('left_arm', 'right_arm')):.3f} N·m (paper ≤ 3.6), "
            f"ring drives up to "
            f"{max(peak[n].peak for n in JOINT_NAMES if n.endswith('_ring')):.3f} N·m (paper ≤ 2)."
        )
        self._draw_plot(0)
        zero = np.zeros(len(s.t))
        # the run's playback pauses: one clock of the studio's group moves the robot
        self.clock.load(Trajectory(t=np.asarray(s.t, float), x=zero, y=zero, z=zero, beta=zero))
        self.clock.play()

    def _restore(self) -> None:
        """Another clock (the run's playback) moves the robot now: the mechanism back at the
        shown joints; that clock's frames colour it."""
        view = self.studio.fitting.view
        if view is not None and self.studio.scene is not None:
            self.studio.scene.fit.set_parts(view.parts)

    def _data(self, k: int) -> tuple:
        s = self.result.series
        t = np.asarray(s.t, float)
        return (t, *(s.torque[:, j] for j in range(6)), marks(len(t), [k]))

    def _draw_plot(self, k: int) -> None:
        data = self._data(k)
        if self.plot is not None:
            self.plot.remove()
        with self.folder:
            self.plot = add_plot(
                self.studio.client.gui,
                "Drive torques along the trajectory [N·m] (cursor: now)",
                data,
                (*JOINT_NAMES, CURSOR),
                (*_COLOURS, "#000000"),
            )
        self.cursor.attach([self.plot])

    def _frame_from_thread(self, t: float) -> None:
        self.session.call(named("animating the trajectory", lambda: self.show_time(t)))

    def sample_at(self, t: float) -> int:
        ts = self.result.series.t
        return int(np.clip(np.searchsorted(ts, t - 1e-12), 0, len(ts) - 1))

    def show_time(self, t: float) -> None:
        """The mechanism at the trajectory's joints at ``t``, drives coloured by their margin
        then, and the plot's cursor there."""
        if self.result is None or self.studio.scene is None:
            return
        s = self.result.series
        k = self.sample_at(t)
        joints = Joints(**dict(zip(JOINT_NAMES, (float(v) for v in s.q[k]), strict=True)))
        mech = self.studio.tracked.mechanism
        rated = {r.name: r.rated_torque for r in self.result.ratings}
        margins = {
            n: 1.0 - abs(float(s.torque[k, j])) / rated[n] for j, n in enumerate(JOINT_NAMES)
        }
        parts = robot_parts(mech, joints)
        with self.studio.client.atomic():
            self.studio.scene.fit.set_parts(parts)
            self.studio.scene.set_colours(drive_colours(margins, driven_links(mech), parts))
            # the mark at a bounded rate while playing (a move re-sends the plot's data)
            self.cursor.show(float(s.t[k]), at_once=not self.clock.playing)
        self.shown_time = float(s.t[k])
        self.frames += 1

    def close(self) -> None:
        self.clock.close()

    def threads(self) -> list[threading.Thread]:
        return [t for t in (self.clock.thread,) if t is not None]
