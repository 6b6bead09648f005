"""The *Environment* folder of the tracked studio's Parameters: widgets, parsing
and formatting only.

The fluid (a preset of the core's ``FLUIDS`` or none), an optional density override, the
displaced volume (dm³ shown, m³ stored), the drag inputs (C_d, frontal area in cm², speed),
the rolling coefficient f, the transverse coefficient μ_t, the contact length L (mm) and the
normal load (net/gross); the button *Apply to the parameters* and the note that says how each
force was set. Every number is a text input: empty means "not given" (the core then keeps the
parameter's own value). The forces themselves are the core's ``apply_environment``; what
happens when the button is pressed is ``tracked_env_panel``'s business.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass

import viser
from pydantic import ValidationError

from app.core.tracked.environment import FLUIDS, FORCES, Environment, NormalLoad
from app.core.tracked.params import TrackedParams
from app.viewer.callbacks import same_value
from app.viewer.field_controls import Control, display_of, field_spec, label_of
from app.viewer.markdown import md_escape, set_message
from app.viewer.units import Display

NO_FLUID = "none (F_w, F_D as set)"  # no density: buoyancy and drag keep their params
FLUID_OPTIONS = (NO_FLUID, *FLUIDS)
NORMAL_LOADS = typing.get_args(NormalLoad)


@dataclass(frozen=True)
class EnvInput:
    """One number of the environment: its ``Environment`` field, the label's words and the
    unit shown (None: the field's SI unit; the conversion is ``units.shown_as``'s)."""

    field: str
    words: str
    shown: str | None = None

    @property
    def si_unit(self) -> str:
        return field_spec(Environment, self.field).unit

    @property
    def display(self) -> Display:
        return display_of(Environment, self.field, Control(self.words, self.shown))

    @property
    def label(self) -> str:
        return label_of(Control(self.words, self.shown), self.display)

    def hint(self) -> str:
        text = Environment.model_fields[self.field].description or ""
        if self.si_unit not in ("", "1", self.display.unit):
            text += f" Shown in {self.display.unit}; stored in {self.si_unit}."
        return text + " Empty: not given (the parameter's own value is kept)."

    def format(self, si: float | None) -> str:
        return "" if si is None else f"{self.display.show(si):.6g}"


ENV_INPUTS = (
    EnvInput("density", "Density override"),
    EnvInput("displaced_volume", "Displaced volume V", "dm³"),
    EnvInput("drag_coefficient", "Drag coefficient C_d"),
    EnvInput("frontal_area", "Frontal area A", "cm²"),
    EnvInput("speed", "Speed v"),
    EnvInput("rolling_coefficient", "Rolling coefficient f"),
    EnvInput("transverse_coefficient", "Transverse coefficient μ_t"),
    EnvInput("contact_length", "Contact length L", "mm"),
)
INPUTS_BY_FIELD = {i.field: i for i in ENV_INPUTS}
FIELD_LABELS = {
    **{i.field: i.label for i in ENV_INPUTS},
    "fluid": "Fluid",
    "normal_load": "Normal load",
}


def parse_number(text: str, display: Display) -> float | str | None:
    """SI value of a text input: ``None`` if empty; text the model cannot read is passed on
    as it is, for the model to reject by name."""
    text = text.strip()
    if not text:
        return None
    try:
        return display.store(float(text))
    except ValueError:
        return text


def environment_error(exc: ValidationError) -> str:
    """The first error of an ``Environment`` as "<label> (<field>): <why>"."""
    err = exc.errors(include_url=False)[0]
    loc = [str(p) for p in err.get("loc", ())]
    field = loc[0] if loc else ""
    msg = str(err.get("msg", "invalid value")).removeprefix("Value error, ")
    if field in INPUTS_BY_FIELD:
        i = INPUTS_BY_FIELD[field]
        shown = err.get("input")
        value = f"{i.display.show(shown):.6g}" if isinstance(shown, int | float) else repr(shown)
        unit = f" (bounds in {i.si_unit})" if i.si_unit not in ("", "1", i.display.unit) else ""
        return f"{i.label} = {value} ({field}): {msg}{unit}"
    if field:
        return f"{FIELD_LABELS.get(field, field)} ({field}): {msg}"
    return msg


def _sig(x: float) -> str:
    """Four significant digits, trailing zeros kept: 18.60, 0.05120, 1235."""
    return f"{x:#.4g}".rstrip(".")


def _param_meta(name: str) -> tuple[str, str]:
    info = TrackedParams.model_fields[name]
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    symbol = str(extra.get("symbol", name)).replace("{", "").replace("}", "")
    return symbol, str(extra.get("unit", ""))


def force_lines(params: TrackedParams, computed: TrackedParams, how: dict[str, str]) -> list[str]:
    """One Markdown line per force: how the environment sets it (the core's provenance) and,
    where the parameters hold another value (edited since, or G, γ changed), that value."""
    lines = []
    for name in FORCES:
        symbol, unit = _param_meta(name)
        value, env_value = getattr(params, name), getattr(computed, name)
        text = how.get(name, "")
        if text == "given":
            line = f"{symbol} = {_sig(env_value)} {unit} (given in the environment)"
        elif text.startswith("kept"):
            line = f"{symbol} = {_sig(env_value)} {unit}: {text}"
        else:
            line = f"{symbol} = {text} = {_sig(env_value)} {unit}"
        line = md_escape(line)
        if not same_value(value, env_value):
            line += (
                f" · **the parameters hold {md_escape(_sig(value))} {md_escape(unit)}** "
                "(edited since or inputs changed: Apply to use the environment's)"
            )
        lines.append("- " + line)
    return lines


class EnvironmentGui:
    """The widgets of the Environment folder of one client, with getters/setters in SI."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.gui = gui
        self.inputs: dict[str, viser.GuiTextHandle] = {}

    def build(self) -> None:
        gui = self.gui
        self.folder = gui.add_folder("Environment", expand_by_default=False)
        with self.folder:
            gui.add_markdown(
                "<small>Compute F_w, F_D, W_t1, W_t2 and M_p from the fluid and the robot "
                "(buoyancy ρgV, drag ½ρC_dAv², rolling fN, skid-steer μ_t W L/4). An empty "
                "input is not given: its force keeps the parameter's value.</small>"
            )
            self.fluid = gui.add_dropdown(
                "Fluid",
                FLUID_OPTIONS,
                initial_value=NO_FLUID,
                hint="Fluid preset giving the density; none: no buoyancy or drag is computed "
                "unless a density is given.",
            )
            self.density_note = gui.add_markdown("")
            for spec in ENV_INPUTS:
                self.inputs[spec.field] = gui.add_text(spec.label, "", hint=spec.hint())
            self.normal_load = gui.add_dropdown(
                "Normal load",
                NORMAL_LOADS,
                hint=Environment.model_fields["normal_load"].description,
            )
            self.apply = gui.add_button(
                "Apply to the parameters",
                icon=viser.Icon.CHECK,
                hint="Compute the forces from these inputs and write them into the "
                "parameters above (saved with the inputs).",
            )
            self.message = gui.add_markdown("", visible=False)
            self.forces = gui.add_markdown("")
        self.set_environment(None)

    # -- widgets <-> fields --------------------------------------------------------------

    def set_environment(self, env: Environment | None) -> None:
        """Show a stored environment (``None``: the model's defaults, no fluid)."""
        env = env if env is not None else Environment()
        self.fluid.value = env.fluid if env.fluid is not None else NO_FLUID
        for spec in ENV_INPUTS:
            self.inputs[spec.field].value = spec.format(getattr(env, spec.field))
        self.normal_load.value = env.normal_load
        self.show_density()

    def fields(self) -> dict:
        """The inputs as ``Environment`` fields (SI); unreadable numbers as text."""
        fluid = self.fluid.value
        out: dict = {
            "fluid": None if fluid == NO_FLUID else fluid,
            "normal_load": self.normal_load.value,
        }
        for spec in ENV_INPUTS:
            out[spec.field] = parse_number(self.inputs[spec.field].value, spec.display)
        return out

    def show_density(self) -> None:
        """The density the inputs give: the override, else the fluid preset's."""
        fluid = self.fluid.value
        preset = FLUIDS.get(fluid)
        override = parse_number(self.inputs["density"].value, INPUTS_BY_FIELD["density"].display)
        if isinstance(override, float):
            note = f"ρ = {override:.6g} kg/m³ (override"
            note += f"; {preset.name}: {preset.density:g})" if preset else ")"
        elif preset is not None:
            note = f"ρ = {preset.density:g} kg/m³ · {preset.description}"
        else:
            note = "No fluid: F_w and F_D keep the parameters' values (or give a density)."
        self.density_note.content = f"<small>{md_escape(note)}</small>"

    # -- messages ------------------------------------------------------------------------

    def set_message(self, text: str) -> None:
        set_message(self.message, text)

    def show_forces(self, title: str, lines: list[str]) -> None:
        self.forces.content = f"**{md_escape(title)}**\n\n" + "\n".join(lines) if lines else ""
