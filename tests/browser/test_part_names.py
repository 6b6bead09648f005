"""Names in the scene, in a real browser: a click on a part of the tracked robot shows its
name and its clearance (the fit check's, run here on the design) in a label beside the part
and in the Fit tab; a second click clears it, so does a click on the background; the parts
show a scale of clearance colours; orbiting the camera still works with clicks enabled.

Where to click: the part's world position projected with the browser's own three.js camera
onto the canvas (``window.__viserMutable``, viser 1.1.1)."""

from __future__ import annotations

import numpy as np
import pytest

from app.core.tracked.fit import check_fit
from app.viewer import part_labels as pl
from app.viewer import rolling_scene as rs
from app.viewer import tracked_fit_scene as fs
from app.viewer import tracked_scene as ts
from tests.browser.conftest import (
    capture_scene,
    close_webgl_notice,
    viewer_frame,
    wait_for_scene,
    wait_js,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

SCENE_BOX = (0, 60, 820, 790)  # the 3D view left of the GUI panel

# a node's world position projected to the page of the viewer's frame (CSS pixels)
_PROJECT_JS = """(name) => {
    const m = window.__viserMutable, obj = m.nodeRefFromName[name];
    obj.updateWorldMatrix(true, false);
    const v = new obj.position.constructor();
    obj.getWorldPosition(v);
    v.project(m.camera);
    const r = m.canvas.getBoundingClientRect();
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height, v.z];
}"""
# a world point (scene frame) projected the same way
_PROJECT_POINT_JS = """([x, y, z]) => {
    const m = window.__viserMutable;
    const v = new m.camera.position.constructor(x, y, z);
    v.project(m.camera);
    const r = m.canvas.getBoundingClientRect();
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height, v.z];
}"""
_LABEL_JS = """(name) => {
    const node = window.__viserSceneTree.getState()[name];
    return node ? node.message.props.text : null;
}"""


def _open(live, new_page, name: str):
    design = live.create_design(name)
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, ts.ROBOT_NODES + (fs.NODE_PIPE,))
    session = wait_for(
        lambda: next(
            (
                s
                for s in live.viewer.sessions().values()
                if s.design_id == design["id"] and s.built.is_set() and s.view
            ),
            None,
        ),
        what="the session",
    )
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    return page, frame, session


def _on_page(page, frame, name: str) -> tuple[float, float]:
    """Where node ``name`` is drawn, in the page's coordinates."""
    x, y, _ = frame.evaluate(_PROJECT_JS, name)
    box = frame.frame_element().bounding_box()
    return box["x"] + x, box["y"] + y


def _drawn(frame, frames: int = 3) -> None:
    """Wait until the renderer has drawn ``frames`` more frames (a new label is then on the
    canvas, not only in the scene tree)."""
    start = frame.evaluate("() => window.__viserTestpoints.rendererInfo.render.frame")
    wait_js(
        frame,
        f"() => window.__viserTestpoints.rendererInfo.render.frame >= {start + frames}",
        what=f"{frames} frames drawn",
    )


def _click(page, frame, name: str) -> None:
    close_webgl_notice(frame)
    x, y = _on_page(page, frame, name)
    page.mouse.click(x, y)


def test_clicking_a_part_shows_its_name_and_clearance(live, new_page, artifacts):
    page, frame, session = _open(live, new_page, "Names in the scene")
    studio = session.view
    d = session.design.tracked
    fit = check_fit(d.mechanism, d.joints, d.pipe)
    wall = {p.name: p.clearance for p in fit.parts}
    part = "right_track"  # the track nearest to the camera (it looks from the right)
    node = f"{ts.NODE_MECH}/{part}"
    label_node = f"{node}/{pl.LABEL_SUFFIX}"

    # the colours are a scale: the parts of the default design have three different shades
    colours = {studio.scene.fit.colour_of(n) for n in ("body", "right_track", "right_front_ring")}
    assert len(colours) == 3, colours
    frame.get_by_text("50 mm or more").wait_for()  # the legend says what they mean

    _click(page, frame, node)
    text = wait_js(frame, f"() => ({_LABEL_JS})('{label_node}')", what="the label in the page")
    assert text.splitlines()[0] == "right track"
    assert f"{wall[part] * 1e3:.1f} mm to the wall" in text
    track = next(t for t in fit.tracks if t.side == "right")
    assert f"on the {track.wall} wall" in text
    assert "right arm drive: margin" in text
    frame.get_by_text("(click it again or elsewhere to clear)").wait_for()
    assert studio.fitting.names.picked == part
    _drawn(frame)
    path = capture_scene(page, frame, artifacts, "names-01-right-track", SCENE_BOX, robot=False)
    assert path.exists()

    # the same part again: the label goes
    _click(page, frame, node)
    wait_js(frame, f"() => ({_LABEL_JS})('{label_node}') === null", what="the label cleared")
    wait_for(lambda: studio.fitting.names.picked is None, what="nothing picked")
    assert not studio.gui.fit.picked.visible

    # picked again, then a click on the background (the sky above the pipe) clears it
    _click(page, frame, node)
    wait_js(frame, f"() => !!({_LABEL_JS})('{label_node}')", what="the label again")
    box = frame.frame_element().bounding_box()
    page.mouse.click(box["x"] + 40, box["y"] + 120)
    wait_js(frame, f"() => ({_LABEL_JS})('{label_node}') === null", what="cleared by the sky")
    capture_scene(page, frame, artifacts, "names-02-cleared", SCENE_BOX, robot=False)

    # orbiting still works with clicks enabled: a drag turns the camera
    before = frame.evaluate("() => window.__viserMutable.camera.position.toArray()")
    x, y = box["x"] + 300, box["y"] + 400
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, 8):
        page.mouse.move(x + 15 * k, y + 4 * k)
    page.mouse.up()
    wait_js(
        frame,
        f"() => window.__viserMutable.camera.position.toArray()"
        f".some((v, i) => Math.abs(v - {before}[i]) > 1e-3)",
        what="the camera turned by the drag",
    )
    assert studio.fitting.names.picked is None  # a drag picks nothing
    assert session.errors == []


