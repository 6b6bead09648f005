"""HTTP tests of the rolling endpoints, against closed forms worked by hand.

Test robot: shell R1 = 0.1 m, R2 = 0.097 m, M_ball = 0.5 kg; four leg masses of 0.1 kg at
(0.03, y, −0.04) m, y = ±0.02, ±0.04: M = 0.4 kg, mass centre (0.03, 0, −0.04), r = 0.05 m,
θ_mc = atan2(0.03, 0.04) (sin 0.6, cos 0.8).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.rolling.trajectories import PAPER_SQUARE_MOTORS
from tests.api.conftest import field_of

G = 9.81
R1, R2, MS, M, r = 0.1, 0.097, 0.5, 0.4, 0.05
YS = (0.02, -0.02, 0.04, -0.04)
DESIGN = {
    "shell": {"R1": R1, "R2": R2, "M_ball": MS},
    "leg_masses": [{"mass": 0.1, "position": [0.03, y, -0.04]} for y in YS],
}
I_BALL = 0.4 * MS * (R1**5 - R2**5) / (R1**3 - R2**3)  # eq. 28


def _post(client, url, body):
    res = client.post(url, json=body)
    assert res.status_code == 200, res.text
    return res.json()


# -------------------------------------------------------------------- analyze
def test_analyze_rigorous_by_hand(client):
    out = _post(client, "/api/rolling/sqr/analyze", {"design": DESIGN})
    I = I_BALL + (MS + M) * R1**2 - M * r * R1 * 0.8  # noqa: E741
    assert out["I_ball"] == pytest.approx(I_BALL, rel=1e-12)
    assert out["I_legs"] == pytest.approx(M * r**2, rel=1e-12)
    assert out["I"] == pytest.approx(I, rel=1e-12)
    assert out["M_mc"] == pytest.approx(M)
    assert out["r_mc"] == pytest.approx(r, rel=1e-12)
    assert out["theta_mc"] == pytest.approx(math.atan2(3, 4), rel=1e-12)
    assert out["phi_ddot"] == pytest.approx(M * G * r * 0.6 / I, rel=1e-12)
    assert out["max_slope"] == pytest.approx(math.asin(M * r / ((M + MS) * R1)), rel=1e-12)


def test_analyze_paper_by_hand(client):
    out = _post(client, "/api/rolling/sqr/analyze", {"design": DESIGN, "model": "paper"})
    I_in = 0.1 * sum(0.03**2 + y**2 + 0.04**2 for y in YS)  # eq. 29 with 3-D distances
    assert out["I_legs"] == pytest.approx(I_in, rel=1e-12)
    assert out["I"] == pytest.approx(I_BALL + I_in, rel=1e-12)  # eq. 32
    assert out["phi_ddot"] == pytest.approx(r * M * G * 0.6 / (I_BALL + I_in), rel=1e-12)  # eq. 33
    assert out["max_slope"] == pytest.approx(math.asin(r / R1), rel=1e-12)  # eq. 39 read r_mc


def test_analyze_incline_and_friction_by_hand(client):
    g, Tc, gv, w = 0.05, 0.002, 0.01, 1.0
    body = {"design": DESIGN, "gamma": g, "T_c": Tc, "gamma_v": gv, "omega": w}
    out = _post(client, "/api/rolling/sqr/analyze", body)
    th = math.atan2(3, 4)
    num = M * G * r * 0.6 - (MS + M) * G * R1 * math.sin(g) - Tc - gv * w
    den = I_BALL + (MS + M) * R1**2 - M * r * R1 * math.cos(th - g)
    assert out["phi_ddot"] == pytest.approx(num / den, rel=1e-12)
    assert out["max_slope"] == pytest.approx(
        math.asin((M * G * r - Tc - gv * w) / ((M + MS) * G * R1)), rel=1e-12
    )


def test_analyze_without_design_uses_sqr_default(client):
    out = _post(client, "/api/rolling/sqr/analyze", {})
    # sqr-default: R1 = 0.12, R2 = 0.117, M_ball = 0.6; four legs of 0.15 kg
    assert out["I_ball"] == pytest.approx(0.4 * 0.6 * (0.12**5 - 0.117**5) / (0.12**3 - 0.117**3))
    assert out["M_mc"] == pytest.approx(0.6)
    proto = _post(client, "/api/rolling/sqr/analyze", {"preset": "sqr-prototype"})
    assert proto["M_mc"] == pytest.approx(4 * (0.01 + 0.08))


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"design": {"shell": {"R1": 0.1, "R2": 0.12}}}, ["body", "design", "shell", "R2"]),
        ({"design": {"shell": {"R1": 0.05}}}, ["body", "design", "shell", "R2"]),  # default R2
        ({"design": {"shell": {"M_ball": -1}}}, ["body", "design", "shell", "M_ball"]),
        (
            {"design": {"legs": [{"m1": -0.1}, {}, {}, {}]}},
            ["body", "design", "legs", 0, "m1"],
        ),
        (
            {"design": {"shell": {"R1": 0.05, "R2": 0.045}}},  # default legs stick out
            ["body", "design", "legs", 0],
        ),
        (
            {"design": {**DESIGN, "leg_masses": [{"mass": 0.1, "position": [0, 0, -0.2]}] * 4}},
            ["body", "design", "leg_masses", 0, "position"],
        ),
        ({"design": {"state": "open"}}, ["body", "design", "state"]),
        ({"model": "exact"}, ["body", "model"]),
        ({"gamma": 2.0}, ["body", "gamma"]),
        ({"T_c": -1}, ["body", "T_c"]),
        ({"preset": "nope"}, ["body", "preset"]),
    ],
)
def test_analyze_bad_input_names_the_field(client, body, loc):
    res = client.post("/api/rolling/sqr/analyze", json=body)
    assert res.status_code == 422, res.text
    assert field_of(res) == loc


def test_analyze_nan_is_422(client):
    res = client.post(
        "/api/rolling/sqr/analyze",
        content='{"gamma": NaN}',
        headers={"content-type": "application/json"},
    )
    assert res.status_code == 422
    assert field_of(res) == ["body", "gamma"]


# ------------------------------------------------------------------- simulate
def test_simulate_constant_speed_rolls_at_omega_R1(client):
    body = {
        "design": DESIGN,
        "trajectory": {"kind": "constant", "omega": 1.5},
        "t_end": 15,
        "dt": 0.05,
        "gamma_v": 0.02,
    }
    out = _post(client, "/api/rolling/sqr/simulate", body)
    assert len(out["t"]) == 301 and out["t"][-1] == pytest.approx(15.0)
    assert out["speed"][-1] == pytest.approx(1.5 * R1, rel=1e-4)
    assert np.asarray(out["motor_torques"]).shape == (4, 301)
    # steady: the four motors together hold the friction torque γ_v ω
    assert sum(tq[-1] for tq in out["motor_torques"]) == pytest.approx(0.02 * 1.5, rel=1e-3)


def test_simulate_square_path(client):
    out = _post(client, "/api/rolling/sqr/simulate", {"trajectory": {"kind": "square"}, "dt": 0.1})
    t, h = np.asarray(out["t"]), np.asarray(out["heading"])
    assert t[-1] == pytest.approx(80.0)
    for k, ts in enumerate((19, 38, 57, 76)):
        before = (t > ts - 3) & (t < ts)
        assert np.degrees(np.mean(h[before])) == pytest.approx(90 * k, abs=2.0)
    v = math.sqrt(2) * 0.12  # sqr-default R1 = 0.12 m
    mid = (t > 12) & (t < 19)
    assert np.mean(np.asarray(out["speed"])[mid]) == pytest.approx(v, rel=5e-3)
    stray = [w for w in out["warnings"] if "trailing ')'" in w]
    assert len(stray) == 4
    same = _post(
        client,
        "/api/rolling/sqr/simulate",
        {"motors": list(PAPER_SQUARE_MOTORS), "t_end": 80, "dt": 0.1},
    )
    np.testing.assert_allclose(same["x"], out["x"], atol=1e-12)


def test_simulate_circle(client):
    body = {
        "trajectory": {"kind": "circle", "lam": math.radians(12.1)},
        "t_end": 30,
        "gamma_v": 0.03,
    }
    s = _post(client, "/api/rolling/sqr/simulate", body)["summary"]
    assert s["radius"] == pytest.approx(s["radius_kinematic"], rel=1e-4)
    assert s["radius_quasi_static"] == pytest.approx(0.12 / math.tan(math.radians(12.1)))


def test_the_request_is_the_designs_run_setup(client):
    """The request's fields are the design's RunSetup's; the older shape runs the same."""
    from app.core.rolling.design import RUN_DEFAULTS

    circle = {"lam": math.radians(12.1), "t_ramp": 0.5, "t_end": 4, "dt": 0.1}
    new = _post(client, "/api/rolling/sqr/simulate", {"kind": "circle", "drive": 1.5, **circle})
    old = _post(
        client,
        "/api/rolling/sqr/simulate",
        {"trajectory": {"kind": "circle", "omega": 1.5, **circle}},
    )
    assert new["x"] == old["x"] and new["kind"] == "circle"
    # an omitted t_end and dt are the kind's (the one default of every layer)
    out = _post(client, "/api/rolling/sqr/simulate", {"kind": "square"})
    assert out["t"][-1] == pytest.approx(RUN_DEFAULTS["square"].t_end)
    assert out["t"][1] == pytest.approx(RUN_DEFAULTS["square"].dt)
    words = _post(
        client,
        "/api/rolling/sqr/simulate",
        {"trajectory": {"kind": "constant", "omega": "fast"}, "t_end": 1},
    )
    assert words["summary"]["omega"] == 4.0


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"kind": "zigzag"}, ["body", "kind"]),
        ({"motors": ["1"] * 4, "trajectory": {"kind": "square"}}, ["body", "motors"]),
        # the older `motors` are the set-up's `functions`
        ({"motors": ["1", "1", "IF(time: 1, 2", "1"]}, ["body", "functions", 2]),
        ({"kind": "functions", "functions": ["1", "1", "IF(", "1"]}, ["body", "functions", 2]),
        ({"motors": ["1", "1", "1"]}, ["body", "functions", 3]),  # the fourth is missing
        ({"motors": ["1"] * 4, "t_end": 601}, ["body", "t_end"]),
        ({"motors": ["1"] * 4, "t_end": 500, "dt": 0.001}, ["body", "dt"]),
        ({"trajectory": {"kind": "circle", "lam": 2.0}}, ["body", "lam"]),
        ({"kind": "circle", "drive": 1e4}, ["body", "drive"]),
        (
            {"trajectory": {"kind": "square"}, "design": {"family": "cqr"}},
            ["body", "design", "family"],
        ),
    ],
)
def test_simulate_bad_input_names_the_field(client, body, loc):
    res = client.post("/api/rolling/sqr/simulate", json=body)
    assert res.status_code == 422, res.text
    assert field_of(res) == loc


