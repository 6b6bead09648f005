"""POST /api/control/step-response: both families' loops, the core's report (the same run
as the core's step response), the design stored or given, and 422s naming the field."""

from __future__ import annotations

import pytest

from app.core.control.sqr_setup import SqrController
from app.core.control.sqr_tuning import sqr_step_response
from app.core.control.tracked import TrackedController
from app.core.control.tuning import tracked_step_response
from app.core.rolling.design import get_preset
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.params import TrackedParams
from tests.api.conftest import field_of

URL = "/api/control/step-response"


def test_tracked_heading_step_of_the_default_design(client):
    res = client.post(URL, json={"family": "tracked", "loop": "heading", "amplitude": 0.05})
    assert res.status_code == 200, res.text
    out = res.json()
    assert out["family"] == "tracked" and out["unit"] == "rad" and out["estimate"] is None
    core = tracked_step_response(
        TrackedModel(TrackedParams()), TrackedController(), "heading", 0.05
    )
    assert out["measured"] == pytest.approx(core.measured.tolist(), abs=1e-12)
    assert out["metrics"]["rise_time"] == pytest.approx(core.metrics.rise_time)
    assert out["setpoint"][-1] == pytest.approx(0.05)


def test_sqr_position_step_of_a_stored_design_with_its_controller(client):
    created = client.post("/api/designs", json={"family": "sqr"}).json()
    design = client.get(f"/api/designs/{created['id']}").json()
    design["rolling"]["setup"]["run"]["controller"] = {"period": 0.01}
    put = client.put(f"/api/designs/{created['id']}", json=design)
    assert put.status_code == 200, put.text
    body = {"design_id": created["id"], "loop": "position_24", "amplitude": 0.005, "t_end": 1.0}
    res = client.post(URL, json=body)
    assert res.status_code == 200, res.text
    out = res.json()
    assert out["unit"] == "m" and len(out["t"]) == 101
    core = sqr_step_response(
        get_preset("sqr-default"), SqrController(period=0.01), "position_24", 0.005, t_end=1.0
    )
    assert out["measured"] == pytest.approx(core.measured.tolist(), abs=1e-12)
    assert out["metrics"]["overshoot"] == pytest.approx(core.metrics.overshoot)
    # the controller samples at the stored period: 100 estimates in 1 s
    assert len(out["t_estimate"]) == 100 and out["t_estimate"][1] == pytest.approx(0.01)


def test_a_design_given_in_full(client):
    design = client.post("/api/designs", json={"family": "sqr"}).json()
    res = client.post(
        URL, json={"design": design, "loop": "speed", "amplitude": 0.01, "t_end": 0.5}
    )
    assert res.status_code == 200, res.text
    assert res.json()["unit"] == "m/s"


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"family": "sqr", "loop": "heading", "amplitude": 0.1}, ["body", "loop"]),
        ({"family": "tracked", "loop": "position_13", "amplitude": 0.1}, ["body", "loop"]),
        ({"loop": "rudder", "amplitude": 0.1}, ["body", "loop"]),
        ({"loop": "speed", "amplitude": 0}, ["body", "amplitude"]),
        ({"loop": "speed", "amplitude": 1e9}, ["body", "amplitude"]),
        ({"loop": "speed", "amplitude": 0.1, "t_end": 600}, ["body", "t_end"]),
        ({"loop": "speed", "amplitude": 0.1, "dt": 0}, ["body", "dt"]),
        ({"family": "cqr", "loop": "speed", "amplitude": 0.1}, ["body", "family"]),
    ],
)
def test_bad_input_is_a_422_naming_the_field(client, body, field):
    res = client.post(URL, json=body)
    assert res.status_code == 422, res.text
    assert field_of(res)[: len(field)] == field


def test_a_design_and_a_design_id_together_are_a_422(client):
    design = client.post("/api/designs", json={"family": "sqr"}).json()
    body = {"design_id": design["id"], "design": design, "loop": "speed", "amplitude": 0.1}
    res = client.post(URL, json=body)
    assert res.status_code == 422
    assert field_of(res) == ["body", "design"] and "not both" in res.text


def test_a_stored_design_of_a_family_without_a_controller_is_a_422(client):
    created = client.post("/api/designs", json={"family": "cqr"}).json()
    body = {"design_id": created["id"], "loop": "speed", "amplitude": 0.1}
    res = client.post(URL, json=body)
    assert res.status_code == 422
    assert field_of(res) == ["body", "design", "family"]


def test_an_unknown_design_is_a_404(client):
    res = client.post(URL, json={"design_id": "nope", "loop": "speed", "amplitude": 0.1})
    assert res.status_code == 404
    assert field_of(res) == ["body", "design_id"]


def test_the_report_documents_its_units(client):
    spec = client.get("/openapi.json").json()
    props = spec["components"]["schemas"]["StepResponseReport"]["properties"]
    assert "(s)" in props["t"]["description"]
    assert (
        "(s)"
        in spec["components"]["schemas"]["StepMetrics"]["properties"]["rise_time"]["description"]
    )


def test_the_route_runs_in_the_heavy_pool(client):
    from app.api.routes import control

    assert getattr(control.step_response, "studio_heavy", False)
    spec = client.get("/openapi.json").json()
    assert "503" in spec["paths"][URL]["post"]["responses"]
