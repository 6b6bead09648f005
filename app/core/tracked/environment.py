"""Environment of the tracked robot: the resistive forces of eq. 4.19 from physical inputs.

The dynamic model (eqs 4.19-4.20) takes the buoyant force ``F_w``, the hydrodynamic
resistance ``F_D``, the rolling resistances ``W_t1``, ``W_t2`` and the moment of transverse
resistance ``M_p`` as plain numbers.  The paper notes (end of section 4) that the fluid and
the surface strongly influence them, but gives no formulas.  This module computes them from
the usual engineering models; every one of them can be overridden by a number, and a number
always wins over a computed value:

* buoyancy (Archimedes):           ``F_w = ρ g V``              V: displaced volume
* drag at a constant speed:        ``F_D = ½ ρ C_d A v²``       A: frontal area
* rolling resistance per track:    ``W_ti = f N``               N: normal load of one track
* skid-steer turning resistance:   ``M_p = μ_t W L / 4``        L: track contact length

Normal load.  For a robot standing on a plane inclined by γ (``params.gamma``, γ = 0:
horizontal) with both tracks loaded equally, the load of one track is
``N = W cos γ / 2`` with ``W = G − F_w`` (``normal_load="net"``, default: a submerged
robot presses on the floor with its weight less its buoyancy) or ``W = G``
(``normal_load="gross"``: ignore buoyancy, e.g. to reproduce a dry test with the paper's
F_w, which is a water buoyancy although section 8 ran on a dry table).  A negative net
load (F_w > G: the robot floats) is clamped to zero.  The same ``W cos γ`` is used in
``M_p``.  Note that the paper's model lets ``G`` and ``F_w`` act only through ``sin γ``
(eq. 4.19); the environment is the place where buoyancy reduces the friction forces.

Transverse resistance.  ``M_p = μ_t W L / 4`` is the classical resisting moment of a
skid-steered two-track vehicle turning about its centre with a uniform ground pressure along
each track of contact length ``L`` and a coefficient of lateral resistance ``μ_t``
(J. Y. Wong, *Theory of Ground Vehicles*, chapter "Steering of tracked vehicles",
kinematics/kinetics of skid-steering: ``M_r = μ_t W l / 4``).  It is the magnitude of the
moment; the dynamic model applies it against the turning rate β̇.

Fluid densities (kg/m³; viscosity is not needed by these models):

* air 1.204 - dry air at 20 °C and 101.325 kPa, ρ = p / (R_specific T) =
  101325 / (287.05 · 293.15) (ideal gas; ISO 2533 gives 1.225 at 15 °C).
* water 998.2 - fresh (pure) water at 20 °C (CRC Handbook of Chemistry and Physics,
  density of water table, 0.99820 g/cm³).
* seawater 1025 - typical surface sea water, salinity ≈ 35 g/kg, 15-20 °C (UNESCO
  EOS-80 equation of state gives ≈ 1024-1026).
* sewage 1010 - raw municipal wastewater is more than 99.9 % water by mass (Metcalf &
  Eddy, *Wastewater Engineering*); 1010 is the density of water with a round allowance
  for dissolved and suspended solids and warmer-than-fresh-water temperatures.  A
  representative figure, not a measured one: set ``density`` for a given sewer.
* oil 850 - light crude oil of 35 °API: specific gravity 141.5 / (131.5 + 35) = 0.850
  (API gravity definition); mineral/hydraulic oils are 850-890.

The gravitational acceleration defaults to 9.81 m/s², the value the paper's numbers imply
(G = 51.404 N = 5.24 kg · 9.81 m/s²; F_w = 18.639 N = 1000 kg/m³ · 9.81 m/s² · 0.0019 m³).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from app.core.fields import si_field, word_field
from app.core.tracked.params import TrackedParams

__all__ = [
    "FLUIDS",
    "FORCES",
    "Environment",
    "Fluid",
    "FluidName",
    "NormalLoad",
    "PAPER_DISPLACED_VOLUME",
    "STANDARD_GRAVITY",
    "EnvironmentForces",
    "EnvironmentUsed",
    "apply_environment",
    "environment_used",
    "normal_load_per_track",
]

STANDARD_GRAVITY = 9.81
"""g (m/s²) as used by the paper's data (see the module docstring)."""

