"""The Fit tab in a real browser: drag a joint slider until a part turns red,
auto-fit until every part is green, the envelope figures, the elbow passage animated."""

from __future__ import annotations

import json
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

SCENE_BOX = (0, 60, 820, 790)  # the 3D view left of the GUI panel
PREFIX = ts.NODE_MECH + "/"
CLEAR = {colour for _, colour in fs.CLEARANCE_SHADES}  # the green scale: clears by ≥ 2 mm
_CLEAR_JS = json.dumps(sorted(",".join(map(str, c)) for c in CLEAR))

# colours of the robot's part nodes as the browser's scene tree holds them
_PART_COLOURS_JS = f"""() => {{
    const s = window.__viserSceneTree.getState();
    const out = {{}};
    for (const [name, node] of Object.entries(s)) {{
        if (name.startsWith('{PREFIX}') && node.message.type === 'MeshMessage')
            out[name.slice({len(PREFIX)})] = Array.from(node.message.props.color);
    }}
    return out;
}}"""


def _open_fit_tab(live, open_studio, name: str, change: dict[str, float] | None = None):
    """The Fit tab of a new design whose stored joints are the preset's plus ``change``."""
    design = live.create_design(name)
    if change:
        tracked = dict(design["tracked"])
        tracked["joints"] = {k: v + change.get(k, 0.0) for k, v in tracked["joints"].items()}
        status, design = live.request(
            "PUT",
            f"/api/designs/{design['id']}",
            {"revision": design["revision"], "tracked": tracked},
        )
        assert status == 200, design
    studio = open_studio(design=design)
    page, frame, session = studio.page, studio.frame, studio.session
    frame.get_by_role("tab", name="Fit").click()
    close_webgl_notice(frame)
    parts = len(session.view.scene.fit.parts)
    wait_js(
        frame,
        f"() => Object.keys(({_PART_COLOURS_JS})()).length === {parts}",
        what="all part nodes",
    )
    return design, page, frame, session


def _browser_colours(frame) -> dict[str, tuple]:
    return {k: tuple(v) for k, v in frame.evaluate(_PART_COLOURS_JS).items()}


def _green_pixels(path, box) -> int:
    from PIL import Image

    with Image.open(path) as img:
        pixels = list(img.convert("RGB").crop(box).get_flattened_data())
    return sum(1 for r, g, b in pixels if g > 110 and g > r + 40 and g > b + 30)


def _red_pixels(path, box) -> int:
    from PIL import Image

    with Image.open(path) as img:
        pixels = list(img.convert("RGB").crop(box).get_flattened_data())
    return sum(1 for r, g, b in pixels if r > 150 and r > g + 80 and r > b + 80)


def test_drag_a_joint_until_a_part_turns_red_then_autofit_greens_all(live, open_studio, artifacts):
    design, page, frame, session = _open_fit_tab(live, open_studio, "Fit test")
    studio = session.view
    names = set(studio.scene.fit.parts)
    assert set(_browser_colours(frame).values()) <= CLEAR
    frame.get_by_text("✓ Fits").wait_for()
    path = capture_scene(page, frame, artifacts, "20-fit-default", SCENE_BOX, robot=False)
    assert _green_pixels(path, SCENE_BOX) > 2000, "the green robot is not visible"

    # drag the left arm slider to the right, a few pixels at a time, until a part turns red
    uuid = studio.gui.fit.joints["left_arm"]._impl.uuid
    thumb = frame.locator(f"[id='{uuid}'] [role=slider]")
    thumb.scroll_into_view_if_needed()
    box = thumb.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    red: set[str] = set()
    for step in range(1, 25):  # ~7° a step (software WebGL: each move waits for a frame)
        page.mouse.move(x + 8 * step, y)
        red = {n for n, c in _browser_colours(frame).items() if c == fs.RED}
        if red:
            break
    page.mouse.up()
    page.mouse.move(400, 20)  # off the panel: no slider hint over the screenshots
    # the server's check may lag the drag on a loaded machine: its last values turn it red
    red = red or wait_for(
        lambda: {n for n, c in _browser_colours(frame).items() if c == fs.RED},
        what="a part red once the arm was dragged to its limit",
    )
    moved_to = studio.gui.fit.joints["left_arm"].value
    assert moved_to > 45.0  # from 38.5°
    wait_for(lambda: studio.scene.fit.colour_of(next(iter(red))) == fs.RED, what="server red")
    frame.get_by_text("✗ Does not fit").wait_for()
    path = capture_scene(page, frame, artifacts, "21-fit-red", SCENE_BOX, robot=False)
    assert _red_pixels(path, SCENE_BOX) > 300, "the red part is not visible"
    wait_for(
        lambda: (
            live.request("GET", f"/api/designs/{design['id']}")[1]["tracked"]["joints"]["left_arm"]
            == pytest.approx(studio.fitting.joints.left_arm)
        ),
        what="the dragged joint saved",
    )

    # auto-fit: the joints move to the solution and every part turns green
    frame.get_by_role("button", name="Auto-fit").dispatch_event("click")
    wait_js(
        frame,
        f"() => Object.values(({_PART_COLOURS_JS})())"
        f".every((c) => {_CLEAR_JS}.includes(c.join(',')))",
        what="every part green in the browser",
    )
    wait_for(lambda: studio.fitting.autofit_result is not None, what="auto-fit")
    assert set(studio.scene.fit.colour_of(n) for n in names) <= CLEAR
    frame.get_by_text("widest resting stance").wait_for()
    frame.get_by_text("✓ Fits").wait_for()
    result = studio.fitting.autofit_result
    box = frame.locator(f"[id='{uuid}'] input").first
    wait_for(  # the slider's update is a message of its own, beside the verdict's
        lambda: (
            float(box.input_value())
            == pytest.approx(math.degrees(result.joints.left_arm), abs=0.05)
        ),
        what="the slider at auto-fit's left arm",
    )
    path = capture_scene(page, frame, artifacts, "22-fit-autofit", SCENE_BOX, robot=False)
    assert _green_pixels(path, SCENE_BOX) > 2000 and _red_pixels(path, SCENE_BOX) < 50
    stored = wait_for(
        lambda: (
            (body := live.request("GET", f"/api/designs/{design['id']}")[1])["tracked"]["joints"]
            == pytest.approx(result.joints.model_dump())
            and body
        ),
        what="the auto-fit joints saved",
    )
    assert stored["revision"] >= 3
    assert session.errors == []


