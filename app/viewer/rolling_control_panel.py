"""The rolling studio's *Control* tab: the SQR's closed-loop path follower and its plots.

The tab edits the run set-up's controller (``RunSetup.controller``, stored with the design:
on/off, path, radius, rate, sample period, motor limit), runs the closed loop and its
open-loop comparison on its own worker thread (:func:`app.core.control.sqr.run_controlled`,
outside the session lock) and shows set-point against measured — the encoders' estimate —
for x, y, heading and speed, the path error of both loops, the motor commands against the
motors' limits, and the measures (path error, corner overshoot, time to complete). Its
*Step response* folder steps one loop of the controller (the loops are the vocabulary's:
:func:`app.core.vocabulary.control_loops`) through the core's
:func:`~app.core.control.sqr_tuning.sqr_step_response` on the same worker and shows the
response against its set-point with the rise time, overshoot, settling time and
steady-state error.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

from app.core.control.sqr import ControlledRun, run_controlled
from app.core.control.sqr_setup import SqrController
from app.core.control.sqr_tuning import SqrStepResponse, sqr_step_response
from app.core.errors import FieldError
from app.core.rolling.design import RUN_DEFAULTS, RollingDesign
from app.core.rolling.spatial import SimulationFailed, SimulationTimeout
from app.core.vocabulary import control_loops, control_paths
from app.viewer import rolling_run as rr
from app.viewer.callbacks import named
from app.viewer.field_controls import Control, number_from_field
from app.viewer.markdown import md_escape
from app.viewer.plots import PlotSeries, decimate, fill_plots
from app.viewer.rolling_host import RollingHost
from app.viewer.run_worker import RunWorker
from app.viewer.units import FACTORS

#: Path dropdown labels (the vocabulary's) → the set-up's ``path``.
PATH_LABELS = {w.label: w.name for w in control_paths()}
#: Step-response loop labels (the vocabulary's, the SQR's loops) → the loop's word.
LOOP_LABELS = {w.label: w.name for w in control_loops() if w.family == "sqr"}
#: How the tab shows a loop's unit (the core's is SI): m → mm, m/s → mm/s.
SHOWN_UNITS = {"m": ("mm", 1e3), "m/s": ("mm/s", 1e3)}
LOOP_UNITS = {w.name: w.unit for w in control_loops() if w.family == "sqr"}
_FIELDS = SqrController.model_fields
#: The controller's fields the tab edits (the gains and the encoder stay as stored).
TAB_FIELDS = (
    "path",
    "heading",
    "rate",
    "radius",
    "circle_rate",
    "period",
    "motor_limit",
    "preview",
)
#: Extra time after a schedule's end, and one lap plus this fraction for a circle.
SETTLE_S = 4.0
CIRCLE_MARGIN = 0.1
MS = FACTORS["s", "ms"]
SQUARE_DURATION = RUN_DEFAULTS["square"].t_end  # the paper's square
MAX_DURATION = 600.0  # s: the tab's longest run (not stored; the comparison runs it twice)


def default_duration(ctrl: SqrController, R1: float) -> float:
    """Run long enough to finish the path: the paper's square 80 s, a circle one lap + 10 %."""
    if ctrl.path == "circle":
        lap = 2 * math.pi * ctrl.radius / (R1 * ctrl.circle_rate)
        return min(round(lap * (1 + CIRCLE_MARGIN), 1), MAX_DURATION)
    return SQUARE_DURATION


