"""What keeps the studio quick, checked in the browser (no timing asserted): a slider change
recolours and moves the existing part nodes (no mesh sent again), a drag ends on the last
value the slider sent, and without a GPU the 3D view draws at a reduced resolution and without
shadows."""

from __future__ import annotations

import math

import pytest

from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from app.viewer.routing import request_path_of, software_webgl_from_path
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)
PREFIX = ts.NODE_MECH + "/"

# per part node: its colour, and whether its mesh message (vertex buffer) and its three.js
# object are still the ones remembered by _REMEMBER_JS (a mesh sent again replaces both)
_REMEMBER_JS = f"""() => {{
    const s = window.__viserSceneTree.getState(), m = window.__viserMutable;
    window.__parts = {{}};
    for (const [name, node] of Object.entries(s))
        if (name.startsWith('{PREFIX}') && node.message.type === 'MeshMessage')
            window.__parts[name] = [node.message.props.vertices, m.nodeRefFromName[name]];
    return Object.keys(window.__parts).length;
}}"""
_PARTS_JS = """() => {
    const s = window.__viserSceneTree.getState(), m = window.__viserMutable, out = {};
    for (const [name, [vertices, obj]] of Object.entries(window.__parts)) {
        const node = s[name];
        out[name] = {
            colour: Array.from(node.message.props.color).join(','),
            same_mesh: node.message.props.vertices === vertices,
            same_object: m.nodeRefFromName[name] === obj,
        };
    }
    return out;
}"""


# the lights in the viewer's three.js scene, and how many of them cast shadows
_LIGHTS_JS = """() => { const out = {lights: 0, casting: 0};
    window.__viserMutable.scene.traverse((o) => {
        if (o.isLight) { out.lights += 1; if (o.castShadow) out.casting += 1; } });
    return out.lights >= 3 ? out : false; }"""


def _open_fit(open_studio, name: str):
    studio = open_studio(name, timeout_ms=60_000)
    page, frame, session = studio.page, studio.frame, studio.session
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    parts = len(session.view.scene.fit.parts)
    wait_js(frame, f"() => ({_REMEMBER_JS})() === {parts}", what="all part nodes")
    return page, frame, session


def _slider_box(frame, handle):
    uuid = handle._impl.uuid
    return frame.locator(f"[id='{uuid}']").locator("xpath=..").locator("input[type=text]")


def test_slider_change_recolours_the_existing_part_nodes(open_studio, artifacts):
    page, frame, session = _open_fit(open_studio, "Recolour in place")
    studio = session.view
    builds = studio.scene.fit.mesh_builds
    before = frame.evaluate(_PARTS_JS)
    clear = {",".join(map(str, colour)) for _, colour in fs.CLEARANCE_SHADES}
    assert {p["colour"] for p in before.values()} <= clear  # the green scale: all clear
    box = _slider_box(frame, studio.gui.fit.joints["left_arm"])
    box.fill("80")
    box.press("Enter")
    red = ",".join(map(str, fs.RED))
    after = wait_js(
        frame,
        f"() => {{ const p = ({_PARTS_JS})();"
        f" return Object.values(p).some((v) => v.colour === '{red}') ? p : false; }}",
        what="a part turned red in the browser",
    )
    assert all(p["same_mesh"] and p["same_object"] for p in after.values()), after
    assert studio.scene.fit.mesh_builds == builds  # the server sent no mesh either
    # the browser shows the server's colour of every part
    for name, handle_name in ((n, n[len(PREFIX) :]) for n in after):
        assert after[name]["colour"] == ",".join(map(str, studio.scene.fit.colour_of(handle_name)))
    capture_scene(page, frame, artifacts, "latency-01-recoloured", SCENE_BOX, robot=False)
    assert session.errors == []


