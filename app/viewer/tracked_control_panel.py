"""The tracked studio's Control tab: the closed-loop controller of the design's run.

The widgets set the design's ``simulation.controller`` and ``simulation.disturbance`` (the
core's :class:`TrackedController` and :class:`TrackedDisturbance`: labels' hints, bounds and
defaults come from their fields); *Apply and run* validates, saves them in one revision and
runs the design (the Simulate tab's run). After a run the tab plots, per loop that is on,
the set-point against the measured value (the open loop beside it when compared) and the
torques the controller asked for against the motor limit, and says when and how long the
motors saturated. *Step response* runs one loop's set-point step through the core's
``tracked_step_response`` and shows its rise time, overshoot, settling time and
steady-state error. No physics here: the runs and the metrics are the core's.
"""

from __future__ import annotations

import typing
from typing import Any

import numpy as np
import viser
from pydantic import ValidationError

from app.core.config import run_limits
from app.core.control.tracked import TrackedController, TrackedDisturbance
from app.core.control.tracked_trace import ControlReport
from app.core.control.tuning import Loop, StepResponse, tracked_step_response
from app.core.errors import error_message
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.params import TrackedParams
from app.core.vocabulary import control_loops
from app.viewer.callbacks import named
from app.viewer.field_controls import Control, number_from_field
from app.viewer.markdown import md_escape, set_message
from app.viewer.plots import decimate, fill_plots
from app.viewer.range_notes import RangeNote, explain_range, keep_in_range, warned
from app.viewer.tracked_host import TrackedHost
from app.viewer.units import DEG

__all__ = ["ControlGui", "ControlPanel", "LOOPS"]

#: Step-response loop labels (the vocabulary's tracked loops) → the loop's word.
LOOP_LABELS = {w.label: w.name for w in control_loops() if w.family == "tracked"}
LOOPS: tuple[str, ...] = tuple(LOOP_LABELS.values())
"""The loops a step response can be run for (the core's words, through the vocabulary)."""

_NUMBERS = {  # controller field -> the viewer's words, shown unit, step
    "torque_limit": Control("Torque limit", step=0.01, precision=3),
    "max_heading": Control("Largest heading", shown="°", step=1.0, precision=1),
    "speed_bandwidth": Control("Speed loop pole", step=0.5, precision=2),
    "heading_bandwidth": Control("Heading loop pole", step=0.5, precision=2),
    "lateral_bandwidth": Control("Lateral loop pole", step=0.5, precision=2),
    "period": Control("Sample period", step=1e-4, precision=4),
}
_DISTURBANCE = {
    "s1": Control("Slip s1 of the plant", step=0.001, precision=4),
    "s2": Control("Slip s2 of the plant", step=0.001, precision=4),
    "pull_step": Control("Pull-force step ΔP_u", step=1.0, precision=2),
    "pull_step_time": Control("at time", step=0.5, precision=2),
}
_FLAGS = {  # controller field -> checkbox label
    "heading_hold": "Heading hold",
    "lateral_hold": "Steer back to the axis",
    "speed_control": "Speed control",
    "compare_open_loop": "Compare with the open loop",
}
_COLOURS = ("#1f77b4", "#d62728", "#7f7f7f")


def _hint(model, name: str) -> str | None:
    return model.model_fields[name].description


def _set_point(text: str) -> float | str:
    """A set-point as typed: a number, else a motion function of ``time``."""
    try:
        return float(text)
    except ValueError:
        return text.strip()


