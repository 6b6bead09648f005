"""The run in the pipe in a real browser: the spiral's wall contact marked on the plots and
the touching part red at that instant of playback; the pipe switched to vertical and γ
following it."""

from __future__ import annotations

import math

import pytest

from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    screenshot,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)
PREFIX = ts.NODE_MECH + "/"
SPIRAL = ["IF(time-1: 0, 0.3, 0.2)", 0.2]


def _colour_js(part: str) -> str:
    return (
        "() => Array.from(window.__viserSceneTree.getState()"
        f"['{PREFIX}{part}'].message.props.color).join(',')"
    )


def test_spiral_contact_marked_and_part_red_then_vertical_pipe(live, open_studio, artifacts):
    design = live.create_design("Spiral in the pipe")
    # the spiral of the report: M_n1 = IF(time-1: 0, 0.3, 0.2), M_n2 = 0.2, for 3 s
    simulation = {**design["tracked"]["simulation"], "torques": SPIRAL, "t_end": 3.0}
    status, design = live.request(
        "PUT",
        f"/api/designs/{design['id']}",
        {
            "revision": design["revision"],
            "tracked": {**design["tracked"], "simulation": simulation},
        },
    )
    assert status == 200, design
    # a run and its re-run on a loaded 2-core machine
    opened = open_studio(design=design, timeout_ms=60_000)
    page, frame, session = opened.page, opened.frame, opened.session
    studio = session.view
    close_webgl_notice(frame)
    frame.get_by_role("tab", name="Simulate").click(force=True)
    frame.get_by_text("γ = 0°", exact=False).first.wait_for()  # the pipe is horizontal

    frame.get_by_role("button", name="Run").click()
    wait_for(lambda: studio.runs >= 1, what="the run")
    assert session.errors == []
    run = studio.run
    first = run.contacts[0]
    assert run.stopped_at == first.time and first.clearance < 0
    # the contact is said in words and marked on every plot
    frame.get_by_text(f"At t = {first.time:.3g} s the", exact=False).first.wait_for()
    frame.locator(".uplot canvas").first.wait_for(state="visible")
    # the plots arrive one message each: the first may be drawn before the others
    wait_for(lambda: frame.locator(".uplot").count() == 5, what="the five plots")
    wait_for(  # the marker legends
        lambda: frame.get_by_text("wall contact", exact=True).count() >= 4,
        what="the contact marked on the plots",
    )
    frame.locator(".uplot").first.scroll_into_view_if_needed()
    screenshot(page, artifacts, "40-spiral-contact-plots")

    # playback at the contact instant: the touching part turns red in the browser's scene
    red = ",".join(map(str, fs.RED))
    studio.playback.seek(0.0)
    wait_js(frame, f"() => ({_colour_js(first.part)})() !== '{red}'", what="not red at t = 0")
    studio.gui.follow.value = False  # the camera stays where the test puts it
    studio.playback.seek(first.time)
    wait_js(frame, f"() => ({_colour_js(first.part)})() === '{red}'", what="red at the contact")
    # look from above on the side of the touching part (the left track is behind the body
    # from the default camera on the right)
    at = studio.scene.robot_position()
    side = -1.0 if first.part.startswith("left") else 1.0  # scene x: towards the right track
    studio.client.camera.position = tuple(at + [0.30 * side, -0.25, 0.30])
    studio.client.camera.look_at = tuple(at)
    path = capture_scene(page, frame, artifacts, "41-spiral-contact-red", SCENE_BOX, robot=False)
    from PIL import Image

    with Image.open(path) as img:
        px = list(img.convert("RGB").crop(SCENE_BOX).get_flattened_data())
    assert sum(1 for r, g, b in px if r > 150 and g < 80 and b < 80) > 50, "no red part seen"

    # the pipe turned vertical (Fit tab): γ follows, and the re-run climbs / rolls in it
    frame.get_by_role("tab", name="Fit").click(force=True)
    frame.get_by_label("Orientation").click()
    frame.get_by_role("option", name="vertical").click()
    wait_for(lambda: session.design.tracked.pipe.orientation == "vertical", what="pipe saved")
    frame.get_by_role("tab", name="Simulate").click(force=True)
    frame.get_by_text("γ = 90°", exact=False).first.wait_for()
    wait_for(
        lambda: studio.run is not None and studio.run.gamma == pytest.approx(math.pi / 2),
        what="the re-run at γ = 90°",
    )
    assert studio.run.gamma_source == "pipe"
    screenshot(page, artifacts, "42-vertical-pipe-gamma")
