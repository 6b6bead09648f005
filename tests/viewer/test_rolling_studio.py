"""The rolling quadrupeds' studio on a real viser server, driven by a fake browser."""

from __future__ import annotations

import math

import numpy as np
import pytest
import viser.transforms as tf

from app.core.designs import Design, new_design
from app.core.rolling import analyze
from app.core.rolling.design import LegMass, RollingDesign
from app.core.rolling.mass import mass_properties
from app.viewer import rolling_run as rr
from app.viewer import rolling_scene as rs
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
    assert "Saved · revision 2" in studio.gui.save_state.content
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
    assert studio.scene.robot.position[0] == pytest.approx(np.interp(2.5, r.t, r.x))
    # the drawn legs' mass centre is the core's: the legs' rotation maps the design's CM
    # onto the run's com
    i = int(np.searchsorted(r.t, 2.5))
    legs = tf.SO3(np.asarray(r.legs_wxyz[i]))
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
    wait_for(lambda: not studio.scene.legs.visible, what="the rig's arms instead of the legs")
    assert all(end.visible for end in studio.scene.arm_ends)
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
    wait_for(lambda: gui.function_messages[1].visible, what="the parse error")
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
        assert tf.SO3(np.asarray(r.legs_wxyz[i])).apply(mc) == pytest.approx(r.com[i], abs=1e-9)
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
    with pytest.raises(rr.RunError, match="kind"):
        rr.run(rr.preset("sqr-default"), rr.RunRequest(kind="zigzag"), timeout_s=5, max_samples=10)
    with pytest.raises(rr.RunError) as info:
        rr.run(
            rr.preset("sqr-default"),
            rr.RunRequest(kind=rr.KIND_FUNCTIONS, functions=("1", "1", "1", "(")),
            timeout_s=5,
            max_samples=10_000,
        )
    assert info.value.loc == ("motors", 3)


def test_every_edit_is_shown_and_saved(viewer, repo, make_rolling, open_browser):
    """20 slider edits: each is shown (a new timing split) and saved (20 revisions); the
    latency figures are bench/bench_viewer_rolling.py's."""
    design = make_rolling()
    browser, session = open_browser(design.id)
    studio = session.view
    for angle in range(31, 51):
        before = studio.last_timing
        browser.set_value(studio.gui.hips[2], float(angle))
        wait_for(
            lambda b=before: studio.last_timing is not b and studio.last_timing,
            what="the edit to be shown",
        )
    assert repo.get(design.id).revision == 21
    assert repo.get(design.id).rolling.legs[2].hip_angle == pytest.approx(math.radians(50.0))
