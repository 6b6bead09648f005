"""The job store read by one process while another finishes the job."""

from __future__ import annotations

import numpy as np

from app.core.sweeps import job_store
from app.core.sweeps.results import Table


def _table(n: int = 4) -> Table:
    t = Table({"pipe.diameter": np.linspace(0.2, 0.3, n)}, {"fit.min_clearance": "float"}, n)
    for i in range(n):
        t.set_value(i, "fit.min_clearance", 0.01 * i)
    t.done[:] = True
    return t


def test_rows_read_while_the_parts_are_merged_come_from_the_final_file(tmp_path, monkeypatch):
    store = job_store.JobStore(tmp_path)
    table = _table()
    store.write_part("job", 0, table, np.array([0, 1]))
    store.write_part("job", 1, table, np.array([2, 3]))
    real = Table.from_parquet
    calls = []

    def merged_meanwhile(source, *args):
        calls.append(source)
        if len(calls) == 1:  # another process finishes the job between listing and reading
            store.write_final("job", table)
        return real(source, *args)

    monkeypatch.setattr(Table, "from_parquet", staticmethod(merged_meanwhile))
    got = store.table("job", ["pipe.diameter"], {"fit.min_clearance": "float"}, 4)
    assert isinstance(calls[0], list) and calls[1] == store.final_path("job")
    assert got.rows() == table.rows()
