from __future__ import annotations

import pytest


@pytest.fixture(scope="session", autouse=True)
def _close_executors():
    yield
    from app.core.sweeps.executor import shutdown

    shutdown()


@pytest.fixture(scope="module")
def cluster():
    """A Dask LocalCluster of 2 worker processes (the Dask code path of the executor)."""
    from dask.distributed import LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield c
    from app.core.sweeps.executor import shutdown

    shutdown()
    c.close()