def test_envelope_figures_and_the_elbow_animation(live, open_studio, artifacts):
    design, page, frame, session = _open_fit_tab(live, open_studio, "Elbow test")
    studio = session.view
    envelope = frame.get_by_text("smallest round pipe")
    envelope.scroll_into_view_if_needed()
    for text in ("Ø209.7", "Ø210", "229.7–267.7", "Ø235.1–272.3", "173.5"):
        frame.get_by_text(text, exact=False).first.wait_for()
    screenshot(page, artifacts, "23-fit-envelope")

    js = (
        f"() => Array.from(window.__viserMutable.nodeRefFromName['{ts.NODE_MECH}']"
        ".position.toArray())"
    )
    # record the body frame's position on every frame the browser draws
    frame.evaluate(
        f"""() => {{
        window.__fitTrace = [];
        const tick = () => {{
            const n = window.__viserMutable.nodeRefFromName['{ts.NODE_MECH}'];
            if (n) {{
                const p = n.position.toArray().map((v) => v.toFixed(4)).join(',');
                const t = window.__fitTrace;
                if (!t.length || t[t.length - 1] !== p) t.push(p);
            }}
            requestAnimationFrame(tick);
        }};
        tick();
    }}"""
    )
    animate = frame.get_by_role("button", name="Animate passage")
    animate.scroll_into_view_if_needed()
    animate.dispatch_event("click")
    wait_js(
        frame,
        f"() => {{ const s = window.__viserSceneTree.getState();"
        f" return '{fs.NODE_ELBOW}' in s"
        f" && window.__viserMutable.nodeRefFromName['{fs.NODE_ELBOW}']?.visible; }}",
        what="the elbow shown",
    )
    close_webgl_notice(frame)
    screenshot(page, artifacts, "24-elbow-moving")  # on its way through the bend
    wait_for(lambda: not studio.fitting.elbow_clock.playing, timeout=15, what="the end")
    trace = frame.evaluate("() => window.__fitTrace")
    assert len(trace) >= 3, f"the robot did not move through the elbow: {trace}"
    result = studio.fitting.elbow_result
    assert result.passes
    frame.get_by_text("passes the 500 mm horizontal elbow", exact=False).wait_for()
    expected = list(studio.scene.fit.mech.position)
    wait_js(
        frame,
        f"() => {{ const p = ({js})(); const e = {json.dumps(expected)};"
        " return p.every((v, i) => Math.abs(v - e[i]) < 1e-6); }",
        what="the browser to show the worst pose",
    )
    capture_scene(page, frame, artifacts, "25-elbow-worst", SCENE_BOX, robot=False)

    frame.get_by_role("button", name="Back to the straight pipe").dispatch_event("click")
    wait_js(
        frame,
        f"() => window.__viserMutable.nodeRefFromName['{fs.NODE_PIPE}']?.visible"
        f" && !window.__viserMutable.nodeRefFromName['{fs.NODE_ELBOW}']?.visible",
        what="the straight pipe back",
    )
    assert session.errors == []


