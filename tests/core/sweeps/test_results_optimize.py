from __future__ import annotations

import io

import pyarrow.parquet as pq

from app.core.sweeps import JobManager, SweepSpec, plan
from app.core.sweeps.optimize import OptimizeSpec, optimize


def test_csv_and_parquet(tmp_path):
    p = plan(
        SweepSpec.model_validate(
            {"parameters": {"pipe.diameter": {"values": [0.05, 0.25]}}, "analyses": ["fit"]}
        ),
        max_points=100,
    )
    m = JobManager(tmp_path)
    job = m.submit(p)
    m.wait(job.id, 30)
    t = pq.read_table(io.BytesIO(job.table.parquet_bytes()))
    assert t.column_names == [
        "index",
        "pipe.diameter",
        "fit.fits",
        "fit.min_clearance",
        "fit.stable",
        "error",
    ]
    assert t.column("fit.fits").to_pylist() == [None, True]
    assert t.column("error").to_pylist()[0]
    csv = job.table.csv_bytes().decode().splitlines()
    assert len(csv) == 3 and csv[0].startswith('"index","pipe.diameter"')


def test_optimize_reports_optimum_constraints_and_evaluations():
    spec = OptimizeSpec.model_validate(
        {
            "variables": {"mechanism.arm_length": {"lo": 0.06, "hi": 0.1}},
            "objective": "envelope.round_min_diameter",
            "sense": "min",
            "constraints": [{"output": "envelope.vertical_range", "op": ">=", "value": 0.02}],
            "max_evaluations": 12,
        }
    )
    r = optimize(spec).model_dump()
    assert 1 <= r["n_evaluations"] <= 12
    assert r["success"]
    c = r["constraints"][0]
    assert c["value"] >= 0.02 and isinstance(c["active"], bool)
    best = min(
        e["objective"]
        for e in r["evaluations"]
        if e["objective"] is not None and e["constraints"][0] >= 0.02
    )
    assert r["objective"] == best


def test_settings_of_sweeps(monkeypatch):
    from app.core.config import Settings

    assert Settings().max_sweep_points == 10**6 and Settings().dask_scheduler is None
    monkeypatch.setenv("DASK_SCHEDULER", "tcp://a:8786")
    assert Settings().dask_scheduler == "tcp://a:8786"
    monkeypatch.setenv("STUDIO_DASK_SCHEDULER", "tcp://b:8786")
    monkeypatch.setenv("STUDIO_MAX_SWEEP_POINTS", "5")
    assert Settings().dask_scheduler == "tcp://b:8786" and Settings().max_sweep_points == 5