def test_a_drag_ends_on_the_last_value_sent(live, open_studio, artifacts):
    page, frame, session = _open_fit(open_studio, "Drag coalesced")
    studio = session.view
    handle = studio.gui.fit.joints["left_arm"]
    uuid = handle._impl.uuid
    thumb = frame.locator(f"[id='{uuid}'] [role=slider]")
    thumb.scroll_into_view_if_needed()
    box = thumb.bounding_box()
    width = frame.locator(f"[id='{uuid}']").bounding_box()["width"]
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 31):  # many events, faster than a check each
        page.mouse.move(x + width * 0.3 * step / 30, y)
    page.mouse.up()
    page.mouse.move(400, 20)
    shown = float(frame.locator(f"[id='{uuid}'] input").first.input_value())
    assert shown > 45.0  # from 38.5°
    # the server checked the drag's last value (not an earlier one) and the browser shows it
    wait_for(
        lambda: (
            studio.fitting.joints is not None
            and math.isclose(math.degrees(studio.fitting.joints.left_arm), shown, abs_tol=0.06)
            and studio.fitting._checked_joints == studio.fitting.joints
        ),
        what="the last dragged value checked",
    )
    expected = {
        studio.scene.fit.node_of(n): ",".join(map(str, studio.scene.fit.colour_of(n)))
        for n in studio.scene.fit.parts
    }
    wait_js(
        frame,
        f"() => {{ const p = ({_PARTS_JS})(), e = {expected!r};"
        " return Object.entries(e).every(([n, c]) => p[n].colour === c); }",
        what="the browser to show the last value's colours",
    )
    track = studio.scene.fit.parts["left_track"]
    wait_js(
        frame,
        f"() => {{ const q = window.__viserMutable.nodeRefFromName['{PREFIX}left_track']"
        f".quaternion; const e = {list(map(float, track.wxyz))!r};"
        " return Math.abs(Math.abs(q.w * e[0] + q.x * e[1] + q.y * e[2] + q.z * e[3]) - 1)"
        " < 1e-6; }",
        what="the browser's left track at the last value's pose",
    )
    wait_for(
        lambda: (
            live.request("GET", f"/api/designs/{session.design_id}")[1]["tracked"]["joints"][
                "left_arm"
            ]
            == pytest.approx(studio.fitting.joints.left_arm)
        ),
        what="the last value saved",
    )
    capture_scene(page, frame, artifacts, "latency-02-dragged", SCENE_BOX, robot=False)
    assert session.errors == []


def test_software_webgl_draws_the_view_at_reduced_resolution_without_shadows(
    live, new_page, artifacts
):
    design = live.create_design("Reduced resolution")
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    renderer = page.evaluate(
        """() => { const gl = document.createElement('canvas').getContext('webgl');
        const i = gl.getExtension('WEBGL_debug_renderer_info');
        return gl.getParameter(i ? i.UNMASKED_RENDERER_WEBGL : gl.RENDERER); }"""
    )
    assert "SwiftShader" in renderer or "llvmpipe" in renderer, renderer  # headless, no GPU
    assert page.locator("#viewer").get_attribute("data-renderer") == "software"
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    assert "fixedDpr=0.4" in frame.url
    ratio = wait_js(
        frame,
        """() => { const c = window.__viserMutable.canvas;
        return c && c.clientWidth > 0 ? c.width / c.clientWidth : false; }""",
    )
    assert ratio == pytest.approx(0.4, abs=0.01)
    # the server was told (through the relay) and draws this client's scene without shadows
    session = wait_for(
        lambda: next(
            (s for s in live.viewer.sessions().values() if s.design_id == design["id"]), None
        ),
        what="the session",
    )
    path = request_path_of(live.viewer.server, session.client_id)
    assert software_webgl_from_path(path), path
    assert wait_js(frame, _LIGHTS_JS)["casting"] == 0
    close_webgl_notice(frame)
    path = capture_scene(
        page, frame, artifacts, "latency-03-reduced-resolution", SCENE_BOX, robot=False
    )
    from PIL import Image

    with Image.open(path) as img:  # the robot drawn (green: it fits), not a blank small view
        pixels = list(img.convert("RGB").crop(SCENE_BOX).get_flattened_data())
    assert sum(1 for r, g, b in pixels if g > 110 and g > r + 40 and g > b + 30) > 2000
    # a reload asks no new WebGL context (the renderer's name is kept for the session) and
    # still draws at the reduced resolution
    page.reload()
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    assert "fixedDpr=0.4" in frame.url
    assert page.evaluate("() => sessionStorage.getItem('studio-webgl-renderer')") == renderer


def test_a_viewer_without_the_software_flag_keeps_its_shadows(live, new_page, artifacts):
    """The flag, not the browser, decides: the viewer page opened on its own (no studio page
    to say "no GPU") draws viser's default lights with their shadows."""
    design = live.create_design("Shadows kept")
    page = new_page()
    page.goto(f"{live.base_url}/viewer/{design['id']}/")
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES)
    lights = wait_js(frame, _LIGHTS_JS)
    assert lights["casting"] >= 1, lights
    session = next(s for s in live.viewer.sessions().values() if s.design_id == design["id"])
    assert not software_webgl_from_path(request_path_of(live.viewer.server, session.client_id))
