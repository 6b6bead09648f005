"""Benchmark of a server under heavy work (run: python bench/bench_heavy.py [--quick]
[--only designs|health]; ``BENCH_ROOT=<another checkout>`` runs that checkout's server).

Starts ``python -m app`` (viewer off, a temporary SQLite store) on a loopback port and prints
wall-clock figures only; nothing here asserts on them:

1. ``GET /api/health`` latency (p50/p99, wrk at 1 and at 8 connections) idle, then while 40
   slow simulations are in flight (target: p99 ≤ 50 ms); how the 40 were answered;
2. design creates (wrk, ``POST /api/designs``) and saves (32 threads, each saving its own
   design: ``PUT`` with the revision it got back) at 32 connections: requests per second
   and latency p50/p99 (target: p99 ≤ 100 ms).

Everything is bounded in count and time (``DURATION_S`` per run) and talks to 127.0.0.1.
"""

from __future__ import annotations

import http.client
import json
import os
import re
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
QUICK = "--quick" in sys.argv
DURATION_S = 5 if QUICK else 15
SLOW_RUNS = 40
CONNECTIONS = 32
#: One slow simulation: 30 000 samples of two motion functions (seconds of work each).
SLOW = {"torques": ["0.3*sin(time)", "0.3*cos(time)"], "t_end": 30.0, "dt": 1e-3}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_studio(data_dir: str, root: Path = ROOT) -> tuple[subprocess.Popen, int]:
    port = free_port()
    env = {
        **os.environ,
        "PYTHONPATH": str(root),
        "STUDIO_DATA_DIR": data_dir,
        "STUDIO_VIEWER_ENABLED": "false",
        "STUDIO_STORAGE": "sql",
        "STUDIO_DATABASE_URL": "",
        "STUDIO_MAX_DESIGNS": "1000000",
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "app", "--port", str(port)],
        cwd=root,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if request(port, "GET", "/api/health")[0] == 200:
                return proc, port
        except OSError:
            time.sleep(0.1)
    proc.kill()
    raise RuntimeError("the studio did not start")


def request(port: int, method: str, path: str, body: object = None, timeout: float = 120):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        data = None if body is None else json.dumps(body)
        conn.request(method, path, body=data, headers={"Content-Type": "application/json"})
        r = conn.getresponse()
        raw = r.read()
        try:
            return r.status, json.loads(raw) if raw else {}
        except ValueError:
            return r.status, {}
    finally:
        conn.close()


def wrk(url: str, connections: int, seconds: int, script: str | None = None) -> dict:
    """req/s, p50 and p99 (ms) and non-2xx count of one wrk run."""
    cmd = [
        "wrk",
        f"-t{min(2, connections)}",
        f"-c{connections}",
        f"-d{seconds}s",
        "--latency",
        "--timeout",
        "30s",
    ]
    with tempfile.NamedTemporaryFile("w", suffix=".lua", delete=False) as f:
        if script:
            f.write(script)
    if script:
        cmd += ["-s", f.name]
    out = subprocess.run([*cmd, url], capture_output=True, text=True, timeout=seconds + 60).stdout
    os.unlink(f.name)

    def ms(label: str) -> float:
        m = re.search(rf"^\s+{label}\s+([\d.]+)(us|ms|s)\s*$", out, re.M)
        if m is None:
            return float("nan")
        return float(m.group(1)) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[m.group(2)]

    rps = re.search(r"Requests/sec:\s+([\d.]+)", out)
    bad = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", out)
    return {
        "rps": float(rps.group(1)) if rps else float("nan"),
        "p50": ms("50%"),
        "p99": ms("99%"),
        "non2xx": int(bad.group(1)) if bad else 0,
    }


def show(label: str, r: dict, target: str = "") -> None:
    if not r["rps"] > 0:
        print(
            f"  {label:<44s} no answer within {DURATION_S} s" + (f"  ({target})" if target else "")
        )
        return
    print(
        f"  {label:<44s} {r['rps']:8.0f} req/s  p50 {r['p50']:8.1f} ms  p99 {r['p99']:8.1f} ms"
        + (f"  non-2xx {r['non2xx']}" if r["non2xx"] else "")
        + (f"  ({target})" if target else "")
    )


