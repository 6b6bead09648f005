"""Names in the scene: a click on a part shows its name and figures (the fit check's), a second
click or a click elsewhere clears them; the clearance colours are a scale, not one green.

The clicks are the messages a browser sends (a part's own click and the scene's click, both at
one screen position); the expected figures come from the core's fit check run here and from
closed forms (a ring or the body in a round pipe: R − |centre| − radius)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import viser.transforms as tf
from viser import _messages

from app.core.designs import new_design
from app.core.rolling.cqr import G_STD
from app.core.rolling.design import LegMass, RollingDesign
from app.core.rolling.shell_check import pose_crossings
from app.core.tracked.design import DriveSetup, drive_torques_for
from app.core.tracked.fit import check_fit
from app.core.tracked.mechanism import JOINT_NAMES, Joints, Mechanism, driven_links, robot_parts
from app.core.tracked.pipes import Pipe
from app.viewer import part_labels as pl
from app.viewer import part_labels_rolling as plr
from app.viewer import rolling_run as rr
from app.viewer import rolling_scene as rs
from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_run as run
from app.viewer.routing import upstream_path
from tests.viewer.fake_browser import open_session, wait_for

NODE_MECH = "/robot/mech"


def _click_part(browser, session, part: str, pos=(0.4, 0.6), scene_first: bool = False) -> None:
    """What a browser sends for a click on a part: the part's click and the scene's click."""
    ray = dict(ray_origin=(0.5, -0.8, 0.5), ray_direction=(0.0, 1.0, 0.0))
    node = _messages.SceneNodeClickMessage(
        name=f"{NODE_MECH}/{part}",
        instance_index=None,
        screen_pos=pos,
        modifier=None,
        owner=str(session.client_id),
        **ray,
    )
    scene = _messages.ScenePointerMessage(
        event_type="click", screen_pos=(pos,), modifier=None, **ray
    )
    for message in (scene, node) if scene_first else (node, scene):
        browser.send(message)


def _click_background(browser, pos=(0.05, 0.05)) -> None:
    browser.send(
        _messages.ScenePointerMessage(
            event_type="click",
            ray_origin=(0.5, -0.8, 0.5),
            ray_direction=(0.0, 0.0, 1.0),
            screen_pos=(pos,),
            modifier=None,
        )
    )


def _mm(x: float) -> str:
    return f"{x * 1e3:.1f} mm"


# -- pure pieces ----------------------------------------------------------------------------


@pytest.mark.parametrize("scene_first", [False, True])
def test_a_click_picks_a_second_clears_and_the_background_clears(scene_first):
    g = pl.ClickGesture()

    def part(name, pos):
        events = [lambda: g.on_scene(pos), lambda: g.on_part(name, pos)]
        for event in events if scene_first else events[::-1]:
            event()
        return g.picked

    assert part("body", (0.5, 0.5)) == "body"
    assert part("body", (0.5, 0.5)) is None  # the same spot again: cleared
    assert part("body", (0.5, 0.5)) == "body"
    assert part("left_track", (0.3, 0.5)) == "left_track"  # another part: picked instead
    g.on_scene((0.9, 0.1))  # the background
    assert g.picked is None
    assert part("left_track", (0.3, 0.5)) == "left_track"


def test_the_clearance_scale_steps_from_amber_to_dark_green():
    shades = [fs.clearance_shade(c) for c in (0.0, 0.003, 0.007, 0.015, 0.03, 0.2)]
    assert shades[0] == fs.AMBER
    assert len(set(shades)) == 6  # a different colour for every step
    assert fs.clearance_shade(-1e-4) == fs.RED and fs.clearance_shade(math.nan) == fs.RED
    assert fs.clearance_shade(0.002) == shades[1] and fs.clearance_shade(0.0049) == shades[1]
    assert fs.clearance_shade(0.005) == shades[2]
    greens = [c for c in shades[1:]]
    assert [g for _, g, _ in greens] == sorted((g for _, g, _ in greens), reverse=True)
    words = [w for _, w in fs.shade_words()]
    assert words == [
        "interferes",
        "under 2 mm",
        "2–5 mm",
        "5–10 mm",
        "10–20 mm",
        "20–50 mm",
        "50 mm or more",
    ]


def test_the_default_robot_is_not_one_green():
    """Body and arms have 3.2 mm, the tracks 7.6 mm, the rings 43 mm: three shades."""
    mech, joints, pipe = Mechanism(), Joints(), Pipe(diameter=0.25)
    fit = check_fit(mech, joints, pipe)
    colours = fs.part_colours(fit, robot_parts(mech, joints))
    smallest = {v.name: v.clearance for v in fit.verdicts}
    assert colours["body"] == fs.clearance_shade(smallest["body"])
    assert len({colours["body"], colours["left_track"], colours["left_front_ring"]}) == 3


def test_the_ring_and_body_figures_are_the_closed_form_wall_clearances():
    """Resting in a round pipe of radius R, a ring (radius r, coaxial with the body) clears
    the wall by R − |c| − r, c the body axis in the cross-section; the label says so."""
    mech, joints = Mechanism(), Joints()
    pipe = Pipe(diameter=0.30)
    fit = check_fit(mech, joints, pipe)
    c = float(np.hypot(*fit.body_transform[1:3, 3]))
    ring = 0.15 - c - mech.ring_radius
    body = 0.15 - c - mech.body_radius
    text = pl.tracked_part_text("right_front_ring", "right_front_ring", fit)
    assert text.title == "right front ring"
    assert text.facts[0] == f"{_mm(ring)} to the lower wall"
    text = pl.tracked_part_text("body", "body", fit)
    assert text.title == "body"
    assert text.facts[0] == f"{_mm(body)} to the wall"
    verdict = next(v for v in fit.verdicts if v.name == "body")
    assert text.facts[1] == f"closest: {_mm(verdict.clearance)} to {verdict.against}"


def test_an_overlap_is_written_as_one_and_the_drive_margin_is_the_cores():
    mech, pipe = Mechanism(), Pipe(diameter=0.25)
    joints = Joints.symmetric(1.7777, 0.5069, math.radians(80.0))  # the tracks hit the body
    fit = check_fit(mech, joints, pipe)
    overlap = -next(s.clearance for s in fit.self_clearance if s.name == "left_track/body")
    assert overlap > 1e-4
    margins = drive_torques_for(mech, joints, DriveSetup())
    links = driven_links(mech)
    text = pl.tracked_part_text("left_track_front_roller", "left_track", fit, margins, links)
    assert text.title == "left track front roller (on the left track)"
    assert f"closest: overlaps the body by {_mm(overlap)}" in text.facts
    left = next(t for t in fit.tracks if t.side == "left")
    assert not left.in_contact and abs(left.gap) <= 1e-3  # on the wall, but tilted
    tilt = math.degrees(abs(left.angle_error))
    assert text.facts[0] == f"running surface tilted {tilt:.1f}° from the {left.wall} wall"
    rating = next(r for r in margins.ratings if r.name == "left_arm")
    torque = abs(float(margins.torque[JOINT_NAMES.index("left_arm")]))
    assert text.facts[-1].startswith("left arm drive: ")
    assert f"({torque:.2f} of {rating.rated_torque:.2f} N·m)" in text.facts[-1]
    word = f"margin {rating.margin:.0%}" if rating.margin >= 0 else "over its rated torque"
    assert word in text.facts[-1]
    assert (
        pl.tracked_part_text("body", "body", fit, margins, links).facts[-1].startswith("closest")
    )  # no drive turns the body


# -- in a session -------------------------------------------------------------------------


def test_clicking_a_part_names_it_in_the_scene_and_the_panel(viewer, make_design):
    design = make_design()
    browser, session = open_session(viewer, upstream_path(design.id), record=True)
    try:
        studio = session.view
        panel, scene = studio.fitting, session.client.scene
        d = session.design.tracked
        fit = check_fit(d.mechanism, d.joints, d.pipe)
        c = float(np.hypot(*fit.body_transform[1:3, 3]))
        ring = d.pipe.diameter / 2 - c - d.mechanism.ring_radius
        builds = studio.scene.fit.mesh_builds
        label_node = f"{NODE_MECH}/left_front_ring/{pl.LABEL_SUFFIX}"
        wait_for(lambda: panel.envelope is not None, what="the envelope")  # sent late, not ours

        _click_part(browser, session, "left_front_ring")
        wait_for(lambda: scene.get_handle_by_name(label_node) is not None, what="the label")
        label = scene.get_handle_by_name(label_node)
        assert label.text.splitlines()[0] == "left front ring"
        assert f"{_mm(ring)} to the lower wall" in label.text
        assert "left front ring drive: margin" in label.text
        line = studio.gui.fit.picked
        wait_for(lambda: line.visible, what="the panel line")  # written after the label
        assert "**left front ring**" in line.content
        assert studio.scene.fit.mesh_builds == builds  # a click rebuilds nothing
        assert panel.names.labels_sent == 1
        assert session.errors == []

        # a click sends the label and the panel line, nothing of the robot
        wait_for(lambda: browser.first_after(0.0, lambda k, n: n == label_node), what="sent")
        t0 = browser.events[-1][0]
        _click_part(browser, session, "body", pos=(0.5, 0.5))
        body_node = f"{NODE_MECH}/body/{pl.LABEL_SUFFIX}"
        wait_for(lambda: scene.get_handle_by_name(body_node) is not None, what="body label")
        wait_for(lambda: browser.first_after(t0 + 1e-9, lambda k, n: n == body_node), what="sent")
        wait_for(lambda: "**body**" in line.content, what="the panel line")
        assert scene.get_handle_by_name(label_node) is None  # one label at a time
        with browser._lock:
            sent = {(k, n) for t, k, n in browser.events if t > t0}
        assert all(n in (label_node, body_node, line._impl.uuid) for _, n in sent), (
            sent
        )  # no pose, colour or mesh message

        # the same part again: cleared (label and line)
        _click_part(browser, session, "body", pos=(0.5, 0.5), scene_first=True)
        wait_for(lambda: scene.get_handle_by_name(body_node) is None, what="label cleared")
        wait_for(lambda: not line.visible, what="the line cleared")
        assert panel.names.picked is None

        # picked, then a click on the background clears
        _click_part(browser, session, "right_track", pos=(0.6, 0.55))
        track_node = f"{NODE_MECH}/right_track/{pl.LABEL_SUFFIX}"
        wait_for(lambda: scene.get_handle_by_name(track_node) is not None, what="track label")
        assert "on the lower wall" in scene.get_handle_by_name(track_node).text
        _click_background(browser)
        wait_for(lambda: scene.get_handle_by_name(track_node) is None, what="cleared")
        assert session.errors == []
    finally:
        browser.close()


def test_the_picked_label_follows_a_new_check(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    scene = session.client.scene
    _click_part(browser, session, "left_track")
    node = f"{NODE_MECH}/left_track/{pl.LABEL_SUFFIX}"
    wait_for(lambda: scene.get_handle_by_name(node) is not None, what="the label")
    before = studio.fitting.checks
    browser.set_value(studio.gui.fit.joints["left_arm"], 80.0)  # the track hits the body
    wait_for(lambda: studio.fitting.checks > before, what="the re-check")
    d = session.design.tracked
    fit = check_fit(d.mechanism, studio.fitting.joints, d.pipe)
    overlap = -next(s.clearance for s in fit.self_clearance if s.name == "left_track/body")
    wait_for(
        lambda: f"overlaps the body by {_mm(overlap)}" in scene.get_handle_by_name(node).text,
        what="the label's new figure",
    )
    assert studio.fitting.names.labels_sent == 1  # the same label, new text
    wait_for(
        lambda: f"overlaps the body by {_mm(overlap)}" in studio.gui.fit.picked.content,
        what="the panel line's new figure",
    )
    assert session.errors == []


# -- the rolling studio ---------------------------------------------------------------------


def _world_points(scene, i: int) -> np.ndarray:
    """Hip, knee, foot of leg ``i`` in the scene's world frame (robot ∘ legs ∘ leg frame)."""

    def pose(h):
        return tf.SE3.from_rotation_and_translation(
            tf.SO3(np.asarray(h.wxyz)), np.asarray(h.position)
        ).as_matrix()

    T = pose(scene.robot) @ pose(scene.legs) @ pose(scene.leg_frames[i])
    return np.array([(T @ np.append(np.asarray(s.position), 1.0))[:3] for s in scene.joints[i]])


