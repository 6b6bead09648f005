"""A reload of the studio page comes back to the same view, for both families: the active tab,
the Fit tab's colour mode (tracked), the camera, the last run's results and the playback time
in them. Each is changed in the browser as a user would (tab clicks, the dropdown, an orbit,
Run, the time slider's keys), the page is reloaded, and each is read back from the new page
(its selected tab, the dropdown, the browser's camera, the robot's drawn pose) and from the
new session (the tracked run is run again; the rolling run is the one this process kept). Screenshots before and after the reload in test-artifacts/browser/."""

from __future__ import annotations

import json
import time
from typing import Any

import pytest

from app.viewer import rolling_scene as rs
from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from app.viewer.camera import SETTLE_S
from app.viewer.view_state import key_of
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    node_position,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)
TRACKED_NODES = ts.ROBOT_NODES + (fs.NODE_PIPE, ts.NODE_GRID)
ROLLING_NODES = (rs.NODE_LOWER, rs.NODE_UPPER, rs.NODE_LEGS, rs.NODE_CM, rs.NODE_GRID)

_CAMERA_JS = "() => window.__viserMutable.camera.position.toArray()"
_SELECTED_TABS_JS = (
    '() => [...document.querySelectorAll(\'[role="tab"][aria-selected="true"]\')]'
    ".map((t) => t.textContent.trim())"
)


def _record_js(design_id: str) -> str:
    """The viewer's stored record of the design (whatever prefix viser gives its keys)."""
    key = json.dumps(key_of(design_id))
    return f"""() => {{
        for (let i = 0; i < localStorage.length; i++) {{
            const k = localStorage.key(i);
            if (k.endsWith({key})) return JSON.parse(localStorage.getItem(k));
        }}
        return null;
    }}"""


def _session(live: Any, design_id: str, other_than: Any = None) -> Any:
    return wait_for(
        lambda: next(
            (
                s
                for s in live.viewer.sessions().values()
                if s.design_id == design_id
                and s.built.is_set()
                and s.view is not None
                and s is not other_than
            ),
            None,
        ),
        what="the design's session",
    )


def _open(live: Any, page: Any, design_id: str, nodes: tuple[str, ...], other_than: Any = None):
    if other_than is None:
        page.goto(f"{live.base_url}/studio/{design_id}")
    else:
        page.reload()
    frame = viewer_frame(page)
    wait_for_scene(frame, nodes)
    session = _session(live, design_id, other_than)
    close_webgl_notice(frame)
    return frame, session


def _orbit(frame: Any, node: str) -> list[float]:
    """Move the browser's camera as an orbit would (round the robot, a little closer);
    returns where it went. First the camera settles: while the studio moves it (following
    the robot through the scrub's frames) it keeps its own view over a user's."""
    last, still_since = None, time.monotonic()
    deadline = still_since + 60  # a bound: a camera that never settles fails the test
    while time.monotonic() - still_since < 2 * SETTLE_S:
        assert time.monotonic() < deadline, "the camera kept moving for 60 s"
        now = frame.evaluate(_CAMERA_JS)
        if now != last:
            last, still_since = now, time.monotonic()
        time.sleep(0.05)
    frame.evaluate(
        f"""() => {{
        const m = window.__viserMutable, cam = m.camera, c = m.cameraControl;
        const robot = m.nodeRefFromName['{node}'].getWorldPosition(cam.position.clone());
        const d = cam.position.clone().sub(robot).multiplyScalar(0.8);
        d.applyAxisAngle(cam.up, 0.6);
        const p = robot.clone().add(d);
        c.setLookAt(p.x, p.y, p.z, robot.x, robot.y, robot.z, false);
    }}"""
    )
    return frame.evaluate(_CAMERA_JS)


