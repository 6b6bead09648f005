"""The tracked studio's *Fit* panel: widgets and unit conversion only.

Sliders for the six positioning drives (degrees shown, radians stored; ranges from the
core's ``joint_limits``), the pipe (shape, Ø or width × height in mm, orientation,
inclination in degrees, wall surface) and the elbow (bend radius in mm, plane); the
verdict of the fit check (parts' colours legend, tracks' contact, the core's reasons), the
auto-fit button and its message, the envelope figures beside the paper's, the elbow
passage; the drive margins (load case, payload, servo, rated fraction, the six
drives' holding torques and margins, and the choice to colour the parts by them). What
happens when a widget changes is ``tracked_fit_panel``'s business.
"""

from __future__ import annotations

import math
import typing
from collections.abc import Callable
from typing import Any

import viser

from app.core.tracked.design import DriveSetup, ElbowSetup, TrackedDesign
from app.core.tracked.drives import LOAD_CASES
from app.core.tracked.load_placement import PLACEMENTS
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism
from app.core.tracked.pipes import SURFACES, BendPlane, Orientation, Pipe, PipeShape
from app.core.tracked.servos import RATED_FRACTION, SERVOS
from app.viewer.field_controls import Control, display_of, slider_from_field
from app.viewer.markdown import md_escape, set_message
from app.viewer.range_notes import explain_range
from app.viewer.tracked_fit_scene import (
    AMBER,
    GREEN,
    GREY,
    MARGIN_AMBER_BELOW,
    RED,
    shade_words,
)
from app.viewer.tracked_run import limits_of
from app.viewer.units import Display

ANGLE = Display("°", 180.0 / math.pi, 0.1, 1)
LENGTH = Display("mm", 1e3, 0.5, 1)
BEND = Display("mm", 1e3, 1.0, 0)

#: The drives' slider labels: the core's names, read out ("left_front_ring" → "Left front ring").
JOINT_LABELS = {n: f"{n.replace('_', ' ').capitalize()} [{ANGLE.unit}]" for n in JOINT_NAMES}
JOINT_HINTS = {
    "ring": "Ring drive: angle of the ring's arm pivot from straight down towards the track's "
    "own side. The front − rear spread is limited by the arm-ring stops.",
    "arm": "Arm drive: rotation of the track about its pivot axis relative to the front arm.",
}

# The part of the core's range the sliders show (mm; the core bounds a pipe at MAX_SIZE):
# a stored value outside is shown by widening the range.
DIAMETER_RANGE = (80.0, 1000.0)
SIDE_RANGE = (50.0, 1000.0)
BEND_RANGE = (60.0, 3000.0)
FRACTION_RANGE = (10.0, 100.0)  # % of stall, within the core's rated fraction
DEFAULT_PIPE = TrackedDesign.model_fields["pipe"].get_default(call_default_factory=True)
DIAMETER = Control("Ø", "mm", LENGTH.step, LENGTH.precision)
WIDTH = Control("Width", "mm", LENGTH.step, LENGTH.precision)
HEIGHT = Control("Height", "mm", LENGTH.step, LENGTH.precision)
INCLINATION = Control("Inclination", "°", 0.5)
BEND_RADIUS = Control("Bend radius", "mm", BEND.step, BEND.precision)
RATED_SHARE = Control("Rated / stall", "%", 5.0)
RATED = display_of(DriveSetup, "rated_fraction", RATED_SHARE)


def _hex(rgb: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*rgb)


LEGEND = (
    "<small>Smallest clearance of each part (to the wall or another part): "
    + " · ".join(f"<span style='color:{_hex(c)}'>■</span> {words}" for c, words in shade_words())
    + " (darker green: more room) · <span style='color:#1e6eff'>●</span> track touches the "
    "wall. Click a part for its name and numbers.</small>"
)


MARGIN_LEGEND = (
    f"<small><span style='color:{_hex(GREEN)}'>■</span> drive margin ≥ "
    f"{MARGIN_AMBER_BELOW:.0%} · "
    f"<span style='color:{_hex(AMBER)}'>■</span> under {MARGIN_AMBER_BELOW:.0%} · "
    f"<span style='color:{_hex(RED)}'>■</span> over the rated torque · "
    f"<span style='color:{_hex(GREY)}'>■</span> turned by no drive</small>"
)

COLOUR_CLEARANCE = "clearance"
COLOUR_MARGIN = "drive margin"
COLOUR_OWN = "part colours"
COLOUR_MODES = (COLOUR_CLEARANCE, COLOUR_MARGIN, COLOUR_OWN)

