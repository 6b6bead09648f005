"""Environment forces: buoyancy, drag, rolling and skid-steer resistance (hand values)."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from app.core.tracked.environment import (
    FLUIDS,
    Environment,
    Fluid,
    apply_environment,
    normal_load_per_track,
)
from app.core.tracked.params import TrackedParams

P = TrackedParams()  # section 8: G = 51.404 N, F_w = 18.639 N, gamma = 0


def test_fluid_presets():
    assert set(FLUIDS) >= {"air", "water", "sewage", "oil"}
    for name, fluid in FLUIDS.items():
        assert isinstance(fluid, Fluid)
        assert fluid.name == name
        assert fluid.description
    assert FLUIDS["water"].density == pytest.approx(998.2)
    assert FLUIDS["air"].density == pytest.approx(101325 / (287.05 * 293.15), rel=1e-3)
    assert FLUIDS["oil"].density == pytest.approx(1000 * 141.5 / (131.5 + 35), rel=1e-3)
    assert 1000 <= FLUIDS["sewage"].density <= 1050


def test_empty_environment_changes_nothing():
    new, how = apply_environment(P, Environment())
    assert new == P
    assert set(how) == {"F_w", "F_D", "W_t1", "W_t2", "M_p"}
    assert all(v.startswith("kept from params") for v in how.values())


def test_buoyancy_from_fluid_and_volume():
    new, how = apply_environment(P, Environment(fluid="water", displaced_volume=0.0019))
    assert new.F_w == pytest.approx(998.2 * 9.81 * 0.0019)
    assert "ρ g V" in how["F_w"] and "998.2" in how["F_w"] and "0.0019" in how["F_w"]
    # The paper's 18.639 N is 1000 kg/m³ water with the default (implied) volume.
    new, _ = apply_environment(P, Environment(density=1000.0))
    assert new.F_w == pytest.approx(18.639)


def test_density_override_beats_fluid_and_explicit_force_beats_all():
    new, how = apply_environment(P, Environment(fluid="oil", density=900.0, displaced_volume=0.002))
    assert new.F_w == pytest.approx(900.0 * 9.81 * 0.002)
    assert "density" in how["F_w"]
    new, how = apply_environment(P, Environment(fluid="water", F_w=3.5))
    assert new.F_w == 3.5
    assert how["F_w"] == "given"


def test_air_buoyancy_is_small():
    new, _ = apply_environment(P, Environment(fluid="air"))
    assert new.F_w == pytest.approx(1.204 * 9.81 * 0.0019)
    assert new.F_w < 0.03


def test_drag():
    env = Environment(fluid="water", drag_coefficient=1.1, frontal_area=0.003, speed=0.1)
    new, how = apply_environment(P, env)
    assert new.F_D == pytest.approx(0.5 * 998.2 * 1.1 * 0.003 * 0.01)
    assert how["F_D"].startswith("½ ρ C_d A v²")
    # a missing input keeps the parameter and says which input is missing
    new, how = apply_environment(P, Environment(fluid="water", drag_coefficient=1.1, speed=0.1))
    assert new.F_D == P.F_D
    assert "frontal_area" in how["F_D"]
    new, how = apply_environment(P, Environment(drag_coefficient=1.1, frontal_area=0.003, F_D=2.0))
    assert new.F_D == 2.0 and how["F_D"] == "given"


def test_rolling_resistance_net_and_gross():
    f = 0.05
    new, how = apply_environment(P, Environment(fluid="water", rolling_coefficient=f))
    F_w = 998.2 * 9.81 * 0.0019
    N = (51.404 - F_w) / 2  # horizontal robot: each track carries half of G − F_w
    assert new.W_t1 == pytest.approx(f * N)
    assert new.W_t2 == pytest.approx(f * N)
    assert "f N" in how["W_t1"]
    new, _ = apply_environment(
        P, Environment(fluid="water", rolling_coefficient=f, normal_load="gross")
    )
    assert new.W_t1 == pytest.approx(f * 51.404 / 2)
    # explicit per-track values win
    new, how = apply_environment(P, Environment(rolling_coefficient=f, W_t2=1.25))
    assert new.W_t2 == 1.25 and how["W_t2"] == "given"
    assert new.W_t1 == pytest.approx(f * (51.404 - 18.639) / 2)  # F_w kept from params


def test_normal_load_on_a_slope_and_floating_robot():
    gamma = 0.3
    p = P.model_copy(update={"gamma": gamma})
    new, _ = apply_environment(p, Environment(rolling_coefficient=0.1, F_w=10.0))
    assert new.W_t1 == pytest.approx(0.1 * (51.404 - 10.0) * math.cos(gamma) / 2)
    # the slope of a state instead of the params' own (which they keep)
    at, _ = apply_environment(P, Environment(rolling_coefficient=0.1, F_w=10.0), gamma=gamma)
    assert at.W_t1 == pytest.approx(0.1 * (51.404 - 10.0) * math.cos(gamma) / 2)
    assert at.gamma == P.gamma == 0.0
    N, how = normal_load_per_track(10.0, 12.0, 0.0, "net")
    assert N == 0.0 and "floats" in how
    N, _ = normal_load_per_track(10.0, 12.0, 0.0, "gross")
    assert N == pytest.approx(5.0)


def test_transverse_resistance_moment():
    # Wong: M_r = μ_t W L / 4 for uniform pressure on two tracks of contact length L.
    mu, L = 0.5, 0.17
    new, how = apply_environment(
        P, Environment(transverse_coefficient=mu, contact_length=L, normal_load="gross")
    )
    assert new.M_p == pytest.approx(mu * 51.404 * L / 4)
    assert "μ_t W L / 4" in how["M_p"]
    new, _ = apply_environment(P, Environment(transverse_coefficient=mu, contact_length=L))
    assert new.M_p == pytest.approx(mu * (51.404 - 18.639) * L / 4)
    new, how = apply_environment(P, Environment(transverse_coefficient=mu))
    assert new.M_p == P.M_p and "contact_length" in how["M_p"]
    new, how = apply_environment(
        P, Environment(transverse_coefficient=mu, contact_length=L, M_p=0.2)
    )
    assert new.M_p == 0.2 and how["M_p"] == "given"


def test_result_is_validated_params_and_input_untouched():
    new, _ = apply_environment(P, Environment(fluid="sewage", rolling_coefficient=0.1))
    assert isinstance(new, TrackedParams)
    assert P.W_t1 == 0.0  # frozen input unchanged
    assert new.r == P.r and new.G == P.G


@pytest.mark.parametrize(
    "kwargs",
    [
        {"fluid": "mercury"},
        {"density": -1.0},
        {"density": 0.0},
        {"density": float("nan")},
        {"displaced_volume": -0.001},
        {"speed": float("inf")},
        {"rolling_coefficient": -0.1},
        {"contact_length": 0.0},
        {"F_D": -1.0},
        {"normal_load": "half"},
        {"colour": "blue"},
    ],
)
def test_environment_rejects_bad_input(kwargs):
    with pytest.raises(ValidationError):
        Environment(**kwargs)


def test_schema_has_description_and_unit_everywhere():
    schema = Environment.model_json_schema()
    for name, prop in schema["properties"].items():
        assert prop.get("description"), name
        assert "unit" in prop, name
    assert schema["properties"]["density"]["unit"] == "kg/m³"
    assert schema["properties"]["M_p"]["unit"] == "N·m"


def test_merged_replaces_the_given_entries_and_a_new_fluid_drops_the_old_density():
    stored = Environment(fluid="water", density=1100.0, rolling_coefficient=0.05)
    faster = Environment.merged(stored, {"speed": 0.4})
    assert (faster.fluid, faster.density, faster.speed) == ("water", 1100.0, 0.4)
    assert faster.rolling_coefficient == 0.05
    oil = Environment.merged(stored, {"fluid": "oil"})
    assert oil.density is None and oil.resolved_density() == 850.0  # the preset's, not 1100
    both = Environment.merged(stored, {"fluid": "oil", "density": 900.0})
    assert both.resolved_density() == 900.0
    assert Environment.merged(None, {"fluid": "air"}) == Environment(fluid="air")
    with pytest.raises(ValidationError):
        Environment.merged(stored, {"displaced_volume": -1.0})