class ControlGui:
    """The widgets of the Control tab."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.gui = gui
        self.flags: dict[str, viser.GuiCheckboxHandle] = {}
        self.numbers: dict[str, viser.GuiNumberHandle] = {}
        self.disturb: dict[str, viser.GuiNumberHandle] = {}
        self.plots: dict[str, viser.GuiUplotHandle] = {}
        self.step_plots: dict[str, viser.GuiUplotHandle] = {}

    def build(self) -> None:
        gui = self.gui
        gui.add_markdown(
            "Closed loop: speed control by the common sprocket torque, heading hold along the "
            "pipe axis by the differential torque. Gains left to the studio come from the "
            "design's plant (pole placement)."
        )
        for name, label in _FLAGS.items():
            self.flags[name] = gui.add_checkbox(
                label,
                TrackedController.model_fields[name].default,
                hint=_hint(TrackedController, name),
            )
        self.speed = gui.add_text(
            "Speed set-point [m/s]", "0.1", hint=_hint(TrackedController, "speed")
        )
        for name, control in _NUMBERS.items():
            self.numbers[name] = number_from_field(gui, TrackedController, name, control)
        with gui.add_folder("Disturbance", expand_by_default=False):
            self.disturbed = gui.add_checkbox(
                "Disturb the plant", False, hint="The run meets these; the gains stay the design's."
            )
            for name, control in _DISTURBANCE.items():
                start = TrackedParams.model_fields[name].default if name in ("s1", "s2") else None
                self.disturb[name] = number_from_field(
                    gui, TrackedDisturbance, name, control, start=start
                )
        self.apply = gui.add_button("Apply and run", icon=viser.Icon.PLAYER_PLAY)
        self.message = gui.add_markdown("")
        self.message.visible = False
        self.results = gui.add_folder("Set-point vs measured")
        with self.results:
            self.summary = gui.add_markdown("Run the design to see the loops.")
        with gui.add_folder("Step response", expand_by_default=False):
            labels = tuple(LOOP_LABELS)
            self.step_loop = gui.add_dropdown("Loop", labels, initial_value=labels[1])
            self.step_size = gui.add_number(
                "Step (SI: m/s, rad or m)", 0.05, step=0.01, hint="Size of the set-point step."
            )
            self.step_run = gui.add_button("Step response")
            self.step_folder = gui.add_folder("Response")
            with self.step_folder:
                self.metrics = gui.add_markdown("")

    # -- values ---------------------------------------------------------------------------

    def set_controller(
        self, ctl: TrackedController | None, dist: TrackedDisturbance | None, slips
    ) -> None:
        ctl = ctl or TrackedController()
        for name, handle in self.flags.items():
            handle.value = bool(getattr(ctl, name))
        self.speed.value = f"{ctl.speed:g}" if not isinstance(ctl.speed, str) else ctl.speed
        for name, handle in self.numbers.items():
            handle.value = self._shown(TrackedController, name, getattr(ctl, name))
        self.disturbed.value = dist is not None
        dist = dist or TrackedDisturbance()
        values = {
            "s1": dist.s1 if dist.s1 is not None else slips[0],
            "s2": dist.s2 if dist.s2 is not None else slips[1],
            "pull_step": dist.pull_step,
            "pull_step_time": dist.pull_step_time,
        }
        for name, handle in self.disturb.items():
            handle.value = self._shown(TrackedDisturbance, name, values[name])

    @staticmethod
    def _shown(model, name: str, value: float) -> float:
        control = (_NUMBERS if model is TrackedController else _DISTURBANCE)[name]
        return value * DEG if control.shown == "°" else value

    @staticmethod
    def _stored(model, name: str, value: float) -> float:
        control = (_NUMBERS if model is TrackedController else _DISTURBANCE)[name]
        return value / DEG if control.shown == "°" else float(value)

    def controller_fields(self) -> dict[str, Any]:
        out: dict[str, Any] = {name: h.value for name, h in self.flags.items()}
        out["speed"] = _set_point(self.speed.value)
        for name, handle in self.numbers.items():
            out[name] = self._stored(TrackedController, name, handle.value)
        return out

    def disturbance_fields(self) -> dict[str, Any] | None:
        if not self.disturbed.value:
            return None
        return {
            name: self._stored(TrackedDisturbance, name, h.value)
            for name, h in self.disturb.items()
        }

    def set_message(self, text: str) -> None:
        set_message(self.message, text)

    def range_notes(self) -> list[tuple[viser.GuiNumberHandle, RangeNote]]:
        """Each number box's note for a number typed beyond its range (the box keeps the
        bound; ``range_notes``), shown in the tab's message line."""
        show = warned(self.set_message)
        return [
            (handle, explain_range(handle, model, name, controls[name], show))
            for model, controls, handles in (
                (TrackedController, _NUMBERS, self.numbers),
                (TrackedDisturbance, _DISTURBANCE, self.disturb),
            )
            for name, handle in handles.items()
        ]


def _plot_series(t: np.ndarray, report: ControlReport) -> dict[str, tuple]:
    keep = decimate(t.size)
    tt = t[keep]

    def pick(values, scale: float = 1.0) -> np.ndarray:
        return np.asarray(values, dtype=float)[keep] * scale

    opened = report.open_loop
    series: dict[str, tuple] = {}
    if report.speed is not None:
        series["speed"] = (
            "Speed [m/s]: set-point vs measured",
            (tt, pick(report.speed_ref), pick(report.speed)),
            ("set-point", "measured"),
            _COLOURS[:2],
        )
    for key, ref, meas, title, scale, other in (
        ("beta", report.beta_ref, report.beta, "Heading β [°]", DEG, "beta"),
        ("lateral", report.lateral_ref, report.lateral, "Lateral offset x_C [mm]", 1e3, "x_C"),
    ):
        if meas is None:
            continue
        data = [tt, pick(ref, scale), pick(meas, scale)]
        labels = ["set-point", "measured"]
        if opened is not None:
            data.append(pick(getattr(opened, other), scale))
            labels.append("open loop")
        series[key] = (f"{title}: set-point vs measured", tuple(data), labels, _COLOURS)
    lim = np.full(tt.size, report.torque_limit)
    series["torque"] = (
        "Torque asked vs motor limit [N·m]",
        (tt, pick(report.M_n1_asked), pick(report.M_n2_asked), lim, -lim),
        ("M_n1 asked", "M_n2 asked", "+limit", "−limit"),
        ("#ff7f0e", "#17becf", "#d62728", "#d62728"),
    )
    return series


