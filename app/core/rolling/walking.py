"""Walking of the rolling quadrupeds: leg forward/inverse kinematics and a statically
stable crawl gait (paper section 2.3: "The robots in both close and open states have the
ability to perform walking motion").

Geometry (the design model of :mod:`.design`): the hips sit in the shell frame at
``p_h``; hip and knee axes are parallel to ``y``, so each leg moves in its own x–z plane.
Link 1 points along ``u(q_h) = (sin q_h, 0, −cos q_h)``, link 2 along ``u(q_h + q_k)``.
For walking the shell is lifted: its centre moves at height ``body_height`` above the
ground (``z = 0``), the feet carry it.

States (the walking reading of the paper's "open" and "closed"):

* ``open`` — the lid (upper half) is turned by ``shell.open_angle`` about the rear hinge,
  which moves its mass centre back and up (:func:`.mass.shell_half_mass_centres`);
* ``closed`` — the halves are joined.  The legs still walk with both links: with the
  second link folded onto the first (the rolling configuration, Fig. 12) the legs lie
  inside the shell and cannot reach the ground.

Each half carries half of ``M_ball`` (a studio assumption: the paper gives no split).

Crawl gait (one leg in the air at a time; swing order rear-left, front-left, rear-right,
front-right): each cycle has four *shift* phases (all four feet down, the body moves) and
four *swing* phases (one foot moves forward by the stride on a raised path, the body
stands still).  Initially the foot of the j-th leg in the order stands ``(j − 1) S/4``
ahead of its hip (plus the mass centre's offset), so that every foot lifts ``S/2`` behind
and lands ``S/2`` ahead of its hip.  ``body_shift``:

* ``"uniform"`` — the body moves ``S/4`` in each shift phase;
* ``"optimal"`` (default) — before each swing the body moves to the position that
  maximises the smallest stability margin during the coming swing (the swinging leg's
  own mass moves the mass centre as well).

Static stability: the ground projection of the whole robot's mass centre (shell halves,
links as uniform rods, knee motors, end weights) must lie inside the support polygon
(convex hull of the feet on the ground); the *margin* is its signed distance to the
nearest edge (> 0 inside), reported at every sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.optimize import minimize_scalar

from app.core.errors import FieldError

from .design import RollingDesign
from .mass import shell_half_mass_centres

__all__ = [
    "GAIT_ORDER",
    "Gait",
    "GaitStep",
    "WalkState",
    "crawl_gait",
    "leg_fk",
    "leg_ik",
    "polygon_margin",
    "robot_mass_centre",
    "support_polygon",
]

WalkState = Literal["open", "closed"]
#: Swing order of the crawl (indices into the design's legs: FL 0, FR 1, RL 2, RR 3).
GAIT_ORDER = (2, 0, 3, 1)


# ----------------------------------------------------------------- kinematics
def leg_fk(hip, l1, l2, q_h, q_k) -> tuple[np.ndarray, np.ndarray]:
    """Knee and foot positions (…, 3) of a planar two-link leg (vectorized):
    ``knee = hip + l1 u(q_h)``, ``foot = knee + l2 u(q_h + q_k)``."""
    hip = np.asarray(hip, dtype=float)
    q_h = np.asarray(q_h, dtype=float)
    q2 = q_h + np.asarray(q_k, dtype=float)
    z = np.zeros_like(q_h)
    u1 = np.stack([np.sin(q_h), z, -np.cos(q_h)], -1)
    u2 = np.stack([np.sin(q2), z, -np.cos(q2)], -1)
    knee = hip + np.asarray(l1, dtype=float)[..., None] * u1
    return knee, knee + np.asarray(l2, dtype=float)[..., None] * u2


def leg_ik(dx, dz, l1: float, l2: float, knee_sign: float = -1.0):
    """Joint angles (q_h, q_k) that put the foot at ``(dx, dz)`` from the hip in the leg's
    plane (vectorized).  ``knee_sign`` picks the branch (sign of q_k).  Returns NaN where
    the point is out of reach (``|l1 − l2| ≤ d ≤ l1 + l2``)."""
    dx, dz = np.asarray(dx, dtype=float), np.asarray(dz, dtype=float)
    d2 = dx * dx + dz * dz
    c = (d2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    ok = np.abs(c) <= 1 + 1e-12
    q_k = np.where(ok, math.copysign(1.0, knee_sign) * np.arccos(np.clip(c, -1, 1)), np.nan)
    q_h = np.arctan2(dx, -dz) - np.arctan2(l2 * np.sin(q_k), l1 + l2 * np.cos(q_k))
    return q_h, q_k


# ------------------------------------------------------------- mass, polygon
def _shell_parts(design: RollingDesign, state: WalkState) -> tuple[np.ndarray, np.ndarray]:
    """Masses (2,) and mass centres (2, 3) of the lower half and the lid (shell frame)."""
    d = design.model_copy(update={"state": state})
    c = shell_half_mass_centres(d)
    m = design.shell.M_ball / 2
    return np.array([m, m]), c


def robot_mass_centre(design: RollingDesign, state: WalkState, hips, knees, feet):
    """Total mass and mass centre (…, 3) of the robot in the shell frame for legs at the
    given joint positions (…, 4, 3) each (vectorized over leading axes)."""
    legs = design.legs
    m1 = np.array([leg.m1 for leg in legs])
    m2 = np.array([leg.m2 for leg in legs])
    mk = np.array([leg.m_knee for leg in legs])
    me = np.array([leg.m_end for leg in legs])
    ms, cs = _shell_parts(design, state)
    s = (
        np.einsum("k,...ki->...i", m1, 0.5 * (hips + knees))
        + np.einsum("k,...ki->...i", m2, 0.5 * (knees + feet))
        + np.einsum("k,...ki->...i", mk, knees)
        + np.einsum("k,...ki->...i", me, feet)
        + ms @ cs
    )
    M = float(m1.sum() + m2.sum() + mk.sum() + me.sum() + ms.sum())
    return M, s / M


def support_polygon(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise, (n, 2)) of ground points (monotone chain)."""
    pts = sorted({(float(p[0]), float(p[1])) for p in np.asarray(points, dtype=float)})
    if len(pts) <= 2:
        return np.array(pts)

    def half(seq):
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (x1, y1), (x2, y2) = out[-2], out[-1]
                if (x2 - x1) * (p[1] - y1) - (y2 - y1) * (p[0] - x1) <= 0:
                    out.pop()
                else:
                    break
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def polygon_margin(point, polygon: np.ndarray) -> float:
    """Signed distance of a point to the edges of a convex CCW polygon: the smallest
    distance to an edge line, positive inside, negative outside (−inf for < 3 vertices)."""
    poly = np.asarray(polygon, dtype=float)
    if len(poly) < 3:
        return -math.inf
    p = np.asarray(point, dtype=float)[:2]
    a = poly
    b = np.roll(poly, -1, axis=0)
    e = b - a
    cross = e[:, 0] * (p[1] - a[:, 1]) - e[:, 1] * (p[0] - a[:, 0])
    return float(np.min(cross / np.hypot(e[:, 0], e[:, 1])))


