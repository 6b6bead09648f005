"""The Fit tab on a real viser server, driven by a fake browser: the scene draws
the core's mechanism and pipe, sliders re-check and recolour, auto-fit, pipe and elbow edits,
saving and reloading, the elbow animation, playback of the same mechanism."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import viser.transforms as tf

from app.core.tracked.fit import check_fit
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism, robot_parts
from app.core.tracked.pipes import Pipe, pipe_mesh
from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_run as run
from app.viewer import tracked_scene as ts
from app.viewer.save_throttle import SAVE_DELAY_S
from tests.viewer.fake_browser import wait_for

GREEN, AMBER, RED = fs.GREEN, fs.AMBER, fs.RED
CLEAR = {colour for _, colour in fs.CLEARANCE_SHADES}  # the green scale: clears by ≥ 2 mm


def _pose(handle) -> np.ndarray:
    return tf.SE3.from_rotation_and_translation(
        tf.SO3(np.asarray(handle.wxyz)), np.asarray(handle.position)
    ).as_matrix()


def _world(studio, part_name: str) -> np.ndarray:
    """World (scene) pose of a part node: robot node ∘ body frame ∘ part."""
    scene = studio.scene
    return _pose(scene.robot) @ _pose(scene.fit.mech) @ _pose(scene.fit.parts[part_name])


def _colours(studio) -> dict[str, tuple]:
    return {name: studio.scene.fit.colour_of(name) for name in studio.scene.fit.parts}


def _checks(studio) -> int:
    return studio.fitting.checks


def _edit(browser, studio, handle, value) -> None:
    """Change a widget as the browser does and wait until its redraw is shown (a re-check,
    or for a colour or drive set-up change the new colours)."""
    before = studio.fitting.updates
    browser.set_value(handle, value)
    wait_for(lambda: studio.fitting.updates > before, what=f"the redraw after {handle.label}")


# -- pure helpers ---------------------------------------------------------------------------


def test_clearance_colours_and_the_parts_they_apply_to():
    assert fs.clearance_colour(0.01) == GREEN
    assert fs.clearance_colour(0.002) == GREEN
    assert fs.clearance_colour(0.0019) == AMBER
    assert fs.clearance_colour(0.0) == AMBER
    assert fs.clearance_colour(-1e-8) == AMBER  # within the core's allowance
    assert fs.clearance_colour(-1e-4) == RED
    assert fs.clearance_colour(float("nan")) == RED

    mech, pipe = Mechanism(), Pipe(diameter=0.25)
    joints = Joints.symmetric(1.7777, 0.5069, 1.3)  # the tracks rolled in: they hit the body
    fit = check_fit(mech, joints, pipe)
    parts = robot_parts(mech, joints)
    clear = fs.part_clearances(fit, parts)
    assert set(clear) == {p.name for p in parts}
    # the rollers take their track's value; an overlap lowers both parts
    assert clear["left_track_front_roller"] == clear["left_track"]
    overlaps = {s.name: s.clearance for s in fit.self_clearance if s.clearance < 0}
    assert "left_track/body" in overlaps
    assert clear["body"] <= overlaps["left_track/body"]
    colours = fs.part_colours(fit, parts)
    assert colours["body"] == RED and colours["left_track"] == RED
    plain = fs.part_colours(fit, parts, by_clearance=False)
    assert plain["body"] == tuple(parts[0].color)


@pytest.mark.parametrize("roll", [0.0, 0.3, 0.8])
def test_colours_are_the_core_verdicts(roll):
    """Every drawn part is red exactly when the core's verdict says it interferes, and the
    smallest clearance of the coloured parts is the headline's."""
    mech, pipe = Mechanism(), Pipe(diameter=0.25)
    q = Joints().as_array()
    q[[2, 5]] += roll
    joints = Joints.from_array(q)
    fit = check_fit(mech, joints, pipe)
    parts = robot_parts(mech, joints)
    colours = fs.part_colours(fit, parts)
    verdicts = {v.name: v for v in fit.verdicts}
    for p in parts:
        v = verdicts.get(p.name, verdicts.get(p.link))
        assert (colours[p.name] == RED) == v.interferes
    assert min(fs.part_clearances(fit, parts).values()) == fit.min_clearance
    assert (RED in colours.values()) == ("interfere" in fit.cause)


