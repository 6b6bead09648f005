"""Track positioning mechanism of the tracked in-pipe robot (paper section 2, Figs 1, 4, 7, 8).

Structure (section 2): a robot body along the pipe axis; per track a front and a rear ring
rotating about the body axis; on each ring an arm on a rotary joint; the two arms of a track
are attached to its front and rear ends.  Each track has three positioning drives (two ring
drives, one arm drive): six servos (Hitec HS-7950TH) plus the two track motors.

Studio model (``docs/mechanism.md``): all the joint axes are parallel to the body axis, so
per track the body, the two rings, the two arms and the track form a planar five-bar linkage
whose "cranks" are the rings (pivot radius ``r_p``) and whose "couplers" are the arms (length
``L_a``) meeting at the track's pivot axis Q.  With the ring angles φ_f, φ_r (from straight
down, towards the track's own side) and the arm drive angle θ (track relative to the front
arm), in the side's mirrored cross-section (a: outward, b: up; y = ±a):

    μ = (φ_f + φ_r)/2          direction of Q from the body axis
    Δ = (φ_f − φ_r)/2 > 0      half the ring spread
    ρ = r_p cos Δ + √(L_a² − r_p² sin² Δ)       |BQ| (law of cosines in triangle B P Q)
    β = atan2(r_p sin Δ, √(L_a² − r_p² sin² Δ))  angle of each arm to the line BQ
    front arm direction μ − β, rear arm direction μ + β
    track normal τ = μ − β + θ                   (outward normal of the running surface)

so the mean ring angle turns the track about the body, the spread extends it (ρ) and the arm
drive rolls it (τ).  Directions are angles from straight down towards the side's outside:
``u(α) = (sin α, −cos α)``.  Passive joints: front pivot ψ_f = −(β + Δ), rear pivot
ψ_r = β + Δ, rear arm-track joint θ_r = θ − 2β.

Kinematic tree (:func:`kinematic_tree`): body → ``<side>_front_ring`` (drive) →
``<side>_front_pivot`` (passive) → ``<side>_arm`` (drive) → track; body →
``<side>_rear_ring`` (drive) → ``<side>_rear_pivot`` (passive) → rear arm.  The loop is
closed by :func:`loop_closures`: the rear arm's tip and the track's rear pivot point coincide
and turn about the common axis x (a revolute closure; MJCF: two ``connect`` equalities on the
axis, or ``connect`` + the planar joints).  Right-side joint axes are −x so that equal joint
values give a mirror-symmetric robot.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, model_validator

from app.core.errors import FieldError
from app.core.fields import si_field

from .geometry import (
    Part,
    annulus_inertia,
    box_inertia,
    cylinder_inertia,
    part_mesh,
    rot_x,
    rot_y,
    transform,
)

__all__ = [
    "DRIVE_KINDS",
    "JOINT_NAMES",
    "SIDES",
    "JointSpec",
    "Joints",
    "LoopClosure",
    "LoopState",
    "Mechanism",
    "check_joints",
    "driven_links",
    "joint_limits",
    "joints_for_track_pose",
    "kinematic_tree",
    "link_transforms",
    "loop_closures",
    "robot_meshes",
    "robot_parts",
    "solve_loop",
    "spread_limits",
]

Side = Literal["left", "right"]
SIDES: tuple[Side, Side] = ("left", "right")
SIDE_SIGN = {"left": 1.0, "right": -1.0}

JOINT_NAMES: tuple[str, ...] = (
    "left_front_ring",
    "left_rear_ring",
    "left_arm",
    "right_front_ring",
    "right_rear_ring",
    "right_arm",
)
"""The six positioning drives; also the URDF/MJCF joint names and the API drive names."""

DRIVE_KINDS = {name: ("arm" if name.endswith("_arm") else "ring") for name in JOINT_NAMES}

_DEG = math.pi / 180.0


# Smallest dimension (m): far below any real part, large enough that volumes and inertias of
# the parts stay normal floats (a width of 1e-320 m makes a track's volume 0).
MIN_SIZE = 1e-4


class Mechanism(BaseModel):
    """Dimensions, masses and joint limits of the positioning system (SI units).

    The defaults are the studio's default design, derived in ``docs/mechanism.md``: the track
    is the Inuktun Microtrac of section 2 (60 × 50 × 170 mm, 1.1 kg, sprocket radius
    27.94 mm); the other dimensions are chosen so that the envelope reproduces section 6 as
    far as one consistent geometry allows.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    # --- track module (Inuktun Microtrac, section 2)
    track_length: float = si_field(
        0.170, "Overall length of a track module.", "m", ge=MIN_SIZE, le=2
    )
    track_width: float = si_field(
        0.050, "Width of a track module (= width of its running surface).", "m", ge=MIN_SIZE, le=1
    )
    track_height: float = si_field(
        0.060,
        "Height of a track module, running surface to top; the ends are rounded with radius "
        "height/2 (sprocket + belt).",
        "m",
        ge=MIN_SIZE,
        le=1,
    )
    sprocket_radius: float = si_field(
        0.02794, "Radius of the track drive sprocket (section 8: r).", "m", ge=MIN_SIZE, le=1
    )
    track_mass: float = si_field(1.1, "Mass of one track module (section 2).", "kg", gt=0, le=100)
    pivot_height: float = si_field(
        0.030,
        "Distance from the running surface to the track's pivot axis Q (the axis of the "
        "arm-track joints), measured inwards; the pivot is on the track's centre plane.",
        "m",
        ge=0,
        le=1,
    )
    # --- body
    body_radius: float = si_field(
        0.050, "Radius of the cylindrical robot body (electronics housing).", "m", ge=MIN_SIZE, le=1
    )
    body_mass: float = si_field(
        1.964,
        "Mass of the body including the four ring servos and the electronics.",
        "kg",
        gt=0,
        le=100,
    )
    # --- rings
    ring_radius: float = si_field(0.072, "Outer radius of a rotating ring.", "m", ge=MIN_SIZE, le=1)
    ring_pivot_radius: float = si_field(
        0.062,
        "Radius r_p of the arm pivot on a ring (distance from the body axis).",
        "m",
        ge=MIN_SIZE,
        le=1,
    )
    ring_thickness: float = si_field(0.010, "Axial thickness of a ring.", "m", ge=MIN_SIZE, le=0.2)
    ring_mass: float = si_field(0.15, "Mass of one ring.", "kg", gt=0, le=20)
    # --- arms
    arm_length: float = si_field(
        0.053, "Arm length L_a between its ring pivot and the track pivot.", "m", ge=MIN_SIZE, le=1
    )
    arm_width: float = si_field(
        0.016, "Width of an arm (in the cross-section).", "m", ge=MIN_SIZE, le=0.2
    )
    arm_thickness: float = si_field(0.008, "Axial thickness of an arm.", "m", ge=MIN_SIZE, le=0.2)
    arm_mass: float = si_field(0.06, "Mass of one arm.", "kg", gt=0, le=20)
    servo_mass: float = si_field(
        0.068,
        "Mass of one positioning servo (HS-7950TH); the two arm servos are carried by the "
        "front arms, the ring servos are part of body_mass.",
        "kg",
        ge=0,
        le=10,
    )
    axial_gap: float = si_field(
        0.003, "Axial clearance between a track end, the arms and the rings.", "m", ge=0, le=0.1
    )
    # --- joint limits
    ring_min: float = si_field(
        9.0 * _DEG,
        "Lower limit of a ring drive (angle of its arm pivot from straight down towards the "
        "track's side); > 0 keeps a side's pivots on its own half.",
        "rad",
        ge=-math.pi,
        le=math.pi,
    )
    ring_max: float = si_field(
        171.0 * _DEG, "Upper limit of a ring drive.", "rad", ge=-math.pi, le=math.pi
    )
    spread_min: float = si_field(
        46.8 * _DEG,
        "Smallest ring spread φ_front − φ_rear (arm-ring stop; largest extension).",
        "rad",
        gt=0,
        lt=math.pi,
    )
    spread_max: float = si_field(
        77 * _DEG,
        "Largest ring spread φ_front − φ_rear (arm-ring stop; smallest extension).",
        "rad",
        gt=0,
        lt=math.pi,
    )
    arm_min: float = si_field(
        -90 * _DEG,
        "Lower limit of an arm drive (track relative to its front arm).",
        "rad",
        ge=-math.pi,
        le=math.pi,
    )
    arm_max: float = si_field(
        90 * _DEG, "Upper limit of an arm drive.", "rad", ge=-math.pi, le=math.pi
    )

    @model_validator(mode="after")
    def _consistent(self) -> Mechanism:
        if self.ring_pivot_radius <= self.body_radius:
            raise ValueError("ring_pivot_radius must be larger than body_radius")
        if self.ring_radius < self.ring_pivot_radius:
            raise ValueError("ring_radius must be at least ring_pivot_radius")
        if self.track_length < self.track_height:
            raise FieldError(
                ("track_length",),
                "track_length: must be at least track_height (the ends are rounded with "
                "radius track_height/2)",
            )
        if self.pivot_height > self.track_height:
            raise ValueError("pivot_height must lie within the track (<= track_height)")
        if self.sprocket_radius > self.track_height / 2:
            raise ValueError("sprocket_radius must fit in the track (<= track_height/2)")
        for lo, hi in (
            ("ring_min", "ring_max"),
            ("spread_min", "spread_max"),
            ("arm_min", "arm_max"),
        ):
            if getattr(self, lo) >= getattr(self, hi):
                raise ValueError(f"{lo} must be smaller than {hi}")
        if self.arm_length <= self.ring_pivot_radius * math.sin(self.spread_max / 2):
            raise ValueError(
                "arm_length must exceed ring_pivot_radius·sin(spread_max/2) so that the "
                "five-bar loop closes over the whole spread range"
            )
        return self

    # ------------------------------------------------------------ derived layout
    @property
    def roller_radius(self) -> float:
        """Radius of the rounded track ends (sprocket + belt), ``track_height/2``."""
        return self.track_height / 2

    def axial_positions(self) -> dict[str, float]:
        """x of the slab centres at the front end (the rear end is mirrored, same order):
        track end | gap | left arm | gap | right arm | gap | left ring | right ring."""
        g, ta, tr = self.axial_gap, self.arm_thickness, self.ring_thickness
        e = self.track_length / 2
        return {
            "left_arm": e + g + ta / 2,
            "right_arm": e + 2 * g + 1.5 * ta,
            "left_ring": e + 3 * g + 2 * ta + tr / 2,
            "right_ring": e + 3 * g + 2 * ta + 1.5 * tr,
            "body_half_length": e + 3 * g + 2 * ta + 2 * tr,
        }

    @property
    def body_length(self) -> float:
        return 2 * self.axial_positions()["body_half_length"]

    @property
    def total_mass(self) -> float:
        return (
            self.body_mass
            + 4 * self.ring_mass
            + 4 * self.arm_mass
            + 2 * self.servo_mass
            + 2 * self.track_mass
        )

    def rho_from_half_spread(self, delta):
        """|BQ| for the half spread Δ (vectorized)."""
        rp, la = self.ring_pivot_radius, self.arm_length
        d = np.asarray(delta, dtype=float)
        return rp * np.cos(d) + np.sqrt(np.maximum(la**2 - (rp * np.sin(d)) ** 2, 0.0))

    def half_spread_from_rho(self, rho):
        """Δ for a pivot distance ρ (law of cosines; NaN where unreachable)."""
        rp, la = self.ring_pivot_radius, self.arm_length
        rho = np.asarray(rho, dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            c = (rp**2 + rho**2 - la**2) / (2 * rp * rho)
            out = np.arccos(np.where(np.abs(c) <= 1.0, c, np.nan))
        return out

    @property
    def rho_range(self) -> tuple[float, float]:
        """(ρ_min, ρ_max) of the track pivot over the spread limits."""
        return (
            float(self.rho_from_half_spread(self.spread_max / 2)),
            float(self.rho_from_half_spread(self.spread_min / 2)),
        )


class Joints(BaseModel):
    """The six positioning drive angles (rad); names = URDF/MJCF joint names = API names.

    Ring drives: angle of the ring's arm pivot from straight down towards the track's own
    side (left ring: about +x, right ring: about −x).  Arm drives: rotation of the track
    about its pivot axis relative to the front arm.  Defaults: the studio's resting pose in
    a Ø250 mm horizontal pipe (``docs/mechanism.md``).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    left_front_ring: float = si_field(1.7777, "Left front ring drive.", "rad", ge=-10, le=10)
    left_rear_ring: float = si_field(0.5069, "Left rear ring drive.", "rad", ge=-10, le=10)
    left_arm: float = si_field(
        0.6723, "Left arm drive (track relative to the front arm).", "rad", ge=-10, le=10
    )
    right_front_ring: float = si_field(1.7777, "Right front ring drive.", "rad", ge=-10, le=10)
    right_rear_ring: float = si_field(0.5069, "Right rear ring drive.", "rad", ge=-10, le=10)
    right_arm: float = si_field(
        0.6723, "Right arm drive (track relative to the front arm).", "rad", ge=-10, le=10
    )

    def as_array(self) -> np.ndarray:
        return np.array([getattr(self, n) for n in JOINT_NAMES], dtype=float)

    @classmethod
    def from_array(cls, values) -> Joints:
        v = np.asarray(values, dtype=float).reshape(6)
        return cls(**{n: float(x) for n, x in zip(JOINT_NAMES, v, strict=True)})

    @classmethod
    def symmetric(cls, front_ring: float, rear_ring: float, arm: float) -> Joints:
        """Mirror-symmetric joints (left = right)."""
        return cls(
            left_front_ring=front_ring,
            left_rear_ring=rear_ring,
            left_arm=arm,
            right_front_ring=front_ring,
            right_rear_ring=rear_ring,
            right_arm=arm,
        )


def joint_limits(mech: Mechanism) -> dict[str, tuple[float, float]]:
    """Box limits ``(lo, hi)`` of the six drives.  The ring spread of each side is limited
    as well (:func:`spread_limits`), because it is the arm-ring stop of the passive pivots."""
    out = {}
    for name in JOINT_NAMES:
        if DRIVE_KINDS[name] == "ring":
            out[name] = (mech.ring_min, mech.ring_max)
        else:
            out[name] = (mech.arm_min, mech.arm_max)
    return out


def spread_limits(mech: Mechanism) -> tuple[float, float]:
    """Limits of ``<side>_front_ring − <side>_rear_ring``."""
    return (mech.spread_min, mech.spread_max)


def _deg(x: float) -> str:
    return f"{math.degrees(x):.2f}°"


def check_joints(mech: Mechanism, joints: Joints | np.ndarray, *, tol: float = 1e-9) -> None:
    """:class:`FieldError` at ``("joints", <drive>)`` if a drive is outside its limits or NaN."""
    q = joints.as_array() if isinstance(joints, Joints) else np.asarray(joints, dtype=float)
    if q.shape != (6,):
        raise FieldError(
            ("joints",), f"joints: expected 6 values ({', '.join(JOINT_NAMES)}), got {q.shape}"
        )
    lim = joint_limits(mech)
    for name, v in zip(JOINT_NAMES, q, strict=True):
        lo, hi = lim[name]
        if not math.isfinite(v):
            raise FieldError(("joints", name), f"{name}: {v} is not a finite angle")
        if v < lo - tol or v > hi + tol:
            raise FieldError(
                ("joints", name),
                f"{name}: {_deg(v)} is outside the joint limits [{_deg(lo)}, {_deg(hi)}]",
            )
    lo, hi = spread_limits(mech)
    for side, (f, r) in (("left", (q[0], q[1])), ("right", (q[3], q[4]))):
        s = f - r
        if s < lo - tol or s > hi + tol:
            raise FieldError(
                ("joints", f"{side}_front_ring"),
                f"{side}_front_ring: the ring spread {side}_front_ring − {side}_rear_ring = "
                f"{_deg(s)} is outside the arm-ring stops [{_deg(lo)}, {_deg(hi)}]",
            )


def joints_within_limits(mech: Mechanism, q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Vectorized limit test of joint rows ``(N, 6)`` → bool ``(N,)``; a value that is not
    finite fails its bounds (NaN compares false, ±inf is beyond one of them)."""
    q = np.asarray(q, dtype=float)
    lim = joint_limits(mech)
    ok = np.ones(q.shape[:-1], dtype=bool)
    for k, name in enumerate(JOINT_NAMES):
        lo, hi = lim[name]
        ok &= (q[..., k] >= lo - tol) & (q[..., k] <= hi + tol)
    lo, hi = spread_limits(mech)
    for f, r in ((0, 1), (3, 4)):
        s = q[..., f] - q[..., r]
        ok &= (s >= lo - tol) & (s <= hi + tol)
    return ok


# ----------------------------------------------------------------------------- loop
@dataclass(frozen=True)
class LoopState:
    """Solved five-bar of one side (arrays of the broadcast shape).  2D quantities are in the
    side's mirrored cross-section (a outward, b up); body-frame y = sign·a, z = b."""

    mu: np.ndarray  # direction of Q
    delta: np.ndarray  # half spread
    rho: np.ndarray  # |BQ|
    beta: np.ndarray  # arm angle to BQ
    tau: np.ndarray  # track normal direction
    q: np.ndarray  # (..., 2) pivot Q
    p_front: np.ndarray  # (..., 2) front ring pivot
    p_rear: np.ndarray  # (..., 2) rear ring pivot
    front_pivot: np.ndarray  # passive ψ_f
    rear_pivot: np.ndarray  # passive ψ_r
    rear_track: np.ndarray  # passive θ_r (track relative to the rear arm)


def _u(a):
    return np.stack([np.sin(a), -np.cos(a)], axis=-1)


def solve_loop(mech: Mechanism, front_ring, rear_ring, arm) -> LoopState:
    """Closed-form solution of one side's five-bar (module docstring), vectorized."""
    phi_f = np.asarray(front_ring, dtype=float)
    phi_r = np.asarray(rear_ring, dtype=float)
    theta = np.asarray(arm, dtype=float)
    rp, la = mech.ring_pivot_radius, mech.arm_length
    mu = 0.5 * (phi_f + phi_r)
    delta = 0.5 * (phi_f - phi_r)
    h = rp * np.sin(delta)
    root = np.sqrt(np.maximum(la**2 - h**2, 0.0))
    rho = rp * np.cos(delta) + root
    beta = np.arctan2(h, root)
    tau = mu - beta + theta
    return LoopState(
        mu=mu,
        delta=delta,
        rho=rho,
        beta=beta,
        tau=tau,
        q=rho[..., None] * _u(mu),
        p_front=rp * _u(phi_f),
        p_rear=rp * _u(phi_r),
        front_pivot=-(beta + delta),
        rear_pivot=beta + delta,
        rear_track=theta - 2 * beta,
    )


def joints_for_track_pose(mech: Mechanism, mu, rho, tau):
    """Inverse of :func:`solve_loop`: drive angles ``(φ_f, φ_r, θ)`` that put the track pivot
    at direction μ, distance ρ with the running-surface normal τ (NaN where ρ is not
    reachable by the five-bar).  Vectorized."""
    mu = np.asarray(mu, dtype=float)
    tau = np.asarray(tau, dtype=float)
    delta = mech.half_spread_from_rho(rho)
    h = mech.ring_pivot_radius * np.sin(delta)
    beta = np.arctan2(h, np.sqrt(np.maximum(mech.arm_length**2 - h**2, 0.0)))
    return mu + delta, mu - delta, tau - mu + beta


# ----------------------------------------------------------------------------- tree
@dataclass(frozen=True)
class JointSpec:
    """One joint of the kinematic tree (URDF convention): the child frame is
    ``origin · R(axis, q)`` in the parent frame; ``origin`` is a 4×4 at q = 0."""

    name: str
    parent: str
    child: str
    origin: np.ndarray
    axis: tuple[float, float, float]
    lower: float
    upper: float
    actuated: bool


@dataclass(frozen=True)
class LoopClosure:
    """A revolute loop closure: ``point_a`` in ``link_a`` and ``point_b`` in ``link_b``
    coincide and the links turn relative to each other about ``axis`` (in both frames)."""

    name: str
    link_a: str
    link_b: str
    point_a: tuple[float, float, float]
    point_b: tuple[float, float, float]
    axis: tuple[float, float, float]


LINKS: tuple[str, ...] = ("body",) + tuple(
    f"{s}_{k}" for s in SIDES for k in ("front_ring", "rear_ring", "front_arm", "rear_arm", "track")
)


def kinematic_tree(mech: Mechanism) -> list[JointSpec]:
    """Joints of the spanning tree (6 drives + 4 passive pivots); see the module docstring.
    Frames: ring links at the ring centre on the body axis; arm links at their ring pivot;
    track links on the pivot axis Q at mid-length.  Passive pivots are limited to the
    arm-ring stops, the loop closure is :func:`loop_closures`."""
    ax = mech.axial_positions()
    rp, la = mech.ring_pivot_radius, mech.arm_length
    lo_b = _beta_plus_delta(mech, mech.spread_min / 2)
    hi_b = _beta_plus_delta(mech, mech.spread_max / 2)
    lim = joint_limits(mech)
    out: list[JointSpec] = []
    for side in SIDES:
        s = SIDE_SIGN[side]
        axis = (s, 0.0, 0.0)
        xr, xa = ax[f"{side}_ring"], ax[f"{side}_arm"]
        for end, sign in (("front", 1.0), ("rear", -1.0)):
            ring = f"{side}_{end}_ring"
            arm_link = f"{side}_{end}_arm"
            out.append(
                JointSpec(
                    ring, "body", ring, transform(None, (sign * xr, 0, 0)), axis, *lim[ring], True
                )
            )
            plo, phi = (-hi_b, -lo_b) if end == "front" else (lo_b, hi_b)
            out.append(
                JointSpec(
                    f"{side}_{end}_pivot",
                    ring,
                    arm_link,
                    transform(None, (sign * (xa - xr), 0, -rp)),
                    axis,
                    plo,
                    phi,
                    False,
                )
            )
        out.append(
            JointSpec(
                f"{side}_arm",
                f"{side}_front_arm",
                f"{side}_track",
                transform(None, (-xa, 0, -la)),
                axis,
                *lim[f"{side}_arm"],
                True,
            )
        )
    return out


@functools.lru_cache(maxsize=16)
def driven_links(mech: Mechanism) -> Mapping[str, str]:
    """Drive name → the link it turns (ring drives their ring, arm drives the track), from
    :func:`kinematic_tree`; cached per mechanism (a scene coloured by drive asks at every
    redraw), read-only."""
    return MappingProxyType({j.name: j.child for j in kinematic_tree(mech) if j.actuated})


def _beta_plus_delta(mech: Mechanism, delta: float) -> float:
    h = mech.ring_pivot_radius * math.sin(delta)
    return math.atan2(h, math.sqrt(mech.arm_length**2 - h**2)) + delta


def loop_closures(mech: Mechanism) -> list[LoopClosure]:
    """The two loop closures: rear arm tip ≡ track rear pivot, revolute about x."""
    ax = mech.axial_positions()
    out = []
    for side in SIDES:
        s = SIDE_SIGN[side]
        xa = ax[f"{side}_arm"]
        out.append(
            LoopClosure(
                f"{side}_rear_closure",
                f"{side}_rear_arm",
                f"{side}_track",
                (0.0, 0.0, -mech.arm_length),
                (-xa, 0.0, 0.0),
                (s, 0.0, 0.0),
            )
        )
    return out


def _as_q(joints) -> np.ndarray:
    q = joints.as_array() if isinstance(joints, Joints) else np.asarray(joints, dtype=float)
    if q.shape != (6,):
        raise FieldError(("joints",), f"joints: expected 6 values, got shape {q.shape}")
    return q


def joint_values(mech: Mechanism, joints) -> dict[str, float]:
    """All joint values of the tree, drives and solved passive joints."""
    q = _as_q(joints)
    out = {n: float(v) for n, v in zip(JOINT_NAMES, q, strict=True)}
    for k, side in enumerate(SIDES):
        st = solve_loop(mech, q[3 * k], q[3 * k + 1], q[3 * k + 2])
        out[f"{side}_front_pivot"] = float(st.front_pivot)
        out[f"{side}_rear_pivot"] = float(st.rear_pivot)
        out[f"{side}_rear_closure"] = float(st.rear_track)
    return out


def link_transforms(mech: Mechanism, joints) -> dict[str, np.ndarray]:
    """4×4 pose of every link in the body frame, by walking :func:`kinematic_tree` with the
    drive angles and the solved passive angles."""
    values = joint_values(mech, joints)
    poses = {"body": np.eye(4)}
    for j in kinematic_tree(mech):
        R = rot_x(j.axis[0] * values[j.name])
        poses[j.child] = poses[j.parent] @ j.origin @ transform(R)
    return poses


# ----------------------------------------------------------------------------- parts
_COLORS = {
    "body": (90, 110, 140),
    "ring": (200, 160, 60),
    "arm": (170, 170, 175),
    "track": (40, 40, 40),
    "roller": (70, 70, 70),
}


def robot_parts(mech: Mechanism, joints) -> list[Part]:
    """All parts (boxes/cylinders) with their poses in the body frame, masses and inertia."""
    poses = link_transforms(mech, joints)
    to_x = rot_y(math.pi / 2)  # cylinder axis z -> body x
    parts = [
        Part(
            "body",
            "body",
            "cylinder",
            (mech.body_radius, mech.body_length),
            transform(to_x),
            mech.body_mass,
            cylinder_inertia(mech.body_mass, mech.body_radius, mech.body_length),
            "body",
            _COLORS["body"],
        )
    ]
    ring_in = mech.body_radius
    L, w, H = mech.track_length, mech.track_width, mech.track_height
    rr = mech.roller_radius
    box_len = L - 2 * rr
    v_box = box_len * w * H
    v_roll = math.pi * rr**2 * w
    m_box = mech.track_mass * v_box / (v_box + 2 * v_roll)
    m_roll = mech.track_mass * v_roll / (v_box + 2 * v_roll)
    zc = H / 2 - mech.pivot_height  # track centre in the track frame (outward normal = −z)
    for side in SIDES:
        for end in ("front", "rear"):
            ring = f"{side}_{end}_ring"
            parts.append(
                Part(
                    ring,
                    ring,
                    "cylinder",
                    (mech.ring_radius, mech.ring_thickness),
                    poses[ring] @ transform(to_x),
                    mech.ring_mass,
                    annulus_inertia(mech.ring_mass, ring_in, mech.ring_radius, mech.ring_thickness),
                    f"{side} {end} ring",
                    _COLORS["ring"],
                )
            )
        for end in ("front", "rear"):
            arm = f"{side}_{end}_arm"
            m = mech.arm_mass + (mech.servo_mass if end == "front" else 0.0)
            size = (mech.arm_thickness, mech.arm_width, mech.arm_length + mech.arm_width)
            parts.append(
                Part(
                    arm,
                    arm,
                    "box",
                    size,
                    poses[arm] @ transform(None, (0, 0, -mech.arm_length / 2)),
                    m,
                    box_inertia(m, *size),
                    f"{side} {end} arm",
                    _COLORS["arm"],
                )
            )
        T = poses[f"{side}_track"]
        parts.append(
            Part(
                f"{side}_track",
                f"{side}_track",
                "box",
                (box_len, w, H),
                T @ transform(None, (0, 0, zc)),
                m_box,
                box_inertia(m_box, box_len, w, H),
                f"{side} track",
                _COLORS["track"],
            )
        )
        to_y = rot_x(math.pi / 2)  # cylinder axis z -> track y
        for end, sign in (("front", 1.0), ("rear", -1.0)):
            parts.append(
                Part(
                    f"{side}_track_{end}_roller",
                    f"{side}_track",
                    "cylinder",
                    (rr, w),
                    T @ transform(to_y, (sign * box_len / 2, 0, zc)),
                    m_roll,
                    cylinder_inertia(m_roll, rr, w),
                    f"{side} track {end} roller",
                    _COLORS["roller"],
                )
            )
    return parts


def robot_meshes(mech: Mechanism, joints, body_transform: np.ndarray | None = None):
    """``{part name: trimesh.Trimesh}`` in the body frame, or placed by ``body_transform``."""
    out = {}
    for p in robot_parts(mech, joints):
        mesh = part_mesh(p)
        if body_transform is not None:
            mesh.apply_transform(body_transform)
        out[p.name] = mesh
    return out
