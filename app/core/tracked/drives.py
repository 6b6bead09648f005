"""Positioning-drive torques: rigid-body inverse dynamics of the track positioning mechanism.

Paper section 5: the six positioning servos were sized from multibody simulations of three
load cases with "time dependent position input graphs" imposed on three drives.  The studio
computes the same on the mechanism model of ``mechanism.py`` (``docs/mechanism.md``):

* :func:`holding_torques` - static torques of the six drives for N configurations and given
  loads (vectorized, ``(..., 6)`` joint rows → ``(..., 6)`` torques);
* :func:`inverse_dynamics` - the same with drive velocities and accelerations;
* :func:`drive_torques` - a load case (``lift_track``, ``vertical_press``, ``axial_gravity``,
  ``custom``) at a configuration, optionally with a trajectory (per drive a time-position table
  or a motion-function expression of ``time``), peak torque per drive, servo margins.

Closed loops, and how the six torques are well defined
------------------------------------------------------
Per side, body - front ring - front arm - track - rear arm - rear ring - body is a planar
five-bar (all joint axes are parallel to the body axis x).  It has three degrees of freedom,
and the three drives (φ_f, φ_r, θ) are exactly a set of independent coordinates: the passive
angles (front pivot ψ_f, rear pivot ψ_r and the cut rear arm-track joint θ_r) follow in
closed form (:func:`~.mechanism.solve_loop`), and no configuration inside the spread stops is
singular (``arm_length > r_p sin(spread_max/2)`` is a validator of the mechanism).  The drive
torques are then the generalized forces of the drive coordinates by the principle of virtual
work: the passive joints and the loop closure do no work on motions compatible with the loop,
so, with every link k's centre of mass c_k and angle A_k as functions of the drives q,

    τ = Σ_k [ m_k (c̈_k − g)·∂c_k/∂q + I_k Ä_k ∂A_k/∂q ] − Σ_F F·∂p_F/∂q

(the body is fixed; F are external forces at points p_F of the tracks).  This is the same as
solving the spanning tree (10 joints) with the loop-constraint forces λ chosen so that the
four passive joints carry no torque, ``τ_tree = M q̈ + h − Jₑₓₜᵀ F + J_cᵀ λ`` with
``τ_passive = 0``: the tests check it that way in MuJoCo (exported MJCF, ``mj_inverse`` and
the equality constraints' Jacobian).

Because every link turns about x, only the components of forces and points across the body
axis matter and only each link's I_xx (about its centre of mass) enters; every quantity is
computed in a side's mirrored cross-section (a outward, b up; a = ±y), where the right side's
rotations about −x become rotations about +x.  Directions u(α) = (sin α, −cos α); a link with
angle A maps a local point (y_l, z_l) to O + R(A)(±y_l, z_l).  Angles:

    ring_f φ_f,  ring_r φ_r,  front arm μ − β,  rear arm μ + β,  track μ − β + θ
    μ = (φ_f + φ_r)/2,  Δ = (φ_f − φ_r)/2,  sin β = r_p sin Δ / L_a
    β' = dβ/dΔ = r_p cos Δ / √(L_a² − r_p² sin² Δ),  β'' from it (second derivatives for Ä)

Points: P_f = R(φ_f)(0, −r_p), Q = P_f + R(μ − β)(0, −L_a), rear pivot P_r = R(φ_r)(0, −r_p).
Velocity-product terms are exact: d²/dt² R(A)v = R(A)Jv Ä − R(A)v Ȧ².

Sign convention: a drive's torque is the torque it applies to its child link about its joint
axis (left side +x, right side −x), i.e. MuJoCo's ``qfrc_inverse`` of that joint; holding
against gravity gives ``τ = ∂V/∂q``.

Load cases (paper section 5; the robot's weight uses g = 9.81 m/s²):

* ``lift_track`` - body horizontal, upright and fixed, tracks in the air: gravity −z of the
  body frame, no external forces.
* ``vertical_press`` - body axis vertical (climbing: gravity −x), each track pressed on the
  wall with ``payload`` (N) along its running-surface normal at the running-surface centre,
  and the wall friction (along the axis, half the robot's weight per track) carrying the robot.
* ``axial_gravity`` - gravity along the body axis (−x) and ``payload`` (N) on each track's
  running surface, normal to it, at its centre (no wall: the body is held).
* ``custom`` - gravity vector in the body frame and any forces on the tracks.

With all joint axes parallel to the body axis, forces along the axis (gravity in
``vertical_press``/``axial_gravity``, the wall friction) are carried by the bearings and give
no drive torque; and a normal force at the running-surface centre acts through the track's
pivot axis Q, so it loads the ring drives only.  ``vertical_press`` and ``axial_gravity``
therefore give the same drive torques in the studio's model; the result says so.  The paper
(Fig. 5) reports arm drives ≤ 3.6 N·m, body drives ≤ 2 N·m; see :mod:`.servos`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from app.core.errors import FieldError

from .geometry import combine_inertia
from .load_placement import place_loads
from .mechanism import (
    DRIVE_KINDS,
    JOINT_NAMES,
    SIDES,
    Joints,
    Mechanism,
    check_joints,
    joints_within_limits,
    link_transforms,
    robot_parts,
)

__all__ = [
    "DEFAULT_G",
    "LOAD_CASES",
    "MAX_TABLE_ROWS",
    "DriveMotion",
    "DriveTorqueResult",
    "LoadCase",
    "PaperLoadCase",
    "Loads",
    "TorqueSeries",
    "TrackForce",
    "Trajectory",
    "default_payload",
    "demo_trajectory",
    "drive_torques",
    "holding_torques",
    "inverse_dynamics",
    "link_properties",
    "load_case",
    "sample_trajectory",
    "torque_series",
]

DEFAULT_G = 9.81
"""m/s², the value the paper's data imply (``environment.STANDARD_GRAVITY``)."""

