"""Tests of the tracked-robot parameter model (paper section 8 data)."""

import math

import pytest
from pydantic import ValidationError

from app.core.tracked.params import (
    DEFAULT_PRESET,
    PRESET_DESCRIPTIONS,
    PRESETS,
    TrackedParams,
    get_preset,
)

SECTION_8 = {
    "r": 0.02794,
    "H": 0.12,
    "s1": 0.011,
    "s2": 0.011,
    "P_u": 10.0,
    "m": 1.1,
    "m_R": 3.04,
    "G": 51.404,
    "I_R": 0.0194,
    "I_Z": 0.000651,
    "I_X": 0.000059,
    "F_w": 18.639,
    "F_D": 0.0,
    "W_t1": 0.0,
    "W_t2": 0.0,
    "M_p": 0.0,
    "gamma": 0.0,
}
FIELDS = tuple(SECTION_8)
ALLOWED_UNITS = {"m", "kg", "N", "N·m", "kg·m²", "rad", "1"}


def test_defaults_are_section_8_numbers():
    p = TrackedParams()
    assert set(TrackedParams.model_fields) == set(FIELDS)
    for name, value in SECTION_8.items():
        assert getattr(p, name) == value, name
    assert get_preset("paper-section-8") == p
    assert DEFAULT_PRESET == "paper-section-8"


def test_gravity_force_is_weight_of_frame_and_both_tracks():
    # G = (m_R + 2 m) g: 5.24 kg * 9.81 m/s² = 51.4044 N, printed 51.404 N.  Section 2's
    # "total weight 5.14 kg" would give 50.42 N (2 % off), so the Simulink G is the weight
    # of frame + both 1.1 kg tracks of the section-8 test frame.
    p = TrackedParams()
    assert p.G == pytest.approx((p.m_R + 2 * p.m) * 9.81, rel=1e-3)
    assert abs(5.14 * 9.81 - p.G) / p.G > 0.01
    # the buoyant force corresponds to 1.9 kg of displaced water
    assert p.F_w == pytest.approx(1.9 * 9.81, rel=1e-9)


def test_field_metadata():
    for name, info in TrackedParams.model_fields.items():
        assert info.description, name
        extra = info.json_schema_extra
        assert isinstance(extra, dict) and extra["symbol"], name
        assert extra["unit"] in ALLOWED_UNITS, name
    units = {n: TrackedParams.model_fields[n].json_schema_extra["unit"] for n in FIELDS}
    assert units["r"] == units["H"] == "m"
    assert units["m"] == units["m_R"] == "kg"
    assert units["I_R"] == units["I_Z"] == units["I_X"] == "kg·m²"
    assert units["M_p"] == "N·m" and units["gamma"] == "rad" and units["s1"] == "1"
    assert units["G"] == units["P_u"] == units["F_w"] == units["W_t1"] == "N"


def _error_fields(exc: ValidationError) -> set:
    return {str(err["loc"][0]) for err in exc.errors() if err["loc"]}


@pytest.mark.parametrize("name", FIELDS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_rejected(name, bad):
    with pytest.raises(ValidationError) as exc:
        TrackedParams(**{name: bad})
    assert name in _error_fields(exc.value)


@pytest.mark.parametrize(
    ("name", "bad"),
    [
        ("r", 0.0),
        ("r", -0.01),
        ("H", 0.0),
        ("H", -1.0),
        ("s1", 1.0),
        ("s1", 1.5),
        ("s1", -0.01),
        ("s2", 1.0),
        ("m", 0.0),
        ("m", -1.1),
        ("m_R", 0.0),
        ("m_R", -3.0),
        ("G", -1.0),
        ("I_R", -1e-6),
        ("I_Z", -1e-6),
        ("I_X", -1e-6),
        ("F_D", -0.1),
        ("W_t1", -0.1),
        ("W_t2", -0.1),
        ("M_p", -0.1),
        ("gamma", math.pi / 2 + 1e-9),
        ("gamma", -math.pi / 2 - 1e-9),
        ("r", "abc"),
    ],
)
def test_out_of_bounds_rejected(name, bad):
    with pytest.raises(ValidationError) as exc:
        TrackedParams(**{name: bad})
    assert name in _error_fields(exc.value)


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("s1", 0.0),
        ("s2", 0.999),
        ("G", 0.0),
        ("I_R", 0.0),
        ("P_u", -5.0),
        ("F_w", -1.0),
        ("gamma", math.pi / 2),
        ("gamma", -math.pi / 2),
    ],
)
def test_boundary_values_accepted(name, value):
    assert getattr(TrackedParams(**{name: value}), name) == value


def test_unknown_field_rejected():
    with pytest.raises(ValidationError) as exc:
        TrackedParams(mass=1.0)
    assert "mass" in _error_fields(exc.value)


def test_frozen():
    p = TrackedParams()
    with pytest.raises(ValidationError):
        p.r = 0.03  # type: ignore[misc]


def test_json_round_trip():
    p = TrackedParams(W_t1=0.5, gamma=0.2)
    assert TrackedParams.model_validate_json(p.model_dump_json()) == p


def test_presets():
    assert DEFAULT_PRESET in PRESETS
    assert set(PRESET_DESCRIPTIONS) == set(PRESETS)
    assert all(PRESET_DESCRIPTIONS[n] for n in PRESETS)
    for name, preset in PRESETS.items():
        assert isinstance(preset, TrackedParams)
        assert get_preset(name) is preset
    dry = get_preset("paper-section-8-dry")
    assert dry.F_w == 0.0
    assert dry.model_dump() == TrackedParams().model_dump() | {"F_w": 0.0}


def test_unknown_preset_lists_known_names():
    with pytest.raises(KeyError) as exc:
        get_preset("nope")
    msg = str(exc.value)
    assert "nope" in msg
    for name in PRESETS:
        assert name in msg