PAPER_DISPLACED_VOLUME = 0.0019
"""m³: the displaced volume implied by the section-8 F_w = 18.639 N = 1000 · 9.81 · 0.0019."""


@dataclass(frozen=True)
class Fluid:
    """A fluid the robot can work in; ``density`` in kg/m³."""

    name: str
    density: float
    description: str


FluidName = Literal["air", "water", "seawater", "sewage", "oil"]

# Sources of the densities: see the module docstring.
FLUIDS: dict[str, Fluid] = {
    "air": Fluid("air", 1.204, "Dry air at 20 °C, 101.325 kPa (ideal gas)."),
    "water": Fluid("water", 998.2, "Fresh water at 20 °C (CRC Handbook)."),
    "seawater": Fluid("seawater", 1025.0, "Sea water, salinity ≈ 35 g/kg, 15-20 °C (EOS-80)."),
    "sewage": Fluid(
        "sewage",
        1010.0,
        "Raw municipal wastewater: > 99.9 % water; representative value, set density for a "
        "given sewer.",
    ),
    "oil": Fluid("oil", 850.0, "Light crude oil, 35 °API (SG = 141.5/(131.5+35) = 0.850)."),
}

NormalLoad = Literal["net", "gross"]

#: The parameters (eq. 4.19) the environment gives: buoyancy, drag, rolling resistances, M_p.
FORCES: tuple[str, ...] = ("F_w", "F_D", "W_t1", "W_t2", "M_p")


