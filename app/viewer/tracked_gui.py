"""The tracked robot's GUI panels of one browser client (widgets and unit conversion only).

This module creates the widgets and converts between what they show (mm, degrees) and
what the core stores (SI: m, rad). What happens when a widget changes is
``tracked_studio``'s business: it wires the callbacks.

Tabs: *Design* (preset, equation variant, slope form, every ``TrackedParams`` field and the
*Environment* folder that computes the forces:
:class:`~app.viewer.tracked_env_gui.EnvironmentGui`),
*Fit* (positioning joints, pipe, elbow, fit verdict, auto-fit, envelope:
:class:`~app.viewer.tracked_fit_gui.FitGui`), *Simulate* (mode, torques or profile, t_end,
dt, Run; then playback and the result plots), *View* (pipe cut open, camera, path of C).
"""

from __future__ import annotations

import math
import typing

import numpy as np
import viser
from pydantic import BaseModel

from app.core.tracked.design import SimulationSetup
from app.core.tracked.mechanism import Mechanism
from app.core.tracked.params import (
    PRESET_DESCRIPTIONS,
    PRESETS,
    SlopeForm,
    TrackedParams,
    Variant,
)
from app.core.tracked.profiles import ArcProfile, StraightProfile, TurnProfile
from app.core.tracked.simulate import SimulationResult
from app.core.vocabulary import contact_policies, profile_kinds
from app.viewer.field_controls import Control, display_of, number_from_field
from app.viewer.markdown import md_escape, set_message
from app.viewer.playback_panel import ResultPanel
from app.viewer.plots import NOW, NOW_COLOUR, decimate, fill_plots, marks
from app.viewer.range_notes import RangeNote, explain_range, warned
from app.viewer.studio_gui import StudioGui
from app.viewer.tracked_control_panel import ControlGui
from app.viewer.tracked_env_gui import EnvironmentGui
from app.viewer.units import Display, number_input

DEG = 180.0 / math.pi

MODE_CONSTANT = "Constant torques"
MODE_FUNCTION = "Motion-function torques"
MODE_PROFILE = "Motion profile"
MODE_HOLD = "Hold position"
MODES = (MODE_CONSTANT, MODE_FUNCTION, MODE_PROFILE, MODE_HOLD)

#: What a wall contact does (label → the simulation set-up's ``contacts``: the vocabulary's).
CONTACT_CHOICES = {w.label: w.name for w in contact_policies()}

PROFILE_MODELS: dict[str, type[BaseModel]] = {
    "straight": StraightProfile,
    "turn": TurnProfile,
    "arc": ArcProfile,
}
PROFILE_TITLES = {w.name: w.label for w in profile_kinds()}

SPEEDS = ("0.25×", "0.5×", "1×", "2×", "4×")
CONTACT_COLOUR = "#e00000"  # the marker series of a wall contact on every plot
RUN_SYNC = "tracked-run"  # the run's plots share cursor and zoom


# How the parameters are shown: name → (shown unit, None: as stored; step; precision). The
# bounds, defaults, SI units and hints are the fields' (field_controls).
PARAM_SHOWN: dict[str, tuple[str | None, float | None, int]] = {
    "r": ("mm", 0.1, 3),
    "H": ("mm", 1.0, 2),
    "s1": ("–", 0.001, 4),
    "s2": ("–", 0.001, 4),
    "m": (None, 0.01, 4),
    "m_R": (None, 0.01, 4),
    "G": (None, 0.1, 3),
    "I_R": (None, 1e-4, 7),
    "I_Z": (None, 1e-5, 7),
    "I_X": (None, 1e-6, 7),
    "P_u": (None, 0.1, 3),
    "F_D": (None, 0.1, 3),
    "F_w": (None, 0.1, 3),
    "W_t1": (None, 0.1, 3),
    "W_t2": (None, 0.1, 3),
    "M_p": (None, 0.01, 4),
    "gamma": ("°", 0.5, 3),
}
# How a profile's fields are shown, by their SI unit: (shown unit, step, precision).
_UNIT_SHOWN = {
    "rad": ("°", 1.0, 3),
    "rad/s": ("°/s", 1.0, 3),
    "rad/s²": ("°/s²", 1.0, 3),
    "m": ("m", 0.01, 4),
    "m/s": ("m/s", 0.01, 4),
    "m/s²": ("m/s²", 0.01, 4),
}