def _click_node(browser, session, node: str, pos, origin, direction) -> None:
    ray = dict(ray_origin=tuple(map(float, origin)), ray_direction=tuple(map(float, direction)))
    browser.send(
        _messages.SceneNodeClickMessage(
            name=node,
            instance_index=None,
            screen_pos=pos,
            modifier=None,
            owner=str(session.client_id),
            **ray,
        )
    )
    browser.send(
        _messages.ScenePointerMessage(event_type="click", screen_pos=(pos,), modifier=None, **ray)
    )


def test_a_rolling_leg_names_itself_with_its_angles_and_holding_torque(viewer, repo):
    """The hip motor's holding torque at rest is gravity's moment about the hip:
    T = −g Σ m_k (x_k − x_hip) over link 1 (mid), knee motor, link 2 (mid), end weight."""
    design = repo.create(new_design("sqr", None, name="Rolling names"))
    browser, session = open_session(viewer, upstream_path(design.id))
    try:
        studio = session.view
        d = studio.rolling
        scene = session.client.scene
        i, leg = 1, d.legs[1]
        hip, knee, foot = d.joint_positions()[i]
        masses = ((leg.m1, (hip + knee) / 2), (leg.m_knee, knee), (leg.m2, (knee + foot) / 2))
        masses += ((leg.m_end, foot),)
        holding = -G_STD * sum(m * (p[0] - hip[0]) for m, p in masses)

        node = f"{rs.NODE_LEGS}/leg{i}/link1"
        pts = _world_points(studio.scene, i)
        mid = (pts[0] + pts[1]) / 2
        _click_node(browser, session, node, (0.5, 0.5), mid + (0, -0.3, 0), (0, 1, 0))
        label_node = f"{node}/{pl.LABEL_SUFFIX}"
        wait_for(lambda: scene.get_handle_by_name(label_node) is not None, what="the label")
        text = scene.get_handle_by_name(label_node).text
        lines = text.splitlines()
        assert lines[0] == f"{leg.name} (leg {i + 1}): link 1 (hip to knee)"
        assert f"hip {math.degrees(leg.hip_angle):.1f}°" in lines
        knee_angle = math.pi if d.state == "closed" else leg.knee_angle
        assert any(line.startswith(f"knee {math.degrees(knee_angle):.1f}°") for line in lines)
        assert f"l1 {leg.l1 * 1e3:.1f} mm, {leg.m1 * 1e3:.0f} g" in lines
        torque = next(line for line in lines if line.startswith("hip holding torque"))
        shown = float(torque.split("at rest ")[1].split(" mN·m")[0])
        assert shown == pytest.approx(holding * 1e3, rel=1e-3)
        wait_for(lambda: studio.names.line.visible, what="the panel line")
        assert f"**{leg.name} (leg {i + 1}): link 1 (hip to knee)**" in studio.names.line.content

        # the leg's hip turned: the label follows the design (one label, new text)
        sent = studio.names.picker.labels_sent
        browser.set_value(studio.gui.hips[i], 50.0)
        wait_for(
            lambda: "hip 50.0°" in scene.get_handle_by_name(label_node).text.splitlines(),
            what="the new hip angle in the label",
        )
        assert studio.names.picker.labels_sent == sent
        pts = _world_points(studio.scene, i)

        # through the see-through lower half-shell: a ray through another leg's hip-knee
        # link (across it, in the leg's plane) names that leg's link
        j = 2
        a, b = _world_points(studio.scene, j)[:2]
        mid = (a + b) / 2
        side = np.cross(b - a, (0.0, 1.0, 0.0))
        side /= np.linalg.norm(side)
        _click_node(browser, session, rs.NODE_LOWER, (0.3, 0.7), mid - 0.5 * side, side)
        links = [f"{rs.NODE_LEGS}/leg{j}/link{k}" for k in (1, 2)]  # closed: link 2 folded
        wait_for(  # along link 1
            lambda: any(scene.get_handle_by_name(f"{n}/{pl.LABEL_SUFFIX}") for n in links),
            what="the other leg's link named",
        )
        assert scene.get_handle_by_name(label_node) is None

        # the shell itself, the ray passing by the legs: the half-shell and its radii
        far = np.array([0.0, 0.0, -d.shell.R1 * 0.99])
        _click_node(browser, session, rs.NODE_LOWER, (0.6, 0.9), far + (0, -1, 0), (0, 1, 0))
        shell = f"{rs.NODE_LOWER}/{pl.LABEL_SUFFIX}"
        wait_for(lambda: scene.get_handle_by_name(shell) is not None, what="the shell named")
        text = scene.get_handle_by_name(shell).text
        assert text.splitlines()[0] == "lower half-shell"
        assert f"R1 {d.shell.R1 * 1e3:.1f} mm outside, R2 {d.shell.R2 * 1e3:.1f} mm inside" in text
        _click_background(browser)
        wait_for(lambda: scene.get_handle_by_name(shell) is None, what="cleared")
        assert session.errors == []
    finally:
        browser.close()


