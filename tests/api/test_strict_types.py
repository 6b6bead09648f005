"""Numbers are JSON numbers: ``true`` and numeric strings are refused with a 422 naming the
field, and a sweep's values must fit the field they set (type and bounds)."""

from __future__ import annotations

import pytest

PIPE = {"shape": "circular", "diameter": 0.25, "orientation": "horizontal"}


@pytest.mark.parametrize(
    ("url", "body", "loc"),
    [
        ("/api/tracked/simulate", {"torques": [0, 0], "t_end": True}, ["body", "t_end"]),
        ("/api/tracked/simulate", {"torques": [0, 0], "t_end": "1.5"}, ["body", "t_end"]),
        ("/api/tracked/kinematics", {"alpha_dot": [1, "2"]}, ["body", "alpha_dot", 1]),
        ("/api/tracked/fit", {"pipe": {**PIPE, "diameter": "0.25"}}, ["body", "pipe", "diameter"]),
        ("/api/rolling/sqr/analyze", {"gamma": False}, ["body", "gamma"]),
        ("/api/rolling/gait", {"cycles": "2"}, ["body", "cycles"]),
    ],
)
def test_booleans_and_numeric_strings_are_not_numbers(client, url, body, loc):
    r = client.post(url, json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == loc


def test_json_integers_still_fill_real_fields(client):
    r = client.post("/api/tracked/kinematics", json={"alpha_dot": [1, 2], "beta": 0})
    assert r.status_code == 200, r.text
    r = client.post("/api/tracked/fit", json={"pipe": {**PIPE, "diameter": 1}})
    assert r.status_code == 200, r.text


@pytest.mark.parametrize(
    ("parameters", "loc"),
    [
        ({"pipe.diameter": {"values": ["x" * 20_000] * 8}}, ["pipe.diameter", "values", 0]),
        ({"pipe.diameter": {"values": [0.3, True]}}, ["pipe.diameter", "values", 1]),
        ({"pipe.diameter": {"values": [0.3, 11.0]}}, ["pipe.diameter", "values", 1]),
        ({"pipe.diameter": {"grid": [0.2, 50, 3]}}, ["pipe.diameter", "grid", 1]),
        ({"pipe.shape": {"values": ["circular", "hexagon"]}}, ["pipe.shape", "values", 1]),
    ],
)
def test_sweep_values_fit_the_field_they_set(client, parameters, loc):
    spec = {"family": "tracked", "parameters": parameters, "analyses": ["fit"]}
    r = client.post("/api/sweeps", json=spec)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "parameters", *loc]
    assert len(r.text) < 5_000  # the long strings are not echoed back whole
