"""Sweep jobs: limits on running and queued jobs, finished results on disk only, purge, expiry,
and jobs shared between managers (processes) through one directory."""

from __future__ import annotations

import gc
import json
import subprocess
import sys
import threading
import time
import weakref
from concurrent.futures import Future

import pytest

from app.core.sweeps import JobManager, JobNotFound, JobsFull, SweepSpec, evaluate_point, plan
from app.core.sweeps import jobs as jobs_module

N = 12


class _GatedExecutor:
    """Runs a chunk (in this process) only once ``open`` is set; until then its future stays
    pending, as a long computation would."""

    kind = "local"
    workers = 1

    def __init__(self) -> None:
        self.open = threading.Event()
        self._pending: list[tuple[Future, object, tuple]] = []
        self._lock = threading.Lock()

    def submit(self, fn, *args, key=None):
        f: Future = Future()
        if self.open.is_set():
            f.set_result(fn(*args))
        else:
            with self._lock:
                self._pending.append((f, fn, args))
        return f

    def release(self) -> None:
        self.open.set()
        with self._lock:
            pending, self._pending = self._pending, []
        for f, fn, args in pending:
            if not f.cancelled():
                f.set_result(fn(*args))


@pytest.fixture
def gated(monkeypatch):
    executor = _GatedExecutor()
    monkeypatch.setattr(JobManager, "_executor", lambda self: executor)
    yield executor
    executor.release()


def _plan(n: int = N):
    spec = SweepSpec.model_validate(
        {
            "family": "sqr",
            "parameters": {"shell.R1": {"grid": [0.12, 0.16, n]}},
            "analyses": ["sqr"],
        }
    )
    return plan(spec, max_points=10**6)