def test_rolling_words_of_leg_masses_and_of_an_open_lid():
    masses = [LegMass(mass=0.15, position=(0.02, y, -0.06)) for y in (0.04, -0.04, 0.03, -0.03)]
    design = RollingDesign(family="sqr", leg_masses=masses)
    text = plr.rolling_part_text(f"{rs.NODE_LEGS}/leg2/mass", design)
    assert text == pl.PartText("mass 3", ("150 g at (20.0, 30.0, -60.0) mm",))
    assert plr.rolling_part_text(f"{rs.NODE_LEGS}/leg2/link1", design) is None  # no links
    assert plr.rolling_part_text("/robot/cm", design) is None  # not a part

    opened = new_design("sqr", None, name="open").rolling.with_state("open")
    lid = plr.rolling_part_text(rs.NODE_UPPER, opened)
    assert lid.title == "lid (upper half-shell)"
    angle = math.degrees(opened.shell.open_angle)
    assert f"opened {angle:.1f}° about the rear hinge" in lid.facts
    crossings = [c for c in pose_crossings(opened) if c.half == "upper"]
    assert [f for f in lid.facts if "passes through" in f] == [c.words() for c in crossings]
    assert "closed" in plr.rolling_part_text(rs.NODE_UPPER, opened.with_state("closed")).facts