def test_a_running_surface_beyond_the_tread_allowance_is_red():
    mech = Mechanism()
    joints = Joints()  # the resting pose for Ø250
    fit = check_fit(mech, joints, Pipe(diameter=0.25, orientation="vertical"))
    parts = robot_parts(mech, joints)
    beyond = [t for t in fit.tracks if t.gap < -run.GAP_TOL]
    clear = fs.part_clearances(fit, parts)
    for t in beyond:
        assert clear[f"{t.side}_track"] <= t.gap + run.GAP_TOL + 1e-12
        assert fs.part_colours(fit, parts)[f"{t.side}_track"] == RED


def test_cut_open_pipe_keeps_the_lower_half_of_the_core_mesh():
    pipe = Pipe(diameter=0.25)
    v, f = run.pipe_geometry(pipe, -0.5, 2.0)
    core = pipe_mesh(pipe, 2.5)
    assert len(f) == len(core.faces) and np.allclose(v[:, 1:], core.vertices[:, 1:], atol=1e-6)
    assert v[:, 0].min() == pytest.approx(-0.5, abs=1e-6)
    assert v[:, 0].max() == pytest.approx(2.0, abs=1e-6)
    vc, fc = run.pipe_geometry(pipe, -0.5, 2.0, cut=True)
    assert 0.4 * len(f) < len(fc) < 0.6 * len(f)
    assert vc[np.unique(fc)][:, 2].max() <= 1e-6  # nothing above the axis
    # a vertical pipe is cut along its axis (the half towards −x, the studio camera's side)
    vert = Pipe(diameter=0.25, orientation="vertical")
    vv, fv = run.pipe_geometry(vert, -0.5, 2.0, cut=True)
    assert vv[np.unique(fv)][:, 0].min() >= -1e-6
    setup = run.validate_elbow(pipe, 0.5, "vertical")
    ve, fe = run.elbow_geometry(pipe, setup, 0.5, cut=True)
    assert len(fe) > 0 and len(fe) < len(run.elbow_geometry(pipe, setup, 0.5)[1])


def test_core_errors_name_the_field():
    mech = Mechanism()
    values = Joints().model_dump()
    with pytest.raises(ValueError, match="arm-ring stops"):
        run.validate_joints(mech, {**values, "left_front_ring": values["left_rear_ring"] + 0.1})
    with pytest.raises(ValueError, match="outside the joint limits"):
        run.validate_joints(mech, {**values, "right_arm": 2.0})
    with pytest.raises(ValueError) as exc:
        run.validate_pipe({"shape": "circular", "diameter": 0.05})
    assert run.error_message(exc.value).startswith("diameter:")
    with pytest.raises(ValueError) as exc:
        run.validate_elbow(Pipe(diameter=0.25), 0.1, "horizontal")
    assert run.error_message(exc.value).startswith("bend_radius:")


# -- the studio -----------------------------------------------------------------------------


