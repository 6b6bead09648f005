"""Load benchmark (run: python bench/bench_load.py [--seconds S] [--slow-simulations N]).

Prints figures only; nothing here asserts on them. wrk at 32 connections on 127.0.0.1 against
the studio (``python -m app``, no viewer, its own SQLite database: every design save is on
disk when it is acknowledged) and against a bare FastAPI app (one GET, one small POST) started
in the same run: health, fit, torques and design saves (``POST /api/designs``), with req/s,
p50/p99 and the ratio to the bare route of the same kind.

``--slow-simulations N`` (default 0) adds a run where N slow simulations (60 s of motion at
dt = 1 ms each, sent from threads here) are in flight while wrk measures health: the figure
that says whether cheap routes stay fast whatever the heavy ones do. Needs wrk
(``apt-get install -y wrk``).
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench import _wrk  # noqa: E402
from bench.bench_api import FIT, SMALL, TORQUES  # noqa: E402

DESIGN = {"name": "load test", "family": "tracked", "preset": "paper-section-8"}
SLOW = {"torques": [0.2, 0.25], "t_end": 60.0, "dt": 0.001}


def _slow_requests(url: str, n: int, stop: threading.Event) -> list[int]:
    """``n`` threads, each sending slow simulations until ``stop``; their status codes."""
    statuses: list[int] = []

    def loop() -> None:
        body = json.dumps(SLOW).encode()
        while not stop.is_set():
            req = urllib.request.Request(
                url, body, {"Content-Type": "application/json"}, method="POST"
            )
            try:
                with urllib.request.urlopen(req, timeout=120) as r:
                    statuses.append(r.status)
            except urllib.error.HTTPError as e:
                statuses.append(e.code)
                time.sleep(0.5)  # 429/503: the executor is full, as it should say
            except OSError:
                statuses.append(0)

    for _ in range(n):
        threading.Thread(target=loop, daemon=True).start()
    return statuses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20, help="wrk duration per route")
    parser.add_argument("--slow-simulations", type=int, default=0, metavar="N")
    args = parser.parse_args()
    s = args.seconds
    print(f"== load, wrk -t1 -c{_wrk.CONNECTIONS}, {s:g} s per route")
    print(f"  machine: {_wrk.machine()}")
    with _wrk.bare() as bare:
        bare_get = _wrk.run("bare FastAPI GET", bare + "/ping", seconds=s)
        bare_post = _wrk.run(
            "bare FastAPI POST", bare + "/echo", method="POST", body=SMALL, seconds=s
        )
    print(bare_get.line())
    print(bare_post.line())
    with _wrk.studio(max_designs="10000000") as base:
        api = base + "/api"
        for load, anchor in (
            (_wrk.run("GET /api/health", api + "/health", seconds=s), bare_get),
            (
                _wrk.run(
                    "POST /api/tracked/fit",
                    api + "/tracked/fit",
                    method="POST",
                    body=FIT,
                    seconds=s,
                ),
                bare_post,
            ),
            (
                _wrk.run(
                    "POST /api/tracked/torques",
                    api + "/tracked/torques",
                    method="POST",
                    body=TORQUES,
                    seconds=s,
                ),
                bare_post,
            ),
            (
                _wrk.run(
                    "POST /api/designs (save)",
                    api + "/designs",
                    method="POST",
                    body=DESIGN,
                    seconds=s,
                ),
                bare_post,
            ),
        ):
            print(load.line(anchor))
        if args.slow_simulations:
            stop = threading.Event()
            statuses = _slow_requests(api + "/tracked/simulate", args.slow_simulations, stop)
            time.sleep(2)  # let them reach the server
            label = f"GET /api/health, {args.slow_simulations} slow sims"
            during = _wrk.run(label, api + "/health", seconds=s)
            stop.set()
            print(during.line(bare_get))
            codes = {c: statuses.count(c) for c in sorted(set(statuses))}
            print(f"  slow simulation answers during the run: {codes}")


if __name__ == "__main__":
    main()
