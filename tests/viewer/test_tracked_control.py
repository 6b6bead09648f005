"""The tracked studio's Control tab on a real viser server, driven by a fake browser: the
controller and the disturbance are saved into the design's set-up, the run's loops are
plotted against their set-points and the torques against the motor limit, a bad set-point
names its field and saves nothing, and a step response reports its metrics."""

from __future__ import annotations

import pytest

from app.viewer.tracked_control_panel import LOOPS
from tests.viewer.fake_browser import wait_for


def _set(browser, handle, value) -> None:
    browser.set_value(handle, value)
    wait_for(lambda: handle.value == value, what=f"{handle.label} = {value!r}")


def test_apply_saves_the_controller_and_plots_the_loops(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    cg = studio.gui.control
    assert cg.flags["heading_hold"].value is False and cg.speed.value == "0.1"
    assert cg.numbers["torque_limit"].value == 0.5  # the core's default
    assert cg.disturb["s2"].value == design.tracked.params.s2  # the design's slip

    for name in ("heading_hold", "speed_control", "compare_open_loop"):
        _set(browser, cg.flags[name], True)
    _set(browser, cg.disturbed, True)
    _set(browser, cg.disturb["s2"], 0.021)
    browser.click(cg.apply)
    wait_for(lambda: studio.control.shown >= 1, timeout=60, what="the run's loops shown")

    stored = repo.get(design.id).tracked.simulation
    assert stored.controller.heading_hold and stored.controller.speed_control
    assert stored.disturbance.s2 == pytest.approx(0.021) and stored.disturbance.s1 == pytest.approx(
        0.011
    )
    assert set(cg.plots) == {"speed", "beta", "lateral", "torque"}
    assert [s["label"] for s in cg.plots["beta"].series][1:] == [
        "set-point",
        "measured",
        "open loop",
    ]
    text = cg.summary.content
    assert "within the motor limit" in text and "Open loop on the same plant" in text
    # the closed loop held the axis: the run in the pipe touched nothing
    assert studio.run.contacts == [] and max(abs(x) for x in studio.result.x_C) < 1e-3

    # reconnecting shows the stored controller
    browser2, session2 = open_browser(design.id)
    cg2 = session2.view.gui.control
    assert cg2.flags["heading_hold"].value is True and cg2.disturbed.value is True
    assert cg2.disturb["s2"].value == pytest.approx(0.021)


def test_bad_set_point_names_the_field_and_saves_nothing(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    cg = session.view.gui.control
    revision = repo.get(design.id).revision
    _set(browser, cg.speed, "STEP(time, 0")
    browser.click(cg.apply)
    wait_for(lambda: cg.message.visible, what="the error shown")
    assert "speed" in cg.message.content and "nothing saved" in cg.message.content
    assert repo.get(design.id).revision == revision


def test_step_response_reports_its_metrics(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    panel, cg = session.view.control, session.view.gui.control
    assert LOOPS == ("speed", "heading", "lateral")
    assert cg.step_loop.value == "Heading β"  # the vocabulary's label of the heading loop
    browser.click(cg.step_run)
    wait_for(lambda: panel.steps >= 1, timeout=60, what="the step response")
    assert "Rise time" in cg.metrics.content and "overshoot" in cg.metrics.content
    assert list(cg.step_plots) == ["step"]