def _summary(report: ControlReport) -> str:
    lines = [f"**{md_escape(report.summary)}**"]
    for e in report.saturation[:5]:
        lines.append(f"- {md_escape(e.text)}")
    if len(report.saturation) > 5:
        lines.append(f"- … {len(report.saturation) - 5} more")
    if report.lateral is not None:
        worst = max(abs(x) for x in report.lateral) * 1e3
        lines.append(f"Largest lateral offset closed loop: {worst:.3g} mm.")
    opened = report.open_loop
    if opened is not None:
        hit = (
            "no wall contact"
            if opened.first_contact is None
            else (f"wall contact at t = {opened.first_contact:.3g} s")
        )
        lines.append(
            f"Open loop on the same plant: largest lateral offset "
            f"{opened.max_lateral * 1e3:.3g} mm, {hit}."
        )
    lines.append(f"Peak torque {report.peak_torque:.3g} N·m of ±{report.torque_limit:.3g} N·m.")
    return "\n\n".join(lines)


def _metrics_text(r: StepResponse) -> str:
    m = r.metrics

    def s(x: float | None) -> str:
        return "not reached" if x is None else f"{x:.3g} s"

    return (
        f"Rise time (10→90 %) {s(m.rise_time)}, overshoot {m.overshoot:.3g} %, settling "
        f"({m.band:.0%}) {s(m.settling_time)}, steady-state error {m.steady_state_error:.3g}."
    )


class ControlPanel:
    """The Control tab of one session: edit and save the controller, show its loops."""

    def __init__(self, studio: TrackedHost) -> None:
        self.studio = studio
        self.session = studio.session
        self.shown = 0  # reports shown (tests wait on it)
        self.steps = 0  # step responses shown

    @property
    def gui(self) -> ControlGui:
        return self.studio.gui.control

    def wire(self) -> None:
        guard = self.session.guard
        for handle, note in self.gui.range_notes():  # read on "Apply": nothing else to do
            handle.on_update(guard(keep_in_range(None, note)))
        self.gui.apply.on_click(guard(named("applying the controller", lambda _e: self.apply())))
        self.gui.step_run.on_click(guard(named("running a step response", lambda _e: self.step())))

    def reload(self) -> None:
        d = self.studio.tracked
        self.gui.set_controller(
            d.simulation.controller, d.simulation.disturbance, (d.params.s1, d.params.s2)
        )
        self.gui.set_message("")

    def apply(self) -> None:
        g = self.gui
        try:
            ctl = TrackedController.model_validate(g.controller_fields())
            dist_fields = g.disturbance_fields()
            dist = None if dist_fields is None else TrackedDisturbance.model_validate(dist_fields)
        except ValidationError as exc:
            g.set_message(f"⚠ {md_escape(error_message(exc))} - nothing saved.")
            return
        setup = self.studio.tracked.simulation.model_dump()
        setup.update(
            controller=ctl.model_dump(), disturbance=None if dist is None else dist.model_dump()
        )
        if not self.studio.save_tracked(simulation=setup):
            return
        g.set_message("")
        self.studio.request_run()

    def show(self, t, report: ControlReport | None) -> None:
        """After a run: the loops' plots and the saturation words (none: open loop)."""
        g = self.gui
        if report is None:
            g.summary.content = "Open loop: no controller in the set-up."
            self.shown += 1
            return
        fill_plots(
            g.gui,
            g.plots,
            g.results,
            _plot_series(np.asarray(t, float), report),
            sync="tracked-loops",
        )
        g.summary.content = _summary(report)
        self.shown += 1

    def step(self) -> None:
        g, d = self.gui, self.studio.tracked
        try:
            ctl = TrackedController.model_validate(g.controller_fields())
        except ValidationError as exc:
            g.set_message(f"⚠ {md_escape(error_message(exc))}")
            return
        model = TrackedModel(d.params, variant=d.variant, slope_form=d.slope_form)
        loop = typing.cast(Loop, LOOP_LABELS[g.step_loop.value])
        try:
            _, budget = run_limits(None, None)  # the settings' run budget, as for a run
            r = tracked_step_response(model, ctl, loop, float(g.step_size.value), timeout_s=budget)
        except ValueError as exc:
            g.set_message(f"⚠ {md_escape(error_message(exc))}")
            return
        keep = decimate(r.t.size)
        scale = {"heading": DEG, "lateral": 1e3}.get(loop, 1.0)
        unit = {"heading": "°", "lateral": "mm"}.get(loop, "m/s")
        series = {
            "step": (
                f"Step response of the {loop} loop [{unit}]",
                (r.t[keep], r.setpoint[keep] * scale, r.measured[keep] * scale),
                ("set-point", "measured"),
                _COLOURS[:2],
            )
        }
        fill_plots(g.gui, g.step_plots, g.step_folder, series)
        g.metrics.content = _metrics_text(r)
        self.steps += 1
