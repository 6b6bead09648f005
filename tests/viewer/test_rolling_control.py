"""The rolling studio's Control tab on a real viser server, driven by a fake browser."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.control.sqr import run_controlled
from app.core.control.sqr_setup import SqrController
from app.core.designs import new_design
from tests.viewer.fake_browser import wait_for


def test_control_tab_stores_the_controller_and_plots_set_point_vs_measured(
    viewer, repo, open_browser
):
    design = repo.create(new_design("sqr", "sqr-default", name="Controlled ball"))
    browser, session = open_browser(design.id)
    panel = session.view.control_panel
    assert panel.tab is not None and not panel.enabled.value
    # a circle of 0.6 m, closed loop on: stored with the design's run set-up
    browser.set_value(panel.path, "Circle")
    browser.set_value(panel.radius, 0.6)
    browser.set_value(panel.enabled, True)
    stored = wait_for(
        lambda: (
            (c := repo.get(design.id).rolling.setup.run.controller) is not None
            and c.radius == 0.6
            and c
        ),
        what="the controller saved",
    )
    assert stored.path == "circle"
    lap = 2 * math.pi * 0.6 / (0.12 * 2.0)
    assert panel.duration.value == pytest.approx(round(lap * 1.1, 1))
    browser.set_value(panel.duration, 8.0)
    wait_for(lambda: panel.duration.value == 8.0, what="the duration")
    browser.click(panel.run)
    wait_for(lambda: panel.result is not None, what="the closed-loop run", timeout=120)
    assert session.errors == []
    assert set(panel.plots) == {"x", "y", "heading", "speed", "commands", "error"}
    # the plots show the core's series: set-point and measured (the encoders' estimate)
    core = run_controlled(design.rolling, stored, t_end=8.0, dt=0.02, gamma_v=0.01, compare=False)
    x_plot = panel.plots["x"].data
    np.testing.assert_allclose(x_plot[1], core.series.x_set, atol=1e-12)
    np.testing.assert_allclose(x_plot[2], core.series.x, atol=1e-12)
    assert "Corner overshoot" in panel.measures.content
    assert f"{core.metrics.path_error_max * 1e3:.1f}" in panel.measures.content
    lim = panel.plots["commands"].data[3]
    assert np.all(lim == stored.motor_limit)
    # the closed loop's run is in the scene's playback (the Runs tab's)
    studio = session.view
    assert studio.loaded == "run" and studio.run_result.kind == "controlled"
    np.testing.assert_allclose(studio.run_result.x, panel.result.trajectory.x)


def test_control_tab_turned_off_stores_no_controller(viewer, repo, open_browser):
    rolling = new_design("sqr", "sqr-default", name="Off").rolling
    data = rolling.model_dump()
    data["setup"]["run"]["controller"] = SqrController().model_dump()
    design = repo.create(
        new_design("sqr", "sqr-default", name="Off").model_copy(
            update={"rolling": type(rolling).model_validate(data)}
        )
    )
    browser, session = open_browser(design.id)
    panel = session.view.control_panel
    assert panel.enabled.value and panel.path.value.startswith("Square")
    assert panel.duration.value == 80.0
    assert panel.heading.visible and not panel.radius.visible
    # a heading that does not parse is refused by the set-up model: the stored one stays
    browser.set_value(panel.heading, "IF(time")
    wait_for(lambda: "⚠" in panel.message.content, what="the refusal")
    assert "heading" in panel.message.content
    wait_for(lambda: panel.heading.value == SqrController().heading, what="the stored heading")
    browser.set_value(panel.heading, "IF(time-10: 0, 0, PI/2)")
    wait_for(
        lambda: repo.get(design.id).rolling.setup.run.controller.heading.startswith("IF(time-10"),
        what="the new heading saved",
    )
    browser.set_value(panel.enabled, False)
    wait_for(
        lambda: repo.get(design.id).rolling.setup.run.controller is None,
        what="the controller removed",
    )


def test_step_response_of_a_loop_plots_the_cores_response_and_its_metrics(
    viewer, repo, open_browser
):
    from app.core.control.sqr_tuning import sqr_step_response
    from app.core.vocabulary import control_loops

    design = repo.create(new_design("sqr", "sqr-default", name="Stepped ball"))
    browser, session = open_browser(design.id)
    panel = session.view.control_panel
    # the loops offered are the vocabulary's SQR loops, by their labels
    sqr_loops = [w for w in control_loops() if w.family == "sqr"]
    assert list(panel.step_loop.options) == [w.label for w in sqr_loops]
    label = next(w.label for w in sqr_loops if w.name == "position_24")
    browser.set_value(panel.step_loop, label)
    browser.set_value(panel.step_size, 5.0)  # mm
    browser.set_value(panel.step_duration, 2.0)
    wait_for(lambda: panel.step_duration.value == 2.0, what="the duration")
    browser.click(panel.step_run)
    wait_for(lambda: panel.step_result is not None, what="the step response", timeout=120)
    assert session.errors == []
    core = sqr_step_response(design.rolling, SqrController(), "position_24", 0.005, t_end=2.0)
    data = panel.step_plots["step"].data
    np.testing.assert_allclose(data[3], core.measured * 1e3, atol=1e-9)  # mm, the plant
    assert np.all(data[1] == 5.0)
    table = panel.step_metrics.content
    assert f"{core.metrics.rise_time:.3g} s" in table and "Overshoot" in table
    assert f"{core.metrics.overshoot:.3g} %" in table