MAX_TABLE_ROWS = 10_000
"""Most rows of one drive's time-position table."""
MAX_TRACK_FORCES = 64
"""Most external forces of a custom load case."""
MIN_DT = 1e-6
"""Smallest sample step (s): t_end/dt stays a finite sample count."""

PaperLoadCase = Literal["lift_track", "vertical_press", "axial_gravity"]
"""The paper's load cases (section 5, simulations 1-3): a design's drive set-up takes one."""
LoadCase = Literal[PaperLoadCase, "custom"]
LOAD_CASES: dict[str, str] = {
    "lift_track": "Body horizontal, upright and fixed; the tracks in the air (gravity −z of "
    "the body frame, no external forces). Paper section 5, simulation 1.",
    "vertical_press": "Vertical pipe: body axis vertical (gravity along −x), each track pressed "
    "on the wall with the payload along its running-surface normal at the running-surface "
    "centre, the wall friction (along the axis) carrying the robot's weight. Simulation 2.",
    "axial_gravity": "Gravity along the body axis (−x) and the payload on each track's running "
    "surface, normal to it, at its centre; no wall. Simulation 3.",
    "custom": "Gravity vector in the body frame and explicit forces on the tracks.",
}

_LINKS = ("front_ring", "rear_ring", "front_arm", "rear_arm", "track")
_SIGN = {"left": 1.0, "right": -1.0}


# ----------------------------------------------------------------------------- inputs
def _vec3(description: str):
    return Field(description=description, min_length=3, max_length=3)


