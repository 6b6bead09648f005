"""Kinematics of the tracked in-pipe robot (paper section 3, eqs 3.1–3.6).

Conventions (paper Fig. 2a): the principal direction of motion is +y, the turning
angle β is positive towards the x axis, γ is the slope inclination.  Track 1 (centre F)
is at +H/2 along the lateral axis, track 2 (centre G) at −H/2, so that with
``v_i = r (1 − s_i) α̇_i`` the centre speeds are ``V_C = (v1 + v2)/2`` and
``β̇ = (v2 − v1)/H`` (eq. 3.2), and track centre F moves with ``v1``, G with ``v2``.

Slope forms (see ``docs/derivations.md``):

* ``"printed"`` (default) – eq. 3.2 as printed: ``ẋ = V sin β``,
  ``ẏ = V cos β cos γ``, ``ż = V sin γ``, and the track offsets of eqs 3.5–3.6
  (horizontal, ``∓ ½ H β̇ (sin β, cos β, 0)``).  For β ≠ 0 and γ ≠ 0 the speed
  ``|v_C|`` is *not* V (e.g. β = 90°, γ = 30°: ``|v_C| = 1.118 V`` and the robot climbs
  with ``ż = V/2`` while driving along the contour line).
* ``"corrected"`` – motion on a plane inclined by γ about the x axis: heading
  ``h = (sin β, cos β cos γ, cos β sin γ)``, ``v_C = V h`` and track offsets in that
  plane, ``v_F = v_C − ½ H β̇ h``, ``v_G = v_C + ½ H β̇ h`` (so ``V_F = |v1|``,
  ``V_G = |v2|`` exactly).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import Field

from .params import SlopeForm, TrackedParams

# Physical bounds on a state given as input (the kinematics' and inverse dynamics' inputs):
# far beyond any real track drive (sprocket speeds of 10⁴ rad/s ≈ 280 m/s track speed), but
# small enough that squares stay finite.
MAX_SPROCKET_SPEED = 1e4  # rad/s
MAX_SPROCKET_ACCEL = 1e6  # rad/s²
MAX_ANGLE = 1e6  # rad (headings may wind up over long runs)

SpeedPair = Annotated[
    list[
        Annotated[float, Field(allow_inf_nan=False, ge=-MAX_SPROCKET_SPEED, le=MAX_SPROCKET_SPEED)]
    ],
    Field(min_length=2, max_length=2),
]
AccelPair = Annotated[
    list[
        Annotated[float, Field(allow_inf_nan=False, ge=-MAX_SPROCKET_ACCEL, le=MAX_SPROCKET_ACCEL)]
    ],
    Field(min_length=2, max_length=2),
]
Angle = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]

__all__ = [
    "BodyVelocities",
    "body_velocities",
    "heading_vectors",
    "track_slip",
    "track_speeds",
]


@dataclass(frozen=True)
class BodyVelocities:
    """Velocities of eqs 3.1–3.6; arrays of the broadcast shape of the inputs."""

    x_dot: np.ndarray
    y_dot: np.ndarray
    z_dot: np.ndarray
    beta_dot: np.ndarray
    V_C: np.ndarray
    V_F: np.ndarray
    V_G: np.ndarray


def _check_slope_form(slope_form: str) -> None:
    if slope_form not in ("printed", "corrected"):
        raise ValueError(f"slope_form must be 'printed' or 'corrected', got {slope_form!r}")


def track_speeds(p: TrackedParams, alpha_dot1, alpha_dot2):
    """Ground speeds ``v_i = r (1 − s_i) α̇_i`` of the two tracks (slip as in eq. 3.2)."""
    v1 = p.r * (1.0 - p.s1) * np.asarray(alpha_dot1, dtype=float)
    v2 = p.r * (1.0 - p.s2) * np.asarray(alpha_dot2, dtype=float)
    return v1, v2


def heading_vectors(beta, gamma, slope_form: SlopeForm = "printed"):
    """Direction vectors of the kinematics, each a tuple of three arrays.

    Returns ``(d, d_beta, o)`` where ``v_C = V d`` (eq. 3.2 / the 3 translational rows of
    eq. 4.18 divided by ½ r (1 − s_i)), ``d_beta = ∂d/∂β`` and ``o`` is the direction of
    the track-offset velocity, ``v_F = v_C − ½ H β̇ o`` (eq. 3.5), ``v_G = v_C + ½ H β̇ o``
    (eq. 3.6).
    """
    _check_slope_form(slope_form)
    beta = np.asarray(beta, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    sb, cb = np.sin(beta), np.cos(beta)
    sg, cg = np.sin(gamma), np.cos(gamma)
    zero = np.zeros(np.broadcast_shapes(beta.shape, gamma.shape))
    if slope_form == "printed":
        d = (sb + zero, cb * cg, sg + zero)
        d_beta = (cb + zero, -sb * cg, zero)
        o = (sb + zero, cb + zero, zero)
    else:
        d = (sb + zero, cb * cg, cb * sg)
        d_beta = (cb + zero, -sb * cg, -sb * sg)
        o = d
    return d, d_beta, o


def body_velocities(
    p: TrackedParams,
    alpha_dot1,
    alpha_dot2,
    beta,
    gamma=None,
    *,
    slope_form: SlopeForm = "printed",
) -> BodyVelocities:
    """Velocities of the frame point C and of the track centres F, G.

    Implements eq. 3.2 (``ẋ_C, ẏ_C, ż_C, β̇``), eq. 3.1 (``V_C = |v_C|``), eqs 3.5–3.6
    (track-centre velocities, offset ±H/2) and eq. 3.4 (``V_F``, ``V_G``).  ``gamma``
    defaults to ``p.gamma``.  With ``slope_form="corrected"`` the motion is on a plane
    inclined by γ about x (module docstring).
    """
    _check_slope_form(slope_form)
    if gamma is None:
        gamma = p.gamma
    v1, v2 = track_speeds(p, alpha_dot1, alpha_dot2)
    V = 0.5 * (v1 + v2)
    beta_dot = (v2 - v1) / p.H
    d, _, o = heading_vectors(beta, gamma, slope_form)
    shape = np.broadcast_shapes(V.shape, d[0].shape)
    vc = [np.broadcast_to(V * dk, shape) for dk in d]
    half = 0.5 * p.H * beta_dot
    vf = [vc[k] - half * o[k] for k in range(3)]
    vg = [vc[k] + half * o[k] for k in range(3)]

    def norm(v):
        return np.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)

    return BodyVelocities(
        x_dot=vc[0],
        y_dot=vc[1],
        z_dot=vc[2],
        beta_dot=np.broadcast_to(beta_dot, shape),
        V_C=norm(vc),
        V_F=np.broadcast_to(norm(vf), shape),
        V_G=np.broadcast_to(norm(vg), shape),
    )


def track_slip(n, dL, L) -> float:
    """Track slip ``s = (n − 1) dL / L`` (eq. 3.3).

    ``n`` – number of treads in contact with the ground (integer ≥ 1), ``dL`` – tread
    deformation (≥ 0), ``L`` – length of the load-bearing segment (> 0), ``dL`` and ``L``
    in the same unit.  Raises ``ValueError`` for invalid inputs or a slip ≥ 1, which the
    model cannot represent (``1 − s`` must stay positive).
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        if isinstance(n, numbers.Real) and not isinstance(n, bool) and float(n).is_integer():
            n = int(n)
        else:
            raise ValueError(f"n must be an integer number of treads, got {n!r}")
    if n < 1:
        raise ValueError(f"n must be >= 1 (treads in contact), got {n}")
    for name, val in (("dL", dL), ("L", L)):
        if isinstance(val, bool) or not isinstance(val, numbers.Real) or not math.isfinite(val):
            raise ValueError(f"{name} must be a finite real number, got {val!r}")
    if dL < 0:
        raise ValueError(f"dL must be >= 0, got {dL}")
    if L <= 0:
        raise ValueError(f"L must be > 0, got {L}")
    s = (n - 1) * float(dL) / float(L)
    if s >= 1.0:
        raise ValueError(f"slip (n-1)*dL/L = {s} must be < 1")
    return s