def _scrub_near_end(page: Any, frame: Any, studio: Any, slider: Any, steps_back: int) -> float:
    """The time slider's keys: End, then ``steps_back`` steps back; returns the playback time
    once the last key has reached the server (the keys are handled one by one)."""
    thumb = frame.locator(f"[id='{slider._impl.uuid}'] [role=slider]")
    thumb.focus()
    page.keyboard.press("End")
    for _ in range(steps_back):
        page.keyboard.press("ArrowLeft")
    expected = slider.max - steps_back * slider.step
    wait_for(
        lambda: abs(studio.playback.time - expected) < slider.step / 2,
        timeout=30,
        what=f"the playback at {expected:g} s",
    )
    return studio.playback.time


def _close(a: list[float], b: list[float], tol: float = 2e-3) -> bool:
    return all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))


def _shows(session: Any, at: float, before: list[float]) -> Any:
    """A check of a record: the playback at ``at`` and the camera the browser reports now
    once it left ``before`` (the orbit reached the server, and the record caught up)."""

    def check(record: dict) -> bool:
        result, camera = record.get("result"), record.get("camera")
        if not result or not camera or abs(result["time"] - at) > 1e-9:
            return False
        reported = [float(v) for v in session.client.camera.position]
        return _close(camera["position"], reported, 1e-6) and not _close(reported, before, 1e-3)

    return check


def _wait_recorded(frame: Any, design_id: str, check: Any, what: str) -> dict:
    def recorded() -> Any:
        record = frame.evaluate(_record_js(design_id))
        return record if record and check(record) else None

    try:
        return wait_for(recorded, timeout=45, what=what)
    except AssertionError as exc:  # say what the record holds
        raise AssertionError(
            f"{exc}; last record: {frame.evaluate(_record_js(design_id))}"
        ) from exc


def test_tracked_studio_reload_keeps_tab_colours_camera_run_and_time(live, new_page, artifacts):
    design = live.create_design("Reload keeps the view")
    page = new_page()
    page.set_default_timeout(60_000)
    frame, session = _open(live, page, design["id"], TRACKED_NODES)
    studio = session.view
    revision = session.design.revision

    frame.get_by_role("tab", name="Fit").click(force=True)
    frame.get_by_label("Colour parts by").click()
    frame.get_by_role("option", name="part colours").click()
    wait_for(lambda: studio.fitting.gui.colour_mode() == "part colours", what="the colour mode")

    frame.get_by_role("tab", name="Simulate").click(force=True)
    frame.get_by_role("button", name="Run").click()
    wait_for(lambda: studio.runs >= 1 and studio.trajectory is not None, what="the run")
    t_end = studio.trajectory.t_end
    at = _scrub_near_end(page, frame, studio, studio.gui.playback_panel.time, 40)
    assert 0 < at < t_end
    before = [float(v) for v in session.client.camera.position]
    wait_js(
        frame,
        f"() => Math.abs(window.__viserMutable.nodeRefFromName['{ts.NODE_ROBOT}'].position.y)"
        " > 0.05",
        what="the robot drawn away from its start",
    )
    camera = _orbit(frame, ts.NODE_ROBOT)
    robot = node_position(frame, ts.NODE_ROBOT)
    record = _wait_recorded(
        frame, design["id"], _shows(session, at, before), "the view state written"
    )
    assert record["colour_mode"] == "part colours" and record["result"]["kind"] == "run"
    assert frame.evaluate(_SELECTED_TABS_JS) == ["Simulate"]
    capture_scene(page, frame, artifacts, "reload-01-tracked-before", SCENE_BOX, robot=False)

    frame, again = _open(live, page, design["id"], TRACKED_NODES, other_than=session)
    new = again.view
    wait_for(lambda: new.view_keeper is not None and new.view_keeper.ready.is_set(), what="restore")
    assert new.view_keeper.restored is not None
    # the tab, clicked again by the page
    wait_js(frame, f"() => ({_SELECTED_TABS_JS})().join() === 'Simulate'", what="Simulate tab")
    # the colour mode, in the session and in the dropdown the user sees
    assert new.fitting.gui.colour_mode() == "part colours"
    # (the Fit tab's widgets exist in the page while it is the active tab)
    # the run again (same design, same set-up: the same samples), at the same time
    assert new.runs == 1 and new.trajectory is not None
    assert new.trajectory.t_end == pytest.approx(t_end)
    assert new.playback.time == pytest.approx(at)
    wait_js(
        frame,
        f"() => {{ const p = window.__viserMutable.nodeRefFromName['{ts.NODE_ROBOT}']"
        f".position.toArray(); const e = {json.dumps(robot)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 1e-6); }",
        what="the robot drawn where it was",
    )
    wait_js(frame, f"() => '{ts.NODE_PATH}' in window.__viserSceneTree.getState()", what="path")
    # the camera where the orbit left it, not the default framing
    wait_js(
        frame,
        f"() => {{ const p = ({_CAMERA_JS})(); const e = {json.dumps(camera)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 2e-3); }",
        what="the camera where it was",
    )
    assert again.design.revision == revision  # a view is no design revision
    capture_scene(page, frame, artifacts, "reload-02-tracked-after", SCENE_BOX, robot=False)
    frame.get_by_role("tab", name="Fit").click(force=True)
    colour_by = frame.get_by_label("Colour parts by")
    wait_for(lambda: colour_by.input_value() == "part colours", what="the dropdown's choice")
    assert session.errors == [] and again.errors == []


