"""The rolling Control tab's step response in a real browser: the folder opened, a 5 mm step
on motor pair 2/4's position loop run, its plot and metrics table drawn. Screenshots in
test-artifacts/browser/ (look at them)."""

from __future__ import annotations

import re

import pytest

from tests.browser.conftest import close_webgl_notice, screenshot
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser


def test_step_response_is_plotted_with_its_metrics(open_studio, artifacts):
    studio = open_studio("Stepped", family="sqr")
    page, frame, session = studio.page, studio.frame, studio.session
    close_webgl_notice(frame)
    frame.get_by_role("tab", name="Control").click(force=True)
    frame.get_by_text("Closed-loop path following").first.wait_for()
    frame.get_by_text("Step response", exact=True).first.click()
    panel = session.view.control_panel
    with session.lock:  # the dropdown set by the server (its pick is the viewer tests')
        panel.step_loop.value = "Position, motors 2/4"
    frame.get_by_role("button", name="Step response").click()
    wait_for(lambda: panel.step_result is not None, timeout=120, what="the step response")
    assert session.errors == []
    frame.get_by_text(re.compile("Rise time")).first.wait_for()
    plot = frame.locator(".uplot").last
    plot.wait_for(state="visible")
    plot.scroll_into_view_if_needed()
    screenshot(page, artifacts, "rolling-control-step-01-position-24")
    assert panel.step_result.loop == "position_24"
