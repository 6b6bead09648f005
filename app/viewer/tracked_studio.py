"""The tracked robot's studio for one session: wires GUI, scene, runs, playback and fit.

Flow of an edit: a widget's callback (guarded by the session) validates the new value with
the core's pydantic models, saves the design (``designs.update(..., base_revision=...)``),
updates the scene handles that depend on it and, once a run exists, asks for a re-run. Runs
happen on the session's own worker thread (:class:`~app.viewer.run_worker.RunWorker`),
outside the session lock, so scrubbing and editing stay responsive while the core
integrates; requests that arrive during a run are coalesced into one more run with the
latest design.

The Fit tab is :class:`~app.viewer.tracked_fit_panel.FitPanel`, the Parameters' Environment
folder :class:`~app.viewer.tracked_env_panel.EnvironmentPanel`; what both studios share
(camera, playback clock, save state, teardown) is :class:`~app.viewer.studio_base.StudioBase`.
"""

from __future__ import annotations

import logging
import math
import threading
from typing import Any

import numpy as np
from pydantic import ValidationError

from app.core.designs import Design
from app.core.tracked.design import SimulationSetup, TrackedDesign
from app.core.tracked.fit import GAP_TOL
from app.core.tracked.mechanism import Joints
from app.core.tracked.params import PRESETS, TrackedParams
from app.core.tracked.pipes import pipe_frame
from app.viewer.callbacks import named, same_value
from app.viewer.expressions import check_feedback
from app.viewer.markdown import md_escape
from app.viewer.message_batches import send_apart
from app.viewer.playback import Trajectory
from app.viewer.plots import PlotCursor, later_on
from app.viewer.range_notes import keep_in_range
from app.viewer.run_download import RunDownloads, tracked_run_files
from app.viewer.run_text import end_state
from app.viewer.run_worker import RunWorker
from app.viewer.studio_base import StudioBase
from app.viewer.tracked_control_panel import ControlPanel
from app.viewer.tracked_env_panel import EnvironmentPanel
from app.viewer.tracked_fit_panel import FitPanel
from app.viewer.tracked_gui import (
    CONTACT_CHOICES,
    DEG,
    DT,
    GAMMA,
    MODE_CONSTANT,
    MODE_FUNCTION,
    MODE_HOLD,
    MODE_PROFILE,
    PROFILE_MODELS,
    T_END,
    TORQUE,
    TrackedGui,
    field_meta,
    param_display,
    pretty_symbol,
)
from app.viewer.tracked_positioning import PositioningPanel
from app.viewer.tracked_run import (
    RunError,
    check_expression,
    duration_of,
    fit_design,
    run_design,
    slope_of,
    track_spacing_of,
)
from app.viewer.tracked_scene import TrackedScene, wall_colours

log = logging.getLogger(__name__)

CAMERA_OFFSET = np.array([0.40, -0.42, 0.33])  # camera position relative to the robot
CAMERA_TARGET = np.array([0.0, 0.04, -0.02])


def _validation_message(exc: ValidationError, label: str) -> str:
    msgs = []
    for err in exc.errors():
        msg = str(err.get("msg", "invalid value"))
        msgs.append(msg.removeprefix("Value error, "))
    return f"{label}: " + "; ".join(msgs)


def _format_number(value: float) -> str:
    return f"{value:.6g}"