def test_the_scene_draws_the_core_mechanism_and_pipe(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    assert session.errors == []
    studio = session.view
    d = session.design.tracked
    parts = robot_parts(d.mechanism, d.joints)
    fit = check_fit(d.mechanism, d.joints, d.pipe)
    scene = session.client.scene
    for name in ts.ROBOT_NODES + (ts.NODE_PIPE, ts.NODE_GRID):
        assert scene.get_handle_by_name(name) is not None, name
    assert viewer.server.scene.get_handle_by_name(ts.NODE_BODY) is None  # per client only
    assert set(studio.scene.fit.parts) == {p.name for p in parts}
    for p in parts:  # exactly the checker's geometry, posed by the checker's body transform
        expected = fs.CORE_TO_SCENE @ fit.body_transform @ p.transform
        assert np.allclose(_world(studio, p.name), expected, atol=1e-9), p.name
        assert scene.get_handle_by_name(f"{ts.NODE_MECH}/{p.name}") is not None
    # the default design fits: every part on the green scale of its own clearance, four
    # contact markers on the running edges
    assert _colours(studio) == fs.part_colours(fit, parts)
    assert set(_colours(studio).values()) <= CLEAR
    assert studio.scene.fit.contact_count() == 4
    robot = _pose(studio.scene.robot)
    for k, (_, point) in enumerate(fit.contact_points):
        marker = robot @ np.append(studio.scene.fit.contacts[k].position, 1.0)
        assert np.allclose(marker[:3], (fs.CORE_TO_SCENE[:3, :3] @ np.asarray(point)), atol=1e-9)
    # the pipe is the core's mesh (cut open by default), drawn in the scene frame
    pipe = studio.scene.fit.pipe
    v, f = run.pipe_geometry(d.pipe, *ts.PIPE_SPAN, cut=True)
    assert np.allclose(pipe.vertices, v) and np.array_equal(pipe.faces, f)
    assert pipe.opacity == fs.CUT_PIPE_OPACITY
    assert np.allclose(pipe.wxyz, fs.wxyz_position(fs.CORE_TO_SCENE)[0])
    gui = studio.gui.fit
    assert "✓ Fits" in gui.verdict.content and "| left |" in gui.verdict.content
    assert gui.joints["left_front_ring"].value == pytest.approx(
        math.degrees(d.joints.left_front_ring)
    )
    lo, hi = run.limits_of(d.mechanism)["left_arm"]
    assert (gui.joints["left_arm"].min, gui.joints["left_arm"].max) == pytest.approx(
        (math.degrees(lo), math.degrees(hi)), abs=0.05
    )
    assert gui.diameter.value == pytest.approx(250.0)
    wait_for(lambda: studio.fitting.envelope is not None, what="the envelope")
    assert "Ø209.7" in gui.envelope.content and "Ø210" in gui.envelope.content
    assert "229.7–267.7" in gui.envelope.content and "230–270" in gui.envelope.content

    # whole pipe instead of the cut-away: the full core mesh, more transparent
    browser.set_value(studio.gui.cut_pipe, False)
    whole = len(pipe_mesh(d.pipe, 2.5).faces)
    wait_for(lambda: len(studio.scene.fit.pipe.faces) == whole, what="the whole pipe")
    assert studio.scene.fit.pipe.opacity == fs.PIPE_OPACITY


def test_a_joint_slider_rechecks_recolours_and_saves(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui.fit
    builds = studio.scene.fit.mesh_builds
    _edit(browser, studio, gui.joints["left_arm"], 80.0)
    colours = _colours(studio)
    assert colours["body"] == RED and colours["left_track"] == RED  # the track hits the body
    assert colours["left_track_front_roller"] == RED
    assert colours["right_track"] in CLEAR
    assert "✗ Does not fit" in gui.verdict.content
    assert "left track overlaps the body" in gui.verdict.content
    assert studio.scene.fit.mesh_builds == builds  # poses and colours only
    joints = studio.fitting.joints
    expected = check_fit(session.design.tracked.mechanism, joints, session.design.tracked.pipe)
    for p in robot_parts(session.design.tracked.mechanism, joints):
        assert np.allclose(
            _world(studio, p.name), fs.CORE_TO_SCENE @ expected.body_transform @ p.transform
        )
    wait_for(
        lambda: repo.get(design.id).tracked.joints.left_arm == pytest.approx(math.radians(80.0)),
        what="the joint saved",
    )
    assert "Saved · revision 2" in studio.gui.save_state.content

    # a drag: many values, few revisions, the last one stored
    revision = repo.get(design.id).revision
    for value in np.linspace(79.0, 40.0, 25):
        browser.set_value(gui.joints["left_arm"], float(value))
    wait_for(
        lambda: repo.get(design.id).tracked.joints.left_arm == pytest.approx(math.radians(40.0)),
        what="the drag's last value saved",
    )
    time.sleep(SAVE_DELAY_S * 1.5)
    assert repo.get(design.id).revision - revision <= 4
    assert studio.fitting.joints.left_arm == pytest.approx(math.radians(40.0))
    assert session.errors == []


def test_invalid_joints_show_the_core_message(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui.fit
    rear = gui.joints["left_rear_ring"].value
    stored = gui.joints["left_front_ring"].value
    browser.set_value(gui.joints["left_front_ring"], rear + 20.0)  # spread 20° < stop 46.8°
    wait_for(lambda: gui.joint_message.visible, what="the message")
    assert "arm-ring stops" in gui.joint_message.content
    assert "kept" in gui.joint_message.content
    assert gui.joints["left_front_ring"].value == pytest.approx(stored)  # back to the stop side
    assert repo.get(design.id).revision == 1 and session.errors == []
    browser.set_value(gui.joints["left_front_ring"], stored - 1.0)  # valid again
    wait_for(lambda: not gui.joint_message.visible, what="the message cleared")


def test_autofit_moves_the_joints_and_every_part_turns_green(
    viewer, repo, make_design, open_browser
):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui.fit
    browser.set_value(gui.joints["right_arm"], 85.0)
    wait_for(lambda: RED in _colours(studio).values(), what="a red part")
    browser.click(gui.autofit)
    wait_for(lambda: studio.fitting.autofit_result is not None, what="auto-fit")
    wait_for(lambda: set(_colours(studio).values()) <= CLEAR, what="all green")
    result = studio.fitting.autofit_result
    assert result.fit.fits
    for t in studio.fitting.view.fit.tracks:
        assert abs(t.gap) <= run.GAP_TOL and abs(t.angle_error) <= math.radians(1.0)
    for name in JOINT_NAMES:
        assert gui.joints[name].value == pytest.approx(math.degrees(getattr(result.joints, name)))
    assert "widest resting stance" in gui.autofit_message.content
    wait_for(lambda: repo.get(design.id).tracked.joints == result.joints, what="saved")

    # a pipe in which no resting pose exists: the reason, the joints kept
    browser.set_value(gui.diameter, 200.0)  # below the Ø209.7 envelope
    wait_for(lambda: studio.fitting.pipe.diameter == pytest.approx(0.2), what="the pipe")
    studio.fitting.autofit_result = None
    browser.click(gui.autofit)
    wait_for(lambda: studio.fitting.autofit_result is not None, what="auto-fit")
    assert studio.fitting.autofit_result.joints is None
    assert gui.autofit_message.content.startswith("⚠ no resting pose")
    assert studio.fitting.joints == result.joints
    assert session.errors == []


def test_pipe_edits_redraw_the_pipe_and_are_saved(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui.fit
    old_pipe = studio.scene.fit.pipe
    _edit(browser, studio, gui.diameter, 300.0)
    assert studio.scene.fit.pipe is not old_pipe
    v, f = run.pipe_geometry(Pipe(diameter=0.3), *ts.PIPE_SPAN, cut=True)
    assert np.allclose(studio.scene.fit.pipe.vertices, v)
    assert studio.scene.grid.position[2] == pytest.approx(-0.15 - 0.004 - 0.001, abs=1e-6)
    wait_for(lambda: repo.get(design.id).tracked.pipe.diameter == pytest.approx(0.3), what="saved")
    # in a Ø300 pipe the Ø250 joints leave both tracks touching with one edge only
    assert "✗ Does not fit" in gui.verdict.content and "tilted" in gui.verdict.content

    _edit(browser, studio, gui.shape, "rectangular")
    assert studio.fitting.pipe.shape == "rectangular"
    assert gui.width.visible and gui.height.visible and not gui.diameter.visible
    _edit(browser, studio, gui.width, 52.0)  # narrower than the robot, wider than a track
    assert studio.fitting.pipe.width == pytest.approx(0.052)
    assert "✗ Does not fit" in gui.verdict.content and RED in _colours(studio).values()
    browser.set_value(gui.height, 45.0)  # smaller than a track module: refused by the core
    wait_for(lambda: gui.pipe_message.visible, what="the pipe message")
    assert "height:" in gui.pipe_message.content
    assert gui.height.value == pytest.approx(250.0)

    _edit(browser, studio, gui.orientation, "inclined")
    assert gui.inclination.visible
    _edit(browser, studio, gui.inclination, 20.0)
    assert studio.fitting.pipe.inclination == pytest.approx(math.radians(20.0))
    _edit(browser, studio, gui.orientation, "vertical")
    assert studio.fitting.pipe.orientation == "vertical" and not gui.inclination.visible
    assert "pressing opposite walls" in gui.verdict.content
    _edit(browser, studio, gui.surface, "pvc_wet")
    wait_for(
        lambda: (
            repo.get(design.id).tracked.pipe
            == Pipe(
                shape="rectangular",
                width=0.052,
                height=0.25,
                orientation="vertical",
                surface="pvc_wet",
            )
        ),
        what="the pipe saved",
    )
    assert session.errors == []


def test_reload_restores_joints_pipe_and_elbow(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui.fit
    browser.set_value(gui.joints["right_rear_ring"], 40.0)
    browser.set_value(gui.diameter, 270.0)
    browser.set_value(gui.bend_radius, 800.0)
    browser.set_value(gui.plane, "vertical")
    wait_for(
        lambda: (
            repo.get(design.id).tracked.elbow.plane == "vertical"
            and repo.get(design.id).tracked.pipe.diameter == pytest.approx(0.27)
        ),
        what="saved",
    )
    browser.close()  # closing right after the edits: the pending save is flushed
    _, again = open_browser(design.id)
    g = again.view.gui.fit
    assert g.joints["right_rear_ring"].value == pytest.approx(40.0)
    assert g.diameter.value == pytest.approx(270.0)
    assert g.bend_radius.value == pytest.approx(800.0) and g.plane.value == "vertical"
    stored = repo.get(design.id).tracked
    assert stored.joints.right_rear_ring == pytest.approx(math.radians(40.0))
    assert stored.elbow.bend_radius == pytest.approx(0.8)


def test_a_pending_edit_is_saved_when_the_tab_closes(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui.fit
    studio = session.view
    before = _checks(studio)
    browser.set_value(gui.joints["left_arm"], 30.0)
    wait_for(lambda: _checks(studio) > before, what="the re-check")
    browser.close()  # within the save delay
    wait_for(lambda: session.disposed.is_set(), what="the session released")
    assert repo.get(design.id).tracked.joints.left_arm == pytest.approx(math.radians(30.0))


def test_two_sessions_conflict_on_fit_edits(viewer, repo, make_design, open_browser):
    design = make_design()
    browser_a, a = open_browser(design.id)
    browser_b, b = open_browser(design.id)
    browser_a.set_value(a.view.gui.fit.joints["left_arm"], 30.0)
    wait_for(lambda: repo.get(design.id).revision == 2, what="A saved")
    browser_b.set_value(b.view.gui.fit.diameter, 280.0)  # B is on revision 1
    wait_for(
        lambda: b.view.gui.fit.joints["left_arm"].value == pytest.approx(30.0), what="B reloaded"
    )
    stored = repo.get(design.id).tracked
    assert stored.pipe.diameter == pytest.approx(0.25)  # B's change was dropped, and said so
    assert b.view.gui.fit.diameter.value == pytest.approx(250.0)
    assert b.errors == []


def test_elbow_passage_is_animated_along_the_bend(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    fitting, gui = studio.fitting, studio.gui.fit
    browser.set_value(gui.bend_radius, 400.0)
    wait_for(
        lambda: repo.get(design.id).tracked.elbow.bend_radius == pytest.approx(0.4), what="saved"
    )
    seen: list[np.ndarray] = []
    original = studio.scene.show_body_pose

    def spy(T):
        seen.append(np.asarray(T).copy())
        original(T)

    studio.scene.show_body_pose = spy  # type: ignore[method-assign]
    browser.click(gui.animate)
    wait_for(lambda: studio.scene.elbow_shown and len(seen) > 1, what="the elbow shown")
    result = fitting.elbow_result
    assert result.passes and "passes the 400 mm horizontal elbow" in gui.elbow_result.content
    assert studio.scene.elbow_shown and studio.scene.fit.elbow.visible
    assert not studio.scene.fit.pipe.visible and gui.straight.visible
    assert studio.scene.fit.contact_count() == 0
    wait_for(lambda: len(seen) > 20, timeout=15, what="animation frames")
    wait_for(lambda: not fitting.elbow_clock.playing, timeout=15, what="the end")
    wait_for(lambda: np.allclose(seen[-1], result.worst_transform), what="the worst pose")
    # the frames are the core's poses along the centreline, in order
    anim = fitting.animation
    xs = [T[0, 3] for T in seen[:-1]]
    assert all(b >= a - 1e-9 for a, b in zip(xs, xs[1:], strict=False))  # moving forward
    assert any(np.allclose(T, anim.poses[-1]) for T in seen)  # the end of the path reached
    assert np.allclose(
        _world(studio, "body"),
        fs.CORE_TO_SCENE @ result.worst_transform @ fitting.view.parts[0].transform,
    )
    worst = result.where["part"]
    assert studio.scene.fit.colour_of(worst) == fs.clearance_colour(result.worst_clearance)

    # the elbow setup edits re-run the check at once while the elbow is shown
    browser.set_value(gui.plane, "vertical")
    wait_for(
        lambda: fitting.elbow_result is not None and "vertical" in fitting.elbow_result.message,
        what="re-check",
    )
    before = _checks(studio)
    browser.click(gui.straight)
    wait_for(lambda: _checks(studio) > before, what="the straight pipe")
    assert not studio.scene.elbow_shown
    assert studio.scene.fit.pipe.visible and not studio.scene.fit.elbow.visible
    assert studio.scene.fit.contact_count() == 4
    assert session.errors == []

    # the robot of these joints does not fit: nothing to drive through, and it says why
    browser.set_value(gui.joints["left_arm"], 80.0)
    wait_for(lambda: "Changed since" in gui.elbow_result.content, what="stale")
    browser.click(gui.animate)
    wait_for(lambda: "does not fit the straight pipe" in gui.elbow_result.content, what="why")
    assert not studio.scene.elbow_shown


def test_playback_moves_the_mechanism(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    browser.set_value(studio.gui.t_end, 2.0)
    wait_for(lambda: session.design.tracked.simulation.t_end == 2.0, what="t_end saved")
    body0 = _world(studio, "body")
    browser.click(studio.gui.run)
    wait_for(lambda: studio.runs >= 1, what="a run")
    browser.set_value(studio.gui.time, 1.0)
    wait_for(lambda: studio.playback.time == pytest.approx(1.0), what="seek")
    pose = studio.trajectory.pose_at(1.0)
    # the very mechanism moved by C's displacement (heading about the body centre); the
    # clock's time is set before the seek's frame is drawn: wait for the frame
    wait_for(
        lambda: (
            _world(studio, "body")[:3, 3] - body0[:3, 3]
            == pytest.approx([pose.x, pose.y, pose.z], abs=1e-9)
        ),
        what="the mechanism drawn at 1 s",
    )
    assert session.client.scene.get_handle_by_name(ts.NODE_PATH) is not None
    assert session.errors == []


# -- drive margins -------------------------------------------------------------


def test_margin_colours_by_hand():
    assert fs.margin_colour(0.5) == GREEN
    assert fs.margin_colour(0.2) == GREEN
    assert fs.margin_colour(0.19) == AMBER
    assert fs.margin_colour(0.0) == AMBER  # exactly at the rated torque
    assert fs.margin_colour(-0.01) == RED
    assert fs.margin_colour(float("nan")) == RED
    mech = Mechanism()
    parts = robot_parts(mech, Joints())
    links = run.driven_links(mech)
    # every drive turns a link of its own side; the arm drive turns the track
    assert links["left_arm"] == "left_track" and links["right_front_ring"] == "right_front_ring"
    margins = dict.fromkeys(JOINT_NAMES, 0.5) | {"left_arm": -0.1, "right_rear_ring": 0.1}
    colours = fs.drive_colours(margins, links, parts)
    assert colours["left_track"] == colours["left_track_front_roller"] == RED
    assert colours["right_rear_ring"] == AMBER and colours["left_front_ring"] == GREEN
    assert colours["body"] == colours["left_front_arm"] == fs.GREY


def _hand_ring_torque(mech: Mechanism, joints: Joints, g: float = 9.81) -> float:
    """lift_track, body fixed: the left track hangs from the left rings. Independent check
    of the signed sum of the left ring torques by virtual work: the two ring drives together
    turn the whole left linkage rigidly about the body axis when both rings turn by the same
    δ (μ moves, Δ and β do not), so τ_front + τ_rear = dV/dδ = Σ m g dz/dδ (drives.py's
    convention: holding against gravity, τ = ∂V/∂q), with z the links' centres of mass: a
    numerical derivative of the core's link poses, not of the torque code."""
    from app.core.tracked.drives import link_properties
    from app.core.tracked.mechanism import link_transforms

    props = link_properties(mech)

    def potential(delta: float) -> float:
        q = joints.model_dump()
        q["left_front_ring"] += delta
        q["left_rear_ring"] += delta
        poses = link_transforms(mech, Joints(**q))
        total = 0.0
        for name, T in poses.items():
            if name.startswith("left_"):
                com = T[:3, :3] @ np.asarray(props[name].com) + T[:3, 3]
                total += props[name].mass * g * com[2]
        return total

    h = 1e-6
    return (potential(h) - potential(-h)) / (2 * h)


def test_drive_margins_colour_the_drives_and_follow_the_set_up(
    viewer, repo, make_design, open_browser
):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui = studio.gui.fit
    mech, joints = design.tracked.mechanism, design.tracked.joints

    # the table: lift_track at the stored joints; the left rings together hold the left
    # linkage's weight moment about the body axis (virtual work, by hand)
    margins = studio.fitting.margins
    assert margins is not None and margins.load_case == "lift_track"
    tau = dict(zip(JOINT_NAMES, margins.torque, strict=True))
    assert tau["left_front_ring"] + tau["left_rear_ring"] == pytest.approx(
        _hand_ring_torque(mech, joints), rel=1e-5, abs=1e-6
    )
    assert "Limiting drive" in gui.drives_table.content

    # colour by drive margin: every driven link takes its drive's colour, the rest grey;
    # neither this nor a drive set-up change moves a part, so the fit is not checked again
    checks = _checks(studio)
    _edit(browser, studio, gui.colour_by, "drive margin")
    colours = _colours(studio)
    links = run.driven_links(mech)
    for r in studio.fitting.margins.ratings:
        want = fs.margin_colour(r.margin)
        for p in studio.fitting.view.parts:
            if p.link == links[r.name]:
                assert colours[p.name] == want, p.name
    assert colours["body"] == fs.GREY
    assert "drive margin" in gui.legend.content

    # a servo rated at 10 % of stall: rated = 0.1 × stall, the rings go over it (red)
    stall = 35.0 * 0.0980665  # HS-7950TH at 7.4 V: 35 kg·cm
    _edit(browser, studio, gui.rated_fraction, 10.0)
    ratings = {r.name: r for r in studio.fitting.margins.ratings}
    assert ratings["left_front_ring"].rated_torque == pytest.approx(0.1 * stall)
    over = [n for n, r in ratings.items() if abs(tau[n]) > 0.1 * stall]
    assert over, "expected a ring drive over 0.34 N·m"
    for name in over:
        assert _colours(studio)[links[name]] == RED
    assert _checks(studio) == checks
    wait_for(
        lambda: repo.get(design.id).tracked.drives.rated_fraction == pytest.approx(0.1),
        what="the drive set-up saved",
    )

    # vertical_press with a payload: the field appears, a bad payload is refused by name
    _edit(browser, studio, gui.load_case, "vertical_press")
    assert gui.payload.visible
    browser.set_value(gui.payload, "-5")
    wait_for(lambda: gui.drives_message.visible, what="the payload message")
    assert "payload" in gui.drives_message.content and "kept" in gui.drives_message.content
    _edit(browser, studio, gui.payload, "40")
    assert studio.fitting.margins.payload == pytest.approx(40.0)
    wait_for(
        lambda: repo.get(design.id).tracked.drives.payload == pytest.approx(40.0),
        what="the payload saved",
    )

    # reload shows the stored set-up
    browser2, session2 = open_browser(design.id)
    gui2 = session2.view.gui.fit
    assert gui2.load_case.value == "vertical_press"
    assert gui2.payload.value == "40"
    assert gui2.rated_fraction.value == pytest.approx(10.0)
    assert session.errors == [] and session2.errors == []


def test_h_from_the_mechanism_follows_the_fit_joints(viewer, repo, make_design, open_browser):
    """The Parameters tab shows the mechanism's track spacing beside H; the button sets H to
    it (by hand: twice the running-surface centre's lateral offset, ρ sin μ + h sin τ)."""
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    mech = design.tracked.mechanism

    def by_hand(joints: Joints) -> float:
        q = joints.model_dump()
        f, r, arm = q["left_front_ring"], q["left_rear_ring"], q["left_arm"]
        mu, delta = (f + r) / 2, (f - r) / 2
        rp, la, h = mech.ring_pivot_radius, mech.arm_length, mech.pivot_height
        rho = rp * math.cos(delta) + math.sqrt(la**2 - (rp * math.sin(delta)) ** 2)
        beta = math.asin(rp * math.sin(delta) / la)
        return 2 * (rho * math.sin(mu) + h * math.sin(mu - beta + arm))

    spacing = by_hand(design.tracked.joints)
    note = studio.gui.spacing_note
    assert f"{spacing * 1e3:.1f} mm apart" in note.content and "H = 120.0 mm" in note.content
    # a symmetric move of the arm drives changes the spacing and the note at once
    _edit(browser, studio, studio.gui.fit.joints["left_arm"], 45.0)
    _edit(browser, studio, studio.gui.fit.joints["right_arm"], 45.0)
    moved = by_hand(studio.fitting.joints)
    assert moved != pytest.approx(spacing)
    wait_for(lambda: f"{moved * 1e3:.1f} mm apart" in note.content, what="the note updated")
    browser.click(studio.gui.use_spacing)
    wait_for(
        lambda: repo.get(design.id).tracked.params.H == pytest.approx(moved, rel=1e-9),
        what="H saved from the mechanism",
    )
    assert studio.gui.params["H"].value == pytest.approx(moved * 1e3, rel=1e-9)
    wait_for(lambda: "the same" in note.content, what="the note saying H is the same")
    assert studio.gui.use_spacing.disabled and session.errors == []
