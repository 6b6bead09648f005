"""HTTP tests of the tracked endpoints, against closed forms worked by hand from the paper.

Section-8 data: r = 0.02794 m, s = 0.011, P_u = 10 N, m = 1.1 kg, m_R = 3.04 kg,
I_R = 0.0194, I_Z = 0.000651, I_X = 0.000059 kg m², H = 0.12 m.
"""

import math

import pytest

from tests.api.conftest import field_of

R, S, PU = 0.02794, 0.011, 10.0
RS = R * (1 - S)
# Straight motion on level ground: P_u acts at C, so each sprocket carries half of it.
M_STEADY = 0.5 * PU * RS  # 0.138163... N m
# Straight, equal accelerations: (m_R + 2m)(r(1-s))²/2 + I_X per sprocket.
J_STRAIGHT = (3.04 + 2 * 1.1) * RS**2 / 2 + 0.000059
# Turn in place: (I_R + 2 I_Z + m H²/2)·2(r(1-s)/H)² + I_X (offsets ±H/2).
J_TURN = (0.0194 + 2 * 0.000651 + 1.1 * 0.12**2 / 2) * 2 * (RS / 0.12) ** 2 + 0.000059


def test_kinematics_straight(client):
    r = client.post("/api/tracked/kinematics", json={"alpha_dot": [10, 10], "beta": 0.3})
    assert r.status_code == 200, r.text
    v = r.json()
    V = RS * 10  # eq 3.2
    assert v["x_dot"] == pytest.approx(V * math.sin(0.3), rel=1e-12)
    assert v["y_dot"] == pytest.approx(V * math.cos(0.3), rel=1e-12)
    assert v["z_dot"] == pytest.approx(0, abs=1e-15)
    assert v["beta_dot"] == pytest.approx(0, abs=1e-15)
    assert v["V_C"] == v["V_F"] == v["V_G"] == pytest.approx(V, rel=1e-12)


def test_kinematics_turn_in_place(client):
    v = client.post("/api/tracked/kinematics", json={"alpha_dot": [-4, 4]}).json()
    assert v["V_C"] == pytest.approx(0, abs=1e-15)
    assert v["beta_dot"] == pytest.approx(2 * RS * 4 / 0.12, rel=1e-12)
    # Track centres at ±H/2 move at the track ground speed (eqs 3.5-3.6).
    assert v["V_F"] == pytest.approx(RS * 4, rel=1e-12)


def test_torques_constant_speed(client):
    r = client.post("/api/tracked/torques", json={"alpha_dot": [10, 10], "alpha_ddot": [0, 0]})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["M_n"] == pytest.approx([M_STEADY, M_STEADY], rel=1e-12)
    assert out["generalized_forces"] == pytest.approx([-M_STEADY, -M_STEADY], rel=1e-12)
    m = out["mass_matrix"]
    assert m[0][1] == pytest.approx(m[1][0], rel=1e-14)


def test_torques_constant_acceleration_and_turn(client):
    acc = client.post(
        "/api/tracked/torques", json={"alpha_dot": [0, 0], "alpha_ddot": [10, 10]}
    ).json()
    assert acc["M_n"] == pytest.approx([M_STEADY + 10 * J_STRAIGHT] * 2, rel=1e-12)
    turn = client.post(
        "/api/tracked/torques", json={"alpha_dot": [0, 0], "alpha_ddot": [-3, 3]}
    ).json()
    assert turn["M_n"] == pytest.approx([M_STEADY - 3 * J_TURN, M_STEADY + 3 * J_TURN], rel=1e-12)


def test_published_variant_uses_offset_H(client):
    # Eqs 4.14-4.15 print offset H: rotational inertia I_R + 2 I_Z + 2 m H².
    j = (0.0194 + 2 * 0.000651 + 2 * 1.1 * 0.12**2) * 2 * (RS / 0.12) ** 2 + 0.000059
    out = client.post(
        "/api/tracked/torques",
        json={"variant": "published", "alpha_dot": [0, 0], "alpha_ddot": [-1, 1]},
    ).json()
    assert out["M_n"][1] - out["M_n"][0] == pytest.approx(2 * j, rel=1e-12)


def test_simulate_constant_speed(client):
    V = RS * 10
    body = {
        "torques": [M_STEADY, M_STEADY],
        "t_end": 2.0,
        "dt": 0.01,
        "initial": {"alpha_dot1": 10, "alpha_dot2": 10},
    }
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert len(out["t"]) == 201 and out["t"][-1] == pytest.approx(2.0)
    assert out["y_C"][-1] == pytest.approx(V * 2.0, rel=1e-8)
    assert max(abs(x) for x in out["x_C"]) < 1e-10
    assert out["V_C"][100] == pytest.approx(V, rel=1e-9)
    assert out["M_n1"][0] == pytest.approx(M_STEADY)