class TrackForce(BaseModel):
    """An external force on one track: ``force`` (N) and its point of application ``point``
    (m, in the track frame: origin on the pivot axis Q at mid-length, x along the body, the
    running surface at z = −pivot_height, outward normal −z).  ``frame`` says in which frame
    the force vector is given (``track``: turns with the track; ``body``: fixed direction)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    side: Literal["left", "right"]
    force: tuple[float, float, float] = Field(
        description="Force vector (N).", json_schema_extra={"unit": "N"}
    )
    point: tuple[float, float, float] | None = Field(
        None,
        description="Point of application in the track frame (m); default the running-surface "
        "centre (0, 0, −pivot_height).",
        json_schema_extra={"unit": "m"},
    )
    frame: Literal["track", "body"] = Field("track", description="Frame of the force vector.")

    @model_validator(mode="after")
    def _finite(self) -> TrackForce:
        for name in ("force", "point"):
            v = getattr(self, name)
            if v is not None and not all(math.isfinite(x) and abs(x) <= 1e6 for x in v):
                raise FieldError((name,), f"{name}: components must be finite and within ±1e6")
        return self


class Loads(BaseModel):
    """Gravity (m/s², body frame) and the external forces on the tracks."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    gravity: tuple[float, float, float] = Field(
        (0.0, 0.0, -DEFAULT_G),
        description="Gravitational acceleration in the body frame (m/s²).",
        json_schema_extra={"unit": "m/s²"},
    )
    track_forces: tuple[TrackForce, ...] = Field(
        (), max_length=MAX_TRACK_FORCES, description="External forces on the tracks."
    )
    description: str = Field("", max_length=2000)

    @field_validator("track_forces", mode="before")
    @classmethod
    def _few_forces(cls, value: Any) -> Any:
        # A variadic tuple validates (and reports) every item before its max_length applies:
        # refuse a long list before that, so 10⁶ items cost no 10⁶ errors.
        if isinstance(value, list | tuple) and len(value) > MAX_TRACK_FORCES:
            raise ValueError(f"at most {MAX_TRACK_FORCES} track forces, not {len(value)}")
        return value

    @model_validator(mode="after")
    def _finite(self) -> Loads:
        if not all(math.isfinite(x) and abs(x) <= 1e3 for x in self.gravity):
            raise FieldError(
                ("gravity",), "gravity: components must be finite and within ±1000 m/s²"
            )
        return self


def default_payload(mech: Mechanism, g: float = DEFAULT_G) -> float:
    """Default pressing force per track (N): the robot's weight.  The paper gives no payload
    figure for the Microtrac module; the robot's weight per track is the order of force a
    vertical pipe needs (``traction.py``: μ·2N ≥ W·SF, e.g. μ = 0.5, SF = 1)."""
    return mech.total_mass * g


def load_case(
    name: str, mech: Mechanism, payload: float | None = None, *, g: float = DEFAULT_G
) -> Loads:
    """The paper's load cases as :class:`Loads` (module docstring); ``custom`` → gravity −z."""
    if name not in LOAD_CASES:
        raise FieldError(
            ("load_case",), f"load_case: {name!r} is not one of {', '.join(LOAD_CASES)}"
        )
    if payload is not None and not (math.isfinite(payload) and 0 <= payload <= 1e5):
        raise FieldError(("payload",), f"payload: {payload} must be within [0, 1e5] N")
    P = default_payload(mech, g) if payload is None else float(payload)
    centre = (0.0, 0.0, -mech.pivot_height)
    if name == "lift_track":
        return Loads(gravity=(0.0, 0.0, -g), description=LOAD_CASES[name])
    if name == "custom":
        return Loads(gravity=(0.0, 0.0, -g), description=LOAD_CASES[name])
    forces = [TrackForce(side=s, force=(0.0, 0.0, P), point=centre) for s in SIDES]
    if name == "vertical_press":
        share = mech.total_mass * g / 2
        forces += [
            TrackForce(side=s, force=(share, 0.0, 0.0), point=centre, frame="body") for s in SIDES
        ]
    return Loads(gravity=(-g, 0.0, 0.0), track_forces=tuple(forces), description=LOAD_CASES[name])


# ----------------------------------------------------------------------------- link data
@dataclass(frozen=True)
class LinkProps:
    """Mass, centre of mass (link frame, 3D) and inertia about it (link frame) of one link."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@lru_cache(maxsize=64)
def link_properties(mech: Mechanism) -> dict[str, LinkProps]:
    """Per link of :data:`~.mechanism.LINKS`: mass, centre of mass and inertia in the link
    frame (from ``robot_parts``; they do not depend on the configuration)."""
    joints = Joints()
    poses = link_transforms(mech, joints)
    parts = robot_parts(mech, joints)
    out = {}
    for link in poses:
        m, com, inertia = combine_inertia([p for p in parts if p.link == link], poses[link])
        out[link] = LinkProps(float(m), np.asarray(com, float), np.asarray(inertia, float))
    return out


# ----------------------------------------------------------------------------- kinematics
def _rot(c, s, v):
    """R(A) v for cos/sin arrays (...,) and v (..., 2) or (2,)."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 0] * c - v[..., 1] * s, v[..., 0] * s + v[..., 1] * c], axis=-1)


