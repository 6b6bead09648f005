"""``python -m app`` as a separate process on a free loopback port, for the tests that need a
real server process: several studio processes, a Dask cluster, signals, crashes, child
processes and a refused start."""

from __future__ import annotations

import http.client
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def studio_env(**settings: str) -> dict[str, str]:
    """The environment of a studio process: this one's, the viewer off, ``settings`` as
    ``STUDIO_<NAME>`` variables, and the repository importable."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("STUDIO_")}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["STUDIO_VIEWER_ENABLED"] = "false"
    env.update({f"STUDIO_{k.upper()}": v for k, v in settings.items()})
    return env


class StudioProcess:
    """One studio; ``request`` speaks JSON to it; ``stop`` ends it (SIGTERM, then SIGKILL)."""

    def __init__(self, startup_s: float = 60.0, **settings: str) -> None:
        self.port = free_port()
        self.log = tempfile.TemporaryFile()  # stderr (uvicorn's log): a pipe could fill up
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app", "--port", str(self.port)],
            cwd=ROOT,
            env=studio_env(**settings),
            stdout=subprocess.DEVNULL,
            stderr=self.log,
        )
        deadline = time.monotonic() + startup_s
        while True:
            try:
                if self.request("GET", "/api/health")[0] == 200:
                    return
            except OSError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"the studio did not start:\n{self.stderr()[-3000:]}")
            time.sleep(0.1)

    def stderr(self) -> str:
        self.log.seek(0)
        return self.log.read().decode(errors="replace")

    def request(
        self, method: str, path: str, body: object = None, timeout: float = 60
    ) -> tuple[int, object]:
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            data = None if body is None else json.dumps(body)
            conn.request(method, path, body=data, headers={"Content-Type": "application/json"})
            r = conn.getresponse()
            raw = r.read()
            kind = r.getheader("Content-Type") or ""
            return r.status, (json.loads(raw) if raw and "json" in kind else raw.decode())
        finally:
            conn.close()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