def test_rolling_legs_rebuilt_are_clickable_and_the_shell_still_once(viewer, repo):
    """Another kind of legs (masses instead of links) replaces the legs' nodes: the new ones
    name themselves, and a half-shell still answers a click once (a second callback would
    pick and clear it in one click)."""
    design = repo.create(new_design("sqr", None, name="Rolling rebuilt"))
    browser, session = open_session(viewer, upstream_path(design.id))
    try:
        studio = session.view
        scene = session.client.scene
        masses = [LegMass(mass=0.15, position=(0.02, y, -0.06)) for y in (0.04, -0.04, 0.03, -0.03)]
        with session.lock:
            studio.scene.set_geometry(rr.geometry(RollingDesign(family="sqr", leg_masses=masses)))
            studio.names.refresh(RollingDesign(family="sqr", leg_masses=masses))
        node = f"{rs.NODE_LEGS}/leg0/mass"
        _click_node(browser, session, node, (0.2, 0.2), (0, -1, -0.06), (0, 1, 0))
        wait_for(lambda: scene.get_handle_by_name(f"{node}/{pl.LABEL_SUFFIX}"), what="mass 1")
        far = (0.0, -1.0, -0.9 * studio.geometry.R1)
        _click_node(browser, session, rs.NODE_LOWER, (0.6, 0.9), far, (0, 1, 0))
        shell = f"{rs.NODE_LOWER}/{pl.LABEL_SUFFIX}"
        wait_for(lambda: scene.get_handle_by_name(shell), what="the shell named")
        time.sleep(0.2)  # a second callback of the same click would have cleared it by now
        assert scene.get_handle_by_name(shell) is not None
        assert studio.names.picker.picked == rs.NODE_LOWER
        assert session.errors == []
    finally:
        browser.close()