class Environment(BaseModel):
    """Physical description of the surroundings; ``None`` means "not given".

    A force is computed only when all its inputs are given; otherwise the value already in
    the parameters is kept.  An explicit force (``F_w``, ``F_D``, ``W_t1``, ``W_t2``,
    ``M_p``) always wins over a computed one.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    fluid: FluidName | None = word_field(
        None,
        "Fluid preset giving the density: "
        + ", ".join(f"{k} ({v.density:g})" for k, v in FLUIDS.items())
        + ".",
    )
    density: float | None = si_field(
        None, "Fluid density; overrides the preset's.", "kg/m³", gt=0, le=25_000
    )
    g: float = si_field(STANDARD_GRAVITY, "Gravitational acceleration.", "m/s²", gt=0, le=100)
    displaced_volume: float | None = si_field(
        PAPER_DISPLACED_VOLUME,
        "Volume of fluid displaced by the robot (buoyancy F_w = ρ g V). The default 1.9 dm³ "
        "is the volume implied by the paper's F_w = 18.639 N in water.",
        "m³",
        ge=0,
        le=100,
    )
    drag_coefficient: float | None = si_field(
        None, "Drag coefficient C_d of the robot along its direction of motion.", "1", ge=0, le=100
    )
    frontal_area: float | None = si_field(
        None, "Frontal (reference) area A for the drag force.", "m²", ge=0, le=100
    )
    speed: float | None = si_field(
        None,
        "Speed through the fluid at which the constant drag F_D = ½ ρ C_d A v² is evaluated "
        "(the model's F_D is a constant force).",
        "m/s",
        ge=0,
        le=100,
    )
    rolling_coefficient: float | None = si_field(
        None, "Coefficient of rolling resistance f of a track (W_t = f N).", "1", ge=0, le=10
    )
    transverse_coefficient: float | None = si_field(
        None,
        "Coefficient of lateral (transverse) resistance μ_t of the tracks (M_p = μ_t W L / 4).",
        "1",
        ge=0,
        le=10,
    )
    contact_length: float | None = si_field(
        None, "Length L of the track in contact with the ground.", "m", gt=0, le=100
    )
    normal_load: NormalLoad = word_field(
        "net",
        "Load W pressing the tracks on the ground: 'net' = G − F_w (buoyancy relieves the "
        "tracks), 'gross' = G. Times cos γ; split equally between the two tracks.",
    )
    F_w: float | None = si_field(
        None, "Explicit buoyant force (wins over ρ g V).", "N", ge=0, le=1e6
    )
    F_D: float | None = si_field(
        None, "Explicit hydrodynamic resistance force (wins over ½ ρ C_d A v²).", "N", ge=0, le=1e6
    )
    W_t1: float | None = si_field(
        None, "Explicit rolling resistance of track 1 (wins over f N).", "N", ge=0, le=1e6
    )
    W_t2: float | None = si_field(
        None, "Explicit rolling resistance of track 2 (wins over f N).", "N", ge=0, le=1e6
    )
    M_p: float | None = si_field(
        None,
        "Explicit moment of transverse resistance (wins over μ_t W L / 4).",
        "N·m",
        ge=0,
        le=1e6,
    )

    @classmethod
    def merged(cls, base: Environment | None, given: dict[str, Any]) -> Environment:
        """``base`` (e.g. a design's stored inputs) with the entries of ``given`` replacing
        its own; choosing a ``fluid`` without a ``density`` drops the base's density override
        (a new fluid means its own density).  ValidationError for a bad value."""
        data = base.model_dump(exclude_unset=True) if base is not None else {}
        if "fluid" in given and "density" not in given:
            data.pop("density", None)
        return cls.model_validate({**data, **given})

    def resolved_density(self) -> float | None:
        """The density in use: ``density`` if given, else the fluid preset's, else ``None``."""
        if self.density is not None:
            return self.density
        if self.fluid is not None:
            return FLUIDS[self.fluid].density
        return None


def _g(x: float) -> str:
    return f"{x:.6g}"


def normal_load_per_track(
    G: float, F_w: float, gamma: float, normal_load: NormalLoad = "net"
) -> tuple[float, str]:
    """Normal force on one track, ``W cos γ / 2`` (see the module docstring), and how."""
    if normal_load == "net":
        W = G - F_w
        how = f"(G − F_w) cos γ / 2 = ({_g(G)} − {_g(F_w)})·cos({_g(gamma)}) / 2"
    else:
        W = G
        how = f"G cos γ / 2 = {_g(G)}·cos({_g(gamma)}) / 2"
    N = W * math.cos(gamma) / 2
    if N < 0:
        return 0.0, how + " < 0: the robot floats, normal load clamped to 0"
    return N, how


def apply_environment(
    params: TrackedParams, env: Environment, gamma: float | None = None
) -> tuple[TrackedParams, dict[str, str]]:
    """Return ``params`` with the environment's forces and, per force field, how it was set.

    The normal load is taken at the slope ``gamma`` when given (a state's γ, e.g. of an
    inverse-dynamics request), else at ``params.gamma``; the params keep their own γ.

    The provenance dict always has the keys ``F_w``, ``F_D``, ``W_t1``, ``W_t2``, ``M_p``;
    its values read e.g. ``"ρ g V = 998.2·9.81·0.0019"``, ``"given"`` or
    ``"kept from params (no rolling_coefficient)"``.
    """
    update: dict[str, float] = {}
    how: dict[str, str] = {}
    rho = env.resolved_density()
    if env.density is not None:
        rho_src = "density"
    elif env.fluid is not None:
        rho_src = f"fluid {env.fluid!r}"
    else:
        rho_src = ""

    def missing(*names: str) -> str:
        return "kept from params (no " + ", ".join(names) + ")"

    # Buoyancy.
    if env.F_w is not None:
        update["F_w"] = env.F_w
        how["F_w"] = "given"
    elif rho is not None and env.displaced_volume is not None:
        update["F_w"] = rho * env.g * env.displaced_volume
        how["F_w"] = f"ρ g V = {_g(rho)}·{_g(env.g)}·{_g(env.displaced_volume)} (ρ from {rho_src})"
    else:
        absent = ["fluid or density"] if rho is None else []
        if env.displaced_volume is None:
            absent.append("displaced_volume")
        how["F_w"] = missing(*absent)
    F_w = update.get("F_w", params.F_w)

    # Drag at a constant speed.
    if env.F_D is not None:
        update["F_D"] = env.F_D
        how["F_D"] = "given"
    else:
        need = {
            "fluid or density": rho,
            "drag_coefficient": env.drag_coefficient,
            "frontal_area": env.frontal_area,
            "speed": env.speed,
        }
        absent = [k for k, v in need.items() if v is None]
        if absent:
            how["F_D"] = missing(*absent)
        else:
            assert rho is not None and env.drag_coefficient is not None
            assert env.frontal_area is not None and env.speed is not None
            update["F_D"] = 0.5 * rho * env.drag_coefficient * env.frontal_area * env.speed**2
            how["F_D"] = (
                f"½ ρ C_d A v² = 0.5·{_g(rho)}·{_g(env.drag_coefficient)}·"
                f"{_g(env.frontal_area)}·{_g(env.speed)}² (ρ from {rho_src})"
            )

    slope = params.gamma if gamma is None else gamma
    N, n_how = normal_load_per_track(params.G, F_w, slope, env.normal_load)

    # Rolling resistance, equal on both tracks unless given.
    for name in ("W_t1", "W_t2"):
        given = getattr(env, name)
        if given is not None:
            update[name] = given
            how[name] = "given"
        elif env.rolling_coefficient is not None:
            update[name] = env.rolling_coefficient * N
            how[name] = f"f N = {_g(env.rolling_coefficient)}·{_g(N)}, N = {n_how}"
        else:
            how[name] = missing("rolling_coefficient")

    # Skid-steer moment of transverse resistance (uniform pressure, Wong).
    if env.M_p is not None:
        update["M_p"] = env.M_p
        how["M_p"] = "given"
    else:
        absent = [
            k
            for k, v in (
                ("transverse_coefficient", env.transverse_coefficient),
                ("contact_length", env.contact_length),
            )
            if v is None
        ]
        if absent:
            how["M_p"] = missing(*absent)
        else:
            assert env.transverse_coefficient is not None and env.contact_length is not None
            W = 2 * N  # load on both tracks, W cos γ
            update["M_p"] = env.transverse_coefficient * W * env.contact_length / 4
            how["M_p"] = (
                f"μ_t W L / 4 = {_g(env.transverse_coefficient)}·{_g(W)}·"
                f"{_g(env.contact_length)} / 4, W = 2N, N = {n_how}"
            )

    # model_validate re-checks the bounds of TrackedParams (e.g. F_D ≥ 0).
    new = TrackedParams.model_validate({**params.model_dump(), **update})
    return new, how


class EnvironmentForces(BaseModel):
    """The resistive forces of eq. 4.19 in use (SI)."""

    F_w: float = Field(description="Buoyant force (N).")
    F_D: float = Field(description="Hydrodynamic resistance force (N).")
    W_t1: float = Field(description="Rolling resistance of track 1 (N).")
    W_t2: float = Field(description="Rolling resistance of track 2 (N).")
    M_p: float = Field(description="Moment of transverse resistance (N·m).")


class EnvironmentUsed(BaseModel):
    """The forces an environment gave the model, and per force how it was set: the formula
    with its numbers (e.g. ``ρ g V = 998.2·9.81·0.0019 (ρ from fluid 'water')``), ``given``
    (an explicit number of the environment) or ``kept from params (no ...)``."""

    forces: EnvironmentForces
    how: dict[str, str] = Field(description="Per force field: how its value was set.")


def environment_used(params: TrackedParams, how: dict[str, str]) -> EnvironmentUsed:
    """The forces of ``params`` an environment set (:func:`apply_environment`) and how."""
    return EnvironmentUsed(
        forces=EnvironmentForces(**{k: getattr(params, k) for k in FORCES}), how=how
    )