TORQUE = Display("N·m", 1.0, 0.01, 4)  # the set-up's torques (numbers or motion functions)
GAMMA_CONTROL = Control("γ", "°", 0.5, 3)
T_END_CONTROL = Control("t_end", None, 0.5, 3)
DT_CONTROL = Control("dt", None, 0.001, 5)
GAMMA = display_of(SimulationSetup, "gamma", GAMMA_CONTROL)
T_END = display_of(SimulationSetup, "t_end", T_END_CONTROL)
DT = display_of(SimulationSetup, "dt", DT_CONTROL)
TORQUES = SimulationSetup().torques  # the set-up's first torques


def pretty_symbol(symbol: str) -> str:
    """``W_{t1}`` → ``W_t1``, ``\\gamma`` → ``γ`` (labels are plain text)."""
    return symbol.replace("\\gamma", "γ").replace("{", "").replace("}", "")


def field_meta(model: type[BaseModel], name: str) -> tuple[str, str, str]:
    """(symbol, SI unit, description) of a model field."""
    info = model.model_fields[name]
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    return str(extra.get("symbol", name)), str(extra.get("unit", "")), info.description or ""


def param_control(name: str) -> Control:
    shown, step, precision = PARAM_SHOWN.get(name, (None, None, 6))
    return Control(pretty_symbol(field_meta(TrackedParams, name)[0]), shown, step, precision)


def param_display(name: str) -> Display:
    return display_of(TrackedParams, name, param_control(name))


def profile_control(model: type[BaseModel], name: str) -> Control:
    shown, step, precision = _UNIT_SHOWN.get(field_meta(model, name)[1], (None, None, 4))
    return Control(name, shown, step, precision)


def profile_display(model: type[BaseModel], name: str) -> Display:
    return display_of(model, name, profile_control(model, name))


def label_for(symbol: str, unit: str) -> str:
    return f"{pretty_symbol(symbol)} [{unit}]" if unit and unit != "–" else pretty_symbol(symbol)


