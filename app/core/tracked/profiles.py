"""Motion profiles of the tracked robot and their track kinematics (inverse of eq. 3.2).

A profile prescribes the motion of the frame point C from rest to rest:

* ``StraightProfile`` - a straight run of a signed ``distance`` along the heading with a
  trapezoidal speed (accelerate at ``a_max``, cruise at ``v_max``, decelerate at ``a_max``);
  when the distance is too short to reach ``v_max`` (``|distance| < v_max² / a_max``) the
  speed profile is triangular with the peak ``sqrt(|distance| a_max)``.
* ``TurnProfile`` - a turn in place (V = 0) by a signed ``angle`` with a trapezoidal
  turning rate (``omega_max``, ``alpha_max``).
* ``ArcProfile`` - a drive along a circular arc of signed ``radius`` sweeping a signed
  ``angle`` with a trapezoidal path speed of C (``v_max``, ``a_max`` bound the speed of C,
  not of the outer track, which is faster by the factor ``1 + H / (2|R|)``).

Sign conventions (eq. 3.2: β positive towards the x axis, β̇ = (v2 − v1)/H):

* ``ArcProfile.radius > 0`` turns towards +β (β increases when driving forwards, track 2
  is the outer one), ``radius < 0`` towards −β.
* ``ArcProfile.angle > 0`` drives forwards (V ≥ 0), ``< 0`` backwards; the path length of C
  is ``|radius|·angle`` and the heading changes by ``Δβ = angle·sign(radius)``, so that
  β̇ = V / radius throughout.
* Arc radius: ``|radius| ≥ H/2`` is required (checked when the parameters are known, in
  ``profile_track_motion``).  At ``|radius| = H/2`` the inner track stands still (pivot
  turn about it); smaller radii would drive the inner track backwards, which is a turn
  about a point between the tracks - use a ``TurnProfile`` (R = 0) for that.

The track ground speeds are ``v1 = V − H β̇ / 2`` and ``v2 = V + H β̇ / 2`` (inverse of
eq. 3.2: ``V = (v1 + v2)/2``, ``β̇ = (v2 − v1)/H``) and the sprocket speeds are
``α̇_i = v_i / (r (1 − s_i))``.  The sprocket angles start at 0; the profile is at rest before
``t = 0`` and after its duration.  At the instants where the acceleration jumps (see
``profile_knots``) the acceleration is taken from the right (the phase that starts there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from app.core.fields import si_field
from app.core.tracked.params import TrackedParams

__all__ = [
    "ArcProfile",
    "GroundMotion",
    "Profile",
    "StraightProfile",
    "TrackMotion",
    "TurnProfile",
    "profile_duration",
    "profile_ground_motion",
    "profile_knots",
    "profile_track_motion",
]

MAX_DISTANCE = 10_000.0  # m
MAX_SPEED = 100.0  # m/s
MAX_ACCELERATION = 1_000.0  # m/s²
MAX_ANGLE = 1_000.0  # rad (about 160 turns)
MAX_OMEGA = 1_000.0  # rad/s
MAX_ALPHA = 10_000.0  # rad/s²
MAX_RADIUS = 10_000.0  # m


class _ProfileBase(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class StraightProfile(_ProfileBase):
    """Straight run along the current heading, trapezoidal (or triangular) speed."""

    kind: Literal["straight"] = "straight"
    distance: float = si_field(
        1.0,
        "Signed distance travelled by C along the heading (negative: backwards).",
        "m",
        ge=-MAX_DISTANCE,
        le=MAX_DISTANCE,
    )
    v_max: float = si_field(0.1, "Largest speed of C.", "m/s", gt=0, le=MAX_SPEED)
    a_max: float = si_field(
        0.2, "Acceleration and deceleration of C.", "m/s²", gt=0, le=MAX_ACCELERATION
    )


class TurnProfile(_ProfileBase):
    """Turn in place (C stays put), trapezoidal turning rate."""

    kind: Literal["turn"] = "turn"
    angle: float = si_field(
        math.pi / 2,
        "Signed turning angle Δβ (positive: towards the x axis).",
        "rad",
        ge=-MAX_ANGLE,
        le=MAX_ANGLE,
    )
    omega_max: float = si_field(0.5, "Largest turning rate |β̇|.", "rad/s", gt=0, le=MAX_OMEGA)
    alpha_max: float = si_field(1.0, "Angular acceleration |β̈|.", "rad/s²", gt=0, le=MAX_ALPHA)


class ArcProfile(_ProfileBase):
    """Drive along a circular arc, trapezoidal speed of C, β̇ = V / radius."""

    kind: Literal["arc"] = "arc"
    radius: float = si_field(
        0.5,
        "Signed radius of the path of C: positive turns towards +β, negative towards −β. "
        "|radius| must be at least H/2 (inner track at rest at equality).",
        "m",
        ge=-MAX_RADIUS,
        le=MAX_RADIUS,
    )
    angle: float = si_field(
        math.pi / 2,
        "Signed swept angle: positive drives forwards, negative backwards; "
        "path length |radius|·|angle|, heading change angle·sign(radius).",
        "rad",
        ge=-MAX_ANGLE,
        le=MAX_ANGLE,
    )
    v_max: float = si_field(0.1, "Largest speed of C.", "m/s", gt=0, le=MAX_SPEED)
    a_max: float = si_field(
        0.2, "Acceleration and deceleration of C.", "m/s²", gt=0, le=MAX_ACCELERATION
    )

    @field_validator("radius")
    @classmethod
    def _nonzero_radius(cls, value: float) -> float:
        if value == 0:
            raise ValueError("arc radius must not be 0; use a 'turn' profile to turn in place")
        return value


Profile = Annotated[StraightProfile | TurnProfile | ArcProfile, Field(discriminator="kind")]


# --------------------------------------------------------------------------------------
# Trapezoidal law of a scalar coordinate q from 0 to D ≥ 0.


@dataclass(frozen=True)
class _Trapezoid:
    D: float  # magnitude of the displacement (≥ 0)
    v_peak: float
    a: float
    t1: float  # end of acceleration
    t2: float  # end of cruise
    T: float  # end

    @classmethod
    def make(cls, D: float, v_max: float, a_max: float) -> _Trapezoid:
        D = abs(D)
        if D == 0:
            return cls(0.0, 0.0, a_max, 0.0, 0.0, 0.0)
        if D * a_max >= v_max * v_max:  # trapezoid: v_max is reached
            t1 = v_max / a_max
            t2 = D / v_max
            return cls(D, v_max, a_max, t1, t2, t1 + t2)
        v_peak = math.sqrt(D * a_max)  # triangle
        t1 = v_peak / a_max
        return cls(D, v_peak, a_max, t1, t1, 2 * t1)

    def knots(self) -> tuple[float, ...]:
        return tuple(sorted({0.0, self.t1, self.t2, self.T}))

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration at ``t`` (right-continuous acceleration)."""
        a, vp, t1, t2, T, D = self.a, self.v_peak, self.t1, self.t2, self.T, self.D
        if T == 0:
            z = np.zeros_like(t)
            return z, z.copy(), z.copy()
        acc = (t >= 0) & (t < t1)
        cru = (t >= t1) & (t < t2)
        dec = (t >= t2) & (t < T)
        done = t >= T
        tr = T - t
        q = np.select(
            [acc, cru, dec, done],
            [0.5 * a * t * t, 0.5 * a * t1 * t1 + vp * (t - t1), D - 0.5 * a * tr * tr, D],
            0.0,
        )
        v = np.select([acc, cru, dec], [a * t, np.full_like(t, vp), a * tr], 0.0)
        ac = np.select([acc, dec], [np.full_like(t, a), np.full_like(t, -a)], 0.0)
        return q, v, ac


