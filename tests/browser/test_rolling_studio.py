"""The rolling quadrupeds' studio in a real browser: landing page → SQR studio, the scene
(shell, legs, CM marker), a hip slider moving θ_mc, the constant-speed, square and circular
runs played back (the run set-up surviving a reload), the crawl gait animating. Screenshots in test-artifacts/browser/ (look at them)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from app.viewer import rolling_scene as rs
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    node_position,
    screenshot,
    studio_session,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)  # the 3D view left of the GUI panel
NODES = (rs.NODE_LOWER, rs.NODE_UPPER, rs.NODE_LEGS, rs.NODE_CM, f"{rs.NODE_LEGS}/leg0/link1")


def _colour_counts(path: Path, box: tuple[int, int, int, int]) -> dict[str, int]:
    """Pixels of the legs' orange, the CM/trace red and the shell's blue in the 3D area."""
    from PIL import Image

    with Image.open(path) as img:
        pixels = list(img.convert("RGB").crop(box).get_flattened_data())
    return {
        "legs": sum(1 for r, g, b in pixels if r > 150 and r - b > 70 and 60 < g < r - 25),
        "red": sum(1 for r, g, b in pixels if r > 170 and g < 90 and b < 110),
        "shell": sum(1 for r, g, b in pixels if b > r + 30 and b > 120 and g > r),
    }


def _readout(frame: Any) -> str:
    return frame.get_by_text(re.compile(r"θ_mc = -?[0-9.]+°")).first.inner_text()


def _open_studio(open_studio: Any, name: str) -> tuple[Any, Any, Any]:
    studio = open_studio(name, family="sqr", nodes=NODES)
    return studio.page, studio.frame, studio.session


def test_landing_opens_sqr_studio_and_hip_slider_moves_the_cm(live, new_page, artifacts):
    page = new_page()
    page.goto(live.base_url + "/")
    card = page.locator("#family-quadrupeds")
    card.get_by_role("heading", name=re.compile("Rolling quadrupeds")).wait_for()
    for name in ("sqr-default", "sqr-prototype", "cqr-default"):
        card.locator(f"li.preset[data-preset='{name}']").wait_for()
    assert (
        card.locator("li.preset[data-preset='cqr-default']").get_attribute("data-family") == "cqr"
    )
    page.fill("#rolling-design-name", "Landing SQR")
    screenshot(page, artifacts, "rolling-01-landing")

    card.locator("li.preset[data-preset='sqr-default']").get_by_role(
        "button", name="Open in studio"
    ).click()
    page.wait_for_url(re.compile(r"/studio/[0-9a-f]{32}$"))
    design_id = page.url.rsplit("/", 1)[1]
    status, design = live.request("GET", f"/api/designs/{design_id}")
    assert status == 200 and design["family"] == "sqr" and design["name"] == "Landing SQR"
    wait_js(page, "() => document.getElementById('tagline').textContent.includes('SQR')")

    frame = viewer_frame(page)
    wait_for_scene(frame, NODES + (rs.NODE_CM_ARM, rs.NODE_GRID))
    session = studio_session(live, design_id)
    state = frame.evaluate(
        "() => { const s = window.__viserSceneTree.getState();"
        f" return ['{rs.NODE_LOWER}', '{rs.NODE_CM}'].map((n) => s[n].message); }}"
    )
    lower, cm = state
    assert lower["type"] == "MeshMessage" and lower["props"]["scale"] == pytest.approx([0.12] * 3)
    assert cm["type"] == "IcosphereMessage"
    expected_cm = list(session.view.geometry.mc)
    assert node_position(frame, rs.NODE_CM) == pytest.approx(expected_cm, abs=1e-6)
    knee = node_position(frame, f"{rs.NODE_LEGS}/leg0/knee")
    assert knee == pytest.approx(list(session.design.rolling.joint_positions()[0, 1]), abs=1e-6)
    path = capture_scene(page, frame, artifacts, "rolling-02-studio-scene", SCENE_BOX, robot=False)
    counts = _colour_counts(path, SCENE_BOX)
    assert counts["legs"] > 150 and counts["red"] > 40 and counts["shell"] > 500, counts

    before = _readout(frame)
    assert "θ_mc = 19.11°" in before
    # drag the front-left hip's thumb to the right (30° → about 60°)
    uuid = session.view.gui.hips[0]._impl.uuid
    thumb = frame.locator(f"[id='{uuid}'] [role=slider]").bounding_box()
    track = frame.locator(f"[id='{uuid}']").bounding_box()
    x, y = thumb["x"] + thumb["width"] / 2, thumb["y"] + thumb["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + track["width"] / 12, y, steps=4)
    page.mouse.up()
    wait_for(lambda: session.design.rolling.legs[0].hip_angle > 0.6, what="the hip saved (≥ 35°)")
    wait_js(
        frame,
        "() => !!Array.from(document.querySelectorAll('p, strong, span'))"
        ".find((n) => /θ_mc = 2[0-9.]+°/.test(n.textContent))",
        what="θ_mc to change in the panel",
    )

    def shows_the_session_value() -> bool:  # the drag's last update may still be on its way
        theta = session.view.analysis.rigorous["theta_mc"]
        return f"θ_mc = {math.degrees(theta):.2f}°" in _readout(frame)

    wait_for(shows_the_session_value, what="the panel to show the session's θ_mc")
    assert _readout(frame) != before
    knee_after = node_position(frame, f"{rs.NODE_LEGS}/leg0/knee")
    assert knee_after != pytest.approx(knee, abs=1e-6)  # the leg moved in the browser
    assert session.errors == []
    capture_scene(page, frame, artifacts, "rolling-03-hip-moved", SCENE_BOX, robot=False)

    # paper vs rigorous, side by side, for the moved hip
    frame.get_by_role("tab", name="Rolling").click()
    table = frame.locator("table").filter(has_text="rigorous").first
    table.wait_for()
    text = table.inner_text()
    a = session.view.analysis
    assert "paper" in text and f"{a.rigorous['phi_ddot']:.4g}" in text
    assert f"{a.paper['phi_ddot']:.4g}" in text
    screenshot(page, artifacts, "rolling-03b-paper-vs-rigorous")


def test_square_run_plays_with_the_path_traced(open_studio, artifacts):
    page, frame, session = _open_studio(open_studio, "Square run")
    close_webgl_notice(frame)
    frame.get_by_role("tab", name="Runs").click()
    # the motion-function editor shows a syntax error inline, where it is
    frame.get_by_label("Run", exact=True).click()
    frame.get_by_role("option", name="Motor functions").click()
    # (viser 1.1.1 gives text inputs no id for their label: find the input in its row)
    label = frame.locator("label").filter(has_text=re.compile(r"^Motor 2\(time\)$")).first
    box = label.locator("xpath=ancestor::div[2]").locator("input, textarea").first
    box.fill("IF(time-19: 1, 5, 0")
    box.press("Enter")
    frame.get_by_text(re.compile("column [0-9]+")).first.wait_for()
    gui = session.view.gui
    assert gui.function_messages[1].visible and "^" in gui.function_messages[1].content
    screenshot(page, artifacts, "rolling-04a-function-error")

    frame.get_by_label("Run", exact=True).click()
    frame.get_by_role("option", name="Square path (paper)").click()
    wait_for(lambda: session.view.gui.t_end.value == 80.0, what="the square run's t_end")
    frame.get_by_role("button", name="Run", exact=True).click()
    frame.locator(".uplot canvas").first.wait_for(state="visible")
    wait_for(lambda: session.view.jobs >= 1, timeout=30, what="the square run")
    assert session.errors == [] and session.view.run_result.kind == "square"
    # the plots arrive one message each: the first may be drawn before the others
    wait_for(lambda: frame.locator(".uplot").count() == 5, what="the five plots")
    wait_js(frame, f"() => '{rs.NODE_PATH}' in window.__viserSceneTree.getState()", what="path")

    x0 = node_position(frame, rs.NODE_ROBOT)[0]
    frame.get_by_role("button", name="Play").first.click()
    wait_js(
        frame,
        f"() => window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.x > {x0} + 0.05",
        what="the robot to roll",
    )
    frame.get_by_role("button", name="Pause").first.dispatch_event("click")
    wait_for(lambda: not session.view.playback.playing, what="pause")
    session.call(session.view.playback.seek, 50.0)  # two sides and a half of the square
    r = session.view.run_result
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.y"
        f" - {session.view.scene.robot.position[1]}) < 1e-6",
        what="the browser to show t = 50 s",
    )
    assert session.view.scene.robot.position[1] > 2.0  # on the square's third side
    assert f"{rs.NODE_TRACE}" in frame.evaluate(
        "() => Object.keys(window.__viserSceneTree.getState())"
    )
    assert r.extras["summary"]["corners"]
    path = capture_scene(page, frame, artifacts, "rolling-04-square-run", SCENE_BOX, robot=False)
    counts = _colour_counts(path, SCENE_BOX)
    assert counts["red"] > 150, counts  # the traced path
    frame.locator(".uplot").nth(0).scroll_into_view_if_needed()
    screenshot(page, artifacts, "rolling-05-run-plots")


def _choose_run(frame: Any, label: str) -> None:
    frame.get_by_label("Run", exact=True).click()
    frame.get_by_role("option", name=label).click()


def _robot_x_y(frame: Any) -> tuple[float, float]:
    x, y, _ = node_position(frame, rs.NODE_ROBOT)
    return x, y


def test_constant_and_circular_runs_play_and_the_run_set_up_survives_a_reload(
    live, open_studio, artifacts
):
    page, frame, session = _open_studio(open_studio, "Constant and circle runs")
    close_webgl_notice(frame)
    frame.get_by_role("tab", name="Runs").click()

    # constant motor speed (the default run): rolls straight along +x
    frame.get_by_role("button", name="Run", exact=True).click()
    wait_for(lambda: session.view.jobs >= 1, timeout=30, what="the constant run")
    assert session.errors == [] and session.view.run_result.kind == "constant"
    frame.get_by_text(re.compile("ω·R1")).first.wait_for()
    wait_for(lambda: frame.locator(".uplot").count() == 5, what="the five plots")
    r = session.view.run_result
    session.call(session.view.playback.seek, float(r.t[-1]))
    wait_js(
        frame,
        f"() => window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.x > "
        f"{float(r.x[-1]) - 1e-6}",
        what="the browser to show the end of the constant run",
    )
    x, y = _robot_x_y(frame)
    assert x == pytest.approx(float(r.x[-1]), abs=1e-6) and abs(y) < 1e-3 * x  # straight
    screenshot(page, artifacts, "rolling-06-constant-run")

    # circular path: the tilted legs turn it
    _choose_run(frame, "Circular path (tilt λ)")
    wait_for(lambda: session.view.gui.circle_folder.visible, what="the circle inputs")
    frame.get_by_role("button", name="Run", exact=True).click()
    wait_for(lambda: session.view.jobs >= 2, timeout=60, what="the circular run")
    assert session.errors == [] and session.view.run_result.kind == "circle"
    frame.get_by_text(re.compile("quasi-static R1/tan λ")).first.wait_for()
    c = session.view.run_result
    half = float(c.t[len(c.t) // 2])
    session.call(session.view.playback.seek, half)
    i = int(np.searchsorted(c.t, half))
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.y"
        f" - {float(np.interp(half, c.t, c.y))}) < 1e-6",
        what="the browser to show the circle run's middle",
    )
    # off the straight line by the turned heading (the path bends to one side)
    assert abs(c.heading[i] - c.heading[0]) > 0.1 and abs(_robot_x_y(frame)[1]) > 1e-3
    capture_scene(page, frame, artifacts, "rolling-07-circle-run", SCENE_BOX, robot=False)

    # the run set-up is part of the design: a reload shows the circular run again
    design_id = session.design_id
    wait_for(
        lambda: (
            live.request("GET", f"/api/designs/{design_id}")[1]["rolling"]["setup"]["run"]["kind"]
            == "circle"
        ),
        what="the run kind saved",
    )
    page.reload()
    frame = viewer_frame(page)
    wait_for_scene(frame, NODES)
    reloaded = studio_session(live, design_id, lambda s: s is not session)
    assert reloaded.view.gui.run_kind.value == "Circular path (tilt λ)"
    frame.get_by_role("tab", name="Runs").click()
    assert frame.get_by_label("Run", exact=True).input_value() == "Circular path (tilt λ)"


def test_gait_view_animates(open_studio, artifacts):
    page, frame, session = _open_studio(open_studio, "Gait")
    close_webgl_notice(frame)
    frame.get_by_role("tab", name="Walk").click()
    frame.get_by_role("button", name="Walk", exact=True).click()
    wait_for(lambda: session.view.jobs >= 1, what="the gait")
    assert session.errors == [] and session.view.walk_result.min_margin > 0
    frame.get_by_text("statically stable throughout").wait_for()
    start = node_position(frame, rs.NODE_ROBOT)
    assert start[2] == pytest.approx(0.13, abs=1e-6)  # the body stands on its legs
    foot0 = node_position(frame, f"{rs.NODE_LEGS}/leg2/foot")
    frame.get_by_role("button", name="Play").last.click()
    wait_js(
        frame,
        f"() => window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.x"
        f" > {start[0]} + 0.02",
        what="the body to walk forward",
    )
    assert node_position(frame, f"{rs.NODE_LEGS}/leg2/foot") != pytest.approx(foot0, abs=1e-6)
    wait_js(frame, f"() => '{rs.NODE_SUPPORT}' in window.__viserSceneTree.getState()")
    frame.get_by_role("button", name="Pause").last.dispatch_event("click")
    wait_for(lambda: not session.view.playback.playing, what="pause")
    session.call(session.view.playback.seek, 2.25)  # mid-swing: three feet down
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.x"
        f" - {session.view.scene.robot.position[0]}) < 1e-6",
        what="the browser to show t = 2.25 s",
    )
    path = capture_scene(page, frame, artifacts, "rolling-06-gait", SCENE_BOX, robot=False)
    counts = _colour_counts(path, SCENE_BOX)
    assert counts["legs"] > 150 and counts["red"] > 30, counts


def test_cqr_opens_its_shell(open_studio, artifacts):
    studio = open_studio("CQR", family="cqr", nodes=NODES)
    page, frame, session = studio.page, studio.frame, studio.session
    scale = frame.evaluate(
        f"() => window.__viserSceneTree.getState()['{rs.NODE_LOWER}'].message.props.scale"
    )
    assert scale == pytest.approx([0.12, 0.2, 0.12])  # hemi-cylinder: R1, length, R1
    close_webgl_notice(frame)
    frame.get_by_label("State", exact=True).click()
    frame.get_by_role("option", name="open").click()
    wait_for(lambda: session.design.rolling.state == "open", what="the open state saved")
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{rs.NODE_HINGE}'].quaternion.y)"
        " > 0.4",
        what="the lid to open in the browser",
    )
    assert session.errors == []
    path = capture_scene(page, frame, artifacts, "rolling-07-cqr-open", SCENE_BOX, robot=False)
    counts = _colour_counts(path, SCENE_BOX)
    assert counts["legs"] > 150 and counts["shell"] > 500, counts
