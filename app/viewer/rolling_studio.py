"""The rolling quadrupeds' studio for one session: wires GUI, scene, analysis, runs, gait.

Flow of an edit (a slider, a dropdown, a number; guarded by the session): the new design
is validated by the core (``RollingDesign``), the core's geometry and ``analyze`` (both
models) are shown (the legs, the CM marker, the readout and the table), then it is saved
(``designs.update(..., base_revision=...)``; a conflict reloads the stored design).
That path does no integration, so it stays well under a frame; the new design is drawn
before it is saved, so the disk never delays what the user sees (the timings are shown in
the *Rolling* tab and kept in :attr:`RollingStudio.last_timing`).

Runs and gaits happen on the session's own worker thread
(:class:`~app.viewer.run_worker.RunWorker`), outside the session lock, so editing and
scrubbing stay responsive; requests that arrive during a job are coalesced into one more
job with the latest inputs. One :class:`~app.viewer.playback.Playback`
plays whichever result was loaded last (a run or a gait). A design edit leaves the result
(it belongs to the old design): playback stops and the scene shows the new design.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.rolling.design import RollingDesign
from app.viewer import rolling_run as rr
from app.viewer.callbacks import named
from app.viewer.expressions import check_feedback
from app.viewer.markdown import md_escape
from app.viewer.playback import Trajectory
from app.viewer.rolling_gui import (
    CUSTOM,
    DEG,
    LINK_FIELDS,
    RUN_KINDS,
    RUN_LABELS,
    SHELL_FIELDS,
    TILT_CHOICES,
    RollingGui,
)
from app.viewer.rolling_scene import RollingScene
from app.viewer.run_worker import RunWorker
from app.viewer.studio_base import StudioBase

log = logging.getLogger(__name__)

CAMERA_OFFSET = np.array([0.26, -0.40, 0.20])  # camera relative to the shell centre
CAMERA_TARGET = np.array([0.0, 0.0, -0.02])
RUN_DEFAULTS = {  # kind → (t_end, dt)
    rr.KIND_CONSTANT: (20.0, 0.02),
    rr.KIND_SQUARE: (80.0, 0.05),
    rr.KIND_CIRCLE: (30.0, 0.05),
    rr.KIND_FUNCTIONS: (80.0, 0.05),
}


_ROUTINE_NOTES = ("STEP for smooth", "IF switches", "unbalanced trailing")


def _condensed(warnings: tuple[str, ...]) -> str:
    """The core's run warnings without the routine per-switch notes (counted instead)."""
    routine = [w for w in warnings if any(k in w for k in _ROUTINE_NOTES)]
    rest = list(dict.fromkeys(w for w in warnings if w not in routine))
    text = "; ".join(rest)
    if routine:
        text += (
            f" ({len(routine)} notes on the IF switches and parentheses of the motor functions.)"
        )
    return text


@dataclass(frozen=True)
class Timing:
    """Wall-clock times (s) of the last design edit: validate, save, analyze, redraw.
    What the user waits for is validate + analyze + redraw (the save comes after)."""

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


def _set_in_legs(field: str, value: float) -> Callable[[dict], None]:
    """A design data change: ``field`` of every leg set to ``value``."""

    def change(data: dict) -> None:
        for leg in data["legs"]:
            leg[field] = value

    return change


def _nlerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    if float(np.dot(q0, q1)) < 0:
        q1 = -q1
    q = (1 - s) * q0 + s * q1
    return q / np.linalg.norm(q)


