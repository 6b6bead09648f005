"""The Parameters' Environment folder on a real viser server, driven by a fake
browser: the fluid and the robot's physical inputs give F_w, F_D, W_t1, W_t2 and M_p through
the core's ``apply_environment``; the forces go into the parameters, the inputs into
``tracked.environment``; a reload shows them; a bad input names its field and saves nothing."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from app.core.tracked.environment import Environment
from app.viewer.tracked_env_gui import (
    ENV_INPUTS,
    NO_FLUID,
    environment_error,
    parse_number,
)
from app.viewer.units import Display
from tests.viewer.fake_browser import wait_for

GAMMA = 0.1  # rad: a slope, so that cos γ counts


def _set(browser, handle, value) -> None:
    """Change an input as the browser does and wait until the server holds it."""
    browser.set_value(handle, value)
    wait_for(lambda: handle.value == value, what=f"{handle.label} = {value!r}")


def _apply(browser, studio) -> None:
    before = studio.environment.applied
    browser.click(studio.gui.environment.apply)
    wait_for(lambda: studio.environment.applied > before, what="the environment applied")


# -- pure helpers ---------------------------------------------------------------------------


def test_parse_number_converts_to_si_and_passes_bad_text_on():
    dm3 = Display("dm³", 1e3)
    assert parse_number("", dm3) is None
    assert parse_number("  ", dm3) is None
    assert parse_number("1.9", dm3) == pytest.approx(0.0019)
    assert parse_number("abc", dm3) == "abc"
    with pytest.raises(ValidationError) as info:
        Environment.model_validate({"displaced_volume": parse_number("-2", dm3)})
    text = environment_error(info.value)
    assert text.startswith("Displaced volume V [dm³] = -2 (displaced_volume):")
    assert "greater than or equal to 0" in text


def test_every_input_is_an_environment_field_and_the_default_volume_is_shown():
    assert {spec.field for spec in ENV_INPUTS} <= set(Environment.model_fields)
    volume = next(s for s in ENV_INPUTS if s.field == "displaced_volume")
    assert volume.format(Environment().displaced_volume) == "1.9"  # dm³


# -- the folder in a session ----------------------------------------------------------------


def test_apply_water_sets_the_forces_saves_and_reloads(viewer, repo, make_design, open_browser):
    design = make_design(gamma=GAMMA)
    browser, session = open_browser(design.id)
    studio = session.view
    eg = studio.gui.environment
    params0 = design.tracked.params

    # a design without an environment: no fluid, the model's default volume, nothing else
    assert eg.fluid.value == NO_FLUID
    assert eg.inputs["displaced_volume"].value == "1.9"
    assert eg.inputs["rolling_coefficient"].value == ""
    assert eg.forces.content == ""

    _set(browser, eg.fluid, "water")
    wait_for(lambda: "998.2 kg/m³" in eg.density_note.content, what="the water density shown")
    f, mu_t, L_mm = 0.05, 0.6, 150.0
    _set(browser, eg.inputs["rolling_coefficient"], "0.05")
    _set(browser, eg.inputs["transverse_coefficient"], "0.6")
    _set(browser, eg.inputs["contact_length"], "150")
    revision = repo.get(design.id).revision
    _apply(browser, studio)

    # by hand: buoyancy ρgV, the net load (G − F_w) cos γ split on two tracks, Wong's μ_t W L/4
    G = params0.G
    F_w = 998.2 * 9.81 * 0.0019
    W = (G - F_w) * math.cos(GAMMA)
    W_t = f * W / 2
    M_p = mu_t * W * (L_mm / 1000) / 4
    stored = repo.get(design.id)
    assert stored.revision == revision + 1  # forces and inputs in one save
    p = stored.tracked.params
    assert p.F_w == pytest.approx(F_w, rel=1e-12)
    assert p.W_t1 == pytest.approx(W_t, rel=1e-12)
    assert p.W_t2 == pytest.approx(W_t, rel=1e-12)
    assert p.M_p == pytest.approx(M_p, rel=1e-12)
    assert p.F_D == params0.F_D  # no drag inputs: kept
    assert p.G == G and p.gamma == GAMMA
    env = stored.tracked.environment
    assert env is not None and env.fluid == "water" and env.density is None
    assert env.rolling_coefficient == pytest.approx(f)
    assert env.transverse_coefficient == pytest.approx(mu_t)
    assert env.contact_length == pytest.approx(0.15)
    assert env.displaced_volume == pytest.approx(0.0019)

    # the parameter inputs show the new forces
    inputs = studio.gui.params
    assert inputs["F_w"].value == pytest.approx(F_w, rel=1e-12)
    assert inputs["W_t1"].value == pytest.approx(W_t, rel=1e-12)
    assert inputs["W_t2"].value == pytest.approx(W_t, rel=1e-12)
    assert inputs["M_p"].value == pytest.approx(M_p, rel=1e-12)

    # the note says how each force was set
    note = eg.forces.content
    assert "F\\_w = ρ g V = 998.2·9.81·0.0019" in note
    assert f"= {F_w:.2f} N" in note  # 18.61 N
    assert "μ\\_t W L / 4" in note and "kept from params" in note
    assert not eg.message.visible

    # a reload shows the stored inputs and the same note
    browser2, session2 = open_browser(design.id)
    eg2 = session2.view.gui.environment
    assert eg2.fluid.value == "water"
    assert eg2.inputs["rolling_coefficient"].value == "0.05"
    assert eg2.inputs["transverse_coefficient"].value == "0.6"
    assert eg2.inputs["contact_length"].value == "150"
    assert eg2.inputs["displaced_volume"].value == "1.9"
    assert eg2.inputs["density"].value == ""
    assert eg2.normal_load.value == "net"
    assert eg2.forces.content == note
    assert session2.view.gui.params["M_p"].value == pytest.approx(M_p, rel=1e-12)

    # a force edited by hand afterwards: the note shows both values
    studio2 = session2.view
    _set(browser2, studio2.gui.params["F_w"], 20.0)
    wait_for(
        lambda: repo.get(design.id).tracked.params.F_w == pytest.approx(20.0),
        what="F_w saved",
    )
    wait_for(lambda: "the parameters hold 20.00" in eg2.forces.content, what="the note")
    assert session.errors == [] and session2.errors == []


def test_a_bad_input_names_its_field_and_saves_nothing(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    eg = studio.gui.environment
    _set(browser, eg.fluid, "seawater")
    _set(browser, eg.inputs["displaced_volume"], "-1")
    browser.click(eg.apply)
    wait_for(lambda: eg.message.visible, what="the message")
    assert "Displaced volume" in eg.message.content
    assert "displaced\\_volume" in eg.message.content
    assert "nothing applied" in eg.message.content
    stored = repo.get(design.id)
    assert stored.revision == design.revision
    assert stored.tracked.environment is None
    assert stored.tracked.params == design.tracked.params
    assert studio.gui.params["F_w"].value == pytest.approx(design.tracked.params.F_w)
    assert studio.environment.applied == 0

    # text that is no number is refused by name too; a good value then applies
    _set(browser, eg.inputs["displaced_volume"], "two")
    browser.click(eg.apply)
    wait_for(lambda: "valid number" in eg.message.content, what="the parse message")
    assert "displaced\\_volume" in eg.message.content
    _set(browser, eg.inputs["displaced_volume"], "2")
    _apply(browser, studio)
    assert not eg.message.visible
    p = repo.get(design.id).tracked.params
    assert p.F_w == pytest.approx(1025.0 * 9.81 * 0.002, rel=1e-12)
    assert session.errors == []
