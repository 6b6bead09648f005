"""Optimisation as a background job (``/api/optimize/jobs``): the same search as
``POST /api/optimize`` followed while it runs, cancelled with the best point so far, its
optimum stored as a design, its evaluations as a file named after the design."""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.sweeps.optimize import OptimizeSpec, optimize
from app.core.sweeps.optimize_jobs import OptimizeJobs

SPEC = {
    "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.1}},
    "objective": "envelope.round_min_diameter",
    "constraints": [{"output": "envelope.vertical_range", "op": ">=", "value": 0.01}],
    "max_evaluations": 6,
}
# One elbow passage takes a noticeable time and COBYLA over three variables takes tens of
# them (over one it converges within a few): the search is still running when the cancel
# arrives.
SLOW = {
    "variables": {
        "elbow.bend_radius": {"lo": 0.2, "hi": 0.6},
        "pipe.diameter": {"lo": 0.2, "hi": 0.3},
        "mechanism.arm_length": {"lo": 0.05, "hi": 0.1},
    },
    "objective": "elbow.worst_clearance",
    "sense": "max",
    "max_evaluations": 500,
}


def _wait(client, job_id: str, timeout: float = 120) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        body = client.get(f"/api/optimize/jobs/{job_id}").json()
        if body["status"] != "running" or time.monotonic() > deadline:
            return body
        time.sleep(0.05)


def _files(client, job_id: str) -> list[str]:
    directory = client.app.state.optimizations.directory
    return sorted(p.name for p in directory.glob(f"{job_id}.*"))


def test_a_job_finds_what_the_search_in_one_request_finds(client):
    d = client.post("/api/designs", json={"name": "Arm study", "family": "tracked"}).json()
    spec = {**SPEC, "design_id": d["id"]}
    r = client.post("/api/optimize/jobs", json=spec)
    assert r.status_code == 202, r.text
    job_id = r.json()["id"]
    body = _wait(client, job_id)
    assert body["status"] == "done", body
    assert body["design_id"] == d["id"] and body["design_name"] == "Arm study"
    result = body["result"]
    # the core's search on the stored design, in this process: the same evaluations
    stored = client.get(f"/api/designs/{d['id']}").json()
    from app.core.designs import Design

    direct = optimize(OptimizeSpec.model_validate(spec), Design.model_validate(stored))
    assert result["n_evaluations"] == direct.n_evaluations
    assert result["optimum"] == pytest.approx(direct.optimum)
    assert result["objective"] == pytest.approx(direct.objective)
    assert "evaluations" not in result  # sent once, beside it
    made = [e.model_dump() for e in direct.evaluations]
    assert [e["point"] for e in body["evaluations"]] == [e["point"] for e in made]
    # the server's verdict on each evaluation, checked here against the constraint itself
    bound = SPEC["constraints"][0]["value"]
    for e in body["evaluations"]:
        ok = e["objective"] is not None and not e["error"] and e["constraints"][0] >= bound
        assert e["feasible"] is ok, e
    best = body["evaluations"][body["best"]]
    assert best["point"] == result["optimum"] and best["objective"] == result["objective"]
    assert _files(client, job_id) == []  # progress and poll files gone once it finished
    assert body["progress"]["evaluations"] == result["n_evaluations"]
    assert body["progress"]["fraction"] == 1.0 and result["cancelled"] is False

    # the optimum as a design, made once; it holds the optimum's value
    made = client.post(f"/api/optimize/jobs/{job_id}/design")
    assert made.status_code == 201, made.text
    design = made.json()
    assert design["forked_from"] == d["id"] and design["name"].startswith("Arm study · optimum")
    arm = result["optimum"]["mechanism.arm_length"]
    assert design["tracked"]["mechanism"]["arm_length"] == pytest.approx(arm)
    again = client.post(f"/api/optimize/jobs/{job_id}/design")
    assert again.status_code == 200 and again.json()["id"] == design["id"]

    # its evaluations as CSV, named after the design
    csv = client.get(f"/api/optimize/jobs/{job_id}/result.csv")
    assert csv.status_code == 200
    assert csv.headers["content-disposition"].startswith(
        'attachment; filename="Arm-study-optimize.csv"'
    )
    assert len(csv.text.strip().splitlines()) == 1 + result["n_evaluations"]


def test_a_bad_spec_is_a_422_naming_the_field_before_any_job(client):
    bad = {**SPEC, "variables": {"mechanism.arm": {"lo": 0.05, "hi": 0.1}}}
    r = client.post("/api/optimize/jobs", json=bad)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "variables", "mechanism.arm"]
    r = client.post("/api/optimize/jobs", json={**SPEC, "objective": "envelope.nothing"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "objective"]
    r = client.post("/api/optimize/jobs", json={**SPEC, "max_evaluations": 10_000})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "max_evaluations"]
    assert client.get("/api/optimize/jobs/nope").status_code == 404


