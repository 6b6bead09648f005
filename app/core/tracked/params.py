"""Parameter model and presets of the tracked in-pipe inspection robot.

Symbols follow the paper "Virtual prototyping, design and analysis of an in-pipe
inspection mobile robot" (sections 3, 4 and 8); see ``docs/derivations.md``.

The defaults are the data of the Matlab Simulink model of section 8.  Note that the
printed gravity force ``G = 51.404 N`` equals ``(m_R + 2 m) g`` with ``g = 9.81 m/s²``
(5.24 kg · 9.81 = 51.4044 N), i.e. it is the weight of the frame plus both track
modules, while section 2 quotes a total robot mass of 5.14 kg (frame 2.94 kg).  The
studio keeps the section-8 numbers because they are the ones used to validate
eq. 4.20.  Likewise ``F_w = 18.639 N = 1.9 kg · 9.81 m/s²`` is a buoyancy of
1.9 dm³ of water, although the section-8 experiment ran on a dry table.  Since the
paper has no potential energy in E, both G and F_w only act through ``sin γ`` in the
generalized forces (eq. 4.19), so at γ = 0 they do not influence the section-8
run at all.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from app.core.fields import si_field

__all__ = [
    "DEFAULT_PRESET",
    "PRESETS",
    "PRESET_DESCRIPTIONS",
    "SlopeForm",
    "TrackedParams",
    "Variant",
    "get_preset",
]

Variant = Literal["consistent", "published"]
"""Equations of motion: ``consistent`` (derived, ±H/2 track offsets, virtual-power
forces) or ``published`` (derived from the kinetic energy as printed in eqs 4.14–4.15
with offset H, and the generalized forces as printed in eq. 4.19)."""

SlopeForm = Literal["printed", "corrected"]
"""Slope kinematics: eq. 3.2 as printed (default) or motion on a plane inclined by γ
about the x axis (``corrected``)."""

_HALF_PI = math.pi / 2

# Bounds far beyond any in-pipe robot, small enough that the dynamics' products and squares
# stay finite (a sprocket of 1e308 m overflows the mass matrix).
MIN_LENGTH = 1e-4  # m
MAX_LENGTH = 100.0  # m
MAX_MASS = 1e6  # kg
MAX_INERTIA = 1e6  # kg·m²
MAX_FORCE = 1e8  # N (N·m for M_p)


Slope = Annotated[float, Field(ge=-_HALF_PI, le=_HALF_PI, allow_inf_nan=False)]
"""A slope angle γ (rad), wherever one is accepted: the params', a run's override, a state's."""


