"""``?format=csv`` on every analysis route: the CSV carries the JSON of the same request.

Each test sends one request twice, as JSON and as CSV, parses the CSV back with the ``csv``
module and compares it with the JSON value for value: numbers exactly (the CSV writes the
shortest round-trip ``repr``), booleans as ``True``/``False``, ``null`` as an empty cell, text
as it is.  It also counts what the CSV holds against the JSON, so that nothing is dropped
silently beyond what the rule of the route leaves out.
"""

from __future__ import annotations

import csv
import io
import json
import re
from typing import Any

import pytest

from app.core.tracked.mechanism import JOINT_NAMES

PIPE = {"shape": "circular", "diameter": 0.25, "orientation": "horizontal"}
VERTICAL = {**PIPE, "orientation": "vertical"}
TRAJECTORY = {"t_end": 0.2, "dt": 0.05, "drives": {"left_arm": {"expression": "0.6723+0.1*time"}}}
OPTIMIZE = {
    "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.1}},
    "objective": "envelope.round_min_diameter",
    "constraints": [{"output": "envelope.vertical_range", "op": ">=", "value": 0.01}],
    "max_evaluations": 4,
}

# Every analysis route with a small valid body (and the CSV's file name).
ROUTES: dict[str, tuple[dict, str]] = {
    "/api/tracked/kinematics": (
        {"alpha_dot": [1.0, 1.2], "beta": 0.1, "gamma": 0.05},
        "kinematics",
    ),
    "/api/tracked/torques": ({"alpha_dot": [1.0, 1.2], "alpha_ddot": [0.0, 0.1]}, "torques"),
    "/api/tracked/simulate": (
        {"torques": [0.1, "0.1*SIN(time)"], "t_end": 0.2, "dt": 0.05},
        "simulation",
    ),
    "/api/tracked/fit": ({"pipe": PIPE, "joints": {"left_arm": 0.6723}}, "fit"),
    "/api/tracked/autofit": ({"pipe": PIPE}, "autofit"),
    "/api/tracked/envelope": ({}, "envelope"),
    "/api/tracked/elbow": ({"pipe": PIPE, "bend_radius": 0.5}, "elbow"),
    "/api/tracked/drive-torques": ({"trajectory": TRAJECTORY}, "drive-torques"),
    "/api/tracked/traction": ({"pipe": VERTICAL, "mu": 0.5}, "traction"),
    "/api/rolling/sqr/analyze": ({"preset": "sqr-default", "gamma": 0.1}, "sqr-analyze"),
    "/api/rolling/sqr/simulate": (
        {"trajectory": {"kind": "constant", "omega": 1.0}, "t_end": 0.2, "dt": 0.05},
        "sqr-simulate",
    ),
    "/api/rolling/cqr/leg-torque": ({"leg": 1, "phi_roll": 0.2}, "leg-torque"),
    "/api/rolling/gait": ({"cycles": 1, "dt": 0.1}, "gait"),
    "/api/optimize": (OPTIMIZE, "optimize"),
}
TABLE_ROUTES = {
    "/api/tracked/fit": ("parts", "tracks", "self_clearance", "summary"),
    "/api/tracked/autofit": ("parts", "tracks", "self_clearance", "summary"),
    "/api/tracked/drive-torques": ("drives", "time_series"),
    "/api/rolling/gait": ("samples", "steps"),
    "/api/optimize": ("evaluations", "summary"),
}


# ------------------------------------------------------------------------------ helpers
def both(client, path: str, body: dict, **params) -> tuple[Any, list[str], list[list[str]], list]:
    """(JSON, CSV header, CSV rows, X-Studio-Warnings) of the same request."""
    name = ROUTES[path][1]
    rj = client.post(path, json=body)
    assert rj.status_code == 200, rj.text
    rc = client.post(path, json=body, params={"format": "csv", **params})
    assert rc.status_code == 200, rc.text
    assert rc.headers["content-type"] == "text/csv; charset=utf-8"
    assert rc.headers["content-disposition"] == f'attachment; filename="{name}.csv"'
    warnings = rc.headers["x-studio-warnings"]
    assert warnings.isascii()
    header, *rows = list(csv.reader(io.StringIO(rc.text)))
    assert all(len(r) == len(header) for r in rows)
    return rj.json(), header, rows, json.loads(warnings)


