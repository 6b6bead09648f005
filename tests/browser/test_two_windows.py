"""Two windows on one design in a real browser: the second window's edit meets the first's
newer save; a dialog offers to re-apply the edit to the stored design (or keep either) and
nothing the user typed is lost."""

from __future__ import annotations

import pytest

from app.viewer import tracked_scene as ts
from app.viewer.conflict_choice import RE_APPLY, TITLE
from tests.browser.conftest import close_webgl_notice, screenshot, viewer_frame, wait_for_scene
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def _open(live, new_page, design_id, windows: int):
    """The ``windows``-th window on the design, once its session answers edits (the panel
    says "Saved" before its build has ended and its widgets are wired)."""
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design_id}")
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    frame.get_by_text("Saved · revision 1").wait_for()
    wait_for(
        lambda: (
            sum(
                s.design_id == design_id and s.built.is_set() and s.view is not None
                for s in live.viewer.sessions().values()
            )
            >= windows
        ),
        what=f"{windows} built sessions",
    )
    close_webgl_notice(frame)
    return page, frame


def _type(frame, label: str, value: str) -> None:
    box = frame.get_by_label(label, exact=True)
    box.fill(value)
    box.press("Tab")


def test_the_second_window_re_applies_its_edit_on_the_first_windows_save(live, new_page, artifacts):
    design = live.create_design("Two windows")
    page_a, frame_a = _open(live, new_page, design["id"], 1)
    page_b, frame_b = _open(live, new_page, design["id"], 2)

    _type(frame_a, "H [mm]", "143")
    frame_a.get_by_text("Saved · revision 2").wait_for()
    _type(frame_b, "m [kg]", "1.5")  # window B still on revision 1

    dialog = frame_b.get_by_text(TITLE)
    dialog.wait_for()
    text = frame_b.get_by_role("dialog").inner_text()
    assert "saved from another window (now revision 2): params.H 120 → 143 mm" in text
    assert "Your change, not saved yet: params.m 1.1 → 1.5" in text
    screenshot(page_b, artifacts, "77-two-windows-choice")

    frame_b.get_by_role("button", name=RE_APPLY).click()
    frame_b.get_by_text("Saved · revision 3").wait_for()
    status, stored = live.request("GET", f"/api/designs/{design['id']}")
    assert status == 200 and stored["revision"] == 3
    params = stored["tracked"]["params"]
    assert params["H"] == pytest.approx(0.143) and params["m"] == pytest.approx(1.5)  # both
    # the widgets are set from the stored design after the save says so (its own message)
    for label, value in (("H [mm]", 143), ("m [kg]", 1.5)):
        box = frame_b.get_by_label(label, exact=True)
        wait_for(
            lambda box=box, value=value: float(box.input_value()) == pytest.approx(value),
            what=f"window B's {label} showing {value}",
        )
    assert frame_b.get_by_text(TITLE).count() == 0
    screenshot(page_b, artifacts, "78-two-windows-re-applied")
