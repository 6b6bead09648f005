"""The rolling quadrupeds' studio on a real viser server, driven by a fake browser."""

from __future__ import annotations

import math

import numpy as np
import pytest
import viser.transforms as tf

from app.core.designs import Design, new_design
from app.core.rolling import analyze
from app.core.rolling.design import RUN_DEFAULTS, LegMass, RollingDesign, RollingSetup
from app.core.rolling.mass import mass_properties
from app.viewer import rolling_run as rr
from app.viewer import rolling_scene as rs
from app.viewer.markdown import md_escape
from app.viewer.rolling_gui import RUN_LABELS
from app.viewer.rolling_studio import RollingStudio
from tests.viewer.fake_browser import wait_for


@pytest.fixture
def make_rolling(repo):
    def make(family: str = "sqr", preset: str | None = None, name: str = "Rolling test") -> Design:
        return repo.create(new_design(family, preset, name=name))

    return make


def _joint_handles(scene: rs.RollingScene) -> np.ndarray:
    return np.array([[np.asarray(h.position) for h in leg] for leg in scene.joints])


def _readout_theta(studio: RollingStudio) -> float:
    text = studio.gui.readout.content
    return float(text.split("θ_mc = ")[1].split("°")[0])


def _wait_saved(repo, design_id: str, revision: int) -> Design:
    return wait_for(
        lambda: (d := repo.get(design_id)).revision >= revision and d, what="the edit saved"
    )


def test_sqr_session_draws_the_core_geometry(viewer, make_rolling, open_browser):
    design = make_rolling("sqr", "sqr-default", name="Ball")
    _, session = open_browser(design.id)
    assert session.errors == []
    studio = session.view
    assert isinstance(studio, RollingStudio)
    scene = session.client.scene
    for name in rs.ROBOT_NODES + (rs.NODE_GRID, rs.NODE_CM_ARM, rs.NODE_CM_LABEL):
        assert scene.get_handle_by_name(name) is not None, name
    assert viewer.server.scene.get_handle_by_name(rs.NODE_ROBOT) is None  # per client only
    # legs at the core's joint positions, the shell at its radius, the CM at eq. 26's point
    d = design.rolling
    assert _joint_handles(studio.scene) == pytest.approx(d.joint_positions())
    assert studio.scene.lower.scale == pytest.approx((0.12, 0.12, 0.12))
    mp = mass_properties(d)
    assert studio.scene.cm.position == pytest.approx(tuple(mp.mc))
    assert studio.scene.robot.position == pytest.approx((0.0, 0.0, 0.12))
    assert "θ_mc = 19.1" in studio.scene.cm_label.text
    # the live readout and the table show the core's analyze of both models
    paper, rigorous = analyze(d, model="paper"), analyze(d, model="rigorous")
    assert _readout_theta(studio) == pytest.approx(math.degrees(rigorous["theta_mc"]), abs=0.006)
    table = studio.gui.analysis.content
    assert f"{rigorous['phi_ddot']:.4g}" in table and f"{paper['phi_ddot']:.4g}" in table
    assert f"{math.degrees(paper['max_slope']):.4g}" in table
    assert "Ball" in studio.gui.title.content and "SQR" in studio.gui.title.content
    assert studio.gui.preset.options == ("sqr-default", "sqr-prototype", "(modified)")
    assert studio.gui.preset.value == "sqr-default"
    assert [h.label for h in studio.gui.hips][0] == "front-left hip [°]"
    assert all(k.disabled for k in studio.gui.knees)  # closed: the knees are folded


