"""API request-path benchmark (run: python bench/bench_api.py [--seconds S]).

Prints figures only; nothing here asserts on them. The studio (``python -m app``, no viewer,
its own SQLite database) and a bare FastAPI app (``bench/_bare_app.py``: one GET, one small
POST) are started in the same run on 127.0.0.1; wrk drives each route at 32 connections and
prints req/s, p50 and p99, and the ratio to the bare app's route of the same kind (GET beside
the bare GET, POSTs beside the bare POST). The simulate line also prints the response size of
a 5 s run at dt = 0.01 in each encoding. Needs wrk (``apt-get install -y wrk``).
"""

from __future__ import annotations

import argparse
import json
import sys
import urllib.request
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench import _wrk  # noqa: E402

FIT = {"pipe": {"shape": "circular", "diameter": 0.2}}
TORQUES = {"alpha_dot": [1.0, 1.2], "alpha_ddot": [0.1, 0.0], "beta": 0.1}
SIMULATE = {"torques": [0.2, 0.25], "t_end": 5.0, "dt": 0.01}
SMALL = {"a": 1.0, "b": [2.0, 3.0]}


def _post(url: str, body: object) -> bytes:
    req = urllib.request.Request(
        url, json.dumps(body).encode(), {"Content-Type": "application/json"}, method="POST"
    )
    with urllib.request.urlopen(req, timeout=60) as r:
        return r.read()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10, help="wrk duration per route")
    args = parser.parse_args()
    s = args.seconds
    print(f"== API request path, wrk -t1 -c{_wrk.CONNECTIONS}, {s:g} s per route")
    print(f"  machine: {_wrk.machine()}")
    with _wrk.bare() as bare:
        bare_get = _wrk.run("bare FastAPI GET", bare + "/ping", seconds=s)
        bare_post = _wrk.run(
            "bare FastAPI POST", bare + "/echo", method="POST", body=SMALL, seconds=s
        )
    print(bare_get.line())
    print(bare_post.line())
    with _wrk.studio() as base:
        api = base + "/api"
        rows = [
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
                    "POST /api/tracked/simulate (5 s)",
                    api + "/tracked/simulate",
                    method="POST",
                    body=SIMULATE,
                    seconds=s,
                ),
                bare_post,
            ),
        ]
        sizes = {
            enc: len(_post(f"{api}/tracked/simulate{q}", SIMULATE))
            for enc, q in (("json", ""), ("binary", "?encoding=binary"))
        }
    for load, anchor in rows:
        print(load.line(anchor))
    print(
        "  simulate 5 s at dt 0.01 response: "
        + ", ".join(f"{k} {v / 1e6:.3f} MB" for k, v in sizes.items())
    )


if __name__ == "__main__":
    main()
