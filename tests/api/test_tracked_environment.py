"""The environment's forces over REST: ``POST /api/tracked/environment`` and the optional
``environment`` of ``/torques`` and ``/simulate``, against closed forms worked by hand.

Section-8 data: G = 51.404 N, P_u = 10 N, r = 0.02794 m, s = 0.011, H = 0.12 m; g = 9.81.
Eq. 4.19 (consistent variant, exact signs): θ_i = −a_i (P_u + sgn V · F_D) − (G − F_w) a_i d_z
− sgn α̇_i · W_ti r (1 − s) − sgn β̇ · M_p b_i with a_i = ½ r (1 − s), b = (−r(1 − s)/H,
r(1 − s)/H).
"""

from __future__ import annotations

import csv
import io
import json
import math

import pytest

from tests.api.conftest import field_of

G, PU, R, S, H = 51.404, 10.0, 0.02794, 0.011, 0.12
RS = R * (1 - S)
RHO_WATER = 998.2
V = 0.0019
F_W = RHO_WATER * 9.81 * V  # 18.6054498 N
F_D = 0.5 * RHO_WATER * 1.0 * 0.02 * 0.2**2  # 0.39928 N
N = (G - F_W) * math.cos(0.0) / 2  # normal load of one track
W_T = 0.05 * N
M_P = 0.5 * (2 * N) * 0.2 / 4

WATER = {
    "fluid": "water",
    "displaced_volume": V,
    "drag_coefficient": 1.0,
    "frontal_area": 0.02,
    "speed": 0.2,
    "rolling_coefficient": 0.05,
    "transverse_coefficient": 0.5,
    "contact_length": 0.2,
}
N_HOW = "(G − F_w) cos γ / 2 = (51.404 − 18.6054)·cos(0) / 2"
HOW = {
    "F_w": "ρ g V = 998.2·9.81·0.0019 (ρ from fluid 'water')",
    "F_D": "½ ρ C_d A v² = 0.5·998.2·1·0.02·0.2² (ρ from fluid 'water')",
    "W_t1": f"f N = 0.05·16.3993, N = {N_HOW}",
    "W_t2": f"f N = 0.05·16.3993, N = {N_HOW}",
    "M_p": f"μ_t W L / 4 = 0.5·32.7986·0.2 / 4, W = 2N, N = {N_HOW}",
}
FORCES = ("F_w", "F_D", "W_t1", "W_t2", "M_p")


def _env(client, environment: dict, params: dict | None = None, **query):
    body = {"environment": environment}
    if params is not None:
        body["params"] = params
    return client.post("/api/tracked/environment", json=body, params=query or None)


# ------------------------------------------------------------------- POST /environment
def test_environment_closed_forms_and_provenance(client):
    r = _env(client, WATER)
    assert r.status_code == 200, r.text
    out = r.json()
    assert set(out) == {"params", "forces", "how"}
    expected = {"F_w": F_W, "F_D": F_D, "W_t1": W_T, "W_t2": W_T, "M_p": M_P}
    assert out["forces"] == pytest.approx(expected, rel=1e-12)
    assert out["forces"]["F_w"] == pytest.approx(18.6054498, rel=1e-9)
    assert out["forces"]["F_D"] == pytest.approx(0.39928, rel=1e-12)
    assert out["how"] == HOW
    # the params carry the forces; the rest is the paper-section-8 preset
    assert {k: out["params"][k] for k in FORCES} == out["forces"]
    assert out["params"]["G"] == G and out["params"]["H"] == H and out["params"]["P_u"] == PU


def test_environment_on_a_slope_and_gross_load(client):
    gamma = 0.3
    env = {"fluid": "water", "rolling_coefficient": 0.05, "transverse_coefficient": 0.5}
    env["contact_length"] = 0.2
    out = _env(client, env, {"gamma": gamma}).json()
    n = (G - F_W) * math.cos(gamma) / 2
    assert out["forces"]["W_t1"] == pytest.approx(0.05 * n, rel=1e-12)
    assert out["forces"]["M_p"] == pytest.approx(0.5 * 2 * n * 0.2 / 4, rel=1e-12)
    assert "cos(0.3)" in out["how"]["W_t1"]
    assert out["params"]["gamma"] == gamma
    gross = _env(client, {**env, "normal_load": "gross"}, {"gamma": gamma}).json()
    assert gross["forces"]["W_t2"] == pytest.approx(0.05 * G * math.cos(gamma) / 2, rel=1e-12)
    assert gross["how"]["W_t2"].endswith("N = G cos γ / 2 = 51.404·cos(0.3) / 2")


