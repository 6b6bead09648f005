"""What the plots' "now" cursor costs during playback, in a real browser (run: python
bench/bench_plot_cursor.py [--seconds S] [--samples N]).

Debian's Chromium (software WebGL) drives the real app, as the browser tests do. The tracked
studio runs the default design (``--samples`` output samples: ``t_end`` is set for it), then
plays it for ``--seconds`` at 1× in the same browser, ``--rounds`` times each, alternating:
with the cursor moving (at most ``plots.CURSOR_HZ`` moves a second) and held still. For each: playback frames the
server sent, cursor moves, bytes of plot data they sent (every move re-sends each plot's
data), 3D frames the viewer drew per second, and the page's long tasks (> 50 ms, the
browser's own measure of a janky main thread). Same run, same machine: compare the two rows;
the load average is printed beside them.

Prints figures only; nothing here asserts on them.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.viewer import plots  # noqa: E402
from app.viewer import tracked_scene as ts  # noqa: E402
from tests.support.browser_support import (  # noqa: E402
    VIEWPORT,
    close_webgl_notice,
    launch,
    viewer_frame,
    wait_for_scene,
)
from tests.support.headless import wait_for  # noqa: E402
from tests.support.live import serve_app  # noqa: E402

LONG_TASKS = """() => { window.__longTasks = [];
  new PerformanceObserver((l) => l.getEntries().forEach((e) => window.__longTasks.push(e.duration)))
    .observe({ type: 'longtask', buffered: false }); }"""
FRAME = "() => window.__viserTestpoints.rendererInfo.render.frame"


def _play(page, frame, studio, seconds: float, moving: bool) -> dict:
    cursor = studio.plot_cursor
    if not moving:
        cursor.detach()  # held still: no moves
    studio.playback.seek(0.0)
    time.sleep(1.0)
    frame.evaluate("() => { window.__longTasks = []; }")
    moves0, frames0 = cursor.moves, frame.evaluate(FRAME)
    per_move = sum(sum(np.asarray(a).nbytes for a in h.data) for h in studio.gui.plots.values())
    shown = []
    original = studio._show_time

    def counting(t: float) -> None:
        shown.append(t)
        original(t)

    studio._show_time = counting
    studio.playback.set_speed(1.0)
    studio.playback.play()
    start = time.monotonic()
    time.sleep(seconds)
    studio.playback.pause()
    elapsed = time.monotonic() - start
    studio._show_time = original
    moves = cursor.moves - moves0
    tasks = frame.evaluate("() => window.__longTasks")
    return {
        "playback frames": len(shown),
        "cursor moves": moves,
        "plot bytes sent": moves * per_move,
        "3D frames/s": (frame.evaluate(FRAME) - frames0) / elapsed,
        "long tasks": len(tasks),
        "longest task ms": max(tasks, default=0.0),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    with serve_app() as live, sync_playwright() as p:
        browser = launch(p)
        page = browser.new_context(viewport=VIEWPORT).new_page()
        page.set_default_timeout(60_000)
        design = live.create_design("Cursor bench")
        simulation = {
            **design["tracked"]["simulation"],
            "t_end": round((args.samples - 1) * design["tracked"]["simulation"]["dt"], 6),
        }
        status, design = live.request(
            "PUT",
            f"/api/designs/{design['id']}",
            {
                "revision": design["revision"],
                "tracked": {**design["tracked"], "simulation": simulation},
            },
        )
        assert status == 200, design
        page.goto(f"{live.base_url}/studio/{design['id']}")
        frame = viewer_frame(page)
        wait_for_scene(frame, ts.ROBOT_NODES)
        session = wait_for(
            lambda: next(
                (
                    s
                    for s in live.viewer.sessions().values()
                    if s.design_id == design["id"] and s.view
                ),
                None,
            ),
            what="the session",
        )
        studio = session.view
        close_webgl_notice(frame)
        frame.get_by_role("tab", name="Simulate").click(force=True)
        frame.get_by_role("button", name="Run").click()
        wait_for(lambda: studio.runs >= 1, timeout=120, what="the run")
        time.sleep(2.0)
        frame.evaluate(LONG_TASKS)
        points = len(studio.gui.plots["velocity"].data[0])
        series = sum(len(h.data) for h in studio.gui.plots.values())
        head = (
            f"tracked run: {len(studio.result.t)} samples, {len(studio.gui.plots)} plots, "
            f"{points} points per plot, {series} arrays; at most {plots.CURSOR_HZ:g} moves/s; "
            f"{args.seconds:g} s of playback at 1×"
        )
        rows = {}
        for k in range(args.rounds):  # alternated: the machine's load drifts meanwhile
            studio.plot_cursor.attach(list(studio.gui.plots.values()), grace_s=0.0)
            rows[f"moving #{k + 1}"] = _play(page, frame, studio, args.seconds, True)
            rows[f"still #{k + 1}"] = _play(page, frame, studio, args.seconds, False)
        browser.close()
    print(head)
    names = list(next(iter(rows.values())))
    print(f"{'':10s}" + "".join(f"{n:>18s}" for n in names))
    for label, row in rows.items():
        print(f"{label:10s}" + "".join(f"{row[n]:18.1f}" for n in names))
    print(f"load average: {os.getloadavg()[0]:.2f}, {os.getloadavg()[1]:.2f} (1, 5 min)")


if __name__ == "__main__":
    main()
