"""Where the expensive chunks of a sweep run.

* default: a local ``concurrent.futures.ProcessPoolExecutor`` (forkserver start, one per
  process, shared by the jobs);
* with ``Settings.dask_scheduler`` (env ``STUDIO_DASK_SCHEDULER`` or ``DASK_SCHEDULER``) set
  to an address: an existing Dask distributed cluster through ``dask.distributed.Client``.
  Tests and the benchmark start a ``LocalCluster`` and pass its address: the same code path.

Both give futures with ``done() / result() / cancel()``; the job polls them (no scheduler of
our own).  Dask reschedules the tasks of a lost worker; a local pool whose worker died is
broken (``BrokenProcessPool``): :func:`get_executor` then makes a fresh one and the job
submits its unfinished chunks again (``jobs.POOL_RESTARTS`` times at most).  Results are
keyed by point index, so a retried task can neither lose nor duplicate rows.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor
from typing import Any

_lock = threading.Lock()
_local: ProcessPoolExecutor | None = None
_clients: dict[str, Any] = {}


def local_workers() -> int:
    return max(1, min(os.cpu_count() or 1, 8))


class SweepExecutor:
    """``submit(fn, *args, key=...)`` → future; ``workers`` (for chunk sizing)."""

    kind = "local"

    def __init__(self, pool: ProcessPoolExecutor, workers: int):
        self._pool = pool
        self.workers = workers

    def submit(self, fn, *args, key: str | None = None):
        return self._pool.submit(fn, *args)


class DaskExecutor(SweepExecutor):
    kind = "dask"

    def __init__(self, client):
        self._client = client
        info = client.scheduler_info()
        self.workers = max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))

    def submit(self, fn, *args, key: str | None = None):
        return self._client.submit(fn, *args, key=key, pure=False, retries=3)


def get_executor(dask_scheduler: str | None = None) -> SweepExecutor:
    """The local pool, or a client of the Dask scheduler at ``dask_scheduler``."""
    global _local
    with _lock:
        if dask_scheduler:
            client = _clients.get(dask_scheduler)
            if client is None or client.status not in ("running", "connecting", "newly-created"):
                from dask.distributed import Client

                client = Client(dask_scheduler, set_as_default=False, timeout="20s")
                _clients[dask_scheduler] = client
            return DaskExecutor(client)
        if _local is None or getattr(_local, "_broken", False):  # a killed process breaks it
            _local = ProcessPoolExecutor(
                max_workers=local_workers(), mp_context=multiprocessing.get_context("forkserver")
            )
        return SweepExecutor(_local, local_workers())


def shutdown() -> None:
    """Close the local pool and the Dask clients (tests, server shutdown).

    The local pool's workers are terminated, not left to finish their chunk: a worker still
    computing kept the pool's processes (and the resource tracker) alive after the server
    had stopped.  The job that submitted the chunk has been cancelled first; its rows so far
    are kept."""
    global _local
    with _lock:
        if _local is not None:
            processes = list((getattr(_local, "_processes", None) or {}).values())
            _local.shutdown(wait=False, cancel_futures=True)
            for p in processes:
                if p.is_alive():
                    p.terminate()
            for p in processes:
                p.join(5)
                if p.is_alive():
                    p.kill()
                    p.join(5)
            _local = None
        for c in _clients.values():
            try:
                c.close()
            except Exception:  # noqa: BLE001
                pass
        _clients.clear()