def _law(profile: StraightProfile | TurnProfile | ArcProfile) -> tuple[_Trapezoid, float]:
    """The trapezoid of the profile's driving coordinate and the sign of the motion."""
    if isinstance(profile, StraightProfile):
        return _Trapezoid.make(profile.distance, profile.v_max, profile.a_max), math.copysign(
            1.0, profile.distance
        )
    if isinstance(profile, TurnProfile):
        return _Trapezoid.make(profile.angle, profile.omega_max, profile.alpha_max), math.copysign(
            1.0, profile.angle
        )
    if isinstance(profile, ArcProfile):
        length = abs(profile.radius) * profile.angle
        return _Trapezoid.make(length, profile.v_max, profile.a_max), math.copysign(1.0, length)
    raise TypeError(f"not a motion profile: {profile!r}")


def profile_duration(profile: StraightProfile | TurnProfile | ArcProfile) -> float:
    """Duration (s) of the profile, rest to rest.

    Trapezoid: ``|D|/v_max + v_max/a_max``; triangle (``|D| a_max < v_max²``):
    ``2 sqrt(|D|/a_max)``, with D the distance, the angle, or the arc length |R|·|angle|.
    """
    return _law(profile)[0].T


def profile_knots(profile: StraightProfile | TurnProfile | ArcProfile) -> tuple[float, ...]:
    """Instants where the profile's acceleration jumps: start, end of acceleration, start
    of deceleration, end (duplicates removed; ``(0.0,)`` for an empty profile)."""
    return _law(profile)[0].knots()


