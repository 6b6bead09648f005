"""HTTP load with wrk against servers started here on 127.0.0.1 (``bench_api``, ``bench_load``).

Each server runs in its own process (uvicorn, one worker, as ``python -m app`` runs it); wrk
runs one thread and ``CONNECTIONS`` connections for ``seconds`` and reports requests/s and the
latency distribution (``--latency``: p50 and p99 are read from it). A request body is sent by
a small Lua script. Install wrk with ``apt-get install -y wrk`` (Debian's package).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONNECTIONS = 32
_UNITS = {"us": 1e-3, "ms": 1.0, "s": 1e3, "m": 60e3}


@dataclass
class Load:
    """What wrk measured for one route."""

    label: str
    rps: float
    p50_ms: float
    p99_ms: float
    errors: int  # non-2xx/3xx responses and socket errors
    load: str = ""  # the machine's load average when the run ended
    cpu_ms: float | None = None  # the server's CPU time per request (all its threads)

    def line(self, anchor: Load | None = None) -> str:
        ratio = f"{self.rps / anchor.rps:5.2f} x {anchor.label}" if anchor else ""
        errors = f"  errors {self.errors}" if self.errors else ""
        load = f"  ({self.load})" if self.load else ""
        cpu = f"  server CPU {self.cpu_ms:.2f} ms/req" if self.cpu_ms is not None else ""
        return (
            f"  {self.label:<34} {self.rps:8.0f} req/s  p50 {self.p50_ms:7.2f} ms  "
            f"p99 {self.p99_ms:8.2f} ms  {ratio}{errors}{cpu}{load}"
        )


def wrk_path() -> str:
    path = shutil.which("wrk")
    if path is None:
        sys.exit("wrk is not installed: apt-get install -y wrk (Debian's package)")
    return path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_ready(url: str, proc: subprocess.Popen, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"the server for {url} did not start") from None
            time.sleep(0.2)


def _wait_idle(pid: int, timeout: float = 120, busy: float = 0.1) -> None:
    """Wait until the process ``pid`` is idle: start-up work in the background (the studio's
    kernel warm-up, the heap freeze after it) would otherwise be measured with the first
    route. Idle: under ``busy`` of a core over half a second (without psutil: no wait)."""
    try:
        import psutil
    except ImportError:
        return
    process = psutil.Process(pid)
    deadline = time.monotonic() + timeout
    before = _cpu_s(process)
    while time.monotonic() < deadline:
        time.sleep(0.5)
        now = _cpu_s(process)
        if now - before < busy * 0.5:
            return
        before = now


@contextmanager
def server(
    argv: list[str], ready_path: str, env: dict[str, str | None] | None = None
) -> Iterator[str]:
    """Run ``argv`` (which must listen on the port in ``$PORT``) until the block ends; yields
    its base URL once ``ready_path`` answers. ``env``: variables to set (None: to unset)."""
    port = free_port()
    merged = {**os.environ, **(env or {}), "PORT": str(port)}
    full_env = {k: v for k, v in merged.items() if v is not None}
    full_env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), full_env.get("PYTHONPATH")]))
    argv = [a.replace("{port}", str(port)) for a in argv]
    proc = subprocess.Popen(
        argv, cwd=ROOT, env=full_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_ready(base + ready_path, proc)
        _wait_idle(proc.pid)
        yield base
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@contextmanager
def studio(**settings: str) -> Iterator[str]:
    """The studio (``python -m app``) with its own database in a temporary directory and no
    viewer; ``settings`` are extra ``STUDIO_*`` variables."""
    data = tempfile.mkdtemp(prefix="studio-bench-")
    # No token, whatever the calling shell has set (a blank one is refused).
    env: dict[str, str | None] = {
        "STUDIO_DATA_DIR": data,
        "STUDIO_VIEWER_ENABLED": "false",
        "STUDIO_TOKEN": None,
    }
    env.update({f"STUDIO_{k.upper()}": v for k, v in settings.items()})
    try:
        with server(
            [sys.executable, "-m", "app", "--host", "127.0.0.1", "--port", "{port}"],
            "/api/health",
            env,
        ) as base:
            yield base
    finally:
        shutil.rmtree(data, ignore_errors=True)


@contextmanager
def bare() -> Iterator[str]:
    """The bare FastAPI app of ``bench/_bare_app.py`` under uvicorn, as the studio runs."""
    argv = [sys.executable, "-m", "uvicorn", "bench._bare_app:app", "--host", "127.0.0.1"]
    argv += ["--port", "{port}", "--log-level", "warning", "--no-access-log"]
    with server(argv, "/ping") as base:
        yield base


def run(
    label: str,
    url: str,
    *,
    method: str = "GET",
    body: object | None = None,
    seconds: float = 10,
    connections: int = CONNECTIONS,
    lua: str | None = None,
    server_cpu: bool = False,
) -> Load:
    """wrk at ``connections`` for ``seconds`` against one URL (a JSON body if given; ``lua``:
    a wrk script of its own instead, e.g. one that makes each request from the last answer).
    ``server_cpu``: also the CPU time the server process spent per request, a figure that
    other work on the machine disturbs far less than the latencies."""
    process = _listening_process(url) if server_cpu else None
    cpu_before = _cpu_s(process)
    script = None
    args = [wrk_path(), "-t1", f"-c{connections}", f"-d{seconds:g}s", "--timeout", "10s"]
    args += ["--latency", "-s"]
    with tempfile.NamedTemporaryFile("w", suffix=".lua", delete=False) as f:
        script = f.name
        f.write(f"wrk.method = {json.dumps(method)}\n")
        if body is not None:
            f.write(f"wrk.body = {json.dumps(json.dumps(body))}\n")
            f.write('wrk.headers["Content-Type"] = "application/json"\n')
        if lua is not None:
            f.write(lua)
    try:
        out = subprocess.run(
            [*args, script, url], capture_output=True, text=True, timeout=seconds + 30, check=True
        ).stdout
    finally:
        os.unlink(script)
    load = Load(
        label,
        _rps(out),
        _percentile(out, "50%"),
        _percentile(out, "99%"),
        _errors(out),
        load_average(),
    )
    if process is not None:
        requests = int(re.search(r"(\d+) requests in", out).group(1))
        load.cpu_ms = 1e3 * (_cpu_s(process) - cpu_before) / max(1, requests)
    return load


def _listening_process(url: str):  # type: ignore[no-untyped-def]
    """The local process listening on ``url``'s port (None without psutil)."""
    try:
        import psutil
    except ImportError:
        return None
    port = int(re.search(r":(\d+)", url.split("//", 1)[1]).group(1))
    for conn in psutil.net_connections("tcp"):
        if conn.status == psutil.CONN_LISTEN and conn.laddr.port == port and conn.pid:
            return psutil.Process(conn.pid)
    return None