def test_an_explicit_number_wins(client):
    env = {**WATER, "F_w": 5.0, "M_p": 0.25, "density": 1000.0}
    out = _env(client, env).json()
    assert out["forces"]["F_w"] == 5.0 and out["how"]["F_w"] == "given"
    assert out["forces"]["M_p"] == 0.25 and out["how"]["M_p"] == "given"
    # the given F_w relieves the tracks; the density wins over the preset's
    assert out["forces"]["W_t1"] == pytest.approx(0.05 * (G - 5.0) / 2, rel=1e-12)
    assert out["forces"]["F_D"] == pytest.approx(0.5 * 1000 * 0.02 * 0.04, rel=1e-12)
    assert out["how"]["F_D"].endswith("(ρ from density)")
    # the paper's F_w = 18.639 N is 1000 kg/m³ · 9.81 · 0.0019 m³
    paper = _env(client, {"density": 1000.0}).json()
    assert paper["forces"]["F_w"] == pytest.approx(18.639, rel=1e-12)


def test_incomplete_inputs_keep_the_params_forces(client):
    params = {"F_w": 3.0, "F_D": 0.7, "W_t1": 0.1, "W_t2": 0.2, "M_p": 0.05}
    out = _env(client, {"drag_coefficient": 1.0}, params).json()
    assert out["forces"] == params
    assert out["how"] == {
        "F_w": "kept from params (no fluid or density)",
        "F_D": "kept from params (no fluid or density, frontal_area, speed)",
        "W_t1": "kept from params (no rolling_coefficient)",
        "W_t2": "kept from params (no rolling_coefficient)",
        "M_p": "kept from params (no transverse_coefficient, contact_length)",
    }


def test_a_floating_robot_has_no_normal_load(client):
    out = _env(
        client, {"fluid": "seawater", "displaced_volume": 0.01, "rolling_coefficient": 1}
    ).json()
    assert out["forces"]["F_w"] == pytest.approx(1025 * 9.81 * 0.01, rel=1e-12)  # 100.6 N > G
    assert out["forces"]["W_t1"] == 0.0
    assert "the robot floats, normal load clamped to 0" in out["how"]["W_t1"]


def test_environment_csv(client):
    as_json = _env(client, WATER).json()
    r = _env(client, WATER, format="csv")
    assert r.status_code == 200 and r.headers["content-type"] == "text/csv; charset=utf-8"
    assert r.headers["content-disposition"] == 'attachment; filename="environment.csv"'
    header, *rows = list(csv.reader(io.StringIO(r.text)))
    assert header == ["quantity", "value"]
    got = {q: float(v) for q, v in rows}
    expected = {f"forces.{k}": v for k, v in as_json["forces"].items()}
    expected |= {f"params.{k}": v for k, v in as_json["params"].items()}
    assert got == expected
    assert json.loads(r.headers["x-studio-warnings"]) == [f"{k}: {v}" for k, v in HOW.items()]


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"environment": {"density": -1}}, ["body", "environment", "density"]),
        ({"environment": {"density": 0}}, ["body", "environment", "density"]),
        ({"environment": {"fluid": "mud"}}, ["body", "environment", "fluid"]),
        ({"environment": {"speed": "fast"}}, ["body", "environment", "speed"]),
        ({"environment": {"g": 1e308}}, ["body", "environment", "g"]),
        ({"environment": {"normal_load": "half"}}, ["body", "environment", "normal_load"]),
        ({"environment": {"viscosity": 1e-3}}, ["body", "environment", "viscosity"]),
        ({"environment": {"F_D": -0.1}}, ["body", "environment", "F_D"]),
        ({"environment": []}, ["body", "environment"]),
        ({}, ["body", "environment"]),
        ({"environment": {}, "params": {"G": -1}}, ["body", "params", "G"]),
        # a computed force beyond the parameters' bound (1e8 N) names the force
        (
            {"environment": {"density": 25000, "g": 100, "displaced_volume": 100}},
            ["body", "environment", "F_w"],
        ),
        (
            {
                "environment": {
                    "density": 25000,
                    "drag_coefficient": 100,
                    "frontal_area": 100,
                    "speed": 100,
                }
            },
            ["body", "environment", "F_D"],
        ),
    ],
)
def test_environment_bad_input(client, body, loc):
    r = client.post("/api/tracked/environment", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r) == loc


