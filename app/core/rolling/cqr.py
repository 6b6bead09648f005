"""Leg-motor torque of the CQR (paper section 2.1, eqs 1–18).

Paper conventions (Fig. 7): vertical axis Y, heading β about Y (eq. 4), the shell rolls
with ``ω_s = φ̇`` (centre speed ``ω_s R1``); the attachment point ``p'_1`` of leg 1 is at
distance R from the centre at the angle φ below the forward horizontal
(``R (cos φ e_h − sin φ Y)``, consistent with eqs 2 and 5); the leg's mass centre lies at
distance l from ``p'_1`` in the direction ψ = θ_1 + φ below the forward horizontal (eqs 1,
6); ``θ_1`` is the motor angle (leg relative to the shell), ``ω_1 = θ̇_1``,
``α_1 = θ̈_1``, ``α_s = φ̈``; ϑ = θ_1 + φ.  ``T_1`` is the torque conjugate to θ_1 (eq. 14):
positive when it turns the leg from the forward horizontal downwards.

Functions:

* :func:`torque_eq15` — eq. 15 as printed (general heading β);
* :func:`torque_eq18` — eq. 18 as printed (straight motion, β = 0);
* :func:`leg_torques` — all of them side by side for one leg of a design;
* :func:`torque_complete` — eq. 14 with the exact velocities (sympy:
  :func:`.derivation.cqr_leg_torque`)::

      T_1 = m l [l (α_1 + α_s) − R1 α_s sin ϑ + R α_s cos θ_1 + R ω_s² sin θ_1 − g cos ϑ]
            + J (α_1 + α_s)

  (J: the leg's own inertia about its mass centre, 0 for the paper's point-mass leg).

Findings (tested, see ``docs/derivations.md``): eq. 15 at β = 0 is *not* eq. 18 — its
last ω_sω_1 term ``− R Cβ² Sφ Cϑ`` survives and adds ``m l R ω_s ω_1 sin φ cos ϑ``; eq. 15
also depends on β through ``Sβ Cβ`` where ``Sβ²`` belongs (for a constant heading the
torque cannot depend on β; with ``Sβ²`` it equals eq. 18 for every β).  Eq. 18 itself
differs from the complete torque in the sign of its α_s bracket, of gravity and of the
``R cos φ cos ϑ`` term, and in its ω_sω_1 terms (there are none, but an ``R ω_s² sin θ_1``
centripetal term, and the leg's rotation with the shell adds ``l α_s``).
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from app.core.errors import FieldError
from app.core.fields import si_field

from .design import RollingDesign
from .dynamics import G_STD
from .mass import leg_elements

__all__ = [
    "LEG_GEOMETRY",
    "leg_parameters",
    "leg_torques",
    "torque_complete",
    "torque_eq15",
    "torque_eq15_corrected",
    "torque_eq18",
]


def _a(*xs):
    return (np.asarray(x, dtype=float) for x in xs)


def _eq15_form(m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1, beta, g, *, k):  # noqa: E741
    """Eq. 15's form (as :func:`.derivation._eq15_form`), ``k(Cβ, Sβ) = (k_a1, k_a2, k_w1,
    k_w2)`` the β factors of the last two terms of each bracket, where the printed and the
    corrected eq. 15 differ."""
    m, l, R, R1, phi, theta1, a_s, a_1, w_s, w_1, b = _a(  # noqa: E741
        m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1, beta
    )
    vt = theta1 + phi
    Cb, Sb, Sp, Cp, Sv, Cv = np.cos(b), np.sin(b), np.sin(phi), np.cos(phi), np.sin(vt), np.cos(vt)
    k_a1, k_a2, k_w1, k_w2 = k(Cb, Sb)
    br_a = R1 * Cb**2 * Sv - R * Cb**2 * Sp * Sv - R * Cp * Cv + k_a1 * R1 * Sv - k_a2 * R * Sp * Sv
    br_w = R1 * Cb**2 * Cv - R * Cb**2 * Sp * Cv + R * Cp * Sv + k_w1 * R1 * Cv - k_w2 * R * Sp * Cv
    return m * l * (a_s * br_a + a_1 * l + g * Cv - w_s * w_1 * br_w)


def torque_eq15(m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1, beta, g=G_STD):  # noqa: E741
    """Leg-1 motor torque, eq. 15 as printed (ϑ = θ_1 + φ).  Vectorized."""
    args = (m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1, beta, g)
    return _eq15_form(*args, k=lambda C, S: (S * C, S * C, S * C, C**2))


def torque_eq15_corrected(
    m,
    l,  # noqa: E741
    R,
    R1,
    phi,
    theta1,
    alpha_s,
    alpha_1,
    omega_s,
    omega_1,
    beta,
    g=G_STD,
):
    """Eq. 15 with ``Sβ Cβ → Sβ²`` and its last term read ``− R Sβ² Sφ Cϑ``: independent
    of β and equal to eq. 18."""
    args = (m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1, beta, g)
    return _eq15_form(*args, k=lambda C, S: (S**2,) * 4)


def torque_eq18(m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1, g=G_STD):  # noqa: E741
    """Leg-1 motor torque for straight motion, eq. 18 as printed.  Vectorized."""
    m, l, R, R1, phi, theta1, a_s, a_1, w_s, w_1 = _a(  # noqa: E741
        m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, omega_1
    )
    vt = theta1 + phi
    Sp, Cp, Sv, Cv = np.sin(phi), np.cos(phi), np.sin(vt), np.cos(vt)
    return (
        m
        * l
        * (
            a_s * (R1 * Sv - R * Sp * Sv - R * Cp * Cv)
            + a_1 * l
            + g * Cv
            - w_s * w_1 * (R1 * Cv - R * Sp * Cv + R * Cp * Sv)
        )
    )


def torque_complete(
    m,
    l,  # noqa: E741
    R,
    R1,
    phi,
    theta1,
    alpha_s,
    alpha_1,
    omega_s,
    omega_1=0.0,
    J=0.0,
    g=G_STD,
):
    """Complete leg-1 motor torque from eq. 14 with exact velocities (any heading β)::

        T_1 = m l [l (α_1 + α_s) − R1 α_s sin ϑ + R α_s cos θ_1 + R ω_s² sin θ_1 − g cos ϑ]
              + J (α_1 + α_s)

    ``omega_1`` does not enter (kept for a signature parallel to eq. 18).  Vectorized.
    """
    m, l, R, R1, phi, theta1, a_s, a_1, w_s, J = _a(  # noqa: E741
        m, l, R, R1, phi, theta1, alpha_s, alpha_1, omega_s, J
    )
    vt = theta1 + phi
    return m * l * (
        l * (a_1 + a_s)
        - R1 * a_s * np.sin(vt)
        + R * a_s * np.cos(theta1)
        + R * w_s**2 * np.sin(theta1)
        - g * np.cos(vt)
    ) + J * (a_1 + a_s)


def leg_parameters(design: RollingDesign, leg: int = 0, phi_roll: float = 0.0) -> dict[str, float]:
    """The paper's leg data of a design's leg (joint-angle legs, design state).

    ``m`` leg mass, ``l`` distance hip → leg mass centre (in the x–z plane), ``R`` distance
    of the hip from the rolling axis, ``phi`` the hip's angle below the forward horizontal
    (after rolling by ``phi_roll``), ``theta1 = ψ − φ`` with ψ the direction hip → mass
    centre below the forward horizontal, ``J`` the leg's inertia about its mass centre
    (axis parallel to y).  Shell-frame hip angle q_h (from the downward vertical towards
    +x) and ψ are related by ``ψ = π/2 − q_h`` for a straight leg's first link.
    """
    if design.legs is None:
        raise FieldError(("design", "legs"), "legs: this design gives leg_masses, not joint angles")
    el = leg_elements(design)
    m, c = el.mass_centres(4)
    hip = np.asarray(design.legs[leg].hip, dtype=float)
    d = c[leg] - hip
    J = el.of_leg(leg).inertia_about_axis((0.0, 1.0, 0.0), c[leg])
    phi = math.atan2(-hip[2], hip[0]) + phi_roll
    psi = math.atan2(-d[2], d[0]) + phi_roll
    return {
        "m": float(m[leg]),
        "l": float(math.hypot(d[0], d[2])),
        "R": float(math.hypot(hip[0], hip[2])),
        "R1": design.shell.R1,
        "phi": phi,
        "theta1": psi - phi,
        "J": float(J),
    }


LEG_GEOMETRY = ("m", "l", "R", "R1", "phi", "theta1")  # the printed forms' leg data


def leg_torques(
    params: dict[str, float],
    *,
    alpha_s: float,
    alpha_1: float,
    omega_s: float,
    omega_1: float,
    beta: float = 0.0,
) -> dict[str, float]:
    """Leg-1 motor torque in every form, for the leg data ``params`` (as
    :func:`leg_parameters` gives them, ``J`` included): eq. 15 as printed and corrected,
    eq. 18 as printed, and eq. 14 complete with and without the leg's own inertia."""
    geo = {k: params[k] for k in LEG_GEOMETRY}
    st = dict(alpha_s=alpha_s, alpha_1=alpha_1, omega_s=omega_s, omega_1=omega_1)
    return {
        "eq15": float(torque_eq15(**geo, **st, beta=beta)),
        "eq15_corrected": float(torque_eq15_corrected(**geo, **st, beta=beta)),
        "eq18": float(torque_eq18(**geo, **st)),
        "complete": float(torque_complete(**geo, **st, J=params["J"])),
        "complete_point_mass": float(torque_complete(**geo, **st, J=0.0)),
    }