def _as_float(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


class TrackedStudio(StudioBase):
    gui: TrackedGui | None
    scene: TrackedScene | None

    def __init__(self, session: Any) -> None:
        super().__init__(session, CAMERA_OFFSET, CAMERA_TARGET)
        self.trajectory: Trajectory | None = None
        self.result = None
        self.run = None  # the last run in the pipe (core PipeRun)
        self._lift = np.zeros(0)
        self._clearance = np.zeros((0, 0))
        self._profiles: dict[str, Any] = {kind: model() for kind, model in PROFILE_MODELS.items()}
        self._constants = (0.2, 0.2)
        self._texts = ("0.2", "0.2")
        self._spacing_shown: tuple | None = None  # (mechanism, joints, H) of the note shown
        self.worker = RunWorker(
            session,
            name=f"studio-run-{session.client_id}",
            kinds=("run",),
            read=lambda _kind, _request: self.tracked.model_copy(deep=True),
            work=lambda _kind, design: self._run(design),
            on_busy=self._set_running,
        )
        self.fitting = FitPanel(self)
        self.environment = EnvironmentPanel(self)
        self.control = ControlPanel(self)
        self.positioning = PositioningPanel(self)
        self.plot_cursor = PlotCursor(later_on(session))  # the run plots' "now" mark
        self.downloads = RunDownloads(session, lambda: self.design.name)  # the last run's files

    @property
    def runs(self) -> int:
        """Completed runs (tests wait on it)."""
        return self.worker.completed

    @property
    def run_done(self) -> threading.Condition:
        """Notified after every run."""
        return self.worker.done

    @property
    def tracked(self) -> TrackedDesign:
        return self.session.design.tracked

    # -- construction --------------------------------------------------------------------

    def build(self) -> None:
        s = self.session
        s.add_closer(self._close)
        # the robot in its pipe first, framed, in a batch of its own: a browser draws it
        # while the panel's widgets are built; they follow as one batch (GUI only, applied at
        # once), not as a window every 1/60 s of the build, which would join the robot's
        # batch while it waits for the browser's next frame
        self.scene = TrackedScene(self.client.scene)
        self.fitting.preview()
        self.reset_camera()
        send_apart(self.client)
        self.gui = gui = TrackedGui(self.client.gui)
        with self.client.atomic():
            gui.build(self.design.name, mechanism=self.tracked.mechanism)
        if s.closed.is_set():  # the tab went away while building: stop sending
            return
        self.reload()
        self._wire()
        self.positioning.build()
        self.fitting.wire()
        self.environment.wire()
        self.control.wire()
        self.positioning.wire()
        self.show_save_state("saved")  # last: the widgets show the design and answer edits
        self.fitting.start_envelope()
        self.reset_camera()
        self.watch_camera()

    def _wire(self) -> None:
        g = self.gui
        guard = self.session.guard
        assert g is not None
        g.preset.on_update(guard(self._on_preset))
        g.variant.on_update(guard(self._on_variant))
        g.slope_form.on_update(guard(self._on_slope_form))
        notes = {id(handle): note for handle, note in g.range_notes()}

        def checked(handle: Any, fn: Any) -> Any:  # a value beyond the box's range: a note
            return guard(keep_in_range(fn, notes.get(id(handle))))

        for name, handle in g.params.items():
            handle.on_update(checked(handle, self._param_callback(name)))
        g.mode.on_update(guard(self._on_mode))
        for i, handle in enumerate(g.torque_numbers):
            handle.on_update(guard(self._torque_number_callback(i)))
        for i, handle in enumerate(g.torque_texts):
            handle.on_update(guard(self._torque_text_callback(i)))
        g.profile_kind.on_update(guard(self._on_profile_kind))
        for kind, inputs in g.profile_inputs.items():
            for handle in inputs.values():
                handle.on_update(checked(handle, self._profile_callback(kind)))
        g.gamma_override.on_update(guard(named("overriding γ", self._on_gamma_override)))
        g.gamma_input.on_update(checked(g.gamma_input, named("setting γ", self._on_gamma_override)))
        g.contact_policy.on_update(
            guard(named("choosing what a contact does", lambda _e: self._save_simulation_inputs()))
        )
        g.t_end.on_update(checked(g.t_end, self._on_t_end))
        g.dt.on_update(checked(g.dt, self._on_dt))
        g.run.on_click(guard(named("starting a run", lambda _e: self.request_run())))
        g.use_spacing.on_click(
            guard(named("taking H from the mechanism", lambda _e: self.use_track_spacing()))
        )
        self._wire_playback(g.playback_panel)
        self.downloads.wire(g.downloads)
        g.follow.on_update(guard(self._on_follow))
        g.cut_pipe.on_update(
            guard(named("cutting the pipe open", lambda e: self.scene.set_cut(e.target.value)))
        )
        g.show_path.on_update(
            guard(named("showing the path", lambda e: self.scene.set_path_visible(e.target.value)))
        )
        g.reset_camera.on_click(
            guard(named("resetting the camera", lambda _e: self.reset_camera()))
        )

    def reload(self) -> None:
        """Show the stored design in every widget and in the scene (connect, conflict)."""
        if self.session.closed.is_set():  # a conflict while saving the last edit on close
            return
        g, d = self.gui, self.tracked
        assert g is not None and self.scene is not None
        g.preset.value = d.preset if d.preset in PRESETS else next(iter(PRESETS))
        g.show_preset_note(g.preset.value)
        g.variant.value = d.variant
        g.slope_form.value = d.slope_form
        g.set_params(d.params)
        g.set_param_message("")
        self.environment.reload()
        self.control.reload()
        setup = d.simulation
        if setup.profile is not None:
            self._profiles[setup.profile.kind] = setup.profile
        for profile in self._profiles.values():
            g.set_profile(profile)
        numbers = all(isinstance(v, int | float) for v in setup.torques)
        if numbers:
            self._constants = tuple(float(v) for v in setup.torques)  # type: ignore[assignment]
        self._texts = tuple(
            _format_number(v) if not isinstance(v, str) else v for v in setup.torques
        )  # type: ignore[assignment]
        for i in range(2):
            g.torque_numbers[i].value = TORQUE.show(self._constants[i])
            g.torque_texts[i].value = self._texts[i]
            g.set_expression_message(i, "")
        if setup.mode == "profile":
            mode = MODE_PROFILE
        elif setup.mode == "hold":
            mode = MODE_HOLD
        else:
            mode = MODE_CONSTANT if numbers else MODE_FUNCTION
        g.gamma_override.value = setup.gamma is not None
        g.gamma_input.visible = setup.gamma is not None
        if setup.gamma is not None:
            g.gamma_input.value = GAMMA.show(setup.gamma)
        g.contact_policy.value = next(k for k, v in CONTACT_CHOICES.items() if v == setup.contacts)
        self.show_slope()
        g.mode.value = mode
        g.show_mode(mode)
        kind = setup.profile.kind if setup.profile is not None else g.profile_kind.value
        g.profile_kind.value = kind
        g.show_profile_kind(kind)
        g.t_end.value = T_END.show(setup.t_end)
        g.dt.value = DT.show(setup.dt)
        self._show_duration()
        self.fitting.reload()
        self.show_track_spacing()  # also when the fit check of the stored joints failed

    # -- design edits --------------------------------------------------------------------

    def save_tracked(self, **changes: Any) -> bool:
        """Validate ``changes`` to the tracked design and save; False if rejected/conflicted."""

        def change(design: Design) -> Design:
            merged = {**design.tracked.model_dump(), **changes}
            return design.model_copy(update={"tracked": TrackedDesign.model_validate(merged)})

        saved = self.session.save(change)
        if saved and "pipe" in changes:  # γ of the run follows the pipe
            self.show_slope()
            self._after_design_change()
        return saved

    def show_slope(self) -> None:
        """The slope the next run uses (the pipe's unless overridden) and the plane's tilt."""
        d = self.tracked
        gamma, source = slope_of(d)
        self.gui.show_slope(gamma, source, d.pipe.label())

    def _on_gamma_override(self, _event: Any) -> None:
        g = self.gui
        g.gamma_input.visible = g.gamma_override.value
        self._save_simulation_inputs()
        self.show_slope()

    def _after_design_change(self) -> None:
        if self.result is not None and self.gui.auto_rerun.value:
            self.request_run()

    def _on_preset(self, event: Any) -> None:
        name = event.target.value
        self.gui.show_preset_note(name)
        if self.save_tracked(preset=name, params=PRESETS[name].model_dump()):
            self.params_changed()

    def params_changed(self) -> None:
        """After a save that replaced the parameters (preset, environment): the inputs, the
        notes that depend on them and, once a run exists, a re-run."""
        self.gui.set_params(self.tracked.params)
        self.gui.set_param_message("")
        self._show_duration()
        self.show_track_spacing()
        self.environment.show_forces()
        self._after_design_change()

    def _on_variant(self, event: Any) -> None:
        if self.save_tracked(variant=event.target.value):
            self._after_design_change()

    def _on_slope_form(self, event: Any) -> None:
        if self.save_tracked(slope_form=event.target.value):
            self._after_design_change()

    def _param_callback(self, name: str):
        def on_param(event: Any) -> None:
            self._on_param(name, event.target)

        on_param.__name__ = f"updating {name}"
        return on_param

    def _on_param(self, name: str, handle: Any) -> None:
        display = param_display(name)
        symbol, si_unit, _ = field_meta(TrackedParams, name)
        current = getattr(self.tracked.params, name)
        value = display.store(handle.value)
        if same_value(value, current):
            return
        try:
            params = TrackedParams.model_validate({**self.tracked.params.model_dump(), name: value})
        except ValidationError as exc:
            shown = _format_number(handle.value)
            handle.value = display.show(current)  # before the message: it says what is kept
            self.gui.set_param_message(
                "⚠ "
                + md_escape(
                    _validation_message(exc, f"{pretty_symbol(symbol)} = {shown} {display.unit}")
                )
                + f" - kept {_format_number(display.show(current))} {display.unit}."
            )
            return
        if not self.save_tracked(params=params.model_dump()):
            return
        self.gui.set_param_message("")
        if name == "H":
            self._show_duration()
            self.show_track_spacing()
        self.environment.show_forces()
        self._after_design_change()

    def _shown_joints(self) -> Joints:
        """The joints the Fit tab shows (the stored ones unless an edit is being saved)."""
        return self.fitting.joints if self.fitting.joints is not None else self.tracked.joints

    def show_track_spacing(self) -> None:
        """The note beside H; computed again only when the joints, the mechanism or H changed
        (every fit check asks, most of them for a pipe or the same joints)."""
        key = (self.tracked.mechanism, self._shown_joints(), self.tracked.params.H)
        if key == self._spacing_shown:
            return
        self._spacing_shown = key
        self.gui.show_track_spacing(track_spacing_of(key[0], key[1]), key[2])

    def use_track_spacing(self) -> None:
        """Set H to the mechanism's track spacing, through the parameter's own edit path."""
        spacing = track_spacing_of(self.tracked.mechanism, self._shown_joints())
        if spacing is None:
            return
        handle = self.gui.params["H"]
        handle.value = param_display("H").show(spacing)
        self._on_param("H", handle)

    def _on_mode(self, event: Any) -> None:
        mode = event.target.value
        g = self.gui
        # Carry plain numbers across between the two torque modes.
        if mode == MODE_CONSTANT:
            values = [_as_float(text) for text in self._texts]
            if all(v is not None for v in values):
                self._constants = tuple(values)  # type: ignore[assignment]
                for i in range(2):
                    g.torque_numbers[i].value = TORQUE.show(self._constants[i])
        elif mode == MODE_FUNCTION:
            if all(_as_float(text) is not None for text in self._texts):
                self._texts = tuple(_format_number(v) for v in self._constants)  # type: ignore[assignment]
                for i in range(2):
                    g.torque_texts[i].value = self._texts[i]
                    g.set_expression_message(i, "")
        g.show_mode(mode)
        self._save_simulation_inputs()

    def _torque_number_callback(self, index: int):
        def on_torque(event: Any) -> None:
            values = list(self._constants)
            values[index] = TORQUE.store(event.target.value)
            self._constants = tuple(values)  # type: ignore[assignment]
            self._save_simulation_inputs()

        on_torque.__name__ = f"updating M_n{index + 1}"
        return on_torque

    def _torque_text_callback(self, index: int):
        def on_text(event: Any) -> None:
            text = event.target.value
            texts = list(self._texts)
            texts[index] = text
            self._texts = tuple(texts)  # type: ignore[assignment]
            if self._check_text(index, text):
                self._save_simulation_inputs()

        on_text.__name__ = f"updating M_n{index + 1}(time)"
        return on_text

    def _check_text(self, index: int, text: str) -> bool:
        check = check_expression(text)
        self.gui.set_expression_message(index, check_feedback(text, check))
        return check.ok

    def _on_profile_kind(self, event: Any) -> None:
        self.gui.show_profile_kind(event.target.value)
        self._save_simulation_inputs()

    def _profile_callback(self, kind: str):
        def on_profile(event: Any) -> None:
            model = PROFILE_MODELS[kind]
            values = self.gui.profile_values(kind)
            try:
                profile = model.model_validate({"kind": kind, **values})
            except ValidationError as exc:
                self.gui.set_sim_message(
                    "⚠ " + md_escape(_validation_message(exc, f"{kind} profile"))
                )
                self.gui.set_profile(self._profiles[kind])
                return
            self._profiles[kind] = profile
            self.gui.set_sim_message("")
            self._save_simulation_inputs()

        on_profile.__name__ = f"updating the {kind} profile"
        return on_profile

    def _on_t_end(self, event: Any) -> None:
        self._save_simulation_field("t_end", T_END.store(event.target.value), event.target, T_END)

    def _on_dt(self, event: Any) -> None:
        self._save_simulation_field("dt", DT.store(event.target.value), event.target, DT)

    def _save_simulation_field(self, name: str, value: float, handle: Any, display: Any) -> None:
        current = getattr(self.tracked.simulation, name)
        try:
            SimulationSetup.model_validate({**self.tracked.simulation.model_dump(), name: value})
        except ValidationError as exc:
            self.gui.set_sim_message(
                "⚠ " + md_escape(_validation_message(exc, f"{name} = {_format_number(value)} s"))
            )
            handle.value = display.show(current)
            return
        self.gui.set_sim_message("")
        self._save_simulation_inputs()

    def _simulation_from_widgets(self) -> dict[str, Any]:
        g = self.gui
        mode = g.mode.value
        setup = self.tracked.simulation.model_dump()
        setup["t_end"] = T_END.store(g.t_end.value)
        setup["dt"] = DT.store(g.dt.value)
        kind = g.profile_kind.value
        setup["profile"] = self._profiles[kind].model_dump()
        setup["gamma"] = GAMMA.store(g.gamma_input.value) if g.gamma_override.value else None
        setup["contacts"] = CONTACT_CHOICES[g.contact_policy.value]
        if mode == MODE_PROFILE:
            setup["mode"] = "profile"
        elif mode == MODE_HOLD:
            setup["mode"] = "hold"
        else:
            setup["mode"] = "torques"
            if mode == MODE_CONSTANT:
                setup["torques"] = self._constants
            else:
                texts = []
                for i, text in enumerate(self._texts):
                    if not check_expression(text).ok:
                        # keep the last good value of this torque; the error is shown inline
                        old = self.tracked.simulation.torques[i]
                        texts.append(old)
                    else:
                        texts.append(text)
                setup["torques"] = tuple(texts)
        return setup

    def _save_simulation_inputs(self) -> None:
        setup = self._simulation_from_widgets()
        try:
            SimulationSetup.model_validate(setup)
        except ValidationError as exc:
            self.gui.set_sim_message("⚠ " + md_escape(_validation_message(exc, "simulation")))
            return
        if self.save_tracked(simulation=setup):
            self._show_duration()
            self._after_design_change()

    def _show_duration(self) -> None:
        g = self.gui
        try:
            duration = duration_of(self.tracked)
        except Exception as exc:  # a profile the core rejects for these parameters
            g.profile_duration.content = f"⚠ {md_escape(str(exc))}"
            return
        if duration is None:
            g.profile_duration.content = ""
        else:
            g.profile_duration.content = (
                f"Duration: **{duration:.3g} s** (a profile run lasts the profile, rest to rest)."
            )

    # -- runs ----------------------------------------------------------------------------

    def request_run(self) -> None:
        """Ask for a run of the current design (coalesced; runs on the session's worker)."""
        if self.worker.submit("run") and not self.worker.busy:
            self.gui.set_sim_message("Running…")

    def _run(self, design: TrackedDesign) -> None:
        """On the worker, outside the session lock: simulate, then show it under the lock."""
        settings = self.session.settings
        try:
            outcome = run_design(
                design, max_samples=settings.max_samples, timeout_s=settings.simulation_timeout_s
            )
        except RunError as exc:
            self.session.call(self._show_run_error, str(exc))
        except Exception as exc:
            self.session.report_error("the simulation failed", exc)
        else:
            self.session.call(self._show_outcome, outcome)

    def _set_running(self, running: bool) -> None:
        self.gui.run.disabled = running
        self.gui.run.label = "Running…" if running else "Run"

    def _show_run_error(self, message: str) -> None:
        self.gui.set_sim_message("⚠ " + md_escape(message))

    def _show_outcome(self, outcome: Any) -> None:
        """The run's numbers and plots, then its path, playback and camera, each sent as one
        update (:func:`~app.viewer.message_batches.send_apart`). The browser applies a batch
        of GUI messages at once but a batch that touches the scene at its next 3D frame (and
        draws one for it): the plots do not wait for a frame, and the scene's changes cost
        one frame, not one each."""
        with self.client.atomic():
            playing = self._show_results(outcome)
        send_apart(self.client)
        with self.client.atomic():
            self._show_run_in_scene(outcome, *playing)
        self.client.flush()

    def _show_outcome_now(self, outcome: Any) -> None:
        self._show_run_in_scene(outcome, *self._show_results(outcome))

    def _show_results(self, outcome: Any) -> tuple[bool, float]:
        """The run's numbers, plots and playback range (GUI only); returns whether the
        playback was playing and its time, for :meth:`_show_run_in_scene`."""
        r, run = outcome.result, outcome.run
        self.result, self.run = r, run
        was_playing, at = self.playback.playing, self.playback.time
        n = len(r.t)
        self.trajectory = Trajectory(
            t=np.asarray(r.t, float),
            x=np.asarray(r.x_C, float),
            y=np.asarray(r.y_C, float),
            z=np.asarray(r.z_C, float),
            beta=np.asarray(r.beta, float),
        )
        self._lift = np.asarray(run.wall.lift[:n], float)
        self._clearance = np.asarray(run.wall.clearance[:n], float)
        dt = float(r.t[1] - r.t[0]) if n > 1 else 0.01
        warnings = "".join(f"\n- ⚠ {md_escape(w)}" for w in run.warnings)
        source = "from the pipe" if run.gamma_source == "pipe" else "overridden"
        summary = (
            f"{n} samples, {outcome.elapsed_s * 1e3:.0f} ms, γ = {run.gamma * DEG:.4g}° "
            f"({source}). At t = {r.t[-1]:.3g} s: {end_state(r, self.tracked.params.H)}"
            f"\n\n**{md_escape(run.verdict)}**\n\n{md_escape(run.traction.text)}"
        )
        self.gui.set_sim_message(("Warnings:" + warnings) if warnings else "")
        self.gui.show_result(
            r,
            summary,
            clearance=self._clearance.min(axis=1) if self._clearance.size else None,
            contact_times=tuple(c.time for c in run.contacts),
            now=min(at, float(r.t[-1])) if was_playing or at > 0 else 0.0,  # as shown below
        )
        self.plot_cursor.attach(list(self.gui.plots.values()))
        done = outcome.design_run
        self.downloads.offer(None if done is None else lambda: tracked_run_files(done))
        self.gui.playback_panel.set_range(self.trajectory.t_end, dt)
        self.control.show(r.t, outcome.control)
        return was_playing, at

    def _show_run_in_scene(self, outcome: Any, was_playing: bool, at: float) -> None:
        """The run's path, the pipe it ran in, the robot at the playback time, the camera."""
        run = outcome.run
        self.scene.set_plane_normal(pipe_frame(run.pipe)[:3, 2])
        if run.pipe != self.scene.pipe:  # γ overridden (or no longer): tilt pipe and robot
            self._show_pipe_of_run(run.pipe)
        self.scene.show_path(self.trajectory.x, self.trajectory.y, self.trajectory.z)
        self.playback.load(self.trajectory)
        if was_playing or at > 0:
            self.playback.seek(min(at, self.trajectory.t_end))
        if was_playing:
            self.playback.play()
        self.frame_if_lost()

    def pipe_changed(self) -> None:
        """The pipe changed (Fit tab): the last run's path and playback belong to the old
        pipe. Before the new pipe is drawn: the robot goes back to rest (in the new pipe's
        plane of motion) and the old path goes; a re-run draws the new one."""
        self.playback.load(None)
        self.trajectory = None
        self.scene.clear_path()
        self.scene.set_plane_normal(pipe_frame(self.fitting.pipe)[:3, 2])
        self.scene.set_pose(0.0, 0.0, 0.0, 0.0)
        self.gui.playback_panel.show_time(0.0)

    def _show_pipe_of_run(self, pipe: Any) -> None:
        """Draw ``pipe`` and the robot in it at the shown joints (the fit check's pose)."""
        self.scene.set_pipe(pipe)
        try:
            view = fit_design(self.tracked.mechanism, self._shown_joints(), pipe)
        except ValueError:
            return
        points = [p for _, p in view.fit.contact_points]
        self.scene.show_fit(view.parts, view.fit.body_transform, points, {})

    # -- playback ------------------------------------------------------------------------

    def sample_at(self, t: float) -> int:
        """Index of the output sample shown at playback time ``t`` (the nearest)."""
        ts = self.trajectory.t
        i = int(np.clip(np.searchsorted(ts, t), 0, len(ts) - 1))
        if i > 0 and abs(ts[i - 1] - t) <= abs(ts[i] - t):
            i -= 1
        return i

    def _show_time(self, t: float) -> None:
        if self.trajectory is None or self.scene is None:
            return
        if self.scene.elbow_shown:  # the dynamics plays in the straight pipe
            self.fitting.leave_elbow()
        pose = self.trajectory.pose_at(t)
        i = self.sample_at(t)
        lift = float(np.interp(t, self.trajectory.t, self._lift))
        self.scene.set_pose(pose.x, pose.y, pose.z, pose.beta, lift)
        parts = self.fitting.view.parts if self.fitting.view is not None else []
        self.scene.set_colours(wall_colours(parts, self._clearance[i], GAP_TOL))
        self._follow_camera()
        self.gui.playback_panel.show_time(t)
        self.plot_cursor.show(t)

    # -- teardown ------------------------------------------------------------------------

    def _close(self) -> None:
        self.positioning.close()
        self.fitting.close()
        super()._close()

    def _forget_results(self) -> None:
        self.trajectory = None
        self.result = None
        self.run = None

    def threads(self) -> list[threading.Thread]:
        return [*super().threads(), *self.fitting.threads(), *self.positioning.threads()]