def _perp(v):
    v = np.asarray(v, dtype=float)
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


class _Side:
    """Angles, their gradients and rates of one side's five-bar (mirrored cross-section)."""

    def __init__(self, mech: Mechanism, q, qd=None, qdd=None):
        rp, la = mech.ring_pivot_radius, mech.arm_length
        phi_f, phi_r, th = q[..., 0], q[..., 1], q[..., 2]
        mu = 0.5 * (phi_f + phi_r)
        delta = 0.5 * (phi_f - phi_r)
        sd, cd = np.sin(delta), np.cos(delta)
        h = rp * sd
        root = np.sqrt(np.maximum(la**2 - h**2, 1e-300))
        beta = np.arctan2(h, root)
        b1 = rp * cd / root  # dβ/dΔ
        b2 = -rp * sd / root + rp**3 * cd**2 * sd / root**3  # d²β/dΔ²
        shape = phi_f.shape
        dD = np.array([0.5, -0.5, 0.0])

        def grad(const, kappa):
            g = np.broadcast_to(np.asarray(const, float), (*shape, 3)).copy()
            if kappa:
                g += kappa * b1[..., None] * dD
            return g

        spec = {
            "front_ring": (phi_f, (1.0, 0.0, 0.0), 0),
            "rear_ring": (phi_r, (0.0, 1.0, 0.0), 0),
            "front_arm": (mu - beta, (0.5, 0.5, 0.0), -1),
            "rear_arm": (mu + beta, (0.5, 0.5, 0.0), 1),
            "track": (mu - beta + th, (0.5, 0.5, 1.0), -1),
        }
        self.angle, self.grad, self.cos, self.sin = {}, {}, {}, {}
        self.rate, self.acc = {}, {}
        dyn = qd is not None
        if dyn:
            delta_dot = 0.5 * (qd[..., 0] - qd[..., 1])
        for k, (a, const, kappa) in spec.items():
            self.angle[k] = a
            self.grad[k] = grad(const, kappa)
            self.cos[k], self.sin[k] = np.cos(a), np.sin(a)
            if dyn:
                self.rate[k] = np.einsum("...j,...j->...", self.grad[k], qd)
                acc = np.einsum("...j,...j->...", self.grad[k], qdd)
                if kappa:
                    acc = acc + kappa * b2 * delta_dot**2
                self.acc[k] = acc
        self.dynamic = dyn
        self.rp, self.la = rp, la

    def point(self, terms):
        """A point Σ R(A_k) v_k: position (...,2), Jacobian (...,2,3), acceleration or None."""
        p = 0.0
        J = 0.0
        acc = 0.0 if self.dynamic else None
        for k, v in terms:
            rv = _rot(self.cos[k], self.sin[k], v)
            rjv = _perp(rv)  # R(A) J v = J R(A) v
            p = p + rv
            J = J + rjv[..., :, None] * self.grad[k][..., None, :]
            if self.dynamic:
                acc = acc + rjv * self.acc[k][..., None] - rv * self.rate[k][..., None] ** 2
        return p, J, acc

    def link_terms(self, link: str, local) -> list:
        """Terms of a point given in ``link``'s mirrored local coordinates (y_l, z_l)."""
        origin = {
            "front_ring": [],
            "rear_ring": [],
            "front_arm": [("front_ring", (0.0, -self.rp))],
            "rear_arm": [("rear_ring", (0.0, -self.rp))],
            "track": [("front_ring", (0.0, -self.rp)), ("front_arm", (0.0, -self.la))],
        }[link]
        return [*origin, (link, local)]