_NonNeg = Annotated[float, Field(ge=0, le=1e6, allow_inf_nan=False)]
_Finite = Annotated[float, Field(allow_inf_nan=False)]


class LegTorqueSetup(BaseModel):
    """The inputs of the CQR leg torque (:func:`leg_torque_of`): which leg at which rolling
    angle, overrides of its leg data, and the state (SI, rad)."""

    model_config = ConfigDict(extra="forbid")

    leg: int = Field(0, ge=0, le=3, description="Leg index (0 front-left … 3 rear-right).")
    phi_roll: _Finite = si_field(0.0, "Rolling angle of the shell (rad).", "rad", ge=-1e4, le=1e4)
    m: _NonNeg | None = si_field(None, "Override: leg mass (kg).", "kg")
    l: _NonNeg | None = si_field(  # noqa: E741
        None, "Override: hip → leg mass centre (m).", "m"
    )
    R: _NonNeg | None = si_field(None, "Override: hip distance from the axis (m).", "m")
    R1: _NonNeg | None = si_field(None, "Override: outer radius (m).", "m")
    phi: _Finite | None = si_field(None, "Override: attachment angle φ (rad).", "rad")
    theta1: _Finite | None = si_field(None, "Override: motor angle θ_1 (rad).", "rad")
    J: _NonNeg | None = si_field(None, "Override: leg inertia about its mass centre.", "kg·m²")
    alpha_s: _Finite = si_field(0.0, "Shell angular acceleration.", "rad/s²", ge=-1e6, le=1e6)
    alpha_1: _Finite = si_field(0.0, "Motor angular acceleration.", "rad/s²", ge=-1e6, le=1e6)
    omega_s: _Finite = si_field(0.0, "Shell angular velocity (rad/s).", "rad/s", ge=-1e4, le=1e4)
    omega_1: _Finite = si_field(0.0, "Motor angular velocity (rad/s).", "rad/s", ge=-1e4, le=1e4)
    beta: _Finite = si_field(0.0, "Heading β (rad), eq. 15 only.", "rad", ge=-1e4, le=1e4)


def leg_torque_of(
    design: RollingDesign, setup: LegTorqueSetup
) -> tuple[dict[str, float], dict[str, float]]:
    """The leg data (the design's at ``setup.leg`` and ``phi_roll``, the overrides over them)
    and the leg-1 motor torque in every form (:func:`leg_torques`)."""
    if design.legs is None:
        raise FieldError(("design", "legs"), "legs: the leg torque needs joint-angle legs")
    p = leg_parameters(design, setup.leg, setup.phi_roll)
    for name in (*LEG_GEOMETRY, "J"):
        value = getattr(setup, name)
        if value is not None:
            p[name] = float(value)
    state = {k: getattr(setup, k) for k in ("alpha_s", "alpha_1", "omega_s", "omega_1", "beta")}
    return p, leg_torques(p, **state)
