"""Sessions on a real viser server (port 0), driven by a fake browser over the websocket."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.viewer import tracked_scene as ts
from app.viewer.routing import design_id_from_path, request_path_of, upstream_path
from app.viewer.tracked_gui import MODE_FUNCTION, MODE_PROFILE
from tests.viewer.fake_browser import wait_for


def test_upstream_path_round_trip():
    assert design_id_from_path(upstream_path("abc123")) == "abc123"
    assert design_id_from_path("/design/abc123?x=1") == "abc123"
    assert design_id_from_path("/") is None
    assert design_id_from_path("/design/../etc") is None
    with pytest.raises(ValueError):
        upstream_path("a/b")


def test_session_shows_its_design(viewer, make_design, open_browser):
    design = make_design("Narrow robot", H=0.1)
    _, session = open_browser(design.id)
    assert request_path_of(viewer.server, session.client_id) == upstream_path(design.id)
    assert session.design_id == design.id and session.errors == []

    scene = session.client.scene
    for name in ts.ROBOT_NODES + (ts.NODE_PIPE, ts.NODE_GRID):
        assert scene.get_handle_by_name(name) is not None, name
    assert viewer.server.scene.get_handle_by_name(ts.NODE_ROBOT) is None  # per client only
    studio = session.view
    # the robot is the positioning mechanism (track 1 = the right track), not boxes at ±H/2
    assert {"body", "left_track", "right_track"} <= set(studio.scene.fit.parts)
    assert scene.get_handle_by_name(ts.NODE_TRACK_1) is studio.scene.fit.parts["right_track"]
    assert studio.gui.params["H"].value == pytest.approx(100.0)  # shown in mm
    assert studio.gui.params["gamma"].label == "γ [°]"
    assert "Narrow robot" in studio.gui.title.content


def test_unknown_design_and_no_design(viewer, open_browser):
    _, missing = open_browser("0123456789abcdef")
    assert missing.view is None
    assert "does not exist" in missing._message.content
    _, bare = open_browser(None)
    assert bare.design_id is None and bare.view is None
    assert "No design selected" in bare._message.content


def test_param_edit_is_validated_saved_and_restored(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui

    browser.set_value(gui.params["H"], 150.0)  # mm
    wait_for(lambda: repo.get(design.id).tracked.params.H == pytest.approx(0.15), what="H saved")

    browser.set_value(gui.params["H"], -5.0)  # beyond the box's range: H ≥ 0.1 mm
    wait_for(lambda: gui.params_message.visible, what="the range note")
    assert gui.params_message.content == (
        "⚠ H -5 mm is below the smallest value here, 0.1 mm: set to 0.1 mm."
    )
    assert gui.params["H"].value == pytest.approx(0.1)  # the bound the box keeps, saved
    wait_for(lambda: repo.get(design.id).tracked.params.H == pytest.approx(1e-4), what="H=0.1mm")
    assert session.errors == []

    browser.set_value(gui.params["gamma"], 10.0)  # degrees in the GUI, radians stored
    wait_for(
        lambda: repo.get(design.id).tracked.params.gamma == pytest.approx(math.radians(10.0)),
        what="gamma saved",
    )

    # A reload is a new client: its scene is rebuilt from the stored design.
    browser.close()
    _, again = open_browser(design.id)
    assert again.view.gui.params["H"].value == pytest.approx(0.1)  # the bound kept above
    assert again.view.gui.params["gamma"].value == pytest.approx(10.0)


def test_motion_function_errors_show_inline(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui
    browser.set_value(gui.mode, MODE_FUNCTION)
    wait_for(lambda: gui.function_folder.visible, what="function inputs")
    browser.set_value(gui.torque_texts[0], "0.2*sin(time")
    wait_for(lambda: gui.torque_text_messages[0].visible, what="parse error")
    assert "column 13" in gui.torque_text_messages[0].content
    browser.set_value(gui.torque_texts[0], "0.3*sin(time)")
    wait_for(lambda: not gui.torque_text_messages[0].visible, what="error cleared")
    wait_for(
        lambda: repo.get(design.id).tracked.simulation.torques[0] == "0.3*sin(time)",
        what="expression saved",
    )


def test_run_play_and_disconnect_releases_the_session(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    browser.set_value(studio.gui.t_end, 2.0)
    wait_for(lambda: session.design.tracked.simulation.t_end == 2.0, what="t_end saved")
    browser.click(studio.gui.run)
    wait_for(lambda: studio.runs >= 1, what="a run")
    assert session.errors == [] and studio.result is not None
    assert set(studio.gui.plots) == {"displacement", "velocity", "heading", "torques", "clearance"}
    assert studio.gui.time.max == pytest.approx(2.0)
    y0 = studio.scene.robot.position[1]

    browser.click(studio.gui.play)
    wait_for(lambda: studio.scene.robot.position[1] > y0 + 1e-4, what="the robot to move")
    threads = studio.threads()
    assert threads and all(t.is_alive() for t in threads)

    browser.set_value(studio.gui.time, 1.0)  # scrub: pauses and jumps
    wait_for(lambda: not studio.playback.playing, what="pause on scrub")
    wait_for(lambda: studio.playback.time == pytest.approx(1.0), what="seek")
    expected = studio.trajectory.pose_at(1.0)
    # the clock's time is set before the seek's frame is drawn: wait for the frame
    wait_for(
        lambda: studio.scene.robot.position[1] == pytest.approx(expected.y),
        what="the robot drawn at 1 s",
    )

    browser.close()
    wait_for(lambda: session.client_id not in viewer.sessions(), what="session removed")
    assert session.disposed.wait(5)
    assert session.closed.is_set() and session.view is None and session.design is None
    for t in threads:
        t.join(3)
        assert not t.is_alive(), t.name
    assert viewer.server.get_clients() == {}


def test_profile_run_turns_the_robot(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui
    browser.set_value(gui.mode, MODE_PROFILE)
    # the default robot turning in place hits the Ø250 pipe's wall: keep going past it
    browser.set_value(gui.contact_policy, "Continue and report")
    wait_for(lambda: session.design.tracked.simulation.contacts == "continue", what="policy saved")
    browser.set_value(gui.profile_kind, "turn")
    wait_for(
        lambda: getattr(session.design.tracked.simulation.profile, "kind", None) == "turn",
        what="turn saved",
    )
    wait_for(lambda: "Duration" in gui.profile_duration.content, what="duration shown")
    browser.click(gui.run)
    wait_for(lambda: session.view.runs >= 1, what="a run")
    assert session.errors == []
    traj = session.view.trajectory
    assert traj.beta[-1] == pytest.approx(math.pi / 2)  # TurnProfile default: 90°
    assert session.view.run.contacts and "touches" in gui.summary.content
    session.view.playback.seek(traj.t_end)
    wxyz = np.asarray(session.view.scene.robot.wxyz)
    # heading +90° (towards +x): the robot's local +y points along world +x
    assert np.allclose(np.abs(wxyz), np.abs(ts.heading_wxyz(math.pi / 2)), atol=1e-6)


def test_a_crashing_callback_stays_in_its_session(viewer, make_design, open_browser, monkeypatch):
    design_a, design_b = make_design("A"), make_design("B")
    browser_a, a = open_browser(design_a.id)
    browser_b, b = open_browser(design_b.id)

    def boom() -> None:
        raise RuntimeError("simulated bug")

    monkeypatch.setattr(a.view, "_show_duration", boom)  # an H edit ends by calling it
    browser_a.set_value(a.view.gui.params["H"], 140.0)
    wait_for(lambda: a.errors, what="the error to be reported")
    assert "simulated bug" in a.errors[0]
    wait_for(lambda: a.view.gui.status.visible, what="the error shown in A's GUI")
    assert "simulated bug" in a.view.gui.status.content

    browser_b.set_value(b.view.gui.params["H"], 160.0)
    wait_for(lambda: b.design.tracked.params.H == pytest.approx(0.16), what="B keeps working")
    assert b.errors == [] and not b.view.gui.status.visible

    monkeypatch.undo()  # A itself recovers: its next callback runs normally
    errors = len(a.errors)
    browser_a.set_value(a.view.gui.params["H"], 130.0)
    wait_for(lambda: a.design.tracked.params.H == pytest.approx(0.13), what="A recovers")
    assert len(a.errors) == errors
    assert len(viewer.server.get_clients()) == 2


def test_two_sessions_of_one_design_conflict_and_reload(viewer, repo, make_design, open_browser):
    design = make_design()
    browser_a, a = open_browser(design.id)
    browser_b, b = open_browser(design.id)
    browser_a.set_value(a.view.gui.params["m"], 1.5)
    wait_for(lambda: repo.get(design.id).tracked.params.m == pytest.approx(1.5), what="A saved")
    assert b.view.gui.params["m"].value == pytest.approx(1.1)  # sessions share no GUI state

    browser_b.set_value(b.view.gui.params["m_R"], 4.0)  # based on an old revision
    wait_for(lambda: b.view.gui.params["m"].value == pytest.approx(1.5), what="B reloaded")
    stored = repo.get(design.id).tracked.params
    assert stored.m == pytest.approx(1.5) and stored.m_R == pytest.approx(3.04)
    assert b.view.gui.params["m_R"].value == pytest.approx(3.04)
    assert b.errors == []
    # after the reload B is on the current revision again
    browser_b.set_value(b.view.gui.params["m_R"], 4.0)
    wait_for(lambda: repo.get(design.id).tracked.params.m_R == pytest.approx(4.0), what="B saved")
