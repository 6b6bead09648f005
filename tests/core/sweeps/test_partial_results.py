"""Partial results survive a stop of the server: completed chunks are appended to Parquet
parts while a job runs, and a manager started later reads them back as one table."""

from __future__ import annotations

import json
import time
from concurrent.futures import Future

import numpy as np
import pytest

from app.core.sweeps import JobManager, SweepSpec, evaluate_point, plan
from app.core.sweeps import jobs as jobs_module
from app.core.sweeps.results import Table

BIG = 10**6
N = 12


class _StallingExecutor:
    """Runs the first ``complete`` chunks at once (in this process); the later ones never
    finish, as if the server were stopped while they ran."""

    kind = "local"
    workers = 1

    def __init__(self, complete: int):
        self.complete = complete
        self.submitted = 0
        self.stalled: list[Future] = []

    def submit(self, fn, *args, key=None):
        f: Future = Future()
        self.submitted += 1
        if self.submitted <= self.complete:
            f.set_result(fn(*args))
        else:
            self.stalled.append(f)
        return f


def _plan():
    spec = SweepSpec.model_validate(
        {
            "family": "sqr",
            "parameters": {"shell.R1": {"grid": [0.12, 0.16, N]}},
            "analyses": ["sqr"],
        }
    )
    return plan(spec, max_points=BIG)


def _wait_until(cond, what: str, timeout: float = 30.0):
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(0.02)


def _assert_rows_are_the_reference(p, rows):
    for r in rows:
        ref, err = evaluate_point(p.design(r["index"]), ["sqr"])
        assert bool(err) == bool(r["error"]), (r, err)
        for k, v in ref.items():
            assert r[k] == pytest.approx(v, rel=1e-9, abs=1e-12), (k, r)


@pytest.fixture
def flush_every_chunk(monkeypatch):
    monkeypatch.setattr(jobs_module, "FLUSH_S", 0.0)


def test_an_interrupted_job_keeps_its_finished_chunks(tmp_path, monkeypatch, flush_every_chunk):
    p = _plan()
    stalling = _StallingExecutor(complete=3)
    monkeypatch.setattr(JobManager, "_executor", lambda self: stalling)
    first = JobManager(tmp_path)
    job = first.submit(p)
    try:
        # chunk size: ceil(12 / (1 worker * 8)) = 2 points; 3 chunks complete, the 4th stalls
        parts = tmp_path / "sweeps" / f"{job.id}.parts"
        _wait_until(lambda: job.done_points == 6 and stalling.stalled, "three chunks")
        _wait_until(lambda: len(list(parts.glob("part-*.parquet"))) >= 1, "a part file")
        _wait_until(
            lambda: (
                sum(
                    len(Table.from_parquet(f, ["shell.R1"], {}, N).done.nonzero()[0])
                    for f in parts.glob("part-*.parquet")
                )
                == 6
            ),
            "the three chunks' rows in the parts",
        )
        assert not (tmp_path / "sweeps" / f"{job.id}.parquet").exists()
        assert json.loads((tmp_path / "sweeps" / f"{job.id}.json").read_text())["status"] in (
            "queued",
            "running",
        )

        # "restart": the first manager is gone as after a crash (it writes nothing more and
        # is no longer a live manager of this process); a new one on the same directory
        monkeypatch.setattr(first, "_save", lambda job: None)
        monkeypatch.setattr(first, "_flush", lambda job, force=False: None)
        jobs_module._LIVE.pop(first.instance)
        second = JobManager(tmp_path)
        again = second.get(job.id)
        assert again.status == "failed"
        assert again.error.startswith("interrupted")
        assert "6 of 12 points kept" in again.error
        assert again.progress()["done"] == 6
        rows = second.table(again).rows()
        assert [r["index"] for r in rows] == list(range(6))
        np.testing.assert_allclose([r["shell.R1"] for r in rows], p.inputs["shell.R1"][:6])
        _assert_rows_are_the_reference(p, rows)
        # the parts were merged into the job's Parquet file, read the same by a third manager
        assert (tmp_path / "sweeps" / f"{job.id}.parquet").exists()
        assert not parts.exists()
        third = JobManager(tmp_path)
        assert third.get(job.id).status == "failed"
        assert third.table(third.get(job.id)).rows() == rows
        assert third.get(job.id).progress()["done"] == 6
    finally:
        first.cancel(job.id)
        first.wait(job.id, 10)


def test_parts_read_back_as_one_table(tmp_path):
    p = _plan()
    cols = {"sqr.phi_ddot": "f", "sqr.ok": "b"}
    t = Table(p.inputs, cols, N)
    for i in range(N):
        t.set_value(i, "sqr.phi_ddot", 0.5 * i)
        t.set_value(i, "sqr.ok", i % 3 == 0 if i != 4 else None)
        t.add_error(i, "bad" if i == 7 else None)
    t.done[:9] = True
    files = []
    for k, rows in enumerate([np.arange(0, 3), np.arange(3, 5), np.arange(5, 9)]):
        files.append(tmp_path / f"part-{k}.parquet")
        t.to_parquet(files[-1], rows=rows)
    back = Table.from_parquet(files, ["shell.R1"], cols, N)
    assert back.rows() == t.rows()
    assert back.n_done == 9
    assert back.summary() == t.summary()


def test_a_finished_job_leaves_one_file_and_no_parts(tmp_path, monkeypatch, flush_every_chunk):
    p = _plan()
    monkeypatch.setattr(JobManager, "_executor", lambda self: _StallingExecutor(complete=10**6))
    m = JobManager(tmp_path)
    job = m.submit(p)
    m.wait(job.id, 60)
    assert job.status == "done", job.error
    assert (tmp_path / "sweeps" / f"{job.id}.parquet").exists()
    assert not (tmp_path / "sweeps" / f"{job.id}.parts").exists()
    rows = m.table(job).rows()
    assert len(rows) == N
    later = JobManager(tmp_path)
    assert later.get(job.id).progress()["done"] == N
    assert later.table(later.get(job.id)).rows() == rows
