"""The rolling quadrupeds' studio for one session: wires GUI, scene, analysis, runs, gait.

Flow of an edit (a slider, a dropdown, a number; guarded by the session): the new design
is validated by the core (``RollingDesign``), the core's geometry and ``analyze`` (both
models) are shown (the legs, the CM marker, the readout and the table) at once, then its
save is scheduled: a :class:`~app.viewer.save_throttle.SaveThrottle` stores the design
shown (``designs.update(..., base_revision=...)``; a conflict reloads the stored design)
at most once per ``SAVE_DELAY_S`` while a slider is dragged, and the last value is always
saved — when the timer fires, or when the tab closes. So a drag makes a few revisions, not
one per slider event, and the disk never delays what the user sees (the timings are shown
in the *Rolling* tab and kept in :attr:`RollingStudio.last_timing`).

The *Rolling*, *Runs* and *Walk* tabs' inputs are the design's ``setup``
(:class:`~app.core.rolling.design.RollingSetup`): an edit is validated by the core the
same way (a refused value shows a message naming the field and the widget shows the
stored value again) and saved through the same throttle; a reload shows them as stored.
A set-up edit leaves the results alone (they belong to the robot, not to its set-up).

Runs and gaits happen on the session's own worker thread
(:class:`~app.viewer.run_worker.RunWorker`), outside the session lock, so editing and
scrubbing stay responsive; requests that arrive during a job are coalesced into one more
job with the latest inputs. One :class:`~app.viewer.playback.Playback`
plays whichever result was loaded last (a run or a gait). A design edit leaves the result
(it belongs to the old design): playback stops and the scene shows the new design.
"""

from __future__ import annotations

