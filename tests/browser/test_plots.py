"""The result plots as an engineer reads them, in a real browser: tick labels whole and with
their minus sign, a flat signal on a small axis around its value, a "now" cursor on every
plot following playback, a zoom of the time axis shared by all plots of the run, and the
run downloaded as CSV / JSON named after the design (its numbers the core's).

uPlot draws on canvases: an init script records the labels each canvas draws (fillText,
since its last full clear) and the test reads the cursor's column from the canvas pixels.
Screenshots in test-artifacts/browser/ (look at them).
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from typing import Any

import numpy as np
import pytest

from app.core.rolling.runs import run_rolling
from app.core.tracked.simulation_run import run_simulation
from app.viewer import rolling_scene as rs
from app.viewer import tracked_scene as ts
from tests.browser.conftest import (
    close_webgl_notice,
    screenshot,
    viewer_frame,
    wait_for_scene,
)
from tests.viewer.fake_browser import wait_for

pytestmark = pytest.mark.browser

RECORD_LABELS = """
(() => {
  const fill = CanvasRenderingContext2D.prototype.fillText;
  const clear = CanvasRenderingContext2D.prototype.clearRect;
  CanvasRenderingContext2D.prototype.clearRect = function (x, y, w, h) {
    if (x <= 0 && y <= 0 && w >= this.canvas.width && h >= this.canvas.height)
      this.canvas.__labels = [];
    return clear.call(this, x, y, w, h);
  };
  CanvasRenderingContext2D.prototype.fillText = function (text, x, y, ...rest) {
    const labels = (this.canvas.__labels = this.canvas.__labels || []);
    const m = this.measureText(String(text));
    labels.push({
      text: String(text), x, y, align: this.textAlign, baseline: this.textBaseline,
      left: x - (this.textAlign === "right" ? m.width : this.textAlign === "center" ? m.width / 2 : 0),
      width: m.width, top: y - m.actualBoundingBoxAscent, bottom: y + m.actualBoundingBoxDescent,
    });
    return fill.call(this, text, x, y, ...rest);
  };
})();
"""

LABELS_JS = """() => Array.from(document.querySelectorAll('.uplot canvas')).map((c) => ({
  width: c.width, height: c.height, labels: c.__labels || [] }))"""

# columns of each plot canvas where a dark, plot-high line is drawn: the "now" cursor
CURSOR_COLUMNS_JS = """() => Array.from(document.querySelectorAll('.uplot canvas')).map((c) => {
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const cols = [];
  for (let x = 0; x < c.width; x++) {
    let n = 0;
    for (let y = 0; y < c.height; y++) {
      const k = (y * c.width + x) * 4;
      if (d[k] < 60 && d[k + 1] < 60 && d[k + 2] < 60 && d[k + 3] > 200) n++;
    }
    if (n > 0.4 * c.height) cols.push(x);
  }
  return cols;
})"""


def _canvases(frame: Any) -> list[dict]:
    return frame.evaluate(LABELS_JS)


def _x_labels(canvas: dict) -> list[dict]:
    """The time axis' labels: the lowest row of labels."""
    labels = [lab for lab in canvas["labels"] if lab["text"].strip()]
    bottom = max(lab["y"] for lab in labels)
    return [lab for lab in labels if abs(lab["y"] - bottom) < 1]


def _y_labels(canvas: dict) -> list[dict]:
    return [lab for lab in canvas["labels"] if lab["align"] == "right" and lab["text"].strip()]


def _time_to_px(canvas: dict) -> tuple[float, float]:
    """(px at t = 0, px per second) of a canvas, from its time-axis labels' positions."""
    xs = _x_labels(canvas)
    t = np.array([float(lab["text"]) for lab in xs])
    px = np.array([lab["x"] for lab in xs])
    slope, offset = np.polyfit(t, px, 1)
    return float(offset), float(slope)