# ---------------------------------------------------------------------- gait
@dataclass(frozen=True)
class GaitStep:
    """One phase of the gait: ``kind`` ``shift`` or ``swing``, its start and end times,
    the swinging leg (swing) and the body's x at the start and end."""

    kind: str
    t0: float
    t1: float
    leg: int | None
    x0: float
    x1: float


@dataclass
class Gait:
    """A crawl gait over time (arrays over ``t``; world frame: x forward, z up, ground at
    z = 0; the body is the shell centre).

    ``body (n, 3)``, ``feet (n, 4, 3)``, ``knees (n, 4, 3)``, ``hips (n, 4, 3)``,
    ``joint_angles (n, 4, 2)`` (q_h, q_k), ``stance (n, 4)`` feet on the ground,
    ``cm (n, 3)`` whole-robot mass centre, ``margin (n,)`` stability margin (m).
    """

    state: str
    t: np.ndarray
    body: np.ndarray
    hips: np.ndarray
    knees: np.ndarray
    feet: np.ndarray
    joint_angles: np.ndarray
    stance: np.ndarray
    cm: np.ndarray
    margin: np.ndarray
    steps: list[GaitStep]
    mass: float
    params: dict = field(default_factory=dict)

    @property
    def min_margin(self) -> float:
        return float(np.min(self.margin))


def _smooth(s):
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * s)