import dataclasses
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
from app.viewer.callbacks import named, same_value
from app.viewer.expressions import check_feedback
from app.viewer.markdown import md_escape
from app.viewer.playback import Trajectory
from app.viewer.rolling_gui import (
    CUSTOM,
    DEG,
    LINK_FIELDS,
    RUN_KINDS,
    RUN_LABELS,
    SETUP_FIELDS,
    SHELL_FIELDS,
    RollingGui,
    tilt_degrees,
)
from app.viewer.rolling_scene import RollingScene
from app.viewer.run_worker import RunWorker
from app.viewer.save_throttle import SaveThrottle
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
        self.gui.build(self.design.name, d.family, self._presets, leg_names)
        if s.closed.is_set():
            return
        self.geometry = rr.geometry(d)
        self.scene = RollingScene(self.client.scene, self.geometry)
        self.show_save_state("saved")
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
        for (part, name), handle in g.setup_inputs.items():
            handle.on_update(guard(self._setup_callback(part, name)))
        g.run_kind.on_update(guard(self._on_run_kind))
        g.speed_choice.on_update(guard(self._on_speed_choice))
        g.tilt.on_update(guard(named("changing the tilt", self._on_tilt)))
        g.walk_state.on_update(guard(named("changing the gait state", self._on_walk_state)))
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
        """Show the stored design in every widget and in the scene (connect, conflict): an
        edit whose save was pending is dropped (the conflict notice says so)."""
        self.saver.drop()
        self.current = self.stored
        self._show_preset()
        self.gui.set_design_message("")
        self._show_setup()
        self._leave_results()
        self._show_design(self.rolling)
        self._show_timing(Timing(0.0, 0.0, self.analysis.elapsed_s, self._redraw_s), None)

    def _show_setup(self) -> None:
        setup = self.rolling.setup
        self.gui.set_setup(setup)
        self._texts = list(setup.run.functions)  # stored ones parse: no error to show
        for i in range(len(self._texts)):
            self.gui.set_function_message(i, "")

    # -- design edits ----------------------------------------------------------------------

    def _edit(self, what: str, change: Any, revert: Any) -> bool:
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
        self._leave_results()
        self._show_design(new)
        self.current = new
        self.saver.schedule()
        self._show_preset_label()
        self._show_timing(
            Timing(validated - started, 0.0, self.analysis.elapsed_s, self._redraw_s), None
        )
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

    def _edit_setup(self, part: str, what: str, updates: dict[str, Any], revert: Any) -> bool:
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
        # a preset replaces the robot, not the set-up of the Rolling, Runs and Walk tabs
        self._edit(
            f"preset {name}",
            lambda d: rr.preset(name).model_dump() | {"setup": d["setup"]},
            lambda: None,
        )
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

    # -- set-up ----------------------------------------------------------------------------

    def _setup_callback(self, part: str, name: str):
        label, display = SETUP_FIELDS[(part, name)]

        def on_setup(event: Any) -> None:
            shown = event.target.value
            value = display.store(shown)
            stored = getattr(getattr(self.rolling.setup, part), name)
            if same_value(value, stored):
                return

            def revert() -> None:
                event.target.value = self.gui.setup_shown(part, name, stored)

            unit = f" {display.unit}" if display.unit else ""
            if not self._edit_setup(part, f"{label} = {shown:g}{unit}", {name: value}, revert):
                return
            if part == "analysis":
                self.refresh()
            elif (part, name) == ("run", "omega"):
                self.gui.show_speed_choice(value)

        on_setup.__name__ = f"updating setup.{part}.{name}"
        return on_setup

    def _on_run_kind(self, event: Any) -> None:
        stored = self.rolling.setup.run.kind
        kind = RUN_KINDS.get(event.target.value)
        if kind is None or kind == stored:
            return
        t_end, dt = RUN_DEFAULTS[kind]

        def revert() -> None:
            event.target.value = RUN_LABELS[stored]

        if not self._edit_setup(
            "run", f"run {kind}", {"kind": kind, "t_end": t_end, "dt": dt}, revert
        ):
            return
        self.gui.show_run_kind(kind)
        self.gui.t_end.value = t_end
        self.gui.dt.value = dt

    def _on_speed_choice(self, event: Any) -> None:
        choice = event.target.value
        if choice not in rr.CONSTANT_SPEEDS:  # "custom": type the speed below
            return
        value = rr.CONSTANT_SPEEDS[choice]
        stored = self.rolling.setup.run.omega

        def revert() -> None:
            self.gui.show_speed_choice(stored)

        if self._edit_setup("run", f"speed {choice}", {"omega": value}, revert):
            self.gui.motor_speed.value = value

    def _on_tilt(self, event: Any) -> None:
        stored = self.rolling.setup.run.lam
        try:
            lam = math.radians(tilt_degrees(event.target.value))
        except ValueError:
            lam = math.nan  # refused by the core below
        if same_value(lam, stored):
            return

        def revert() -> None:
            event.target.value = self.gui._tilt_option(stored)

        self._edit_setup("run", f"tilt λ = {event.target.value}", {"lam": lam}, revert)

    def _on_walk_state(self, event: Any) -> None:
        stored = self.rolling.setup.gait.state
        state = event.target.value
        if state == stored:
            return

        def revert() -> None:
            event.target.value = stored

        self._edit_setup("gait", f"gait state {state}", {"state": state}, revert)

    def _save_functions(self) -> None:
        """Store the motor functions shown that parse (one that does not keeps its stored
        text; its message under the input says why)."""
        stored = self.rolling.setup.run.functions
        texts = tuple(
            text if rr.check_expression(text).ok else old
            for text, old in zip(self._texts, stored, strict=True)
        )
        if texts != stored:
            self._edit_setup("run", "motor functions", {"functions": texts}, lambda: None)

    # -- runs ------------------------------------------------------------------------------

    def _run_kind(self) -> str:
        return RUN_KINDS[self.gui.run_kind.value]

    def _function_callback(self, index: int):
        def on_text(event: Any) -> None:
            self._texts[index] = event.target.value
            if self._check_function(index):
                self._save_functions()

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
        self._save_functions()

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
        # the widgets (what the user sees; a refused value was put back to the stored one)
        return rr.RunRequest(
            kind=kind,
            t_end=float(g.t_end.value),
            dt=float(g.dt.value),
            omega=float(g.motor_speed.value),
            lam=math.radians(tilt_degrees(g.tilt.value)),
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
        """The robot changed since the job started (a set-up edit does not count)."""
        return not design.same_robot(self.rolling)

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

    def _close(self) -> None:
        """Save an edit still pending (a tab closed right after a drag), then stop."""
        self.saver.close()
        super()._close()

    def _forget_results(self) -> None:
        self.run_result = None
        self.walk_result = None


__all__ = ["RUN_LABELS", "RollingStudio", "Timing"]
