"""Benchmark of the rolling studio: a leg slider → validate → analyze → redraw → save (run:
python bench/bench_viewer_rolling.py [--edits N]).

Prints wall-clock figures only; nothing here asserts on them. On a real viser server (port
0) with the studio's session and the design in a temporary SQLite store (as in production),
driven by ``tests.support.headless``'s client: every edit moves one hip slider by a degree and
waits until the session has shown it; the session's own split (``RollingStudio.last_timing``:
validate, analyze both models, redraw; the throttled save) is what the Rolling tab displays.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.core.designs import new_design  # noqa: E402
from app.viewer.routing import upstream_path  # noqa: E402
from bench._timing import spread  # noqa: E402
from tests.support.headless import open_session, wait_for  # noqa: E402
from tests.support.live import sqlite_viewer  # noqa: E402


def edits(n: int, family: str) -> None:
    print(f"{family.upper()}: {n} hip-slider edits on a real viser server")
    client = None
    with sqlite_viewer("bench-viewer-rolling-") as (viewer, repo):
        try:
            design = repo.create(new_design(family, None, name="bench"))
            client, session = open_session(viewer, upstream_path(design.id), timeout=20)
            studio = session.view
            timings, round_trips = [], []
            for k in range(n):
                before = studio.last_timing
                t0 = time.perf_counter()
                client.set_value(studio.gui.hips[2], float(31 + k % 20))
                limit = time.monotonic() + 5
                while studio.last_timing is before and time.monotonic() < limit:
                    time.sleep(0.0002)  # a tight poll: wait_for's 20 ms step would be the figure
                round_trips.append(time.perf_counter() - t0)
                timing = wait_for(
                    lambda b=before: studio.last_timing is not b and studio.last_timing
                )
                timings.append(timing)
            spread("send → shown (session side, incl. the socket)", round_trips)
            spread("validate + analyze + redraw (shown)", [t.shown for t in timings])
            spread("analyze (both models)", [t.analyze for t in timings])
            # The saves are throttled (app/viewer/save_throttle.py): wait for the last one.
            wait_for(lambda: not studio.saver.pending, timeout=10)
            saved = [t.save for t in timings if t.save > 0] or [studio.last_timing.save]
            spread("save (SQLite, throttled, after the redraw)", saved)
            revisions = repo.get(design.id).revision - 1
            print(f"  revisions stored: {revisions} for {n} edits (coalesced while dragging)")
        finally:
            if client is not None:
                client.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edits", type=int, default=40)
    args = parser.parse_args()
    for family in ("sqr", "cqr"):
        edits(args.edits, family)


if __name__ == "__main__":
    main()
