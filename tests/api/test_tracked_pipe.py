"""POST /api/tracked/simulate in the pipe: γ from the pipe, the along-axis fields, wall
contacts and the traction verdict, from a `pipe` object or a stored design."""

from __future__ import annotations

import math

import pytest

from app.core.tracked.autofit import autofit
from app.core.tracked.mechanism import Mechanism
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipes import Pipe

ROUND = {"shape": "circular", "diameter": 0.25}
VERTICAL = {**ROUND, "orientation": "vertical"}
P8 = TrackedParams()
RHO = P8.r * (1 - P8.s1)
SPIRAL = ["IF(time-1: 0, 0.3, 0.2)", 0.2]


def _post(client, body, status=200):
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == status, r.text
    return r.json()


def _vertical_joints():
    return autofit(Mechanism(), Pipe(**VERTICAL)).joints.model_dump()


def test_straight_run_in_the_pipe_has_no_contact(client):
    out = _post(client, {"torques": [0.3, 0.3], "t_end": 1.0, "dt": 0.01, "pipe": ROUND})
    assert out["gamma"] == 0.0 and out["gamma_source"] == "pipe"
    assert out["contacts"] == [] and out.get("stopped_at") is None
    assert out["verdict"].startswith("No wall contact")
    assert len(out["clearance"]) == len(out["t"]) == 101 and min(out["clearance"]) > 0
    assert out["s_C"] == pytest.approx(out["y_C"], abs=1e-12)
    assert out["traction"]["motion"] == "drives"


def test_spiral_reports_its_contact_and_stops(client):
    out = _post(client, {"torques": SPIRAL, "t_end": 3.0, "dt": 0.01, "pipe": ROUND})
    first = out["contacts"][0]
    assert set(first) >= {"time", "part", "clearance", "wall", "text"}
    assert first["clearance"] < 0 and out["stopped_at"] == first["time"]
    assert out["t"][-1] == pytest.approx(first["time"]) and first["time"] < 1.0
    assert f"At t = {first['time']:.3g} s" in out["verdict"]
    kept = _post(
        client, {"torques": SPIRAL, "t_end": 3.0, "dt": 0.01, "pipe": ROUND, "contacts": "continue"}
    )
    assert kept["t"][-1] == pytest.approx(3.0) and len(kept["contacts"]) > 1
    assert kept["contacts"][0] == first


def test_vertical_pipe_gamma_and_back_driving(client):
    joints = _vertical_joints()
    out = _post(
        client, {"torques": [0, 0], "t_end": 0.5, "dt": 0.01, "pipe": VERTICAL, "joints": joints}
    )
    assert out["gamma"] == pytest.approx(math.pi / 2)
    a = -(P8.G - P8.F_w + P8.P_u) / (P8.m_R + 2 * P8.m + 2 * P8.I_X / RHO**2)
    assert out["a_s"][-1] == pytest.approx(a, rel=1e-9)
    assert out["z_C"][-1] == pytest.approx(out["s_C"][-1]) and out["s_C"][-1] < 0
    assert out["traction"]["motion"] == "rolls_back"
    held = _post(
        client, {"hold": True, "t_end": 0.5, "dt": 0.01, "pipe": VERTICAL, "joints": joints}
    )
    assert held["traction"]["motion"] == "holds" and max(map(abs, held["a_s"])) < 1e-9
    M = 0.5 * (P8.G - P8.F_w + P8.P_u) * RHO
    assert held["M_n1"][0] == pytest.approx(M) and held["traction"]["holding_torques"][
        0
    ] == pytest.approx(M)
    oily = _post(
        client,
        {
            "hold": True,
            "t_end": 0.5,
            "dt": 0.01,
            "pipe": {**VERTICAL, "surface": "steel_oily"},
            "joints": joints,
        },
    )
    assert oily["traction"]["motion"] == "slides" and oily["traction"]["slip_time"] == 0.0


def test_gamma_override_tilts_the_pipe(client):
    out = _post(
        client, {"torques": [0.3, 0.3], "t_end": 0.2, "dt": 0.01, "pipe": ROUND, "gamma": 0.2}
    )
    assert out["gamma"] == 0.2 and out["gamma_source"] == "override"
    assert out["pipe"]["orientation"] == "inclined" and out["pipe"]["inclination"] == 0.2


def test_without_a_pipe_the_plane_is_the_params(client):
    out = _post(client, {"torques": [0.3, 0.3], "t_end": 0.2, "dt": 0.01, "params": {"gamma": 0.1}})
    assert out["gamma"] == 0.1 and out["gamma_source"] == "params"
    assert "contacts" not in out and len(out["v_s"]) == len(out["t"])


def test_simulate_from_a_stored_design(client):
    joints = _vertical_joints()
    made = client.post("/api/designs", json={"name": "vertical", "family": "tracked"}).json()
    tracked = {
        **made["tracked"],
        "pipe": VERTICAL,
        "joints": joints,
        "simulation": {**made["tracked"]["simulation"], "mode": "hold", "t_end": 1.0},
    }
    d = client.put(
        f"/api/designs/{made['id']}", json={"revision": made["revision"], "tracked": tracked}
    )
    assert d.status_code == 200, d.text
    out = _post(client, {"design_id": d.json()["id"]})
    assert out["gamma"] == pytest.approx(math.pi / 2) and out["traction"]["motion"] == "holds"
    assert out["t"][-1] == pytest.approx(1.0)
    # the request's own fields win over the design's
    out = _post(client, {"design_id": d.json()["id"], "torques": [0, 0], "t_end": 0.3})
    assert out["traction"]["motion"] == "rolls_back" and out["t"][-1] == pytest.approx(0.3)


@pytest.mark.parametrize(
    ("body", "status", "loc"),
    [
        ({"torques": [0, 0], "t_end": 5e-324}, 422, ["body", "t_end"]),
        ({"torques": [0, 0], "t_end": 1e-140}, 422, ["body", "t_end"]),
        ({"design_id": "nope"}, 404, ["body", "design_id"]),
        ({"hold": True, "torques": [0, 0], "t_end": 1}, 422, ["body", "torques"]),
        ({"mode": "hold", "t_end": 4000}, 422, ["body", "t_end"]),
        ({"mode": "profile"}, 422, ["body"]),
        ({"mode": "bounce"}, 422, ["body", "mode"]),
        ({"torques": [0, 0], "t_end": 1, "contacts": "bounce"}, 422, ["body", "contacts"]),
        ({"torques": [0, 0], "t_end": 1, "gamma": 2.0}, 422, ["body", "gamma"]),
    ],
)
def test_bad_simulate_inputs_name_their_field(client, body, status, loc):
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == status, r.text
    assert r.json()["detail"][0]["loc"][: len(loc)] == loc


def test_openapi_documents_the_new_fields(client):
    schema = client.get("/openapi.json").json()["components"]["schemas"]
    props = schema["SimulationReport"]["properties"]  # the core's result model
    for name in ("gamma", "s_C", "v_s", "a_s", "contacts", "verdict", "traction", "clearance"):
        assert name in props and props[name].get("description") or "$ref" in str(props[name])
    req = schema["TrackedSimulateRequest"]["properties"]
    assert {"pipe", "design_id", "hold", "contacts", "gamma"} <= set(req)