# The load cases the Fit tab sizes the drives for (custom loads are the REST API's).
FIT_LOAD_CASES = tuple(typing.get_args(DriveSetup.model_fields["load_case"].annotation))
SERVO_LABELS = {key: servo.name for key, servo in SERVOS.items()}
SERVO_KEYS = {label: key for key, label in SERVO_LABELS.items()}


def _mm(x: float | None, digits: int = 1) -> str:
    return "–" if x is None else f"{x * 1e3:.{digits}f}"


def _signed_mm(x: float | None) -> str:
    return "–" if x is None else f"{x * 1e3:+.1f}"


def _slider(gui: viser.GuiApi, label: str, lo: float, hi: float, step: float, value: float, **kw):
    handle = gui.add_slider(label, min=lo, max=hi, step=step, initial_value=value, **kw)
    return handle


def set_slider(handle, value: float) -> None:
    """Show ``value`` (display units), widening the slider's range if it lies outside."""
    if value < handle.min:
        handle.min = math.floor(value)
    if value > handle.max:
        handle.max = math.ceil(value)
    handle.value = float(value)


class FitGui:
    """The widgets of the Fit tab of one client, with getters/setters in SI units."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.gui = gui
        self.joints: dict[str, viser.GuiSliderHandle] = {}

    # -- construction --------------------------------------------------------------------

    def build(self, mech: Mechanism) -> None:
        gui = self.gui
        self.verdict = gui.add_markdown("")
        self.legend = gui.add_markdown(LEGEND)
        self.picked = gui.add_markdown("", visible=False)  # the part clicked in the scene
        self.autofit = gui.add_button(
            "Auto-fit",
            icon=viser.Icon.WAND,
            color="green",
            hint="Move the joints to the widest stance that puts both tracks on the wall.",
        )
        self.autofit_message = gui.add_markdown("", visible=False)
        self.colour_by = gui.add_dropdown(
            "Colour parts by",
            COLOUR_MODES,
            initial_value=COLOUR_CLEARANCE,
            hint="clearance: to the wall and the other parts; drive margin: of the "
            "positioning drive that turns the part (Drive margins below); part colours: "
            "the parts' own.",
        )
        self.joints_folder = gui.add_folder("Positioning joints")
        with self.joints_folder:
            limits = limits_of(mech)
            defaults = Joints()
            for name in JOINT_NAMES:
                lo, hi = (ANGLE.show(v) for v in limits[name])
                kind = "arm" if name.endswith("_arm") else "ring"
                self.joints[name] = _slider(
                    gui,
                    JOINT_LABELS[name],
                    round(lo, 1),
                    round(hi, 1),
                    ANGLE.step,
                    ANGLE.show(getattr(defaults, name)),
                    hint=JOINT_HINTS[kind],
                )
                self.joints[name].precision = ANGLE.precision
            self.joint_message = gui.add_markdown("", visible=False)
        self.drives_folder = gui.add_folder("Drive margins")
        with self.drives_folder:
            self.load_case = gui.add_dropdown(
                "Load case",
                FIT_LOAD_CASES,
                hint="Paper section 5. "
                + " ".join(f"{c}: {LOAD_CASES[c]}" for c in FIT_LOAD_CASES),
            )
            self.payload = gui.add_text(
                "Payload per track [N]",
                "",
                visible=False,
                hint="Pressing force on each track. Empty: the robot's weight m·g (the paper "
                "gives no figure).",
            )
            self.placement = gui.add_dropdown(
                "Force on the track",
                tuple(PLACEMENTS),
                hint="Where the payload / wall force acts on the running surface: "
                + "; ".join(f"{k}: {v}" for k, v in PLACEMENTS.items())
                + ". The table below compares them all with the paper's 3.6 / 2 N·m.",
            )
            self.servo = gui.add_dropdown(
                "Servo", tuple(SERVO_LABELS.values()), hint="Servo of all six drives."
            )
            self.rated_fraction = slider_from_field(
                gui,
                DriveSetup,
                "rated_fraction",
                RATED_SHARE,
                FRACTION_RANGE,
                hint="Rated (continuous) torque as a share of the stall torque. Hitec "
                f"publishes stall only; {RATED_FRACTION:.0%} is the studio's assumption.",
            )
            self.drives_message = gui.add_markdown("", visible=False)
            self.drives_table = gui.add_markdown("")
        self.pipe_folder = gui.add_folder("Pipe")
        with self.pipe_folder:
            self.shape = gui.add_dropdown("Section", typing.get_args(PipeShape))
            side = DEFAULT_PIPE.diameter  # a rectangular pipe has no default: start square
            self.diameter = slider_from_field(
                gui, Pipe, "diameter", DIAMETER, DIAMETER_RANGE, start=side
            )
            self.width = slider_from_field(
                gui, Pipe, "width", WIDTH, SIDE_RANGE, start=side, visible=False
            )
            self.height = slider_from_field(
                gui, Pipe, "height", HEIGHT, SIDE_RANGE, start=side, visible=False
            )
            self.orientation = gui.add_dropdown(
                "Orientation",
                typing.get_args(Orientation),
                hint="horizontal/inclined: the robot rests on its tracks; vertical: the "
                "tracks press on opposite walls.",
            )
            self.inclination = slider_from_field(
                gui, Pipe, "inclination", INCLINATION, visible=False
            )
            self.surface = gui.add_dropdown(
                "Wall surface", tuple(SURFACES), hint="Wall material (used by traction later)."
            )
            self.pipe_message = gui.add_markdown("", visible=False)
        self.elbow_folder = gui.add_folder("Elbow")
        with self.elbow_folder:
            self.bend_radius = slider_from_field(
                gui,
                ElbowSetup,
                "bend_radius",
                BEND_RADIUS,
                BEND_RANGE,
                hint="Centreline radius of the 90° elbow (the design's pipe section).",
            )
            self.plane = gui.add_dropdown(
                "Bend plane",
                typing.get_args(BendPlane),
                hint="horizontal: turns left; vertical: turns up.",
            )
            self.adaptive = gui.add_checkbox(
                "Re-fit along the way",
                False,
                hint="Off: the robot keeps the joints above. On: auto-fit is re-run along the "
                "bend (the stance that passes best at every point).",
            )
            self.animate = gui.add_button(
                "Animate passage", icon=viser.Icon.ROUTE, hint="Check the elbow and drive through."
            )
            self.straight = gui.add_button(
                "Back to the straight pipe", icon=viser.Icon.ARROW_BACK, visible=False
            )
            self.elbow_result = gui.add_markdown("", visible=False)
        self.envelope_folder = gui.add_folder("Envelope")
        with self.envelope_folder:
            self.envelope = gui.add_markdown("<small>Computing the envelope…</small>")

    # -- joints --------------------------------------------------------------------------

    def set_joints(self, joints: Joints) -> None:
        for name, handle in self.joints.items():
            set_slider(handle, ANGLE.show(getattr(joints, name)))

    def joint_value(self, name: str) -> float:
        """The drive angle (rad) the slider of ``name`` holds."""
        return ANGLE.store(self.joints[name].value)

    def set_joint_message(self, text: str) -> None:
        set_message(self.joint_message, text)

    # -- colours -------------------------------------------------------------------------

    def colour_mode(self) -> str:
        return self.colour_by.value

    def show_picked(self, text: str) -> None:
        """The clicked part's name and figures ("" hides the line)."""
        set_message(self.picked, text)

    def show_legend(self, mode: str) -> None:
        self.legend.content = MARGIN_LEGEND if mode == COLOUR_MARGIN else LEGEND
        self.legend.visible = mode != COLOUR_OWN

    # -- drive margins -------------------------------------------------------------------

    def set_drives(self, setup: DriveSetup) -> None:
        self.load_case.value = setup.load_case
        self.placement.value = setup.placement
        self.payload.value = "" if setup.payload is None else f"{setup.payload:.6g}"
        self.servo.value = SERVO_LABELS[setup.servo]
        set_slider(self.rated_fraction, RATED.show(setup.rated_fraction))
        self.payload.visible = setup.uses_payload(setup.load_case)

    def drives_fields(self) -> dict:
        """The drive set-up the widgets describe, as ``DriveSetup`` fields (SI); an
        unreadable payload is passed on as text for the model to reject by name."""
        text = self.payload.value.strip()
        payload: float | str | None = None
        if text:
            try:
                payload = float(text)
            except ValueError:
                payload = text
        return {
            "load_case": self.load_case.value,
            "placement": self.placement.value,
            "payload": payload,
            "servo": SERVO_KEYS[self.servo.value],
            "rated_fraction": RATED.store(self.rated_fraction.value),
        }

    def set_drives_message(self, text: str) -> None:
        set_message(self.drives_message, text)

    def show_drives(self, result, placements=None) -> None:
        """The six drives' holding torques beside the servo's rated torque, margins, and the
        limiting drive (``DriveTorqueResult`` of the core); with ``placements`` (the core's
        ``PlacementStudy``) the arm / ring torques of every force placement beside the
        paper's figures."""
        rows = [
            "| drive | torque [N·m] | rated [N·m] | margin | |",
            "|---|---|---|---|---|",
        ]
        for r, torque in zip(result.ratings, result.torque, strict=True):
            if r.ok:
                mark = "✓" if r.margin >= MARGIN_AMBER_BELOW else "⚠"
            else:
                mark = "✗ over stall" if not r.stall_ok else "✗"
            rows.append(
                f"| {r.name} | {torque:+.3f} | {r.rated_torque:.2f} | {r.margin:.0%} | {mark} |"
            )
        servo = result.servo or {}
        head = (
            f"**Limiting drive: {result.limiting_drive}** · "
            f"{'all within rated' if all(r.ok for r in result.ratings) else 'over rated'}"
        )
        notes = [
            f"servo {md_escape(servo.get('name', ''))}: stall "
            f"{servo.get('stall_torque', float('nan')):.2f} N·m, rated "
            f"{md_escape(servo.get('rated_source', ''))}"
        ]
        if result.payload is not None:
            notes.append(f"payload {result.payload:.4g} N per track")
        notes.append(
            "static holding torques at these joints; trajectories: the studio "
            "page's Drives & export panel"
        )
        text = head + "\n\n" + "\n".join(rows) + "\n\n<small>" + " · ".join(notes) + "</small>"
        if placements is not None:
            table = [
                f"**Force placement** ({md_escape(placements.load_case)}; paper: arm ≤ "
                f"{placements.paper_arm:g} N·m, ring ≤ {placements.paper_ring:g} N·m)",
                "",
                "| force at | arm [N·m] | ring [N·m] |",
                "|---|---|---|",
            ]
            for r in placements.rows:
                worst = " ◀ worst arm" if r.placement == placements.worst_arm else ""
                table.append(f"| {r.placement}{worst} | {r.arm:.3f} | {r.ring:.3f} |")
            table.append(f"\n<small>{md_escape(placements.text())}</small>")
            text += "\n\n" + "\n".join(table)
        self.drives_table.content = text

    def show_drives_error(self, message: str) -> None:
        self.drives_table.content = f"**⚠ No drive torques:** {md_escape(message)}"

    # -- pipe ----------------------------------------------------------------------------

    def set_pipe(self, pipe: Pipe) -> None:
        self.shape.value = pipe.shape
        if pipe.shape == "circular":
            set_slider(self.diameter, LENGTH.show(pipe.diameter))
        else:
            set_slider(self.width, LENGTH.show(pipe.width))
            set_slider(self.height, LENGTH.show(pipe.height))
        self.orientation.value = pipe.orientation
        set_slider(self.inclination, ANGLE.show(pipe.inclination))
        self.surface.value = pipe.surface
        self.show_pipe_fields(pipe.shape, pipe.orientation)

    def show_pipe_fields(self, shape: str, orientation: str) -> None:
        circular = shape == "circular"
        self.diameter.visible = circular
        self.width.visible = not circular
        self.height.visible = not circular
        self.inclination.visible = orientation == "inclined"

    def pipe_fields(self) -> dict:
        """The pipe the widgets describe, as ``Pipe`` fields (SI)."""
        shape = self.shape.value
        fields: dict = {
            "shape": shape,
            "orientation": self.orientation.value,
            "surface": self.surface.value,
        }
        if shape == "circular":
            fields["diameter"] = LENGTH.store(self.diameter.value)
        else:
            fields["width"] = LENGTH.store(self.width.value)
            fields["height"] = LENGTH.store(self.height.value)
        if fields["orientation"] == "inclined":
            fields["inclination"] = ANGLE.store(self.inclination.value)
        return fields

    def set_pipe_message(self, text: str) -> None:
        set_message(self.pipe_message, text)

    # -- elbow ---------------------------------------------------------------------------

    def set_elbow(self, setup: ElbowSetup) -> None:
        set_slider(self.bend_radius, BEND.show(setup.bend_radius))
        self.plane.value = setup.plane

    def elbow_fields(self) -> dict:
        return {"bend_radius": BEND.store(self.bend_radius.value), "plane": self.plane.value}

    def show_elbow_mode(self, shown: bool) -> None:
        self.straight.visible = shown

    def set_elbow_result(self, text: str) -> None:
        set_message(self.elbow_result, text)

    def range_notes(self) -> list[tuple[viser.GuiInputHandle, Callable[[Any], None]]]:
        """Each slider's note for a number typed beyond its range (``range_notes``), with the
        message line of its part of the tab."""
        pipe, drives = self.set_pipe_message, self.set_drives_message
        return [
            (handle, explain_range(handle, model, name, control, show, within))
            for handle, model, name, control, within, show in (
                (self.diameter, Pipe, "diameter", DIAMETER, DIAMETER_RANGE, pipe),
                (self.width, Pipe, "width", WIDTH, SIDE_RANGE, pipe),
                (self.height, Pipe, "height", HEIGHT, SIDE_RANGE, pipe),
                (self.inclination, Pipe, "inclination", INCLINATION, None, pipe),
                (
                    self.rated_fraction,
                    DriveSetup,
                    "rated_fraction",
                    RATED_SHARE,
                    FRACTION_RANGE,
                    drives,
                ),
                (
                    self.bend_radius,
                    ElbowSetup,
                    "bend_radius",
                    BEND_RADIUS,
                    BEND_RANGE,
                    self.set_elbow_result,
                ),
            )
        ]

    # -- results -------------------------------------------------------------------------

    def show_fit(
        self,
        fit,
        *,
        check_ms: float | None = None,
        draw_ms: float | None = None,
        built: bool = False,
    ) -> None:
        """The verdict: fits or not, smallest clearance, the tracks' contact, the reasons."""
        verdict = "**✓ Fits**" if fit.fits else f"**✗ Does not fit:** {md_escape(fit.cause)}"
        head = f"{verdict} · smallest clearance {md_escape(fit.smallest)}"
        mode = "resting on its tracks" if fit.mode == "resting" else "pressing opposite walls"
        head += f" · {mode}" + (", stable" if fit.stable else ", not stable")
        rows = [
            "| track | gap [mm] | tilt [°] | wall | contact |",
            "|---|---|---|---|---|",
        ]
        for t in fit.tracks:
            rows.append(
                f"| {t.side} | {t.gap * 1e3:.2f} | {math.degrees(t.angle_error):.2f} | "
                f"{t.wall} | {'✓' if t.in_contact else '✗'} |"
            )
        parts = [head, "\n".join(rows)]
        if fit.reasons:
            parts.append("\n".join(f"- {md_escape(r)}" for r in fit.reasons))
        if check_ms is not None and draw_ms is not None:
            what = "redraw incl. building the meshes" if built else "redraw"
            parts.append(
                f"<small>check {check_ms:.1f} ms · {what} {draw_ms:.1f} ms (server side)</small>"
            )
        self.verdict.content = "\n\n".join(parts)

    def show_fit_error(self, message: str) -> None:
        self.verdict.content = f"**⚠ No check:** {md_escape(message)}"

    def set_autofit_message(self, text: str) -> None:
        set_message(self.autofit_message, text)

    def show_envelope(self, env) -> None:
        """The envelope figures beside the paper's (section 6)."""
        paper = env.paper

        def rng(v, digits=1):
            return "–" if v is None else f"{_mm(v[0], digits)}–{_mm(v[1], digits)}"

        def dev(v, ref):
            if v is None:
                return "–"
            if isinstance(ref, tuple):
                return f"{_signed_mm(v[0] - ref[0])} / {_signed_mm(v[1] - ref[1])}"
            return _signed_mm(v - ref)

        rows = [
            "| figure [mm] | studio | paper | Δ |",
            "|---|---|---|---|",
            f"| smallest round pipe | Ø{_mm(env.round_min_diameter)} | "
            f"Ø{_mm(paper['round_min_diameter'], 0)} | "
            f"{dev(env.round_min_diameter, paper['round_min_diameter'])} |",
            f"| smallest duct width | {_mm(env.duct_min_width)} | "
            f"{_mm(paper['duct_min_width'], 0)} | "
            f"{dev(env.duct_min_width, paper['duct_min_width'])} |",
            f"| vertical pipes | Ø{rng(env.vertical_diameter_range)} | "
            f"Ø{rng(paper['vertical_diameter_range'], 0)} | "
            f"{dev(env.vertical_diameter_range, paper['vertical_diameter_range'])} |",
            f"| parallel extension | {rng(env.parallel_extension_range)} | "
            f"{rng(paper['parallel_extension_range'], 0)} | "
            f"{dev(env.parallel_extension_range, paper['parallel_extension_range'])} |",
        ]
        note = (
            "<small>Paper: section 6 (Figs 7, 8). Where the paper's figures contradict each "
            "other (a flat track touches a round wall with its edges; ducts narrower than "
            "round pipes) docs/mechanism.md §4 shows the arithmetic.</small>"
        )
        self.envelope.content = "\n".join(rows) + "\n\n" + note

    def show_envelope_error(self, message: str) -> None:
        self.envelope.content = f"⚠ {md_escape(message)}"