class ControlPanel:
    """The *Control* tab of one session."""

    def __init__(self, host: RollingHost, play: Callable[[Any, RollingDesign], None]) -> None:
        self.host = host
        self._play = play  # loads a run result into the studio's playback (the Runs tab's)
        self.result: ControlledRun | None = None
        self.step_result: SqrStepResponse | None = None
        self.plots: dict[str, viser.GuiUplotHandle] = {}
        self.step_plots: dict[str, viser.GuiUplotHandle] = {}
        session = host.session
        self.worker = RunWorker(
            session,
            name=f"studio-control-{session.client_id}",
            kinds=("control", "step"),
            read=lambda _kind, request: (request, host.rolling.model_copy(deep=True)),
            work=self._do_job,
            on_busy=self._set_busy,
        )

    # -- construction ----------------------------------------------------------------------

    def build(self, tabs: Any) -> None:
        gui = self.host.gui.gui
        self.tab = tabs.add_tab("Control")
        with self.tab:
            gui.add_markdown(
                "Closed-loop path following on the four motor encoders (SQR). The run sets "
                "the motor speeds every sample period from the estimated position; the "
                "comparison runs the same path open loop (the paper's motor functions)."
            )
            self.enabled = gui.add_checkbox(
                "Closed loop",
                False,
                hint="Store a controller with the design's run set-up (off: open loop).",
            )
            self.path = gui.add_dropdown(
                "Path", tuple(PATH_LABELS), hint=_FIELDS["path"].description
            )
            d = SqrController()
            self.heading = gui.add_text(
                "Heading h(t) [rad]", d.heading, hint=_FIELDS["heading"].description
            )
            self.rate = gui.add_text(
                "Rolling rate (t) [rad/s]", d.rate, hint=_FIELDS["rate"].description
            )
            number = functools.partial(number_from_field, gui, SqrController)
            self.radius = number("radius", Control("Radius", step=0.05))
            self.circle_rate = number("circle_rate", Control("Rolling rate", step=0.1))
            self.period = number("period", Control("Sample period", "ms", step=1.0))
            self.motor_limit = number("motor_limit", Control("Motor limit", step=0.5))
            self.preview = number("preview", Control("Preview", step=0.1))
            self.duration = gui.add_number(
                "Duration [s]",
                SQUARE_DURATION,
                step=1.0,
                min=1.0,
                max=MAX_DURATION,
                hint="How long the closed and open loops run (not stored): the square "
                "takes 80 s, a circle one lap and a tenth.",
            )
            self.run = gui.add_button("Run closed loop", icon=viser.Icon.PLAYER_PLAY)
            self.message = gui.add_markdown("")
            self.measures = gui.add_markdown("")
            self.results = gui.add_folder("Set-point vs measured")
            self.results.visible = False
            with gui.add_folder("Step response", expand_by_default=False):
                self.step_loop = gui.add_dropdown(
                    "Loop",
                    tuple(LOOP_LABELS),
                    hint="The controller's loop that gets a set-point step (from rest).",
                )
                self.step_size = gui.add_number(
                    "Step [mm or mm/s]",
                    5.0,
                    step=1.0,
                    min=-1e4,
                    max=1e4,
                    hint="Size of the set-point step: a position (mm) or a speed (mm/s).",
                )
                self.step_duration = gui.add_number(
                    "Watched for [s]", 5.0, step=0.5, min=0.1, max=60.0
                )
                self.step_run = gui.add_button("Step response")
                self.step_folder = gui.add_folder("Response")
                with self.step_folder:
                    self.step_metrics = gui.add_markdown("")

    def wire(self, guard: Callable[[Any], Any]) -> None:
        for widget in (
            self.enabled,
            self.path,
            self.heading,
            self.rate,
            self.radius,
            self.circle_rate,
            self.period,
            self.motor_limit,
            self.preview,
        ):
            widget.on_update(guard(named("editing the controller", self._on_edit)))
        self.run.on_click(guard(named("running the closed loop", lambda _e: self.request())))
        self.step_run.on_click(
            guard(named("running a step response", lambda _e: self.request_step()))
        )

    # -- the set-up ------------------------------------------------------------------------

    def _controller(self) -> SqrController:
        return SqrController(
            path=PATH_LABELS[self.path.value],
            heading=self.heading.value,
            rate=self.rate.value,
            radius=float(self.radius.value),
            circle_rate=float(self.circle_rate.value),
            period=float(self.period.value) / MS,
            motor_limit=float(self.motor_limit.value),
            preview=float(self.preview.value),
        )

    def show(self) -> None:
        """Show the stored controller (connect, reload)."""
        rolling = self.host.rolling
        ctrl = rolling.setup.run.controller
        self.enabled.value = ctrl is not None
        c = ctrl or SqrController()
        self.path.value = next(k for k, v in PATH_LABELS.items() if v == c.path)
        self.heading.value = c.heading
        self.rate.value = c.rate
        self._show_path_inputs(c.path)
        self.radius.value = c.radius
        self.circle_rate.value = c.circle_rate
        self.period.value = c.period * MS
        self.motor_limit.value = c.motor_limit
        self.preview.value = c.preview
        self.duration.value = default_duration(c, rolling.shell.R1)
        sqr = rolling.family == "sqr"
        self.run.disabled = self.step_run.disabled = not sqr
        if not sqr:
            self.message.content = "Path following is for the spherical robot (SQR)."

    def _show_path_inputs(self, path: str) -> None:
        schedule = path == "schedule"
        self.heading.visible = self.rate.visible = schedule
        self.radius.visible = self.circle_rate.visible = not schedule

    def _on_edit(self, _event: Any) -> None:
        stored = self.host.rolling.setup.run.controller
        try:
            ctrl = self._controller()
        except ValueError as exc:
            self.message.content = "⚠ " + md_escape(str(exc))
            self.show()
            return
        base = stored.model_dump() if stored is not None else {}
        base.update(ctrl.model_dump(include=set(TAB_FIELDS)))
        value = base if self.enabled.value else None
        self._show_path_inputs(ctrl.path)
        if self.host.edit_setup("run", "controller", {"controller": value}, self.show):
            self.message.content = ""
            self.duration.value = default_duration(ctrl, self.host.rolling.shell.R1)

    # -- runs ------------------------------------------------------------------------------

    def request(self) -> None:
        ctrl = self.host.rolling.setup.run.controller or self._controller()
        self.worker.submit("control", (ctrl, float(self.duration.value)))
        self.message.content = "Running the closed and the open loop…"

    def request_step(self) -> None:
        ctrl = self.host.rolling.setup.run.controller or self._controller()
        loop = LOOP_LABELS[self.step_loop.value]
        size = float(self.step_size.value) / SHOWN_UNITS[LOOP_UNITS[loop]][1]
        if size == 0:
            self.message.content = "⚠ A step needs a size other than 0."
            return
        self.worker.submit("step", (ctrl, loop, size, float(self.step_duration.value)))
        self.message.content = "Running the step response…"

    def _do_job(self, kind: str, job: tuple[tuple, RollingDesign]) -> None:
        if kind == "step":
            self._do_step(job)
            return
        session = self.host.session
        (ctrl, t_end), design = job
        run = design.setup.run
        try:
            closed = design if design.state == "closed" else design.closed()
            out = run_controlled(
                closed,
                ctrl,
                t_end=t_end,
                dt=max(run.dt, 0.02),
                T_c=run.T_c,
                gamma_v=run.gamma_v,
                max_samples=session.settings.max_samples,
                timeout_s=session.settings.simulation_timeout_s,
            )
        except (FieldError, SimulationTimeout, SimulationFailed) as exc:
            session.call(self._show_error, str(exc))
            return
        except Exception as exc:
            session.report_error("the closed-loop run failed", exc)
            session.call(self._show_error, f"the closed-loop run failed: {exc}")
            return
        session.call(self._show, out, closed, design)

    def _do_step(self, job: tuple[tuple[SqrController, str, float, float], RollingDesign]):
        session = self.host.session
        (ctrl, loop, size, t_end), design = job
        run = design.setup.run
        try:
            closed = design if design.state == "closed" else design.closed()
            out = sqr_step_response(
                closed,
                ctrl,
                loop,  # type: ignore[arg-type]  # a word of LOOP_LABELS
                size,
                t_end=t_end,
                T_c=run.T_c,
                gamma_v=run.gamma_v,
                timeout_s=session.settings.simulation_timeout_s,
            )
        except (FieldError, SimulationTimeout, SimulationFailed, ValueError) as exc:
            session.call(self._show_error, str(exc))
            return
        except Exception as exc:
            session.report_error("the step response failed", exc)
            session.call(self._show_error, f"the step response failed: {exc}")
            return
        session.call(self._show_step, out)

    def _set_busy(self, busy: bool) -> None:
        self.run.disabled = busy or self.host.rolling.family != "sqr"
        self.step_run.disabled = self.run.disabled

    def _show_error(self, message: str) -> None:
        self.message.content = "⚠ " + md_escape(message)

    def _show(self, r: ControlledRun, closed: RollingDesign, design: RollingDesign) -> None:
        """The run's measures and plots; its trajectory (of the ``closed`` design) into the
        playback unless the robot changed since ``design`` was read."""
        sat = float(np.mean(r.series.saturated)) if r.series.saturated else 0.0
        self.message.content = (
            f"<small>{len(r.series.t)} controller samples in {r.compute_s:.1f} s; commands "
            f"at the motor limit in {sat:.1%} of them.</small>"
        )
        self.measures.content = measures_table(r)
        self.results.visible = True
        fill_plots(
            self.host.gui.gui, self.plots, self.results, plot_series(r), sync="rolling-loops"
        )
        # the closed loop's run in the scene: the Runs tab's playback plays it
        traj = dataclasses.replace(
            r.trajectory, summary={k: v for k, v in r.trajectory.summary.items() if k != "corners"}
        )
        self._play(rr.cross_result(closed, traj), design)
        self.message.content += " <small>Loaded into the Runs tab's playback.</small>"
        self.result = r  # last: tests wait on it

    def _show_step(self, r: SqrStepResponse) -> None:
        """The step response's plot (set-point, the plant, the encoders' estimate) and its
        metrics."""
        self.message.content = ""
        self.step_metrics.content = step_table(r)
        fill_plots(self.host.gui.gui, self.step_plots, self.step_folder, step_series(r))
        self.step_result = r  # last: tests wait on it