def _as_rows(q, name: str = "q") -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 6:
        raise FieldError(
            (name,), f"{name}: expected a trailing dimension of 6 drives, got {q.shape}"
        )
    return q


def _generalized(mech: Mechanism, q, qd, qdd, loads: Loads) -> np.ndarray:
    props = link_properties(mech)
    g = np.asarray(loads.gravity, dtype=float)
    out = np.zeros(np.broadcast_shapes(q.shape, () if qd is None else qd.shape))
    for k, side in enumerate(SIDES):
        s = _SIGN[side]
        sl = slice(3 * k, 3 * k + 3)
        st = _Side(
            mech,
            q[..., sl],
            None if qd is None else qd[..., sl],
            None if qdd is None else qdd[..., sl],
        )
        g2 = np.array([s * g[1], g[2]])
        tau = 0.0
        for link in _LINKS:
            lp = props[f"{side}_{link}"]
            local = (s * lp.com[1], lp.com[2])
            _, J, acc = st.point(st.link_terms(link, local))
            lin = -lp.mass * g2 if acc is None else lp.mass * (acc - g2)
            tau = tau + np.einsum("...i,...ij->...j", np.broadcast_to(lin, J.shape[:-1]), J)
            if st.dynamic:
                tau = tau + (lp.inertia[0, 0] * st.acc[link])[..., None] * st.grad[link]
        for f in loads.track_forces:
            if f.side != side:
                continue
            pt = f.point if f.point is not None else (0.0, 0.0, -mech.pivot_height)
            _, J, _ = st.point(st.link_terms("track", (s * pt[1], pt[2])))
            F2 = np.array([s * f.force[1], f.force[2]])
            if f.frame == "track":
                F2 = _rot(st.cos["track"], st.sin["track"], F2)
            tau = tau - np.einsum("...i,...ij->...j", np.broadcast_to(F2, J.shape[:-1]), J)
        out[..., sl] = tau
    return out


def holding_torques(mech: Mechanism, q, loads: Loads | None = None) -> np.ndarray:
    """Static torques (N·m) of the six drives holding configurations ``q`` (``(..., 6)``,
    :data:`~.mechanism.JOINT_NAMES` order) against ``loads`` (default: ``lift_track``)."""
    q = _as_rows(q)
    loads = loads if loads is not None else load_case("lift_track", mech)
    return _generalized(mech, q, None, None, loads)


def inverse_dynamics(mech: Mechanism, q, qd, qdd, loads: Loads | None = None) -> np.ndarray:
    """Drive torques (N·m) for positions, velocities and accelerations of the six drives
    (each ``(..., 6)``; the body is fixed) under ``loads`` (default ``lift_track``)."""
    q, qd, qdd = _as_rows(q), _as_rows(qd, "qd"), _as_rows(qdd, "qdd")
    shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
    q, qd, qdd = (np.broadcast_to(x, shape) for x in (q, qd, qdd))
    loads = loads if loads is not None else load_case("lift_track", mech)
    return _generalized(mech, q, qd, qdd, loads)


