"""Heavy routes run in the bounded heavy pool: with it full a heavy request gets 503 and
Retry-After, health and the design store still answer, and a run past the hard budget is
stopped with a clear 422 (its worker replaced)."""

from __future__ import annotations

import threading
import time

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from tests.support.processes import process_gone

#: A simulation that runs until its own budget (a 10 ms step over a 10⁵ s horizon would be
#: 10⁷ samples; max_samples is raised so that the sample cap does not refuse it first).
# slow but sound: a fast ripple keeps the integrator's steps short, the mean torque just
# over the pull force's (no divergence before t_end)
SLOW = {
    "torques": ["0.15 + 0.05*sin(5000*time)", "0.15 + 0.05*cos(5000*time)"],
    "t_end": 100.0,
    "dt": 1e-4,
}
PIPE = {"shape": "circular", "diameter": 0.25, "orientation": "horizontal"}
QUICK = {"torques": [0.1, 0.1], "t_end": 0.5, "dt": 0.01}


def _app(tmp_path, **over) -> TestClient:
    settings = Settings(
        viewer_enabled=False,
        storage="memory",
        data_dir=tmp_path,
        max_samples=2_000_000,
        heavy_workers=1,
        **over,
    )
    return TestClient(create_app(settings))


def _wait_in_flight(client: TestClient, n: int, timeout: float = 60) -> None:
    pool = client.app.state.heavy
    deadline = time.monotonic() + timeout
    while pool.in_flight < n:
        assert time.monotonic() < deadline, "the slow request never reached the pool"
        time.sleep(0.02)


def test_full_heavy_queue_answers_503_with_retry_after_and_cheap_routes_still_answer(tmp_path):
    with _app(tmp_path, heavy_queue=0, simulation_timeout_s=4.0) as client:
        slow: list = []
        t = threading.Thread(
            target=lambda: slow.append(client.post("/api/tracked/simulate", json=SLOW))
        )
        t.start()
        try:
            _wait_in_flight(client, 1)
            busy = client.post("/api/tracked/simulate", json=QUICK)
            assert busy.status_code == 503, busy.text
            assert int(busy.headers["Retry-After"]) >= 1
            assert busy.json()["detail"][0]["type"] == "busy"
            for path, body in (("/api/tracked/envelope", {}), ("/api/rolling/gait", {})):
                r = client.post(path, json=body)
                assert r.status_code == 503 and "Retry-After" in r.headers, path
            # the cheap routes do not queue behind the heavy one
            assert client.get("/api/health").status_code == 200
            made = client.post("/api/designs", json={"name": "while busy"})
            assert made.status_code == 201
            assert client.get(f"/api/designs/{made.json()['id']}").status_code == 200
            assert client.post("/api/tracked/fit", json={"pipe": PIPE}).status_code == 200
            assert client.app.state.heavy.in_flight == 1  # the slow one is still running
        finally:
            t.join(120)
        # the slow run stopped at its own simulation budget, then the queue has room again
        assert slow[0].status_code == 422 and slow[0].json()["detail"][0]["type"] == "timeout"
        assert client.post("/api/tracked/simulate", json=QUICK).status_code == 200


def test_a_run_past_the_hard_budget_is_stopped_and_answers_a_clear_error(tmp_path):
    with _app(tmp_path, heavy_timeout_s=1.0, simulation_timeout_s=600.0) as client:
        assert client.post("/api/tracked/simulate", json=QUICK).status_code == 200
        (worker,) = client.app.state.heavy.pids()
        started = time.monotonic()
        r = client.post("/api/tracked/simulate", json=SLOW)
        assert time.monotonic() - started < 30  # not the simulation's own 600 s
        assert r.status_code == 422, r.text
        err = r.json()["detail"][0]
        assert err["type"] == "timeout" and "budget of 1 s" in err["msg"]
        assert process_gone(worker)  # killed, not left computing
        again = client.post("/api/tracked/simulate", json=QUICK)
        assert again.status_code == 200 and len(again.json()["t"]) == 51


def test_heavy_routes_answer_as_before(tmp_path):
    """The same JSON and CSV, errors and status codes through the pool."""
    with _app(tmp_path) as client:
        out = client.post("/api/tracked/simulate", json=QUICK)
        assert out.status_code == 200 and out.headers["content-type"] == "application/json"
        assert out.json()["t"][-1] == pytest.approx(0.5)
        csv = client.post("/api/tracked/simulate", params={"format": "csv"}, json=QUICK)
        assert csv.headers["content-type"].startswith("text/csv") and csv.text.startswith("t,")
        bad = client.post("/api/tracked/simulate", json={"torques": ["sin(", 0], "t_end": 1})
        assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "torques", 0]
        stl = client.post("/api/tracked/export/stl", json={})
        assert stl.status_code == 200 and stl.headers["content-type"] == "model/stl"


def test_optimisation_stops_at_its_time_budget_with_the_best_so_far(tmp_path):
    spec = {
        "variables": {"elbow.bend_radius": {"lo": 0.2, "hi": 0.6}},
        "fixed": {"pipe.diameter": 0.25},
        "objective": "elbow.worst_clearance",
        "sense": "max",
        "max_evaluations": 500,
    }
    with _app(tmp_path, optimize_budget_s=1e-3) as client:
        r = client.post("/api/optimize", json=spec)
        assert r.status_code == 200, r.text
        body = r.json()
    # one elbow passage takes far longer than a millisecond: no second evaluation starts
    assert body["stopped_by_budget"] is True and body["n_evaluations"] <= 1
    assert "time budget of 0.001 s" in body["message"]


def test_a_heavy_route_reads_the_stored_design_its_request_names(tmp_path):
    """The in-memory store lives in the server process only: the worker gets the design."""
    with _app(tmp_path) as client:
        made = client.post("/api/designs", json={"name": "sim", "family": "tracked"}).json()
        r = client.post("/api/tracked/simulate", json={"design_id": made["id"], "t_end": 0.2})
        assert r.status_code == 200, r.text
        missing = client.post("/api/tracked/simulate", json={"design_id": "nope", "t_end": 0.2})
        assert missing.status_code == 404 and missing.json()["detail"][0]["loc"] == [
            "body",
            "design_id",
        ]
