"""Optimisation as a background job (``/api/optimize/jobs``): the same search as
``POST /api/optimize`` followed while it runs, cancelled with the best point so far, its
optimum stored as a design, its evaluations as a file named after the design."""

from __future__ import annotations

import time

import pytest

from app.core.sweeps.optimize import OptimizeSpec, optimize

SPEC = {
    "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.1}},
    "objective": "envelope.round_min_diameter",
    "constraints": [{"output": "envelope.vertical_range", "op": ">=", "value": 0.01}],
    "max_evaluations": 6,
}
# One elbow passage takes a noticeable time: a search of 500 of them is still running when
# the cancel arrives.
SLOW = {
    "variables": {"elbow.bend_radius": {"lo": 0.2, "hi": 0.6}},
    "fixed": {"pipe.diameter": 0.25},
    "objective": "elbow.worst_clearance",
    "sense": "max",
    "max_evaluations": 500,
}


def _wait(client, job_id: str, timeout: float = 120) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        body = client.get(f"/api/optimize/jobs/{job_id}").json()
        if body["status"] != "running" or time.monotonic() > deadline:
            return body
        time.sleep(0.05)


def test_a_job_finds_what_the_search_in_one_request_finds(client):
    d = client.post("/api/designs", json={"name": "Arm study", "family": "tracked"}).json()
    spec = {**SPEC, "design_id": d["id"]}
    r = client.post("/api/optimize/jobs", json=spec)
    assert r.status_code == 202, r.text
    job_id = r.json()["id"]
    body = _wait(client, job_id)
    assert body["status"] == "done", body
    assert body["design_id"] == d["id"] and body["design_name"] == "Arm study"
    result = body["result"]
    # the core's search on the stored design, in this process: the same evaluations
    stored = client.get(f"/api/designs/{d['id']}").json()
    from app.core.designs import Design

    direct = optimize(OptimizeSpec.model_validate(spec), Design.model_validate(stored))
    assert result["n_evaluations"] == direct.n_evaluations
    assert result["optimum"] == pytest.approx(direct.optimum)
    assert result["objective"] == pytest.approx(direct.objective)
    assert body["evaluations"] == result["evaluations"]
    assert body["progress"]["evaluations"] == result["n_evaluations"]
    assert body["progress"]["fraction"] == 1.0 and result["cancelled"] is False

    # the optimum as a design, made once; it holds the optimum's value
    made = client.post(f"/api/optimize/jobs/{job_id}/design")
    assert made.status_code == 201, made.text
    design = made.json()
    assert design["forked_from"] == d["id"] and design["name"].startswith("Arm study · optimum")
    arm = result["optimum"]["mechanism.arm_length"]
    assert design["tracked"]["mechanism"]["arm_length"] == pytest.approx(arm)
    again = client.post(f"/api/optimize/jobs/{job_id}/design")
    assert again.status_code == 200 and again.json()["id"] == design["id"]

    # its evaluations as CSV, named after the design
    csv = client.get(f"/api/optimize/jobs/{job_id}/result.csv")
    assert csv.status_code == 200
    assert csv.headers["content-disposition"].startswith(
        'attachment; filename="Arm-study-optimize.csv"'
    )
    assert len(csv.text.strip().splitlines()) == 1 + result["n_evaluations"]


def test_a_bad_spec_is_a_422_naming_the_field_before_any_job(client):
    bad = {**SPEC, "variables": {"mechanism.arm": {"lo": 0.05, "hi": 0.1}}}
    r = client.post("/api/optimize/jobs", json=bad)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "variables", "mechanism.arm"]
    r = client.post("/api/optimize/jobs", json={**SPEC, "objective": "envelope.nothing"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "objective"]
    r = client.post("/api/optimize/jobs", json={**SPEC, "max_evaluations": 10_000})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "max_evaluations"]
    assert client.get("/api/optimize/jobs/nope").status_code == 404


def test_a_cancel_ends_the_search_with_the_best_point_so_far(client):
    job_id = client.post("/api/optimize/jobs", json=SLOW).json()["id"]
    deadline = time.monotonic() + 60
    while client.get(f"/api/optimize/jobs/{job_id}").json()["progress"]["evaluations"] < 1:
        assert time.monotonic() < deadline, "no evaluation within a minute"
        time.sleep(0.05)
    r = client.delete(f"/api/optimize/jobs/{job_id}")
    assert r.status_code == 200
    body = _wait(client, job_id)
    assert body["status"] == "cancelled", body
    result = body["result"]
    assert result["cancelled"] is True and "cancelled after" in result["message"]
    assert 1 <= result["n_evaluations"] < 500
    # the answer is the best of the evaluations made (maximised)
    made = [e["objective"] for e in result["evaluations"] if e["objective"] is not None]
    assert result["objective"] == max(made)
    # a cancel of a finished job leaves it as it is
    assert client.delete(f"/api/optimize/jobs/{job_id}").json()["status"] == "cancelled"