def test_simulate_motion_function_torques(client):
    # Torque above steady state for 1 s then steady: α̈ = (M - M_steady)/J_straight, then constant speed.
    extra = 0.01
    expr = f"IF(time-1: {M_STEADY + extra!r}, {M_STEADY + extra!r}, {M_STEADY!r})"
    r = client.post(
        "/api/tracked/simulate", json={"torques": [expr, expr], "t_end": 2.0, "dt": 0.5}
    )
    assert r.status_code == 200, r.text
    out = r.json()
    a = extra / J_STRAIGHT
    assert out["alpha_dot1"][2] == pytest.approx(a * 1.0, rel=1e-7)
    assert out["alpha_dot1"][4] == pytest.approx(a * 1.0, rel=1e-7)
    assert out["warnings"]


def test_simulate_profile(client):
    body = {
        "profile": {"kind": "straight", "distance": 0.5, "v_max": 0.1, "a_max": 0.2},
        "dt": 0.01,
    }
    out = client.post("/api/tracked/simulate", json=body).json()
    # Trapezoid: duration d/v + v/a = 5 + 0.5 s.
    assert out["t"][-1] == pytest.approx(5.5, abs=1e-9)
    assert out["y_C"][-1] == pytest.approx(0.5, rel=1e-6)
    assert max(out["V_C"]) == pytest.approx(0.1, rel=1e-6)


@pytest.mark.parametrize(
    ("path", "body", "loc"),
    [
        ("kinematics", {"alpha_dot": [1, 1], "params": {"m": -1}}, ["body", "params", "m"]),
        ("kinematics", {"alpha_dot": [1, 1], "params": {"s1": 1.0}}, ["body", "params", "s1"]),
        ("kinematics", {"alpha_dot": [1, 1], "params": {"H": 0}}, ["body", "params", "H"]),
        ("kinematics", {"alpha_dot": [1, 1], "params": {"I_R": -0.1}}, ["body", "params", "I_R"]),
        ("kinematics", {"alpha_dot": [1, 1], "params": {"bogus": 1}}, ["body", "params", "bogus"]),
        ("kinematics", {"alpha_dot": [1, 1], "wheels": 3}, ["body", "wheels"]),
        ("kinematics", {"alpha_dot": [1]}, ["body", "alpha_dot"]),
        (
            "torques",
            {"alpha_dot": [1, 1], "alpha_ddot": [0, 0], "variant": "nope"},
            ["body", "variant"],
        ),
        ("simulate", {"torques": [0.1, 0.1], "t_end": 0, "dt": 0.01}, ["body", "t_end"]),
        ("simulate", {"torques": [0.1, 0.1], "t_end": 100, "dt": 0.0001}, ["body", "dt"]),
        (
            "simulate",
            {"torques": [0.1, "sin(time"], "t_end": 1, "dt": 0.01},
            ["body", "torques", 1],
        ),
    ],
)
def test_bad_input_is_422_naming_the_field(client, path, body, loc):
    r = client.post(f"/api/tracked/{path}", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r)[: len(loc)] == loc


def test_nan_is_422(client):
    r = client.post(
        "/api/tracked/kinematics",
        content='{"alpha_dot": [NaN, 1]}',
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 422
    assert field_of(r)[:2] == ["body", "alpha_dot"]
    r = client.post(
        "/api/tracked/torques",
        content='{"alpha_dot": [1, 1], "alpha_ddot": [0, 0], "params": {"r": Infinity}}',
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 422
    assert field_of(r) == ["body", "params", "r"]


def test_diverging_run_is_a_clear_error(client):
    r = client.post(
        "/api/tracked/simulate", json={"torques": [1e12, -1e12], "t_end": 10, "dt": 0.01}
    )
    assert r.status_code == 422
    assert "diverg" in r.json()["detail"][0]["msg"]


def test_absurd_states_are_422(client):
    r = client.post("/api/tracked/kinematics", json={"alpha_dot": [1e308, 1e308]})
    assert r.status_code == 422 and field_of(r)[:2] == ["body", "alpha_dot"]
    r = client.post("/api/tracked/torques", json={"alpha_dot": [0, 0], "alpha_ddot": [1e300, 0]})
    assert r.status_code == 422 and field_of(r)[:2] == ["body", "alpha_ddot"]


def test_simulation_wall_clock_budget():
    # A fast oscillating torque over an hour needs millions of steps: the budget stops it.
    from fastapi.testclient import TestClient

    from app.api.main import create_app
    from app.core.config import Settings

    with TestClient(create_app(Settings(viewer_enabled=False, simulation_timeout_s=0.3))) as c:
        r = c.post(
            "/api/tracked/simulate",
            json={"torques": ["sin(1000*time)", 0], "t_end": 3600, "dt": 0.1},
        )
    assert r.status_code == 422
    assert r.json()["detail"][0]["type"] == "timeout"


def test_simulate_runs_the_setups_default_duration(client):
    """A run's length has one default, the design's simulation set-up's (5 s)."""
    from app.core.tracked.design import SimulationSetup

    out = client.post("/api/tracked/simulate", json={"torques": [0.1, 0.1], "dt": 0.5}).json()
    assert out["t"][-1] == SimulationSetup().t_end == 5.0
    out = client.post("/api/tracked/simulate", json={"mode": "hold", "dt": 0.5}).json()
    assert out["t"][-1] == 5.0 and out["M_n1"][0] == out["M_n1"][-1]
