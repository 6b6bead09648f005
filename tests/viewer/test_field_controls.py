"""The viewer's controls take their bounds, defaults and units from the core's fields.

The expected bounds are read from the models' JSON schema (``minimum``/``exclusiveMinimum``/
``maximum``/``exclusiveMaximum``, ``default``, the ``unit``) and converted with the factors
written out here, not through the helper under test, so a bound the viewer declares itself
(or a bound changed in the core and not in the viewer) fails.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Annotated, get_args

import pytest
import viser
from pydantic import BaseModel, Field

from app.core.rolling.design import RUN_DEFAULTS, AnalysisSetup, GaitSetup, Leg, RunSetup, Shell
from app.core.tracked.design import DriveSetup, ElbowSetup, SimulationSetup, TrackedDesign
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipes import Pipe
from app.viewer import field_controls as fc
from app.viewer.rolling_gui import RollingGui
from app.viewer.tracked_gui import CONTACT_CHOICES, PROFILE_MODELS, TrackedGui

#: stored unit → (shown unit, factor), by hand
SHOWN = {"m": ("mm", 1000.0), "rad": ("°", 180.0 / math.pi)}
#: the tracked robot's profiles show metres as metres and angles in degrees
PROFILE_SHOWN = {"rad": ("°", 180.0 / math.pi), "rad/s": ("°/s", 180.0 / math.pi)}
PROFILE_SHOWN["rad/s²"] = ("°/s²", 180.0 / math.pi)
LEGS = ("front-left", "front-right", "rear-left", "rear-right")


@pytest.fixture(scope="module")
def server() -> Iterator[viser.ViserServer]:
    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield s
    finally:
        s.stop()


def _schema_field(model: type[BaseModel], name: str) -> dict:
    return model.model_json_schema()["properties"][name]


def _expected(
    model: type[BaseModel], name: str, label: str, shown_units: dict = SHOWN
) -> tuple[float, float, float]:
    """(min, max, default) of the field in the unit its label shows."""
    prop = _schema_field(model, name)
    if "anyOf" in prop:  # an optional number
        prop = {**prop, **next(o for o in prop["anyOf"] if o.get("type") == "number")}
    unit = prop.get("unit", "")
    shown, factor = shown_units.get(unit, (unit, 1.0))
    if shown == "1":
        shown = ""
    if shown:
        assert label.endswith(f"[{shown}]"), (label, shown)
    lo = prop.get("minimum", prop.get("exclusiveMinimum"))
    hi = prop.get("maximum", prop.get("exclusiveMaximum"))
    return (
        None if lo is None else lo * factor,
        None if hi is None else hi * factor,
        None if prop.get("default") is None else prop["default"] * factor,
    )


def _rolling_gui(server: viser.ViserServer, family: str) -> RollingGui:
    gui = RollingGui(server.gui)
    gui.build("Bounds", family, {"sqr-default": ""}, LEGS)
    return gui


@pytest.mark.parametrize("family", ["sqr", "cqr"])
def test_rolling_controls_have_the_core_bounds_and_defaults(server, family):
    gui = _rolling_gui(server, family)
    models = {"analysis": AnalysisSetup, "run": RunSetup, "gait": GaitSetup}
    controls = [(models[part], name, h) for (part, name), h in gui.setup_inputs.items()]
    controls += [(Shell, name, h) for name, h in gui.shell_inputs.items()]
    controls += [(Leg, name, h) for name, h in gui.link_inputs.items()]
    assert len(gui.setup_inputs) == 15 and ("cqr" == family) == ("length" in gui.shell_inputs)
    for model, name, handle in controls:
        lo, hi, default = _expected(model, name, handle.label)
        assert handle.min == pytest.approx(lo), (name, "min")
        assert handle.max == pytest.approx(hi) if hi is not None else handle.max is None, name
        assert handle.value == pytest.approx(default), (name, "default")
    # sliders: the incline and the lid the core's whole range, the joints one turn of it
    assert (gui.gamma.min, gui.gamma.max) == pytest.approx((-45.0, 45.0))
    assert (gui.opening.min, gui.opening.max) == pytest.approx((0.0, 180.0))
    assert gui.opening.value == pytest.approx(_expected(Shell, "open_angle", "[°]")[2])
    for hip, knee in zip(gui.hips, gui.knees, strict=True):
        assert (hip.min, hip.max, knee.min, knee.max) == (-180.0, 180.0, -180.0, 180.0)
        assert hip.value == pytest.approx(30.0) and knee.value == pytest.approx(-60.0)
    assert isinstance(gui.cycles.value, int)


def test_tracked_controls_have_the_core_bounds_and_defaults(server):
    gui = TrackedGui(server.gui)
    gui.build("Bounds")
    checked = 0
    for name, handle in gui.params.items():
        lo, hi, default = _expected(TrackedParams, name, handle.label)
        assert (handle.min, handle.max) == pytest.approx((lo, hi)), name
        assert handle.value == pytest.approx(default), name
        checked += 1
    for kind, inputs in gui.profile_inputs.items():
        model = PROFILE_MODELS[kind]
        for name, handle in inputs.items():
            lo, hi, default = _expected(model, name, handle.label, PROFILE_SHOWN)
            assert (handle.min, handle.max) == pytest.approx((lo, hi)), (kind, name)
            assert handle.value == pytest.approx(default), (kind, name)
            checked += 1
    for name, handle in (("t_end", gui.t_end), ("dt", gui.dt), ("gamma", gui.gamma_input)):
        lo, hi, default = _expected(SimulationSetup, name, handle.label)
        assert (handle.min, handle.max) == pytest.approx((lo, hi)), name
        if default is not None:
            assert handle.value == pytest.approx(default), name
        checked += 1
    assert (gui.gamma_input.min, gui.gamma_input.max) == pytest.approx((-90.0, 90.0))
    setup = SimulationSetup()
    assert [h.value for h in gui.torque_numbers] == pytest.approx(list(setup.torques))
    assert [float(h.value) for h in gui.torque_texts] == pytest.approx(list(setup.torques))
    assert checked == len(TrackedParams.model_fields) + 3 + sum(
        len(m.model_fields) - 1 for m in PROFILE_MODELS.values()
    )
    assert list(CONTACT_CHOICES.values()) == list(
        get_args(SimulationSetup.model_fields["contacts"].annotation)
    )


def test_fit_tab_sliders_lie_in_the_core_bounds_and_start_at_its_defaults(server):
    gui = TrackedGui(server.gui)
    gui.build("Fit bounds")
    fit = gui.fit
    pipe = TrackedDesign().pipe
    assert fit.diameter.value == pytest.approx(pipe.diameter * 1000.0)
    assert fit.bend_radius.value == pytest.approx(ElbowSetup().bend_radius * 1000.0)
    assert fit.rated_fraction.value == pytest.approx(DriveSetup().rated_fraction * 100.0)
    assert fit.inclination.value == pytest.approx(0.0)
    sliders = (
        (fit.diameter, Pipe, "diameter"),
        (fit.width, Pipe, "width"),
        (fit.height, Pipe, "height"),
        (fit.inclination, Pipe, "inclination"),
        (fit.bend_radius, ElbowSetup, "bend_radius"),
        (fit.rated_fraction, DriveSetup, "rated_fraction"),
    )
    for handle, model, name in sliders:
        prop = _schema_field(model, name)
        prop = {**prop, **next((o for o in prop.get("anyOf", []) if "type" in o), {})}
        factor = {"[mm]": 1000.0, "[°]": 180.0 / math.pi, "[%]": 100.0}[handle.label[-4:].strip()]
        lo = prop.get("minimum", prop.get("exclusiveMinimum")) * factor
        hi = prop.get("maximum", prop.get("exclusiveMaximum")) * factor
        assert lo <= handle.min < handle.max <= hi + 1e-9, name
    # the rated share reaches the core's 100 %, the inclination its whole ±90°
    assert fit.rated_fraction.max == pytest.approx(100.0)
    assert (fit.inclination.min, fit.inclination.max) == pytest.approx((-90.0, 90.0))


def test_a_set_up_value_shown_in_a_slider_stays_within_it(server):
    gui = _rolling_gui(server, "sqr")
    assert gui.setup_shown("analysis", "gamma", math.radians(60.0)) == pytest.approx(45.0)
    assert gui.setup_shown("gait", "stride", 0.08) == pytest.approx(80.0)
    assert gui.setup_shown("gait", "cycles", 3.0) == 3


class _Model(BaseModel):
    a: float = Field(0.5, gt=0, le=2, json_schema_extra={"unit": "m", "symbol": "a_1"})
    b: float = Field(0.0, ge=-math.pi, lt=math.pi, json_schema_extra={"unit": "rad"})
    n: int = Field(3, ge=1, le=9, description="How many.")
    free: float = 1.0
    slope: Annotated[float, Field(ge=-1.5, le=1.5)] | None = None  # bounds in the type


def test_field_spec_reads_bounds_default_and_unit():
    a = fc.field_spec(_Model, "a")
    assert (a.lower, a.upper, a.default, a.unit, a.symbol) == (0.0, 2.0, 0.5, "m", "a_1")
    b = fc.field_spec(_Model, "b")
    assert (b.lower, b.upper) == (-math.pi, math.pi)
    free = fc.field_spec(_Model, "free")
    assert (free.lower, free.upper, free.unit, free.symbol) == (None, None, "", "free")
    assert fc.field_spec(_Model, "n").description == "How many."
    slope = fc.field_spec(_Model, "slope")
    assert (slope.lower, slope.upper, slope.default) == (-1.5, 1.5, None)


def test_controls_of_a_field_in_display_units(server):
    gui = server.gui
    a = fc.number_from_field(gui, _Model, "a", fc.Control("A", "mm", 1.0, 1))
    assert (a.label, a.value, a.min, a.max, a.step) == ("A [mm]", 500.0, 0.0, 2000.0, 1.0)
    b = fc.slider_from_field(gui, _Model, "b", fc.Control("B", "°", 1.0), within=(-90.0, 200.0))
    assert (b.label, b.min, b.max, b.value) == ("B [°]", -90.0, 180.0, 0.0)
    n = fc.number_from_field(gui, _Model, "n", fc.Control("N"))
    assert (n.label, n.value, n.min, n.max, n.hint) == ("N", 3, 1, 9, "How many.")
    assert isinstance(n.value, int)
    with pytest.raises(ValueError, match="both bounds"):
        fc.slider_from_field(gui, _Model, "free", fc.Control("F", step=1.0))
    with pytest.raises(ValueError, match="no conversion"):
        fc.number_from_field(gui, _Model, "a", fc.Control("A", "°"))


def test_the_run_kinds_defaults_are_the_cores():
    # the set-up's defaults are a constant run's; every kind has its duration and step
    assert set(RUN_DEFAULTS) == set(RunSetup.model_fields["kind"].annotation.__args__)
    setup = RunSetup()
    assert (setup.t_end, setup.dt) == RUN_DEFAULTS[setup.kind]
    from app.core.rolling.trajectories import RUN_T_END

    assert RUN_T_END == {"constant": 20.0, "square": 80.0, "circle": 30.0, "motors": 20.0}


def test_the_tracks_are_numbered_alike_in_the_hints_and_the_scene(server):
    """Track 1 (centre F, +H/2 on the lateral axis) is the right track wherever it is named:
    the s_1 / s_2 hints (the core's descriptions), the scene's nodes, the View tab."""
    from app.viewer import tracked_scene as ts

    gui = TrackedGui(server.gui)
    gui.build("Tracks")
    assert "right track" in gui.params["s1"].hint and "left track" in gui.params["s2"].hint
    assert ts.NODE_TRACK_1.endswith("right_track") and ts.NODE_TRACK_2.endswith("left_track")


def test_the_viewers_run_kinds_are_the_cores():
    from app.core.rolling.design import RunKind
    from app.viewer import rolling_run as rr
    from app.viewer.rolling_gui import RUN_LABELS

    assert rr.KINDS == get_args(RunKind) == tuple(RUN_LABELS)