def test_in_the_elbow_the_label_says_where_the_worst_part_is(viewer, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    studio = session.view
    gui, scene = studio.gui.fit, session.client.scene
    browser.set_value(gui.bend_radius, 400.0)
    wait_for(lambda: studio.fitting.elbow.bend_radius == pytest.approx(0.4), what="the elbow")
    d = session.design.tracked
    expected = run.elbow_check(d.mechanism, d.joints, d.pipe, studio.fitting.elbow)
    worst = expected.where["part"]
    browser.click(gui.animate)
    wait_for(lambda: studio.fitting.elbow_result is not None, what="the elbow checked")

    _click_part(browser, session, worst)
    node = f"{NODE_MECH}/{worst}/{pl.LABEL_SUFFIX}"
    words = f"in the elbow: the worst part, {_mm(expected.worst_clearance)} at its worst"
    wait_for(
        lambda: (h := scene.get_handle_by_name(node)) is not None and words in h.text,
        what="the worst part's label",
    )
    _click_part(browser, session, "body", pos=(0.7, 0.2))
    body = f"{NODE_MECH}/body/{pl.LABEL_SUFFIX}"
    wait_for(
        lambda: (
            (h := scene.get_handle_by_name(body)) is not None
            and h.text.endswith(f"in the elbow: the worst part is the {worst.replace('_', ' ')}")
        ),
        what="the body's label",
    )
    browser.click(gui.straight)  # back to the straight pipe: the straight pipe's words only
    wait_for(lambda: "in the elbow" not in scene.get_handle_by_name(body).text, what="straight")
    assert session.errors == []


def test_a_track_pushed_beyond_the_treads_says_by_how_much():
    """Vertical Ø230 with the joints that press Ø250: centred, each running surface goes
    (250 − 230) / 2 = 10 mm further out than in Ø250, beyond the wall by more than the treads'
    1 mm allowance; the label gives both amounts."""
    mech, joints = Mechanism(), Joints()
    wide = check_fit(mech, joints, Pipe(diameter=0.25, orientation="vertical"))
    fit = check_fit(mech, joints, Pipe(diameter=0.23, orientation="vertical"))
    track = next(t for t in fit.tracks if t.side == "left")
    assert track.gap == pytest.approx(wide.tracks[0].gap - 0.010, abs=1e-9)
    assert track.gap < -1e-3 - 1e-4
    text = pl.tracked_part_text("left_track", "left_track", fit)
    assert text.facts[0] == f"running surface {_mm(-track.gap)} beyond the {track.wall} wall"
    beyond = -(track.gap + 1e-3)  # what the treads do not absorb
    assert f"closest: running surface {_mm(beyond)} beyond the treads' allowance" in text.facts
