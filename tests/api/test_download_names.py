"""Files made from a design are named after it: a safe file name from the design's name,
and the name itself (UTF-8) in ``filename*``."""

from __future__ import annotations

from urllib.parse import quote

import pytest


@pytest.mark.parametrize(
    ("fmt", "suffix"), [("urdf", ".urdf"), ("mjcf", ".mjcf.xml"), ("stl", ".stl")]
)
def test_robot_exports_are_named_after_the_design(client, fmt, suffix):
    name = "Röhre Ø200 (2)"
    r = client.post(f"/api/tracked/export/{fmt}", params={"name": name}, json={})
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == (
        f"attachment; filename=\"R-hre-200-2{suffix}\"; filename*=UTF-8''{quote(name + suffix)}"
    )
    # no name: the generic one, as before
    plain = client.post(f"/api/tracked/export/{fmt}", json={})
    assert plain.headers["content-disposition"] == f'attachment; filename="tracked_robot{suffix}"'


def test_pipe_export_is_named_after_the_design(client):
    body = {"pipe": {"diameter": 0.3}, "format": "stl", "length": 0.5}
    r = client.post("/api/tracked/export/pipe", params={"name": "Line 4"}, json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"].startswith('attachment; filename="Line-4-pipe.stl"')
    plain = client.post("/api/tracked/export/pipe", json=body)
    assert plain.headers["content-disposition"] == 'attachment; filename="pipe.stl"'


def test_a_name_over_the_bound_is_refused_naming_it(client):
    r = client.post("/api/tracked/export/urdf", params={"name": "x" * 201}, json={})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["query", "name"]


def test_design_file_and_scene_are_named_after_the_design(client):
    d = client.post("/api/designs", json={"name": "SQR/ball: v2", "family": "sqr"}).json()
    r = client.get(f"/api/designs/{d['id']}/export")
    assert r.headers["content-disposition"].startswith(
        'attachment; filename="SQR-ball-v2.design.json"'
    )
    glb = client.get(f"/api/designs/{d['id']}/scene.glb")
    assert glb.headers["content-disposition"].startswith('attachment; filename="SQR-ball-v2.glb"')


# ------------------------------------------------------------- analysis results (CSV files)
def _disposition(stem: str, suffix: str, name: str) -> str:
    """What a result file named after the design ``name`` carries (derived by hand: runs of
    other characters than letters, digits, ``.``, ``_``, ``-`` are one ``-``)."""
    return (
        f"attachment; filename=\"{stem}{suffix}\"; filename*=UTF-8''{quote(name + suffix, safe='')}"
    )


def test_a_stored_designs_simulation_csv_is_named_after_it(client):
    d = client.post("/api/designs", json={"name": "Line 4 / DN250", "family": "tracked"}).json()
    body = {"design_id": d["id"], "torques": [0.1, 0.1], "t_end": 0.1, "dt": 0.05}
    r = client.post("/api/tracked/simulate", params={"format": "csv"}, json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == _disposition(
        "Line-4-DN250-simulation", ".csv", "Line 4 / DN250 - simulation"
    )
    # the JSON of the same run is the API's answer, not a file
    assert "content-disposition" not in client.post("/api/tracked/simulate", json=body).headers


@pytest.mark.parametrize(
    ("path", "body", "analysis"),
    [
        ("/api/tracked/kinematics", {"alpha_dot": [1.0, 1.2]}, "kinematics"),
        ("/api/tracked/envelope", {}, "envelope"),
        ("/api/rolling/sqr/analyze", {"preset": "sqr-default", "gamma": 0.1}, "sqr-analyze"),
        (
            "/api/rolling/sqr/simulate",
            {"trajectory": {"kind": "constant", "omega": 1.0}, "t_end": 0.1, "dt": 0.05},
            "sqr-simulate",
        ),
    ],
)
def test_a_result_csv_takes_the_design_name_given(client, path, body, analysis):
    r = client.post(path, params={"format": "csv", "name": "Ball: v2"}, json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == _disposition(
        f"Ball-v2-{analysis}", ".csv", f"Ball: v2 - {analysis}"
    )
    plain = client.post(path, params={"format": "csv"}, json=body)
    assert plain.headers["content-disposition"] == f'attachment; filename="{analysis}.csv"'


def test_a_long_design_name_keeps_the_analysis_in_the_file_name(client):
    name = "N" * 200
    r = client.post("/api/tracked/envelope", params={"format": "csv", "name": name}, json={})
    filename = r.headers["content-disposition"].split('filename="')[1].split('"')[0]
    # the stem "<name> - envelope" holds at most 80 characters: 69 of the name's
    assert filename == "N" * 69 + "-envelope.csv"


def test_a_sweep_of_a_stored_design_downloads_under_its_name(client):
    from tests.api.conftest import wait_for_sweep

    d = client.post("/api/designs", json={"name": "Pipe robot A", "family": "tracked"}).json()
    spec = {
        "family": "tracked",
        "design_id": d["id"],
        "parameters": {"joints.left_arm": {"values": [0.6, 0.6723]}},
        "analyses": ["fit"],
    }
    sid = client.post("/api/sweeps", json=spec).json()["id"]
    assert wait_for_sweep(client, sid)["status"] == "done"
    for kind in ("csv", "parquet"):
        r = client.get(f"/api/sweeps/{sid}/result.{kind}")
        assert r.headers["content-disposition"] == _disposition(
            f"Pipe-robot-A-sweep-{sid[:8]}", f".{kind}", f"Pipe robot A - sweep-{sid[:8]}"
        )
    anonymous = client.post("/api/sweeps", json={**spec, "design_id": None}).json()["id"]
    wait_for_sweep(client, anonymous)
    r = client.get(f"/api/sweeps/{anonymous}/result.csv")
    assert r.headers["content-disposition"] == f'attachment; filename="sweep-{anonymous[:8]}.csv"'


def test_an_optimisation_csv_of_a_stored_design_is_named_after_it(client):
    d = client.post("/api/designs", json={"name": "Arm 2", "family": "tracked"}).json()
    body = {
        "design_id": d["id"],
        "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.06}},
        "objective": "envelope.round_min_diameter",
        "max_evaluations": 2,
    }
    r = client.post("/api/optimize", params={"format": "csv"}, json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == _disposition(
        "Arm-2-optimize", ".csv", "Arm 2 - optimize"
    )