def _cursor_at(frame: Any, t: float, tol_px: float = 3.0) -> bool:
    """Every plot shows its cursor at time ``t``."""
    canvases, columns = _canvases(frame), frame.evaluate(CURSOR_COLUMNS_JS)
    for canvas, cols in zip(canvases, columns, strict=True):
        offset, slope = _time_to_px(canvas)
        if not cols or abs(np.mean(cols) - (offset + slope * t)) > tol_px:
            return False
    return True


def _wait_cursor(frame: Any, t: float, what: str) -> None:
    wait_for(lambda: _cursor_at(frame, t), timeout=20, what=what)


def _assert_labels_whole(canvas: dict) -> None:
    """Every label lies inside its canvas (none cut at the top, none losing its sign)."""
    for lab in canvas["labels"]:
        if not lab["text"].strip():
            continue
        assert lab["left"] >= -0.5 and lab["left"] + lab["width"] <= canvas["width"] + 0.5, lab
        assert lab["top"] >= -0.5 and lab["bottom"] <= canvas["height"] + 0.5, lab


def _values(labels: list[dict]) -> list[float]:
    return [float(lab["text"].replace("−", "-")) for lab in labels]


def _drag(page: Any, over: Any, a: float, b: float) -> tuple[float, float]:
    """Drag across the plot area from fraction ``a`` to ``b`` of its width; the page x of
    both ends."""
    box = over.bounding_box()
    y = box["y"] + 0.5 * box["height"]
    x0, x1 = box["x"] + a * box["width"], box["x"] + b * box["width"]
    page.mouse.move(x0, y)
    page.mouse.down()
    page.mouse.move(0.5 * (x0 + x1), y, steps=4)
    page.mouse.move(x1, y, steps=4)
    page.mouse.up()
    return x0, x1


def _download(page: Any, frame: Any, button: str, artifacts: Any) -> tuple[str, str]:
    with page.expect_download() as info:
        frame.get_by_role("button", name=button).click()
    download = info.value
    path = artifacts / f"plots-{download.suggested_filename}"
    download.save_as(str(path))
    return download.suggested_filename, path.read_text(encoding="utf-8")


def _open(live: Any, new_page: Any, design: dict, nodes: tuple[str, ...]) -> tuple:
    page = new_page()
    page.set_default_timeout(60_000)  # runs on a loaded 2-core machine
    page.add_init_script(RECORD_LABELS)
    page.goto(f"{live.base_url}/studio/{design['id']}")
    frame = viewer_frame(page)
    wait_for_scene(frame, nodes)
    session = wait_for(
        lambda: next(
            (s for s in live.viewer.sessions().values() if s.design_id == design["id"] and s.view),
            None,
        ),
        what="the session",
    )
    close_webgl_notice(frame)
    return page, frame, session