# ----------------------------------------------------------------------------- trajectories
class DriveMotion(BaseModel):
    """Imposed motion of one drive: a motion-function ``expression`` of ``time`` (rad), or a
    time-position ``table`` ``[[t, q], ...]`` (s, rad) interpolated by a clamped cubic spline
    (``spline``: C², at rest at both ends) or ``pchip`` (C¹, no overshoot); outside the
    table the end values are held."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    expression: str | None = Field(None, min_length=1, max_length=4000)
    table: list[tuple[float, float]] | None = Field(None, min_length=2, max_length=MAX_TABLE_ROWS)
    interpolation: Literal["spline", "pchip"] = "spline"

    @model_validator(mode="after")
    def _one(self) -> DriveMotion:
        if (self.expression is None) == (self.table is None):
            raise FieldError(
                ("expression",), "expression: give exactly one of 'expression' or 'table'"
            )
        if self.table is not None:
            t = np.array([r[0] for r in self.table])
            v = np.array([r[1] for r in self.table])
            if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
                raise FieldError(("table",), "table: times and positions must be finite")
            if np.any(np.diff(t) <= 0):
                raise FieldError(("table",), "table: times must be strictly increasing")
            if np.any(np.abs(v) > 10):
                raise FieldError(("table",), "table: positions are angles in rad within ±10")
        return self


class Trajectory(BaseModel):
    """Imposed drive motions over ``[0, t_end]`` sampled every ``dt``; drives not listed stay
    at the configuration's value."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    t_end: float = Field(gt=0, le=3600, allow_inf_nan=False, description="Duration (s).")
    dt: float = Field(0.01, ge=MIN_DT, le=10, allow_inf_nan=False, description="Sample step (s).")
    drives: dict[
        Literal[
            "left_front_ring",
            "left_rear_ring",
            "left_arm",
            "right_front_ring",
            "right_rear_ring",
            "right_arm",
        ],
        DriveMotion,
    ] = Field(min_length=1, description="Imposed motions by drive name.")

    @property
    def samples(self) -> int:
        return int(round(self.t_end / self.dt)) + 1