class _Walker:
    def __init__(self, design: RollingDesign, state: WalkState, H: float):
        if design.legs is None:
            raise FieldError(
                ("design", "legs"), "legs: walking needs joint-angle legs, not leg_masses"
            )
        for i, leg in enumerate(design.legs):
            if not (leg.l1 > 0 and leg.l2 > 0):
                raise FieldError(
                    ("design", "legs", i),
                    f"legs[{i}]: walking needs two-link legs (l1 > 0 and l2 > 0)",
                )
        self.design, self.state, self.H = design, state, H
        legs = design.legs
        self.hip = np.array([leg.hip for leg in legs], dtype=float)
        self.l1 = np.array([leg.l1 for leg in legs])
        self.l2 = np.array([leg.l2 for leg in legs])
        self.sign = np.array([-1.0 if leg.knee_angle < 0 else 1.0 for leg in legs])

    def pose(self, X: np.ndarray, feet: np.ndarray):
        """Joint angles, hips/knees (world) and the mass centre for body x ``X (n,)`` and
        feet ``(n, 4, 3)``; NaN where a foot is out of reach."""
        body = np.stack([X, np.zeros_like(X), np.full_like(X, self.H)], -1)
        hips = body[:, None, :] + self.hip
        rel = feet - hips
        qh = np.empty(rel.shape[:2])
        qk = np.empty(rel.shape[:2])
        for k in range(4):
            qh[:, k], qk[:, k] = leg_ik(
                rel[:, k, 0], rel[:, k, 2], self.l1[k], self.l2[k], self.sign[k]
            )
        knees, _ = leg_fk(hips, self.l1, self.l2, qh, qk)
        M, cm_local = robot_mass_centre(
            self.design,
            self.state,
            hips - body[:, None, :],
            knees - body[:, None, :],
            rel + self.hip,
        )
        return body, hips, knees, qh, qk, M, cm_local + body

    def margins(self, cm: np.ndarray, feet: np.ndarray, stance: np.ndarray) -> np.ndarray:
        out = np.empty(cm.shape[0])
        for i in range(cm.shape[0]):
            if not np.isfinite(cm[i]).all():
                out[i] = -math.inf
                continue
            poly = support_polygon(feet[i, stance[i], :2])
            out[i] = polygon_margin(cm[i, :2], poly)
        return out