def _cpu_s(process) -> float:  # type: ignore[no-untyped-def]
    if process is None:
        return 0.0
    times = process.cpu_times()
    return times.user + times.system


def _rps(out: str) -> float:
    return float(re.search(r"Requests/sec:\s+([\d.]+)", out).group(1))


def _percentile(out: str, which: str) -> float:
    value, unit = re.search(rf"^\s+{which}\s+([\d.]+)(us|ms|s|m)\s*$", out, re.M).groups()
    return float(value) * _UNITS[unit]


def _errors(out: str) -> int:
    errors = 0
    if m := re.search(r"Non-2xx or 3xx responses:\s+(\d+)", out):
        errors += int(m.group(1))
    if m := re.search(r"Socket errors: connect (\d+), read (\d+), write (\d+), timeout (\d+)", out):
        errors += sum(int(x) for x in m.groups())
    return errors


def load_average() -> str:
    """The 1, 5 and 15 minute load averages (what else the machine was doing)."""
    try:
        return "load average " + ", ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "load average ?"


def machine() -> str:
    """One line: CPU model, cores and memory of this machine (for the README's figures)."""
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
        mem = int(re.search(r"MemTotal:\s+(\d+)", Path("/proc/meminfo").read_text()).group(1))
        mem_text = f"{mem / 2**20:.0f} GiB"
    except OSError:
        mem_text = "? GiB"
    return f"{model}, {os.cpu_count()} cores, {mem_text}, Python {sys.version.split()[0]}"