def test_tracked_run_plots_read_right_follow_playback_zoom_together_and_download(
    live, new_page, artifacts
):
    design = live.create_design("Plots engineers read")
    page, frame, session = _open(live, new_page, design, ts.ROBOT_NODES)
    studio = session.view
    frame.get_by_role("tab", name="Simulate").click(force=True)
    frame.get_by_role("button", name="Run").click()
    wait_for(lambda: studio.runs >= 1, timeout=60, what="the run")
    assert session.errors == []
    frame.locator(".uplot canvas").first.wait_for(state="visible")
    keys = list(studio.gui.plots)
    assert keys == ["displacement", "velocity", "heading", "torques", "clearance"]
    wait_for(lambda: len(_canvases(frame)) == 5 and all(c["labels"] for c in _canvases(frame)))

    # a straight run: the heading is a flat 0 (was a 0 … 100 axis), the torques a flat 0.2
    canvases = _canvases(frame)
    heading = _values(_y_labels(canvases[keys.index("heading")]))
    assert min(heading) == -1.0 and max(heading) == 1.0 and 100 not in heading
    assert "-1" in [lab["text"] for lab in _y_labels(canvases[keys.index("heading")])]
    torques = _values(_y_labels(canvases[keys.index("torques")]))
    assert 0.17 <= min(torques) < 0.2 < max(torques) <= 0.23
    assert len(set(torques)) == len(torques)  # every tick says another number
    for canvas in canvases:
        _assert_labels_whole(canvas)
    frame.locator(".uplot").nth(keys.index("heading")).scroll_into_view_if_needed()
    screenshot(page, artifacts, "plots-01-flat-heading-and-torques")

    # the cursor: at the start, then where playback is sought, then where Play/Pause left it
    t_end = float(studio.result.t[-1])
    _wait_cursor(frame, 0.0, "the cursor at t = 0")
    studio.playback.seek(2.0)
    _wait_cursor(frame, 2.0, "the cursor at t = 2 s on every plot")
    studio.gui.speed.value = "0.25×"  # slow: Pause lands before the end on a loaded machine
    frame.get_by_role("button", name="Play", exact=True).click()
    wait_for(lambda: studio.playback.time > 2.6, timeout=20, what="playback moving")
    session.call(studio.playback.pause)  # as the Pause button does, without its click's delay
    stopped = studio.playback.time
    assert 2.6 < stopped < t_end
    _wait_cursor(frame, stopped, "the cursor where playback paused")
    frame.locator(".uplot").nth(1).scroll_into_view_if_needed()
    screenshot(page, artifacts, "plots-02-cursor-after-pause")

    # linked zoom: a drag across 30 % … 60 % of the velocity plot zooms every plot to it
    before = [_time_to_px(c) for c in _canvases(frame)]
    over = frame.locator(".uplot .u-over").nth(1)
    over.scroll_into_view_if_needed()
    canvas_box = frame.locator(".uplot canvas").nth(1).bounding_box()
    x0, x1 = _drag(page, over, 0.3, 0.6)
    offset, slope = before[1]
    t0 = (x0 - canvas_box["x"] - offset) / slope
    t1 = (x1 - canvas_box["x"] - offset) / slope

    def zoomed() -> bool:
        shown = [_values(_x_labels(c)) for c in _canvases(frame)]
        return all(s == shown[0] and t0 - 0.5 <= s[0] and s[-1] <= t1 + 0.5 for s in shown) and (
            shown[0][-1] - shown[0][0] < 0.5 * t_end
        )

    wait_for(zoomed, timeout=20, what=f"every plot zoomed to {t0:.2f} … {t1:.2f} s")
    ticks = _values(_x_labels(_canvases(frame)[0]))
    # playback inside the zoom: the cursor moves, the zoom stays
    middle = round(0.5 * (t0 + t1), 2)
    studio.playback.seek(middle)
    _wait_cursor(frame, middle, "the cursor inside the zoomed range")
    assert all(_values(_x_labels(c)) == ticks for c in _canvases(frame))
    screenshot(page, artifacts, "plots-03-linked-zoom-with-cursor")
    over.dblclick()  # back out, on every plot
    wait_for(
        lambda: all(_values(_x_labels(c))[-1] == t_end for c in _canvases(frame)),
        what="every plot zoomed out",
    )

    # the download: the API's CSV with units, named after the design; the core's numbers
    name, text = _download(page, frame, "Download CSV", artifacts)
    assert name == "Plots engineers read - run.csv"
    header, *rows = list(csv.reader(io.StringIO(text)))
    assert header[:2] == ["t [s]", "x_C [m]"] and "v_s [m/s]" in header
    core = run_simulation(session.design.tracked, max_samples=10_000, timeout_s=60)
    assert len(rows) == len(core.result.t)
    last = dict(zip(header, rows[-1], strict=True))
    assert float(last["s_C [m]"]) == pytest.approx(float(core.result.s_C[-1]), rel=1e-12)
    assert float(last["t [s]"]) == pytest.approx(float(core.result.t[-1]), rel=1e-12)
    name, text = _download(page, frame, "Download JSON", artifacts)
    assert name == "Plots engineers read - run.json"
    report = json.loads(text)
    assert report["units"]["s_C"] == "m"
    assert report["v_s"][-1] == pytest.approx(float(core.result.v_s[-1]), rel=1e-12)

    # backwards: negative values keep their minus sign, whole, on every axis
    runs = studio.runs
    for label in ("M_n1 [N·m]", "M_n2 [N·m]"):  # typed: the studio stores it and re-runs
        box = frame.get_by_label(label)
        box.fill("-0.3")
        box.press("Enter")
    wait_for(lambda: studio.runs > runs and studio.result.v_s[-1] < 0, timeout=60, what="re-run")

    def negative_shown() -> list[dict] | None:
        canvases = _canvases(frame)
        velocity = _y_labels(canvases[keys.index("velocity")])
        return canvases if velocity and min(_values(velocity)) < 0 else None

    canvases = wait_for(negative_shown, timeout=20, what="negative velocities on the axis")
    velocity = _y_labels(canvases[keys.index("velocity")])
    assert any(lab["text"].startswith("-") for lab in velocity)
    for canvas in canvases:
        _assert_labels_whole(canvas)
    assert "x_C = 0 m" in studio.gui.summary.content  # no 1e-17 m of rounding noise
    frame.locator(".uplot").nth(keys.index("velocity")).scroll_into_view_if_needed()
    screenshot(page, artifacts, "plots-04-negative-values")
    assert session.errors == []


