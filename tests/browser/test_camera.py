"""The camera keeps the robot in view, read from the browser's own camera: after a pipe change
(which also sends the robot back to rest and removes the old run's path), after the elbow
animation, with the "Frame robot" button, and never below the ground."""

from __future__ import annotations

import json

import pytest

from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    node_position,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)

# Where the robot (node ``/robot``) is in the browser's view: normalized device coordinates
# of its origin (|x|, |y| < 1 inside the view), its distance from the camera, and the
# camera's height above the ground grid (along the camera's up direction).
_VIEW_JS = f"""() => {{
    const m = window.__viserMutable, cam = m.camera;
    const at = (name) => m.nodeRefFromName[name].getWorldPosition(cam.position.clone());
    const robot = at('{ts.NODE_ROBOT}');
    const ndc = robot.clone().project(cam);
    const above = cam.position.clone().sub(at('{ts.NODE_GRID}')).dot(cam.up);
    return {{ndc: [ndc.x, ndc.y, ndc.z], distance: robot.distanceTo(cam.position), above}};
}}"""

# the robot near the middle of the view, close enough to be seen as more than a speck
_FRAMED_JS = f"""() => {{
    const v = ({_VIEW_JS})();
    return Math.abs(v.ndc[0]) < 0.4 && Math.abs(v.ndc[1]) < 0.4 && v.ndc[2] < 1
        && v.distance < 1.5 && v.above > 0 ? v : false;
}}"""


def _open(open_studio, name: str):
    studio = open_studio(
        name, nodes=ts.ROBOT_NODES + (fs.NODE_PIPE, ts.NODE_GRID), timeout_ms=60_000
    )
    close_webgl_notice(studio.frame)
    return studio.page, studio.frame, studio.session


def _move_camera(frame, offset_along_up: float, away: float) -> None:
    """Move the browser's camera as an orbit would: ``away`` m further from the robot along
    the view, and ``offset_along_up`` m along the up direction relative to the ground."""
    frame.evaluate(
        f"""() => {{
        const m = window.__viserMutable, cam = m.camera, c = m.cameraControl;
        const robot = m.nodeRefFromName['{ts.NODE_ROBOT}'].getWorldPosition(cam.position.clone());
        const ground = m.nodeRefFromName['{ts.NODE_GRID}'].getWorldPosition(cam.position.clone());
        const dir = cam.position.clone().sub(robot).normalize();
        const p = robot.clone().add(dir.multiplyScalar({away}));
        const height = p.clone().sub(ground).dot(cam.up);
        p.add(cam.up.clone().multiplyScalar({offset_along_up} - height));
        c.setLookAt(p.x, p.y, p.z, robot.x, robot.y, robot.z, false);
    }}"""
    )


def test_pipe_change_sends_the_robot_to_rest_and_frames_it(open_studio, artifacts):
    page, frame, session = _open(open_studio, "Camera after a pipe change")
    studio = session.view
    wait_js(frame, _FRAMED_JS, what="the robot framed on connect")
    studio.gui.auto_rerun.value = False  # the old run's path must go, not be replaced
    frame.get_by_role("tab", name="Simulate").click(force=True)
    frame.get_by_role("button", name="Run").click()
    wait_for(lambda: studio.runs >= 1 and studio.trajectory is not None, what="the run")
    wait_js(
        frame,
        f"() => '{ts.NODE_PATH}' in window.__viserSceneTree.getState()",
        what="the path of C",
    )
    rest = node_position(frame, ts.NODE_ROBOT)
    studio.gui.follow.value = False  # the camera stays behind: the robot drives out of view
    studio.playback.seek(studio.trajectory.t_end)
    moved = studio.scene.robot_position()
    assert abs(moved[1] - rest[1]) > 0.3, "the run did not move the robot far"
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{ts.NODE_ROBOT}'].position.y"
        f" - {moved[1]}) < 1e-6",
        what="the browser to show the end of the run",
    )
    assert not frame.evaluate(_FRAMED_JS), "the robot should have left the view"

    framed = studio.camera.framed
    frame.get_by_role("tab", name="Fit").click(force=True)
    frame.get_by_label("Orientation").click()
    frame.get_by_role("option", name="vertical").click()
    wait_for(lambda: studio.fitting.pipe.orientation == "vertical", what="the vertical pipe")
    wait_for(lambda: studio.camera.framed > framed, what="the view framed")
    at = [float(v) for v in studio.scene.robot_position()]
    assert abs(at[1] - moved[1]) > 0.3, "the robot stayed at the old playback position"
    wait_js(
        frame,
        f"() => {{ const p = window.__viserMutable.nodeRefFromName['{ts.NODE_ROBOT}']"
        f".position.toArray(); const e = {json.dumps(at)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 1e-6); }",
        what="the browser's robot at rest in the vertical pipe",
    )
    wait_js(
        frame,
        f"() => !('{ts.NODE_PATH}' in window.__viserSceneTree.getState())",
        what="the old run's path removed",
    )
    assert studio.playback.trajectory is None and studio.playback.time == 0.0
    view = wait_js(frame, _FRAMED_JS, what="the robot framed in the vertical pipe")
    assert view["above"] > 0
    capture_scene(page, frame, artifacts, "camera-01-vertical-pipe", SCENE_BOX, robot=False)
    assert session.errors == []