def test_simulate_has_a_wall_clock_budget():
    settings = Settings(viewer_enabled=False, simulation_timeout_s=0.01)
    with TestClient(create_app(settings)) as c:
        res = c.post(
            "/api/rolling/sqr/simulate", json={"trajectory": {"kind": "square"}, "dt": 0.5}
        )
    assert res.status_code == 422
    assert res.json()["detail"][0]["type"] == "timeout"
    assert field_of(res) == ["body", "t_end"]


# ----------------------------------------------------------------- leg torque
def test_cqr_leg_torque_side_by_side_by_hand(client):
    st = dict(m=0.15, l=0.04, R=0.05, R1=0.12, phi=0.7, theta1=0.4, J=0.0)
    mv = dict(alpha_s=2.0, alpha_1=-3.0, omega_s=1.5, omega_1=2.5)
    out = _post(client, "/api/rolling/cqr/leg-torque", {**st, **mv})
    m, l, R, R1_, phi, th = (st[k] for k in ("m", "l", "R", "R1", "phi", "theta1"))  # noqa: E741
    a_s, a_1, w_s, w_1 = (mv[k] for k in ("alpha_s", "alpha_1", "omega_s", "omega_1"))
    vt = th + phi
    eq18 = (
        m
        * l
        * (
            a_s
            * (
                R1_ * math.sin(vt)
                - R * math.sin(phi) * math.sin(vt)
                - R * math.cos(phi) * math.cos(vt)
            )
            + a_1 * l
            + G * math.cos(vt)
            - w_s
            * w_1
            * (
                R1_ * math.cos(vt)
                - R * math.sin(phi) * math.cos(vt)
                + R * math.cos(phi) * math.sin(vt)
            )
        )
    )
    complete = (
        m
        * l
        * (
            l * (a_1 + a_s)
            - R1_ * a_s * math.sin(vt)
            + R * a_s * math.cos(th)
            + R * w_s**2 * math.sin(th)
            - G * math.cos(vt)
        )
    )
    assert out["eq18"] == pytest.approx(eq18, rel=1e-12)
    assert out["complete"] == pytest.approx(complete, rel=1e-12)
    # eq. 15 at β = 0 keeps the extra m l R ω_s ω_1 sin φ cos ϑ (docs, finding C1)
    extra = m * l * R * w_s * w_1 * math.sin(phi) * math.cos(vt)
    assert out["eq15"] - out["eq18"] == pytest.approx(extra, rel=1e-9)
    assert out["eq15_corrected"] == pytest.approx(eq18, rel=1e-12)