def same(cell: str, value: Any) -> bool:
    assert not isinstance(value, dict | list), f"{value!r} is no leaf"
    if value is None:
        return cell == ""
    if isinstance(value, bool):
        return cell == str(value)
    if isinstance(value, int | float):
        return float(cell) == value
    return cell == value


def lookup(obj: Any, path: str) -> Any:
    """``a.b[0][1]`` in nested JSON; a dict key may itself hold dots (``point.mechanism.x``)."""
    if path == "":
        return obj
    if path.startswith("["):
        i, rest = re.fullmatch(r"\[(\d+)\](.*)", path).groups()
        return lookup(obj[int(i)], rest.removeprefix("."))
    for key in sorted(obj, key=len, reverse=True):
        if path == key or path.startswith((key + ".", key + "[")):
            try:
                return lookup(obj[key], path[len(key) :].removeprefix("."))
            except (KeyError, IndexError, TypeError):
                continue
    raise KeyError(path)


def leaves(obj: Any) -> int:
    if isinstance(obj, dict):
        return sum(leaves(v) for v in obj.values())
    if isinstance(obj, list):
        return sum(leaves(v) for v in obj)
    return 1


def check_scalars(header, rows, result: dict, skip=()) -> None:
    """``quantity,value`` rows: each the JSON's value, all of the JSON's leaves (but ``skip``)."""
    assert header == ["quantity", "value"]
    for quantity, value in rows:
        assert same(value, lookup(result, quantity)), (quantity, value)
    assert len({q for q, _ in rows}) == len(rows)
    assert len(rows) == leaves({k: v for k, v in result.items() if k not in skip})


def check_items(header, rows, items: list[dict]) -> None:
    """One row per item, a column per leaf of the item."""
    assert len(rows) == len(items)
    for row, item in zip(rows, items, strict=True):
        assert len(header) == leaves(item)
        for column, value in zip(header, row, strict=True):
            assert same(value, lookup(item, column)), (column, value, item)


def check_samples(header, rows, result: dict, keys) -> None:
    """One row per sample of ``result[key][i]`` for ``keys``; ``key[a][b]`` is a component of
    the sample (``result[key][i][a][b]``)."""
    n = len(result["t"])
    assert len(rows) == n
    assert len(header) == sum(leaves(result[k][0]) for k in keys)
    for i, row in enumerate(rows):
        for column, value in zip(header, row, strict=True):
            base, rest = re.fullmatch(r"([^\[]+)(.*)", column).groups()
            assert base in keys
            assert same(value, lookup(result[base][i], rest)), (i, column, value)


# ------------------------------------------------------------------------------ tracked
def test_kinematics(client):
    body, header, rows, warnings = both(
        client, "/api/tracked/kinematics", ROUTES["/api/tracked/kinematics"][0]
    )
    check_scalars(header, rows, body)
    assert [q for q, _ in rows] == list(body) and warnings == []


def test_torques(client):
    body, header, rows, _ = both(client, "/api/tracked/torques", ROUTES["/api/tracked/torques"][0])
    check_scalars(header, rows, body)
    assert "mass_matrix[1][0]" in {q for q, _ in rows}


def test_simulate(client):
    body, header, rows, warnings = both(
        client, "/api/tracked/simulate", ROUTES["/api/tracked/simulate"][0]
    )
    numeric = [k for k, v in body.items() if isinstance(v, list) and k != "warnings"]
    assert header == numeric
    check_samples(header, rows, body, numeric)
    assert warnings == body["warnings"]


@pytest.mark.parametrize("path", ["/api/tracked/fit", "/api/tracked/autofit"])
@pytest.mark.parametrize("table", [None, "parts", "tracks", "self_clearance"])
def test_fit_tables(client, path, table):
    params = {} if table is None else {"table": table}
    body, header, rows, warnings = both(client, path, ROUTES[path][0], **params)
    check_items(header, rows, body[table or "parts"])
    if table in (None, "parts"):
        assert header == ["name", "clearance"]
    assert warnings == body["reasons"] + ([body["message"]] if body.get("message") else [])