def test_rolling_studio_reload_keeps_tab_camera_run_and_time(live, new_page, artifacts):
    status, design = live.request(
        "POST", "/api/designs", {"name": "Rolling reload", "family": "sqr", "preset": "sqr-default"}
    )
    assert status == 201, design
    page = new_page()
    page.set_default_timeout(60_000)
    frame, session = _open(live, page, design["id"], ROLLING_NODES)
    studio = session.view
    revision = session.design.revision

    frame.get_by_role("tab", name="Runs").click(force=True)
    frame.get_by_role("button", name="Run", exact=True).click()
    wait_for(lambda: studio.run_result is not None and studio.loaded == "run", what="the run")
    t_end = studio.run_result.t_end
    at = _scrub_near_end(page, frame, studio, studio.gui.run_playback.time, 100)
    assert 1.0 < at < t_end - 1.0
    before = [float(v) for v in session.client.camera.position]
    camera = _orbit(frame, rs.NODE_ROBOT)
    robot = node_position(frame, rs.NODE_ROBOT)
    record = _wait_recorded(
        frame, design["id"], _shows(session, at, before), "the view state written"
    )
    assert record["result"]["kind"] == "run" and record["result"]["request"]["kind"] == "constant"
    assert frame.evaluate(_SELECTED_TABS_JS) == ["Runs"]
    capture_scene(page, frame, artifacts, "reload-03-rolling-before", SCENE_BOX, robot=False)

    frame, again = _open(live, page, design["id"], ROLLING_NODES, other_than=session)
    new = again.view
    wait_for(lambda: new.view_keeper is not None and new.view_keeper.ready.is_set(), what="restore")
    wait_js(frame, f"() => ({_SELECTED_TABS_JS})().join() === 'Runs'", what="the Runs tab")
    assert new.loaded == "run" and new.run_result is not None
    assert new.jobs == 0  # the run kept in this process, shown again without running it
    assert new.run_result.t_end == pytest.approx(t_end)
    assert new.playback.time == pytest.approx(at)
    wait_js(
        frame,
        f"() => {{ const p = window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}']"
        f".position.toArray(); const e = {json.dumps(robot)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 1e-6); }",
        what="the robot drawn where it was",
    )
    wait_js(
        frame,
        f"() => {{ const p = ({_CAMERA_JS})(); const e = {json.dumps(camera)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 2e-3); }",
        what="the camera where it was",
    )
    assert again.design.revision == revision
    capture_scene(page, frame, artifacts, "reload-04-rolling-after", SCENE_BOX, robot=False)
    assert session.errors == [] and again.errors == []


