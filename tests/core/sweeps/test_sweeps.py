from __future__ import annotations

import json
import math
import os
import time

import numpy as np
import pytest

from app.core.sweeps import JobManager, SweepSpec, SweepSpecError, evaluate_point, plan
from app.core.sweeps.results import Table
from app.core.tracked.sweep_analyses import fit_vectorized

BIG = 10**6


def _spec(**kw) -> SweepSpec:
    base = {"family": "tracked", "analyses": ["fit"]}
    base.update(kw)
    return SweepSpec.model_validate(base)


def _run(manager: JobManager, p, timeout=60.0):
    job = manager.submit(p)
    manager.wait(job.id, timeout)
    assert job.status == "done", job.error
    return job


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return a == b


def _assert_rows_equal_reference(p, rows, names):
    assert [r["index"] for r in rows] == list(range(p.n_points))
    for r in rows:
        try:
            design = p.design(r["index"])
        except ValueError:
            assert r["error"], r
            continue
        ref, err = evaluate_point(design, names)
        assert bool(err) == bool(r["error"]), (r, err)
        for k, v in ref.items():
            assert _same(r[k], v), (k, r, ref)


# ----------------------------------------------------------------------------- spec
def test_grid_and_lhs_points():
    p = plan(
        _spec(
            parameters={
                "pipe.diameter": {"grid": [0.2, 0.4, 3]},
                "tracked.joints.left_arm": {"values": [0.5, 0.6]},
            }
        ),
        max_points=BIG,
    )
    assert p.n_points == 6
    np.testing.assert_allclose(p.inputs["pipe.diameter"], [0.2, 0.2, 0.3, 0.3, 0.4, 0.4])
    assert p.paths["pipe.diameter"] == "tracked.pipe.diameter"
    assert p.design(5).tracked.pipe.diameter == pytest.approx(0.4)
    s = _spec(
        parameters={
            "pipe.diameter": {"range": [0.2, 0.4]},
            "mechanism.arm_length": {"grid": [0.06, 0.09, 4]},
        },
        sampling="lhs",
        n=20,
        seed=3,
    )
    a, b = plan(s, max_points=BIG), plan(s, max_points=BIG)
    assert a.n_points == 20
    np.testing.assert_array_equal(a.inputs["pipe.diameter"], b.inputs["pipe.diameter"])
    d = np.sort(a.inputs["pipe.diameter"])
    # Latin hypercube: one point in each of the 20 strata
    assert list(np.floor((d - 0.2) / 0.2 * 20).astype(int)) == list(range(20))


@pytest.mark.parametrize(
    ("kw", "loc"),
    [
        ({"parameters": {"pipe.nope": {"values": [1]}}}, ("parameters", "pipe.nope")),
        (
            {"parameters": {"pipe.diameter": {"range": [0.2, 0.3]}}},
            ("parameters", "pipe.diameter", "range"),
        ),
        ({"parameters": {"pipe.diameter": {"range": [0.2, 0.3]}}, "sampling": "random"}, ("n",)),
        (
            {"parameters": {"pipe.diameter": {"values": [0.3]}}, "analyses": ["sqr"]},
            ("analyses", 0),
        ),
        (
            {"parameters": {"pipe.diameter": {"values": [0.3]}}, "fixed": {"pipe.bogus": 1}},
            ("fixed", "pipe.bogus"),
        ),
        (
            {"parameters": {"pipe.diameter": {"values": [0.3]}}, "fixed": {"pipe.diameter": 0.3}},
            ("fixed", "pipe.diameter"),
        ),
        # a fixed value the design refuses: the key at fault, by the field's own check (s1 < 1)
        # or by a model rule naming the field (the joint limits, checked by TrackedDesign)
        (
            {"parameters": {"pipe.diameter": {"values": [0.3]}}, "fixed": {"params.s1": 1.5}},
            ("fixed", "params.s1"),
        ),
        (
            {
                "parameters": {"pipe.diameter": {"values": [0.3]}},
                "fixed": {"params.s1": 0.0, "joints.left_arm": 9.0},
            },
            ("fixed", "joints.left_arm"),
        ),
        # a rule across two fields names neither
        (
            {
                "parameters": {"pipe.diameter": {"values": [0.3]}},
                "fixed": {"mechanism.ring_radius": 0.06},
            },
            ("fixed",),
        ),
        (
            {
                "parameters": {
                    "pipe.diameter": {"grid": [0.2, 0.4, 2000]},
                    "joints.left_arm": {"grid": [0, 1, 1000]},
                }
            },
            ("parameters",),
        ),
    ],
)
def test_bad_specs_name_the_field(kw, loc):
    with pytest.raises(SweepSpecError) as e:
        plan(_spec(**kw), max_points=BIG)
    assert e.value.loc == loc


# ----------------------------------------------------------------------------- equality
def test_vectorized_fit_equals_point_by_point():
    # includes a pipe too small for the tracks and joints outside their limits: row errors
    p = plan(
        _spec(
            parameters={
                "pipe.diameter": {"values": [0.05, 0.22, 0.25, 0.3]},
                "mechanism.arm_length": {"values": [0.053, 0.06]},
                "joints.left_arm": {"values": [0.4, 0.6723, 0.9, 9.0]},
                "joints.right_arm": {"values": [0.6723, 0.7]},
            }
        ),
        max_points=BIG,
    )
    out, errors = fit_vectorized(p, np.arange(p.n_points))
    table = Table(
        p.inputs, {"fit.fits": "b", "fit.min_clearance": "f", "fit.stable": "b"}, p.n_points
    )
    ok = out.pop("_ok")
    for k, v in out.items():
        for i in np.flatnonzero(ok):
            table.set_value(int(i), k, v[i].item())
    for i, msg in errors:
        table.add_error(i, msg)
    table.done[:] = True
    rows = table.rows()
    assert any(r["error"] for r in rows) and any(r["fit.fits"] for r in rows)
    _assert_rows_equal_reference(p, rows, ["fit"])


