"""The rolling studio's Control tab in a real browser: the closed loop switched on (stored
with the design), a short run of the paper's square, the set-point vs measured plots and the
closed/open-loop measures drawn, the run in the scene's playback. Screenshots in test-artifacts/browser/ (look at them)."""

from __future__ import annotations

import re
from typing import Any

import pytest

from tests.browser.conftest import capture_scene, close_webgl_notice, screenshot
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)  # the 3D view left of the GUI panel


def _input(frame: Any, label: str) -> Any:
    """The input in the GUI row of ``label`` (viser 1.1.1 ties few labels to their input)."""
    row = frame.locator("label").filter(has_text=re.compile(f"^{re.escape(label)}$")).first
    return row.locator("xpath=ancestor::div[2]").locator("input").first


def test_control_tab_runs_the_closed_loop_and_plots_it(live, open_studio, artifacts):
    studio = open_studio("Controlled", family="sqr")
    page, frame, session, design = studio.page, studio.frame, studio.session, studio.design
    close_webgl_notice(frame)
    screenshot(page, artifacts, "rolling-control-00-tabs")
    frame.get_by_role("tab", name="Control").click(force=True)
    frame.get_by_text("Closed-loop path following").first.wait_for()
    screenshot(page, artifacts, "rolling-control-00b-tab")
    _input(frame, "Closed loop").click()
    wait_for(
        lambda: (
            live.request("GET", f"/api/designs/{design['id']}")[1]["rolling"]["setup"]["run"][
                "controller"
            ]
            is not None
        ),
        what="the controller stored",
    )
    duration = _input(frame, "Duration [s]")
    duration.fill("24")
    duration.press("Enter")
    wait_for(lambda: session.view.control_panel.duration.value == 24.0, what="the duration")
    frame.get_by_role("button", name="Run closed loop").click()
    wait_for(lambda: session.view.control_panel.result is not None, timeout=120, what="the run")
    frame.locator(".uplot canvas").first.wait_for(state="visible")
    assert session.errors == []
    frame.get_by_text(re.compile("Corner overshoot")).first.wait_for()
    wait_for(lambda: frame.locator(".uplot").count() == 6, what="the six plots")
    screenshot(page, artifacts, "rolling-control-01-square-closed-loop")
    frame.get_by_text("Set-point vs measured").first.scroll_into_view_if_needed()
    frame.locator(".uplot").nth(4).scroll_into_view_if_needed()
    screenshot(page, artifacts, "rolling-control-02-plots")
    # the closed loop's run is in the Runs tab's playback: the robot at the first corner
    assert session.view.run_result.kind == "controlled"
    frame.get_by_role("tab", name="Runs").click(force=True)
    session.call(session.view.playback.seek, 21.0)
    wait_for(lambda: session.view.scene.robot.position[1] > 0.2, what="the robot past the corner")
    session.call(session.view.reset_camera)
    capture_scene(page, frame, artifacts, "rolling-control-03-scene", SCENE_BOX, robot=False)
