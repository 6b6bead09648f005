"""A heavy request whose client closes its connection gives its task up: the running
simulation's worker is killed and replaced at once (not when the task's budget ends), so the
next heavy request does not wait for a result nobody will read. Over a real server on
127.0.0.1 (a test client never disconnects)."""

from __future__ import annotations

import json
import socket
import time

import psutil

from app.core.config import Settings
from tests.api.test_heavy import QUICK, SLOW
from tests.support.live import free_port, serve_app

LONG_S = 600.0  # the budgets: the task would otherwise run this long


def _wait(predicate, timeout: float = 60, what: str = "condition"):
    deadline = time.monotonic() + timeout
    while not (value := predicate()):
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)
    return value


def test_a_client_gone_frees_the_heavy_worker(tmp_path):
    settings = Settings(
        port=free_port(),
        viewer_enabled=False,
        storage="memory",
        data_dir=tmp_path,
        max_samples=2_000_000,
        heavy_workers=1,
        heavy_timeout_s=LONG_S,
        simulation_timeout_s=LONG_S,
    )
    with serve_app(settings) as live:
        assert live.request("POST", "/api/tracked/simulate", QUICK)[0] == 200
        pool = live.app.state.heavy
        (worker,) = pool.pids()
        body = json.dumps(SLOW).encode()
        request = (
            f"POST /api/tracked/simulate HTTP/1.1\r\nHost: 127.0.0.1:{live.port}\r\n"
            f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n"
        ).encode() + body
        with socket.create_connection(("127.0.0.1", live.port), timeout=10) as client:
            client.sendall(request)
            _wait(lambda: pool.in_flight == 1, what="the simulation to reach the pool")
        # the client has gone: the worker computing for it is killed, the pool is free
        _wait(lambda: pool.in_flight == 0, timeout=LONG_S / 10, what="the task to be given up")
        _wait(
            lambda: (
                not psutil.pid_exists(worker)
                or psutil.Process(worker).status() == psutil.STATUS_ZOMBIE
            ),
            what="the worker to end",
        )
        status, answer = live.request("POST", "/api/tracked/simulate", QUICK)
        assert status == 200 and len(answer["t"]) == 51
        assert pool.pids() != [worker]
