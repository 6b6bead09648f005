"""Benchmark of sweeps (run: python bench/bench_sweeps.py [--quick]).

Prints points per second; nothing here asserts on them.

1. a 10⁶-point fit sweep (Ø × two arm drives, vectorized ``check_fit_batch`` in-process;
   the executor is not involved, so local and Dask give the same figure — run once);
2. a 10³-point simulation sweep (per point, chunked) on the local process pool and on a Dask
   ``LocalCluster`` (2 worker processes), through ``JobManager`` as the API runs them.

``--quick``: 10⁵ fit points and 200 simulations.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.core.sweeps import JobManager, SweepSpec, plan  # noqa: E402
from app.core.sweeps.executor import local_workers, shutdown  # noqa: E402


def run(manager: JobManager, spec: SweepSpec, label: str) -> None:
    p = plan(spec, max_points=10**7)
    t = time.perf_counter()
    job = manager.submit(p)
    manager.wait(job.id)
    dt = time.perf_counter() - t
    assert job.status == "done", job.error
    print(f"{label:<44} {p.n_points:>9} points {dt:8.2f} s {p.n_points / dt:12.0f} points/s")


def main() -> None:
    quick = "--quick" in sys.argv
    n_fit = 10 if quick else 100
    n_sim = 200 if quick else 1000
    fit = SweepSpec.model_validate(
        {
            "parameters": {
                "pipe.diameter": {"grid": [0.22, 0.3, n_fit]},
                "joints.left_arm": {"grid": [0.4, 0.9, 100]},
                "joints.right_arm": {"grid": [0.4, 0.9, 100]},
            },
            "analyses": ["fit"],
        }
    )
    sim = SweepSpec.model_validate(
        {
            "parameters": {"params.s1": {"range": [0.0, 0.1]}, "params.s2": {"range": [0.0, 0.1]}},
            "fixed": {"simulation.t_end": 5.0},
            "analyses": ["simulate"],
            "sampling": "lhs",
            "n": n_sim,
            "seed": 1,
        }
    )
    with tempfile.TemporaryDirectory() as tmp:
        local = JobManager(Path(tmp) / "local")
        run(local, fit, "fit, vectorized (in-process)")
        # warm the pool up so that its start is not counted
        run(local, SweepSpec.model_validate({**sim.model_dump(), "n": 8}), "(local pool warm-up)")
        run(local, sim, f"simulate, local process pool ({local_workers()} procs)")
        from dask.distributed import LocalCluster

        with LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster:
            dask = JobManager(Path(tmp) / "dask", dask_scheduler=cluster.scheduler_address)
            run(dask, SweepSpec.model_validate({**sim.model_dump(), "n": 8}), "(dask warm-up)")
            run(dask, sim, "simulate, Dask LocalCluster (2 workers)")
            shutdown()
    shutdown()


if __name__ == "__main__":
    main()