def test_a_cancel_ends_the_search_with_the_best_point_so_far(client):
    job_id = client.post("/api/optimize/jobs", json=SLOW).json()["id"]
    deadline = time.monotonic() + 60
    while client.get(f"/api/optimize/jobs/{job_id}").json()["progress"]["evaluations"] < 1:
        assert time.monotonic() < deadline, "no evaluation within a minute"
        time.sleep(0.05)
    r = client.delete(f"/api/optimize/jobs/{job_id}")
    assert r.status_code == 200
    body = _wait(client, job_id)
    assert body["status"] == "cancelled", body
    result = body["result"]
    assert result["cancelled"] is True and "cancelled after" in result["message"]
    assert 1 <= result["n_evaluations"] < 500
    # the answer is the best of the evaluations made (maximised)
    made = [e["objective"] for e in body["evaluations"] if e["objective"] is not None]
    assert result["objective"] == max(made)
    assert _files(client, job_id) == []  # no cancel file left behind
    # a cancel of a finished job leaves it as it is
    assert client.delete(f"/api/optimize/jobs/{job_id}").json()["status"] == "cancelled"


def test_the_jobs_bound_leaves_a_heavy_worker_free():
    """2+ heavy workers: the jobs may hold all but one; one: a job of its own (see the
    setting), in a pool that is not the heavy routes'."""
    assert Settings(heavy_workers=2).resolved_optimize_jobs() == 1
    assert Settings(heavy_workers=4).resolved_optimize_jobs() == 3
    assert Settings(heavy_workers=1).resolved_optimize_jobs() == 1
    assert Settings(heavy_workers=4, optimize_jobs=2).resolved_optimize_jobs() == 2


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    """A server of one heavy worker."""
    settings = Settings(
        viewer_enabled=False,
        heavy_workers=1,
        data_dir=tmp_path_factory.mktemp("one-worker"),
    )
    with TestClient(create_app(settings)) as c:
        assert c.get("/api/optimize/jobs/none").status_code == 404  # makes the app's jobs
        yield c


class _Stuck:
    """A pool whose workers never get to the job: it waits until cancelled."""

    def submit(self, fn, *args, timeout_s):
        return Future()


def test_a_job_runs_beside_the_heavy_worker_and_one_more_is_a_429(one_worker):
    client = one_worker
    job_id = client.post("/api/optimize/jobs", json=SPEC).json()["id"]
    assert _wait(client, job_id)["status"] == "done"
    own = client.app.state.optimize_pool  # one heavy worker: the jobs have their own
    assert own is not client.app.state.heavy and own.pids()
    assert not set(own.pids()) & set(client.app.state.heavy.pids())

    client.app.state.optimize_pool = _Stuck()
    try:
        waiting = client.post("/api/optimize/jobs", json=SPEC).json()["id"]
        r = client.post("/api/optimize/jobs", json=SPEC)
        assert r.status_code == 429, r.text
        assert int(r.headers["retry-after"]) >= 1
        assert r.json()["detail"][0]["type"] == "too_many_optimizations"
        # no result to download while it runs: a conflict that says so
        r = client.get(f"/api/optimize/jobs/{waiting}/result.csv")
        assert r.status_code == 409 and "running" in r.json()["detail"][0]["msg"]
        body = client.delete(f"/api/optimize/jobs/{waiting}").json()
        assert body["status"] == "cancelled" and body["error"] == "cancelled before it started"
        assert _files(client, waiting) == []  # no cancel file left behind
        r = client.get(f"/api/optimize/jobs/{waiting}/result.csv")
        assert r.status_code == 409 and "failed" not in r.json()["detail"][0]["msg"]
    finally:
        client.app.state.optimize_pool = own


def test_a_job_nobody_follows_is_cancelled(one_worker):
    client = one_worker
    jobs = client.app.state.optimizations
    idle, jobs.idle_s = jobs.idle_s, 0.01  # nobody reads its status within 10 ms
    try:
        job_id = client.post("/api/optimize/jobs", json=SLOW).json()["id"]
    finally:
        jobs.idle_s = idle
    job = jobs.get(job_id)  # watched without a status read
    deadline = time.monotonic() + 120
    while job.active and time.monotonic() < deadline:
        time.sleep(0.1)
    assert job.status == "cancelled" and job.result is not None and job.result.cancelled
    assert job.result.n_evaluations < SLOW["max_evaluations"]
    assert _files(client, job_id) == []