def test_environment_non_finite_is_a_422(client):
    raw = b'{"environment": {"speed": NaN}}'
    r = client.post(
        "/api/tracked/environment", content=raw, headers={"content-type": "application/json"}
    )
    assert r.status_code == 422 and field_of(r) == ["body", "environment", "speed"]


def test_openapi_documents_the_route(client):
    op = client.app.openapi()["paths"]["/api/tracked/environment"]["post"]
    assert "F_w = ρ g V" in op["description"] and "M_p = μ_t W L / 4" in op["description"]
    assert "text/csv" in op["responses"]["200"]["content"]


# ------------------------------------------------------------------- POST /torques
def _torques(client, **body):
    r = client.post("/api/tracked/torques", json=body)
    assert r.status_code == 200, r.text
    return r.json()


def test_torques_without_environment_keep_their_shape(client):
    out = _torques(client, alpha_dot=[10, 10], alpha_ddot=[0, 0])
    assert set(out) == {"M_n", "mass_matrix", "velocity_terms", "generalized_forces"}


def test_torques_straight_run_add_drag_and_rolling_resistance(client):
    # Straight at α̇ = 10 rad/s, γ = 0: V > 0, β̇ = 0 (M_p idle), F_w acts through sin γ = 0;
    # θ_i changes by −(½ r(1−s) F_D + r(1−s) W_t).
    base = _torques(client, alpha_dot=[10, 10], alpha_ddot=[0, 0])
    env = {"fluid": "water", "drag_coefficient": 1.0, "frontal_area": 0.02, "speed": 0.2}
    env["rolling_coefficient"] = 0.05
    out = _torques(client, alpha_dot=[10, 10], alpha_ddot=[0, 0], environment=env)
    delta = -(0.5 * RS * F_D + RS * W_T)
    for i in range(2):
        got = out["generalized_forces"][i] - base["generalized_forces"][i]
        assert got == pytest.approx(delta, rel=1e-10)
        assert out["M_n"][i] == pytest.approx(0.5 * PU * RS - delta, rel=1e-12)
    assert out["mass_matrix"] == base["mass_matrix"]
    used = out["environment"]
    assert used["forces"] == pytest.approx(
        {"F_w": F_W, "F_D": F_D, "W_t1": W_T, "W_t2": W_T, "M_p": 0.0}, rel=1e-12
    )
    assert used["how"]["F_D"] == HOW["F_D"] and used["how"]["W_t1"] == HOW["W_t1"]
    assert used["how"]["M_p"] == "kept from params (no transverse_coefficient, contact_length)"


def test_torques_turn_in_place_add_rolling_and_transverse_resistance(client):
    # Turn in place, α̇ = (−4, 4): V = 0 (F_D idle), sgn α̇ = (−1, 1), β̇ > 0, so
    # Δθ = (+W_t r(1−s) + M_p r(1−s)/H, −W_t r(1−s) − M_p r(1−s)/H).
    base = _torques(client, alpha_dot=[-4, 4], alpha_ddot=[0, 0])
    out = _torques(client, alpha_dot=[-4, 4], alpha_ddot=[0, 0], environment=WATER)
    d = W_T * RS + M_P * RS / H
    assert out["generalized_forces"][0] - base["generalized_forces"][0] == pytest.approx(d)
    assert out["generalized_forces"][1] - base["generalized_forces"][1] == pytest.approx(-d)
    assert out["environment"]["how"] == HOW


@pytest.mark.parametrize("variant", ["consistent", "published"])
def test_torques_with_environment_equal_the_forces_given_in_params(client, variant):
    # Independent check: the same forces given directly as params give the same answer.
    state = {"variant": variant, "alpha_dot": [3, 5], "alpha_ddot": [0.5, -1], "beta": 0.4}
    state["gamma"] = 0.2
    params = {"H": 0.14, "G": 60.0}
    out = _torques(client, **state, params=params, environment=WATER)
    forces = out.pop("environment")["forces"]
    # the normal load is taken at the request's γ
    n = (60.0 - F_W) * math.cos(0.2) / 2
    assert forces["W_t1"] == pytest.approx(0.05 * n, rel=1e-12)
    direct = _torques(client, **state, params={**params, **forces})
    assert out == direct