def step_series(r: SqrStepResponse) -> PlotSeries:
    """Set-point, the encoders' estimate and the plant's response (drawn last, on top), in
    the tab's units."""
    shown, scale = SHOWN_UNITS[LOOP_UNITS[r.loop]]
    idx = decimate(r.t.size)
    t = r.t[idx]
    estimate = np.interp(t, r.t_est, r.estimate)
    label = next(k for k, v in LOOP_LABELS.items() if v == r.loop)
    return {
        "step": (
            f"Step response: {label} [{shown}]",
            (t, r.setpoint[idx] * scale, estimate * scale, r.measured[idx] * scale),
            ("set-point", "encoders' estimate", "plant"),
            ("#888", "#1f77b4", "#2ca02c"),
        )
    }


def step_table(r: SqrStepResponse) -> str:
    """The step response's metrics as a markdown table (s, %, the tab's unit)."""
    m = r.metrics
    shown, scale = SHOWN_UNITS[LOOP_UNITS[r.loop]]

    def s(v: float | None) -> str:
        return "not reached" if v is None else f"{v:.3g} s"

    return (
        "| Rise time (10→90 %) | Overshoot | Settling time "
        f"({m.band:.0%}) | Steady-state error |\n|---|---|---|---|\n"
        f"| {s(m.rise_time)} | {m.overshoot:.3g} % | {s(m.settling_time)} | "
        f"{m.steady_state_error * scale:.3g} {shown} |\n"
    )


