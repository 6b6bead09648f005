"""The studio in a real browser: landing page, scene, simulation and playback, two sessions."""

from __future__ import annotations

import re

import pytest

from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from tests.browser.conftest import (
    capture_scene,
    node_position,
    screenshot,
    studio_session,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)  # left part of the viewport: the 3D view, not the GUI panel


def _capture_robot(page, frame, artifacts, name: str):
    """Screenshot once the scene shows, with the robot's parts (coloured by clearance)."""
    from PIL import Image

    path = capture_scene(page, frame, artifacts, name, SCENE_BOX, robot=False)
    with Image.open(path) as img:
        pixels = list(img.convert("RGB").crop(SCENE_BOX).get_flattened_data())
    coloured = sum(1 for r, g, b in pixels if max(r, g, b) - min(r, g, b) > 60)
    assert coloured > 1500, f"{name}: the robot is not visible ({coloured} coloured pixels)"
    return path


def test_landing_page_opens_the_studio(live, new_page, artifacts):
    page = new_page()
    page.goto(live.base_url + "/")
    page.get_by_role("heading", name=re.compile("Tracked in-pipe robot")).wait_for()
    preset = page.locator("li.preset[data-preset='paper-section-8']")
    preset.wait_for()
    assert "Matlab Simulink" in preset.inner_text()
    # The rolling quadrupeds list their presets, each with its own "Open in studio".
    rolling = page.locator("#family-quadrupeds li.preset")
    rolling.first.wait_for()
    assert {rolling.nth(i).get_attribute("data-preset") for i in range(rolling.count())} >= {
        "sqr-default",
        "sqr-prototype",
        "cqr-default",
    }
    page.fill("#design-name", "Landing test robot")
    screenshot(page, artifacts, "01-landing")

    preset.get_by_role("button", name="Open in studio").click()
    page.wait_for_url(re.compile(r"/studio/[0-9a-f]{32}$"))
    design_id = page.url.rsplit("/", 1)[1]
    status, design = live.request("GET", f"/api/designs/{design_id}")
    assert status == 200 and design["tracked"]["preset"] == "paper-section-8"
    assert page.locator("#design-name").inner_text() == "Landing test robot"
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    assert studio_session(live, design_id).design.name == "Landing test robot"
    _capture_robot(page, frame, artifacts, "01-studio-from-landing")

    # the new design is listed on the landing page, with a link back to it
    page.get_by_role("link", name="← Locomotion Studio").click()
    row = page.locator(f"tr[data-design-id='{design_id}']")
    row.wait_for()
    assert "Landing test robot" in row.inner_text()


def test_scene_shows_the_robot(open_studio, artifacts):
    studio = open_studio("Scene test", nodes=ts.ROBOT_NODES + (ts.NODE_PIPE, ts.NODE_GRID))
    page, frame, session = studio.page, studio.frame, studio.session
    names = [ts.NODE_TRACK_1, ts.NODE_TRACK_2, ts.NODE_PIPE]
    state = frame.evaluate(
        "(names) => { const s = window.__viserSceneTree.getState();"
        " return names.map((n) => s[n].message.type); }",
        names,
    )
    assert state == ["MeshMessage"] * 3  # the mechanism's parts and the core's pipe mesh
    fit = session.view.scene.fit
    for name, handle in (
        (ts.NODE_TRACK_1, fit.parts["right_track"]),
        (ts.NODE_TRACK_2, fit.parts["left_track"]),
    ):
        assert node_position(frame, name) == pytest.approx(list(handle.position), abs=1e-6)
    assert node_position(frame, ts.NODE_TRACK_1)[1] < 0  # track 1 is the right track (−y body)
    _capture_robot(page, frame, artifacts, "02-scene")