class TrackedGui(StudioGui):
    """All widgets of one client's tracked studio, with getters/setters in SI units."""

    def __init__(self, gui: viser.GuiApi) -> None:
        super().__init__(gui)
        self.params: dict[str, viser.GuiNumberHandle] = {}
        self.profile_inputs: dict[str, dict[str, viser.GuiNumberHandle]] = {}
        self.profile_folders: dict[str, viser.GuiFolderHandle] = {}
        self.plots: dict[str, viser.GuiUplotHandle] = {}

    # -- construction --------------------------------------------------------------------

    def build(self, design_name: str, mechanism: Mechanism | None = None) -> None:
        from app.viewer.tracked_fit_gui import FitGui  # it imports names from this module

        gui = self.gui
        self._build_header(f"**{md_escape(design_name)}** · tracked in-pipe robot")
        self.tabs = gui.add_tab_group()
        self.tab_design = self.tabs.add_tab("Design", icon=viser.Icon.ADJUSTMENTS)
        self.tab_fit = self.tabs.add_tab("Fit", icon=viser.Icon.RULER_MEASURE)
        self.tab_simulate = self.tabs.add_tab("Simulate", icon=viser.Icon.PLAYER_PLAY)
        self.tab_control = self.tabs.add_tab("Control", icon=viser.Icon.STEERING_WHEEL)
        self.tab_view = self.tabs.add_tab("View", icon=viser.Icon.EYE)
        with self.tab_design:
            self._build_design()
        with self.tab_fit:
            self.fit = FitGui(gui)
            self.fit.build(mechanism if mechanism is not None else Mechanism())
        with self.tab_simulate:
            self._build_simulate()
        with self.tab_control:
            self.control = ControlGui(gui)
            self.control.build()
        with self.tab_view:
            self._build_view()

    def _build_design(self) -> None:
        gui = self.gui
        self.preset = gui.add_dropdown(
            "Preset",
            tuple(PRESETS),
            hint="Replace all parameters with a preset's values.",
        )
        self.preset_note = gui.add_markdown("")
        self.variant = gui.add_dropdown(
            "Equations",
            typing.get_args(Variant),
            hint="consistent: derived with ±H/2 track offsets and virtual-power forces; "
            "published: the kinetic energy (eqs 4.14-4.15) and forces (eq. 4.19) as printed.",
        )
        self.slope_form = gui.add_dropdown(
            "Slope form",
            typing.get_args(SlopeForm),
            hint="printed: eq. 3.2 as printed; corrected: motion on a plane inclined by γ.",
        )
        with gui.add_folder("Parameters"):
            for name in TrackedParams.model_fields:
                _, si_unit, description = field_meta(TrackedParams, name)
                display = param_display(name)
                hint = description
                if display.unit != si_unit and display.factor != 1.0:
                    hint += f" Shown in {display.unit}; stored in {si_unit}."
                self.params[name] = number_from_field(
                    gui, TrackedParams, name, param_control(name), hint
                )
            self.params_message = gui.add_markdown("", visible=False)
            self.spacing_note = gui.add_markdown("")
            self.use_spacing = gui.add_button(
                "H from the mechanism",
                icon=viser.Icon.RULER_MEASURE,
                hint="Set H to the lateral distance between the tracks' running-surface "
                "centres at the Fit tab's joints. H is the planar model's own parameter "
                "otherwise: the mechanism does not change it.",
            )
            self.environment = EnvironmentGui(gui)
            self.environment.build()

    def _build_simulate(self) -> None:
        gui = self.gui
        self.mode = gui.add_dropdown(
            "Mode",
            MODES,
            hint="Hold position: the sprocket torques that keep the robot at rest on the "
            "pipe's slope.",
        )
        self.slope_note = gui.add_markdown("")
        self.gamma_override = gui.add_checkbox(
            "Override γ",
            False,
            hint="The slope γ of the equations comes from the pipe's axis (Fit tab: "
            "horizontal 0°, vertical 90°, inclined its angle). Override it here; the pipe "
            "is then drawn tilted to match.",
        )
        self.gamma_input = number_from_field(
            gui, SimulationSetup, "gamma", GAMMA_CONTROL, "Slope of the run when overridden.", 0.0
        )
        self.gamma_input.visible = False
        self.contact_policy = gui.add_dropdown(
            "On wall contact",
            tuple(CONTACT_CHOICES),
            hint="Every output sample is checked against the pipe wall. "
            + " ".join(f"{w.label}: {w.description}" for w in contact_policies()),
        )
        self.constant_folder = gui.add_folder("Sprocket torques")
        with self.constant_folder:
            self.torque_numbers = tuple(
                number_input(
                    gui,
                    f"M_n{i + 1} [N·m]",
                    float(t),
                    TORQUE,
                    f"Constant torque of sprocket {i + 1}.",
                )
                for i, t in enumerate(TORQUES)
            )
        self.function_folder = gui.add_folder("Torque functions of time", visible=False)
        with self.function_folder:
            hint = (
                "Motion function of `time` (s) giving N·m, MSC Adams style, e.g. "
                "0.2*sin(time) or IF(time-2: 0.3, 0.3, 0)."
            )
            self.torque_texts = tuple(
                gui.add_text(f"M_n{i + 1}(time) [N·m]", f"{t:g}", hint=hint)
                for i, t in enumerate(TORQUES)
            )
            self.torque_text_messages = (
                gui.add_markdown("", visible=False, order=self.torque_texts[0].order + 0.5),
                gui.add_markdown("", visible=False, order=self.torque_texts[1].order + 0.5),
            )
        self.profile_folder = gui.add_folder("Motion profile", visible=False)
        with self.profile_folder:
            self.profile_kind = gui.add_dropdown(
                "Profile",
                tuple(PROFILE_MODELS),
                hint="; ".join(f"{w.name}: {w.description}" for w in profile_kinds()),
            )
            for kind, model in PROFILE_MODELS.items():
                folder = gui.add_folder(PROFILE_TITLES[kind], visible=kind == "straight")
                self.profile_folders[kind] = folder
                inputs: dict[str, viser.GuiNumberHandle] = {}
                with folder:
                    for name in model.model_fields:
                        if name == "kind":
                            continue
                        control = profile_control(model, name)
                        inputs[name] = number_from_field(gui, model, name, control)
                self.profile_inputs[kind] = inputs
            self.profile_duration = gui.add_markdown("")
        self.t_end = number_from_field(
            gui, SimulationSetup, "t_end", T_END_CONTROL, "Duration of a torque run."
        )
        self.dt = number_from_field(
            gui, SimulationSetup, "dt", DT_CONTROL, "Output step of the run."
        )
        self.run = gui.add_button("Run", icon=viser.Icon.PLAYER_PLAY, color="green")
        self.auto_rerun = gui.add_checkbox(
            "Re-run on change",
            True,
            hint="After a first run, re-run on every change of the design.",
        )
        r = ResultPanel(gui, SPEEDS, playback="Playback", results="Results", downloads=True)
        self.sim_message, self.results_folder, self.summary = r.message, r.folder, r.summary
        self.downloads = r.downloads
        self.playback_panel = p = r.playback
        # the panel's handles under their own names too (callers and tests use them)
        self.playback_folder, self.play, self.pause = p.folder, p.play, p.pause
        self.time, self.speed, self.loop = p.time, p.speed, p.loop

    def _build_view(self) -> None:
        gui = self.gui
        self.cut_pipe = gui.add_checkbox(
            "Cut the pipe open",
            True,
            hint="Draw only the lower half of the pipe wall (the half behind the robot in a "
            "vertical pipe), so that nothing hides the robot; off: the whole, "
            "semi-transparent pipe.",
        )
        self.follow = gui.add_checkbox("Camera follows robot", True)
        self.show_path = gui.add_checkbox("Show path of C", True)
        self.reset_camera = gui.add_button("Frame robot", icon=viser.Icon.CAMERA)
        gui.add_markdown(
            "y: direction of motion (pipe axis), x: lateral, z: up; heading β positive "
            "towards x. Track 1 (F) is the right track, track 2 (G) the left one. Red: the "
            "path of C (the body centre). The pipe and the robot are set in the Fit tab."
        )

    # -- design <-> widgets --------------------------------------------------------------

    def show_preset_note(self, name: str) -> None:
        self.preset_note.content = f"<small>{md_escape(PRESET_DESCRIPTIONS.get(name, ''))}</small>"

    def set_params(self, params: TrackedParams) -> None:
        for name, handle in self.params.items():
            handle.value = param_display(name).show(getattr(params, name))

    def show_track_spacing(self, spacing: float | None, H: float) -> None:
        """The mechanism's track spacing beside the dynamics' H (mm)."""
        if spacing is None:
            self.spacing_note.content = ""
            self.use_spacing.disabled = True
            return
        same = abs(spacing - H) < 5e-5
        self.spacing_note.content = (
            f"<small>Mechanism at the Fit tab's joints: tracks {spacing * 1e3:.1f} mm apart "
            f"(H = {H * 1e3:.1f} mm{', the same' if same else ''}).</small>"
        )
        self.use_spacing.disabled = same

    def param_value(self, name: str) -> float:
        """The SI value the input of ``name`` holds."""
        return param_display(name).store(self.params[name].value)

    def set_param_message(self, text: str) -> None:
        set_message(self.params_message, text)

    def set_sim_message(self, text: str) -> None:
        set_message(self.sim_message, text)

    def range_notes(self) -> list[tuple[viser.GuiNumberHandle, RangeNote]]:
        """Each number box of the Design and Simulate tabs with its note for a number typed
        beyond its range (``range_notes``), shown in its tab's message line."""
        design = self.set_param_message
        sim = self.set_sim_message
        boxes: list[tuple[viser.GuiNumberHandle, type[BaseModel], str, Control, typing.Any]] = [
            (handle, TrackedParams, name, param_control(name), design)
            for name, handle in self.params.items()
        ]
        boxes += [
            (self.gamma_input, SimulationSetup, "gamma", GAMMA_CONTROL, sim),
            (self.t_end, SimulationSetup, "t_end", T_END_CONTROL, sim),
            (self.dt, SimulationSetup, "dt", DT_CONTROL, sim),
        ]
        boxes += [
            (handle, PROFILE_MODELS[kind], name, profile_control(PROFILE_MODELS[kind], name), sim)
            for kind, inputs in self.profile_inputs.items()
            for name, handle in inputs.items()
        ]
        return [
            (handle, explain_range(handle, model, name, control, warned(show)))
            for handle, model, name, control, show in boxes
        ]

    def show_mode(self, mode: str) -> None:
        self.constant_folder.visible = mode == MODE_CONSTANT
        self.function_folder.visible = mode == MODE_FUNCTION
        self.profile_folder.visible = mode == MODE_PROFILE
        self.t_end.visible = mode != MODE_PROFILE

    def show_slope(self, gamma: float, source: str, pipe_label: str) -> None:
        """The slope the next run uses and where it comes from."""
        where = f"from the pipe ({pipe_label})" if source == "pipe" else "overridden"
        self.slope_note.content = f"Slope of the run: **γ = {gamma * DEG:.4g}°** {where}."

    def show_profile_kind(self, kind: str) -> None:
        for k, folder in self.profile_folders.items():
            folder.visible = k == kind

    def profile_values(self, kind: str) -> dict[str, float]:
        model = PROFILE_MODELS[kind]
        return {
            name: profile_display(model, name).store(handle.value)
            for name, handle in self.profile_inputs[kind].items()
        }

    def set_profile(self, profile: BaseModel) -> None:
        kind = profile.kind  # type: ignore[attr-defined]
        model = PROFILE_MODELS[kind]
        for name, handle in self.profile_inputs[kind].items():
            handle.value = profile_display(model, name).show(getattr(profile, name))

    def set_expression_message(self, index: int, text: str) -> None:
        set_message(self.torque_text_messages[index], text)

    # -- results -------------------------------------------------------------------------

    def show_result(
        self,
        result: SimulationResult,
        summary: str,
        clearance: np.ndarray | None = None,
        contact_times: tuple[float, ...] = (),
        now: float = 0.0,
    ) -> None:
        """Fill (first time: create) the plots; the playback widgets become visible. Each
        plot marks the samples at ``contact_times`` (wall contacts) with a red spike, and
        playback's time ``now`` (where it will be shown: no move of the mark right after)."""
        idx = decimate(len(result.t))
        t_all = np.asarray(result.t, dtype=float)
        keep = np.zeros(t_all.size, dtype=bool)
        keep[idx] = True
        at = np.searchsorted(t_all, np.asarray(contact_times, dtype=float))
        at = at[at < t_all.size]
        keep[at] = True  # the contact samples are always plotted
        t = t_all[keep]
        hit = np.isin(np.flatnonzero(keep), at)

        def pick(a: np.ndarray) -> np.ndarray:
            return np.asarray(a, dtype=float)[keep]

        contact = marks(len(t), np.flatnonzero(hit))
        at_now = int(np.argmin(np.abs(t - now))) if t.size else 0
        now_mark = marks(len(t), [at_now])  # playback's time (PlotCursor moves it)

        beta = pick(result.beta) * DEG
        series = {
            "displacement": (
                "Displacement of C [m]: along the pipe axis s_C, lateral x_C",
                (t, pick(result.s_C), pick(result.x_C), contact, now_mark),
                ("s_C", "x_C", "wall contact", NOW),
                ("#d62728", "#1f77b4", CONTACT_COLOUR, NOW_COLOUR),
            ),
            "velocity": (
                "Velocity of C along the pipe axis v_s [m/s]",
                (t, pick(result.v_s), contact, now_mark),
                ("v_s", "wall contact", NOW),
                ("#2ca02c", CONTACT_COLOUR, NOW_COLOUR),
            ),
            "heading": (
                "Heading β [°]",
                (t, beta, contact, now_mark),
                ("β", "wall contact", NOW),
                ("#9467bd", CONTACT_COLOUR, NOW_COLOUR),
            ),
            "torques": (
                "Sprocket torques [N·m]",
                (t, pick(result.M_n1), pick(result.M_n2), contact, now_mark),
                ("M_n1", "M_n2", "wall contact", NOW),
                ("#ff7f0e", "#17becf", CONTACT_COLOUR, NOW_COLOUR),
            ),
        }
        if clearance is not None:
            c = pick(clearance) * 1e3
            series["clearance"] = (
                "Smallest clearance to the wall [mm]",
                (t, c, contact, now_mark),
                ("clearance", "wall contact", NOW),
                ("#8c564b", CONTACT_COLOUR, NOW_COLOUR),
            )
        self.summary.content = summary
        self.results_folder.visible = True
        self.playback_folder.visible = True
        fill_plots(self.gui, self.plots, self.results_folder, series, sync=RUN_SYNC)
