"""A real Dask cluster: ``dask scheduler`` and two ``dask worker`` processes on loopback (the
commands a team runs, see README "Running for a team"), the studio pointed at it with
``STUDIO_DASK_SCHEDULER``. Its sweep table equals the local path's; a worker killed mid-sweep
loses and duplicates no row; an unreachable scheduler stops the studio from starting."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from app.core.sweeps import JobManager, SweepSpec, evaluate_point, plan
from tests.support.studio import ROOT, StudioProcess, free_port, studio_env

pytestmark = pytest.mark.cluster

DASK = Path(sys.executable).with_name("dask")
SPEC = {
    "family": "tracked",
    "parameters": {
        "pipe.diameter": {"values": [0.23, 0.26]},
        "joints.left_arm": {"values": [0.6, 0.6723]},
    },
    "fixed": {"simulation.t_end": 0.5},
    "analyses": ["fit", "elbow", "simulate"],
}


def _dask(*args: str, log) -> subprocess.Popen:  # type: ignore[no-untyped-def]
    command = [str(DASK)] if DASK.exists() else [sys.executable, "-m", "dask"]
    return subprocess.Popen(
        [*command, *args],
        cwd=ROOT,
        env=studio_env(),  # the workers import the studio's analyses
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


class DaskCluster:
    """A scheduler on a free loopback port and ``n`` single-threaded workers (no nanny: a
    killed worker stays dead, as a lost machine would)."""

    def __init__(self, n_workers: int = 2) -> None:
        self.log = tempfile.TemporaryFile()
        port = free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        self.scheduler = _dask(
            "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard",
            log=self.log,
        )  # fmt: skip
        self.workers = [self.add_worker() for _ in range(n_workers)]
        from dask.distributed import Client

        with Client(self.address, timeout="60s", set_as_default=False) as client:
            client.wait_for_workers(n_workers, timeout=120)

    def add_worker(self) -> subprocess.Popen:
        return _dask(
            "worker", self.address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny",
            "--no-dashboard", "--memory-limit", "0", log=self.log,
        )  # fmt: skip

    def close(self) -> None:
        for p in [*self.workers, self.scheduler]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in [*self.workers, self.scheduler]:
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)


@pytest.fixture(scope="module")
def dask_cluster():
    cluster = DaskCluster(2)
    yield cluster
    from app.core.sweeps.executor import shutdown

    shutdown()  # the clients of this process, before their scheduler goes
    cluster.close()


def _wait_done(studio: StudioProcess, sid: str, timeout: float = 180) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        status, body = studio.request("GET", f"/api/sweeps/{sid}")
        assert status == 200, body
        if body["status"] not in ("queued", "running") or time.monotonic() > deadline:
            return body
        time.sleep(0.2)


def test_the_studio_on_a_dask_cluster_gives_the_local_table(tmp_path, dask_cluster):
    p = plan(SweepSpec.model_validate(SPEC), max_points=10**6)
    local = JobManager(tmp_path / "local")
    reference = local.wait(local.submit(p).id, 180)
    assert reference.status == "done" and reference.executor_kind == "local"

    studio = StudioProcess(data_dir=str(tmp_path / "studio"), dask_scheduler=dask_cluster.address)
    try:
        status, created = studio.request("POST", "/api/sweeps", SPEC)
        assert status == 202, created
        body = _wait_done(studio, created["id"])
    finally:
        studio.stop()
    assert body["status"] == "done", body["error"]
    assert body["rows"] == reference.table.rows()
    assert body["rows_total"] == p.n_points == 4
    stored = JobManager(tmp_path / "studio").get(created["id"])
    assert stored.executor_kind == "dask"


def _slow_plan(n: int):
    spec = {"parameters": {"elbow.bend_radius": {"grid": [0.2, 0.6, n]}}, "analyses": ["elbow"]}
    return plan(SweepSpec.model_validate(spec), max_points=10**6)


def test_a_worker_killed_mid_sweep_loses_and_duplicates_no_row(tmp_path, dask_cluster):
    n = 32
    p = _slow_plan(n)
    m = JobManager(tmp_path, dask_scheduler=dask_cluster.address)
    job = m.submit(p)
    deadline = time.monotonic() + 120
    while job.table.n_done < 4 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert job.status == "running" and job.table.n_done < n
    victim = dask_cluster.workers[0]
    os.killpg(victim.pid, signal.SIGKILL)  # mid-sweep, no goodbye to the scheduler
    victim.wait(10)
    m.wait(job.id, 300)
    assert job.status == "done", job.error
    rows = job.table.rows()
    assert [r["index"] for r in rows] == list(range(n))  # none lost, none twice
    stored = JobManager(tmp_path).table(JobManager(tmp_path).get(job.id)).rows()
    assert stored == rows
    for r in rows[::6]:
        ref, err = evaluate_point(p.design(r["index"]), ["elbow"])
        assert r["error"] == err
        assert all(r[k] == pytest.approx(v, rel=1e-9, abs=1e-12) for k, v in ref.items())
    dask_cluster.workers[0] = dask_cluster.add_worker()  # the cluster as it was, for others


def test_the_studio_refuses_to_start_without_its_scheduler(tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    done = subprocess.run(
        [sys.executable, "-m", "app", "--port", str(free_port())],
        cwd=ROOT,
        env=studio_env(data_dir=str(tmp_path), dask_scheduler=address),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("error: cannot reach the Dask scheduler at")
    assert address in lines[0] and "STUDIO_DASK_SCHEDULER" in lines[0]
    assert "Locomotion Studio" not in done.stdout  # it never started serving