def test_run_plots_and_moves_the_robot(open_studio, artifacts):
    studio = open_studio("Run test")
    page, frame, session = studio.page, studio.frame, studio.session

    frame.get_by_role("tab", name="Simulate").click()
    frame.get_by_label("t_end [s]").fill("3")
    wait_for(lambda: session.design.tracked.simulation.t_end == 3.0, what="t_end saved")
    frame.get_by_role("button", name="Run").click()
    frame.locator(".uplot canvas").first.wait_for(state="visible")
    # the plots arrive one message each: the first may be drawn before the others
    wait_for(lambda: frame.locator(".uplot").count() == 5, what="five plots (the wall too)")
    frame.get_by_text("Displacement of C [m]").wait_for(state="visible")
    wait_for(lambda: session.view.runs >= 1, what="the run")
    assert session.errors == []

    y0 = node_position(frame, ts.NODE_ROBOT)[1]
    # a quarter speed: the 3 s run plays for 12 s, so that a loaded machine still pauses it
    # mid-run (Play reads the speed widget, also when it was set from Python)
    session.view.gui.speed.value = "0.25×"
    frame.get_by_role("button", name="Play").click()
    wait_js(
        frame,
        f"() => window.__viserMutable.nodeRefFromName['{ts.NODE_ROBOT}'].position.y > {y0} + 0.05",
        what="the robot to move forward",
    )
    assert session.view.playback.playing or session.view.playback.time > 0
    # dispatch_event: a real DOM click on the button, without Playwright's wait for two
    # identical animation frames, which takes seconds while software WebGL animates.
    frame.get_by_role("button", name="Pause").dispatch_event("click")
    wait_for(lambda: not session.view.playback.playing, what="pause")
    paused_at = session.view.playback.time
    assert 0 < paused_at < 3.0  # paused mid-run, not at the end
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{ts.NODE_ROBOT}'].position.y"
        f" - {session.view.scene.robot.position[1]}) < 1e-6",
        what="the browser to show the paused pose",
    )
    _capture_robot(page, frame, artifacts, "03-run-and-play")
    frame.locator(".uplot").nth(1).scroll_into_view_if_needed()
    screenshot(page, artifacts, "03b-plots")


def test_two_sessions_do_not_share_state(live, new_page, artifacts):
    design = live.create_design("Two sessions")
    page_a, page_b = new_page(), new_page()
    page_a.goto(f"{live.base_url}/studio/{design['id']}")
    page_b.goto(f"{live.base_url}/studio/{design['id']}")
    frame_a, frame_b = viewer_frame(page_a), viewer_frame(page_b)
    wait_for_scene(frame_a, ts.ROBOT_NODES)
    wait_for_scene(frame_b, ts.ROBOT_NODES)

    def built() -> list:
        ours = [s for s in live.viewer.sessions().values() if s.design_id == design["id"]]
        return ours if len(ours) == 2 and all(s.built.is_set() and s.view for s in ours) else []

    sessions = wait_for(built, what="two sessions built")
    assert len(sessions) == 2
    clients = live.viewer.server.get_clients()
    assert {s.client_id for s in sessions} <= set(clients)

    h_a = frame_a.get_by_label("H [mm]")
    h_a.fill("150")
    h_a.press("Tab")
    a = wait_for(
        lambda: next((s for s in sessions if s.view.gui.params["H"].value == 150.0), None),
        what="A's H",
    )
    b = next(s for s in sessions if s is not a)
    frame_a.get_by_role("tab", name="Fit").click()
    box = frame_a.locator(f"[id='{a.view.gui.fit.joints['left_arm']._impl.uuid}']")
    box.locator("xpath=..").locator("input[type=text]").fill("80")
    box.locator("xpath=..").locator("input[type=text]").press("Enter")
    red = ",".join(map(str, fs.RED))
    wait_js(
        frame_a,
        f"() => Array.from(window.__viserSceneTree.getState()['{ts.NODE_BODY}'].message.props.color).join(',') === '{red}'",
        what="A's body red (left arm raised)",
    )
    assert float(frame_b.get_by_label("H [mm]").input_value()) == pytest.approx(120.0)
    assert b.view.scene.fit.colour_of("body") == fs.clearance_shade(  # B's robot is untouched
        next(v.clearance for v in b.view.fitting.view.fit.verdicts if v.name == "body")
    )
    assert a.view.gui.params["H"].value == pytest.approx(150.0)
    assert b.view.gui.params["H"].value == pytest.approx(120.0)
    assert a.client.scene is not b.client.scene
    _capture_robot(page_a, frame_a, artifacts, "04-session-a")
    _capture_robot(page_b, frame_b, artifacts, "04-session-b")

    page_a.context.close()  # a closed tab releases its session
    wait_for(lambda: a.disposed.is_set(), what="A released")
    assert a.client_id not in live.viewer.server.get_clients()
    assert b.client_id in live.viewer.server.get_clients() and not b.closed.is_set()