def _until(cond, what: str, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(0.02)


def _files(m: JobManager, job_id: str) -> list[str]:
    return sorted(p.name for p in m.dir.iterdir() if p.name.startswith(job_id))


# ----------------------------------------------------------------------------- limits
def test_running_and_queued_jobs_are_bounded(tmp_path, gated):
    m = JobManager(tmp_path, max_running=1, max_queued=1)
    first = m.submit(_plan())
    _until(lambda: first.status == "running", "the first job to run")
    second = m.submit(_plan())
    time.sleep(0.3)
    assert second.status == "queued"  # waits for the one slot
    with pytest.raises(JobsFull, match="1 running and 1 queued") as caught:
        m.submit(_plan())
    assert caught.value.retry_after_s > 0
    # a queued job stays reported (its heartbeat is kept) and can be cancelled while it waits
    assert json.loads((m.dir / f"{second.id}.json").read_text())["status"] == "queued"
    m.cancel(first.id)
    _until(lambda: second.status == "running", "the queued job to take the free slot")
    third = m.submit(_plan())  # room again: one running, one queued
    assert third.status == "queued"
    m.cancel(third.id)
    assert third.status == "cancelled" and m.table(third).n_done == 0
    gated.release()
    m.wait(second.id, 60)
    assert second.status == "done" and m.table(second).n_done == N
    m.close()


# ----------------------------------------------------------------------------- memory
def test_a_finished_job_is_kept_on_disk_only_and_read_on_demand(tmp_path, gated):
    gated.release()
    m = JobManager(tmp_path)
    job = m.submit(_plan())
    m.wait(job.id, 60)
    assert job.status == "done"
    rows = job.table.rows()
    table = weakref.ref(job.table)
    job_id = job.id
    del job
    gc.collect()
    assert table() is None  # the manager keeps no finished rows in memory
    again = m.get(job_id)
    assert again.table is None and again.status == "done" and again.progress()["done"] == N
    assert m.table(again).rows() == rows  # read from its Parquet file
    assert m.list()[0].id == job_id
    for r in rows[::4]:
        ref, err = evaluate_point(_plan().design(r["index"]), ["sqr"])
        assert bool(err) == bool(r["error"])
        assert all(r[k] == pytest.approx(v, rel=1e-9, abs=1e-12) for k, v in ref.items())


# ----------------------------------------------------------------------------- purge
def test_purge_removes_a_finished_job_and_its_files(tmp_path, gated):
    gated.release()
    m = JobManager(tmp_path)
    job = m.submit(_plan())
    m.wait(job.id, 60)
    assert f"{job.id}.parquet" in _files(m, job.id)
    m.purge(job.id)
    assert _files(m, job.id) == []
    with pytest.raises(JobNotFound):
        m.get(job.id)
    assert m.list() == []
    with pytest.raises(JobNotFound):
        JobManager(tmp_path).get(job.id)  # gone for a restarted server too


def test_purge_of_a_running_job_cancels_it_and_leaves_no_file(tmp_path, gated, monkeypatch):
    monkeypatch.setattr(jobs_module, "FLUSH_S", 0.0)
    m = JobManager(tmp_path)
    job = m.submit(_plan())
    _until(lambda: job.status == "running", "the job to run")
    m.purge(job.id)
    assert job.status == "cancelled" and not job.thread.is_alive()
    assert _files(m, job.id) == []
    with pytest.raises(JobNotFound):
        m.get(job.id)


# ----------------------------------------------------------------------------- expiry
def test_jobs_older_than_the_maximum_age_expire(tmp_path, gated):
    gated.release()
    m = JobManager(tmp_path, max_age_s=3600)
    old = m.submit(_plan())
    m.wait(old.id, 60)
    gated.open.clear()
    running = m.submit(_plan())
    _until(lambda: running.status == "running", "the second job to run")
    assert m.expire(now=time.time() + 1800) == []  # younger than an hour
    assert m.expire(now=time.time() + 7200) == [old.id]  # the running one never expires
    assert _files(m, old.id) == [] and [j.id for j in m.list()] == [running.id]
    # at start a manager removes what is too old (here: everything finished)
    m.cancel(running.id)
    assert JobManager(tmp_path, max_age_s=1e-9).list() == []
    assert JobManager(tmp_path).list() == []
    m.close()


def test_no_maximum_age_keeps_jobs(tmp_path, gated):
    gated.release()
    m = JobManager(tmp_path, max_age_s=None)
    job = m.submit(_plan(2))
    m.wait(job.id, 60)
    assert m.expire(now=time.time() + 10**9) == []
    assert m.get(job.id).status == "done"


# ----------------------------------------------------------------------------- shared
def test_another_manager_reports_cancels_and_purges_a_running_job(tmp_path, gated, monkeypatch):
    """Two managers on one directory, as two studio processes sharing a volume: the second
    sees the first's job running with its progress and rows, and its cancel and purge
    requests reach the job."""
    monkeypatch.setattr(jobs_module, "FLUSH_S", 0.0)
    monkeypatch.setattr(jobs_module, "HEARTBEAT_S", 0.05)
    a, b = JobManager(tmp_path), JobManager(tmp_path)
    job = a.submit(_plan())
    _until(lambda: b.get(job.id).status == "running", "the job to run, seen by the other")
    seen = b.get(job.id)
    assert seen.status == "running" and seen.thread is None and seen.total == N
    gated.release()
    a.wait(job.id, 60)
    assert b.get(job.id).status == "done"
    assert b.table(b.get(job.id)).rows() == job.table.rows()

    gated.open.clear()
    other = a.submit(_plan())
    _until(lambda: other.status == "running", "the second job to run")
    assert b.cancel(other.id).status == "cancelled"  # within the wait for the other process
    other.thread.join(30)  # the status is set before the job's thread has returned
    assert other.status == "cancelled" and not other.thread.is_alive()

    third = a.submit(_plan())
    _until(lambda: third.status == "running", "the third job to run")
    b.purge(third.id)
    _until(lambda: not third.thread.is_alive(), "the purged job to stop")
    assert _files(a, third.id) == []
    with pytest.raises(JobNotFound):
        a.get(third.id)
    a.close()
    b.close()


def _stored_running(m: JobManager, source: str, job_id: str, owner: dict, heartbeat: float):
    """A copy of job ``source`` stored as ``job_id``, running in ``owner``."""
    meta = json.loads((m.dir / f"{source}.json").read_text())
    meta.update(id=job_id, status="running", owner=owner, heartbeat=heartbeat)
    (m.dir / f"{job_id}.json").write_text(json.dumps(meta))


def test_a_job_whose_process_is_gone_is_reported_interrupted(tmp_path, gated):
    gated.release()
    m = JobManager(tmp_path)
    job = m.submit(_plan(2))
    m.wait(job.id, 60)
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    host = jobs_module.HOST
    now = time.time()
    _stored_running(m, job.id, "dead", {"host": host, "pid": gone.pid, "manager": "x"}, now)
    _stored_running(m, job.id, "stale", {"host": "far", "pid": 1, "manager": "x"}, now - 600)
    _stored_running(m, job.id, "alive", {"host": "far", "pid": 1, "manager": "x"}, now)
    later = JobManager(tmp_path)
    for name in ("dead", "stale"):
        cut = later.get(name)
        assert cut.status == "failed" and cut.error.startswith("interrupted"), name
        assert "0 of 2 points kept" in cut.error  # a copy: no rows of its own
    assert later.get("alive").status == "running"  # another host, heartbeat fresh


def test_job_ids_never_name_a_path(tmp_path):
    m = JobManager(tmp_path)
    (tmp_path / "secret.json").write_text("{}")
    for bad in ("../secret", "a/b", "", ".", "x" * 101):
        with pytest.raises(JobNotFound):
            m.get(bad)
