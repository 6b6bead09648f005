"""The studio runs in the design's pipe: γ follows the pipe, the spiral's contact is said and
coloured at its sample, hold position holds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.tracked.autofit import autofit
from app.core.tracked.pipes import Pipe
from app.viewer import tracked_fit_scene as fs
from app.viewer.tracked_gui import MODE_FUNCTION, MODE_HOLD
from tests.viewer.fake_browser import wait_for


def test_spiral_contact_is_coloured_at_its_sample(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    assert "γ = 0°" in gui.slope_note.content and "from the pipe" in gui.slope_note.content
    browser.set_value(gui.mode, MODE_FUNCTION)
    browser.set_value(gui.torque_texts[0], "IF(time-1: 0, 0.3, 0.2)")
    browser.set_value(gui.t_end, 3.0)
    wait_for(lambda: session.design.tracked.simulation.t_end == 3.0, what="t_end saved")
    wait_for(
        lambda: session.design.tracked.simulation.torques[0] == "IF(time-1: 0, 0.3, 0.2)",
        what="M_n1 saved",
    )
    browser.click(gui.run)
    wait_for(lambda: studio.runs >= 1, what="a run")
    assert session.errors == []
    first = studio.run.contacts[0]
    assert studio.trajectory.t_end == pytest.approx(first.time)  # stopped there
    assert f"At t = {first.time:.3g} s the" in gui.summary.content
    part = next(p.name for p in studio.fitting.view.parts if p.name == first.part)
    studio.playback.seek(0.0)
    wait_for(lambda: studio.scene.fit.colour_of(part) != fs.RED, what="not red at 0")
    studio.playback.seek(first.time)
    wait_for(lambda: studio.scene.fit.colour_of(part) == fs.RED, what="red at the contact")
    # the rollers take their track's colour
    if part.endswith("_track"):
        assert studio.scene.fit.colour_of(f"{part}_front_roller") == fs.RED


def test_gamma_follows_the_pipe_and_hold_holds(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    vertical = Pipe(diameter=0.25, orientation="vertical")
    joints = autofit(studio.tracked.mechanism, vertical).joints
    with session.lock:
        assert studio.save_tracked(pipe=vertical.model_dump(), joints=joints.model_dump())
    wait_for(lambda: "γ = 90°" in gui.slope_note.content, what="γ from the vertical pipe")
    browser.set_value(gui.mode, MODE_HOLD)
    wait_for(lambda: session.design.tracked.simulation.mode == "hold", what="hold saved")
    browser.click(gui.run)
    wait_for(lambda: studio.runs >= 1, what="a run")
    run = studio.run
    assert run.gamma == pytest.approx(math.pi / 2) and run.traction.motion == "holds"
    assert max(abs(v) for v in run.result.v_s) < 1e-9
    assert "hold the robot in place" in gui.summary.content
    # override: γ = 30°, the pipe drawn tilted to match
    browser.set_value(gui.gamma_override, True)
    browser.set_value(gui.gamma_input, 30.0)
    wait_for(
        lambda: session.design.tracked.simulation.gamma == pytest.approx(math.radians(30)),
        what="γ override saved",
    )
    wait_for(lambda: "overridden" in gui.slope_note.content, what="the note says so")
    browser.click(gui.run)
    wait_for(lambda: studio.runs >= 2 and studio.run.gamma_source == "override", what="re-run")
    # the run's numbers go out first, its pipe and path in a second batch
    wait_for(lambda: studio.scene.pipe.orientation == "inclined", what="the pipe tilted")
    assert studio.scene.pipe.inclination == pytest.approx(math.radians(30))


def test_drive_margins_show_the_force_placement(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    fit = session.view.gui.fit
    browser.set_value(fit.load_case, "vertical_press")
    browser.set_value(fit.placement, "outer_edge")
    wait_for(
        lambda: session.design.tracked.drives.placement == "outer_edge", what="placement saved"
    )
    text = fit.drives_table.content
    P = session.view.tracked.mechanism.total_mass * 9.81  # default payload: the weight
    arm = P * session.view.tracked.mechanism.track_width / 2
    assert (
        f"| outer_edge ◀ worst arm | {arm:.3f} |" in text
        or f"| inner_edge ◀ worst arm | {arm:.3f} |" in text
    )
    assert "| centre | 0.000 |" in text and "paper: arm ≤ 3.6 N·m, ring ≤ 2 N·m" in text
    # the margins table uses the chosen placement: the arm drives hold P·w/2
    margins = {r.name: r for r in session.view.fitting.margins.ratings}
    assert margins["left_arm"].peak == pytest.approx(arm, rel=1e-9)


def test_positioning_trajectory_plays_in_the_scene(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    panel = studio.positioning
    before = {n: tuple(h.position) for n, h in studio.scene.fit.parts.items()}
    browser.click(panel.play)
    wait_for(lambda: panel.result is not None and panel.frames > 0, what="a frame")
    series = panel.result.series
    with session.lock:
        panel.clock.pause()
        panel.show_time(float(series.t[-1]))
    # the left track moved with its drives, the right one did not
    moved = {
        n
        for n, h in studio.scene.fit.parts.items()
        if np.linalg.norm(np.subtract(h.position, before[n])) > 1e-4
    }
    assert "left_track" in moved and "right_track" not in moved
    # the plot's cursor is at the shown sample, the drives coloured by their margin then
    data = panel.plot.data
    k = len(series.t) - 1
    assert data[-1][k] == 1.0 and not np.any(data[-1][:k])
    rated = {r.name: r.rated_torque for r in panel.result.ratings}
    margin = 1 - abs(series.torque[k, 0]) / rated["left_front_ring"]
    assert studio.scene.fit.colour_of("left_front_ring") == fs.margin_colour(margin)
    assert "paper ≤ 3.6" in panel.message.content


def test_one_clock_moves_the_robot_at_a_time(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui, panel = studio.gui, studio.positioning
    browser.click(gui.run)
    wait_for(lambda: studio.runs >= 1, what="a run")
    shown = {n: tuple(h.position) for n, h in studio.scene.fit.parts.items()}
    # the positioning trajectory plays (6 s): the run's playback does not
    browser.click(panel.play)
    wait_for(lambda: panel.frames > 3, what="trajectory frames")
    assert panel.clock.playing and not studio.playback.playing
    # the run's Play: the trajectory's clock pauses, the mechanism is back at the shown joints
    browser.click(gui.play)
    wait_for(lambda: studio.playback.playing, what="the run plays")
    assert not panel.clock.playing
    frames, at = panel.frames, panel.shown_time
    wait_for(lambda: studio.playback.time > 0.3, what="run frames")
    assert panel.frames == frames and panel.shown_time == at
    for name, position in shown.items():
        np.testing.assert_allclose(studio.scene.fit.parts[name].position, position, atol=1e-9)
    # the trajectory again: the run pauses where it was
    browser.click(panel.play)
    wait_for(lambda: panel.clock.playing, what="the trajectory plays again")
    assert not studio.playback.playing
    run_time = studio.playback.time
    wait_for(lambda: panel.frames > frames + 3, what="more trajectory frames")
    assert studio.playback.time == run_time
    # scrubbing the run's time slider takes the robot too
    browser.set_value(gui.playback_panel.time, 1.0)
    wait_for(lambda: studio.playback.time == pytest.approx(1.0), what="the run at 1 s")
    assert not panel.clock.playing
    assert session.errors == []


def test_the_elbow_passage_gives_way_to_the_positioning_trajectory(
    viewer, make_design, open_browser
):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    fitting, panel = studio.fitting, studio.positioning
    browser.set_value(studio.gui.fit.bend_radius, 400.0)
    wait_for(lambda: session.design.tracked.elbow.bend_radius == pytest.approx(0.4), what="saved")
    browser.click(studio.gui.fit.animate)
    wait_for(lambda: studio.scene.elbow_shown and fitting.elbow_clock.playing, what="elbow plays")
    browser.click(panel.play)
    wait_for(lambda: panel.frames > 0, what="trajectory frames")
    assert panel.clock.playing and not fitting.elbow_clock.playing
    assert not studio.scene.elbow_shown and studio.scene.fit.pipe.visible
    # and the elbow again: the trajectory pauses
    browser.click(studio.gui.fit.animate)
    wait_for(lambda: fitting.elbow_clock.playing, what="the elbow plays again")
    assert not panel.clock.playing and studio.scene.elbow_shown
    assert session.errors == []
