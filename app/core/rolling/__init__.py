"""Rolling quadrupeds SQR and CQR: design model, mass properties, rolling dynamics.

Modules: :mod:`.design` (RollingDesign, presets), :mod:`.mass` (eqs 20–32),
:mod:`.dynamics` (eqs 19, 33–36 and the rigorous model, simulation, steady rolling,
oscillation), :mod:`.slope` (eqs 36–39 and the rigorous limit), :mod:`.cqr` (eqs 15, 18
and the complete leg torque), :mod:`.derivation` (sympy).  See ``docs/derivations.md``,
section "Rolling quadrupeds SQR and CQR".
"""

from __future__ import annotations

import math

from app.core.errors import FieldError

from .design import PRESETS, RollingDesign, get_preset
from .dynamics import (
    PlanarParams,
    effective_inertia,
    friction_torque_eq19,
    phi_ddot,
    simulate,
    steady_rolling,
    undamped_oscillation,
)
from .mass import mass_properties
from .slope import slope_eq39, slope_rigorous

__all__ = [
    "ANALYZE_FIELDS",
    "PRESETS",
    "PlanarParams",
    "RollingDesign",
    "analyze",
    "get_preset",
    "mass_properties",
    "phi_ddot",
    "simulate",
    "steady_rolling",
    "undamped_oscillation",
]

ANALYZE_FIELDS = ("I_ball", "I_legs", "I", "M_mc", "r_mc", "theta_mc", "phi_ddot", "max_slope")


def _finite(
    name: str,
    value: float,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise FieldError((name,), f"{name}: must be a number") from None
    if not math.isfinite(v):
        raise FieldError((name,), f"{name}: must be finite")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise FieldError((name,), f"{name}: must be {'>' if lo_open else '≥'} {lo:g}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise FieldError((name,), f"{name}: must be {'<' if hi_open else '≤'} {hi:g}")
    return v


def analyze(
    design: RollingDesign,
    *,
    model: str = "rigorous",
    gamma: float = 0.0,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    omega: float = 0.0,
) -> dict[str, float]:
    """Mass properties, rolling acceleration and slope limit of a closed design (SI).

    Inputs: ``gamma`` incline (rad, > 0 uphill towards +x, |γ| < 90°), ``T_c`` Coulomb
    rolling-friction torque (N·m, ≥ 0), ``gamma_v`` viscous coefficient (N·m·s, ≥ 0),
    ``omega`` shell angular velocity ω = φ̇ (rad/s) — friction eq. 19
    ``T_f = T_c sgn ω + γ_v ω``.  The legs are held at the design's tilt θ_mc.

    Returns (``ANALYZE_FIELDS``):

    * ``I_ball`` — shell inertia, eq. 28 (SQR) / ½ M (R1² + R2²) (CQR), kg·m²;
    * ``I_legs`` — paper: eq. 29 ``Σ m_n r_n²`` (3-D distances); rigorous: the legs'
      inertia about the rolling axis through the centre (links as rods), kg·m²;
    * ``I`` — inertia of the φ̈ equation: paper eq. 32 ``I_ball + I_in``; rigorous
      ``I_ball + (M_ball + M_mc) R1² − M_mc r_mc R1 cos(θ_mc − γ)`` (about the contact
      point, held legs), kg·m²;
    * ``M_mc`` — eq. 21, kg;
    * ``r_mc`` — paper eq. 27 (3-D); rigorous: distance from the rolling axis, m;
    * ``theta_mc`` — paper eq. 31 ``tan⁻¹(x'/y')`` with ``y' = −z``; rigorous
      ``atan2(x, −z)`` (from the downward vertical towards +x), rad;
    * ``phi_ddot`` — paper eq. 35 with the slope moment of eq. 36 (eq. 33 without
      friction); rigorous: planar rolling without slip (static friction at ω = 0), rad/s²;
    * ``max_slope`` — paper eq. 39 ``sin⁻¹(r_mc/R1)``; rigorous
      ``sin⁻¹((M_mc g r_mc − T_c − γ_v|ω|)/((M_mc + M_ball) g R1))`` (legs at 90°, the
      shell's weight and the friction of the climb included), rad.

    Raises ``ValueError`` naming the offending argument (``model``, ``gamma``, ``T_c``,
    ``gamma_v``, ``omega``, ``state``).
    """
    if model not in ("rigorous", "paper"):
        raise FieldError(("model",), f"model: must be 'rigorous' or 'paper', not {model!r}")
    gamma = _finite("gamma", gamma, lo=-math.pi / 2, hi=math.pi / 2, lo_open=True, hi_open=True)
    T_c = _finite("T_c", T_c, lo=0.0)
    gamma_v = _finite("gamma_v", gamma_v, lo=0.0)
    omega = _finite("omega", omega)
    if not isinstance(design, RollingDesign):
        design = RollingDesign.model_validate(design)
    if design.state != "closed":
        raise FieldError(
            ("design", "state"),
            "state: the robot rolls only when closed (halves joined, legs folded); "
            "analyze design.closed()",
        )
    mp = mass_properties(design)
    p = PlanarParams.from_design(design)
    acc = float(phi_ddot(p, model=model, gamma=gamma, T_c=T_c, gamma_v=gamma_v, omega=omega))
    if model == "paper":
        return {
            "I_ball": mp.I_ball,
            "I_legs": mp.I_in,
            "I": mp.I_eq32,
            "M_mc": mp.M_mc,
            "r_mc": mp.r_mc,
            "theta_mc": mp.theta_mc_eq31,
            "phi_ddot": acc,
            "max_slope": float(slope_eq39(mp.r_mc, mp.R1)),
        }
    T_climb = T_c + float(friction_torque_eq19(abs(omega), 0.0, gamma_v))
    return {
        "I_ball": mp.I_ball,
        "I_legs": mp.I_legs_axis,
        "I": float(effective_inertia(p, mp.theta_mc, gamma)),
        "M_mc": mp.M_mc,
        "r_mc": mp.r_axis,
        "theta_mc": mp.theta_mc,
        "phi_ddot": acc,
        "max_slope": float(
            slope_rigorous(mp.M_mc, mp.M_ball, mp.r_axis, mp.R1, math.pi / 2, T_climb, p.g)
        ),
    }
