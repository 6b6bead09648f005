"""POST /api/optimize over the SQR controller's gains: the user's cost (the energy the motors
deliver) is an objective the optimisation takes, a gain path of the run set-up a variable."""

from __future__ import annotations

import math

PATH = {"heading": "IF(time-3: 0, 0, PI/2)", "rate": "IF(time-6: SQRT(2), 0, 0)"}


def test_optimise_an_sqr_gain_for_energy(client):
    body = {
        "family": "sqr",
        "variables": {"setup.run.controller.swing_gain": {"lo": 5, "hi": 40, "start": 10}},
        "fixed": {"setup.run.t_end": 8.0, "setup.run.dt": 0.05, "setup.run.controller": PATH},
        "objective": "sqr_control.energy",
        "constraints": [{"output": "sqr_control.path_error_max", "op": "<=", "value": 0.05}],
        "max_evaluations": 3,
    }
    r = client.post("/api/optimize", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["n_evaluations"] == 3
    first = out["evaluations"][0]
    assert first["point"] == {"setup.run.controller.swing_gain": 10.0}
    assert first["objective"] > 0 and math.isfinite(first["objective"])
    assert out["objective"] <= first["objective"]


def test_an_unknown_gain_path_is_a_422_naming_it(client):
    body = {
        "family": "sqr",
        "variables": {"setup.run.controller.swing": {"lo": 0, "hi": 1}},
        "fixed": {"setup.run.controller": PATH},
        "objective": "sqr_control.energy",
    }
    r = client.post("/api/optimize", json=body)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"][-1] == "setup.run.controller.swing"
