"""The rolling studio's views in a real browser: the ground tilted by the incline, the
legs through the lower half-shell flagged (words, label, red links), the leg-torque view
beside the paper's equations, and a motor-function run drawing four legs apart.
Screenshots in test-artifacts/browser/ (look at them)."""

from __future__ import annotations

import math
import re
from typing import Any

import pytest

from app.viewer import rolling_scene as rs
from app.viewer.rolling_shell_flag import NODE_FLAG_LABEL
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    screenshot,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)  # the 3D view left of the GUI panel
LINK2 = f"{rs.NODE_LEGS}/leg0/link2"
NODES = (rs.NODE_LOWER, rs.NODE_LEGS, rs.NODE_GRID, LINK2)


def _open(live: Any, new_page: Any, name: str, preset: str) -> tuple[Any, Any, Any]:
    family = preset.split("-")[0]
    status, design = live.request(
        "POST", "/api/designs", {"name": name, "family": family, "preset": preset}
    )
    assert status == 201, design
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, NODES)
    session = wait_for(
        lambda: [
            s
            for s in live.viewer.sessions().values()
            if s.design_id == design["id"] and s.built.is_set() and s.view
        ],
        what="the design's session",
    )[-1]
    close_webgl_notice(frame)
    return page, frame, session


def _quaternion(frame: Any, name: str) -> list[float]:
    """A node's live rotation in the browser (w, x, y, z)."""
    return frame.evaluate(
        f"() => {{ const q = window.__viserMutable.nodeRefFromName['{name}'].quaternion;"
        " return [q.w, q.x, q.y, q.z]; }"
    )


def _colour(frame: Any, name: str) -> list[int]:
    return frame.evaluate(
        f"() => Array.from(window.__viserSceneTree.getState()['{name}'].message.props.color)"
    )


def _red_pixels(path: Any, box: tuple[int, int, int, int]) -> int:
    from PIL import Image

    with Image.open(path) as img:
        pixels = list(img.convert("RGB").crop(box).get_flattened_data())
    return sum(1 for r, g, b in pixels if r > 170 and g < 70 and b < 70)


