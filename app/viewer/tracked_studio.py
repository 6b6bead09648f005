"""The tracked robot's studio for one session: wires GUI, scene, runs, playback and fit.

Flow of an edit: a widget's callback (guarded by the session) validates the new value with
the core's pydantic models, saves the design (``designs.update(..., base_revision=...)``),
updates the scene handles that depend on it and, once a run exists, asks for a re-run. Runs
happen on the session's own worker thread, outside the session lock, so scrubbing and
editing stay responsive while the core integrates; requests that arrive during a run are
coalesced into one more run with the latest design.

The Fit tab is :class:`~app.viewer.tracked_fit_panel.FitPanel`.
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
from app.core.tracked.params import PRESETS, TrackedParams
from app.viewer.callbacks import named, same_value
from app.viewer.camera import CameraFollower
from app.viewer.playback import Playback, Trajectory
from app.viewer.tracked_fit_panel import FitPanel
from app.viewer.tracked_gui import (
    DEG,
    DT,
    MODE_CONSTANT,
    MODE_FUNCTION,
    MODE_PROFILE,
    PROFILE_MODELS,
    T_END,
    TORQUE,
    TrackedGui,
    expression_message,
    field_meta,
    md_escape,
    param_display,
    pretty_symbol,
)
from app.viewer.tracked_run import RunError, check_expression, duration_of, run_design
from app.viewer.tracked_scene import TrackedScene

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


class TrackedStudio:
    def __init__(self, session: Any) -> None:
        self.session = session
        self.client = session.client
        self.gui: TrackedGui | None = None
        self.scene: TrackedScene | None = None
        self.trajectory: Trajectory | None = None
        self.result = None
        self.runs = 0  # completed runs (tests wait on it)
        self._profiles: dict[str, Any] = {kind: model() for kind, model in PROFILE_MODELS.items()}
        self._constants = (0.2, 0.2)
        self._texts = ("0.2", "0.2")
        self.camera = CameraFollower(self.client, CAMERA_OFFSET, CAMERA_TARGET)
        cid = session.client_id
        self.playback = Playback(
            self._frame_from_thread,
            name=f"studio-playback-{cid}",
            lock=session.lock,
        )
        self._run_wanted = threading.Event()
        self._run_thread: threading.Thread | None = None
        self._running = False
        self.run_done = threading.Condition()
        self.fitting = FitPanel(self)

    @property
    def design(self) -> Design:
        return self.session.design

    @property
    def tracked(self) -> TrackedDesign:
        return self.session.design.tracked

    # -- construction --------------------------------------------------------------------

    def build(self) -> None:
        s = self.session
        s.add_closer(self._close)
        self.gui = gui = TrackedGui(self.client.gui)
        gui.build(self.design.name, mechanism=self.tracked.mechanism)
        if s.closed.is_set():  # the tab went away while building: stop sending
            return
        self.scene = TrackedScene(self.client.scene)
        self.show_save_state("saved")
        self.reload()
        self._wire()
        self.fitting.wire()
        self.fitting.start_envelope()
        self.reset_camera()

    def _wire(self) -> None:
        g = self.gui
        guard = self.session.guard
        assert g is not None
        g.preset.on_update(guard(self._on_preset))
        g.variant.on_update(guard(self._on_variant))
        g.slope_form.on_update(guard(self._on_slope_form))
        for name, handle in g.params.items():
            handle.on_update(guard(self._param_callback(name)))
        g.mode.on_update(guard(self._on_mode))
        for i, handle in enumerate(g.torque_numbers):
            handle.on_update(guard(self._torque_number_callback(i)))
        for i, handle in enumerate(g.torque_texts):
            handle.on_update(guard(self._torque_text_callback(i)))
        g.profile_kind.on_update(guard(self._on_profile_kind))
        for kind, inputs in g.profile_inputs.items():
            for handle in inputs.values():
                handle.on_update(guard(self._profile_callback(kind)))
        g.t_end.on_update(guard(self._on_t_end))
        g.dt.on_update(guard(self._on_dt))
        g.run.on_click(guard(named("starting a run", lambda _e: self.request_run())))
        g.play.on_click(guard(named("play", lambda _e: self.playback.play())))
        g.pause.on_click(guard(named("pause", lambda _e: self.playback.pause())))
        g.time.on_update(guard(self._on_scrub))
        g.speed.on_update(guard(self._on_speed))
        g.loop.on_update(guard(named("loop", lambda e: self.playback.set_loop(e.target.value))))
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
        else:
            mode = MODE_CONSTANT if numbers else MODE_FUNCTION
        g.mode.value = mode
        g.show_mode(mode)
        kind = setup.profile.kind if setup.profile is not None else g.profile_kind.value
        g.profile_kind.value = kind
        g.show_profile_kind(kind)
        g.t_end.value = T_END.show(setup.t_end)
        g.dt.value = DT.show(setup.dt)
        self._show_duration()
        self.fitting.reload()

    # -- design edits --------------------------------------------------------------------

    def _save_tracked(self, **changes: Any) -> bool:
        """Validate ``changes`` to the tracked design and save; False if rejected/conflicted."""

        def change(design: Design) -> Design:
            merged = {**design.tracked.model_dump(), **changes}
            return design.model_copy(update={"tracked": TrackedDesign.model_validate(merged)})

        return self.session.save(change)

    def _after_design_change(self) -> None:
        if self.result is not None and self.gui.auto_rerun.value:
            self.request_run()

    def _on_preset(self, event: Any) -> None:
        name = event.target.value
        self.gui.show_preset_note(name)
        if self._save_tracked(preset=name, params=PRESETS[name].model_dump()):
            self.gui.set_params(self.tracked.params)
            self.gui.set_param_message("")
            self._show_duration()
            self._after_design_change()

    def _on_variant(self, event: Any) -> None:
        if self._save_tracked(variant=event.target.value):
            self._after_design_change()

    def _on_slope_form(self, event: Any) -> None:
        if self._save_tracked(slope_form=event.target.value):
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
            self.gui.set_param_message(
                "⚠ "
                + md_escape(
                    _validation_message(exc, f"{pretty_symbol(symbol)} = {shown} {display.unit}")
                )
                + f" - kept {_format_number(display.show(current))} {display.unit}."
            )
            handle.value = display.show(current)
            return
        if not self._save_tracked(params=params.model_dump()):
            return
        self.gui.set_param_message("")
        if name == "H":
            self._show_duration()
        self._after_design_change()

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
        if not check.ok:
            self.gui.set_expression_message(
                index, expression_message(text, check.column, check.message)
            )
            return False
        warn = "; ".join(check.warnings)
        self.gui.set_expression_message(
            index, f"<small>ℹ {md_escape(warn)}</small>" if warn else ""
        )
        return True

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
        if mode == MODE_PROFILE:
            setup["mode"] = "profile"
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
        if self._save_tracked(simulation=setup):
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
        if self.session.closed.is_set():
            return
        self._run_wanted.set()
        if self._run_thread is None:
            self._run_thread = threading.Thread(
                target=self._run_loop, name=f"studio-run-{self.session.client_id}", daemon=True
            )
            self._run_thread.start()
        if not self._running:
            self.gui.set_sim_message("Running…")

    def _run_loop(self) -> None:
        closed = self.session.closed
        while not closed.is_set():
            if not self._run_wanted.wait(timeout=0.5):
                continue
            self._run_wanted.clear()
            if closed.is_set():
                break
            design = self.session.call(
                named("reading the design", lambda: self.tracked.model_copy(deep=True))
            )
            if design is None:
                continue
            self._running = True
            self.session.call(self._set_running, True)
            try:
                outcome = run_design(
                    design,
                    max_samples=self.session.settings.max_samples,
                    timeout_s=self.session.settings.simulation_timeout_s,
                )
            except RunError as exc:
                self.session.call(self._show_run_error, str(exc))
            except Exception as exc:
                self.session.report_error("the simulation failed", exc)
            else:
                self.session.call(self._show_outcome, outcome)
            finally:
                self._running = False
                self.session.call(self._set_running, False)
                with self.run_done:
                    self.runs += 1
                    self.run_done.notify_all()

    def _set_running(self, running: bool) -> None:
        self.gui.run.disabled = running
        self.gui.run.label = "Running…" if running else "Run"

    def _show_run_error(self, message: str) -> None:
        self.gui.set_sim_message("⚠ " + md_escape(message))

    def _show_outcome(self, outcome: Any) -> None:
        r = outcome.result
        self.result = r
        was_playing, at = self.playback.playing, self.playback.time
        self.trajectory = Trajectory(
            t=np.asarray(r.t, float),
            x=np.asarray(r.x_C, float),
            y=np.asarray(r.y_C, float),
            z=np.asarray(r.z_C, float),
            beta=np.asarray(r.beta, float),
        )
        dt = float(r.t[1] - r.t[0]) if len(r.t) > 1 else 0.01
        warnings = "".join(f"\n- ⚠ {md_escape(w)}" for w in r.warnings)
        summary = (
            f"{len(r.t)} samples, {outcome.elapsed_s * 1e3:.0f} ms. At t = {r.t[-1]:.3g} s: "
            f"x_C = {r.x_C[-1]:.4g} m, y_C = {r.y_C[-1]:.4g} m, β = {r.beta[-1] * DEG:.4g}°; "
            f"max |V_C| = {np.max(np.abs(r.V_C)):.4g} m/s."
        )
        self.gui.set_sim_message(("Warnings:" + warnings) if warnings else "")
        self.gui.show_result(r, summary)
        self.gui.set_time_range(self.trajectory.t_end, dt)
        self.scene.show_path(self.trajectory.x, self.trajectory.y, self.trajectory.z)
        self.playback.load(self.trajectory)
        if was_playing or at > 0:
            self.playback.seek(min(at, self.trajectory.t_end))
        if was_playing:
            self.playback.play()

    # -- playback ------------------------------------------------------------------------

    def _frame_from_thread(self, t: float) -> None:
        self.session.call(self._show_time, t)

    def _show_time(self, t: float) -> None:
        if self.trajectory is None or self.scene is None:
            return
        if self.scene.elbow_shown:  # the dynamics plays in the straight pipe
            self.fitting.leave_elbow()
        pose = self.trajectory.pose_at(t)
        self.scene.set_pose(pose.x, pose.y, pose.z, pose.beta)
        self._follow_camera()
        self.gui.time.value = float(min(max(t, self.gui.time.min), self.gui.time.max))

    def _on_scrub(self, event: Any) -> None:
        self.playback.pause()
        self.playback.seek(event.target.value)

    def _on_speed(self, event: Any) -> None:
        self.playback.set_speed(float(event.target.value.rstrip("×")))

    # -- view ----------------------------------------------------------------------------

    def _on_follow(self, event: Any) -> None:
        self.camera.forget_offsets()
        if event.target.value:
            self._follow_camera()

    def reset_camera(self) -> None:
        self.camera.reset(self.scene.robot_position())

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
        self.fitting.close()
        self.playback.close()
        self._run_wanted.set()  # wake the run loop so that it sees `closed`
        if self.scene is not None:
            self.scene.release()
        self.trajectory = None
        self.result = None

    def threads(self) -> list[threading.Thread]:
        threads = (self.playback.thread, self._run_thread, *self.fitting.threads())
        return [t for t in threads if t is not None]