@dataclass(frozen=True)
class GroundMotion:
    """Ground-level motion: displacements, speeds and accelerations of C along its path
    (``S``), of the heading (``B`` = β − β(0)) and of the two tracks (``d`` (..., 2))."""

    S: np.ndarray
    V: np.ndarray
    A: np.ndarray
    B: np.ndarray
    beta_dot: np.ndarray
    beta_ddot: np.ndarray
    d: np.ndarray
    v: np.ndarray
    a: np.ndarray


@dataclass(frozen=True)
class TrackMotion:
    """Sprocket angles (from 0), speeds and accelerations, each of shape (..., 2)."""

    alpha: np.ndarray
    alpha_dot: np.ndarray
    alpha_ddot: np.ndarray


def _times(t: object) -> np.ndarray:
    arr = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError("profile times must be finite")
    return arr


def profile_ground_motion(
    profile: StraightProfile | TurnProfile | ArcProfile, H: float, t: object
) -> GroundMotion:
    """Motion of C, of the heading and of both tracks at times ``t`` (any shape)."""
    if not (math.isfinite(H) and H > 0):
        raise ValueError(f"track distance H must be finite and > 0, got {H}")
    t = _times(t)
    law, sign = _law(profile)
    q, qd, qdd = law.evaluate(t)
    q, qd, qdd = sign * q, sign * qd, sign * qdd
    zero = np.zeros_like(t)
    if isinstance(profile, StraightProfile):
        S, V, A = q, qd, qdd
        B, Bd, Bdd = zero, zero, zero
    elif isinstance(profile, TurnProfile):
        S, V, A = zero, zero, zero
        B, Bd, Bdd = q, qd, qdd
    else:
        R = profile.radius
        if abs(R) < H / 2:
            raise ValueError(
                f"arc radius |{R}| m is smaller than half the track distance H/2 = {H / 2} m: "
                "the inner track would run backwards; use |radius| ≥ H/2 or a 'turn' profile"
            )
        S, V, A = q, qd, qdd
        B, Bd, Bdd = q / R, qd / R, qdd / R
    half = H / 2
    d = np.stack([S - half * B, S + half * B], axis=-1)
    v = np.stack([V - half * Bd, V + half * Bd], axis=-1)
    a = np.stack([A - half * Bdd, A + half * Bdd], axis=-1)
    return GroundMotion(S=S, V=V, A=A, B=B, beta_dot=Bd, beta_ddot=Bdd, d=d, v=v, a=a)


def profile_track_motion(
    params: TrackedParams, profile: StraightProfile | TurnProfile | ArcProfile, t: object
) -> TrackMotion:
    """Sprocket angles, speeds and accelerations (..., 2) that realise ``profile`` at ``t``.

    ``α_i = d_i / (r (1 − s_i))`` with ``d_i`` the ground displacement of track i, so that
    eq. 3.2 applied to ``α̇`` gives back the profile's V and β̇ exactly.
    """
    g = profile_ground_motion(profile, params.H, t)
    rho = np.array([params.r * (1 - params.s1), params.r * (1 - params.s2)])
    return TrackMotion(alpha=g.d / rho, alpha_dot=g.v / rho, alpha_ddot=g.a / rho)
