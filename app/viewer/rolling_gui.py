"""The rolling quadrupeds' GUI panels of one browser client (widgets and units only).

Shown in mm, degrees, kg; stored by the core in SI (m, rad, kg). What happens when a widget
changes is ``rolling_studio``'s business.

Above the tabs: the design's name, the save state and a live readout of the legs' mass
centre (r_mc, θ_mc) with the rolling acceleration and slope limit of both models. Tabs:
*Design* (preset, open/closed, lid, hip and knee sliders, shell and link values),
*Rolling* (incline and friction; paper vs rigorous side by side), *Runs* (constant speed,
the paper's square path, circular paths, motor-function editor; playback and plots),
*Walk* (crawl gait, its playback and stability margin), *View* (camera, path).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, get_args

import numpy as np
import viser

from app.core.designs import DESIGN_CLASSES, ROLLING_FAMILIES
from app.core.rolling.design import AnalysisSetup, GaitSetup, Leg, RunSetup, Shell, State
from app.core.vocabulary import run_kinds
from app.viewer.field_controls import Control, display_of, number_from_field, slider_from_field
from app.viewer.markdown import md_escape, set_message
from app.viewer.playback_panel import ResultPanel
from app.viewer.plots import NOW, NOW_COLOUR, decimate, fill_plots, marks
from app.viewer.range_notes import explain_range
from app.viewer.rolling_run import (
    CONSTANT_SPEEDS,
    KIND_CIRCLE,
    KIND_CONSTANT,
    KIND_FUNCTIONS,
    KIND_SQUARE,
    PAPER_SQUARE_MOTORS,
    PAPER_TILTS_DEG,
    Analysis,
    RunResult,
    WalkResult,
)
from app.viewer.run_text import analysis_without_noise
from app.viewer.studio_gui import StudioGui
from app.viewer.units import DEG

FAMILY_TITLES = {f: DESIGN_CLASSES[f].TITLE for f in ROLLING_FAMILIES}
RUN_LABELS = {w.name: w.label for w in run_kinds()}  # the vocabulary's
RUN_KINDS = {label: kind for kind, label in RUN_LABELS.items()}
SPEED_CUSTOM = "custom"
SPEED_CHOICES = (*CONSTANT_SPEEDS, SPEED_CUSTOM)
TILT_CHOICES = tuple(f"{v:g}°" for v in PAPER_TILTS_DEG)
STATES = get_args(State)
PLAY_SPEEDS = ("0.5×", "1×", "2×", "4×", "8×", "16×")
CUSTOM = "(modified)"
#: The joint sliders show one turn of the angles the core bounds at several (degrees).
TURN = (-180.0, 180.0)

# The controls of the core's fields: the words, the shown unit and the step are the
# viewer's; bounds, defaults, SI units and hints are the fields' (field_controls).
LID = Control("Lid opening", "°", 1.0)
HIP = Control("hip", "°", 1.0)
KNEE = Control("knee", "°", 1.0)
ALL_HIPS = Control("All hips q_h", "°", 1.0)
SHELL_CONTROLS = {
    "R1": Control("R1 outer radius", "mm", 1.0, 1),
    "R2": Control("R2 inner radius", "mm", 0.5, 1),
    "M_ball": Control("M_ball shell mass", None, 0.01, 4),
    "length": Control("L shell length", "mm", 5.0, 1),
}
LINK_CONTROLS = {
    "l1": Control("l1 link 1", "mm", 1.0, 1),
    "l2": Control("l2 link 2", "mm", 1.0, 1),
    "m1": Control("m1 link 1", None, 0.005, 4),
    "m2": Control("m2 link 2", None, 0.005, 4),
    "m_knee": Control("m_k knee motor", None, 0.005, 4),
    "m_end": Control("m_e end weight", None, 0.005, 4),
}
SETUP_MODELS = {"analysis": AnalysisSetup, "run": RunSetup, "gait": GaitSetup}
SETUP_CONTROLS = {  # (part of RollingSetup, field) → (label in messages, control)
    ("analysis", "gamma"): ("incline γ", Control("Incline γ", "°", 0.5)),
    ("analysis", "T_c"): ("T_c", Control("T_c Coulomb", None, 0.001, 4)),
    ("analysis", "gamma_v"): ("γ_v", Control("γ_v viscous", None, 0.0005, 4)),
    ("analysis", "omega"): ("ω", Control("ω shell speed", None, 0.1)),
    ("run", "omega"): ("motor speed", Control("Motor speed", None, 0.1)),
    ("run", "drive"): ("drive α̇", Control("Drive α̇", None, 0.1)),
    ("run", "t_end"): ("t_end", Control("t_end", None, 1.0)),
    ("run", "dt"): ("dt", Control("dt", None, 0.01, 3)),
    ("run", "T_c"): ("run T_c", Control("T_c", None, 0.001, 4)),
    ("run", "gamma_v"): ("run γ_v", Control("γ_v", None, 0.0005, 4)),
    ("gait", "stride"): ("stride", Control("Stride", "mm", 5.0, 1)),
    ("gait", "step_height"): ("step height", Control("Step height", "mm", 1.0, 1)),
    ("gait", "t_shift"): ("body shift phase", Control("Body shift phase", None, 0.1)),
    ("gait", "t_swing"): ("swing phase", Control("Swing phase", None, 0.1)),
    ("gait", "cycles"): ("cycles", Control("Cycles", None, 1)),
}
SHELL_FIELDS = {  # name → (label, display)
    name: (c.words, display_of(Shell, name, c)) for name, c in SHELL_CONTROLS.items()
}
LINK_FIELDS = {name: (c.words, display_of(Leg, name, c)) for name, c in LINK_CONTROLS.items()}
SETUP_FIELDS = {  # (part, field) → (label in messages, display)
    (part, name): (words, display_of(SETUP_MODELS[part], name, c))
    for (part, name), (words, c) in SETUP_CONTROLS.items()
}
ANALYSIS_ROWS = (  # key, label, factor, format
    ("I_ball", "I_ball [kg·m²]", 1.0, ".4e"),
    ("I_legs", "I_legs [kg·m²]", 1.0, ".4e"),
    ("I", "I [kg·m²]", 1.0, ".4e"),
    ("M_mc", "M_mc [kg]", 1.0, ".4g"),
    ("r_mc", "r_mc [mm]", 1e3, ".4g"),
    ("theta_mc", "θ_mc [°]", DEG, ".4g"),
    ("phi_ddot", "φ̈ [rad/s²]", 1.0, ".4g"),
    ("max_slope", "max slope [°]", DEG, ".4g"),
)


COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf")


class RollingGui(StudioGui):
    """All widgets of one client's rolling studio, with setters in display units."""

    def __init__(self, gui: viser.GuiApi) -> None:
        super().__init__(gui)
        self.hips: list[viser.GuiSliderHandle] = []
        # each Design-tab slider with its field, control and range (for range_notes)
        self.ranged: list[tuple[Any, type, str, Control, tuple[float, float] | None]] = []
        self.knees: list[viser.GuiSliderHandle] = []
        self.shell_inputs: dict[str, viser.GuiNumberHandle] = {}
        self.link_inputs: dict[str, viser.GuiNumberHandle] = {}
        self.run_plots: dict[str, viser.GuiUplotHandle] = {}
        self.walk_plots: dict[str, viser.GuiUplotHandle] = {}
        self.setup_inputs: dict[tuple[str, str], Any] = {}  # SETUP_FIELDS → widget
        self.setup_messages: dict[str, viser.GuiMarkdownHandle] = {}  # part → message

    # -- construction ----------------------------------------------------------------------

    def build(self, design_name: str, family: str, presets: dict[str, str], leg_names) -> None:
        gui = self.gui
        self._build_header(f"**{md_escape(design_name)}** · {FAMILY_TITLES.get(family, family)}")
        self.readout = gui.add_markdown("")
        self.tabs = gui.add_tab_group()
        # words only: with icons the six tabs wrapped to two rows in the panel
        self.tab_design = self.tabs.add_tab("Design")
        self.tab_rolling = self.tabs.add_tab("Rolling")
        self.tab_runs = self.tabs.add_tab("Runs")
        self.tab_walk = self.tabs.add_tab("Walk")
        self.tab_view = self.tabs.add_tab("View")
        with self.tab_design:
            self._build_design(family, presets, leg_names)
        with self.tab_rolling:
            self._build_rolling()
        with self.tab_runs:
            self._build_runs(family)
        with self.tab_walk:
            self._build_walk()
        with self.tab_view:
            self._build_view()

    def _build_design(self, family: str, presets: dict[str, str], leg_names) -> None:
        gui = self.gui
        self.preset = gui.add_dropdown(
            "Preset",
            (*presets, CUSTOM),
            hint="Replace the whole design with a preset. (modified): the design differs "
            "from every preset.",
        )
        self.preset_note = gui.add_markdown("")
        self.state = gui.add_dropdown(
            "State",
            STATES,
            hint="closed: halves joined, second links folded onto the first (rolling); "
            "open: lid opened, knees at their angles (walking).",
        )
        self.opening = slider_from_field(gui, Shell, "open_angle", LID)
        self.ranged.append((self.opening, Shell, "open_angle", LID, None))
        self.design_message = gui.add_markdown("", visible=False)
        self.masses_note = gui.add_markdown(
            "<small>This design gives the legs as mass points (no joint angles).</small>",
            visible=False,
        )
        self.legs_folder = gui.add_folder("Leg joints")
        with self.legs_folder:
            self.all_hips = slider_from_field(gui, Leg, "hip_angle", ALL_HIPS, TURN)
            self.ranged.append((self.all_hips, Leg, "hip_angle", ALL_HIPS, TURN))
            for name in leg_names:
                hip = Control(f"{name} {HIP.words}", HIP.shown, HIP.step)
                knee = Control(f"{name} {KNEE.words}", KNEE.shown, KNEE.step)
                self.hips.append(slider_from_field(gui, Leg, "hip_angle", hip, TURN))
                self.knees.append(slider_from_field(gui, Leg, "knee_angle", knee, TURN))
                self.ranged.append((self.hips[-1], Leg, "hip_angle", hip, TURN))
                self.ranged.append((self.knees[-1], Leg, "knee_angle", knee, TURN))
            gui.add_markdown(
                "<small>Angles from the downward vertical towards +x (forward). The knee "
                "counts in the open state; closed, every leg is folded (180°).</small>"
            )
        with gui.add_folder("Shell", expand_by_default=False):
            for name, control in SHELL_CONTROLS.items():
                if name == "length" and family != "cqr":
                    continue
                self.shell_inputs[name] = number_from_field(gui, Shell, name, control)
        self.links_folder = gui.add_folder("Links (all four legs)", expand_by_default=False)
        with self.links_folder:
            for name, control in LINK_CONTROLS.items():
                self.link_inputs[name] = number_from_field(gui, Leg, name, control)

    def _build_rolling(self) -> None:
        gui = self.gui
        self.gamma = self._setup_control("analysis", "gamma", slider=True)
        self.T_c = self._setup_control("analysis", "T_c")
        self.gamma_v = self._setup_control("analysis", "gamma_v")
        self.omega = self._setup_control("analysis", "omega")
        self.setup_messages["analysis"] = gui.add_markdown("", visible=False)
        self.analysis = gui.add_markdown("")
        self.analysis_note = gui.add_markdown("")
        self.timing = gui.add_markdown("")

    def _build_runs(self, family: str) -> None:
        gui = self.gui
        kinds = tuple(RUN_LABELS.values()) if family == "sqr" else (RUN_LABELS[KIND_CONSTANT],)
        self.run_kind = gui.add_dropdown("Run", kinds)
        self.constant_folder = gui.add_folder("Constant motor speed")
        with self.constant_folder:
            self.speed_choice = gui.add_dropdown("Speed", SPEED_CHOICES)
            self.motor_speed = self._setup_control(
                "run",
                "omega",
                hint="Speed of the leg motors relative to the shell; the motors reach it at "
                "2 rad/s² from rest, legs hanging (planar rigorous model).",
            )
        self.square_folder = gui.add_folder("Square path (paper)", visible=False)
        with self.square_folder:
            lines = "\n".join(f"M{i + 1} = {text}" for i, text in enumerate(PAPER_SQUARE_MOTORS))
            gui.add_markdown(
                "<small>The paper's four motor functions (section 3; the last `)` of each is "
                "a stray one), leg speeds relative to the shell in rad/s, run in the 3-D "
                "model:</small>\n\n```\n" + lines + "\n```"
            )
        self.circle_folder = gui.add_folder("Circular path", visible=False)
        with self.circle_folder:
            self.tilt = gui.add_dropdown("Lateral tilt λ", TILT_CHOICES)
            self.drive = self._setup_control("run", "drive")
        self.functions_folder = gui.add_folder("Motor functions of time", visible=False)
        with self.functions_folder:
            hint = (
                "Leg speed (rad/s, relative to the shell) as a motion function of `time`, "
                "MSC Adams style: IF(time-19: 1, 5, 0), STEP(time, 0, 0, 2, 1), 2*sin(time)."
            )
            self.function_texts = []
            self.function_messages = []
            for i in range(4):
                text = gui.add_text(f"Motor {i + 1}(time)", PAPER_SQUARE_MOTORS[i], hint=hint)
                self.function_texts.append(text)
                self.function_messages.append(
                    gui.add_markdown("", visible=False, order=text.order + 0.5)
                )
            self.load_square = gui.add_button("Load the paper's square path")
        self.t_end = self._setup_control("run", "t_end")
        self.dt = self._setup_control("run", "dt")
        with gui.add_folder("Rolling friction", expand_by_default=False):
            self.run_T_c = self._setup_control("run", "T_c")
            self.run_gamma_v = self._setup_control("run", "gamma_v")
        self.setup_messages["run"] = gui.add_markdown("", visible=False)
        self.run = gui.add_button("Run", icon=viser.Icon.PLAYER_PLAY, color="green")
        r = ResultPanel(gui, PLAY_SPEEDS, playback="Playback", results="Results", downloads=True)
        self.run_message, self.run_playback = r.message, r.playback
        self.run_results, self.run_summary = r.folder, r.summary
        self.run_downloads = r.downloads

    def _build_walk(self) -> None:
        gui = self.gui
        self.walk_state = gui.add_dropdown("Gait state", STATES)
        self.stride = self._setup_control("gait", "stride")
        self.step_height = self._setup_control("gait", "step_height")
        self.t_shift = self._setup_control("gait", "t_shift")
        self.t_swing = self._setup_control("gait", "t_swing")
        self.cycles = self._setup_control("gait", "cycles")
        self.setup_messages["gait"] = gui.add_markdown("", visible=False)
        self.walk = gui.add_button("Walk", icon=viser.Icon.WALK, color="green")
        r = ResultPanel(gui, PLAY_SPEEDS, playback="Gait playback", results="Gait")
        self.walk_message, self.walk_playback = r.message, r.playback
        self.walk_results, self.walk_summary = r.folder, r.summary
        with self.walk_results:
            self.walk_margin_now = gui.add_markdown("")

    def _setup_control(self, part: str, name: str, slider: bool = False, hint=None) -> Any:
        """The input of ``setup.<part>.<name>``, made from the set-up model's field."""
        model, control = SETUP_MODELS[part], SETUP_CONTROLS[(part, name)][1]
        make = slider_from_field if slider else number_from_field
        handle = make(self.gui, model, name, control, hint=hint)
        self.setup_inputs[(part, name)] = handle
        return handle

    def _build_view(self) -> None:
        gui = self.gui
        self.follow = gui.add_checkbox(
            "Camera follows robot",
            True,
            hint="A run or a gait starts with the robot framed; on, the camera moves with it "
            "(a long run's path does not shrink the robot to a dot); off, it stays put.",
        )
        self.show_path = gui.add_checkbox("Show path", True)
        self.reset_camera = gui.add_button("Frame robot", icon=viser.Icon.CAMERA)
        gui.add_markdown(
            "x: forward (rolling direction), y: rolling axis, z: up. Blue: shell (lower half "
            "carries the hips, the lid turns about the rear hinge). Orange: legs. Red: the "
            "legs' mass centre and its arm r_mc, with the downward vertical that θ_mc is "
            "measured from; red on the ground: the path travelled. Purple: the 3-D model's "
            "motor legs. Green: support polygon of a gait."
        )

    # -- design <-> widgets ----------------------------------------------------------------

    def set_design(self, d: Any, preset: str | None) -> None:
        """Show a RollingDesign (core, SI) in the Design tab; ``preset`` the one it equals."""
        self.preset.value = preset or CUSTOM
        self.state.value = d.state
        self.opening.value = float(
            np.clip(d.shell.open_angle * DEG, self.opening.min, self.opening.max)
        )
        for name, handle in self.shell_inputs.items():
            handle.value = SHELL_FIELDS[name][1].show(getattr(d.shell, name))
        has_legs = d.legs is not None
        self.legs_folder.visible = has_legs
        self.links_folder.visible = has_legs
        self.masses_note.visible = not has_legs
        if has_legs:
            for leg, hip, knee in zip(d.legs, self.hips, self.knees, strict=False):
                hip.label = f"{leg.name} hip [°]"
                knee.label = f"{leg.name} knee [°]"
                hip.value = _slider_value(leg.hip_angle * DEG)
                knee.value = _slider_value(leg.knee_angle * DEG)
            hips = {round(leg.hip_angle, 9) for leg in d.legs}
            self.all_hips.value = _slider_value(d.legs[0].hip_angle * DEG)
            self.all_hips.hint = (
                None if len(hips) == 1 else "The legs' hip angles differ; moving this sets all."
            )
            for name, handle in self.link_inputs.items():
                handle.value = LINK_FIELDS[name][1].show(getattr(d.legs[0], name))
        self.show_state(d.state)

    def show_state(self, state: str) -> None:
        closed = state == "closed"
        for knee in self.knees:
            knee.disabled = closed
        self.opening.disabled = closed

    def set_design_message(self, text: str) -> None:
        set_message(self.design_message, text)

    def range_notes(self) -> list[tuple[Any, Callable[[Any], None]]]:
        """Each Design-tab slider's note for a number typed beyond its range, shown in the
        tab's message line (``range_notes``)."""
        show = self.set_design_message
        return [
            (handle, explain_range(handle, model, name, control, show, within))
            for handle, model, name, control, within in self.ranged
        ]

    # -- set-up <-> widgets ----------------------------------------------------------------

    def set_setup(self, setup: Any) -> None:
        """Show a RollingSetup (core, SI) in the Rolling, Runs and Walk tabs."""
        for (part, name), handle in self.setup_inputs.items():
            handle.value = self.setup_shown(part, name, getattr(getattr(setup, part), name))
        run = setup.run
        label = RUN_LABELS[run.kind]
        self.run_kind.value = label if label in self.run_kind.options else self.run_kind.options[0]
        self.show_run_kind(RUN_KINDS[self.run_kind.value])
        self.show_speed_choice(run.omega)
        self.tilt.value = self._tilt_option(run.lam)
        for handle, text in zip(self.function_texts, run.functions, strict=True):
            handle.value = text
        self.walk_state.value = setup.gait.state
        for message in self.setup_messages.values():
            set_message(message, "")

    def setup_shown(self, part: str, name: str, si: float) -> float:
        """A stored set-up value in its widget's unit (a slider's: within its range)."""
        shown = SETUP_FIELDS[(part, name)][1].show(si)
        handle = self.setup_inputs[(part, name)]
        if isinstance(handle, viser.GuiSliderHandle):
            shown = float(np.clip(round(shown, 9), handle.min, handle.max))
        elif isinstance(handle.value, int):
            shown = int(round(shown))
        return shown

    def show_speed_choice(self, omega: float) -> None:
        """The speed level that ``omega`` (rad/s) is, or *custom*."""
        level = next(
            (k for k, v in CONSTANT_SPEEDS.items() if math.isclose(v, omega, abs_tol=1e-12)),
            SPEED_CUSTOM,
        )
        self.speed_choice.value = level

    def _tilt_option(self, lam: float) -> str:
        """The tilt dropdown's option for ``lam`` (rad); a tilt that is none of the paper's
        (set through the API) becomes an option of its own, so it is shown as stored."""
        deg = math.degrees(lam)
        for option in self.tilt.options:
            if math.isclose(tilt_degrees(option), deg, abs_tol=1e-9):
                return option
        option = f"{deg:.6g}°"
        self.tilt.options = (*TILT_CHOICES, option)
        return option

    def set_setup_message(self, part: str, text: str) -> None:
        set_message(self.setup_messages[part], text)

    # -- analysis --------------------------------------------------------------------------

    def show_analysis(self, geometry: Any, a: Analysis) -> None:
        """The live readout (always visible) and the paper/rigorous table."""
        head = (
            f"**θ_mc = {geometry.theta_mc * DEG:.2f}°** · r_mc = {geometry.r_axis * 1e3:.1f} mm"
            f" · M_mc = {geometry.M_mc:.3g} kg"
        )
        if a.error is not None:
            self.readout.content = head + f"\n\n<small>⚠ {md_escape(a.error)}</small>"
            self.analysis.content = f"⚠ {md_escape(a.error)}"
            self.analysis_note.content = ""
            return
        p, r = a.paper, a.rigorous
        closed = " (closed)" if a.closed_copy else ""
        # a balanced robot's φ̈ and θ_mc are rounding noise (8.97e-16 rad/s², 3e-15°): 0
        p, r = analysis_without_noise(p, geometry.R1), analysis_without_noise(r, geometry.R1)
        self.readout.content = (
            head + f"\n\n<small>Rolling{closed}: φ̈ = **{r['phi_ddot']:.3g}** rad/s² (paper "
            f"{p['phi_ddot']:.3g}) · max slope **{r['max_slope'] * DEG:.1f}°** (paper "
            f"{p['max_slope'] * DEG:.1f}°)</small>"
        )
        rows = ["| | paper | rigorous |", "|---|---:|---:|"]
        for key, label, factor, fmt in ANALYSIS_ROWS:
            rows.append(
                f"| {label} | {format(p[key] * factor, fmt)} | {format(r[key] * factor, fmt)} |"
            )
        self.analysis.content = "\n".join(rows)
        notes = []
        if a.closed_copy:
            notes.append("The design is open: these are the figures of the robot closed.")
        if p["phi_ddot"] != 0:
            notes.append(
                f"rigorous/paper: φ̈ ×{r['phi_ddot'] / p['phi_ddot']:.3g}, "
                f"max slope ×{(r['max_slope'] / p['max_slope']) if p['max_slope'] else math.nan:.3g}."
            )
        notes.append(
            "Paper: eqs 27-33, 35, 36, 39 as printed (r_mc 3-D, I about the centre). "
            "Rigorous: rolling without slip, inertia about the contact point, the shell's "
            "weight on the slope, legs held at θ_mc."
        )
        self.analysis_note.content = "<small>" + " ".join(md_escape(n) for n in notes) + "</small>"

    def set_timing(self, analyze_ms: float, redraw_ms: float, save_ms: float | None) -> None:
        save = f" · save {save_ms:.1f} ms" if save_ms is not None else ""
        self.timing.content = (
            f"<small>analyze (both models) {analyze_ms:.2f} ms · redraw {redraw_ms:.2f} ms"
            f"{save}</small>"
        )

    # -- runs ------------------------------------------------------------------------------

    def show_run_kind(self, kind: str) -> None:
        self.constant_folder.visible = kind == KIND_CONSTANT
        self.square_folder.visible = kind == KIND_SQUARE
        self.circle_folder.visible = kind == KIND_CIRCLE
        self.functions_folder.visible = kind == KIND_FUNCTIONS

    def set_function_message(self, index: int, text: str) -> None:
        set_message(self.function_messages[index], text)

    def set_run_message(self, text: str) -> None:
        set_message(self.run_message, text)

    def set_walk_message(self, text: str) -> None:
        set_message(self.walk_message, text)

    def show_run(self, r: RunResult) -> None:
        idx = decimate(len(r.t))
        t = r.t[idx]
        heading = np.degrees(r.heading[idx])
        series: dict[str, tuple[str, tuple, tuple[str, ...]]] = {
            "path": ("Centre x, y [m]", (t, r.x[idx], r.y[idx]), ("x", "y")),
            "speed": ("Speed [m/s]", (t, r.speed[idx]), ("|v|",)),
            "heading": ("Heading [°]", (t, heading), ("heading",)),
            "spin": (
                "Shell angular velocity [rad/s]",
                (t, r.spin[idx, 0], r.spin[idx, 1], r.spin[idx, 2]),
                ("Ω_x", "Ω_y", "Ω_z"),
            ),
            "torques": (
                "Motor torques [N·m]",
                (t, *(r.torques[k, idx] for k in range(r.torques.shape[0]))),
                r.torque_names,
            ),
        }
        self.run_summary.content = md_escape(r.summary)
        self.run_results.visible = True
        self.run_playback.folder.visible = True
        self._fill_plots(self.run_plots, self.run_results, series, "rolling-run")

    def show_walk(self, w: WalkResult) -> None:
        idx = decimate(len(w.t))
        t = w.t[idx]
        series = {
            "margin": ("Stability margin [mm]", (t, w.margin[idx] * 1e3), ("margin",)),
            "body": (
                "Body and mass centre x [mm]",
                (t, w.body[idx, 0] * 1e3, w.cm[idx, 0] * 1e3),
                ("body", "mass centre"),
            ),
        }
        self.walk_summary.content = w.summary
        self.walk_results.visible = True
        self.walk_playback.folder.visible = True
        self._fill_plots(self.walk_plots, self.walk_results, series, "rolling-walk")

    def _fill_plots(self, plots: dict, folder: Any, series: dict, sync: str) -> None:
        """Colour ``series`` and give every plot the "now" mark of playback (at the start:
        :class:`~app.viewer.plots.PlotCursor` moves it)."""
        coloured = {
            key: (
                title,
                (*data, marks(len(data[0]), [0])),
                (*labels, NOW),
                (*COLORS[: len(labels)], NOW_COLOUR),
            )
            for key, (title, data, labels) in series.items()
        }
        fill_plots(self.gui, plots, folder, coloured, sync=sync)


def tilt_degrees(option: str) -> float:
    """The tilt (degrees) an option of the Lateral tilt dropdown stands for ("8.3°" → 8.3)."""
    return float(option.removesuffix("°"))


def _slider_value(deg: float) -> float:
    """A stored angle in degrees, folded into the sliders' range [−180°, 180°]."""
    v = (float(deg) + 180.0) % 360.0 - 180.0
    return 180.0 if math.isclose(v, -180.0) and deg > 0 else v