class RollingStudio(StudioBase):
    gui: RollingGui | None
    scene: RollingScene | None

    def __init__(self, session: Any) -> None:
        super().__init__(session, CAMERA_OFFSET, CAMERA_TARGET)
        self.geometry: rr.Geometry | None = None
        self.analysis: rr.Analysis | None = None
        self.run_result: rr.RunResult | None = None
        self.walk_result: rr.WalkResult | None = None
        self.loaded: str | None = None  # "run" | "walk": what the playback plays
        self.last_timing: Timing | None = None
        self._redraw_s = 0.0
        self._texts = list(rr.PAPER_SQUARE_MOTORS)
        self._presets = rr.presets_for(self.rolling.family)
        self.worker = RunWorker(
            session,
            name=f"studio-rolling-{session.client_id}",
            kinds=("run", "walk"),
            read=lambda _kind, request: (request, self.rolling.model_copy(deep=True)),
            work=self._do_job,
            on_busy=self._set_busy,
        )

    @property
    def jobs(self) -> int:
        """Completed runs and gaits (tests wait on it)."""
        return self.worker.completed

    @property
    def job_done(self) -> threading.Condition:
        """Notified after every run and gait."""
        return self.worker.done

    @property
    def rolling(self) -> RollingDesign:
        return self.session.design.rolling

    # -- construction ----------------------------------------------------------------------

    def build(self) -> None:
        s = self.session
        s.add_closer(self._close)
        d = self.rolling
        leg_names = [leg.name for leg in d.legs] if d.legs is not None else []
        self.gui = RollingGui(self.client.gui)
        self.gui.build(self.design.name, d.family, self._presets, leg_names)
        if s.closed.is_set():
            return
        self.geometry = rr.geometry(d)
        self.scene = RollingScene(self.client.scene, self.geometry)
        self.show_save_state("saved")
        self.gui.show_run_kind(rr.KIND_CONSTANT)
        self.reload()
        self._wire()
        self.reset_camera()

    def _wire(self) -> None:
        g = self.gui
        guard = self.session.guard
        g.preset.on_update(guard(self._on_preset))
        g.state.on_update(guard(self._on_state))
        g.opening.on_update(guard(self._on_opening))
        g.all_hips.on_update(guard(self._on_all_hips))
        for i, handle in enumerate(g.hips):
            handle.on_update(guard(self._joint_callback(i, "hip_angle")))
        for i, handle in enumerate(g.knees):
            handle.on_update(guard(self._joint_callback(i, "knee_angle")))
        for name, handle in g.shell_inputs.items():
            handle.on_update(guard(self._shell_callback(name)))
        for name, handle in g.link_inputs.items():
            handle.on_update(guard(self._link_callback(name)))
        for handle in (g.gamma, g.T_c, g.gamma_v, g.omega):
            handle.on_update(guard(named("updating the analysis", lambda _e: self.refresh())))
        g.run_kind.on_update(guard(self._on_run_kind))
        g.speed_choice.on_update(guard(self._on_speed_choice))
        for i, handle in enumerate(g.function_texts):
            handle.on_update(guard(self._function_callback(i)))
        g.load_square.on_click(guard(named("loading the square path", self._on_load_square)))
        g.run.on_click(guard(named("starting a run", lambda _e: self.request_run())))
        g.walk.on_click(guard(named("starting a gait", lambda _e: self.request_walk())))
        for kind, panel in (("run", g.run_playback), ("walk", g.walk_playback)):
            self._wire_playback(
                panel,
                shown=lambda kind=kind: self.loaded == kind,
                show=lambda kind=kind: self._load(kind),
            )
        g.show_path.on_update(guard(named("showing the path", self._on_show_path)))
        g.follow.on_update(guard(named("following", self._on_follow)))
        g.reset_camera.on_click(
            guard(named("resetting the camera", lambda _e: self.reset_camera()))
        )

    def reload(self) -> None:
        """Show the stored design in every widget and in the scene (connect, conflict)."""
        self._show_preset()
        self.gui.set_design_message("")
        self._leave_results()
        self._show_design(self.rolling)
        self._show_timing(Timing(0.0, 0.0, self.analysis.elapsed_s, self._redraw_s), None)

    # -- design edits ----------------------------------------------------------------------

    def _edit(self, what: str, change: Any, revert: Any) -> bool:
        """Validate ``change(data)`` of the stored design with the core, show it, save it.

        The new design is drawn and analysed before it is saved: what the user sees never
        waits for the disk. A save that fails reloads the stored design (the session's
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
        self._leave_results()
        self._show_design(new)
        shown = time.perf_counter()
        if not self.session.save(lambda design: design.model_copy(update={"rolling": new})):
            return False
        saved = time.perf_counter()
        self._show_preset_label()
        self._show_timing(
            Timing(validated - started, saved - shown, self.analysis.elapsed_s, self._redraw_s),
            saved - shown,
        )
        return True

    def _show_design(self, rolling: RollingDesign) -> None:
        """Geometry and analysis of ``rolling`` → scene, readout, table."""
        a = self._analyze(rolling)
        t0 = time.perf_counter()
        with self.client.atomic():
            self.geometry = rr.geometry(rolling)
            self.scene.geometry = self.geometry
            self.scene.show_design()
            self.gui.show_analysis(self.geometry, a)
            self.gui.show_state(rolling.state)
        self._redraw_s = time.perf_counter() - t0

    def _show_timing(self, timing: Timing, save_s: float | None) -> None:
        self.last_timing = timing
        self.gui.set_timing(
            timing.analyze * 1e3, timing.redraw * 1e3, None if save_s is None else save_s * 1e3
        )

    def _analyze(self, rolling: RollingDesign | None = None) -> rr.Analysis:
        g = self.gui
        self.analysis = rr.analyze_both(
            self.rolling if rolling is None else rolling,
            gamma=math.radians(float(g.gamma.value)),
            T_c=max(float(g.T_c.value), 0.0),
            gamma_v=max(float(g.gamma_v.value), 0.0),
            omega=float(g.omega.value),
        )
        return self.analysis

    def refresh(self) -> None:
        """Re-analyze for new incline/friction inputs (nothing to save)."""
        a = self._analyze()
        t0 = time.perf_counter()
        self.gui.show_analysis(self.geometry, a)
        self.gui.set_timing(a.elapsed_s * 1e3, (time.perf_counter() - t0) * 1e3, None)

    def _show_preset(self) -> None:
        """The design in the Design tab, with the preset it equals (or "(modified)")."""
        self.gui.set_design(self.rolling, rr.matching_preset(self.rolling))
        self._show_preset_label()

    def _show_preset_label(self) -> None:
        name = rr.matching_preset(self.rolling)
        self.gui.preset.value = name or CUSTOM
        note = self._presets.get(name, "") if name else "The design differs from every preset."
        self.gui.preset_note.content = f"<small>{md_escape(note)}</small>"

    def _on_preset(self, event: Any) -> None:
        name = event.target.value
        if name not in self._presets:  # "(modified)" is a state, not a choice
            self._show_preset_label()
            return
        self._edit(f"preset {name}", lambda _d: rr.preset(name).model_dump(), lambda: None)
        self._show_preset()

    def _edit_widget(
        self, event: Any, what: str, change: Callable[[dict], None], shown: Any
    ) -> bool:
        """:meth:`_edit` of one widget's value: ``change(data)`` puts it into the design's
        data; if the core refuses it, the widget shows ``shown`` (the stored value) again."""

        def changed(data: dict) -> dict:
            change(data)
            return data

        def revert() -> None:
            event.target.value = shown

        return self._edit(what, changed, revert)

    def _on_state(self, event: Any) -> None:
        state = event.target.value
        self._edit_widget(
            event, f"state {state}", lambda d: d.update(state=state), self.rolling.state
        )

    def _on_opening(self, event: Any) -> None:
        value = math.radians(float(event.target.value))
        stored = self.rolling.shell.open_angle
        self._edit_widget(
            event, "lid opening", lambda d: d["shell"].update(open_angle=value), stored * DEG
        )

    def _on_all_hips(self, event: Any) -> None:
        value = math.radians(float(event.target.value))
        stored = self.rolling.legs[0].hip_angle
        what = f"all hips = {event.target.value:g}°"
        if self._edit_widget(event, what, _set_in_legs("hip_angle", value), stored * DEG):
            for handle in self.gui.hips:
                handle.value = float(event.target.value)

    def _joint_callback(self, index: int, field: str):
        label = "hip" if field == "hip_angle" else "knee"

        def on_joint(event: Any) -> None:
            value = math.radians(float(event.target.value))
            stored = getattr(self.rolling.legs[index], field)
            if math.isclose(value, stored, abs_tol=1e-12):
                return
            what = f"{self.rolling.legs[index].name} {label} = {event.target.value:g}°"
            self._edit_widget(
                event, what, lambda d: d["legs"][index].update({field: value}), stored * DEG
            )

        on_joint.__name__ = f"moving leg {index + 1}'s {label}"
        return on_joint

    def _shell_callback(self, name: str):
        label, display = SHELL_FIELDS[name]

        def on_shell(event: Any) -> None:
            value = display.store(event.target.value)
            stored = getattr(self.rolling.shell, name)
            if math.isclose(value, stored, rel_tol=1e-12):
                return
            self._edit_widget(
                event,
                f"{label} = {event.target.value:g}",
                lambda d: d["shell"].update({name: value}),
                display.show(stored),
            )

        on_shell.__name__ = f"updating {name}"
        return on_shell

    def _link_callback(self, name: str):
        label, display = LINK_FIELDS[name]

        def on_link(event: Any) -> None:
            value = display.store(event.target.value)
            stored = getattr(self.rolling.legs[0], name)
            self._edit_widget(
                event,
                f"{label} = {event.target.value:g}",
                _set_in_legs(name, value),
                display.show(stored),
            )

        on_link.__name__ = f"updating {name}"
        return on_link

    # -- runs ------------------------------------------------------------------------------

    def _run_kind(self) -> str:
        return RUN_KINDS[self.gui.run_kind.value]

    def _on_run_kind(self, event: Any) -> None:
        kind = RUN_KINDS[event.target.value]
        self.gui.show_run_kind(kind)
        t_end, dt = RUN_DEFAULTS[kind]
        self.gui.t_end.value = t_end
        self.gui.dt.value = dt

    def _on_speed_choice(self, event: Any) -> None:
        choice = event.target.value
        if choice in rr.CONSTANT_SPEEDS:
            self.gui.motor_speed.value = rr.CONSTANT_SPEEDS[choice]

    def _function_callback(self, index: int):
        def on_text(event: Any) -> None:
            self._texts[index] = event.target.value
            self._check_function(index)

        on_text.__name__ = f"checking motor {index + 1}'s function"
        return on_text

    def _check_function(self, index: int) -> bool:
        text = self._texts[index]
        check = rr.check_expression(text)
        # not the advice to prefer STEP to IF: the paper's motor functions are IFs by design
        self.gui.set_function_message(index, check_feedback(text, check, skip=("STEP for smooth",)))
        return check.ok

    def _on_load_square(self, _event: Any) -> None:
        for i, text in enumerate(rr.PAPER_SQUARE_MOTORS):
            self._texts[i] = text
            self.gui.function_texts[i].value = text
            self._check_function(i)

    def _run_request(self) -> rr.RunRequest | None:
        g = self.gui
        kind = self._run_kind()
        if kind == rr.KIND_FUNCTIONS:
            bad = [i for i in range(4) if not self._check_function(i)]
            if bad:
                self.gui.set_run_message(
                    "⚠ fix motor " + ", ".join(str(i + 1) for i in bad) + " first (see above)."
                )
                return None
        tilt = TILT_CHOICES.index(g.tilt.value) if g.tilt.value in TILT_CHOICES else 0
        return rr.RunRequest(
            kind=kind,
            t_end=float(g.t_end.value),
            dt=float(g.dt.value),
            omega=float(g.motor_speed.value),
            lam=math.radians(rr.PAPER_TILTS_DEG[tilt]),
            drive=float(g.drive.value),
            functions=tuple(self._texts),
            T_c=float(g.run_T_c.value),
            gamma_v=float(g.run_gamma_v.value),
        )

    def request_run(self) -> None:
        req = self._run_request()
        if req is not None:
            self.worker.submit("run", req)
            self.gui.set_run_message("Running…")

    def request_walk(self) -> None:
        g = self.gui
        req = rr.WalkRequest(
            state=g.walk_state.value,
            stride=float(g.stride.value) / 1e3,
            step_height=float(g.step_height.value) / 1e3,
            t_shift=float(g.t_shift.value),
            t_swing=float(g.t_swing.value),
            cycles=int(g.cycles.value),
        )
        self.worker.submit("walk", req)
        self.gui.set_walk_message("Planning the gait…")

    def _do_job(self, kind: str, job: tuple[Any, RollingDesign]) -> None:
        """On the worker, outside the session lock: the run or the gait, then show it."""
        settings = self.session.settings
        req, design = job
        try:
            if kind == "run":
                out = rr.run(
                    design,
                    req,
                    timeout_s=settings.simulation_timeout_s,
                    max_samples=settings.max_samples,
                )
                self.session.call(self._show_run, out, design)
            else:
                out = rr.walk(design, req, max_samples=settings.max_samples)
                self.session.call(self._show_walk, out, design)
        except rr.RunError as exc:
            self.session.call(self._show_job_error, kind, str(exc))
        except Exception as exc:
            self.session.report_error(f"the {kind} failed", exc)
            self.session.call(self._show_job_error, kind, f"the {kind} failed: {exc}")

    def _set_busy(self, busy: bool) -> None:
        self.gui.run.disabled = busy
        self.gui.walk.disabled = busy

    def _show_job_error(self, kind: str, message: str) -> None:
        text = "⚠ " + md_escape(message)
        if kind == "run":
            self.gui.set_run_message(text)
        else:
            self.gui.set_walk_message(text)

    def _stale(self, design: RollingDesign) -> bool:
        return design.model_dump() != self.rolling.model_dump()

    def _show_run(self, r: rr.RunResult, design: RollingDesign) -> None:
        if self._stale(design):
            self.gui.set_run_message("The design changed during the run: run again.")
            return
        self.run_result = r
        self.gui.set_run_message(
            f"<small>{len(r.t)} samples in {r.elapsed_s * 1e3:.0f} ms. "
            + md_escape(_condensed(r.warnings))
            + "</small>"
        )
        self.gui.show_run(r)
        dt = float(r.t[1] - r.t[0]) if len(r.t) > 1 else 0.01
        self.gui.run_playback.set_range(r.t_end, dt)
        if r.t_end >= 40:  # long runs: start faster
            self.gui.run_playback.speed.value = "8×"
        self._load("run")
        self._frame_path(r.x, r.y)

    def _show_walk(self, w: rr.WalkResult, design: RollingDesign) -> None:
        if self._stale(design):
            self.gui.set_walk_message("The design changed while planning: walk again.")
            return
        self.walk_result = w
        self.gui.set_walk_message(f"<small>Planned in {w.elapsed_s * 1e3:.0f} ms.</small>")
        self.gui.show_walk(w)
        dt = float(w.t[1] - w.t[0]) if len(w.t) > 1 else 0.01
        self.gui.walk_playback.set_range(w.t_end, dt)
        self._load("walk")
        self.reset_camera()

    def _load(self, kind: str) -> None:
        """Make the playback play the run or the gait (paused at its start)."""
        result = self.run_result if kind == "run" else self.walk_result
        if result is None:
            return
        self.loaded = kind
        self.scene.clear_path()
        if kind == "run":
            self.scene.set_walk_visible(False)
            self.scene.show_run_path(result.x, result.y)
            self.scene.set_path_visible(self.gui.show_path.value)
            traj = Trajectory(
                t=result.t, x=result.x, y=result.y, z=0 * result.t, beta=result.heading
            )
            controls = self.gui.run_playback
        else:
            b = result.body
            traj = Trajectory(t=result.t, x=b[:, 0], y=b[:, 1], z=b[:, 2], beta=0 * result.t)
            controls = self.gui.walk_playback
        self.playback.set_speed(controls.speed_factor)
        self.playback.set_loop(controls.loop.value)
        self.playback.load(traj)

    def _leave_results(self) -> None:
        """A design change: the results belong to the old design."""
        self.playback.pause()
        self.playback.load(None)
        self.loaded = None
        g = self.gui
        had = self.run_result is not None or self.walk_result is not None
        self.run_result = self.walk_result = None
        g.run_playback.folder.visible = False
        g.walk_playback.folder.visible = False
        if had:
            g.set_run_message("The design changed: run again to see it move.")
            g.set_walk_message("The design changed: walk again.")
            g.run_results.visible = False
            g.walk_results.visible = False
        if self.scene is not None:
            self.scene.clear_path()
            self.scene.set_walk_visible(False)
            self.scene.mode = "design"

    # -- playback --------------------------------------------------------------------------

    def _show_time(self, t: float) -> None:
        if self.scene is None:
            return
        if self.loaded == "run" and self.run_result is not None:
            self._show_run_frame(self.run_result, t)
            controls = self.gui.run_playback
        elif self.loaded == "walk" and self.walk_result is not None:
            self._show_walk_frame(self.walk_result, t)
            controls = self.gui.walk_playback
        else:
            return
        self._follow_camera()
        controls.show_time(t)

    @staticmethod
    def _bracket(ts: np.ndarray, t: float) -> tuple[int, int, float]:
        n = len(ts)
        if n == 1 or t <= ts[0]:
            return 0, 0, 0.0
        if t >= ts[-1]:
            return n - 1, n - 1, 0.0
        j = int(np.searchsorted(ts, t))
        i = j - 1
        s = float((t - ts[i]) / (ts[j] - ts[i])) if ts[j] > ts[i] else 0.0
        return i, j, s

    def _show_run_frame(self, r: rr.RunResult, t: float) -> None:
        i, j, s = self._bracket(r.t, t)

        def lerp(a: np.ndarray) -> np.ndarray:
            return (1 - s) * a[i] + s * a[j]

        self.scene.set_run_pose(
            float(lerp(r.x)),
            float(lerp(r.y)),
            _nlerp(r.shell_wxyz[i], r.shell_wxyz[j], s),
            None if r.legs_wxyz is None else _nlerp(r.legs_wxyz[i], r.legs_wxyz[j], s),
            lerp(r.com),
            None if r.arms is None else lerp(r.arms),
        )
        if self.gui.show_path.value:
            self.scene.set_trace(j)

    def _show_walk_frame(self, w: rr.WalkResult, t: float) -> None:
        i, j, s = self._bracket(w.t, t)

        def lerp(a: np.ndarray) -> np.ndarray:
            return (1 - s) * a[i] + s * a[j]

        k = i if s < 0.5 else j
        self.scene.set_walk_pose(
            lerp(w.body),
            lerp(w.hips),
            lerp(w.knees),
            lerp(w.feet),
            lerp(w.cm),
            w.polygons[k],
            w.open_angle,
        )
        self.scene.cm_label.text = f"CM (whole robot) · margin {w.margin[k] * 1e3:.1f} mm"
        self.gui.walk_margin_now.content = (
            f"At t = {t:.2f} s: margin **{w.margin[k] * 1e3:.1f} mm**, "
            f"{int(np.sum(w.stance[k]))} feet down."
        )

    # -- view ------------------------------------------------------------------------------

    def _on_show_path(self, event: Any) -> None:
        self.scene.set_path_visible(bool(event.target.value))

    def _frame_path(self, x: np.ndarray, y: np.ndarray) -> None:
        """Point the camera so that a run's whole path is in view."""
        lo = np.array([float(np.min(x)), float(np.min(y))])
        hi = np.array([float(np.max(x)), float(np.max(y))])
        centre = np.array([*(lo + hi) / 2, 0.0])
        extent = max(float(np.max(hi - lo)), 0.5)
        direction = CAMERA_OFFSET / np.linalg.norm(CAMERA_OFFSET)
        self.camera.place(self.scene.robot_position(), centre + direction * extent * 1.3, centre)

    # -- teardown --------------------------------------------------------------------------

    def _forget_results(self) -> None:
        self.run_result = None
        self.walk_result = None


__all__ = ["RUN_LABELS", "RollingStudio", "Timing"]
