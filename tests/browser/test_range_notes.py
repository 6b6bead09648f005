"""A number typed beyond a slider's range is not reverted silently: the Fit tab says what
was typed, the range, the value kept and the design's own bounds."""

from __future__ import annotations

import math

import pytest

from app.core.tracked.pipes import Pipe
from app.viewer import tracked_scene as ts
from app.viewer.field_controls import display_of, field_spec, shown_range
from app.viewer.tracked_fit_gui import DIAMETER, DIAMETER_RANGE
from tests.browser.conftest import close_webgl_notice, screenshot, viewer_frame, wait_for_scene
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def test_a_diameter_beyond_the_slider_says_why_it_was_not_taken(live, new_page, artifacts):
    design = live.create_design("Range notes")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    session = wait_for(
        lambda: [
            s
            for s in live.viewer.sessions().values()
            if s.design_id == design["id"] and s.built.is_set() and s.view
        ],
        what="the design's session",
    )[-1]
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)

    fit = session.view.gui.fit
    uuid = fit.diameter._impl.uuid
    # the number box beside the slider (the id is the slider's; the box is its sibling)
    box = frame.locator(f"[id='{uuid}']").locator("xpath=..").locator("input:not([type=hidden])")
    box.scroll_into_view_if_needed()
    box.fill("5000")
    box.evaluate("e => e.blur()")  # the box clamps when it loses focus
    largest = DIAMETER_RANGE[1]
    core = shown_range(field_spec(Pipe, "diameter"), display_of(Pipe, "diameter", DIAMETER))
    expected = f"Ø 5000 mm is above the largest value here, {largest:g} mm: set to {largest:g} mm"
    note = frame.get_by_text(expected)
    note.wait_for()
    text = note.inner_text()
    assert core[0] == 0 and core[1] > largest  # the core allows more than the slider shows
    assert text.endswith(f"(the design allows up to {core[1]:g} mm).")
    assert float(box.input_value()) == largest
    wait_for(lambda: fit.diameter.value == largest, what="the clamped value on the server")
    note.scroll_into_view_if_needed()
    screenshot(page, artifacts, "76-fit-range-note")


def _box(frame, handle):
    """The number box of ``handle`` (viser gives the input the handle's id)."""
    return frame.locator(f"input[id='{handle._impl.uuid}']")


def _type_beyond(frame, handle, typed: str) -> None:
    box = _box(frame, handle)
    box.scroll_into_view_if_needed()
    box.fill(typed)
    box.evaluate("e => e.blur()")  # the box clamps when it loses focus


@pytest.mark.parametrize(
    ("tab", "typed", "expected"),
    [
        ("Design", "120", "⚠ γ 120 ° is above the largest value here, 90 °: set to 90 °."),
        (
            "Simulate",
            "5000",
            "⚠ t_end 5000 s is above the largest value here, 3600 s: set to 3600 s.",
        ),
        (
            "Control",
            "0.5",
            "⚠ Sample period 0.5 s is above the largest value here, 0.1 s: set to 0.1 s.",
        ),
    ],
)
def test_a_number_box_of_the_tracked_tabs_says_why_it_kept_the_bound(
    live, new_page, artifacts, tab, typed, expected
):
    """The plain number boxes of the Design, Simulate and Control tabs: a number typed
    beyond the box's range is refused in words in the tab (what was typed, the range, the
    value kept); the tab takes the bound the box keeps, never the number typed."""
    design = live.create_design(f"Range notes {tab}")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    session = wait_for(
        lambda: [
            s
            for s in live.viewer.sessions().values()
            if s.design_id == design["id"] and s.built.is_set() and s.view
        ],
        what="the design's session",
    )[-1]
    gui = session.view.gui
    frame.get_by_role("tab", name=tab).click()
    close_webgl_notice(frame)
    handle, stored = {
        "Design": (gui.params["gamma"], lambda d: d["tracked"]["params"]["gamma"]),
        "Simulate": (gui.t_end, lambda d: d["tracked"]["simulation"]["t_end"]),
        "Control": (gui.control.numbers["period"], None),
    }[tab]
    _type_beyond(frame, handle, typed)
    note = frame.get_by_text(expected)
    note.wait_for()
    bound = float(expected.rsplit("set to ", 1)[1].split()[0])
    assert float(_box(frame, handle).input_value()) == pytest.approx(bound)
    wait_for(lambda: handle.value == pytest.approx(bound), what="the bound on the server")
    if stored is not None:  # the tab saved the bound the box kept, not the number typed
        si = bound * math.pi / 180 if tab == "Design" else bound
        wait_for(
            lambda: (
                stored(live.request("GET", f"/api/designs/{design['id']}")[1]) == pytest.approx(si)
            ),
            what="the bound saved",
        )
    assert note.is_visible()  # still there once the kept value has been taken
    assert session.errors == []
    note.scroll_into_view_if_needed()
    screenshot(page, artifacts, f"77-{tab.lower()}-range-note")