def test_incline_shell_flag_leg_torque_and_four_legs(live, new_page, artifacts):
    page, frame, session = _open(live, new_page, "Views SQR", "sqr-default")
    studio = session.view

    # -- the incline: 20 steps of 0.5° on the Rolling tab's slider tilt the ground by 10°
    frame.get_by_role("tab", name="Rolling").click()
    thumb = frame.locator(f"[id='{studio.gui.gamma._impl.uuid}'] [role=slider]")
    thumb.focus()
    for _ in range(20):
        thumb.press("ArrowRight")
    wait_for(
        lambda: studio.rolling.setup.analysis.gamma == pytest.approx(math.radians(10)),
        what="the incline set",
    )
    half = math.radians(5.0)  # a turn of −10° about y: (cos 5°, 0, −sin 5°, 0)
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{rs.NODE_GRID}'].quaternion.y"
        f" + {math.sin(half)}) < 1e-6",
        what="the ground tilted in the browser",
    )
    assert _quaternion(frame, rs.NODE_GRID) == pytest.approx(
        [math.cos(half), 0.0, -math.sin(half), 0.0], abs=1e-6
    )
    robot = frame.evaluate(
        f"() => window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}'].position.toArray()"
    )
    assert robot == pytest.approx(
        [-0.12 * math.sin(2 * half), 0, 0.12 * math.cos(2 * half)], abs=1e-6
    )
    label = frame.evaluate(
        f"() => window.__viserSceneTree.getState()['{rs.NODE_GROUND_LABEL}'].message.props.text"
    )
    assert "incline γ = 10.0°" in label
    assert _quaternion(frame, rs.NODE_RAMP) == pytest.approx(_quaternion(frame, rs.NODE_GRID))
    capture_scene(page, frame, artifacts, "rolling-views-01-incline", SCENE_BOX, robot=False)

    # -- the leg-torque view (same tab): eqs 15 and 18 beside the complete derivation
    frame.get_by_role("button", name="From the set-up (legs held)").click()
    table = frame.locator("table").filter(has_text="complete, J = 0").first
    table.wait_for()
    table.scroll_into_view_if_needed()
    wait_for(lambda: studio.torque_panel.rows, what="the torque rows")
    rows = studio.torque_panel.rows
    text = table.inner_text()
    assert "eq. 15" in text and "eq. 18" in text and "front-left" in text
    assert f"{rows[0]['eq18'] * 1e3:.4g}" in text and f"{rows[0]['complete'] * 1e3:.4g}" in text
    frame.get_by_text("the static holding torque has the opposite sign").first.wait_for()
    screenshot(page, artifacts, "rolling-views-02-leg-torque")

    # -- the open SQR's legs pass through the lower half-shell: words, label, red links
    frame.get_by_role("tab", name="Design").click()
    frame.get_by_label("State", exact=True).click()
    frame.get_by_role("option", name="open").click()
    frame.get_by_text("pass through the lower half-shell").first.wait_for()
    flag = frame.get_by_text("front-left (leg 1, link 2: 6.4 mm)").first
    assert "pass through the lower half-shell at the design pose" in flag.inner_text()
    wait_js(
        frame,
        f"() => Array.from(window.__viserSceneTree.getState()['{LINK2}'].message.props.color)"
        f".join(',') === '{','.join(map(str, rs.CLASH_COLOR))}'",
        what="the leg's links red",
    )
    assert frame.evaluate(
        f"() => window.__viserSceneTree.getState()['{NODE_FLAG_LABEL}'].message.props.text"
    ).startswith("⚠ front-left through the lower half-shell")
    path = capture_scene(
        page, frame, artifacts, "rolling-views-03-shell-flag", SCENE_BOX, robot=False
    )
    assert _red_pixels(path, SCENE_BOX) > 40  # the red links (and the CM marker)

    frame.get_by_label("State", exact=True).click()
    frame.get_by_role("option", name="closed").click()
    wait_js(
        frame,
        f"() => Array.from(window.__viserSceneTree.getState()['{LINK2}'].message.props.color)"
        f".join(',') === '{','.join(map(str, rs.LEG_COLOR))}'",
        what="the leg's links orange again",
    )

    # -- four legs apart in a motor-function run (motors 1, 2 at +1 rad/s, 3, 4 at −1)
    frame.get_by_role("tab", name="Runs").click()
    frame.get_by_label("Run", exact=True).click()
    frame.get_by_role("option", name="Motor functions").click()
    # the server answers the new kind with its own duration: type once it has taken it
    wait_for(lambda: studio.rolling.setup.run.kind == "functions", what="the run kind saved")
    for i, text in enumerate(("1", "1", "-1", "-1")):
        # (viser 1.1.1 gives text inputs no id for their label: find the input in its row)
        row = frame.locator("label").filter(has_text=re.compile(rf"^Motor {i + 1}\(time\)$"))
        box = row.first.locator("xpath=ancestor::div[2]").locator("input, textarea").first
        box.fill(text)
        box.press("Enter")
        wait_for(lambda i=i, text=text: studio.setup_panel.texts[i] == text, what=f"motor {i + 1}")
    t_end = frame.get_by_label("t_end [s]")
    t_end.fill("3")
    t_end.press("Enter")
    wait_for(
        lambda: (
            studio.gui.t_end.value == 3.0 and studio.setup_panel.texts == ["1", "1", "-1", "-1"]
        ),
        what="the motor functions and t_end typed",
    )
    frame.get_by_role("button", name="Run", exact=True).click()
    wait_for(lambda: studio.jobs >= 1, timeout=30, what="the run")
    assert studio.run_result.kind == "functions" and session.errors == []
    session.call(studio.playback.seek, 3.0)
    r = studio.run_result
    legs = [f"{rs.NODE_LEGS}/leg{i}" for i in range(4)]
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{legs[0]}'].quaternion.w"
        f" - {r.leg_wxyz[-1, 0, 0]}) < 1e-6",
        what="leg 1 at its end-of-run rotation",
    )
    drawn = [_quaternion(frame, name) for name in legs]
    for i in range(4):
        q = r.leg_wxyz[-1, i]
        assert drawn[i] == pytest.approx(list(q), abs=1e-6) or drawn[i] == pytest.approx(
            list(-q), abs=1e-6
        )
    assert drawn[0] != pytest.approx(drawn[1], abs=1e-3)  # not one pendulum
    capture_scene(page, frame, artifacts, "rolling-views-04-four-legs", SCENE_BOX, robot=False)
    assert session.errors == []


def test_cqr_leg_torque_view(live, new_page, artifacts):
    page, frame, session = _open(live, new_page, "Views CQR", "cqr-default")
    frame.get_by_role("tab", name="Rolling").click()
    table = frame.locator("table").filter(has_text="complete, J = 0").first
    table.wait_for()
    table.scroll_into_view_if_needed()
    frame.get_by_text("The paper's CQR (section 2.1)").first.wait_for()
    rows = session.view.torque_panel.rows
    assert len(rows) == 4 and f"{rows[3]['eq15'] * 1e3:.4g}" in table.inner_text()
    screenshot(page, artifacts, "rolling-views-05-cqr-leg-torque")
    assert session.errors == []
