"""The note a control shows for a number typed beyond its range (no browser: the callback
fed values as the number box sends them, typed then clamped)."""

from __future__ import annotations

import math
from types import SimpleNamespace

from app.core.tracked.design import DriveSetup
from app.core.tracked.pipes import Pipe
from app.viewer.field_controls import Control
from app.viewer.range_notes import explain_range, range_text

MM = Control("Ø", "mm", 1.0, 1)


def test_range_text_names_the_typed_value_the_bound_kept_and_the_core_bounds():
    assert range_text("Ø", 5000, 1000, (80, 1000), (0, 10000), "mm") == (
        "Ø 5000 mm is above the largest value here, 1000 mm: set to 1000 mm "
        "(the design allows up to 10000 mm)."
    )
    assert range_text("share", 0.01, 0.05, (0.05, 1), (0.05, 1), "") == (
        "share 0.01 is below the smallest value here, 0.05: set to 0.05."
    )
    assert range_text("x", -3, -1, (-1, 1), (-2, 2), "°").endswith(
        "(the design allows -2 ° to 2 °)."
    )


def test_the_note_is_shown_for_the_typed_value_and_again_for_the_clamp_that_follows():
    shown: list[str] = []
    handle = SimpleNamespace(value=250.0)
    note = explain_range(handle, Pipe, "diameter", MM, shown.append, (80.0, 1000.0))
    for value in (300.0, 5000.0, 1000.0, 900.0):
        handle.value = value
        note(None)
    typed = "Ø 5000 mm is above the largest value here, 1000 mm: set to 1000 mm"
    assert len(shown) == 2 and shown[0] == shown[1] and shown[0].startswith(typed)
    # a value at the bound reached by the slider itself (no typed value before) says nothing
    handle.value = 1000.0
    note(None)
    assert len(shown) == 2


def test_a_field_whose_control_shows_its_whole_range_gives_no_core_bounds():
    shown: list[str] = []
    handle = SimpleNamespace(value=0.5)
    share = Control("rated share", None, 0.01, 2)
    note = explain_range(handle, DriveSetup, "rated_fraction", share, shown.append)
    handle.value = 7.0
    note(None)
    assert shown and "the design allows" not in shown[0]
    assert shown[0].startswith("rated share 7 is above the largest value here, ")


def test_the_rolling_design_tab_explains_a_hip_angle_typed_beyond_its_slider(
    viewer, repo, open_browser
):
    from app.core.designs import new_design
    from tests.viewer.fake_browser import wait_for

    design = repo.create(new_design("sqr", name="Rolling range"))
    browser, session = open_browser(design.id)
    gui = session.view.gui
    hip = gui.hips[0]
    browser.set_value(hip, 400.0)  # typed: beyond the slider's ±180°
    note = "400 ° is above the largest value here, 180 °: set to 180 °"
    wait_for(lambda: note in gui.design_message.content, what="the range note")
    browser.set_value(hip, 180.0)  # the box's clamp when it loses focus
    wait_for(
        lambda: abs(repo.get(design.id).rolling.legs[0].hip_angle - math.pi) < 1e-9,
        what="the clamp (180°) saved",
    )
    wait_for(lambda: note in gui.design_message.content, what="the note kept after the clamp")
    assert gui.design_message.visible


def test_a_plain_number_box_hands_its_tab_the_bound_never_the_number_typed():
    """``keep_in_range``: the tab's handler sees the values within the box's range as they
    are and, for one typed beyond it, the bound (the box set to it at once, so that a client
    that does not clamp shows what was kept); the note names what was typed."""
    from app.core.tracked.design import SimulationSetup
    from app.viewer.range_notes import keep_in_range

    shown: list[str] = []
    taken: list[float] = []
    handle = SimpleNamespace(value=5.0)
    note = explain_range(handle, SimulationSetup, "t_end", Control("t_end"), shown.append)
    on_update = keep_in_range(lambda _e: taken.append(handle.value), note)
    upper = SimulationSetup.model_json_schema()["properties"]["t_end"]["maximum"]  # the core's
    for value in (8.0, 5000.0, float(upper)):  # typed, typed beyond, the box's clamp
        handle.value = value
        on_update(None)
    assert taken == [8.0, upper, upper] and handle.value == upper
    assert (
        shown
        == [f"t_end 5000 s is above the largest value here, {upper:g} s: set to {upper:g} s."] * 2
    )
    # no handler (the Control tab reads its boxes on Apply): the box is still kept in range
    handle.value = -1.0
    keep_in_range(None, note)(None)
    assert handle.value > 0 and shown[-1].startswith("t_end -1 s is below the smallest value")
