"""``python -m app`` as a child process on a free port with its own data directory, for the
tests that need a real server process (signals, crashes, child processes)."""

from __future__ import annotations

import http.client
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StudioProcess:
    """The studio (viewer off, SQLite in ``data_dir``) with extra ``STUDIO_*`` variables."""

    def __init__(self, data_dir: Path, env: dict[str, str] | None = None, start_s: float = 60):
        self.port = free_port()
        full_env = {
            **os.environ,
            "STUDIO_DATA_DIR": str(data_dir),
            "STUDIO_VIEWER_ENABLED": "false",
            "STUDIO_DATABASE_URL": "",
            "STUDIO_STORAGE": "sql",
            **(env or {}),
        }
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app", "--port", str(self.port)],
            cwd=ROOT,
            env=full_env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        deadline = time.monotonic() + start_s
        while True:
            try:
                if self.request("GET", "/api/health")[0] == 200:
                    break
            except OSError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.proc.kill()
                raise RuntimeError("the studio did not start")
            time.sleep(0.05)

    def request(
        self, method: str, path: str, body: object = None, timeout: float = 10
    ) -> tuple[int, dict]:
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            data = None if body is None else json.dumps(body)
            conn.request(method, path, body=data, headers={"Content-Type": "application/json"})
            r = conn.getresponse()
            raw = r.read()
            return r.status, (json.loads(raw) if raw else {})
        finally:
            conn.close()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