def _fmt(v: float | None, scale: float = 1.0, unit: str = "") -> str:
    return "—" if v is None else f"{v * scale:.1f}{unit}"


def measures_table(r: ControlledRun) -> str:
    """The closed and open loops' measures as a markdown table (mm and s)."""
    cols = [("closed loop", r.metrics), ("open loop", r.open_loop)]
    if r.open_loop_lambda is not None:
        cols.append(("open loop, λ = atan(R1/R)", r.open_loop_lambda))
    cols = [(n, m) for n, m in cols if m is not None]
    head = "| | " + " | ".join(n for n, _ in cols) + " |\n|---|" + "---|" * len(cols) + "\n"
    rows = [
        ("Path error, max [mm]", lambda m: _fmt(m.path_error_max, 1e3)),
        ("Path error, RMS [mm]", lambda m: _fmt(m.path_error_rms, 1e3)),
        ("Corner overshoot [mm]", lambda m: _fmt(m.corner_overshoot, 1e3)),
        ("Time to complete [s]", lambda m: _fmt(m.time_to_complete)),
        ("End error [mm]", lambda m: _fmt(m.end_error, 1e3)),
        ("Peak motor torque [mN·m]", lambda m: _fmt(m.peak_torque, 1e3)),
    ]
    body = "".join(f"| {name} | " + " | ".join(f(m) for _, m in cols) + " |\n" for name, f in rows)
    g = r.gains
    gains = (
        f"<small>Gains{' (derived from the design)' if g.derived else ''}: "
        f"kp = {g.position.kp:.4g} (rad/s)/m, ki = {g.position.ki:.4g} (rad/s)/(m·s), "
        f"swing {g.swing:.4g} rad/s/rad, rate {g.rate:.4g}; period "
        f"{g.position.period * 1e3:g} ms, limit ±{g.position.u_max:g} rad/s.</small>"
    )
    return head + body + "\n" + gains