@pytest.mark.parametrize("path", ["/api/tracked/fit", "/api/tracked/autofit"])
def test_fit_summary(client, path):
    body, header, rows, _ = both(client, path, ROUTES[path][0], table="summary")
    tables = ("parts", "tracks", "self_clearance", "contact_points", "body_transform", "reasons")
    check_scalars(header, rows, body, skip=tables)
    assert {"fits", "min_clearance", "stable", "mode"} <= {q for q, _ in rows}


def test_a_misfit_sends_its_reasons(client):
    req = {"pipe": {"shape": "circular", "diameter": 0.2}, "joints": {"left_arm": 0.6723}}
    body, header, rows, warnings = both(client, "/api/tracked/fit", req)
    assert body["fits"] is False and body["reasons"]
    check_items(header, rows, body["parts"])
    assert warnings == body["reasons"]
    assert any(float(c) < 0 for _, c in rows)


def test_autofit_without_a_pose_is_an_empty_table(client):
    req = {"pipe": {"shape": "circular", "diameter": 0.15}}
    body, header, rows, warnings = both(client, "/api/tracked/autofit", req)
    assert body["joints"] is None and rows == [] and header == ["name"]
    assert warnings == [body["message"]]


def test_envelope(client):
    body, header, rows, _ = both(client, "/api/tracked/envelope", {})
    check_scalars(header, rows, body)
    assert "paper.round_min_diameter" in {q for q, _ in rows}


def test_elbow(client):
    body, header, rows, _ = both(client, "/api/tracked/elbow", ROUTES["/api/tracked/elbow"][0])
    check_scalars(header, rows, body, skip=("worst_transform",))
    assert "where.part" in {q for q, _ in rows}


def _drive_series(body, header, rows) -> None:
    series = body["time_series"]
    assert header == ["t", *JOINT_NAMES]
    assert len(rows) == len(series["t"])
    for i, row in enumerate(rows):
        assert same(row[0], series["t"][i])
        for name, value in zip(JOINT_NAMES, row[1:], strict=True):
            assert same(value, series["torques"][name][i])


@pytest.mark.parametrize("table", [None, "time_series"])
def test_drive_torques_series_with_a_trajectory(client, table):
    params = {} if table is None else {"table": table}
    req = {"trajectory": TRAJECTORY, "include_series": True}
    body, header, rows, warnings = both(client, "/api/tracked/drive-torques", req, **params)
    _drive_series(body, header, rows)
    assert len(rows) == 5
    assert warnings == body["time_series"]["warnings"]


def test_drive_torques_per_drive(client):
    body, header, rows, _ = both(
        client, "/api/tracked/drive-torques", {"trajectory": TRAJECTORY}, table="drives"
    )
    check_items(header, rows, body["drives"])
    assert header[:3] == ["name", "kind", "torque"] and [r[0] for r in rows] == list(JOINT_NAMES)


def test_drive_torques_without_a_trajectory(client):
    req = {"load_case": "vertical_press", "payload": 20.0}
    body, header, rows, warnings = both(client, "/api/tracked/drive-torques", req)
    check_items(header, rows, body["drives"])  # default: the per-drive table
    assert warnings == []
    body, header, rows, _ = both(client, "/api/tracked/drive-torques", req, table="time_series")
    assert header == ["t", *JOINT_NAMES] and len(rows) == 1 and rows[0][0] == "0.0"
    for drive, value in zip(body["drives"], rows[0][1:], strict=True):
        assert same(value, drive["torque"])


def test_traction(client):
    body, header, rows, warnings = both(
        client, "/api/tracked/traction", ROUTES["/api/tracked/traction"][0]
    )
    check_scalars(header, rows, body, skip=("notes",))
    assert body["notes"] and warnings == body["notes"]
    assert "drive_torques.left_arm" in {q for q, _ in rows}


# ------------------------------------------------------------------------------ rolling
def test_sqr_analyze(client):
    body, header, rows, _ = both(
        client, "/api/rolling/sqr/analyze", ROUTES["/api/rolling/sqr/analyze"][0]
    )
    check_scalars(header, rows, body)


MOTORS = ("motor_speeds", "motor_angles", "motor_torques")