def test_view_records_are_bounded_and_go_with_a_deleted_design(live, new_page):
    design = live.create_design("Records bounded")
    page = new_page()
    page.goto(f"{live.base_url}/")
    # the index of designs opened before, the oldest last, each with its two records
    page.evaluate(
        """() => {
        const ids = Array.from({length: 30}, (_, i) => `old${i}`);
        localStorage.setItem('studio-view-index', JSON.stringify(ids));
        for (const id of ids) {
            localStorage.setItem(`studio-tabs/${id}`, '["Fit"]');
            localStorage.setItem(`viser-user:studio-view/${id}`, '{}');
        }
    }"""
    )
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, TRACKED_NODES)
    frame.get_by_role("tab", name="Fit").click(force=True)
    _wait_recorded(frame, design["id"], lambda r: r.get("camera"), "the view state written")
    wait_js(  # the page writes the tab's record on its own, after the session's record
        page,
        f"() => localStorage.getItem('studio-tabs/{design['id']}') !== null",
        what="the tab recorded",
    )
    keys = set(page.evaluate("() => Object.keys(localStorage)"))
    index = json.loads(page.evaluate("() => localStorage.getItem('studio-view-index')"))
    assert index[0] == design["id"] and len(index) == 30 and "old29" not in index
    assert not {"studio-tabs/old29", "viser-user:studio-view/old29"} & keys  # the oldest went
    assert {"studio-tabs/old28", "viser-user:studio-view/old28"} <= keys
    assert f"studio-tabs/{design['id']}" in keys

    # deleted (here through the API, as from another browser): the landing page lists it
    # as deleted, and this browser drops its records
    status, _ = live.request("DELETE", f"/api/designs/{design['id']}")
    assert status == 204
    page.goto(f"{live.base_url}/")
    page.locator(f"#deleted-list li[data-design-id='{design['id']}']").wait_for(state="attached")
    wait_js(
        page,
        f"() => !Object.keys(localStorage).some((k) => k.endsWith('{design['id']}'))",
        what="the deleted design's records removed",
    )
    index = json.loads(page.evaluate("() => localStorage.getItem('studio-view-index')"))
    assert design["id"] not in index and "old0" in index


def test_rolling_studio_reload_keeps_the_gait_and_its_time(live, new_page, artifacts):
    status, design = live.request(
        "POST", "/api/designs", {"name": "Gait reload", "family": "sqr", "preset": "sqr-default"}
    )
    assert status == 201, design
    page = new_page()
    page.set_default_timeout(60_000)
    frame, session = _open(live, page, design["id"], ROLLING_NODES)
    studio = session.view
    frame.get_by_role("tab", name="Walk").click(force=True)
    frame.get_by_role("button", name="Walk", exact=True).click()
    wait_for(lambda: studio.walk_result is not None and studio.loaded == "walk", what="the gait")
    at = _scrub_near_end(page, frame, studio, studio.gui.walk_playback.time, 30)
    assert 0 < at < studio.walk_result.t_end
    before = [float(v) for v in session.client.camera.position]
    _orbit(frame, rs.NODE_ROBOT)
    body = node_position(frame, rs.NODE_ROBOT)  # the shell centre walks forward
    start = [float(v) for v in studio.walk_result.body[0]]
    assert not _close(body, start, 1e-3), "the scrub did not move the body"
    record = _wait_recorded(frame, design["id"], _shows(session, at, before), "the gait written")
    assert record["result"]["kind"] == "walk"

    frame, again = _open(live, page, design["id"], ROLLING_NODES, other_than=session)
    new = again.view
    wait_for(lambda: new.view_keeper is not None and new.view_keeper.ready.is_set(), what="restore")
    wait_js(frame, f"() => ({_SELECTED_TABS_JS})().join() === 'Walk'", what="the Walk tab")
    assert new.loaded == "walk" and new.walk_result is not None and new.jobs == 0
    assert new.playback.time == pytest.approx(at)
    wait_js(
        frame,
        f"() => {{ const p = window.__viserMutable.nodeRefFromName['{rs.NODE_ROBOT}']"
        f".position.toArray(); const e = {json.dumps(body)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 1e-6); }",
        what="the body drawn where it was in the gait",
    )
    capture_scene(page, frame, artifacts, "reload-05-gait-after", SCENE_BOX, robot=False)
    assert session.errors == [] and again.errors == []