def test_colour_by_drive_margin_in_the_browser(live, open_studio, artifacts):
    """Colour parts by → drive margin: the rings and tracks take their drives' colours in the
    browser's scene; a rated share of 10 % of stall turns the loaded front rings red."""
    design, page, frame, session = _open_fit_tab(live, open_studio, "Drive margin colours")
    studio = session.view
    frame.get_by_label("Colour parts by").click()
    frame.get_by_role("option", name="drive margin").click()
    grey = ",".join(map(str, fs.GREY))
    wait_js(
        frame,
        f"() => ({_PART_COLOURS_JS})()['body'].join(',') === '{grey}'",
        what="the body grey (no drive turns it)",
    )
    colours = _browser_colours(frame)
    margins = {r.name: r.margin for r in studio.fitting.margins.ratings}
    assert colours["left_front_ring"] == fs.margin_colour(margins["left_front_ring"])
    assert colours["left_track"] == fs.margin_colour(margins["left_arm"])
    frame.get_by_text("Limiting drive", exact=False).first.wait_for()
    screenshot(page, artifacts, "25-fit-drive-margins")

    # rated share 10 %: the slider's thumb by keyboard, 50 % → 10 % in steps of 5 %
    uuid = studio.gui.fit.rated_fraction._impl.uuid
    thumb = frame.locator(f"[id='{uuid}'] [role=slider]")
    thumb.scroll_into_view_if_needed()
    thumb.focus()
    for _ in range(8):
        thumb.press("ArrowLeft")
    wait_for(lambda: studio.gui.fit.rated_fraction.value == pytest.approx(10.0), what="10 %")
    red = ",".join(map(str, fs.RED))
    wait_js(
        frame,
        f"() => ({_PART_COLOURS_JS})()['left_front_ring'].join(',') === '{red}'",
        what="the left front ring red",
    )
    # by hand: rated = 0.1 × 35 kg·cm × 0.0980665 = 0.343 N·m < the ring's holding torque
    ring = next(r for r in studio.fitting.margins.ratings if r.name == "left_front_ring")
    assert ring.rated_torque == pytest.approx(0.1 * 35.0 * 0.0980665)
    assert ring.peak > ring.rated_torque
    path = capture_scene(page, frame, artifacts, "26-fit-drive-margins-red", SCENE_BOX, robot=False)
    assert _red_pixels(path, SCENE_BOX) > 100, "the red rings are not visible"
    wait_for(
        lambda: (
            live.request("GET", f"/api/designs/{design['id']}")[1]["tracked"]["drives"][
                "rated_fraction"
            ]
            == pytest.approx(0.1)
        ),
        what="the rated share saved",
    )
    assert session.errors == []


@pytest.mark.parametrize(
    "case, change",
    [
        # both tracks rolled off the wall: does not fit, yet nothing interferes
        ("tilted", {"left_arm": 0.3, "right_arm": 0.3}),
        # the left track rolled into the body by about 0.6 mm
        ("overlap", {"left_arm": 0.68}),
    ],
)
def test_headline_colours_and_reasons_agree(live, open_studio, artifacts, case, change):
    design, page, frame, session = _open_fit_tab(live, open_studio, f"Verdict {case}", change)
    tracked = design["tracked"]
    # the same check through the API: the numbers the page must agree with
    status, check = live.request(
        "POST", "/api/tracked/fit", {"pipe": tracked["pipe"], "joints": tracked["joints"]}
    )
    assert status == 200, check
    parts = session.view.scene.fit.parts
    # smallest clearance: the least of every part to the wall and every pair of parts
    everything = [p["clearance"] for p in check["parts"] + check["self_clearance"]]
    assert check["min_clearance"] == pytest.approx(min(everything), abs=1e-12)
    interfering = {v["name"] for v in check["verdicts"] if v["interferes"]}
    expected_red = {n for n, p in parts.items() if n in interfering or _link(n) in interfering}
    frame.get_by_text("✗ Does not fit").wait_for()
    verdict = frame.get_by_text("smallest clearance").first.inner_text()
    smallest = f"smallest clearance {check['min_clearance'] * 1e3:.1f} mm"
    assert smallest in verdict.replace("−", "-"), verdict
    wait_for(
        lambda: {n for n, c in _browser_colours(frame).items() if c == fs.RED} == expected_red,
        what="the interfering parts red in the browser",
    )
    path = capture_scene(page, frame, artifacts, f"23-fit-verdict-{case}", SCENE_BOX, robot=False)
    if case == "tilted":
        assert not interfering and check["min_clearance"] > 0
        assert "neither track is on the wall" in verdict
        assert set(_browser_colours(frame).values()) <= CLEAR | {fs.AMBER}
        assert not any("overlaps" in r or "beyond" in r for r in check["reasons"])
        frame.get_by_text("tilted", exact=False).first.wait_for()
        assert _red_pixels(path, SCENE_BOX) < 50
    else:
        assert interfering == {"left_track", "body"}
        assert check["min_clearance"] == pytest.approx(-0.0006, abs=0.05e-3)
        assert "2 parts interfere" in verdict and "between the left track and the body" in verdict
        overlap = next(r for r in check["reasons"] if r.startswith("left track overlaps the body"))
        frame.get_by_text(overlap).wait_for()
        assert f"{-check['min_clearance'] * 1e3:.1f} mm" in overlap
        assert _red_pixels(path, SCENE_BOX) > 300, "the red parts are not visible"
    assert session.errors == []


def _link(part_name: str) -> str:
    """The link a drawn part belongs to (the track rollers belong to their track)."""
    for side in ("left", "right"):
        if part_name.startswith(f"{side}_track"):
            return f"{side}_track"
    return part_name