def test_hip_slider_saves_and_moves_the_cm_at_once(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    theta0 = _readout_theta(studio)

    browser.set_value(studio.gui.hips[0], 50.0)
    saved = _wait_saved(repo, design.id, 2)
    assert saved.rolling.legs[0].hip_angle == pytest.approx(math.radians(50.0))
    wait_for(lambda: _readout_theta(studio) != theta0, what="θ_mc to change")
    expected = analyze(saved.rolling, model="rigorous")
    assert _readout_theta(studio) == pytest.approx(math.degrees(expected["theta_mc"]), abs=0.006)
    assert _joint_handles(studio.scene) == pytest.approx(saved.rolling.joint_positions())
    assert studio.scene.cm.position == pytest.approx(tuple(mass_properties(saved.rolling).mc))
    wait_for(lambda: "Saved · revision 2" in studio.gui.save_state.content, what="saved state")
    assert studio.gui.preset.value == "(modified)"
    timing = studio.last_timing  # the split the Rolling tab shows (figures: bench/)
    assert timing is not None and 0 < timing.analyze < timing.shown <= timing.total

    browser.set_value(studio.gui.all_hips, -20.0)
    saved = _wait_saved(repo, design.id, 3)
    assert [leg.hip_angle for leg in saved.rolling.legs] == pytest.approx([math.radians(-20)] * 4)
    wait_for(lambda: studio.gui.hips[3].value == -20.0, what="every hip slider to follow")
    assert session.errors == []

    browser.close()  # a reload rebuilds the scene from the stored design
    _, again = open_browser(design.id)
    assert again.view.gui.hips[1].value == pytest.approx(-20.0)
    assert _joint_handles(again.view.scene) == pytest.approx(saved.rolling.joint_positions())


def test_rejected_edits_show_inline_and_keep_the_design(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    gui = session.view.gui

    browser.set_value(gui.shell_inputs["R2"], 130.0)  # mm; R2 ≥ R1 = 120 mm
    wait_for(lambda: gui.design_message.visible, what="the validation message")
    assert "R2" in gui.design_message.content and "smaller than R1" in gui.design_message.content
    assert gui.shell_inputs["R2"].value == pytest.approx(117.0)  # reverted
    assert repo.get(design.id).revision == 1

    browser.set_value(gui.link_inputs["l1"], 110.0)  # closed legs would leave the shell
    wait_for(lambda: "outside" in gui.design_message.content, what="the shell message")
    assert "(front-left): the knee" in gui.design_message.content
    assert gui.link_inputs["l1"].value == pytest.approx(70.0)
    assert repo.get(design.id).revision == 1

    browser.set_value(gui.link_inputs["m_end"], 0.08)  # a good edit clears the message
    saved = _wait_saved(repo, design.id, 2)
    assert [leg.m_end for leg in saved.rolling.legs] == pytest.approx([0.08] * 4)
    wait_for(lambda: not gui.design_message.visible, what="the message cleared")
    assert session.errors == []


def test_open_and_close_the_shell(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.set_value(gui.state, "open")
    saved = _wait_saved(repo, design.id, 2)
    assert saved.rolling.state == "open"
    wait_for(lambda: not gui.knees[0].disabled, what="knees enabled")
    lid = tf.SO3(np.asarray(studio.scene.hinge.wxyz)).as_matrix()
    assert lid == pytest.approx(tf.SO3.from_y_radians(-math.radians(60)).as_matrix(), abs=1e-9)
    assert _joint_handles(studio.scene) == pytest.approx(saved.rolling.joint_positions())
    assert (
        "figures of the robot closed" in gui.analysis_note.content
    )  # analysis of the closed robot

    browser.set_value(gui.knees[0], -90.0)
    saved = _wait_saved(repo, design.id, 3)
    wait_for(
        lambda: np.allclose(_joint_handles(studio.scene), saved.rolling.joint_positions()),
        what="the foot to move",
    )
    browser.set_value(gui.opening, 90.0)
    saved = _wait_saved(repo, design.id, 4)
    assert saved.rolling.shell.open_angle == pytest.approx(math.pi / 2)
    browser.set_value(gui.state, "closed")
    saved = _wait_saved(repo, design.id, 5)
    assert saved.rolling.state == "closed"
    wait_for(lambda: gui.knees[0].disabled, what="knees folded")
    assert np.asarray(studio.scene.hinge.wxyz) == pytest.approx((1.0, 0.0, 0.0, 0.0))
    assert session.errors == []


def test_incline_and_friction_update_both_models(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    gui = session.view.gui
    browser.set_value(gui.gamma, 10.0)
    browser.set_value(gui.T_c, 0.01)
    gamma = math.radians(10.0)
    expected = [
        analyze(design.rolling, model=m, gamma=gamma, T_c=0.01) for m in ("paper", "rigorous")
    ]
    wait_for(
        lambda: f"{expected[1]['phi_ddot']:.4g}" in gui.analysis.content,
        what="the table to show the incline",
    )
    assert f"{expected[0]['phi_ddot']:.4g}" in gui.analysis.content
    assert f"{math.degrees(expected[1]['max_slope']):.4g}" in gui.analysis.content
    assert "analyze (both models)" in gui.timing.content


def test_constant_run_plays_traces_and_stops_on_disconnect(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.set_value(gui.t_end, 5.0)
    wait_for(lambda: gui.t_end.value == 5.0, what="t_end")
    browser.click(gui.run)
    wait_for(lambda: studio.jobs >= 1, what="the run")
    assert session.errors == [] and studio.run_result is not None
    assert set(gui.run_plots) == {"path", "speed", "heading", "spin", "torques"}
    assert gui.run_playback.time.max == pytest.approx(5.0)
    r = studio.run_result
    assert r.kind == "constant" and r.x[-1] > 0.5
    assert "ω·R1" in gui.run_summary.content
    assert session.client.scene.get_handle_by_name(rs.NODE_PATH) is not None

    browser.click(gui.run_playback.play)
    wait_for(lambda: studio.scene.robot.position[0] > 0.05, what="the robot to roll forward")
    wait_for(lambda: studio.scene._trace is not None, what="the traced path")
    threads = studio.threads()
    assert threads and all(t.is_alive() for t in threads)

    browser.set_value(gui.run_playback.time, 2.5)  # scrub: pauses and jumps
    wait_for(lambda: not studio.playback.playing, what="pause on scrub")
    wait_for(lambda: studio.playback.time == pytest.approx(2.5), what="seek")
    # the clock's time is set before the seek's frame is drawn: wait for the frame
    wait_for(
        lambda: studio.scene.robot.position[0] == pytest.approx(np.interp(2.5, r.t, r.x)),
        what="the robot drawn at 2.5 s",
    )
    # the drawn legs' mass centre is the core's: each leg's rotation maps the design's CM
    # onto the run's com (the planar model turns the legs' assembly as one)
    i = int(np.searchsorted(r.t, 2.5))
    for q in r.leg_wxyz[i]:
        legs = tf.SO3(np.asarray(q))
        assert legs.apply(mass_properties(design.rolling).mc) == pytest.approx(r.com[i], abs=1e-12)

    browser.close()
    wait_for(lambda: session.client_id not in viewer.sessions(), what="session removed")
    assert session.disposed.wait(5)
    for t in threads:
        t.join(3)
        assert not t.is_alive(), t.name


def test_square_path_run_draws_the_square(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.set_value(gui.run_kind, RUN_LABELS[rr.KIND_SQUARE])
    wait_for(lambda: gui.square_folder.visible and gui.t_end.value == 80.0, what="square inputs")
    browser.click(gui.run)
    wait_for(lambda: studio.jobs >= 1, timeout=30, what="the square run")
    assert session.errors == []
    r = studio.run_result
    assert r.kind == "square" and r.t_end == pytest.approx(80.0)
    corners = r.extras["summary"]["corners"]
    assert len(corners) == 4
    side = math.hypot(corners[1][0] - corners[0][0], corners[1][1] - corners[0][1])
    assert side > 1.0  # a square of metres, closing on itself
    assert math.hypot(corners[3][0], corners[3][1]) < 0.1 * side
    studio.playback.seek(30.0)
    wait_for(lambda: all(end.visible for end in studio.scene.arm_ends), what="the rig's arms")
    assert studio.scene.legs.visible  # and the four legs, each turned by its motor
    assert studio.scene.robot.position[:2] == pytest.approx(
        (np.interp(30.0, r.t, r.x), np.interp(30.0, r.t, r.y))
    )
    assert "Corners" in gui.run_summary.content


def test_motor_function_editor_shows_errors_inline(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.set_value(gui.run_kind, RUN_LABELS[rr.KIND_FUNCTIONS])
    wait_for(lambda: gui.functions_folder.visible, what="the function editor")
    browser.set_value(gui.function_texts[1], "IF(time-5: 1, 1, 0")
    wait_for(lambda: "^" in gui.function_messages[1].content, what="the parse error")
    assert "column" in gui.function_messages[1].content and "^" in gui.function_messages[1].content
    browser.click(gui.run)
    wait_for(lambda: "fix motor 2" in gui.run_message.content, what="the run refused")
    assert studio.jobs == 0

    for i, text in enumerate(("1", "1", "-1", "-1")):  # straight along +x... at √2 R1
        browser.set_value(gui.function_texts[i], text)
    browser.set_value(gui.t_end, 4.0)
    wait_for(lambda: not gui.function_messages[1].visible, what="the error cleared")
    wait_for(lambda: gui.t_end.value == 4.0, what="t_end")
    browser.click(gui.run)
    wait_for(lambda: studio.jobs >= 1, what="the run")
    assert session.errors == [] and studio.run_result.kind == "functions"
    assert studio.run_result.speed[-1] > 0.05

    browser.click(gui.load_square)
    wait_for(lambda: gui.function_texts[0].value == rr.PAPER_SQUARE_MOTORS[0], what="paper laws")
    # the paper's stray ')' is reported, not an error
    assert "unbalanced" in gui.function_messages[0].content


def test_circular_run_tilts_the_legs(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.set_value(gui.run_kind, RUN_LABELS[rr.KIND_CIRCLE])
    wait_for(lambda: gui.circle_folder.visible, what="circle inputs")
    browser.set_value(gui.tilt, "8.3°")
    browser.set_value(gui.t_end, 8.0)
    wait_for(lambda: gui.t_end.value == 8.0 and gui.tilt.value == "8.3°", what="inputs")
    browser.click(gui.run)
    wait_for(lambda: studio.jobs >= 1, what="the circle run")
    assert session.errors == []
    r = studio.run_result
    assert r.extras["summary"]["lam"] == pytest.approx(math.radians(8.3))
    mc = mass_properties(design.rolling).mc
    for i in (0, len(r.t) // 2, len(r.t) - 1):
        for q in r.leg_wxyz[i]:  # one rigid pendulum in the core's circle model
            assert tf.SO3(np.asarray(q)).apply(mc) == pytest.approx(r.com[i], abs=1e-9)
    assert abs(r.heading[-1] - r.heading[0]) > 0.3  # it turns


def test_gait_animates_with_its_support_polygon(viewer, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui
    browser.click(gui.walk)
    wait_for(lambda: studio.jobs >= 1, what="the gait")
    assert session.errors == []
    w = studio.walk_result
    assert w.min_margin > 0 and "statically stable" in gui.walk_summary.content
    assert set(gui.walk_plots) == {"margin", "body"}
    browser.click(gui.walk_playback.play)
    wait_for(lambda: studio.scene.robot.position[0] > 0.02, what="the body to walk forward")
    assert studio.scene._support is not None and studio.scene._support.visible
    assert "margin" in gui.walk_margin_now.content
    studio.playback.pause()
    studio.playback.seek(1.7)
    i = int(np.searchsorted(w.t, 1.7))
    feet = np.array([np.asarray(leg[2].position) for leg in studio.scene.joints])
    body = np.asarray(studio.scene.robot.position)
    assert (feet + body)[:, 0] == pytest.approx(w.feet[i, :, 0], abs=2e-3)

    browser.set_value(gui.hips[0], 35.0)  # a design edit leaves the gait
    wait_for(lambda: studio.walk_result is None, what="the gait dropped")
    wait_for(lambda: studio.scene.robot.position[0] == 0.0, what="the design pose again")
    assert not studio.scene.cm_ground.visible


def test_cqr_and_prototype_designs(viewer, make_rolling, open_browser):
    cqr = make_rolling("cqr", "cqr-default")
    _, session = open_browser(cqr.id)
    studio = session.view
    assert session.errors == [] and "CQR" in studio.gui.title.content
    assert studio.scene.lower.scale == pytest.approx((0.12, 0.2, 0.12))
    assert studio.gui.run_kind.options == (RUN_LABELS[rr.KIND_CONSTANT],)  # straight only
    assert "length" in studio.gui.shell_inputs

    proto = make_rolling("sqr", "sqr-prototype")
    browser, session = open_browser(proto.id)
    studio = session.view
    assert session.errors == [] and studio.gui.preset.value == "sqr-prototype"
    assert _joint_handles(studio.scene) == pytest.approx(proto.rolling.joint_positions())
    assert studio.gui.hips[0].label == "pendulum-1 hip [°]"
    browser.click(studio.gui.walk)  # pendulums cannot walk: said inline
    wait_for(lambda: studio.jobs >= 1, what="the gait attempt")
    assert "two-link legs" in studio.gui.walk_message.content
    assert session.errors == []

    browser.set_value(studio.gui.preset, "sqr-default")  # a preset replaces the design
    wait_for(lambda: session.design.rolling.legs[0].name == "front-left", what="the preset")
    wait_for(lambda: studio.gui.hips[0].label == "front-left hip [°]", what="the labels")
    assert studio.scene.lower.scale == pytest.approx((0.12, 0.12, 0.12))
    assert _joint_handles(studio.scene) == pytest.approx(rr.preset("sqr-default").joint_positions())


def test_leg_mass_design_draws_mass_points(viewer, repo, open_browser):
    masses = [LegMass(mass=0.15, position=(0.02, y, -0.06)) for y in (0.04, -0.04, 0.03, -0.03)]
    rolling = RollingDesign(family="sqr", leg_masses=masses)
    design = repo.create(Design(name="Masses", family="sqr", rolling=rolling))
    _, session = open_browser(design.id)
    studio = session.view
    assert session.errors == []
    assert not studio.gui.legs_folder.visible and studio.gui.masses_note.visible
    points = np.array([np.asarray(s[0].position) for s in studio.scene.joints])
    assert points == pytest.approx(np.array([m.position for m in masses]))
    assert studio.scene.cm.position == pytest.approx(tuple(mass_properties(rolling).mc))


def test_a_crashing_callback_stays_in_its_session(viewer, make_rolling, open_browser, monkeypatch):
    a_design, b_design = make_rolling(name="A"), make_rolling(name="B")
    browser_a, a = open_browser(a_design.id)
    browser_b, b = open_browser(b_design.id)

    def boom() -> None:
        raise RuntimeError("simulated bug")

    monkeypatch.setattr(a.view.scene, "show_design", boom)
    browser_a.set_value(a.view.gui.hips[0], 45.0)
    wait_for(lambda: a.errors, what="the error to be reported")
    assert "simulated bug" in a.errors[0]
    wait_for(lambda: a.view.gui.status.visible, what="the error in A's GUI")

    browser_b.set_value(b.view.gui.hips[0], 45.0)
    wait_for(
        lambda: b.view.scene.joints[0][1].position[0] != pytest.approx(0.03 + 0.07 * 0.5),
        what="B keeps working",
    )
    wait_for(lambda: _readout_theta(b.view) != pytest.approx(19.11, abs=0.01), what="B's θ_mc")
    assert b.errors == [] and not b.view.gui.status.visible
    monkeypatch.undo()
    browser_a.set_value(a.view.gui.hips[0], 20.0)
    wait_for(
        lambda: a.design.rolling.legs[0].hip_angle == pytest.approx(math.radians(20)),
        what="A recovers",
    )


def test_two_sessions_of_one_design_conflict_and_reload(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser_a, a = open_browser(design.id)
    browser_b, b = open_browser(design.id)
    browser_a.set_value(a.view.gui.hips[0], 40.0)
    _wait_saved(repo, design.id, 2)
    assert b.view.gui.hips[0].value == pytest.approx(30.0)  # no shared GUI state

    browser_b.set_value(b.view.gui.hips[1], 10.0)  # based on revision 1
    wait_for(lambda: b.view.gui.hips[0].value == pytest.approx(40.0), what="B reloaded")
    stored = repo.get(design.id).rolling
    assert stored.legs[1].hip_angle == pytest.approx(math.radians(30.0))  # B's change dropped
    assert b.view.gui.hips[1].value == pytest.approx(30.0)
    assert b.errors == []
    browser_b.set_value(b.view.gui.hips[1], 10.0)  # now on the current revision
    saved = _wait_saved(repo, design.id, 3)
    assert saved.rolling.legs[1].hip_angle == pytest.approx(math.radians(10.0))


def test_run_geometry_helpers():
    v, f = rs.unit_hemisphere(16, 4)
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0) and v[:, 2].max() <= 1e-7
    assert f.max() < len(v)
    v, f = rs.unit_hemicylinder(8)
    assert np.allclose(np.hypot(v[:-2, 0], v[:-2, 2]), 1.0) and v[:, 2].max() <= 1e-7
    for d in ((0, 0, 1), (1, 0, 0), (0.3, -0.2, -0.9), (0, 0, -1)):
        d = np.asarray(d, float)
        q = rs.rotation_z_to(d)
        assert tf.SO3(q).apply(np.array([0.0, 0.0, 1.0])) == pytest.approx(d / np.linalg.norm(d))
    assert rr.check_expression("IF(time-1: 1, 2").column is not None
    assert rr.check_expression("").ok is False
    with pytest.raises(ValueError, match="kind"):  # the run set-up refuses an unknown kind
        rr.RunRequest(kind="zigzag")
    with pytest.raises(rr.RunError) as info:
        rr.run(
            rr.preset("sqr-default"),
            rr.RunRequest(kind=rr.KIND_FUNCTIONS, functions=("1", "1", "1", "(")),
            timeout_s=5,
            max_samples=10_000,
        )
    assert info.value.loc == ("functions", 3)


class _HandTimer:
    """A save timer the test fires itself (no clock): ``SaveThrottle.timer_factory``."""

    made: list[_HandTimer] = []

    def __init__(self, delay_s: float, fn) -> None:
        self.delay_s, self.fn, self.cancelled = delay_s, fn, False
        self.daemon, self.name = True, ""
        _HandTimer.made.append(self)

    def start(self) -> None:
        pass

    def cancel(self) -> None:
        self.cancelled = True

    def fire(self) -> None:
        if not self.cancelled:
            self.fn()


def test_a_slider_drag_is_shown_at_once_and_saved_coalesced(
    viewer, repo, make_rolling, open_browser
):
    """20 hip-slider edits: each is shown at once (a new timing split, the joints drawn),
    one save stores the last of them; edits still pending when the tab closes are saved
    then. The latency figures are bench/bench_viewer_rolling.py's."""
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    _HandTimer.made = []
    studio.saver.timer_factory = _HandTimer
    for angle in range(31, 51):
        before = studio.last_timing
        browser.set_value(studio.gui.hips[2], float(angle))
        wait_for(
            lambda b=before: studio.last_timing is not b and studio.last_timing,
            what="the edit to be shown",
        )
        shown = studio.rolling.joint_positions()
        assert _joint_handles(studio.scene) == pytest.approx(shown)  # redrawn at once
        assert studio.rolling.legs[2].hip_angle == pytest.approx(math.radians(angle))
    assert len(_HandTimer.made) == 1  # one save for the whole drag, not yet due
    assert repo.get(design.id).revision == 1 and studio.saver.pending
    assert "Saving" in studio.gui.save_state.content
    _HandTimer.made[0].fire()  # the timer's save: on the session lock, the last value
    saved = _wait_saved(repo, design.id, 2)
    assert saved.rolling.legs[2].hip_angle == pytest.approx(math.radians(50.0))
    assert saved.rolling == studio.rolling and studio.saves == 1
    wait_for(lambda: "Saved · revision 2" in studio.gui.save_state.content, what="saved state")
    assert studio.last_timing.save > 0

    # a slider moved and back: the save finds nothing to store
    browser.set_value(studio.gui.hips[2], 45.0)
    wait_for(lambda: len(_HandTimer.made) == 2, what="the next save scheduled")
    browser.set_value(studio.gui.hips[2], 50.0)
    wait_for(lambda: studio.rolling == saved.rolling, what="the slider back")
    _HandTimer.made[1].fire()
    wait_for(lambda: not studio.saver.pending, what="the save done")
    assert repo.get(design.id).revision == 2

    # edits pending when the tab closes are saved by the session's closer
    for angle in (20.0, 21.0, 22.0):
        browser.set_value(studio.gui.hips[0], angle)
    browser.set_value(studio.gui.gamma, 5.0)  # a set-up edit, same throttle
    wait_for(
        lambda: (
            studio.rolling.setup.analysis.gamma == pytest.approx(math.radians(5.0))
            and studio.rolling.legs[0].hip_angle == pytest.approx(math.radians(22.0))
        ),
        what="the last edits shown",
    )
    assert repo.get(design.id).revision == 2  # the third timer never fires
    browser.close()
    assert session.disposed.wait(10)
    stored = repo.get(design.id)
    assert stored.revision == 3
    assert stored.rolling.legs[0].hip_angle == pytest.approx(math.radians(22.0))
    assert stored.rolling.setup.analysis.gamma == pytest.approx(math.radians(5.0))
    assert session.errors == []


def test_setup_edits_are_saved_and_restored_on_reload(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    g = studio.gui
    # Rolling tab
    browser.set_value(g.gamma, 10.0)
    browser.set_value(g.T_c, 0.002)
    browser.set_value(g.gamma_v, 0.001)
    browser.set_value(g.omega, 1.5)
    # Runs tab: speed (custom), tilt, drive, the motor functions, t_end, dt, friction
    browser.set_value(g.motor_speed, 3.5)
    wait_for(lambda: g.speed_choice.value == "custom", what="custom speed")
    browser.set_value(g.tilt, "8.3°")
    browser.set_value(g.drive, 1.5)
    browser.set_value(g.run_kind, RUN_LABELS[rr.KIND_FUNCTIONS])
    wait_for(lambda: studio.rolling.setup.run.kind == "functions", what="the run kind")
    assert g.t_end.value == RUN_DEFAULTS["functions"].t_end  # the kind's (the core's)
    functions = ("2*sin(time)", "1", "STEP(time, 0, 0, 2, 1)", "-1")
    for handle, text in zip(g.function_texts, functions, strict=True):
        browser.set_value(handle, text)
    wait_for(lambda: studio.rolling.setup.run.functions == functions, what="the functions")
    browser.set_value(g.function_texts[3], "IF(time-1: 1, 2")  # does not parse: not stored
    browser.set_value(g.t_end, 12.0)
    browser.set_value(g.dt, 0.04)
    browser.set_value(g.run_T_c, 0.001)
    browser.set_value(g.run_gamma_v, 0.02)
    # Walk tab
    browser.set_value(g.walk_state, "closed")
    browser.set_value(g.stride, 80.0)  # mm
    browser.set_value(g.step_height, 25.0)
    browser.set_value(g.t_shift, 0.4)
    browser.set_value(g.t_swing, 0.7)
    browser.set_value(g.cycles, 3)

    rad = math.radians
    expected = {
        "analysis": {"gamma": rad(10.0), "T_c": 0.002, "gamma_v": 0.001, "omega": 1.5},
        "run": {
            "kind": "functions",
            "omega": 3.5,
            "lam": rad(8.3),
            "drive": 1.5,
            "functions": functions,
            "t_end": 12.0,
            "dt": 0.04,
            "T_c": 0.001,
            "gamma_v": 0.02,
        },
        "gait": {
            "state": "closed",
            "stride": 0.08,
            "step_height": 0.025,
            "t_shift": 0.4,
            "t_swing": 0.7,
            "cycles": 3,
        },
    }

    def stored_setup():
        return repo.get(design.id).rolling.setup.model_dump()

    def matches(setup: dict) -> bool:
        return all(
            setup[part][k] == (pytest.approx(v) if isinstance(v, float) else v)
            for part, fields in expected.items()
            for k, v in fields.items()
        )

    wait_for(lambda: matches(stored_setup()), what="the set-up saved")
    wait_for(lambda: not studio.saver.pending, what="no save pending")
    assert session.errors == []
    assert "^" in g.function_messages[3].content  # the bad text's error stays inline
    revision = repo.get(design.id).revision
    assert 2 <= revision < 2 + 21  # fewer revisions than edits is the throttle's business

    # the analysis uses the stored incline and friction
    a = expected["analysis"]
    rigorous = analyze(design.rolling, model="rigorous", **a)
    browser.close()  # reload: a new client shows the stored set-up
    _, again = open_browser(design.id)
    g2 = again.view.gui
    assert again.errors == []
    assert g2.gamma.value == pytest.approx(10.0)
    assert (g2.T_c.value, g2.gamma_v.value, g2.omega.value) == pytest.approx((0.002, 0.001, 1.5))
    assert f"{rigorous['phi_ddot']:.4g}" in g2.analysis.content
    assert g2.run_kind.value == RUN_LABELS[rr.KIND_FUNCTIONS] and g2.functions_folder.visible
    assert not g2.constant_folder.visible
    assert g2.motor_speed.value == pytest.approx(3.5) and g2.speed_choice.value == "custom"
    assert g2.tilt.value == "8.3°" and g2.drive.value == pytest.approx(1.5)
    assert tuple(h.value for h in g2.function_texts) == functions
    assert (g2.t_end.value, g2.dt.value) == pytest.approx((12.0, 0.04))
    assert (g2.run_T_c.value, g2.run_gamma_v.value) == pytest.approx((0.001, 0.02))
    assert g2.walk_state.value == "closed"
    assert (g2.stride.value, g2.step_height.value) == pytest.approx((80.0, 25.0))
    assert (g2.t_shift.value, g2.t_swing.value, g2.cycles.value) == pytest.approx((0.4, 0.7, 3))
    assert again.view.gui.preset.value == "sqr-default"  # the set-up is not the robot
    assert again.design.revision == revision  # showing it saved nothing


def test_a_stored_level_speed_shows_its_level(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    g = session.view.gui
    browser.set_value(g.speed_choice, "fast")
    wait_for(lambda: g.motor_speed.value == pytest.approx(4.0), what="the level's speed")
    saved = wait_for(
        lambda: (d := repo.get(design.id)).rolling.setup.run.omega == 4.0 and d, what="saved"
    )
    browser.close()
    _, again = open_browser(design.id)
    assert again.view.gui.speed_choice.value == "fast"
    assert again.view.gui.motor_speed.value == pytest.approx(4.0)
    assert saved.rolling.setup.run.kind == "constant"


def test_bad_setup_values_are_refused_naming_the_field(viewer, repo, make_rolling, open_browser):
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    g = studio.gui
    cases = (  # widget, bad value, tab, field named, value shown again
        (g.t_end, -1.0, "run", "setup.run.t_end", 20.0),
        (g.dt, 50.0, "run", "setup.run.dt", 0.02),
        (g.gamma, 60.0, "analysis", "setup.analysis.gamma", 0.0),
        (g.T_c, -0.5, "analysis", "setup.analysis.T_c", 0.0),
        (g.cycles, 0, "gait", "setup.gait.cycles", 2),
        (g.stride, 0.0, "gait", "setup.gait.stride", 60.0),
    )
    for handle, bad, part, field, kept in cases:
        message = g.setup_messages[part]
        browser.set_value(handle, bad)
        named = md_escape(field)  # the message is markdown
        wait_for(lambda f=named, m=message: f in m.content, what=f"the message naming {field}")
        assert "kept the stored value" in message.content
        wait_for(lambda h=handle, k=kept: h.value == pytest.approx(k), what=f"{field} reverted")
    assert not studio.saver.pending and repo.get(design.id).revision == 1
    assert studio.rolling.setup == repo.get(design.id).rolling.setup
    browser.set_value(g.stride, 70.0)  # a good value clears the tab's message
    wait_for(lambda: not g.setup_messages["gait"].visible, what="the message cleared")
    wait_for(lambda: repo.get(design.id).rolling.setup.gait.stride == 0.07, what="saved")
    assert session.errors == []


def test_a_design_stored_before_the_setup_loads_with_the_defaults(viewer, repo, open_browser):
    document = new_design("sqr", "sqr-default", name="Old").model_dump(mode="json")
    del document["rolling"]["setup"]  # as stored before the set-up existed
    design = repo.create(Design.model_validate(document))
    assert design.rolling.setup == RollingSetup()
    browser, session = open_browser(design.id)
    g = session.view.gui
    assert session.errors == []
    assert g.gamma.value == 0.0 and g.run_kind.value == RUN_LABELS[rr.KIND_CONSTANT]
    assert g.speed_choice.value == "medium" and g.motor_speed.value == pytest.approx(2.0)
    assert g.tilt.value == "15.3°" and (g.t_end.value, g.dt.value) == (20.0, 0.02)
    assert g.run_gamma_v.value == pytest.approx(rr.DEFAULT_GAMMA_V)
    assert tuple(h.value for h in g.function_texts) == rr.PAPER_SQUARE_MOTORS
    assert (g.walk_state.value, g.stride.value, g.cycles.value) == ("open", 60.0, 2)
    browser.set_value(g.cycles, 4)
    saved = _wait_saved(repo, design.id, 2)
    assert saved.rolling.setup.gait.cycles == 4


def test_a_setup_edit_keeps_the_run_and_a_preset_keeps_the_setup(
    viewer, repo, make_rolling, open_browser
):
    design = make_rolling("sqr", "sqr-prototype")
    browser, session = open_browser(design.id)
    studio = session.view
    g = studio.gui
    browser.set_value(g.t_end, 2.0)
    wait_for(lambda: studio.rolling.setup.run.t_end == 2.0, what="t_end")
    browser.click(g.run)
    wait_for(lambda: studio.jobs >= 1, what="the run")
    assert studio.run_result is not None
    browser.set_value(g.gamma, 5.0)  # the incline is not the robot: the run stays
    wait_for(lambda: studio.rolling.setup.analysis.gamma > 0, what="the incline")
    assert studio.run_result is not None and studio.loaded == "run"
    browser.set_value(g.preset, "sqr-default")
    wait_for(lambda: studio.rolling.legs[0].name == "front-left", what="the preset")
    assert studio.rolling.setup.run.t_end == 2.0  # the preset replaced the robot only
    assert studio.rolling.setup.analysis.gamma == pytest.approx(math.radians(5.0))
    wait_for(
        lambda: repo.get(design.id).rolling.legs[0].name == "front-left", what="the preset saved"
    )
    assert repo.get(design.id).rolling.setup.run.t_end == 2.0
    assert g.preset.value == "sqr-default"
