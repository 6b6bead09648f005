"""The tracked studio's Fit tab for one session: joints, pipe and elbow edits, drive margins.

A joint, pipe or elbow change is validated by the core, re-checked (``check_fit``) and
redrawn at once (poses and colours of the existing handles, in one atomic update); a drive
set-up or colour choice changes no pose, so it only recolours the parts checked last. The
design is saved through the studio's save path, throttled to one save per
:data:`~app.viewer.save_throttle.SAVE_DELAY_S` while a slider is dragged (the last value is always saved, also when
the tab closes), so a drag does not make hundreds of revisions.

Drive margins: every check also computes the six positioning drives' holding
torques at the shown joints under the design's ``DriveSetup`` (core ``drive_torques_for``,
~1 ms) and shows them; *Colour parts by → drive margin* colours each driven link by its
drive's margin instead of by clearance.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np

from app.core.tracked.design import DriveSetup, ElbowSetup
from app.core.tracked.mechanism import Joints
from app.core.tracked.pipes import Pipe
from app.viewer import tracked_run as run
from app.viewer.callbacks import named, same_value
from app.viewer.markdown import md_escape
from app.viewer.part_labels import PartPicker, PartText, tracked_part_text, with_elbow
from app.viewer.playback import Playback, Trajectory
from app.viewer.range_notes import then_note
from app.viewer.save_throttle import SaveThrottle
from app.viewer.tracked_fit_gui import ANGLE, COLOUR_CLEARANCE, COLOUR_MARGIN, set_slider
from app.viewer.tracked_fit_scene import clearance_colour, drive_colours, part_colours
from app.viewer.tracked_host import TrackedHost
from app.viewer.tracked_scene import TrackedScene

# One worker for the whole process: envelopes are cached per mechanism by the core, so
# sessions share the computation and own no thread for it.
_ENVELOPES = ThreadPoolExecutor(max_workers=1, thread_name_prefix="studio-envelope")
ELBOW_STRAIGHT = 0.5  # m of straight run drawn before and after the elbow
ELBOW_ANIMATION_S = 4.0  # duration of the drive through the elbow


class FitPanel:
    """The Fit tab of one session: joints, pipe and elbow edits, check, redraw, save.

    State: ``joints``, ``pipe`` and ``elbow`` are what the widgets and the scene show; they
    equal the stored design except for an edit whose (throttled) save is still pending.
    """

    def __init__(self, studio: TrackedHost) -> None:
        self.studio = studio
        self.session = studio.session
        self.joints: Joints | None = None
        self.pipe: Pipe | None = None
        self.elbow: ElbowSetup | None = None
        self.drives: DriveSetup | None = None
        self.view: run.FitView | None = None
        self.margins: run.DriveTorqueResult | None = None
        self.autofit_result: run.AutofitResult | None = None
        self.elbow_result: run.ElbowResult | None = None
        self.animation: run.ElbowAnimation | None = None
        self.envelope: run.Envelope | None = None
        self.names: PartPicker | None = None  # the picked part (wired with the widgets)
        self.checks = 0  # fit checks shown (tests wait on it)
        self.updates = 0  # redraws shown: the fit checks and the recolourings without one
        self._checked_joints: Joints | None = None  # the joints of ``view`` and ``margins``
        self.timings: deque[tuple[float, float]] = deque(maxlen=200)  # (check s, redraw s)
        self.saves = 0  # fit saves done
        self._saver = SaveThrottle(
            studio.session,
            self._store,
            what="saving the fit",
            on_schedule=lambda: studio.show_save_state("saving"),
        )
        self._worst_shown = False
        cid = studio.session.client_id
        self.elbow_clock = Playback(
            self._elbow_frame_from_thread,
            on_stopped=self._elbow_end_from_thread,
            name=f"studio-elbow-{cid}",
            lock=studio.session.lock,
            group=studio.clocks,  # another clock moving the robot pauses it and leaves the elbow
            on_yield=self.leave_elbow,
        )

    @property
    def gui(self):
        return self.studio.gui.fit

    @property
    def scene(self) -> TrackedScene:
        return self.studio.scene

    @property
    def mech(self):
        return self.studio.tracked.mechanism

    # -- construction --------------------------------------------------------------------

    def wire(self) -> None:
        g, guard = self.gui, self.session.guard
        notes = {id(handle): note for handle, note in g.range_notes()}

        def noted(handle: Any, fn: Any) -> Any:  # the handler, then its range note
            return guard(then_note(fn, notes.get(id(handle))))

        for name, handle in g.joints.items():
            handle.on_update(guard(self._joint_callback(name)))
        g.autofit.on_click(guard(named("auto-fit", lambda _e: self.autofit())))
        g.colour_by.on_update(guard(named("colouring the parts", lambda _e: self._on_colours())))
        for handle in (g.load_case, g.placement, g.payload, g.servo, g.rated_fraction):
            handle.on_update(
                noted(handle, named("changing the drive set-up", lambda _e: self._on_drives()))
            )
        for handle in (
            g.shape,
            g.diameter,
            g.width,
            g.height,
            g.orientation,
            g.inclination,
            g.surface,
        ):
            handle.on_update(noted(handle, named("changing the pipe", lambda _e: self._on_pipe())))
        for handle in (g.bend_radius, g.plane):
            handle.on_update(
                noted(handle, named("changing the elbow", lambda _e: self._on_elbow()))
            )
        g.adaptive.on_update(guard(named("changing the elbow", lambda _e: self._on_adaptive())))
        self._wire_names()
        g.animate.on_click(
            guard(named("the elbow passage", lambda _e: self.check_elbow(animate=True)))
        )
        g.straight.on_click(
            guard(named("back to the straight pipe", lambda _e: self.leave_elbow()))
        )

    def _wire_names(self) -> None:
        """Click a part: its name and figures (``part_labels``); again or elsewhere: cleared."""
        guard, fit = self.session.guard, self.scene.fit
        client = self.studio.client
        names = self.names = PartPicker(
            client.scene, self._part_text, fit.node_of, self.gui.show_picked, client.flush
        )
        fit.on_rebuild(lambda: names.refresh(rebuilt=True))
        fit.set_click(
            lambda part: guard(
                named("naming a part", lambda e: names.part_clicked(part, e.screen_pos))
            )
        )
        client.scene.on_click()(
            guard(named("naming a part", lambda e: names.scene_clicked(e.screen_pos)))
        )

    def _part_text(self, name: str) -> PartText | None:
        """The picked part's words from the last check and drive margins shown."""
        view = self.view
        part = next((p for p in view.parts if p.name == name), None) if view else None
        if part is None:
            return None
        driven = run.driven_links(self.mech)
        text = tracked_part_text(name, part.link, view.fit, self.margins, driven)
        if text is not None and self.scene.elbow_shown and self.elbow_result is not None:
            text = with_elbow(text, name, part.link, self.elbow_result)
        return text

    def start_envelope(self) -> None:
        """Compute the envelope on the process-wide envelope worker (~0.3 s the first time
        per mechanism, then cached by the core) and show it when it is done; a session closed
        meanwhile ignores it (``session.call`` does nothing once closed)."""

        def done(future: Future) -> None:
            try:
                env = future.result()
            except Exception as exc:
                message = f"the envelope could not be computed: {exc}"
                self.session.call(
                    named("the envelope", lambda: self.gui.show_envelope_error(message))
                )
                return
            self.session.call(named("the envelope", lambda: self._show_envelope(env)))

        _ENVELOPES.submit(run.design_envelope, self.mech).add_done_callback(done)

    def _show_envelope(self, env: run.Envelope) -> None:
        self.envelope = env
        self.gui.show_envelope(env)

    def preview(self) -> None:
        """Draw the stored design's pipe and robot (clearance colours, the default mode)
        before the widgets exist: on open the browser draws the robot first, then builds the
        panel. :meth:`reload` checks it again with the widgets and sends only what differs."""
        d = self.studio.tracked
        self.scene.set_pipe(d.pipe)
        try:
            view = run.fit_design(self.mech, d.joints, d.pipe)
        except ValueError:  # reload() shows why
            return
        points = [p for _, p in view.fit.contact_points]
        colours = part_colours(view.fit, view.parts)
        self.scene.show_fit(view.parts, view.fit.body_transform, points, colours)

    def reload(self) -> None:
        """Show the stored joints, pipe and elbow (connect, conflict); drops a pending save."""
        self._saver.drop()
        d = self.studio.tracked
        self.joints, self.pipe, self.elbow, self.drives = d.joints, d.pipe, d.elbow, d.drives
        g = self.gui
        g.set_joints(self.joints)
        g.set_pipe(self.pipe)
        g.set_elbow(self.elbow)
        g.set_drives(self.drives)
        g.set_drives_message("")
        g.show_legend(g.colour_mode())
        g.set_joint_message("")
        g.set_pipe_message("")
        g.set_autofit_message("")
        g.set_elbow_result("")
        self.elbow_clock.pause()
        self.scene.show_elbow(False)
        g.show_elbow_mode(False)
        self.scene.set_pipe(self.pipe)
        self.refresh()

    # -- check and redraw ----------------------------------------------------------------

    def refresh(self, joints: Joints | None = None) -> None:
        """Check the configuration and redraw the robot (poses, colours, contacts)."""
        joints = joints if joints is not None else self.joints
        started = time.perf_counter()
        try:
            view = run.fit_design(self.mech, joints, self.pipe)
        except ValueError as exc:
            self.gui.show_fit_error(run.error_message(exc))
            # the robot stays drawn as last checked, but the shown joints are not checked:
            # a drive change checks again (and says why it fails) instead of using old joints
            self._checked_joints = None
            return
        self.margins = self._drive_margins(joints)
        checked = time.perf_counter()
        builds = self.scene.fit.mesh_builds
        colours = self._colours(view)
        points = [p for _, p in view.fit.contact_points]
        with self.studio.client.atomic():
            self.scene.show_fit(view.parts, view.fit.body_transform, points, colours)
        drawn = time.perf_counter()
        self.view, self._checked_joints = view, joints
        self.timings.append((checked - started, drawn - checked))
        self.gui.show_fit(
            view.fit,
            check_ms=(checked - started) * 1e3,
            draw_ms=(drawn - checked) * 1e3,
            built=self.scene.fit.mesh_builds > builds,
        )
        if self.names is not None:  # the picked part's figures, from this check
            self.names.refresh()
        self.studio.show_track_spacing()  # the Parameters tab's note beside H
        self.studio.client.flush()  # send now, not at the end of viser's 1/60 s window
        self.checks += 1  # last: everything of this check is shown
        self.updates += 1

    def recolour(self) -> None:
        """Colour the parts checked last anew (colour mode or drive margins changed: no pose
        moves, so no re-check); the elbow's worst part keeps its colour."""
        if self.view is None:
            self.refresh()
            return
        with self.studio.client.atomic():
            self.scene.set_colours(self._colours(self.view))
            if self.scene.elbow_shown and self._worst_shown:
                self._worst_shown = False
                self._colour_worst()
            if self.names is not None:  # the drive margins may have changed
                self.names.refresh()
        self.studio.client.flush()
        self.updates += 1

    def _drive_margins(self, joints: Joints) -> run.DriveTorqueResult | None:
        """The drives' torques and margins at ``joints`` (shown in the table)."""
        try:
            margins = run.drive_margins(self.mech, joints, self.drives)
            placements = run.placement_study_of(self.mech, joints, self.drives)
        except ValueError as exc:
            self.gui.show_drives_error(run.error_message(exc))
            return None
        self.gui.show_drives(margins, placements)
        return margins

    def _colours(self, view: run.FitView) -> dict[str, tuple]:
        mode = self.gui.colour_mode()
        if mode == COLOUR_MARGIN and self.margins is not None:
            margins = {r.name: r.margin for r in self.margins.ratings}
            return drive_colours(margins, run.driven_links(self.mech), view.parts)
        return part_colours(view.fit, view.parts, by_clearance=mode == COLOUR_CLEARANCE)

    def _on_colours(self) -> None:
        self.gui.show_legend(self.gui.colour_mode())
        self.recolour()

    def _on_drives(self) -> None:
        g = self.gui
        fields = g.drives_fields()
        g.payload.visible = DriveSetup.uses_payload(fields["load_case"])
        try:
            setup = run.validate_drives(fields)
        except ValueError as exc:
            g.set_drives(self.drives)  # before the message: it says what is kept
            g.set_drives_message(
                "⚠ " + md_escape(run.error_message(exc)) + " - kept the drive set-up."
            )
            return
        if setup == self.drives:
            return
        g.set_drives_message("")
        self.drives = setup
        if self._checked_joints is None:  # no check of the shown joints (none yet, or failed)
            self.refresh()
        else:  # the torques at the joints shown; the fit itself does not change
            self.margins = self._drive_margins(self._checked_joints)
            self.recolour()
        self.schedule_save()

    def _joint_callback(self, name: str):
        def on_joint(event: Any) -> None:
            self._on_joint(name, event.target)

        on_joint.__name__ = f"moving {name}"
        return on_joint

    def _on_joint(self, name: str, handle: Any) -> None:
        value = ANGLE.store(handle.value)
        current = getattr(self.joints, name)
        if same_value(value, current):
            return
        values = {**self.joints.model_dump(), name: value}
        try:
            joints = run.validate_joints(self.mech, values)
        except ValueError as exc:
            set_slider(handle, ANGLE.show(current))  # before the message: it says what is kept
            self.gui.set_joint_message(
                "⚠ " + md_escape(run.error_message(exc)) + f" - kept {ANGLE.show(current):.1f}°."
            )
            return
        self.gui.set_joint_message("")
        self.joints = joints
        self._elbow_stale()
        self.refresh()
        self.schedule_save()

    def autofit(self) -> None:
        started = time.perf_counter()
        result = run.autofit_design(self.mech, self.pipe)
        elapsed = (time.perf_counter() - started) * 1e3
        if result.joints is None:
            self.gui.set_autofit_message("⚠ " + md_escape(result.message))
            self.autofit_result = result
            return
        self.joints = result.joints
        self.gui.set_joints(result.joints)  # programmatic: the echoes are dropped
        self.gui.set_joint_message("")
        self.gui.set_autofit_message(f"✓ {md_escape(result.message)} ({elapsed:.0f} ms)")
        self._elbow_stale()
        self.refresh()
        self.flush()
        self.autofit_result = result  # last: the joints are shown and saved

    def _on_pipe(self) -> None:
        g = self.gui
        g.show_pipe_fields(g.shape.value, g.orientation.value)
        fields = g.pipe_fields()
        try:
            pipe = run.validate_pipe(fields)
        except ValueError as exc:
            g.set_pipe(self.pipe)  # before the message: it says what is kept
            g.set_pipe_message("⚠ " + md_escape(run.error_message(exc)) + " - kept the pipe.")
            return
        if pipe == self.pipe:
            return
        g.set_pipe_message("")
        g.set_autofit_message("")
        self.pipe = pipe
        self._elbow_stale()
        self.studio.pipe_changed()  # the old run's path and pose go
        self.scene.set_pipe(pipe)
        self.refresh()
        self.studio.reset_camera()  # robot and new pipe in view
        self.schedule_save()

    def _on_elbow(self) -> None:
        g = self.gui
        fields = g.elbow_fields()
        try:
            setup = run.validate_elbow(self.pipe, fields["bend_radius"], fields["plane"])
        except ValueError as exc:
            g.set_elbow(self.elbow)  # before the message: it says what is kept
            g.set_elbow_result("⚠ " + md_escape(run.error_message(exc)) + " - kept the elbow.")
            return
        if setup == self.elbow:
            return
        self.elbow = setup
        self.schedule_save()
        if self.scene.elbow_shown:
            self.check_elbow(animate=False)
        else:
            g.set_elbow_result("")

    def _on_adaptive(self) -> None:
        if self.scene.elbow_shown:
            self.check_elbow(animate=False)

    # -- elbow ---------------------------------------------------------------------------

    def check_elbow(self, *, animate: bool) -> None:
        """Run the elbow passage and show it: the elbow instead of the straight pipe, the
        robot driving through (``animate``) and stopping where the clearance is smallest."""
        g = self.gui
        joints = None if g.adaptive.value else self.joints
        started = time.perf_counter()
        try:
            result = run.elbow_check(self.mech, joints, self.pipe, self.elbow)
        except ValueError as exc:
            g.set_elbow_result("⚠ " + md_escape(run.error_message(exc)))
            return
        elapsed = (time.perf_counter() - started) * 1e3
        g.set_elbow_result(_elbow_text(result, elapsed))
        shown = result.joints
        if shown is None or not result.where.get("part"):
            # no pose fits the straight pipe (or these joints do not): nothing to drive through
            self.leave_elbow()
            self.elbow_result = result
            return
        self.animation = run.elbow_animation(
            self.mech, shown, self.pipe, self.elbow, straight=ELBOW_STRAIGHT
        )
        self.studio.playback.pause()
        self.scene.set_pose(0.0, 0.0, 0.0, 0.0)
        self.refresh(shown)
        self.scene.set_elbow(self.pipe, self.elbow, ELBOW_STRAIGHT)
        self.scene.show_elbow(True)
        self.studio.reset_camera()  # the whole elbow in view
        g.show_elbow_mode(True)
        self._worst_shown = False
        self.elbow_result = result  # the frames colour the worst part from it
        if self.names is not None:  # the picked part's words say where the worst part is
            self.names.refresh()
        if animate:
            t = np.array([0.0, ELBOW_ANIMATION_S])
            zero = np.zeros(2)
            self.elbow_clock.load(
                Trajectory(t=t, x=np.array([0.0, 1.0]), y=zero, z=zero, beta=zero)
            )
            self.elbow_clock.play()
        else:
            self._show_worst()

    def _elbow_frame_from_thread(self, t: float) -> None:
        self.session.call(named("animating the elbow", lambda: self._elbow_frame(t)))

    def _elbow_end_from_thread(self) -> None:
        self.session.call(named("animating the elbow", lambda: self._show_worst()))

    def _elbow_frame(self, t: float) -> None:
        anim = self.animation
        if anim is None or not self.scene.elbow_shown:
            return
        fraction = float(np.clip(t / ELBOW_ANIMATION_S, 0.0, 1.0))
        k = int(round(fraction * (len(anim.s) - 1)))
        with self.studio.client.atomic():
            self.scene.show_body_pose(anim.poses[k])
            result = self.elbow_result
            if result is not None and anim.s[k] >= result.where.get("arc_position", np.inf):
                self._colour_worst()

    def _show_worst(self) -> None:
        """Stop at the worst sample (the core's pose, settled on the tracks)."""
        result = self.elbow_result
        if result is None or not self.scene.elbow_shown:
            return
        with self.studio.client.atomic():
            self.scene.show_body_pose(result.worst_transform)
            self._colour_worst()

    def _colour_worst(self) -> None:
        result = self.elbow_result
        part = result.where.get("part") if result is not None else None
        if not part or self._worst_shown:
            return
        colour = clearance_colour(result.worst_clearance)
        names = [p.name for p in self.view.parts if p.name == part or p.link == part]
        self.scene.set_colours({name: colour for name in names})
        self._worst_shown = True

    def leave_elbow(self) -> None:
        """Back to the straight pipe with the design's joints."""
        self.elbow_clock.pause()
        if not self.scene.elbow_shown:
            return
        self.scene.show_elbow(False)
        self.gui.show_elbow_mode(False)
        self.refresh()
        self.studio.frame_if_lost()

    def _elbow_stale(self) -> None:
        """A joint or pipe change invalidates the elbow result shown."""
        if self.elbow_result is not None:
            self.gui.set_elbow_result(
                "<small>Changed since the last elbow check: press Animate passage.</small>"
            )
            self.elbow_result = None
        self.leave_elbow()

    # -- saving --------------------------------------------------------------------------

    def schedule_save(self) -> None:
        """Save soon (throttled while a slider is dragged; the last state is saved)."""
        self._saver.schedule()

    def flush(self) -> None:
        """Save the shown joints/pipe/elbow/drives now (autofit)."""
        self._saver.save_now()

    def _store(self) -> None:
        """Through the session's save path, unless the design already holds them."""
        if self._matches_design():  # e.g. a slider moved and back: nothing to store
            if not self.session.closed.is_set():
                self.studio.show_save_state("saved")
            return
        if self.studio.save_tracked(
            joints=self.joints.model_dump(),
            pipe=self.pipe.model_dump(),
            elbow=self.elbow.model_dump(),
            drives=self.drives.model_dump(),
        ):
            self.saves += 1

    def _matches_design(self) -> bool:
        d = self.studio.tracked
        return (
            d.joints == self.joints
            and d.pipe == self.pipe
            and d.elbow == self.elbow
            and d.drives == self.drives
        )

    # -- teardown ------------------------------------------------------------------------

    def close(self) -> None:
        """Save a pending edit (a tab closed right after a drag) and stop the clock."""
        self.elbow_clock.close()
        self._saver.close()
        self.view = None
        self.animation = None

    def threads(self) -> list[threading.Thread]:
        """The panel's own thread: the elbow clock, once started."""
        return [t for t in (self.elbow_clock.thread,) if t is not None]


def _elbow_text(result: run.ElbowResult, elapsed_ms: float) -> str:
    mark = "✓" if result.passes else "✗"
    lines = [f"**{mark} {md_escape(result.message)}**"]
    if math.isfinite(result.worst_clearance) and result.where.get("part"):
        lines.append(
            f"Worst clearance {result.worst_clearance * 1e3:.1f} mm: "
            + md_escape(result.where.get("description", ""))
        )
    else:
        lines.append(md_escape(result.where.get("description", "")))
    mode = "re-fitted along the way" if result.adaptive else "with the joints above"
    lines.append(f"<small>{mode} · {elapsed_ms:.0f} ms</small>")
    return "\n\n".join(lines)