def test_frame_robot_button_and_no_orbit_below_the_ground(open_studio, artifacts):
    page, frame, session = _open(open_studio, "Camera button and ground")
    studio = session.view
    wait_js(frame, _FRAMED_JS, what="the robot framed on connect")
    # an orbit that ends 0.2 m below the ground is lifted back above it
    lifts = studio.camera.lifts
    _move_camera(frame, offset_along_up=-0.2, away=0.8)
    wait_for(lambda: studio.camera.lifts > lifts, what="the camera lifted")
    view = wait_js(frame, f"() => {{ const v = ({_VIEW_JS})(); return v.above > 0 ? v : false; }}")
    assert view["above"] < 0.1  # lifted to just above the ground, not reset
    # zoomed far out, the robot a speck: "Frame robot" brings it back
    _move_camera(frame, offset_along_up=3.0, away=12.0)
    wait_js(
        frame,
        f"() => ({_VIEW_JS})().distance > 5",
        what="the camera far away",
    )
    frame.get_by_role("tab", name="View").click(force=True)
    frame.get_by_role("button", name="Frame robot").click()
    wait_js(frame, _FRAMED_JS, what="the robot framed by the button")
    capture_scene(page, frame, artifacts, "camera-02-frame-robot", SCENE_BOX, robot=False)
    assert session.errors == []


def test_elbow_animation_frames_the_elbow(open_studio, artifacts):
    page, frame, session = _open(open_studio, "Camera and elbow")
    studio = session.view
    _move_camera(frame, offset_along_up=2.0, away=10.0)
    wait_js(frame, f"() => ({_VIEW_JS})().distance > 5", what="the camera far away")
    framed = studio.camera.framed
    frame.get_by_role("tab", name="Fit").click(force=True)
    animate = frame.get_by_role("button", name="Animate passage")
    animate.scroll_into_view_if_needed()
    animate.dispatch_event("click")
    wait_for(lambda: studio.camera.framed > framed, what="the elbow framed")
    centre, radius = studio.scene.view_sphere()
    wait_js(
        frame,
        f"() => window.__viserMutable.nodeRefFromName['{fs.NODE_ELBOW}']?.visible",
        what="the elbow shown",
    )
    # the elbow's bounding sphere from the browser's camera: its centre in the middle of the
    # view, at the framing distance (not the far-away camera of before)
    view = wait_js(
        frame,
        f"""() => {{
            const m = window.__viserMutable, cam = m.camera;
            const root = m.nodeRefFromName[''];
            const c = root.localToWorld(cam.position.clone().set({", ".join(map(str, centre))}));
            const ndc = c.clone().project(cam);
            const d = c.distanceTo(cam.position);
            return Math.abs(ndc.x) < 0.2 && Math.abs(ndc.y) < 0.2 && d < {radius} * 5
                ? [ndc.x, ndc.y, d] : false;
        }}""",
        what="the elbow in the middle of the view",
    )
    assert view[2] > radius  # outside the sphere, looking at it
    wait_for(lambda: not studio.fitting.elbow_clock.playing, timeout=20, what="the end")
    capture_scene(page, frame, artifacts, "camera-03-elbow", SCENE_BOX, robot=False)
    assert session.errors == []
