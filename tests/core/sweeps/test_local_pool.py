"""The local process pool when a worker process dies mid-sweep: the chunks not finished run
again on a fresh pool (a bounded number of times), no row lost or duplicated."""

from __future__ import annotations

import math
import os
import signal
from functools import partial
from pathlib import Path

from app.core.sweeps import JobManager, SweepSpec, evaluate_point, plan
from app.core.sweeps import jobs as jobs_module
from app.core.sweeps.analyses import run_chunk

BIG = 10**6
N = 32


def _dying_chunk(marker: str, first: int, base_doc, paths, names, idx, pts):
    """``run_chunk``, except that the worker running the chunk of point ``first`` kills
    itself (SIGKILL, as the OOM killer would) - once if ``marker`` is a file name (made by
    the first death), every time if it is empty."""
    if first in idx:
        if not marker:
            os.kill(os.getpid(), signal.SIGKILL)
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)
    return run_chunk(base_doc, paths, names, idx, pts)


def _plan():
    spec = SweepSpec.model_validate(
        {
            "family": "tracked",
            "parameters": {"elbow.bend_radius": {"grid": [0.2, 0.6, N]}},
            "analyses": ["elbow"],
        }
    )
    return plan(spec, max_points=BIG)


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return a == b


def test_a_killed_worker_loses_and_duplicates_no_rows(tmp_path, monkeypatch):
    marker = tmp_path / "killed"
    monkeypatch.setattr(jobs_module, "run_chunk", partial(_dying_chunk, str(marker), N // 2))
    p = _plan()
    m = JobManager(tmp_path / "data")
    job = m.submit(p)
    m.wait(job.id, 120)
    assert marker.exists()  # a worker did die mid-sweep
    assert job.status == "done", job.error
    assert job.executor_kind == "local" and job.pool_restarts == 1
    rows = job.table.rows()
    assert [r["index"] for r in rows] == list(range(N))  # none lost, none twice
    for r in rows:
        ref, err = evaluate_point(p.design(r["index"]), ["elbow"])
        assert r["error"] == err
        assert all(_same(r[k], v) for k, v in ref.items()), (r, ref)
    # the stored rows too (a restarted server reads the same table)
    again = JobManager(tmp_path / "data")
    stored = again.table(again.get(job.id)).rows()
    assert stored == rows


def test_a_worker_dying_every_time_fails_the_job_naming_the_cause(tmp_path, monkeypatch):
    monkeypatch.setattr(jobs_module, "run_chunk", partial(_dying_chunk, "", 3))
    m = JobManager(tmp_path)
    job = m.submit(_plan())
    m.wait(job.id, 120)
    assert job.status == "failed"
    assert "worker process died" in job.error
    assert f"more than the {jobs_module.POOL_RESTARTS} restarts allowed" in job.error
    assert job.pool_restarts == jobs_module.POOL_RESTARTS
    # the rows finished before are kept, each once
    done = [r["index"] for r in job.table.rows()]
    assert 3 not in done and len(done) == len(set(done)) < N
    assert Path(m.dir / f"{job.id}.json").exists()