def crawl_gait(
    design: RollingDesign,
    *,
    state: WalkState = "open",
    stride: float = 0.06,
    body_height: float | None = None,
    clearance: float = 0.01,
    step_height: float = 0.02,
    t_shift: float = 0.5,
    t_swing: float = 0.5,
    cycles: int = 2,
    dt: float = 0.02,
    body_shift: Literal["optimal", "uniform"] = "optimal",
    max_samples: int | None = None,
) -> Gait:
    """A statically stable crawl (see the module docstring) in the ``state`` given.

    ``body_height`` (m): height of the shell centre above the ground (default
    ``R1 + clearance``); must be ≥ R1 (the shell above the ground).  ``stride`` (m) per
    cycle, ``step_height`` (m) of the swing path, phase durations ``t_shift``/``t_swing``
    (s), ``cycles`` (≥ 1), output step ``dt`` (s).  Raises ``ValueError`` naming the
    offending argument (``state``, ``stride``, ``body_height``, …, ``legs``).
    """
    if state not in ("open", "closed"):
        raise FieldError(("state",), f"state: must be 'open' or 'closed', not {state!r}")
    if body_shift not in ("optimal", "uniform"):
        raise FieldError(
            ("body_shift",), f"body_shift: must be 'optimal' or 'uniform', not {body_shift!r}"
        )
    for name, v, lo in (
        ("stride", stride, 0.0),
        ("clearance", clearance, -math.inf),
        ("step_height", step_height, 0.0),
        ("t_shift", t_shift, 0.0),
        ("t_swing", t_swing, 0.0),
        ("dt", dt, 0.0),
    ):
        if not (isinstance(v, int | float) and math.isfinite(v) and v > lo):
            raise FieldError((name,), f"{name}: must be a finite number > {lo:g}")
    if not (isinstance(cycles, int) and 1 <= cycles <= 1000):
        raise FieldError(("cycles",), "cycles: must be an integer from 1 to 1000")
    R1 = design.shell.R1
    H = R1 + clearance if body_height is None else float(body_height)
    if not (math.isfinite(H) and H >= R1):
        raise FieldError(
            ("body_height",), f"body_height: the shell centre must be at least R1 = {R1:g} m high"
        )
    w = _Walker(design, state, H)
    T_cycle = 4 * (t_shift + t_swing)
    t_total = cycles * T_cycle
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(t_total / dt)):
        raise FieldError(("dt",), f"dt: {dt} s gives no finite number of samples")
    n = int(math.floor(t_total / dt + 1e-9)) + 1
    if max_samples is not None and n > max_samples:
        raise FieldError(("dt",), f"dt: the gait gives {n} samples; at most {max_samples}")

    # initial feet: j-th leg in the order (j − 1) S/4 ahead of its hip, shifted so that
    # the mass centre of the standing robot lies over the hips' centre
    S = stride
    feet0 = np.zeros((4, 3))
    for j, k in enumerate(GAIT_ORDER):
        feet0[k, 0] = w.hip[k, 0] + (j - 1) * S / 4
        feet0[k, 1] = w.hip[k, 1]
    under = feet0.copy()
    under[:, 0] = w.hip[:, 0]
    if not np.isfinite(w.pose(np.zeros(1), under[None])[3]).all():
        raise FieldError(
            ("body_height",),
            "body_height: the feet cannot reach the ground from this height (legs l1 + l2 = "
            f"{float(np.min(w.l1 + w.l2)):.4g} m, hips at z = {float(np.max(w.hip[:, 2])):.4g} m)",
        )
    base = feet0[:, 0].copy()
    off = 0.0
    for _ in range(20):
        feet0[:, 0] = base + off
        _, _, _, qh, _, _, cm = w.pose(np.zeros(1), feet0[None])
        if not np.isfinite(qh).all():
            raise FieldError(
                ("stride",),
                f"stride: the feet {stride:g} m apart leave the legs' reach (shorten the stride "
                "or lower body_height)",
            )
        if abs(float(cm[0, 0]) - off) < 1e-10:
            break
        off = float(cm[0, 0])

    steps: list[GaitStep] = []
    feet_at = feet0.copy()
    X = 0.0
    t = 0.0
    plans = []  # (step, feet before, swing leg)
    for _c in range(cycles):
        for k in GAIT_ORDER:
            stance = np.ones(4, dtype=bool)
            stance[k] = False
            if body_shift == "uniform":
                X1 = X + S / 4
            else:
                X1 = _best_body_x(w, feet_at, k, S, step_height, X + S / 4, S)
            steps.append(GaitStep("shift", t, t + t_shift, None, X, X1))
            plans.append(feet_at.copy())
            t += t_shift
            X = X1
            steps.append(GaitStep("swing", t, t + t_swing, k, X, X))
            plans.append(feet_at.copy())
            feet_at = feet_at.copy()
            feet_at[k, 0] += S
            t += t_swing

    tt = np.minimum(np.arange(n) * dt, t_total)
    Xs = np.empty(n)
    feet = np.empty((n, 4, 3))
    stance = np.ones((n, 4), dtype=bool)
    for st, f_before in zip(steps, plans, strict=True):
        last = st is steps[-1]
        sel = (tt >= st.t0) & ((tt < st.t1) | (last & (tt <= st.t1)))
        s = (tt[sel] - st.t0) / (st.t1 - st.t0)
        sm = _smooth(s)
        Xs[sel] = st.x0 + (st.x1 - st.x0) * sm
        feet[sel] = f_before
        if st.kind == "swing":
            k = st.leg
            feet[sel, k, 0] = f_before[k, 0] + S * sm
            feet[sel, k, 2] = step_height * np.sin(np.pi * np.clip(s, 0, 1))
            stance[sel, k] = False
    body, hips, knees, qh, qk, M, cm = w.pose(Xs, feet)
    if not np.isfinite(qh).all():
        i = int(np.argmax(~np.isfinite(qh).all(axis=1)))
        raise FieldError(
            ("stride",),
            f"stride: a foot leaves the legs' reach at t = {tt[i]:.3g} s (shorten the stride "
            "or lower body_height)",
        )
    margin = w.margins(cm, feet, stance)
    if not np.isfinite(margin).all():  # pragma: no cover (three feet always stand)
        raise FieldError(("stride",), "stride: the support polygon degenerates")
    return Gait(
        state=state,
        t=tt,
        body=body,
        hips=hips,
        knees=knees,
        feet=feet,
        joint_angles=np.stack([qh, qk], -1),
        stance=stance,
        cm=cm,
        margin=margin,
        steps=steps,
        mass=M,
        params=dict(
            stride=S,
            body_height=H,
            step_height=step_height,
            t_shift=t_shift,
            t_swing=t_swing,
            cycles=cycles,
            dt=dt,
            body_shift=body_shift,
        ),
    )


def _best_body_x(w: _Walker, feet, k: int, S: float, h: float, guess: float, span: float) -> float:
    """Body x (constant during the swing of leg k) that maximises the smallest margin over
    the swing, searched in ``guess ± span/2``."""
    s = np.linspace(0.0, 1.0, 11)
    sw = np.repeat(feet[None], s.size, axis=0)
    sw[:, k, 0] = feet[k, 0] + S * _smooth(s)
    sw[:, k, 2] = h * np.sin(np.pi * s)
    stance = np.ones((s.size, 4), dtype=bool)
    stance[:, k] = False

    def neg(X):
        _, _, _, qh, _, _, cm = w.pose(np.full(s.size, X), sw)
        if not np.isfinite(qh).all():
            return 1.0
        return -float(np.min(w.margins(cm, sw, stance)))

    res = minimize_scalar(
        neg, bounds=(guess - span / 2, guess + span / 2), method="bounded", options={"xatol": 1e-6}
    )
    return float(res.x) if res.fun < 1.0 else guess