def plot_series(r: ControlledRun) -> PlotSeries:
    """Set-point vs measured (the encoders' estimate) and the plant's true value."""
    s = r.series.as_dict()
    t = np.asarray(s["t"])
    idx = decimate(t.size)
    tr = r.trajectory
    t_s = t[idx]

    def true(a: np.ndarray) -> np.ndarray:
        return np.interp(t_s, tr.t, a)

    def a(name: str, scale: float = 1.0) -> np.ndarray:
        return np.asarray(s[name], dtype=float)[idx] * scale

    cmd = np.asarray(s["commands"], dtype=float)[:, idx]
    lim = r.gains.position.u_max
    err = r.reference.distance(tr.x, tr.y)
    series: PlotSeries = {
        "x": (
            "x [m]",
            (t_s, a("x_set"), a("x"), true(tr.x)),
            ("set-point", "measured", "true"),
            ("#888", "#1f77b4", "#2ca02c"),
        ),
        "y": (
            "y [m]",
            (t_s, a("y_set"), a("y"), true(tr.y)),
            ("set-point", "measured", "true"),
            ("#888", "#1f77b4", "#2ca02c"),
        ),
        "heading": (
            "Heading [°]",
            (t_s, a("heading_set", 180 / math.pi), a("heading", 180 / math.pi)),
            ("set-point", "measured"),
            ("#888", "#1f77b4"),
        ),
        "speed": (
            "Speed [mm/s]",
            (t_s, a("speed_set", 1e3), a("speed", 1e3)),
            ("set-point", "measured"),
            ("#888", "#1f77b4"),
        ),
        "commands": (
            "Motor commands [rad/s]",
            (t_s, cmd[0], cmd[1], np.full(t_s.size, lim), np.full(t_s.size, -lim)),
            ("motors 1/3", "motors 2/4", "+limit", "−limit"),
            ("#1f77b4", "#ff7f0e", "#d62728", "#d62728"),
        ),
    }
    if r.open_trajectory is not None:
        ol = r.open_trajectory
        ti = decimate(tr.t.size)
        series["error"] = (
            "Distance from the path [mm]",
            (tr.t[ti], err[ti] * 1e3, r.reference.distance(ol.x, ol.y)[ti] * 1e3),
            ("closed loop", "open loop"),
            ("#1f77b4", "#d62728"),
        )
    return series
