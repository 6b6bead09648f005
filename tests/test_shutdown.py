"""A normal stop (SIGTERM) of ``python -m app`` leaves no child process behind: not the
sweeps' pool workers, not the heavy pool's, not the forkserver or the resource tracker, even
with a per-point sweep and a heavy request still computing."""

from __future__ import annotations

import http.client
import signal
import threading
import time

import psutil
import pytest

from tests.support.studio import StudioProcess

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGTERM"), reason="needs SIGTERM")

#: A per-point sweep of elbow passages, far more points than finish before the stop.
SWEEP = {"parameters": {"elbow.bend_radius": {"grid": [0.2, 0.6, 2000]}}, "analyses": ["elbow"]}
#: A simulation that computes until well after the stop.
# slow but sound: a fast ripple keeps the integrator's steps short, the mean torque just
# over the pull force's (no divergence before t_end)
SLOW = {
    "torques": ["0.15 + 0.05*sin(5000*time)", "0.15 + 0.05*cos(5000*time)"],
    "t_end": 100.0,
    "dt": 1e-4,
}


def _wait(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.1)


def test_sigterm_leaves_no_child_process(tmp_path):
    studio = StudioProcess(
        data_dir=str(tmp_path),
        heavy_workers="1",
        max_samples="2000000",
        simulation_timeout_s="300",
        heavy_timeout_s="300",
    )
    answers: list = []

    def slow_request() -> None:
        try:
            answers.append(studio.request("POST", "/api/tracked/simulate", SLOW, timeout=120)[0])
        except (OSError, http.client.HTTPException) as exc:  # the server went away
            answers.append(exc)

    heavy = threading.Thread(target=slow_request)
    try:
        status, created = studio.request("POST", "/api/sweeps", SWEEP)
        assert status == 202, created
        sweep = f"/api/sweeps/{created['id']}?limit=0"
        _wait(lambda: studio.request("GET", sweep)[1]["progress"]["done"], 120, "sweep points")
        heavy.start()
        server = psutil.Process(studio.proc.pid)

        def pool_workers() -> list[psutil.Process]:
            """The forkserver's children (the sweep's workers and the heavy one) at work."""
            tree = server.children(recursive=True)
            busy = [p for p in tree if p.ppid() != server.pid and p.cpu_percent(0.05) > 0]
            return busy if len(tree) >= 5 else []

        assert _wait(pool_workers, 120, "the pool workers")
        children = server.children(recursive=True)
        studio.proc.send_signal(signal.SIGTERM)
        # uvicorn stops gracefully, then re-raises the signal it caught: -SIGTERM
        assert studio.proc.wait(60) in (0, -signal.SIGTERM)
        gone, alive = psutil.wait_procs(children, timeout=30)
        assert alive == [], [(p.pid, p.cmdline()) for p in alive]
        heavy.join(60)
        # the heavy request was stopped within the grace period, with a 503
        assert answers == [503]
    finally:
        studio.stop()
        heavy.join(1)