def health_under_slow_simulations(port: int) -> None:
    url = f"http://127.0.0.1:{port}/api/health"
    show("health, idle (1 connection)", wrk(url, 1, DURATION_S))
    show("health, idle (8 connections)", wrk(url, 8, DURATION_S))
    answers: list[int] = []
    lock = threading.Lock()

    def slow() -> None:
        try:
            status = request(port, "POST", "/api/tracked/simulate", SLOW, timeout=600)[0]
        except (OSError, http.client.HTTPException):
            status = -1
        with lock:
            answers.append(status)

    threads = [threading.Thread(target=slow, daemon=True) for _ in range(SLOW_RUNS)]
    for t in threads:
        t.start()
    time.sleep(1.0)  # all sent and parsed
    one = wrk(url, 1, DURATION_S)
    eight = wrk(url, 8, DURATION_S)
    with lock:
        done = list(answers)
    show(f"health, {SLOW_RUNS} slow simulations (1 connection)", one, "target p99 <= 50 ms")
    show(f"health, {SLOW_RUNS} slow simulations (8 connections)", eight)
    codes = {c: done.count(c) for c in sorted(set(done))}
    print(
        f"  {'':<44s} slow runs answered during it: {len(done)} of {SLOW_RUNS} {codes}; "
        "the rest still queued or running"
    )


SAVE_SCRIPT = """
wrk.method = "POST"
wrk.body = '{"name": "bench"}'
wrk.headers["Content-Type"] = "application/json"
"""


def saves(port: int, seconds: float) -> tuple[float, float, float, int]:
    """req/s, p50, p99 (ms) and failures of CONNECTIONS threads saving their own design."""
    latencies: list[float] = []
    failures = [0]
    lock = threading.Lock()
    stop = time.monotonic() + seconds

    def saver(i: int) -> None:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        headers = {"Content-Type": "application/json"}
        conn.request("POST", "/api/designs", json.dumps({"name": f"saver {i}"}), headers)
        design = json.loads(conn.getresponse().read())
        mine: list[float] = []
        n = 0
        while time.monotonic() < stop:
            n += 1
            body = json.dumps({"revision": design["revision"], "notes": f"save {n}"})
            t0 = time.perf_counter()
            conn.request("PUT", f"/api/designs/{design['id']}", body, headers)
            r = conn.getresponse()
            raw = r.read()
            mine.append(time.perf_counter() - t0)
            if r.status != 200:
                with lock:
                    failures[0] += 1
                break
            design = json.loads(raw)
        conn.close()
        with lock:
            latencies.extend(mine)

    threads = [threading.Thread(target=saver, args=(i,)) for i in range(CONNECTIONS)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join(seconds + 120)
    elapsed = time.perf_counter() - t0
    latencies.sort()
    p99 = latencies[min(len(latencies) - 1, int(0.99 * len(latencies)))] if latencies else 0.0
    return (
        len(latencies) / elapsed,
        statistics.median(latencies) * 1e3 if latencies else float("nan"),
        p99 * 1e3,
        failures[0],
    )


def design_writes(port: int) -> None:
    url = f"http://127.0.0.1:{port}/api/designs"
    show(
        f"design creates, wrk ({CONNECTIONS} connections)",
        wrk(url, CONNECTIONS, DURATION_S, SAVE_SCRIPT),
        "target p99 <= 100 ms",
    )
    rps, p50, p99, failed = saves(port, DURATION_S)
    show(
        f"design saves, {CONNECTIONS} threads (own designs)",
        {"rps": rps, "p50": p50, "p99": p99, "non2xx": failed},
        "target p99 <= 100 ms",
    )


def main() -> None:
    if shutil.which("wrk") is None:
        print("bench_heavy needs wrk (apt-get install wrk)")
        return
    root = Path(os.environ.get("BENCH_ROOT", ROOT))  # another checkout, for a before/after
    print(f"== server under heavy work ({os.cpu_count()} cores; {root})")
    parts = {"designs": design_writes, "health": health_under_slow_simulations}
    if "--only" in sys.argv:
        parts = {k: v for k, v in parts.items() if k == sys.argv[sys.argv.index("--only") + 1]}
    for part in parts.values():
        data = tempfile.mkdtemp(prefix="bench-heavy-")
        proc, port = start_studio(data, root)
        try:
            part(port)
        finally:
            proc.terminate()
            try:
                proc.wait(60)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(10)
            shutil.rmtree(data, ignore_errors=True)


if __name__ == "__main__":
    main()