def test_job_with_executor_analyses_equals_point_by_point(tmp_path):
    p = plan(
        _spec(
            parameters={
                "pipe.diameter": {"values": [0.05, 0.23, 0.26]},
                "params.s1": {"values": [0.0, 0.05]},  # (s1 = 1.5 would be refused by plan)
            },
            fixed={"simulation.t_end": 1.0},
            analyses=["fit", "autofit", "simulate"],
        ),
        max_points=BIG,
    )
    job = _run(JobManager(tmp_path), p)
    rows = job.table.rows()
    assert sum(1 for r in rows if r["error"]) == 2  # Ø50 mm too small
    _assert_rows_equal_reference(p, rows, ["fit", "autofit", "simulate"])


def test_rolling_sweep_equals_analyze(tmp_path):
    p = plan(
        SweepSpec.model_validate(
            {
                "family": "sqr",
                "analyses": ["sqr"],
                "parameters": {"shell.R1": {"grid": [0.09, 0.12, 3]}},
            }
        ),
        max_points=BIG,
    )
    job = _run(JobManager(tmp_path), p)
    _assert_rows_equal_reference(p, job.table.rows(), ["sqr"])


# ----------------------------------------------------------------------------- dask
def _slow_plan(n):
    return plan(
        _spec(parameters={"elbow.bend_radius": {"grid": [0.2, 0.6, n]}}, analyses=["elbow"]),
        max_points=BIG,
    )


def test_dask_gives_the_same_table_as_local(tmp_path, cluster):
    p = plan(
        _spec(
            parameters={
                "pipe.diameter": {"values": [0.23, 0.26]},
                "params.s1": {"values": [0.0, 0.05]},
                "joints.left_arm": {"values": [0.6, 0.6723]},
            },
            fixed={"simulation.t_end": 1.0},
            analyses=["fit", "autofit", "simulate"],
        ),
        max_points=BIG,
    )
    local = _run(JobManager(tmp_path / "l"), p)
    dask = _run(JobManager(tmp_path / "d", dask_scheduler=cluster.scheduler_address), p)
    assert local.executor_kind == "local" and dask.executor_kind == "dask"
    assert dask.table.rows() == local.table.rows()


def test_killed_worker_loses_and_duplicates_no_rows(tmp_path, cluster):
    import psutil
    from dask.distributed import Client

    p = _slow_plan(32)
    m = JobManager(tmp_path, dask_scheduler=cluster.scheduler_address)
    job = m.submit(p)
    deadline = time.monotonic() + 30
    while job.table.n_done < 4 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert job.status == "running"
    with Client(cluster.scheduler_address, set_as_default=False) as c:
        pids = c.run(os.getpid)
    psutil.Process(next(iter(pids.values()))).kill()
    m.wait(job.id, 90)
    assert job.status == "done", job.error
    rows = job.table.rows()
    assert [r["index"] for r in rows] == list(range(32))
    for r in rows[::6]:
        ref, _ = evaluate_point(p.design(r["index"]), ["elbow"])
        assert all(_same(r[k], v) for k, v in ref.items())


# ----------------------------------------------------------------------------- jobs
def test_cancel_stops_the_job_and_keeps_its_partial_rows(tmp_path):
    m = JobManager(tmp_path)
    job = m.submit(_slow_plan(400))
    deadline = time.monotonic() + 30
    while job.table.n_done < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    m.cancel(job.id)
    assert job.status == "cancelled"
    done = job.table.n_done
    time.sleep(1.0)
    assert job.table.n_done == done < 400
    # partial rows are kept, and a later manager (server restart) reads them
    again = JobManager(tmp_path).get(job.id)
    assert again.status == "cancelled"
    assert JobManager(tmp_path).table(again).n_done == done


def test_jobs_survive_a_restart(tmp_path):
    p = plan(_spec(parameters={"pipe.diameter": {"grid": [0.22, 0.3, 5]}}), max_points=BIG)
    job = _run(JobManager(tmp_path), p)
    m2 = JobManager(tmp_path)
    j2 = m2.get(job.id)
    assert j2.status == "done" and j2.progress()["done"] == 5
    assert m2.table(j2).rows() == job.table.rows()
    # a job cut by a server stop is reported failed, not left running
    meta = json.loads((tmp_path / "sweeps" / f"{job.id}.json").read_text())
    meta.update(id="cut", status="running")
    (tmp_path / "sweeps" / "cut.json").write_text(json.dumps(meta))
    cut = JobManager(tmp_path).get("cut")
    assert cut.status == "failed" and "interrupted" in cut.error


def test_large_vectorized_fit_sweep_gives_every_row(tmp_path):
    p = plan(
        _spec(
            parameters={
                "pipe.diameter": {"grid": [0.22, 0.3, 10]},
                "joints.left_arm": {"grid": [0.4, 0.9, 50]},
                "joints.right_arm": {"grid": [0.4, 0.9, 80]},
            }
        ),
        max_points=BIG,
    )
    job = _run(JobManager(tmp_path), p)
    assert job.table.n_done == 40_000
    s = job.table.summary()
    assert 0 < s["fit.fits"]["true_fraction"] < 1
    assert s["pipe.diameter"]["min"] == 0.22
