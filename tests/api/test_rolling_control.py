"""POST /api/rolling/sqr/simulate with a `controller`: the closed loop, its set-point vs
measured series and the open-loop comparison; bad controllers are 422s naming the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.core.control.sqr import run_controlled
from app.core.control.sqr_setup import SqrController
from app.core.rolling.design import get_preset
from tests.api.conftest import field_of

URL = "/api/rolling/sqr/simulate"


def test_shortest_controller_runs_the_papers_square_closed_loop(client):
    res = client.post(URL, json={"controller": {}, "t_end": 22.0, "dt": 0.05})
    assert res.status_code == 200, res.text
    out = res.json()
    assert out["kind"] == "controlled"
    c = out["control"]
    assert c["gains"]["derived"] and c["gains"]["position"]["period"] == 0.02
    assert c["corners"] == [19.0]
    s = c["series"]
    assert len(s["t"]) == round(22.0 / 0.02)
    # the set-point is the paper's square: +x at √2·R1 for 19 s, then +y
    v = math.sqrt(2) * 0.12
    i19 = s["t"].index(19.0)
    assert s["x_set"][i19] == pytest.approx(19 * v, abs=1e-9)
    assert s["speed_set"][10] == pytest.approx(v)
    assert s["heading_set"][i19 + 1] == pytest.approx(math.pi / 2)
    # the same run from the core gives the same series and measures
    core = run_controlled(get_preset("sqr-default"), SqrController(), t_end=22.0, dt=0.05)
    np.testing.assert_allclose(s["x"], core.series.x, atol=1e-12)
    assert c["metrics"]["corner_overshoot"] == pytest.approx(core.metrics.corner_overshoot)
    assert c["open_loop"]["corner_overshoot"] > c["metrics"]["corner_overshoot"]
    assert out["summary"]["open_loop_corner_overshoot"] == pytest.approx(
        c["open_loop"]["corner_overshoot"]
    )
    assert max(abs(u) for row in s["commands"] for u in row) <= 4.0
    assert c["metrics"]["peak_torque"] == pytest.approx(core.metrics.peak_torque)
    assert out["summary"]["peak_torque"] == pytest.approx(
        max(map(abs, sum(out["motor_torques"], [])))
    )


def test_open_loop_runs_carry_no_control_block(client):
    res = client.post(URL, json={"kind": "constant", "t_end": 1.0})
    assert res.status_code == 200, res.text
    assert res.json()["control"] is None


def test_csv_of_a_controlled_run_is_the_plant_samples(client):
    res = client.post(
        URL + "?format=csv",
        json={"controller": {"path": "circle", "radius": 0.5}, "t_end": 2.0, "dt": 0.1},
    )
    assert res.status_code == 200, res.text
    lines = res.text.strip().splitlines()
    assert lines[0].startswith("t,x,y")
    assert len([ln for ln in lines if ln[:1].isdigit()]) == 21


@pytest.mark.parametrize(
    ("controller", "loc"),
    [
        ({"heading": "IF(time"}, "heading"),
        ({"heading": "log(time-5)"}, "heading"),
        ({"period": 0.0}, "period"),
        ({"motor_limit": -1}, "motor_limit"),
        ({"radius": 1e9}, "radius"),
        ({"position": {"kp": -1}}, "kp"),
        ({"gain": 1}, "gain"),
    ],
)
def test_bad_controller_is_a_422_naming_the_field(client, controller, loc):
    res = client.post(URL, json={"controller": controller, "t_end": 2.0})
    assert res.status_code == 422, res.text
    assert "controller" in field_of(res) and loc in field_of(res)


def test_controller_on_the_cqr_is_a_422(client):
    res = client.post(URL, json={"preset": "cqr-default", "controller": {}, "t_end": 1.0})
    assert res.status_code == 422, res.text
    assert "controller" in field_of(res)


def test_too_many_controller_samples_is_a_422(client):
    res = client.post(URL, json={"controller": {"period": 0.001}, "t_end": 600.0, "dt": 1.0})
    assert res.status_code == 422, res.text
    assert "period" in field_of(res)