def test_finished_jobs_beyond_keep_are_forgotten(one_worker):
    client = one_worker
    jobs = client.app.state.optimizations
    keep, jobs.keep = jobs.keep, 1
    try:
        first = client.post("/api/optimize/jobs", json=SPEC).json()["id"]
        assert _wait(client, first)["status"] == "done"
        second = client.post("/api/optimize/jobs", json=SPEC).json()["id"]
        assert _wait(client, second)["status"] == "done"
        third = client.post("/api/optimize/jobs", json=SPEC).json()["id"]  # forgets the first
        r = client.get(f"/api/optimize/jobs/{first}")
        assert r.status_code == 404 and r.json()["detail"][0]["loc"] == ["path", "job_id"]
        assert client.delete(f"/api/optimize/jobs/{first}").status_code == 404
        assert client.get(f"/api/optimize/jobs/{second}").status_code == 200
        assert _wait(client, third)["status"] == "done"
    finally:
        jobs.keep = keep


def test_the_optimum_is_stored_once_when_asked_twice_at_once(client):
    job_id = client.post("/api/optimize/jobs", json=SPEC).json()["id"]
    assert _wait(client, job_id)["status"] == "done"
    with ThreadPoolExecutor(2) as pool:
        answers = list(
            pool.map(lambda _: client.post(f"/api/optimize/jobs/{job_id}/design"), range(2))
        )
    assert sorted(a.status_code for a in answers) == [200, 201], [a.text for a in answers]
    assert answers[0].json()["id"] == answers[1].json()["id"]


def test_files_of_a_killed_server_are_removed_and_a_late_cancel_leaves_none(tmp_path):
    directory = tmp_path / "optimize"
    directory.mkdir()
    (directory / "old.cancel").touch()
    (directory / "old.evaluations.jsonl").write_text("{}\n")
    for path in directory.iterdir():  # untouched for longer than a job lives
        os.utime(path, (time.time() - 7200, time.time() - 7200))
    (directory / "another-process.polled").touch()  # a job of a process sharing the directory
    jobs = OptimizeJobs(directory, stale_s=3600)
    assert [p.name for p in directory.iterdir()] == ["another-process.polled"]
    (directory / "another-process.polled").unlink()

    def run(fn, *args):  # a worker that has already answered
        done: Future = Future()
        done.set_result(optimize(OptimizeSpec.model_validate({**SPEC, "max_evaluations": 3})))
        return done

    job = jobs.submit(OptimizeSpec.model_validate(SPEC), None, budget_s=60, run=run)
    assert job.status == "done"
    jobs.cancel(job.id)  # after the finish: nothing to stop, no file made
    assert list(directory.iterdir()) == []


def test_a_cancel_answers_the_job_it_found_even_if_forgotten_just_after(client, monkeypatch):
    """The job dropped (beyond ``keep``) right after the cancel found it: its status, not a
    500 from looking it up again."""
    job_id = client.post("/api/optimize/jobs", json=SPEC).json()["id"]
    assert _wait(client, job_id)["status"] == "done"
    found = OptimizeJobs.get

    def get_then_forget(self, job_id):
        job = found(self, job_id)
        with self._lock:
            self._jobs.pop(job_id, None)
        return job

    monkeypatch.setattr(OptimizeJobs, "get", get_then_forget)
    r = client.delete(f"/api/optimize/jobs/{job_id}")
    assert r.status_code == 200 and r.json()["status"] == "done", r.text
    monkeypatch.undo()
    assert client.get(f"/api/optimize/jobs/{job_id}").status_code == 404


def test_a_cancel_racing_the_finish_leaves_no_cancel_file(tmp_path):
    """The finish lands between the cancel's "is it running?" and its file: the file is
    made and removed under one lock, so none outlives the job."""
    from app.core.sweeps.optimize_jobs import OptimizeJob

    done: Future = Future()
    done.set_result(optimize(OptimizeSpec.model_validate({**SPEC, "max_evaluations": 3})))
    finishing: list[threading.Thread] = []

    class Racing(OptimizeJob):
        @property
        def active(self) -> bool:
            running = self.status == "running"
            if running and not finishing:  # the worker answers right now
                finishing.append(threading.Thread(target=self.finish, args=(done,)))
                finishing[0].start()
                finishing[0].join(0.5)  # done unless the cancel holds the job's lock
            return running

    job = Racing(OptimizeSpec.model_validate(SPEC), None, 60, tmp_path)
    job.cancel()
    finishing[0].join(30)
    assert job.status == "done" and not job.cancel_path.exists()
    assert list(tmp_path.iterdir()) == []