def test_torques_csv_with_environment(client):
    body = {"alpha_dot": [10, 10], "alpha_ddot": [0, 0], "environment": WATER}
    as_json = client.post("/api/tracked/torques", json=body).json()
    r = client.post("/api/tracked/torques", json=body, params={"format": "csv"})
    assert r.status_code == 200, r.text
    _, *rows = list(csv.reader(io.StringIO(r.text)))
    got = dict(rows)
    for k, v in as_json["environment"]["forces"].items():
        assert float(got[f"environment.forces.{k}"]) == v
    assert float(got["M_n[0]"]) == as_json["M_n"][0]
    assert not any(q.startswith("environment.how") for q in got)
    assert json.loads(r.headers["x-studio-warnings"]) == [f"{k}: {v}" for k, v in HOW.items()]
    plain = client.post(
        "/api/tracked/torques",
        json={"alpha_dot": [1, 1], "alpha_ddot": [0, 0]},
        params={"format": "csv"},
    )
    assert "environment" not in plain.text and json.loads(plain.headers["x-studio-warnings"]) == []


@pytest.mark.parametrize(
    ("environment", "loc"),
    [
        ({"rolling_coefficient": -1}, ["body", "environment", "rolling_coefficient"]),
        ({"fluid": "honey"}, ["body", "environment", "fluid"]),
        (
            {"density": 25000, "g": 100, "displaced_volume": 100},
            ["body", "environment", "F_w"],
        ),
    ],
)
def test_torques_bad_environment(client, environment, loc):
    body = {"alpha_dot": [1, 1], "alpha_ddot": [0, 0], "environment": environment}
    r = client.post("/api/tracked/torques", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r) == loc


# ------------------------------------------------------------------- POST /simulate
def _simulate(client, **body):
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 200, r.text
    return r.json()


def test_simulate_without_environment_keeps_its_shape(client):
    out = _simulate(client, torques=[0.2, 0.2], t_end=0.1, dt=0.05)
    assert "environment" not in out and "warnings" in out


def test_simulate_with_environment_equals_the_forces_given_in_params(client):
    run = {"torques": [0.25, "0.3+0.1*SIN(time)"], "t_end": 0.5, "dt": 0.05}
    run["initial"] = {"alpha_dot1": 2.0, "alpha_dot2": 1.0}
    out = _simulate(client, **run, environment=WATER)
    used = out.pop("environment")
    assert used["how"] == HOW
    direct = _simulate(client, **run, params=used["forces"])
    assert out == direct
    dry = _simulate(client, **run)
    assert dry["V_C"][-1] > out["V_C"][-1]  # the resistances slow the robot down


def test_simulate_steady_speed_under_the_resisted_torque(client):
    # At α̇ = 10 rad/s straight ahead, M_n = ½ r(1−s) (P_u + F_D) + r(1−s) W_t holds the speed
    # (forward dynamics' tanh(u/ε) signs are 1 to machine precision at these rates).
    m = 0.5 * RS * (PU + F_D) + RS * W_T
    env = {k: v for k, v in WATER.items() if k not in ("transverse_coefficient", "contact_length")}
    body = {"torques": [m, m], "t_end": 1.0, "dt": 0.1, "environment": env}
    body["initial"] = {"alpha_dot1": 10, "alpha_dot2": 10}
    out = _simulate(client, **body)
    assert out["alpha_dot1"] == pytest.approx([10.0] * 11, rel=1e-9)
    assert out["V_C"][-1] == pytest.approx(RS * 10, rel=1e-9)


def test_simulate_csv_carries_the_provenance(client):
    body = {"torques": [0.2, 0.2], "t_end": 0.2, "dt": 0.05, "environment": WATER}
    as_json = _simulate(client, **body)
    r = client.post("/api/tracked/simulate", json=body, params={"format": "csv"})
    assert r.status_code == 200, r.text
    header, *rows = list(csv.reader(io.StringIO(r.text)))
    numeric = [k for k, v in as_json.items() if isinstance(v, list) and k != "warnings"]
    assert header == numeric
    for j, name in enumerate(header):
        assert [float(row[j]) for row in rows] == as_json[name]
    texts = json.loads(r.headers["x-studio-warnings"])
    assert texts == as_json["warnings"] + [f"{k}: {v}" for k, v in HOW.items()]


def test_simulate_bad_environment(client):
    body = {"torques": [0.2, 0.2], "t_end": 0.1, "environment": {"speed": -1}}
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 422 and field_of(r) == ["body", "environment", "speed"]
    body["environment"] = {"density": 25000, "g": 100, "displaced_volume": 100}
    r = client.post("/api/tracked/simulate", json=body)
    assert r.status_code == 422 and field_of(r) == ["body", "environment", "F_w"]
