"""HTTP tests of closed-loop control on ``POST /api/tracked/simulate``: the shortest form,
the open/closed-loop comparison in the pipe, and bad input as 422s naming the field."""

from __future__ import annotations

import numpy as np
import pytest

from tests.api.conftest import field_of

PIPE = {"shape": "circular", "diameter": 0.25, "orientation": "horizontal"}
UNEQUAL = {"s2": 0.021}  # 1 % more slip on track 2 than the design's 0.011


def test_shortest_form_holds_the_heading_under_unequal_slip(client):
    body = {"torques": [0.2, 0.2], "t_end": 3, "disturbance": UNEQUAL}
    open_run = client.post("/api/tracked/simulate", json=body).json()
    r = client.post("/api/tracked/simulate", json={**body, "controller": {"heading_hold": True}})
    assert r.status_code == 200, r.text
    out = r.json()
    ctl = out["control"]
    assert ctl["feedback"] is True and set(ctl["gains"]) == {"heading", "lateral"}
    assert "speed_ref" not in ctl and len(ctl["beta"]) == len(out["t"])  # off: omitted
    assert ctl["beta"] == pytest.approx(out["beta"], abs=1e-15)
    # open loop: the unequal slip turns the robot (β' = (ρ2 α'2 − ρ1 α'1)/H with equal torques)
    assert abs(open_run["beta"][-1]) > 0.5
    assert np.max(np.abs(out["x_C"])) < 1e-3 and abs(out["beta"][-1]) < 1e-3
    assert ctl["saturation"] == [] and "within the motor limit" in ctl["summary"]
    assert ctl["peak_torque"] <= ctl["torque_limit"] == 0.5


def test_comparison_in_the_pipe(client):
    body = {
        "torques": [0.2, 0.2],
        "t_end": 6,
        "pipe": PIPE,
        "contacts": "continue",
        "disturbance": UNEQUAL,
        "controller": {"heading_hold": True, "speed_control": True, "compare_open_loop": True},
    }
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["contacts"] == [] and out["verdict"].startswith("No wall contact")
    opened = out["control"]["open_loop"]
    assert opened["first_contact"] is not None and opened["first_contact"] < 3.0
    assert "touches" in opened["verdict"]
    assert opened["max_lateral"] > 100 * np.max(np.abs(out["x_C"]))
    assert out["control"]["speed"][-1] == pytest.approx(0.1, abs=1e-3)
    # the verdict checks the controller's motor limit
    assert out["traction"]["sprocket_torque_limit"] == 0.5


def test_saturation_is_reported(client):
    body = {
        "t_end": 4,
        "controller": {"speed_control": True, "speed": 0.3, "torque_limit": 0.16},
    }
    out = client.post("/api/tracked/simulate", json=body).json()
    ctl = out["control"]
    assert ctl["saturation"] and ctl["saturation"][0]["start"] == 0.0
    assert ctl["saturated"][0] is True and max(ctl["M_n1_asked"]) > 0.16
    assert max(abs(x) for x in out["M_n1"] + out["M_n2"]) <= 0.16 + 1e-12
    assert "more than the motor limit" in ctl["summary"]


@pytest.mark.parametrize(
    "controller, loc",
    [
        ({"speed": "STEP(time, 0"}, ["body", "controller", "speed"]),
        ({"heading_hold": True, "period": 0}, ["body", "controller", "period"]),
        (
            {"heading_hold": True, "heading_pid": {"kp": -1}},
            ["body", "controller", "heading_pid", "kp"],
        ),
        ({"heading_hold": True, "colour": "red"}, ["body", "controller", "colour"]),
    ],
)
def test_bad_controller_is_a_422_naming_the_field(client, controller, loc):
    r = client.post("/api/tracked/simulate", json={"t_end": 1, "controller": controller})
    assert r.status_code == 422, r.text
    assert field_of(r) == loc


def test_a_profile_run_has_no_controller(client):
    body = {
        "profile": {"kind": "straight", "distance": 0.1, "v_max": 0.1, "a_max": 0.5},
        "controller": {"heading_hold": True},
    }
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r)[-1] == "controller"


def test_too_many_control_samples_are_refused_before_the_run(client):
    # 1 hour at 100 kHz: 3.6e8 samples, refused up front (no array of that size is made)
    body = {"t_end": 3600, "dt": 1.0, "controller": {"heading_hold": True, "period": 1e-5}}
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r)[-2:] == ["controller", "period"]
    assert "exceed the bound" in r.text
