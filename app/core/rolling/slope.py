"""Uphill limits of the rolling quadrupeds (paper section 2.3, eqs 36–39).

* eq. 38 as printed: ``sin γ ≤ (r_mc/R1) sin θ_mc`` (from the moment eq. 36 of the legs'
  weight about the contact point, eq. 37);
* eq. 39 prints ``γ_slope = sin⁻¹(T_mc/R1)``.  ``T_mc`` is not defined anywhere and
  ``T_mc/R1`` would only be dimensionless for a length: it must be ``r_mc`` (an OCR/typesetting
  slip of r), i.e. eq. 38 at the best tilt θ_mc = 90°, ``γ_slope = sin⁻¹(r_mc/R1)``;
* rigorous: the shell's weight also acts at its centre, ``R1 sin γ`` behind the contact
  point, so (steady or just-starting uphill rolling, legs held at θ)::

      sin γ ≤ (M_mc g r sin θ − T_f) / ((M_mc + M_ball) g R1)

  with T_f the rolling friction (eq. 19) that the climb must also overcome; the maximum
  is at θ = 90°.  ``r`` is the distance of the mass centre from the rolling axis.  No
  slip at that limit needs a friction coefficient ``μ ≥ tan γ`` (static balance of the
  whole robot on the plane).
"""

from __future__ import annotations

import math

import numpy as np

from .design import RollingDesign
from .dynamics import G_STD, PlanarParams, _params, friction_torque_eq19

__all__ = ["slope_eq38", "slope_eq39", "slope_limits", "slope_rigorous"]


def _asin(x):
    return np.arcsin(np.clip(np.asarray(x, dtype=float), -1.0, 1.0))


def slope_eq38(r_mc, R1, theta_mc):
    """Steepest slope at a given tilt, eq. 38: ``γ = sin⁻¹((r_mc/R1) sin θ_mc)``."""
    return _asin(np.asarray(r_mc) / np.asarray(R1) * np.sin(np.asarray(theta_mc, float)))


def slope_eq39(r_mc, R1):
    """Maximum slope, eq. 39 read as ``γ_slope = sin⁻¹(r_mc/R1)`` (printed ``T_mc/R1``)."""
    return _asin(np.asarray(r_mc) / np.asarray(R1))


def slope_rigorous(M_mc, M_ball, r, R1, theta=math.pi / 2, T_f=0.0, g=G_STD):
    """Steepest slope including the shell's weight (and friction):
    ``sin γ = (M_mc g r sin θ − T_f)/((M_mc + M_ball) g R1)``; default θ = 90° (maximum).

    A negative value means that the robot cannot even roll on level ground against T_f.
    """
    M_mc, M_ball = np.asarray(M_mc, float), np.asarray(M_ball, float)
    num = M_mc * g * np.asarray(r) * np.sin(np.asarray(theta, float)) - np.asarray(T_f)
    return _asin(num / ((M_mc + M_ball) * g * np.asarray(R1)))


def slope_limits(
    design: RollingDesign | PlanarParams,
    *,
    theta=None,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    omega: float = 0.0,
) -> dict[str, float]:
    """All slope limits of a design (rad): ``eq38`` (at θ, default the design's θ_mc),
    ``eq39``, ``rigorous`` (at θ), ``rigorous_max`` (θ = 90°) and ``mu_min``
    (``tan`` of ``rigorous_max``).  The rigorous limits subtract the friction of an uphill
    roll at speed |ω|: ``T_f = T_c + γ_v |ω|`` (T_c counts fully, also at ω = 0)."""
    p = _params(design)
    th_paper = p.theta0_paper if theta is None else theta
    th = p.theta0 if theta is None else theta
    T_f = float(friction_torque_eq19(abs(omega), 0.0, gamma_v)) + T_c
    rig_max = float(slope_rigorous(p.M, p.M_s, p.r, p.R1, math.pi / 2, T_f, p.g))
    return {
        "eq38": float(slope_eq38(p.r_paper, p.R1, th_paper)),
        "eq39": float(slope_eq39(p.r_paper, p.R1)),
        "rigorous": float(slope_rigorous(p.M, p.M_s, p.r, p.R1, th, T_f, p.g)),
        "rigorous_max": rig_max,
        "mu_min": math.tan(rig_max),
    }