@pytest.mark.parametrize(
    "trajectory", [{"kind": "constant", "omega": 1.0}, {"kind": "circle"}, {"kind": "square"}]
)
def test_sqr_simulate(client, trajectory):
    req = {"trajectory": trajectory, "t_end": 0.2, "dt": 0.05}
    body, header, rows, warnings = both(client, "/api/rolling/sqr/simulate", req)
    n = len(body["t"])
    scalars = [
        k
        for k, v in body.items()
        if isinstance(v, list) and len(v) == n and not isinstance(v[0], list | str)
    ]
    motors = [f"{m}[{k}]" for m in MOTORS for k, s in enumerate(body[m]) if len(s) == n]
    assert header == scalars + motors
    assert {"t", "x", "y", "heading", "speed", "omega_shell"} <= set(scalars)
    assert len(rows) == n
    for i, row in enumerate(rows):
        for column, value in zip(header, row, strict=True):
            assert same(value, lookup(body, column)[i]), (i, column)
    assert warnings == body["warnings"]


def test_leg_torque(client):
    body, header, rows, _ = both(
        client, "/api/rolling/cqr/leg-torque", ROUTES["/api/rolling/cqr/leg-torque"][0]
    )
    check_scalars(header, rows, body)
    assert {"eq15", "eq18", "complete", "params.J"} <= {q for q, _ in rows}


GAIT_SERIES = ("t", "body", "hips", "knees", "feet", "joint_angles", "stance", "cm", "margin")


def test_gait_samples(client):
    body, header, rows, _ = both(client, "/api/rolling/gait", ROUTES["/api/rolling/gait"][0])
    check_samples(header, rows, body, GAIT_SERIES)
    per_sample = {k for k, v in body.items() if isinstance(v, list) and len(v) == len(body["t"])}
    assert per_sample == set(GAIT_SERIES)
    assert "feet[3][2]" in header and "stance[0]" in header


def test_gait_steps(client):
    body, header, rows, _ = both(
        client, "/api/rolling/gait", ROUTES["/api/rolling/gait"][0], table="steps"
    )
    check_items(header, rows, body["steps"])


# ------------------------------------------------------------------------------ optimize
def test_optimize_evaluations(client):
    body, header, rows, warnings = both(client, "/api/optimize", OPTIMIZE)
    check_items(header, rows, body["evaluations"])
    assert header == [
        "point.mechanism.arm_length",
        "objective",
        "constraints[0]",
        "error",
        "feasible",
    ]
    assert warnings == ([] if body["success"] else [body["message"]])


def test_optimize_summary(client):
    body, header, rows, _ = both(client, "/api/optimize", OPTIMIZE, table="summary")
    check_scalars(header, rows, body, skip=("evaluations",))


# ------------------------------------------------------------------------------ contract
@pytest.mark.parametrize("path", list(ROUTES))
def test_json_stays_the_default(client, path):
    body = ROUTES[path][0]
    r = client.post(path, json=body, params={"format": "json"})
    assert r.status_code == 200 and r.headers["content-type"] == "application/json"
    default = client.post(path, json=body).json()
    got = r.json()
    if "compute_s" in got:  # wall-clock time of the run
        got.pop("compute_s"), default.pop("compute_s")
    assert got == default


@pytest.mark.parametrize("value", ["xml", "CSV", "", "json,csv"])
@pytest.mark.parametrize("path", list(ROUTES))
def test_a_bad_format_is_a_422_naming_it(client, path, value):
    r = client.post(path, json=ROUTES[path][0], params={"format": value})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["query", "format"]


@pytest.mark.parametrize("path", list(TABLE_ROUTES))
def test_a_bad_table_is_a_422_naming_it(client, path):
    r = client.post(path, json=ROUTES[path][0], params={"format": "csv", "table": "rows"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["query", "table"]


@pytest.mark.parametrize("path", list(ROUTES))
def test_openapi_declares_the_csv(client, path):
    op = client.app.openapi()["paths"][path]["post"]
    content = op["responses"]["200"]["content"]
    assert "application/json" in content and "text/csv" in content
    params = {p["name"]: p for p in op["parameters"] if p["in"] == "query"}
    assert params["format"]["schema"]["enum"] == ["json", "csv"]
    assert params["format"]["schema"]["default"] == "json"
    if path in TABLE_ROUTES:
        schema = params["table"]["schema"]["anyOf"][0]
        assert schema["enum"] == list(TABLE_ROUTES[path])