def test_cqr_leg_torque_defaults_to_the_cqr_preset(client):
    out = _post(client, "/api/rolling/cqr/leg-torque", {})
    p = out["params"]
    assert p["m"] == pytest.approx(0.15)
    assert p["R"] == pytest.approx(math.hypot(0.03, 0.02))  # hip (0.03, ·, −0.02)
    # at rest the complete torque is the static moment −m g l cos ϑ
    assert out["complete_point_mass"] == pytest.approx(
        -p["m"] * G * p["l"] * math.cos(p["phi"] + p["theta1"]), rel=1e-12
    )


# ----------------------------------------------------------------------- gait
def test_gait_is_statically_stable_in_both_states(client):
    for state in ("open", "closed"):
        out = _post(client, "/api/rolling/gait", {"state": state, "cycles": 1})
        margin = np.asarray(out["margin"])
        assert margin.min() > 0 and out["min_margin"] == pytest.approx(margin.min())
        assert np.asarray(out["feet"]).shape == (len(out["t"]), 4, 3)
        assert all(sum(s) >= 3 for s in out["stance"])
        assert out["mass"] == pytest.approx(1.2)


@pytest.mark.parametrize(
    ("body", "loc"),
    [
        ({"stride": 0.5}, ["body", "stride"]),
        ({"body_height": 0.5}, ["body", "body_height"]),
        ({"body_height": 0.05}, ["body", "body_height"]),
        ({"state": "ajar"}, ["body", "state"]),
        ({"design": DESIGN}, ["body", "design", "legs"]),
        ({"dt": 1e-5, "cycles": 50}, ["body", "dt"]),
    ],
)
def test_gait_bad_input_names_the_field(client, body, loc):
    res = client.post("/api/rolling/gait", json=body)
    assert res.status_code == 422, res.text
    assert field_of(res) == loc


# -------------------------------------------------------------------- presets
def test_presets_list_rolling_and_keep_tracked(client):
    out = client.get("/api/presets").json()
    assert "tracked" in out and out["tracked"]
    names = [p["name"] for p in out["rolling"]]
    assert {"sqr-default", "sqr-prototype", "cqr-default"} <= set(names)
    default = next(p for p in out["rolling"] if p["name"] == "sqr-default")
    assert default["design"]["shell"]["R1"] == pytest.approx(0.12)
    assert len(default["design"]["legs"]) == 4


@pytest.mark.parametrize("kind", [{}, [], 3])
def test_simulate_a_kind_that_is_not_a_word_is_422(client, kind):
    """The run kind's default duration is looked up only for a word (an object was a 500)."""
    res = client.post("/api/rolling/sqr/simulate", json={"kind": kind})
    assert res.status_code == 422, res.text
    assert field_of(res)[:2] == ["body", "kind"]