def test_the_label_follows_the_fit_check(live, new_page, artifacts):
    page, frame, session = _open(live, new_page, "Names follow the check")
    studio = session.view
    node = f"{ts.NODE_MECH}/right_track"
    label_node = f"{node}/{pl.LABEL_SUFFIX}"
    _click(page, frame, node)
    wait_js(frame, f"() => !!({_LABEL_JS})('{label_node}')", what="the label")
    # the right arm raised until the track hits the body: the label says by how much
    box = frame.locator(f"[id='{studio.gui.fit.joints['right_arm']._impl.uuid}']")
    field = box.locator("xpath=..").locator("input[type=text]")
    field.fill("80")
    field.press("Enter")
    wait_for(lambda: studio.fitting.joints.right_arm > 1.3, what="the joint")
    d = session.design.tracked
    fit = check_fit(d.mechanism, studio.fitting.joints, d.pipe)
    overlap = -next(s.clearance for s in fit.self_clearance if s.name == "right_track/body")
    words = f"overlaps the body by {overlap * 1e3:.1f} mm"
    wait_js(
        frame,
        f"() => (({_LABEL_JS})('{label_node}') || '').includes('{words}')",
        what="the label's new clearance",
    )
    assert studio.scene.fit.colour_of("right_track") == fs.RED
    _drawn(frame)
    capture_scene(page, frame, artifacts, "names-03-overlap", SCENE_BOX, robot=False)
    assert session.errors == []


# every part label in the page: node → text
_LABELS_JS = f"""() => Object.fromEntries(Object.entries(window.__viserSceneTree.getState())
    .filter(([n, v]) => n.endsWith('/{pl.LABEL_SUFFIX}'))
    .map(([n, v]) => [n, v.message.props.text]))"""


def test_rolling_parts_name_themselves(live, new_page, artifacts):
    status, design = live.request(
        "POST", "/api/designs", {"name": "Rolling names", "family": "sqr", "preset": "sqr-default"}
    )
    assert status == 201, design
    page = new_page()
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    knee = f"{rs.NODE_LEGS}/leg0/knee"
    wait_for_scene(frame, (rs.NODE_LOWER, rs.NODE_UPPER, knee))
    session = wait_for(
        lambda: next(
            (
                s
                for s in live.viewer.sessions().values()
                if s.design_id == design["id"] and s.built.is_set() and s.view
            ),
            None,
        ),
        what="the session",
    )
    close_webgl_notice(frame)
    studio = session.view
    leg = studio.rolling.legs[0]

    # a leg seen through the see-through shell: the click names the leg's link
    _click(page, frame, knee)
    labels = wait_js(frame, f"() => ({_LABELS_JS})()", what="a label")
    (node, text), *_ = labels.items()
    assert node.startswith(f"{rs.NODE_LEGS}/leg0/"), node
    assert text.splitlines()[0].startswith(f"{leg.name} (leg 1): ")
    assert "hip holding torque at rest" in text
    _drawn(frame)
    capture_scene(page, frame, artifacts, "names-04-rolling-leg", SCENE_BOX, robot=False)
    _click(page, frame, knee)  # again: cleared
    wait_js(frame, f"() => Object.keys(({_LABELS_JS})()).length === 0", what="cleared")

    # the shell's side, away from the legs: a half-shell and its radii
    centre = np.asarray(studio.scene.robot_position(), dtype=float)
    side = centre + (0.0, 0.9 * studio.rolling.shell.R1, 0.0)
    x, y, _ = frame.evaluate(_PROJECT_POINT_JS, [float(v) for v in side])
    box = frame.frame_element().bounding_box()
    page.mouse.click(box["x"] + x, box["y"] + y)
    labels = wait_js(frame, f"() => ({_LABELS_JS})()", what="the shell's label")
    (node, text), *_ = labels.items()
    assert text.splitlines()[0] in ("lower half-shell", "lid (upper half-shell)"), text
    assert f"R1 {studio.rolling.shell.R1 * 1e3:.1f} mm outside" in text
    _drawn(frame)
    capture_scene(page, frame, artifacts, "names-05-rolling-shell", SCENE_BOX, robot=False)
    page.mouse.click(box["x"] + 40, box["y"] + 120)  # the sky: cleared
    wait_js(frame, f"() => Object.keys(({_LABELS_JS})()).length === 0", what="cleared")
    assert session.errors == []
