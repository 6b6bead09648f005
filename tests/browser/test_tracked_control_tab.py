"""The tracked studio's Control tab in a real browser: heading hold and speed control switched
on against 1 % unequal slip, applied and run; the loops' set-point vs measured plots (the open
loop beside them) and the torque against the motor limit drawn, the saturation said.
Screenshots in test-artifacts/browser/ (look at them)."""

from __future__ import annotations

import re
from typing import Any

import pytest

from tests.browser.conftest import close_webgl_notice, screenshot
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def _input(frame: Any, label: str) -> Any:
    """The input in the GUI row of ``label`` (viser 1.1.1 ties few labels to their input)."""
    row = frame.locator("label").filter(has_text=re.compile(f"^{re.escape(label)}")).first
    return row.locator("xpath=ancestor::div[2]").locator("input").first


def test_control_tab_holds_the_heading_and_plots_the_loops(live, open_studio, artifacts):
    studio = open_studio("Heading hold", timeout_ms=60_000)
    page, frame, session, design = studio.page, studio.frame, studio.session, studio.design
    close_webgl_notice(frame)
    frame.get_by_role("tab", name="Control").click(force=True)
    frame.get_by_text("Closed loop: speed control").first.wait_for()
    screenshot(page, artifacts, "tracked-control-00-tab")
    cg = session.view.gui.control
    for name, label in (
        ("heading_hold", "Heading hold"),
        ("speed_control", "Speed control"),
        ("compare_open_loop", "Compare with the open loop"),
    ):
        _input(frame, label).click()  # each box's own update, before the next click
        wait_for(lambda name=name: cg.flags[name].value, what=f"“{label}” ticked")
    frame.get_by_text("Disturbance").first.click()
    _input(frame, "Disturb the plant").click()
    s2 = _input(frame, "Slip s2 of the plant")
    s2.fill("0.021")
    s2.press("Enter")
    wait_for(lambda: abs(cg.disturb["s2"].value - 0.021) < 1e-12, what="s2 typed")
    frame.get_by_role("button", name="Apply and run").click()
    wait_for(lambda: session.view.control.shown >= 1, timeout=120, what="the run's loops")
    stored = live.request("GET", f"/api/designs/{design['id']}")[1]["tracked"]["simulation"]
    assert stored["controller"]["heading_hold"] and stored["disturbance"]["s2"] == 0.021
    frame.get_by_text(re.compile("within the motor limit")).first.wait_for()
    wait_for(lambda: frame.locator(".uplot").count() >= 4, what="the loops' plots")
    assert session.errors == []
    screenshot(page, artifacts, "tracked-control-01-run")
    frame.locator(".uplot").nth(2).scroll_into_view_if_needed()
    screenshot(page, artifacts, "tracked-control-02-plots")
    frame.locator(".uplot").nth(3).scroll_into_view_if_needed()
    screenshot(page, artifacts, "tracked-control-03-torque")
