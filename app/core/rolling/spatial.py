"""3-D rolling of the SQR: a sphere rolling without slip on level ground carrying internal
masses that its motors position (Newton–Euler with the no-slip constraint, numpy/scipy).

The planar model of :mod:`.dynamics` covers straight rolling.  Turning needs three
dimensions; this module derives and integrates them.  MuJoCo is *not* used here — it is
the independent check in ``tests/core/rolling/test_spatial.py``.

Model
-----
Shell: mass ``M_s``, isotropic inertia ``I_s`` about its centre O (eq. 28), radius R1,
rolling without slip on the level plane ``z = 0``: ``v_O = R1 Ω × ẑ`` (Ω the shell's
angular velocity in the world).  Internal bodies ``k`` (mass ``m_k``, mass centre at
``O + ρ_k``, inertia ``J_k`` about it, angular velocity ``ω_k``) are positioned relative to
the shell by motors whose laws are prescribed (kinematic motors: they supply whatever
torque the law needs).  Motor torques are internal, so the whole robot obeys, about the
ground point ``Q = O − R1 ẑ`` under the centre (it moves with ``v_Q = v_O``)::

    H_Q = I_s Ω + M_s R1² Ω_h + Σ_k [m_k σ_k × (v_O + ρ̇_k) + J_k ω_k],  σ_k = ρ_k + R1 ẑ
    dH_Q/dt = −g Σ_k m_k ρ_k × ẑ − T_f − v_O × Σ_k m_k ρ̇_k

(the contact force acts at Q, the shell's weight passes through Q, ``v_Q × P`` is the
moving-point term; ``Ω_h`` the horizontal part of Ω).  ``ρ̇_k`` and ``ω_k`` are affine in Ω,
so ``H_Q = 𝕄 Ω + n(motor rates)``: the state holds ``p = H_Q`` (continuous even when a motor
speed jumps, like the planar model's generalized momentum) and ``Ω = 𝕄⁻¹ (p − n)``.
Rolling resistance ``T_f = T_c tanh(|Ω|/ε) Ω/|Ω| + γ_v Ω`` acts on the shell (isotropic:
eq. 19 applied to the angular-velocity vector, spin included).

Two internal mechanisms (the paper does not describe its mechanism; see
``docs/derivations.md``, "Trajectories, 3-D model and walking"):

:class:`CrossRig` — the four motors of the square path
    Motor k turns its leg (mass ``m_k`` at the arm ``r_k`` from a pivot at ``O + o_k``,
    inertia ``J_k`` about its mass centre) about a horizontal axis ``a_k`` that keeps its
    direction in the paper's non-rotating frame o'x'y'z' (Fig. 8: "does not rotate with the
    robot rotation").  The leg's angle θ_k from the downward vertical towards
    ``e_k = a_k × ẑ`` obeys ``θ̇_k = u_k − a_k·Ω``: the motor value ``u_k`` is the leg's speed
    *relative to the shell* about the motor axis, the 3-D form of the planar ``α̇ = θ̇ + φ̇``.
    ``ρ_k = o_k + r_k (sin θ_k e_k − cos θ_k ẑ)``, ``ω_k = −θ̇_k a_k``.  With all axes along
    ``y`` this is exactly the planar shell-frame model.

:class:`PendulumRig` — the lateral tilt λ of the circular paths
    The legs' assembly is one rigid pendulum (mass M, mass centre ``c`` and inertia ``J``
    in the design pose) hung from a yoke: the drive motor turns the yoke about the shell's
    own axle (the shell-fixed ``y`` axis through O) by α (``α̇ = u(t)``, relative to the
    shell), the tilt motor tilts the pendulum about the yoke's forward axis by λ(t).
    Orientation ``R_p = R_s R_y(−α) R_x(λ)`` (α = λ = 0: the design pose turned back by its
    tilt θ_mc, so that the mass centre hangs straight below the axle), so
    ``ω_p = Ω − α̇ a_w + λ̇ b_w`` with the axle ``a_w = R_s ŷ`` and the tilt axis
    ``b_w = R_s R_y(−α) x̂``.  λ = 0 is the planar shell-frame model again.

Motor torques follow from each internal body's Newton–Euler equation about its pivot,
with Ω̇ from a central difference of Ω along the trajectory.  Units SI, g = 9.81 m/s².
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from app.core.errors import FieldError

from .design import RollingDesign
from .dynamics import G_STD
from .mass import leg_elements, mass_properties

__all__ = [
    "CROSS_AZIMUTHS",
    "CrossRig",
    "Law",
    "PendulumRig",
    "SimulationFailed",
    "SimulationTimeout",
    "SpatialRun",
    "SphereParams",
    "circle_fit",
    "cross_rig",
    "pendulum_rig",
    "simulate_cross",
    "simulate_pendulum",
    "sphere_params",
    "tilt_ramp",
]

#: Azimuths (rad, from +x towards +y) of the four motor axes of the square-path rig: motor
#: 1 at 45° (front-left), 2 at 135° (rear-left), 3 at 225° (rear-right), 4 at 315°
#: (front-right); each axis points outwards from the centre (radial), so motors 1/3 and
#: 2/4 face each other on two perpendicular lines.
CROSS_AZIMUTHS = tuple(math.radians(a) for a in (45.0, 135.0, 225.0, 315.0))
#: Default regularisation ε (rad/s) of the Coulomb direction Ω/|Ω| ≈ tanh(|Ω|/ε) Ω/|Ω|.
SMOOTH_EPS = 1e-3
_Z = np.array([0.0, 0.0, 1.0])
_PH = np.diag([1.0, 1.0, 0.0])
_EYE = np.eye(3)
#: A law is treated as constant on an interval between discontinuities when this many
#: uniform samples (and the interval's mid point) agree exactly.
CONSTANT_SAMPLES = 4001


class SimulationTimeout(RuntimeError):
    """The run exceeded its wall-clock budget."""


class SimulationFailed(RuntimeError):
    """The integrator gave up (e.g. a law that makes the equations stiff beyond reach)."""


# ----------------------------------------------------------------- parameters
@dataclass(frozen=True)
class SphereParams:
    """The shell: outer radius ``R1`` (m), mass ``M_s`` (kg), inertia ``I_s`` (kg·m²)."""

    R1: float
    M_s: float
    I_s: float
    g: float = G_STD


@dataclass(frozen=True)
class CrossRig:
    """Internal legs driven about horizontal axes fixed in the non-rotating frame.

    Arrays over the motors: ``mass (k,)``, ``arm (k,)`` distance of the leg's mass centre
    from its pivot axis, ``inertia (k,)`` the leg's inertia about its own mass centre
    (about the axis direction), ``axes (k, 3)`` horizontal unit vectors, ``offsets (k, 3)``
    pivot positions relative to O.
    """

    mass: np.ndarray
    arm: np.ndarray
    inertia: np.ndarray
    axes: np.ndarray
    offsets: np.ndarray
    names: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        return int(self.mass.size)


@dataclass(frozen=True)
class PendulumRig:
    """One rigid internal pendulum: ``mass``, mass centre ``com (3,)`` and inertia
    ``inertia (3, 3)`` about it, in the pendulum frame (α = λ = 0).

    :func:`pendulum_rig` turns the design pose back by its tilt θ_mc about y
    (``pose_angle``), so that the mass centre lies straight below the axle (``com_x = 0``)
    and the tilt axis (the yoke's x) is perpendicular to it: α is then the mass centre's
    angle from the shell's −z towards +x, λ its lateral tilt.
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    pose_angle: float = 0.0

    @property
    def arm(self) -> float:
        """Distance of the mass centre from the axle."""
        return math.hypot(self.com[0], self.com[2])


def sphere_params(design: RollingDesign, g: float = G_STD) -> SphereParams:
    """The shell of a closed SQR design (the 3-D model is for the spherical robot)."""
    if design.family != "sqr":
        raise FieldError(
            ("design", "family"), "family: the 3-D rolling model is for the spherical robot (sqr)"
        )
    if design.state != "closed":
        raise FieldError(("design", "state"), "state: the robot rolls only when closed")
    mp = mass_properties(design)
    return SphereParams(R1=mp.R1, M_s=mp.M_ball, I_s=mp.I_ball, g=g)


def _inertia_tensor(design: RollingDesign) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, mass centre and inertia tensor about it of all leg elements (design pose)."""
    el = leg_elements(design)
    mids = 0.5 * (el.rod_a + el.rod_b)
    m = float(el.point_mass.sum() + el.rod_mass.sum())
    c = (el.point_mass @ el.point_pos + el.rod_mass @ mids) / m
    J = np.zeros((3, 3))
    for mi, p in zip(el.point_mass, el.point_pos, strict=True):
        d = p - c
        J += mi * (d @ d * _EYE - np.outer(d, d))
    for mi, a, b in zip(el.rod_mass, el.rod_a, el.rod_b, strict=True):
        d = 0.5 * (a + b) - c
        e = b - a
        J += mi * (d @ d * _EYE - np.outer(d, d) + (e @ e * _EYE - np.outer(e, e)) / 12.0)
    return m, c, J


def pendulum_rig(design: RollingDesign) -> PendulumRig:
    """The design's legs (closed) as one rigid pendulum in the pendulum frame."""
    m, c, J = _inertia_tensor(design)
    th = math.atan2(c[0], -c[2])
    R = _rot_y(np.asarray(th))
    return PendulumRig(mass=m, com=R @ c, inertia=R @ J @ R.T, pose_angle=th)


def cross_rig(design: RollingDesign, azimuths: Sequence[float] = CROSS_AZIMUTHS) -> CrossRig:
    """The square-path rig of a design: its legs' assembly split into four equal legs, one
    per motor, on radial axes at ``azimuths`` through the centre.

    Each leg has a quarter of the legs' mass ``M_mc``, the arm ``r`` (the assembly's mass
    centre distance from the rolling axis) and a quarter of the assembly's inertia about
    its own mass centre, so that four legs on one axis are the planar model's assembly.
    """
    mp = mass_properties(design)
    n = len(azimuths)
    M, r, C = mp.M_mc, mp.r_axis, mp.I_legs_axis
    az = np.asarray(azimuths, dtype=float)
    axes = np.stack([np.cos(az), np.sin(az), np.zeros(n)], axis=1)
    return CrossRig(
        mass=np.full(n, M / n),
        arm=np.full(n, r),
        inertia=np.full(n, max(C - M * r**2, 0.0) / n),
        axes=axes,
        offsets=np.zeros((n, 3)),
        names=tuple(f"motor {i + 1}" for i in range(n)),
    )


# ----------------------------------------------------------------------- laws
class _Piece:
    """A law on one integration interval: scalar ``f(t)`` and vectorized ``many(t)``."""

    def __init__(self, const: float | None, fn=None, lo: float = 0.0, hi: float = 0.0):
        self.const, self.fn, self.lo, self.hi = const, fn, lo, hi

    def __call__(self, t: float) -> float:
        if self.const is not None:
            return self.const
        return float(self.fn(min(max(t, self.lo), self.hi)))

    def many(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if self.const is not None:
            return np.full(t.shape, self.const)
        return np.asarray(self.fn(np.clip(t, self.lo, self.hi)), dtype=float).reshape(t.shape)


class Law:
    """A motor law u(t): a number, a callable of t, or a motion function (an object with
    ``discontinuities(t0, t1)`` and vectorized ``__call__``, e.g.
    :func:`app.core.motion.compile_expression`).

    Integration splits at the law's discontinuities; on each interval the law is sampled
    strictly inside it (so an IF's value *at* a switch time, which has measure zero, is
    never used) and treated as a constant when :data:`CONSTANT_SAMPLES` samples agree.
    Callables are called with numpy arrays as well as with floats.
    """

    def __init__(self, law: Any, name: str = "motor") -> None:
        self.name = name
        self._const: float | None = None
        self._fn: Callable[[Any], Any] | None = None
        self._breaks: Callable[[float, float], list[float]] | None = None
        if isinstance(law, bool):
            raise TypeError(f"{name}: a number, a callable or a motion function")
        if isinstance(law, int | float | np.floating | np.integer):
            v = float(law)
            if not math.isfinite(v):
                raise FieldError((name,), f"{name}: must be finite")
            self._const = v
        elif callable(law):
            self._fn = law
            if hasattr(law, "discontinuities"):
                self._breaks = law.discontinuities
        else:
            raise TypeError(f"{name}: a number, a callable or a motion function")

    def breaks(self, t0: float, t1: float) -> list[float]:
        if self._breaks is None:
            return []
        return [float(b) for b in self._breaks(t0, t1)]

    def on_interval(self, a: float, b: float) -> _Piece:
        if self._const is not None:
            return _Piece(self._const)
        lo = float(np.nextafter(a, math.inf))
        hi = float(np.nextafter(b, -math.inf))
        grid = np.linspace(lo, hi, CONSTANT_SAMPLES)
        vals = np.asarray(self._fn(grid), dtype=float)
        vals = np.broadcast_to(vals, grid.shape)
        if not np.isfinite(vals).all():
            raise FieldError((self.name,), f"{self.name}: value is not finite in [{a:g}, {b:g}] s")
        if np.all(vals == vals[0]):
            return _Piece(float(vals[0]))
        return _Piece(None, self._fn, lo, hi)


def _segments(laws: Sequence[Law], t_end: float) -> list[tuple[float, float]]:
    cuts = {0.0, float(t_end)}
    for law in laws:
        cuts.update(b for b in law.breaks(0.0, t_end) if 0.0 < b < t_end)
    pts = sorted(cuts)
    return [(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True) if b > a]


# ---------------------------------------------------------------- kinematics
def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.cross(a, b)


def _quat_mats(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (…, 3, 3) of quaternions (…, 4) (w, x, y, z; normalized here)."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def _quat_rates(q: np.ndarray, Om: np.ndarray) -> np.ndarray:
    """q̇ = ½ (0, Ω) ⊗ q (Ω in the world frame), vectorized."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    a, b, c = np.moveaxis(Om, -1, 0)
    return 0.5 * np.stack(
        [
            -a * x - b * y - c * z,
            a * w + b * z - c * y,
            b * w + c * x - a * z,
            c * w + a * y - b * x,
        ],
        -1,
    )


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack(
        [np.stack([c, o, s], -1), np.stack([o, i, o], -1), np.stack([-s, o, c], -1)], -2
    )


def _rot_x(a: np.ndarray) -> np.ndarray:
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack(
        [np.stack([i, o, o], -1), np.stack([o, c, -s], -1), np.stack([o, s, c], -1)], -2
    )


def _friction_b(Om: np.ndarray, T_c: float, gamma_v: float, eps: float) -> np.ndarray:
    out = gamma_v * Om
    if T_c:
        w = np.linalg.norm(Om, axis=-1, keepdims=True)
        f = np.tanh(w / eps) if eps > 0 else np.ones_like(w)
        out = out + T_c * f * np.divide(Om, w, out=np.zeros_like(Om), where=w > 0)
    return out


def _solve3(m: list[float], b0: float, b1: float, b2: float) -> tuple[float, float, float]:
    """Solve a 3×3 system (row-major list of 9) by Cramer's rule."""
    a, b, c, d, e, f, g, h, i = m
    A = e * i - f * h
    B = f * g - d * i
    C = d * h - e * g
    det = a * A + b * B + c * C
    x = (b0 * A + b * (f * b2 - b1 * i) + c * (b1 * h - e * b2)) / det
    y = (a * (b1 * i - f * b2) + b0 * B + c * (d * b2 - b1 * g)) / det
    z = (a * (e * b2 - b1 * h) + b * (b1 * g - d * b2) + b0 * C) / det
    return x, y, z


# -------------------------------------------------------------------- result
@dataclass(frozen=True)
class SpatialRun:
    """A 3-D run (arrays over ``t``, SI).

    ``x, y`` centre position, ``heading`` direction of travel (atan2 of the velocity,
    unwrapped; held while the robot is at rest), ``speed`` |v|, ``omega (n, 3)`` shell
    angular velocity (world), ``quat (n, 4)`` shell orientation (w, x, y, z),
    ``motor_angles (k, n)`` (cross rig: the legs' θ_k; pendulum: α and λ),
    ``motor_speeds (k, n)`` the laws' values, ``motor_torques (k, n)`` (conjugate to the
    motor angles), ``com (n, 3)`` internal mass centre relative to O (world axes).
    """

    kind: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    omega: np.ndarray
    quat: np.ndarray
    motor_angles: np.ndarray
    motor_speeds: np.ndarray
    motor_torques: np.ndarray
    motor_names: tuple[str, ...]
    com: np.ndarray
    n_rhs: int = 0
    extras: dict[str, Any] = field(default_factory=dict)


def _heading(vx: np.ndarray, vy: np.ndarray, tol: float) -> np.ndarray:
    h = np.arctan2(vy, vx)
    moving = np.hypot(vx, vy) > tol
    if not moving.any():
        return np.zeros_like(h)
    idx = np.where(moving, np.arange(h.size), -1)
    idx = np.maximum.accumulate(idx)
    idx[idx < 0] = int(np.argmax(moving))
    return np.unwrap(h[idx])


# ------------------------------------------------------------------ the core
class _Model:
    """Shared integration loop.  State ``[x, y, p (3), q (4), angles…]``; subclasses give
    a fast scalar ``rhs`` and batched ``omega_b``/``rhs_b``/``outputs_b``."""

    def __init__(self, sp: SphereParams, T_c: float, gamma_v: float, eps: float) -> None:
        self.sp = sp
        self.T_c, self.gamma_v, self.eps = float(T_c), float(gamma_v), float(eps)
        self.g_vec = np.array([0.0, 0.0, -sp.g])
        self.base = sp.I_s * _EYE + sp.M_s * sp.R1**2 * _PH

    def _fr(self, wx: float, wy: float, wz: float) -> tuple[float, float, float]:
        gv = self.gamma_v
        fx, fy, fz = gv * wx, gv * wy, gv * wz
        if self.T_c:
            w = math.sqrt(wx * wx + wy * wy + wz * wz)
            if w > 0:
                k = self.T_c * (math.tanh(w / self.eps) if self.eps > 0 else 1.0) / w
                fx, fy, fz = fx + k * wx, fy + k * wy, fz + k * wz
        return fx, fy, fz

    def run(self, y0, laws, t_end, t_eval, rtol, atol, max_step, timeout_s):
        deadline = None if timeout_s is None else _time.monotonic() + timeout_s
        count = [0]
        ys = np.empty((t_eval.size, y0.size))
        seg_of = np.zeros(t_eval.size, dtype=int)
        y = y0.copy()
        segs = _segments(laws, t_end)
        pieces = []
        for si, (a, b) in enumerate(segs):
            fns = [law.on_interval(a, b) for law in laws]
            pieces.append(fns)

            def fun(t, yy, fns=fns):
                count[0] += 1
                if deadline is not None and count[0] % 64 == 0 and _time.monotonic() > deadline:
                    raise SimulationTimeout(
                        f"simulation exceeded its time budget of {timeout_s:g} s at t = {t:.6g} s"
                    )
                return self.rhs(t, yy, [f(t) for f in fns])

            last = si == len(segs) - 1
            sel = (t_eval >= a) & ((t_eval < b) | (last & (t_eval <= b)))
            te = t_eval[sel]
            grid = te if te.size and te[-1] == b else np.append(te, b)
            sol = solve_ivp(
                fun,
                (a, b),
                y,
                method="DOP853",
                t_eval=grid,
                rtol=rtol,
                atol=atol,
                max_step=max_step,
            )
            if not sol.success or sol.y.shape[1] != grid.size:
                raise SimulationFailed(f"integration failed in [{a:g}, {b:g}] s: {sol.message}")
            ys[sel] = sol.y[:, : te.size].T
            seg_of[sel] = si
            y = sol.y[:, -1].copy()
        return ys, seg_of, segs, pieces, count[0]

    def finish(self, kind, t, ys, seg_of, segs, pieces, count, names) -> SpatialRun:
        sp = self.sp
        n, k = t.size, len(pieces[0])
        U = np.empty((n, k))
        Ua = np.empty((n, k))
        Ub = np.empty((n, k))
        ta = np.empty(n)
        tb = np.empty(n)
        h = 1e-6 * np.maximum(1.0, np.abs(t))
        for si, (a, b) in enumerate(segs):
            sel = seg_of == si
            if not sel.any():
                continue
            ts = t[sel]
            lo = np.maximum(ts - h[sel], a)
            hi = np.minimum(ts + h[sel], b)
            ta[sel], tb[sel] = lo, hi
            for j, f in enumerate(pieces[si]):
                U[sel, j] = f.many(ts)
                Ua[sel, j] = f.many(lo)
                Ub[sel, j] = f.many(hi)
        F = self.rhs_b(t, ys, U)
        Om = self.omega_b(ys, t, U)
        Ya = ys + (ta - t)[:, None] * F
        Yb = ys + (tb - t)[:, None] * F
        span = (tb - ta)[:, None]
        Omd = (self.omega_b(Yb, tb, Ub) - self.omega_b(Ya, ta, Ua)) / span
        Ud = (Ub - Ua) / span
        tq, ang, com = self.outputs_b(ys, t, U, Ud, Om, Omd)
        vx, vy = sp.R1 * Om[:, 1], -sp.R1 * Om[:, 0]
        quat = ys[:, 5:9] / np.linalg.norm(ys[:, 5:9], axis=1, keepdims=True)
        return SpatialRun(
            kind=kind,
            t=t,
            x=ys[:, 0].copy(),
            y=ys[:, 1].copy(),
            heading=_heading(vx, vy, 1e-9 * sp.R1),
            speed=np.hypot(vx, vy),
            omega=Om,
            quat=quat,
            motor_angles=ang.T.copy(),
            motor_speeds=U.T.copy(),
            motor_torques=tq.T.copy(),
            motor_names=tuple(names),
            com=com,
            n_rhs=count,
        )


class _CrossModel(_Model):
    def __init__(self, sp, rig: CrossRig, T_c, gamma_v, eps):
        super().__init__(sp, T_c, gamma_v, eps)
        self.rig = rig
        a = rig.axes
        if np.any(np.abs(a[:, 2]) > 1e-12):
            raise FieldError(("axes",), "axes: the motor axes must be horizontal")
        self.e = np.cross(a, _Z)  # e_k = a_k × ẑ
        self.Mconst = (self.base + np.einsum("k,ki,kj->ij", rig.inertia, a, a)).ravel().tolist()
        self._legs = list(
            zip(
                rig.mass.tolist(),
                rig.arm.tolist(),
                rig.inertia.tolist(),
                a[:, 0].tolist(),
                a[:, 1].tolist(),
                self.e[:, 0].tolist(),
                self.e[:, 1].tolist(),
                rig.offsets[:, 0].tolist(),
                rig.offsets[:, 1].tolist(),
                rig.offsets[:, 2].tolist(),
                strict=True,
            )
        )

    # fast scalar right-hand side (plain floats: ~10× fewer interpreter calls than numpy)
    def rhs(self, t, y, u):
        R1, g = self.sp.R1, self.sp.g
        M = list(self.Mconst)
        smx = smy = smz = 0.0  # Σ m σ
        n0 = n1 = n2 = 0.0
        legs = []
        for kk, (m, r, J, ax, ay, ex, ey, ox, oy, oz) in enumerate(self._legs):
            th = y[9 + kk]
            s, c = math.sin(th), math.cos(th)
            tx, ty, tz = c * ex, c * ey, s
            gx, gy, gz = ox + r * s * ex, oy + r * s * ey, oz - r * c + R1
            cx, cy, cz = gy * tz - gz * ty, gz * tx - gx * tz, gx * ty - gy * tx
            mr = m * r
            M[0] -= mr * cx * ax
            M[1] -= mr * cx * ay
            M[3] -= mr * cy * ax
            M[4] -= mr * cy * ay
            M[6] -= mr * cz * ax
            M[7] -= mr * cz * ay
            smx += m * gx
            smy += m * gy
            smz += m * gz
            uk = u[kk]
            n0 += mr * uk * cx - J * uk * ax
            n1 += mr * uk * cy - J * uk * ay
            n2 += mr * uk * cz
            legs.append((mr, tx, ty, tz, ax, ay))
        M[0] += R1 * smz
        M[4] += R1 * smz
        M[8] += R1 * smz
        M[6] -= R1 * smx
        M[7] -= R1 * smy
        M[8] -= R1 * smz
        wx, wy, wz = _solve3(M, y[2] - n0, y[3] - n1, y[4] - n2)
        out = np.empty(y.size)
        qx = qy = qz = 0.0  # Σ m ρ̇
        for kk, (mr, tx, ty, tz, ax, ay) in enumerate(legs):
            thd = u[kk] - (ax * wx + ay * wy)
            out[9 + kk] = thd
            qx += mr * thd * tx
            qy += mr * thd * ty
            qz += mr * thd * tz
        vx, vy = R1 * wy, -R1 * wx
        # Σ m ρ = Σ m σ − M R1 ẑ;  (Σ m ρ) × ẑ = (Σ m ρ_y, −Σ m ρ_x, 0)
        fx, fy, fz = self._fr(wx, wy, wz)
        out[0], out[1] = vx, vy
        out[2] = -g * smy - fx - (vy * qz)
        out[3] = g * smx - fy - (-vx * qz)
        out[4] = -fz - (vx * qy - vy * qx)
        w0, w1, w2, w3 = y[5], y[6], y[7], y[8]
        out[5] = 0.5 * (-wx * w1 - wy * w2 - wz * w3)
        out[6] = 0.5 * (wx * w0 + wy * w3 - wz * w2)
        out[7] = 0.5 * (wy * w0 + wz * w1 - wx * w3)
        out[8] = 0.5 * (wz * w0 + wx * w2 - wy * w1)
        return out

    # batched versions (…, state) for outputs
    def _geom(self, th):
        rig = self.rig
        s, c = np.sin(th)[..., None], np.cos(th)[..., None]
        d = s * self.e - c * _Z
        tt = c * self.e + s * _Z
        rho = rig.offsets + rig.arm[:, None] * d
        return d, tt, rho

    def _mat(self, th, u):
        rig, R1 = self.rig, self.sp.R1
        d, tt, rho = self._geom(th)
        sig = rho + R1 * _Z
        m, r = rig.mass, rig.arm
        sxt = np.cross(sig, tt)
        ms = np.einsum("k,...ki->...i", m, sig)
        Mat = np.reshape(self.Mconst, (3, 3)) + R1 * (
            ms[..., 2, None, None] * _EYE - _Z[:, None] * ms[..., None, :]
        )
        Mat = Mat - np.einsum("k,...ki,kj->...ij", m * r, sxt, rig.axes)
        n = np.einsum("k,...k,...ki->...i", m * r, u, sxt) - np.einsum(
            "k,...k,ki->...i", rig.inertia, u, rig.axes
        )
        return Mat, n, d, tt, rho

    def omega_b(self, Y, t, U):
        Mat, n, *_ = self._mat(Y[..., 9:], U)
        return np.linalg.solve(Mat, (Y[..., 2:5] - n)[..., None])[..., 0]

    def rhs_b(self, t, Y, U):
        rig, sp = self.rig, self.sp
        Mat, n, d, tt, rho = self._mat(Y[..., 9:], U)
        Om = np.linalg.solve(Mat, (Y[..., 2:5] - n)[..., None])[..., 0]
        thd = U - Om @ rig.axes.T
        rhod = (rig.arm * thd)[..., None] * tt
        vO = sp.R1 * np.cross(Om, _Z)
        m = rig.mass
        pdot = (
            -sp.g * np.cross(np.einsum("k,...ki->...i", m, rho), _Z)
            - _friction_b(Om, self.T_c, self.gamma_v, self.eps)
            - np.cross(vO, np.einsum("k,...ki->...i", m, rhod))
        )
        return np.concatenate([vO[..., :2], pdot, _quat_rates(Y[..., 5:9], Om), thd], axis=-1)

    def outputs_b(self, Y, t, U, Ud, Om, Omd):
        rig, sp = self.rig, self.sp
        th = Y[..., 9:]
        d, tt, rho = self._geom(th)
        thd = U - Om @ rig.axes.T
        thdd = Ud - Omd @ rig.axes.T
        r = rig.arm
        rhodd = (r * thdd)[..., None] * tt - (r * thd**2)[..., None] * d
        aO = sp.R1 * np.cross(Omd, _Z)
        lever = r[:, None] * d
        acc = rhodd + aO[..., None, :] - self.g_vec
        T = rig.mass[:, None] * np.cross(lever, acc) - (rig.inertia * thdd)[..., None] * rig.axes
        tau = -np.einsum("...ki,ki->...k", T, rig.axes)
        com = np.einsum("k,...ki->...i", rig.mass, rho) / rig.mass.sum()
        return tau, th.copy(), com


class _PendulumModel(_Model):
    def __init__(self, sp, rig: PendulumRig, tilt, T_c, gamma_v, eps):
        super().__init__(sp, T_c, gamma_v, eps)
        self.rig = rig
        self.tilt = tilt
        self._c = tuple(float(v) for v in rig.com)
        self._J = tuple(tuple(float(v) for v in row) for row in rig.inertia)
        self._base = self.base.ravel().tolist()

    def _frames(self, Y, t):
        Rs = _quat_mats(Y[..., 5:9])
        lam, lamd, lamdd = (
            np.broadcast_to(np.asarray(v, dtype=float), np.shape(t)) for v in self.tilt(t)
        )
        Ry = Rs @ _rot_y(-Y[..., 9])
        Rp = Ry @ _rot_x(lam)
        aw = Rs[..., :, 1]
        bw = Ry[..., :, 0]
        rho = Rp @ self.rig.com
        Jw = Rp @ self.rig.inertia @ np.swapaxes(Rp, -1, -2)
        return aw, bw, rho, Jw, lam, lamd, lamdd

    def _mat(self, Y, t, U):
        R1, M = self.sp.R1, self.rig.mass
        aw, bw, rho, Jw, lam, lamd, lamdd = self._frames(Y, t)
        sig = rho + R1 * _Z
        wrel = -U[..., :1] * aw + lamd[..., None] * bw
        ss = np.einsum("...i,...i->...", sig, sig)
        Mat = (
            self.base
            + M * (ss[..., None, None] * _EYE - sig[..., :, None] * sig[..., None, :])
            + Jw
        )
        n = M * np.cross(sig, np.cross(wrel, rho)) + (Jw @ wrel[..., None])[..., 0]
        return Mat, n, aw, bw, rho, Jw, wrel, lam, lamd, lamdd

    def omega_b(self, Y, t, U):
        Mat, n, *_ = self._mat(Y, t, U)
        return np.linalg.solve(Mat, (Y[..., 2:5] - n)[..., None])[..., 0]

    def rhs_b(self, t, Y, U):
        Mat, n, aw, bw, rho, Jw, wrel, *_ = self._mat(Y, t, U)
        Om = np.linalg.solve(Mat, (Y[..., 2:5] - n)[..., None])[..., 0]
        sp, M = self.sp, self.rig.mass
        rhod = np.cross(Om + wrel, rho)
        vO = sp.R1 * np.cross(Om, _Z)
        pdot = (
            -sp.g * M * np.cross(rho, _Z)
            - _friction_b(Om, self.T_c, self.gamma_v, self.eps)
            - M * np.cross(vO, rhod)
        )
        return np.concatenate(
            [vO[..., :2], pdot, _quat_rates(Y[..., 5:9], Om), U[..., :1]], axis=-1
        )

    def rhs(self, t, y, u):
        """Scalar right-hand side in plain floats (same equations as :meth:`rhs_b`)."""
        R1, g, M = self.sp.R1, self.sp.g, self.rig.mass
        lam, lamd, _ = self.tilt(t)
        lam, lamd = float(lam), float(lamd)
        w, x, yq, z = y[5], y[6], y[7], y[8]
        nq = 1.0 / math.sqrt(w * w + x * x + yq * yq + z * z)
        w, x, yq, z = w * nq, x * nq, yq * nq, z * nq
        # shell rotation columns
        r00, r10, r20 = 1 - 2 * (yq * yq + z * z), 2 * (x * yq + w * z), 2 * (x * z - w * yq)
        r01, r11, r21 = 2 * (x * yq - w * z), 1 - 2 * (x * x + z * z), 2 * (yq * z + w * x)
        r02, r12, r22 = 2 * (x * z + w * yq), 2 * (yq * z - w * x), 1 - 2 * (x * x + yq * yq)
        ca, sa = math.cos(y[9]), math.sin(y[9])
        # yoke = Rs R_y(−α): columns
        y00, y10, y20 = r00 * ca + r02 * sa, r10 * ca + r12 * sa, r20 * ca + r22 * sa
        y02, y12, y22 = -r00 * sa + r02 * ca, -r10 * sa + r12 * ca, -r20 * sa + r22 * ca
        cl, sl = math.cos(lam), math.sin(lam)
        # pendulum = yoke R_x(λ): columns
        p0 = (y00, y10, y20)
        p1 = (r01 * cl + y02 * sl, r11 * cl + y12 * sl, r21 * cl + y22 * sl)
        p2 = (-r01 * sl + y02 * cl, -r11 * sl + y12 * cl, -r21 * sl + y22 * cl)
        c0, c1, c2 = self._c
        rx = c0 * p0[0] + c1 * p1[0] + c2 * p2[0]
        ry = c0 * p0[1] + c1 * p1[1] + c2 * p2[1]
        rz = c0 * p0[2] + c1 * p1[2] + c2 * p2[2]
        # Jw = Rp J Rpᵀ
        Rp = ((p0[0], p1[0], p2[0]), (p0[1], p1[1], p2[1]), (p0[2], p1[2], p2[2]))
        J = self._J
        RJ = [[sum(Rp[i][k] * J[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        Jw = [[sum(RJ[i][k] * Rp[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
        ud = u[0]
        # ω_rel = −α̇ a_w + λ̇ b_w,  a_w = Rs ŷ, b_w = yoke x̂
        ex, ey, ez = -ud * r01 + lamd * y00, -ud * r11 + lamd * y10, -ud * r21 + lamd * y20
        sx, sy, sz = rx, ry, rz + R1
        ss = sx * sx + sy * sy + sz * sz
        B = self._base
        Mm = [
            B[0] + M * (ss - sx * sx) + Jw[0][0],
            -M * sx * sy + Jw[0][1],
            -M * sx * sz + Jw[0][2],
            -M * sy * sx + Jw[1][0],
            B[4] + M * (ss - sy * sy) + Jw[1][1],
            -M * sy * sz + Jw[1][2],
            -M * sz * sx + Jw[2][0],
            -M * sz * sy + Jw[2][1],
            B[8] + M * (ss - sz * sz) + Jw[2][2],
        ]
        # n = M σ × (ω_rel × ρ) + Jw ω_rel
        kx, ky, kz = ey * rz - ez * ry, ez * rx - ex * rz, ex * ry - ey * rx
        n0 = M * (sy * kz - sz * ky) + Jw[0][0] * ex + Jw[0][1] * ey + Jw[0][2] * ez
        n1 = M * (sz * kx - sx * kz) + Jw[1][0] * ex + Jw[1][1] * ey + Jw[1][2] * ez
        n2 = M * (sx * ky - sy * kx) + Jw[2][0] * ex + Jw[2][1] * ey + Jw[2][2] * ez
        wx, wy, wz = _solve3(Mm, y[2] - n0, y[3] - n1, y[4] - n2)
        px, py, pz = wx + ex, wy + ey, wz + ez
        dx, dy, dz = py * rz - pz * ry, pz * rx - px * rz, px * ry - py * rx  # ρ̇
        vx, vy = R1 * wy, -R1 * wx
        fx, fy, fz = self._fr(wx, wy, wz)
        out = np.empty(y.size)
        out[0], out[1] = vx, vy
        # −g M ρ × ẑ − T_f − M v_O × ρ̇
        out[2] = -g * M * ry - fx - M * (vy * dz)
        out[3] = g * M * rx - fy - M * (-vx * dz)
        out[4] = -fz - M * (vx * dy - vy * dx)
        out[5] = 0.5 * (-wx * x - wy * yq - wz * z)
        out[6] = 0.5 * (wx * w + wy * z - wz * yq)
        out[7] = 0.5 * (wy * w + wz * x - wx * z)
        out[8] = 0.5 * (wz * w + wx * yq - wy * x)
        out[9] = ud
        return out

    def outputs_b(self, Y, t, U, Ud, Om, Omd):
        sp, M = self.sp, self.rig.mass
        Mat, n, aw, bw, rho, Jw, wrel, lam, lamd, lamdd = self._mat(Y, t, U)
        ad, add = U[..., :1], Ud[..., :1]
        wp = Om + wrel
        # ω̇_rel = −α̈ a − α̇ (Ω × a) + λ̈ b + λ̇ ((Ω − α̇ a) × b)
        wreld = (
            -add * aw
            - ad * np.cross(Om, aw)
            + lamdd[..., None] * bw
            + lamd[..., None] * np.cross(Om - ad * aw, bw)
        )
        wpd = Omd + wreld
        rhodd = np.cross(wpd, rho) + np.cross(wp, np.cross(wp, rho))
        aO = sp.R1 * np.cross(Omd, _Z)
        Jwp = (Jw @ wp[..., None])[..., 0]
        T = (
            M * np.cross(rho, rhodd + aO - self.g_vec)
            + (Jw @ wpd[..., None])[..., 0]
            + np.cross(wp, Jwp)
        )
        tau = np.stack([-np.einsum("...i,...i", T, aw), np.einsum("...i,...i", T, bw)], -1)
        ang = np.stack([Y[..., 9], lam], -1)
        return tau, ang, rho.copy()


def _t_eval(t_end: float, n_out: int | None, dt: float | None) -> np.ndarray:
    """Output times: ``n = round(t_end/dt) + 1`` uniform samples of [0, t_end] (or
    ``n_out``)."""
    if not (math.isfinite(t_end) and t_end > 0):
        raise FieldError(("t_end",), "t_end: must be positive and finite")
    if dt is not None:
        if not (math.isfinite(dt) and dt > 0):
            raise FieldError(("dt",), "dt: must be positive and finite")
        return np.linspace(0.0, t_end, max(int(round(t_end / dt)), 1) + 1)
    return np.linspace(0.0, t_end, max(int(n_out or 501), 2))


def simulate_cross(
    sp: SphereParams,
    rig: CrossRig,
    motors: Sequence[Any],
    *,
    t_end: float,
    dt: float | None = None,
    n_out: int | None = None,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    theta0: Sequence[float] | None = None,
    omega0: Sequence[float] = (0.0, 0.0, 0.0),
    smooth_eps: float = SMOOTH_EPS,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    max_step: float = math.inf,
    timeout_s: float | None = None,
) -> SpatialRun:
    """Run the cross rig under four (k) motor-speed laws (rad/s, leg relative to the shell
    about its axis).  Starts with the legs at ``theta0`` (default hanging, 0) and the shell
    at ``omega0`` (rad/s, world), at the origin with the identity orientation."""
    if len(motors) != rig.n:
        raise FieldError(("motors",), f"motors: give {rig.n} motor laws")
    laws = [Law(m, f"motors[{i}]") for i, m in enumerate(motors)]
    model = _CrossModel(sp, rig, T_c, gamma_v, smooth_eps)
    t = _t_eval(t_end, n_out, dt)
    th0 = np.zeros(rig.n) if theta0 is None else np.asarray(theta0, dtype=float)
    if th0.shape != (rig.n,) or not np.isfinite(th0).all():
        raise FieldError(("theta0",), f"theta0: give {rig.n} finite angles")
    seg0 = _segments(laws, t_end)[0]
    u0 = np.array([law.on_interval(*seg0)(0.0) for law in laws])
    Mat, n, *_ = model._mat(th0, u0)
    p0 = Mat @ np.asarray(omega0, dtype=float) + n
    y0 = np.concatenate([[0.0, 0.0], p0, [1.0, 0.0, 0.0, 0.0], th0])
    res = model.run(y0, laws, t_end, t, rtol, atol, max_step, timeout_s)
    names = rig.names or tuple(f"motor {i + 1}" for i in range(rig.n))
    return model.finish("cross", t, *res, names)


def _tilt_law(tilt: Any) -> Callable[[Any], tuple[Any, Any, Any]]:
    if isinstance(tilt, int | float | np.floating | np.integer):
        lam = float(tilt)
        if not math.isfinite(lam):
            raise FieldError(("lam",), "lam: must be finite")
        return lambda t: (lam, 0.0, 0.0)
    if callable(tilt):
        return tilt
    raise TypeError("tilt: a number (rad) or a callable t → (λ, λ̇, λ̈)")


def simulate_pendulum(
    sp: SphereParams,
    rig: PendulumRig,
    drive: Any,
    tilt: Any = 0.0,
    *,
    t_end: float,
    dt: float | None = None,
    n_out: int | None = None,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    alpha0: float | None = None,
    omega0: Sequence[float] = (0.0, 0.0, 0.0),
    smooth_eps: float = SMOOTH_EPS,
    rtol: float = 1e-9,
    atol: float = 1e-11,
    max_step: float = math.inf,
    timeout_s: float | None = None,
) -> SpatialRun:
    """Run the pendulum rig: drive motor speed law ``drive`` (α̇, rad/s, relative to the
    shell), tilt ``tilt`` (λ in rad, a number or a callable ``t → (λ, λ̇, λ̈)``; it must be
    continuous).  Starts at rest (or at ``omega0``) with α = ``alpha0`` (default 0: the
    mass centre hanging below the axle) and the tilt at λ(0)."""
    law = Law(drive, "drive")
    tl = _tilt_law(tilt)
    model = _PendulumModel(sp, rig, tl, T_c, gamma_v, smooth_eps)
    t = _t_eval(t_end, n_out, dt)
    a0 = 0.0 if alpha0 is None else float(alpha0)
    y0 = np.concatenate([[0.0, 0.0], np.zeros(3), [1.0, 0.0, 0.0, 0.0], [a0]])
    u0 = np.array([law.on_interval(*_segments([law], t_end)[0])(0.0)])
    Mat, n, *_ = model._mat(y0, np.asarray(0.0), u0)
    y0[2:5] = Mat @ np.asarray(omega0, dtype=float) + n
    res = model.run(y0, [law], t_end, t, rtol, atol, max_step, timeout_s)
    return model.finish("pendulum", t, *res, ("drive", "tilt"))


def tilt_ramp(lam: float, t_ramp: float) -> Callable[[Any], tuple[Any, Any, Any]]:
    """λ(t) rising from 0 to ``lam`` over ``t_ramp`` s with the smooth cubic of Adams'
    STEP (zero rate at both ends), then constant; vectorized."""
    lam, t_ramp = float(lam), float(t_ramp)
    if t_ramp <= 0:
        return _tilt_law(lam)

    def f(t):
        t = np.asarray(t, dtype=float)
        s = np.clip(t / t_ramp, 0.0, 1.0)
        inside = (t > 0) & (t < t_ramp)
        val = lam * s * s * (3 - 2 * s)
        rate = np.where(inside, lam * 6 * s * (1 - s) / t_ramp, 0.0)
        acc = np.where(inside, lam * (6 - 12 * s) / t_ramp**2, 0.0)
        return val, rate, acc

    return f


# ----------------------------------------------------------------- analysis
def circle_fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """Least-squares circle through points (Kåsa fit): centre (xc, yc), radius, and the
    RMS of the radial residuals."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    A = np.column_stack([2 * x, 2 * y, np.ones_like(x)])
    b = x**2 + y**2
    (xc, yc, c), *_ = np.linalg.lstsq(A, b, rcond=None)
    R = math.sqrt(max(c + xc**2 + yc**2, 0.0))
    res = np.hypot(x - xc, y - yc) - R
    return float(xc), float(yc), R, float(np.sqrt(np.mean(res**2)))