@dataclass(frozen=True)
class TorqueSeries:
    """Drive positions, rates, accelerations and torques at the sample times ``t``;
    arrays ``(n, 6)`` in :data:`~.mechanism.JOINT_NAMES` order."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    torque: np.ndarray
    warnings: tuple[str, ...] = ()

    @property
    def peak(self) -> np.ndarray:
        return np.max(np.abs(self.torque), axis=0)

    @property
    def peak_time(self) -> np.ndarray:
        return self.t[np.argmax(np.abs(self.torque), axis=0)]

    def to_dict(self) -> dict:
        return {
            "t": self.t.tolist(),
            "torques": {n: self.torque[:, k].tolist() for k, n in enumerate(JOINT_NAMES)},
            "positions": {n: self.q[:, k].tolist() for k, n in enumerate(JOINT_NAMES)},
            "peak_time": {n: float(x) for n, x in zip(JOINT_NAMES, self.peak_time, strict=True)},
            "warnings": list(self.warnings),
        }


_FD_STEP = 1e-4  # s, central differences of motion functions


def _motion_values(motion: DriveMotion, t: np.ndarray):
    """q, q̇, q̈ of one drive motion at times t, and warnings."""
    if motion.table is not None:
        from scipy.interpolate import CubicSpline, PchipInterpolator

        tt = np.array([r[0] for r in motion.table])
        vv = np.array([r[1] for r in motion.table])
        if motion.interpolation == "spline":
            f = CubicSpline(tt, vv, bc_type="clamped")
        else:
            f = PchipInterpolator(tt, vv)
        tc = np.clip(t, tt[0], tt[-1])
        inside = (t >= tt[0]) & (t <= tt[-1])
        q = f(tc)
        qd = np.where(inside, f(tc, 1), 0.0)
        qdd = np.where(inside, f(tc, 2), 0.0)
        return q, qd, qdd, []
    from app.core.motion import compile_expression

    fn = compile_expression(motion.expression)
    h = _FD_STEP
    stack = np.concatenate([t - h, t, t + h])
    values, warnings = fn.evaluate(stack)
    lo, mid, hi = np.split(values, 3)
    qd = (hi - lo) / (2 * h)
    qdd = (hi - 2 * mid + lo) / h**2
    return mid, qd, qdd, list(warnings)


def sample_trajectory(
    mech: Mechanism, joints: Joints, traj: Trajectory, *, max_samples: int | None = None
):
    """``(t, q, q̇, q̈, warnings)`` of the imposed motions; ``ValueError`` naming the drive
    if a position leaves the joint limits (or the ring spread its stops)."""
    n = traj.samples
    if max_samples is not None and n > max_samples:
        raise FieldError(
            ("trajectory", "dt"), f"dt: t_end/dt gives {n} samples; at most {max_samples}"
        )
    t = np.linspace(0.0, traj.t_end, n)
    base = joints.as_array()
    q = np.tile(base, (n, 1))
    qd = np.zeros((n, 6))
    qdd = np.zeros((n, 6))
    warnings: list[str] = []
    for name, motion in traj.drives.items():
        k = JOINT_NAMES.index(name)
        try:
            q[:, k], qd[:, k], qdd[:, k], w = _motion_values(motion, t)
        except ValueError as exc:  # motion syntax / evaluation errors
            raise FieldError(("trajectory", "drives", name), f"{name}: {exc}") from None
        warnings += [f"{name}: {x}" for x in w]
    ok = joints_within_limits(mech, q)
    if not np.all(ok):
        i = int(np.flatnonzero(~ok)[0])
        try:
            check_joints(mech, q[i])
        except FieldError as exc:
            drive = ("trajectory", "drives", exc.loc[-1])
            raise FieldError(drive, f"{exc} at time = {t[i]:.6g} s") from None
        raise ValueError(f"joints outside their limits at time = {t[i]:.6g} s")  # pragma: no cover
    return t, q, qd, qdd, warnings


def torque_series(
    mech: Mechanism,
    joints: Joints,
    traj: Trajectory,
    loads: Loads | None = None,
    *,
    max_samples: int | None = None,
) -> TorqueSeries:
    """Drive torques along a trajectory (inverse dynamics at every sample)."""
    t, q, qd, qdd, warnings = sample_trajectory(mech, joints, traj, max_samples=max_samples)
    tau = inverse_dynamics(mech, q, qd, qdd, loads)
    return TorqueSeries(t, q, qd, qdd, tau, tuple(warnings))


def demo_trajectory(
    mech: Mechanism, joints: Joints | None = None, t_end: float = 6.0
) -> Trajectory:
    """A trajectory in the spirit of paper Fig. 4 (three drives of the left track move):
    from ``joints`` (default: the resting pose) the left track is swung up and out to the
    side of the body, extended and rolled, with smooth ``STEP`` motions over ``t_end`` s."""
    j = joints or Joints()
    q = j.as_array()
    lo_s, hi_s = mech.spread_min, mech.spread_max
    spread = 0.5 * (lo_s + hi_s)
    mean = math.radians(110.0)
    f_goal = min(mean + spread / 2, mech.ring_max - 1e-3)
    r_goal = max(f_goal - spread, mech.ring_min + 1e-3)
    a_goal = min(max(math.radians(30.0), mech.arm_min), mech.arm_max)
    T = t_end

    def step(a: float, b: float) -> str:
        return f"STEP(time, 0, {a!r}, {T * 0.8!r}, {b!r})"

    return Trajectory(
        t_end=T,
        dt=T / 300,
        drives={
            "left_front_ring": DriveMotion(expression=step(float(q[0]), f_goal)),
            "left_rear_ring": DriveMotion(expression=step(float(q[1]), r_goal)),
            "left_arm": DriveMotion(expression=step(float(q[2]), a_goal)),
        },
    )


# ----------------------------------------------------------------------------- result
@dataclass(frozen=True)
class DriveTorqueResult:
    """Result of :func:`drive_torques`.  ``torque``: static holding torques at ``joints``
    (signed, N·m); ``peak``: max |τ| over the trajectory (= |torque| without one)."""

    joints: Joints
    load_case: str
    loads: Loads
    payload: float | None
    torque: np.ndarray
    peak: np.ndarray
    total_mass: float
    series: TorqueSeries | None
    ratings: list = field(default_factory=list)
    limiting_drive: str | None = None
    servo: dict | None = None
    paper: list = field(default_factory=list)
    assumptions: list[str] = field(default_factory=list)

    def to_dict(self, *, series: bool = True) -> dict:
        drives = []
        for k, name in enumerate(JOINT_NAMES):
            r = self.ratings[k] if self.ratings else None
            drives.append(
                {
                    "name": name,
                    "kind": DRIVE_KINDS[name],
                    "torque": float(self.torque[k]),
                    "peak_torque": float(self.peak[k]),
                    "rated_torque": None if r is None else r.rated_torque,
                    "stall_torque": None if r is None else r.stall_torque,
                    "margin": None if r is None else r.margin,
                    "ok": None if r is None else r.ok,
                    "servo": None if r is None else r.servo,
                }
            )
        out = {
            "drives": drives,
            "total_mass": self.total_mass,
            "load_case": self.load_case,
            "payload": self.payload,
            "gravity": list(self.loads.gravity),
            "limiting_drive": self.limiting_drive,
            "servo": self.servo,
            "paper": self.paper,
            "assumptions": list(self.assumptions),
            "time_series": None,
        }
        if self.series is not None and series:
            out["time_series"] = self.series.to_dict()
        return out


def drive_torques(
    mech: Mechanism,
    joints: Joints,
    load_case_name: str = "lift_track",
    *,
    payload: float | None = None,
    loads: Loads | None = None,
    trajectory: Trajectory | None = None,
    servo: str | None = None,
    servos: dict[str, str] | None = None,
    rated_fraction: float | None = None,
    max_samples: int | None = None,
    placement: str = "centre",
) -> DriveTorqueResult:
    """Holding torques of a load case at ``joints``, optionally the torques along a
    trajectory, and the servo ratings (:mod:`.servos`).  ``loads`` replaces the load case's
    own (required for ``custom``, where it defaults to gravity only).  ``placement``: where
    on the running surface the load case's track forces act (:mod:`.load_placement`)."""
    from .servos import DEFAULT_SERVO, paper_comparison, rate_drives

    check_joints(mech, joints)
    if load_case_name not in LOAD_CASES:
        raise FieldError(
            ("load_case",), f"load_case: {load_case_name!r} is not one of {', '.join(LOAD_CASES)}"
        )
    if load_case_name != "custom" and loads is not None:
        raise FieldError(("loads",), "loads: only used with load_case 'custom'")
    if load_case_name in ("lift_track", "custom") and payload is not None:
        raise FieldError(("payload",), f"payload: not used by load_case {load_case_name!r}")
    used = loads if loads is not None else load_case(load_case_name, mech, payload)
    used = place_loads(used, mech, joints, placement)
    torque = holding_torques(mech, joints.as_array(), used)
    series = None
    if trajectory is not None:
        series = torque_series(mech, joints, trajectory, used, max_samples=max_samples)
        peak = series.peak
    else:
        peak = np.abs(torque)
    ratings = rate_drives(peak, servo or DEFAULT_SERVO, servos, rated_fraction)
    limiting = min(ratings, key=lambda r: r.margin).name
    pay = None
    if load_case_name in ("vertical_press", "axial_gravity"):
        pay = default_payload(mech) if payload is None else float(payload)
    assumptions = [used.description or LOAD_CASES[load_case_name]]
    if pay is not None:
        src = "given" if payload is not None else "default: the robot's weight, m·g"
        assumptions.append(f"payload {pay:.4g} N per track ({src})")
        assumptions.append(
            "all joint axes are parallel to the body axis: forces along it (gravity here, the "
            "wall friction) give no drive torque, and a normal force at the running-surface "
            "centre passes through the track's pivot axis, so the arm drives carry none of "
            "it; vertical_press and axial_gravity give the same drive torques"
        )
    if trajectory is None:
        assumptions.append("static: no trajectory, peak = |holding torque|")
    else:
        assumptions.append(
            f"trajectory of {trajectory.samples} samples over {trajectory.t_end:g} s; drives "
            "not imposed stay at the configuration"
        )
    from .servos import SERVOS

    sv = SERVOS[servo or DEFAULT_SERVO].to_dict()
    if rated_fraction is not None:
        sv["rated_torque"] = rated_fraction * sv["stall_torque"]
        sv["rated_source"] = f"given: {rated_fraction:g} of stall"
    return DriveTorqueResult(
        joints=joints,
        load_case=load_case_name,
        loads=used,
        payload=pay,
        torque=torque,
        peak=peak,
        total_mass=mech.total_mass,
        series=series,
        ratings=ratings,
        limiting_drive=limiting,
        servo=sv,
        paper=paper_comparison(peak, load_case_name, pay),
        assumptions=assumptions,
    )