def test_rolling_run_plots_follow_playback_zoom_together_and_download(live, new_page, artifacts):
    status, design = live.request(
        "POST", "/api/designs", {"name": "Rolling plots", "family": "sqr", "preset": "sqr-default"}
    )
    assert status == 201, design
    nodes = (rs.NODE_LOWER, rs.NODE_UPPER, rs.NODE_LEGS)
    page, frame, session = _open(live, new_page, design, nodes)
    studio = session.view
    tabs = frame.get_by_role("tab")
    rows = {round(tabs.nth(i).bounding_box()["y"]) for i in range(tabs.count())}
    assert tabs.count() >= 6 and len(rows) == 1, f"the tabs wrap to {len(rows)} rows"
    frame.get_by_role("tab", name="Runs").click()
    frame.get_by_role("button", name="Run", exact=True).click()
    wait_for(lambda: studio.jobs >= 1 and studio.run_result is not None, timeout=60, what="run")
    assert session.errors == []
    keys = list(studio.gui.run_plots)
    wait_for(
        lambda: len(_canvases(frame)) == len(keys) and all(c["labels"] for c in _canvases(frame))
    )
    r = studio.run_result
    for canvas in _canvases(frame):
        _assert_labels_whole(canvas)
    for canvas in _canvases(frame):  # no two ticks of an axis say the same number
        values = _values(_y_labels(canvas))
        assert len(set(values)) == len(values) >= 2, values

    t = round(0.5 * float(r.t[-1]), 2)
    session.call(studio.playback.seek, t)
    _wait_cursor(frame, t, "the cursor half-way on every rolling plot")
    over = frame.locator(".uplot .u-over").nth(0)
    over.scroll_into_view_if_needed()
    _drag(page, over, 0.2, 0.5)
    wait_for(
        lambda: all(_values(_x_labels(c))[-1] < 0.6 * float(r.t[-1]) for c in _canvases(frame)),
        timeout=20,
        what="every rolling plot zoomed",
    )
    frame.locator(".uplot").nth(keys.index("heading")).scroll_into_view_if_needed()
    screenshot(page, artifacts, "plots-05-rolling-zoom-and-cursor")

    name, text = _download(page, frame, "Download CSV", artifacts)
    assert name == "Rolling plots - run.csv"
    header, *rows = list(csv.reader(io.StringIO(text)))
    assert header[:3] == ["t [s]", "x [m]", "y [m]"]
    rolling = session.design.rolling
    core = run_rolling(rolling, rolling.setup.run, max_samples=10_000, timeout_s=60)
    last = dict(zip(header, rows[-1], strict=True))
    assert float(last["x [m]"]) == pytest.approx(float(core.x[-1]), rel=1e-9)
    assert not math.isnan(float(last["speed [m/s]"]))
    # the readout's φ̈ is never rounding noise printed as a number
    readout = frame.get_by_text(re.compile("φ̈ = ")).first.inner_text()
    assert not re.search(r"φ̈ = -?[0-9.]+e-1[0-9]", readout), readout
    assert session.errors == []