class TrackedParams(BaseModel):
    """Physical parameters of the two-track robot (paper sections 3, 4 and 8)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    r: float = si_field(
        0.02794,
        "Radius of the track drive sprockets.",
        "m",
        symbol="r",
        ge=MIN_LENGTH,
        le=MAX_LENGTH,
    )
    H: float = si_field(
        0.12,
        "Distance between the track centres (points F and G); each track centre is "
        "offset by H/2 from the frame point C (eqs 3.5-3.6).",
        "m",
        symbol="H",
        ge=MIN_LENGTH,
        le=MAX_LENGTH,
    )
    s1: float = si_field(
        0.011,
        "Slip of track/sprocket 1 (centre F at +H/2 on the lateral axis: the right track), eq. 3.3.",
        "1",
        symbol="s_1",
        ge=0,
        lt=1,
    )
    s2: float = si_field(
        0.011,
        "Slip of track/sprocket 2 (centre G at −H/2: the left track), eq. 3.3.",
        "1",
        symbol="s_2",
        ge=0,
        lt=1,
    )
    m: float = si_field(
        1.1,
        "Mass of one track drive module (sprocket, idlers, housing, track), eq. 4.11.",
        "kg",
        symbol="m",
        gt=0,
        le=MAX_MASS,
    )
    m_R: float = si_field(3.04, "Mass of the robot frame.", "kg", symbol="m_R", gt=0, le=MAX_MASS)
    G: float = si_field(
        51.404,
        "Gravity force (weight) of the whole robot, (m_R + 2m)·g; enters only through "
        "G·sin(γ) in the generalized forces (eq. 4.19).",
        "N",
        symbol="G",
        ge=0,
        le=MAX_FORCE,
    )
    I_R: float = si_field(
        0.0194,
        "Moment of inertia of the robot frame about the turning axis.",
        "kg·m²",
        symbol="I_R",
        ge=0,
        le=MAX_INERTIA,
    )
    I_Z: float = si_field(
        0.000651,
        "Reduced moment of inertia of one track module about the turning (z) axis, eq. 4.11.",
        "kg·m²",
        symbol="I_Z",
        ge=0,
        le=MAX_INERTIA,
    )
    I_X: float = si_field(
        0.000059,
        "Reduced moment of inertia of the rotating parts of one track module about the "
        "sprocket axis, eq. 4.11.",
        "kg·m²",
        symbol="I_X",
        ge=0,
        le=MAX_INERTIA,
    )
    P_u: float = si_field(
        10.0,
        "Pull force (e.g. of the cable/tether) opposing forward motion.",
        "N",
        symbol="P_u",
        ge=-MAX_FORCE,
        le=MAX_FORCE,
    )
    F_D: float = si_field(
        0.0, "Hydrodynamic resistance (drag) force.", "N", symbol="F_D", ge=0, le=MAX_FORCE
    )
    F_w: float = si_field(
        18.639,
        "Buoyant force; acts through F_w·sin(γ) (eq. 4.19). 18.639 N = 1.9 kg·9.81 m/s².",
        "N",
        symbol="F_w",
        ge=-MAX_FORCE,
        le=MAX_FORCE,
    )
    W_t1: float = si_field(
        0.0, "Rolling resistance force of track 1.", "N", symbol="W_{t1}", ge=0, le=MAX_FORCE
    )
    W_t2: float = si_field(
        0.0, "Rolling resistance force of track 2.", "N", symbol="W_{t2}", ge=0, le=MAX_FORCE
    )
    M_p: float = si_field(
        0.0,
        "Magnitude of the moment of transverse resistance (opposes the turning rate β̇).",
        "N·m",
        symbol="M_P",
        ge=0,
        le=MAX_FORCE,
    )
    gamma: float = si_field(
        0.0,
        "Angle of slope inclination (positive: climbing when moving along +y).",
        "rad",
        symbol="\\gamma",
        ge=-_HALF_PI,
        le=_HALF_PI,
    )


_SECTION_8 = TrackedParams()

PRESETS: dict[str, TrackedParams] = {
    "paper-section-8": _SECTION_8,
    "paper-section-8-dry": TrackedParams(**(_SECTION_8.model_dump() | {"F_w": 0.0})),
}

PRESET_DESCRIPTIONS: dict[str, str] = {
    "paper-section-8": (
        "Matlab Simulink data of paper section 8 (rectilinear run, γ = β = 0): "
        "r = 0.02794 m, H = 0.12 m, s1 = s2 = 0.011, P_u = 10 N, m = 1.1 kg, "
        "m_R = 3.04 kg, G = 51.404 N, I_R = 0.0194, I_Z = 0.000651, I_X = 0.000059 kg·m², "
        "F_w = 18.639 N; F_D, W_t1, W_t2 and M_p are not given and are set to 0."
    ),
    "paper-section-8-dry": (
        "Section-8 data without buoyancy (F_w = 0): the section-8 experiment ran on a dry "
        "pneumatic table, where no buoyant force acts; use this preset for slopes in air. "
        "(At γ = 0 it gives the same dynamics as 'paper-section-8'.)"
    ),
}

DEFAULT_PRESET = "paper-section-8"


def get_preset(name: str) -> TrackedParams:
    """Return the preset called *name*; ``KeyError`` listing the known names otherwise."""
    try:
        return PRESETS[name]
    except KeyError:
        known = ", ".join(sorted(PRESETS))
        raise KeyError(f"unknown tracked preset {name!r}; known presets: {known}") from None
