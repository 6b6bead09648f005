"""HTTP tests of fit / autofit / envelope / elbow against hand geometry and the paper's figures."""

import math

import pytest

from tests.api.conftest import field_of

PIPE_250 = {"shape": "circular", "diameter": 0.25, "orientation": "horizontal"}
TRACK_W = 0.050  # Inuktun Microtrac width


def test_envelope_matches_the_paper_where_geometry_allows(client):
    r = client.post("/api/tracked/envelope", json={})
    assert r.status_code == 200, r.text
    env = r.json()
    # Paper section 6: round pipes from Ø210 mm, parallel extension 230–270 mm, vertical to Ø270.
    assert env["round_min_diameter"] == pytest.approx(0.210, abs=0.003)
    lo, hi = env["parallel_extension_range"]
    assert lo == pytest.approx(0.230, abs=0.003) and hi == pytest.approx(0.270, abs=0.003)
    assert env["vertical_diameter_range"][1] == pytest.approx(0.270, abs=0.003)
    # A flat track pressing a round wall touches it with its edges: D = 2·√((E/2)² + (w/2)²).
    assert env["vertical_diameter_range"][0] == pytest.approx(
        2 * math.hypot(lo / 2, TRACK_W / 2), abs=5e-4
    )
    assert env["paper"]["round_min_diameter"] == 0.21


def test_autofit_then_fit(client):
    r = client.post("/api/tracked/autofit", json={"pipe": PIPE_250})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["fits"] and out["joints"]
    check = client.post("/api/tracked/fit", json={"pipe": PIPE_250, "joints": out["joints"]}).json()
    assert check["fits"]
    for track in check["tracks"]:
        assert abs(track["gap"]) <= 1e-3 and abs(track["angle_error"]) <= math.radians(1)
    assert check["min_clearance"] == min(v["clearance"] for v in check["verdicts"])


def test_vertical_pipe_presses_opposite_walls(client):
    pipe = {"shape": "circular", "diameter": 0.25, "orientation": "vertical"}
    out = client.post("/api/tracked/autofit", json={"pipe": pipe}).json()
    assert out["fits"], out
    walls = {t["wall"] for t in out["tracks"]}
    assert len(walls) == 2
    # Running surfaces 2·√(R² − (w/2)²) apart when both tracks press the wall with their edges.
    assert out["stance"] == pytest.approx(2 * math.sqrt(0.125**2 - (TRACK_W / 2) ** 2), abs=1e-6)


def test_too_small_pipe_has_no_fit(client):
    out = client.post(
        "/api/tracked/autofit", json={"pipe": {"shape": "circular", "diameter": 0.15}}
    ).json()
    assert not out["fits"] and out["joints"] is None and out["message"]


def test_elbow_monotonic_in_radius(client):
    results = [
        client.post("/api/tracked/elbow", json={"pipe": PIPE_250, "bend_radius": rb}).json()
        for rb in (0.14, 0.3, 0.6)
    ]
    passes = [r["passes"] for r in results]
    assert passes == sorted(passes)  # False… then True…, never True then False
    assert results[-1]["min_bend_radius"] >= 0.125  # a bend cannot be sharper than the half bore


@pytest.mark.parametrize(
    ("path", "body", "loc"),
    [
        ("fit", {"pipe": {"shape": "circular", "diameter": 0.05}}, ["body", "pipe", "diameter"]),
        ("fit", {"pipe": {"shape": "circular", "diameter": -1}}, ["body", "pipe", "diameter"]),
        ("fit", {"pipe": {"shape": "rectangular", "width": 0.25}}, ["body", "pipe", "height"]),
        ("fit", {"pipe": PIPE_250, "joints": {"left_arm": 9.0}}, ["body", "joints", "left_arm"]),
        (
            "fit",
            {"pipe": PIPE_250, "mechanism": {"track_width": 0}},
            ["body", "mechanism", "track_width"],
        ),
        (
            "autofit",
            {"pipe": {**PIPE_250, "orientation": "sideways"}},
            ["body", "pipe", "orientation"],
        ),
        ("elbow", {"pipe": PIPE_250, "bend_radius": 0.1}, ["body", "bend_radius"]),
        ("elbow", {"pipe": PIPE_250, "bend_radius": 0.5, "plane": "diagonal"}, ["body", "plane"]),
    ],
)
def test_bad_input_422(client, path, body, loc):
    r = client.post(f"/api/tracked/{path}", json=body)
    assert r.status_code == 422, r.text
    assert field_of(r)[: len(loc)] == loc


def test_nan_joint_422(client):
    r = client.post(
        "/api/tracked/fit",
        content='{"pipe": {"shape": "circular", "diameter": 0.25}, "joints": {"left_arm": NaN}}',
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 422 and field_of(r)[:3] == ["body", "joints", "left_arm"]
