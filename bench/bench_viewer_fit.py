"""Benchmark of the studio's Fit tab: slider → re-check → redraw (run: python
bench/bench_viewer_fit.py [--moves N] [--browser]).

Prints wall-clock figures only; nothing here asserts on them. Target: a slider
move must feel instant - well under one display frame of a 30 Hz UI (33 ms) from the
browser's message to the last update of that move leaving the server.

1. core part alone: ``robot_parts`` + ``check_fit`` (what ``tracked_run.fit_design`` calls)
   and the colouring, per configuration;
2. on a real viser server (port 0) with the studio's session, the design in a temporary
   SQLite store (as in production), driven by ``tests.support.headless``'s client, which speaks
   viser's protocol and decodes what the server sends: for every move of the left arm slider
   (swept over fitting and interfering configurations) the time from sending the slider
   value to receiving (a) the first pose update of a robot part and (b) the fit verdict,
   which the studio sends last - i.e. the whole redraw of that move has arrived;
3. the server-side split of the same moves (check / handle updates, ``FitPanel.timings``);
4. ``--browser``: the same in Debian's Chromium (software WebGL) through Playwright: from
   filling the slider's text box to the browser's scene tree holding the new orientation of
   the left track (a frame or two later it is on screen; SwiftShader's frame time is not a
   GPU's, so this is an upper bound).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from app.core.designs import Design  # noqa: E402
from app.core.tracked.design import TrackedDesign  # noqa: E402
from app.core.tracked.mechanism import Joints, Mechanism  # noqa: E402
from app.core.tracked.pipes import Pipe  # noqa: E402
from app.viewer import tracked_fit_scene as fs  # noqa: E402
from app.viewer import tracked_run as run  # noqa: E402
from app.viewer.routing import upstream_path  # noqa: E402
from bench._timing import spread  # noqa: E402
from tests.support.headless import open_session  # noqa: E402
from tests.support.live import sqlite_viewer  # noqa: E402


def core_part(n: int = 300) -> None:
    print("1. core part per configuration (robot_parts + check_fit, colouring)")
    mech, pipe = Mechanism(), Pipe(diameter=0.25)
    base = Joints()
    arms = np.radians(np.linspace(20.0, 85.0, n))
    checks, colours = [], []
    for a in arms:
        j = base.model_copy(update={"left_arm": float(a)})
        t0 = time.perf_counter()
        view = run.fit_design(mech, j, pipe)
        t1 = time.perf_counter()
        fs.part_colours(view.fit, view.parts)
        t2 = time.perf_counter()
        checks.append(t1 - t0)
        colours.append(t2 - t1)
    spread("fit_design (15 parts + check)", checks)
    spread("part_colours", colours)


def over_the_websocket(moves: int) -> None:
    print(f"2. slider → check → redraw on a real viser server, {moves} moves of the left arm")
    client = None
    with sqlite_viewer("bench-viewer-fit-") as (viewer, repo):
        try:
            design = repo.create(Design(name="bench", tracked=TrackedDesign()))
            # record=True: every window the server sends is decoded and timestamped
            client, session = open_session(
                viewer, upstream_path(design.id), record=True, timeout=20
            )
            studio = session.view
            slider = studio.gui.fit.joints["left_arm"]
            verdict = studio.gui.fit.verdict._impl.uuid
            part_prefix = studio.scene.fit.node_mech + "/"
            values = np.concatenate(
                [np.linspace(20.0, 85.0, moves // 2), np.linspace(85.0, 20.0, moves - moves // 2)]
            )
            first_pose, verdicts, missed = [], [], 0
            red = 0
            studio.fitting.timings.clear()
            for value in values:
                before = studio.fitting.checks
                t0 = time.perf_counter()
                client.set_value(slider, float(round(value, 1)))
                end = None
                limit = time.monotonic() + 5
                while end is None and time.monotonic() < limit:
                    end = client.first_after(
                        t0, lambda k, key: key == verdict and k == "GuiUpdateMessage"
                    )
                    if end is None:
                        time.sleep(0.0002)
                while studio.fitting.checks == before and time.monotonic() < limit:
                    time.sleep(0.0002)  # the verdict is sent just before the count goes up
                if end is None or studio.fitting.checks == before:
                    missed += 1  # e.g. the same value twice at the turn of the sweep
                    continue
                pose = client.first_after(t0, lambda k, key: key.startswith(part_prefix))
                first_pose.append((pose or end) - t0)
                verdicts.append(end - t0)
                red += fs.RED in {studio.scene.fit.colour_of(n) for n in studio.scene.fit.parts}
            spread("send → first part update received", first_pose)
            spread("send → whole redraw received (verdict last)", verdicts)
            print(f"  moves measured {len(verdicts)} (missed {missed}); with a red part: {red}")
            print("3. server side, same moves (FitPanel.timings)")
            t = np.array(studio.fitting.timings)
            spread("check (robot_parts + check_fit)", list(t[:, 0]))
            spread("handle updates (poses, colours, contacts)", list(t[:, 1]))
            spread("check + handle updates", list(t.sum(axis=1)))
            time.sleep(0.5)  # the throttled save of the last move
            print(
                f"  revisions stored for {len(verdicts)} moves: {repo.get(design.id).revision - 1} "
                "(saves are throttled, the last value is stored)"
            )
        finally:
            if client is not None:
                client.close()


def in_chromium(moves: int) -> None:
    print(f"4. in Chromium (software WebGL), {moves} slider values typed into the text box")
    from playwright.sync_api import sync_playwright

    from tests.support.browser_support import VIEWPORT, launch, viewer_frame, wait_for_scene
    from tests.support.live import serve_app

    name = "/robot/mech/left_track"
    with serve_app() as live, sync_playwright() as p:
        browser = launch(p)
        page = browser.new_context(viewport=VIEWPORT).new_page()
        design = live.create_design("bench")
        page.goto(f"{live.base_url}/studio/{design['id']}")
        frame = viewer_frame(page)
        wait_for_scene(frame, ("/robot/mech/body", name))
        session = next(s for s in live.viewer.sessions().values() if s.view)
        frame.get_by_role("tab", name="Fit").click()
        uuid = session.view.gui.fit.joints["left_arm"]._impl.uuid
        box = frame.locator(f"[id='{uuid}']").locator("xpath=..").locator("input[type=text]")
        pos_js = (
            f"() => window.__viserMutable.nodeRefFromName['{name}'].quaternion.toArray().join(',')"
        )
        box_id = box.get_attribute("id")
        # measured inside the page: set the text box as typing does (React's value setter,
        # input event, Enter), then poll every 1 ms until the scene holds the new pose
        measure = f"""async (value) => {{
            const input = document.getElementById('{box_id}');
            const q = {pos_js};
            const before = q();
            const t0 = performance.now();
            const set = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
            set.call(input, value);
            input.dispatchEvent(new Event('input', {{ bubbles: true }}));
            input.dispatchEvent(new KeyboardEvent('keydown', {{ key: 'Enter', bubbles: true }}));
            input.blur();
            while (q() === before) {{
                if (performance.now() - t0 > 20000) return -1;
                await new Promise((r) => setTimeout(r, 1));
            }}
            return performance.now() - t0;
        }}"""
        out, page_side = [], []
        for value in np.linspace(30.0, 80.0, moves):
            before = frame.evaluate(pos_js)
            t0 = time.perf_counter()
            box.fill(f"{value:.1f}")
            box.press("Enter")
            frame.wait_for_function(f"() => ({pos_js})() !== {before!r}", polling=2, timeout=20_000)
            out.append(time.perf_counter() - t0)
        for value in np.linspace(80.0, 30.0, moves):
            ms = frame.evaluate(measure, f"{value:.1f}")
            if ms >= 0:
                page_side.append(ms / 1e3)
        spread("Playwright fill + Enter → new pose in the scene", out)
        if page_side:
            spread("in-page: value set → new pose in the scene", page_side)
        browser.close()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--moves", type=int, default=200)
    ap.add_argument("--browser", action="store_true", help="also measure in Chromium")
    args = ap.parse_args()
    core_part()
    over_the_websocket(args.moves)
    if args.browser:
        in_chromium(min(args.moves, 20))


if __name__ == "__main__":
    main()
