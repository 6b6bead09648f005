"""Load benchmark (run: python bench/bench_load.py [--seconds S] [--slow-simulations N]
[--only designs]).

Prints figures only; nothing here asserts on them. wrk at 32 connections on 127.0.0.1 against
the studio (``python -m app``, no viewer, its own SQLite database: every design write is on
disk when it is acknowledged) and against a bare FastAPI app (one GET, one small POST) started
in the same run: health, fit, torques and the design writes, with req/s, p50/p99, the ratio
to the bare route of the same kind and the machine's load average beside each figure.

The design writes are creates (``POST /api/designs`` from a preset) and saves (``PUT
/api/designs/{id}`` with the whole tracked model, as the drives page sends it): each save is
made on top of the revision the last answer for that design gave, over more designs than
connections, so that no save conflicts. ``--only designs`` runs those two alone.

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
SAVED_DESIGNS = 4 * _wrk.CONNECTIONS  # designs the saves go round (none is saved twice at once)

# Each request saves a design that no other request in flight is saving, on top of the
# revision its last answer gave; the answer's id and revision put it back in the pool.
_SAVES_LUA = """
local ids = {%(ids)s}
local revision, free = {}, {}
for _, id in ipairs(ids) do revision[id] = 1; free[#free + 1] = id end
local tracked = %(tracked)s
local headers = {["Content-Type"] = "application/json"}
request = function()
  local id = table.remove(free, 1) or ids[1]
  return wrk.format("PUT", "/api/designs/" .. id, headers,
    '{"revision": ' .. revision[id] .. ', "tracked": ' .. tracked .. '}')
end
response = function(status, _, body)
  local id, rev = body:match('"id":"(%%x+)"'), body:match('"revision":(%%d+)')
  if status == 200 and id and rev then revision[id] = tonumber(rev); free[#free + 1] = id end
end
"""


def _post(url: str, body: object) -> dict:
    req = urllib.request.Request(
        url, json.dumps(body).encode(), {"Content-Type": "application/json"}, method="POST"
    )
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read())


def design_writes(api: str, seconds: float) -> list[_wrk.Load]:
    """Creates, then saves of ``SAVED_DESIGNS`` designs made for them."""
    creates = _wrk.run(
        "POST /api/designs (create)",
        api + "/designs",
        method="POST",
        body=DESIGN,
        seconds=seconds,
        server_cpu=True,
    )
    made = [_post(api + "/designs", {**DESIGN, "name": f"saved {i}"}) for i in range(SAVED_DESIGNS)]
    lua = _SAVES_LUA % {
        "ids": ", ".join(json.dumps(d["id"]) for d in made),
        "tracked": json.dumps(json.dumps(made[0]["tracked"])),
    }
    saves = _wrk.run(
        "PUT /api/designs/{id} (save)", api + "/designs", seconds=seconds, lua=lua, server_cpu=True
    )
    return [creates, saves]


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
    parser.add_argument("--only", choices=("designs",), help="only the design writes")
    args = parser.parse_args()
    s = args.seconds
    print(f"== load, wrk -t1 -c{_wrk.CONNECTIONS}, {s:g} s per route")
    print(f"  machine: {_wrk.machine()}; {_wrk.load_average()} at the start")
    if args.only == "designs":
        with _wrk.studio(max_designs="10000000") as base:
            for load in design_writes(base + "/api", s):
                print(load.line())
        return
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
        ):
            print(load.line(anchor))
        for load in design_writes(api, s):
            print(load.line(bare_post))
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
