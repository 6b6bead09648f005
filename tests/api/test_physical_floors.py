"""Physical floors: a fraction, friction coefficient or motor torque too small to mean anything
is a 422 naming the field, and at the floor every output is a finite number."""

from __future__ import annotations

import csv
import io
import math

import pytest

from app.core.tracked.servos import MIN_RATED_FRACTION
from app.core.tracked.traction import MIN_MU, MIN_SPROCKET_TORQUE
from tests.api.conftest import field_of

PIPE = {"shape": "circular", "diameter": 0.2}
TINY = 5e-324  # the smallest float: once margin null / −inf / −2.5e306


def _numbers(value, path="") -> list[tuple[str, object]]:
    """Every leaf that is meant to be a number but is not a finite one (or is null)."""
    if isinstance(value, dict):
        return [bad for k, v in value.items() for bad in _numbers(v, f"{path}.{k}")]
    if isinstance(value, list):
        return [bad for i, v in enumerate(value) for bad in _numbers(v, f"{path}[{i}]")]
    if isinstance(value, float) and not (math.isfinite(value) and abs(value) < 1e12):
        return [(path, value)]
    return []


@pytest.mark.parametrize(
    ("url", "body", "field"),
    [
        ("/api/tracked/drive-torques", {"rated_fraction": TINY}, "rated_fraction"),
        ("/api/tracked/traction", {"pipe": PIPE, "rated_fraction": TINY}, "rated_fraction"),
        ("/api/tracked/traction", {"pipe": PIPE, "mu": TINY}, "mu"),
        ("/api/tracked/traction", {"pipe": PIPE, "mu": MIN_MU / 2}, "mu"),
        (
            "/api/tracked/traction",
            {"pipe": PIPE, "sprocket_torque_limit": TINY},
            "sprocket_torque_limit",
        ),
    ],
)
def test_below_the_floor_is_422_naming_the_field(client, url, body, field):
    r = client.post(url, json=body)
    assert r.status_code == 422, r.text
    assert field_of(r) == ["body", field]


def test_drive_margins_at_the_floor_are_finite(client):
    r = client.post("/api/tracked/drive-torques", json={"rated_fraction": MIN_RATED_FRACTION})
    assert r.status_code == 200, r.text
    body = r.json()
    assert _numbers(body) == []
    for d in body["drives"]:
        assert d["rated_torque"] == pytest.approx(MIN_RATED_FRACTION * d["stall_torque"])
        assert d["margin"] == pytest.approx(1 - d["peak_torque"] / d["rated_torque"])
    r = client.post(
        "/api/tracked/drive-torques?format=csv&table=drives",
        json={"rated_fraction": MIN_RATED_FRACTION},
    )
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert len(rows) == 6 and all(math.isfinite(float(row["margin"])) for row in rows)


def test_traction_at_the_floors_is_finite(client):
    body = {
        "pipe": PIPE,
        "mu": MIN_MU,
        "rated_fraction": MIN_RATED_FRACTION,
        "sprocket_torque_limit": MIN_SPROCKET_TORQUE,
    }
    r = client.post("/api/tracked/traction", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert _numbers(out) == []
    assert out["mu"] == MIN_MU and out["sprocket_torque_limit"] == MIN_SPROCKET_TORQUE


def test_a_design_cannot_store_a_fraction_below_the_floor(client):
    made = client.post("/api/designs", json={"name": "Floors", "family": "tracked"}).json()
    design = client.get(f"/api/designs/{made['id']}").json()
    design["tracked"]["drives"]["rated_fraction"] = TINY
    r = client.put(f"/api/designs/{made['id']}", json=design)
    assert r.status_code == 422, r.text
    assert field_of(r)[-1] == "rated_fraction"
