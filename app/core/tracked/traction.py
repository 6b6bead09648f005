"""Traction in vertical and inclined pipes: can the design hold / climb, and what limits it.

Paper section 10 names as further work "values of the coefficient of friction that would
allow estimation of proper loading for the positioning drives".  The studio answers, for a
design in a pipe, with a quasi-static Coulomb model:

Loads (along the pipe axis, climbing up it; γ the inclination, |γ| used):

    W      = G − F_w                                  net weight (params, environment)
    A_hold = W sin γ + P_u                            axial load to hold (tether pull P_u)
    A_climb= W sin γ + P_u + F_D + Σ W_ti             steady climb, W_ti = f N_i (rolling)
    C      = W cos γ                                  weight across the axis (−z of the pipe)

Friction: μ from a surface preset (:data:`FRICTION`) or a number; the safety factor SF
multiplies the load side.  The friction of both tracks adds up (both can push the same way),
so the condition is ``μ N_total ≥ SF · |required friction force|``.

* ``pressing`` (vertical pipes; any pipe where the tracks press opposite walls): the
  mechanism squeezes the tracks on the walls with the press force P per track.  With the
  press axis e (left track's inward wall normal), the cross weight splits into ``C_e = C·e``
  (adds to one track: N_total = 2P + |C_e|) and ``C_t`` across e (carried by friction,
  combined with the axial load: |F| = √(A² + C_t²)).  Hold:
  ``P_hold = max(0, (SF √(A_hold² + C_t²)/μ − |C_e|)/2)``; vertical (C = 0):
  ``2 μ P ≥ SF·A_hold``.  Climb with rolling resistance f N_i: N_total solves
  ``μ N = SF √((A₀ + f N)² + C_t²)`` (a quadratic; impossible if μ ≤ SF·f).
* ``resting`` (horizontal and inclined pipes, tracks on the lower wall): no press force;
  the normal forces come from the weight alone, from the cross-section equilibrium of the two
  wall reactions along the tracks' inward normals (the wedge of tracks at ±θ from the bottom
  gives ``N_total = C / cos θ``).  Hold needs ``μ N_total ≥ SF·A_hold``.

Sprocket torque to climb: :class:`~.dynamics.TrackedModel` (eq. 4.19/4.20, consistent
variant, at a constant climbing speed, β = 0, γ of the pipe) with the design's masses
(``params`` omitted: G = m_total g, m = track mass, m_R = the rest, no buoyancy, no tether) and
the environment (buoyancy, drag; rolling resistance W_ti = f·N_i with the actual normal force
of each track).  It is the torque per sprocket without the safety factor.

Positioning-drive torque to produce the press force: :func:`~.drives.holding_torques` in the
pose with gravity in the body frame, the wall reactions N_i along each track's running-surface
normal at its centre, and the transverse friction split equally between the tracks.  It is
linear in P, so ``max_press_force`` is the largest P at which every drive stays within its
servo's rated torque.

Verdict: ``can_hold`` - both tracks on the wall (fit), friction enough, drives within rating
at P_hold; ``can_climb`` - the same at P_climb and the sprocket torque within
``sprocket_torque_limit`` (if given: the studio knows no published figure for the Microtrac
motor, so without it the track motor is not checked).  ``limited_by``: ``None`` if it can
climb, else the first failing of ``fit``, ``friction``, ``servo``, ``track_motor`` (hold
first).

Friction coefficients (:data:`FRICTION`): representative values for elastomer (rubber /
polyurethane) track treads on the wall materials, from general engineering friction tables
(rubber on dry steel ~0.6-0.8, on dry concrete ~0.6-0.85; water films roughly a third lower,
oil films to 0.1-0.25).  They are not measured for the Microtrac - the paper's section 10
asks for exactly those measurements - so pass ``mu`` when a measured value is known.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Annotated

import numpy as np
from pydantic import Field

from app.core.errors import FieldError

from .drives import DEFAULT_G, Loads, TrackForce, holding_torques
from .dynamics import TrackedModel
from .environment import Environment, apply_environment
from .mechanism import JOINT_NAMES, SIDES, Joints, Mechanism, check_joints, solve_loop
from .params import TrackedParams
from .pipes import Pipe, pipe_frame
from .servos import DEFAULT_SERVO, rate_drives

__all__ = [
    "FRICTION",
    "DEFAULT_SAFETY_FACTOR",
    "TractionResult",
    "default_params",
    "friction_coefficient",
    "press_force_climb",
    "press_force_hold",
    "traction",
]

FRICTION: dict[str, tuple[float, str]] = {
    "steel": (0.6, "elastomer tread on dry steel (tables: rubber-steel 0.6-0.8)"),
    "steel_wet": (0.4, "elastomer tread on wet steel"),
    "steel_oily": (0.15, "elastomer tread on oily steel (lubricated contact)"),
    "pvc": (0.5, "elastomer tread on dry PVC"),
    "pvc_wet": (0.3, "elastomer tread on wet PVC"),
    "pvc_oily": (0.1, "elastomer tread on oily PVC"),
    "concrete": (0.7, "elastomer tread on dry concrete (tables: rubber-concrete 0.6-0.85)"),
    "concrete_wet": (0.5, "elastomer tread on wet concrete / slime"),
    "concrete_oily": (0.25, "elastomer tread on oily concrete"),
}
"""Representative friction coefficients μ per wall surface (module docstring), with notes."""

DEFAULT_SAFETY_FACTOR = 1.5
SafetyFactor = Annotated[float, Field(ge=1, le=10, allow_inf_nan=False)]
"""The traction check's safety factor (friction force ≥ SF × what it carries)."""
DEFAULT_CLIMB_SPEED = 0.05  # m/s; the steady torques do not depend on it (only its sign)


MIN_MU = 0.01
"""Physical floor of a given friction coefficient (PTFE on steel is ≈ 0.04): below it the
press force a load needs (load / μ) is no longer a number a robot could make."""
FrictionCoefficient = Annotated[float, Field(ge=MIN_MU, le=5, allow_inf_nan=False)]
"""A wall friction coefficient μ given as a number (instead of a surface preset)."""
MIN_SPROCKET_TORQUE = 1e-3
"""Physical floor of a track motor's torque limit (N·m): a motor of less drives nothing, and
the pressing it would need overflows."""
SprocketTorqueLimit = Annotated[float, Field(ge=MIN_SPROCKET_TORQUE, le=1000, allow_inf_nan=False)]
"""A track motor's torque limit (N·m), wherever one is accepted (traction, a run's verdict)."""


def friction_coefficient(surface: str | None = None, mu: float | None = None) -> tuple[float, str]:
    """μ and where it came from: a number wins, else the surface preset."""
    if mu is not None:
        if not (math.isfinite(mu) and MIN_MU <= mu <= 5):
            raise FieldError(("mu",), f"mu: {mu} must be within [{MIN_MU}, 5]")
        return float(mu), "given"
    if surface is None:
        raise FieldError(("surface",), "surface: give a surface preset or mu")
    if surface not in FRICTION:
        raise FieldError(("surface",), f"surface: {surface!r} is not one of {', '.join(FRICTION)}")
    value, note = FRICTION[surface]
    return value, f"surface preset {surface!r}: {note} (representative, not measured)"


def default_params(mech: Mechanism, g: float = DEFAULT_G) -> TrackedParams:
    """Section-8 parameters with the design's masses, no buoyancy and no tether pull."""
    m_total = mech.total_mass
    return TrackedParams(
        m=mech.track_mass,
        m_R=m_total - 2 * mech.track_mass,
        G=m_total * g,
        F_w=0.0,
        P_u=0.0,
    )


def press_force_hold(A: float, mu: float, sf: float, C_e: float = 0.0, C_t: float = 0.0) -> float:
    """Press force per track to hold an axial load A (module docstring)."""
    return max(0.0, (sf * math.hypot(A, C_t) / mu - abs(C_e)) / 2)


def press_force_climb(
    A0: float, mu: float, sf: float, f: float = 0.0, C_e: float = 0.0, C_t: float = 0.0
) -> float | None:
    """Press force per track to climb against A0 + f·N_total (None: friction cannot)."""
    a = mu**2 - (sf * f) ** 2
    if a <= 0:
        return None
    b = -2 * sf**2 * f * A0
    c = -(sf**2) * (A0**2 + C_t**2)
    N = (-b + math.sqrt(max(b * b - 4 * a * c, 0.0))) / (2 * a)
    if mu * N < sf * f * N:  # pragma: no cover - excluded by a > 0
        return None
    return max(0.0, (N - abs(C_e)) / 2)


@dataclass(frozen=True)
class TractionResult:
    can_hold: bool
    can_climb: bool
    required_press_force: float | None
    press_force_hold: float | None
    press_force_climb: float | None
    required_drive_torque: float | None
    drive_torques: dict[str, float] | None
    sprocket_torque: float | None
    limited_by: str | None
    hold_limited_by: str | None
    mu: float
    mu_source: str
    safety_factor: float
    mode: str
    joints: Joints | None
    weight: float
    axial_load_hold: float
    axial_load_climb: float | None
    normal_forces: dict[str, float] | None
    max_press_force: float | None
    sprocket_torque_limit: float | None
    servo: str
    gamma: float
    notes: list[str] = field(default_factory=list)


def _normals(mech: Mechanism, q: np.ndarray) -> dict[str, np.ndarray]:
    """Outward running-surface normals of the tracks in the body frame (3D)."""
    out = {}
    for k, side in enumerate(SIDES):
        s = 1.0 if side == "left" else -1.0
        st = solve_loop(mech, q[3 * k], q[3 * k + 1], q[3 * k + 2])
        tau = float(st.tau)
        out[side] = np.array([0.0, s * math.sin(tau), -math.cos(tau)])
    return out


def _feasible_press(tau0: np.ndarray, tau1: np.ndarray, rated: np.ndarray):
    """Interval of P ≥ 0 with |tau0 + P tau1| ≤ rated for all drives (None if empty)."""
    lo, hi = 0.0, math.inf
    for a, b, r in zip(tau0, tau1, rated, strict=True):
        if abs(b) < 1e-15:
            if abs(a) > r:
                return None
            continue
        p1, p2 = sorted(((-r - a) / b, (r - a) / b))
        lo, hi = max(lo, p1), min(hi, p2)
    return (lo, hi) if lo <= hi else None


@dataclass(frozen=True)
class _Loads:
    """The loads of the design in its pipe (module docstring): parameters at the pipe's
    slope, rolling coefficient f, net weight W, axial loads A_hold and A₀, cross weight C."""

    params: TrackedParams
    f_roll: float
    W: float
    A_hold: float
    A0: float
    C: float
    gamma: float


@dataclass(frozen=True)
class _Frames:
    """The pose's frames: body → pipe rotation, wall reaction directions (pipe frame) and
    gravity in the body frame."""

    R_pb: np.ndarray
    n_in: dict[str, np.ndarray]
    g_body: np.ndarray


@dataclass(frozen=True)
class _Wall:
    """What the walls must give: press forces (None: friction cannot), whether friction
    suffices, the climbing axial load, the normal forces, the press-axis split of C."""

    P_hold: float | None
    P_climb: float | None
    fric_hold: bool
    fric_climb: bool
    A_climb: float | None
    normal: dict[str, float] | None
    C_e: float = 0.0
    C_t: float = 0.0
    e: np.ndarray | None = None


_Z_PIPE = np.array([0.0, 0.0, 1.0])  # cross weight is C along −z_p; walls must push +C z_p


def _check_inputs(
    safety_factor: float, sprocket_torque_limit: float | None, surface: str | None, mu
) -> None:
    if not (math.isfinite(safety_factor) and 1.0 <= safety_factor <= 10.0):
        raise FieldError(
            ("safety_factor",), f"safety_factor: {safety_factor} must be within [1, 10]"
        )
    if sprocket_torque_limit is not None and not (
        math.isfinite(sprocket_torque_limit) and sprocket_torque_limit >= MIN_SPROCKET_TORQUE
    ):
        raise FieldError(
            ("sprocket_torque_limit",),
            f"sprocket_torque_limit: must be at least {MIN_SPROCKET_TORQUE} N·m (a number)",
        )
    if surface is not None and mu is not None:
        raise FieldError(("mu",), "mu: give either surface or mu, not both")


def _loads(
    mech: Mechanism,
    pipe: Pipe,
    params: TrackedParams | None,
    environment: Environment | None,
    g: float,
    notes: list[str],
) -> _Loads:
    """Parameters at |γ| of the pipe with the environment's forces, and the loads."""
    p = params if params is not None else default_params(mech, g)
    gamma = abs(pipe.gamma)
    p = p.model_copy(update={"gamma": gamma})
    f_roll = 0.0
    if environment is not None:
        p, how = apply_environment(p, environment)
        if environment.rolling_coefficient is not None:
            f_roll = environment.rolling_coefficient
            if environment.W_t1 is None and environment.W_t2 is None:
                p = p.model_copy(update={"W_t1": 0.0, "W_t2": 0.0})
                notes.append(
                    f"rolling resistance W_ti = f·N_i with f = {f_roll:g} and the "
                    "actual normal force of each track"
                )
        for k in ("F_w", "F_D"):
            notes.append(f"{k}: {how[k]}")
    W = p.G - p.F_w
    A_hold = W * math.sin(gamma) + p.P_u
    A0 = A_hold + p.F_D + p.W_t1 + p.W_t2
    return _Loads(p, f_roll, W, A_hold, A0, W * math.cos(gamma), gamma)


def _pose(mech: Mechanism, pipe: Pipe, joints: Joints | None, mode: str, notes: list[str]):
    """(joints, fit) of the pose, or (joints, why) when no pose has both tracks on the wall."""
    from .autofit import autofit
    from .fit import check_fit

    if joints is None:
        af = autofit(mech, pipe, mode=mode)
        if af.joints is None:
            return None, af.message
        notes.append(f"pose from auto-fit: {af.message}")
        joints, fit = af.joints, af.fit
    else:
        check_joints(mech, joints)
        fit = check_fit(mech, joints, pipe, mode=mode)
    if not (fit.fits and all(t.in_contact for t in fit.tracks)):
        return joints, "; ".join(fit.reasons) or "the tracks are not both on the wall"
    return joints, fit


def _frames(mech: Mechanism, pipe: Pipe, q: np.ndarray, fit, g: float) -> _Frames:
    R_wb = fit.body_transform[:3, :3]
    R_pb = pipe_frame(pipe)[:3, :3].T @ R_wb  # body → pipe frame
    n_out = _normals(mech, q)  # body frame
    return _Frames(
        R_pb=R_pb,
        n_in={s: -(R_pb @ n_out[s]) for s in SIDES},
        g_body=R_wb.T @ np.array([0.0, 0.0, -g]),
    )


def _wall_resting(L: _Loads, fr: _Frames, mu: float, sf: float, notes: list[str]) -> _Wall | None:
    """Tracks on the lower wall: the weight alone gives the normal forces (None: it cannot
    be carried in this pose)."""
    Mx = np.column_stack([fr.n_in["left"][1:], fr.n_in["right"][1:]])
    try:
        N = np.linalg.solve(Mx, L.C * _Z_PIPE[1:])
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(N)) or np.any(N < -1e-9):
        return None
    N = np.maximum(N, 0.0)
    N_tot = float(N.sum())
    fric_hold = mu * N_tot >= sf * L.A_hold
    A_climb = L.A0 + L.f_roll * N_tot
    fric_climb = mu * N_tot >= sf * A_climb
    if not fric_climb:
        notes.append(
            "resting on the lower wall: the weight alone presses the tracks; a "
            "pressing pose (mode 'pressing') can add a press force where the pipe "
            "allows the parallel extension"
        )
    return _Wall(
        P_hold=0.0 if fric_hold else None,
        P_climb=0.0 if fric_climb else None,
        fric_hold=fric_hold,
        fric_climb=fric_climb,
        A_climb=A_climb,
        normal={"left": float(N[0]), "right": float(N[1])},
    )


def _wall_pressing(L: _Loads, fr: _Frames, mu: float, sf: float) -> _Wall:
    """Tracks pressed on opposite walls: the press force per track to hold and to climb."""
    e = fr.n_in["left"]
    C_vec = L.C * _Z_PIPE
    C_e = float(C_vec @ e)
    C_t = float(np.linalg.norm(C_vec - C_e * e))
    P_climb = press_force_climb(L.A0, mu, sf, L.f_roll, C_e, C_t)
    return _Wall(
        P_hold=press_force_hold(L.A_hold, mu, sf, C_e, C_t),
        P_climb=P_climb,
        fric_hold=True,
        fric_climb=P_climb is not None,
        A_climb=None if P_climb is None else L.A0 + L.f_roll * (2 * P_climb + abs(C_e)),
        normal=None,
        C_e=C_e,
        C_t=C_t,
        e=e,
    )


def _track_loads(mode: str, L: _Loads, fr: _Frames, wall: _Wall, P: float | None) -> Loads:
    """The positioning drives' loads at press force ``P`` (resting: the normal forces)."""
    forces = []
    if mode == "resting":
        for s in SIDES:
            forces.append(TrackForce(side=s, force=(0.0, 0.0, wall.normal[s])))
    else:
        extra = {"left": max(0.0, wall.C_e), "right": max(0.0, -wall.C_e)}
        t_dir = L.C * _Z_PIPE - wall.C_e * wall.e  # the walls' transverse friction (pipe)
        t_body = fr.R_pb.T @ t_dir
        for s in SIDES:
            forces.append(TrackForce(side=s, force=(0.0, 0.0, (P or 0.0) + extra[s])))
            forces.append(TrackForce(side=s, force=tuple(0.5 * t_body), frame="body"))
    return Loads(gravity=tuple(fr.g_body), track_forces=tuple(forces))


def _climb_sprocket_torque(
    mode: str, L: _Loads, wall: _Wall, climb_speed: float
) -> tuple[float, dict[str, float] | None]:
    """Sprocket torque to climb steadily (eq. 4.19/4.20 inverse dynamics) and the normal
    forces of the climb."""
    if mode == "resting":
        Ni = (wall.normal["left"], wall.normal["right"])
    else:
        Ni = (wall.P_climb + max(0.0, wall.C_e), wall.P_climb + max(0.0, -wall.C_e))
    pc = L.params
    if L.f_roll:
        pc = pc.model_copy(update={"W_t1": L.f_roll * Ni[0], "W_t2": L.f_roll * Ni[1]})
    w = climb_speed / (pc.r * (1 - pc.s1)), climb_speed / (pc.r * (1 - pc.s2))
    inv = TrackedModel(pc).inverse_dynamics(np.array(w), np.zeros(2), 0.0, L.gamma)
    normal = {"left": Ni[0], "right": Ni[1]} if mode == "pressing" else wall.normal
    return float(np.max(inv.M_n)), normal


def _limits(
    wall: _Wall, servo_ok, sprocket: float | None, sprocket_torque_limit: float | None
) -> tuple[str | None, str | None]:
    """(hold, climb) limiting causes: None, friction, servo or track_motor (hold first)."""
    hold = None
    if not wall.fric_hold:
        hold = "friction"
    elif not servo_ok(wall.P_hold):
        hold = "servo"
    climb = hold
    if climb is None:
        if not wall.fric_climb:
            climb = "friction"
        elif not servo_ok(wall.P_climb):
            climb = "servo"
        elif sprocket_torque_limit is not None and sprocket > sprocket_torque_limit:
            climb = "track_motor"
    return hold, climb


def traction(
    mech: Mechanism,
    pipe: Pipe,
    *,
    joints: Joints | None = None,
    surface: str | None = None,
    mu: float | None = None,
    safety_factor: float = DEFAULT_SAFETY_FACTOR,
    params: TrackedParams | None = None,
    environment: Environment | None = None,
    servo: str = DEFAULT_SERVO,
    sprocket_torque_limit: float | None = None,
    mode: str | None = None,
    climb_speed: float = DEFAULT_CLIMB_SPEED,
    rated_fraction: float | None = None,
) -> TractionResult:
    """Hold / climb verdict of the design in ``pipe`` (module docstring).  ``joints`` omitted:
    auto-fit's pose; ``surface`` and ``mu`` omitted: the pipe's surface preset.

    The steps: the loads, the pose, the wall forces (resting or pressing), the positioning
    drives' torques (linear in the press force), the sprocket torque to climb, the verdicts.
    """
    from .fit import resolve_mode

    _check_inputs(safety_factor, sprocket_torque_limit, surface, mu)
    mu_v, mu_src = friction_coefficient(None if mu is not None else (surface or pipe.surface), mu)
    m = resolve_mode(pipe, mode)
    g = DEFAULT_G if environment is None else environment.g
    sf = float(safety_factor)
    notes: list[str] = []
    L = _loads(mech, pipe, params, environment, g, notes)
    # What every verdict reports, whether the design fits or not.
    inputs = dict(
        mu=mu_v,
        mu_source=mu_src,
        safety_factor=sf,
        mode=m,
        weight=L.W,
        axial_load_hold=L.A_hold,
        sprocket_torque_limit=sprocket_torque_limit,
        servo=servo,
        gamma=L.gamma,
    )

    joints, fit = _pose(mech, pipe, joints, m, notes)
    if isinstance(fit, str):
        return _no_fit(inputs, notes + [fit], joints)
    q = joints.as_array()
    fr = _frames(mech, pipe, q, fit, g)
    if m == "resting":
        wall = _wall_resting(L, fr, mu_v, sf, notes)
        if wall is None:
            why = "the tracks cannot carry the weight in this pose"
            return _no_fit(inputs, notes + [why], joints)
    else:
        wall = _wall_pressing(L, fr, mu_v, sf)

    rated = np.array(
        [r.rated_torque for r in rate_drives(np.zeros(6), servo, None, rated_fraction)]
    )
    if m == "resting":
        tau0 = holding_torques(mech, q, _track_loads(m, L, fr, wall, None))
        tau1 = np.zeros(6)
    else:
        tau0 = holding_torques(mech, q, _track_loads(m, L, fr, wall, 0.0))
        tau1 = holding_torques(mech, q, _track_loads(m, L, fr, wall, 1.0)) - tau0
    window = _feasible_press(tau0, tau1, rated)
    max_press = None if (window is None or m == "resting") else float(window[1])

    def servo_ok(P: float | None) -> bool:
        if P is None:
            return False
        if m == "resting":
            return bool(np.all(np.abs(tau0) <= rated))
        return window is not None and window[0] - 1e-9 <= P <= window[1] + 1e-9

    P_show = wall.P_climb if wall.P_climb is not None else wall.P_hold
    tau_show = None if P_show is None else (tau0 + (P_show or 0.0) * tau1)

    sprocket, normal = None, wall.normal
    if wall.fric_climb:
        sprocket, normal = _climb_sprocket_torque(m, L, wall, climb_speed)
    hold_reason, climb_reason = _limits(wall, servo_ok, sprocket, sprocket_torque_limit)
    if sprocket_torque_limit is None:
        notes.append(
            "track motor not checked: no sprocket_torque_limit given (the studio knows "
            "no published torque figure for the Microtrac's motor)"
        )
    if m == "pressing" and math.cos(L.gamma) > 1e-12:
        notes.append(
            f"cross weight {L.C:.4g} N: {abs(wall.C_e):.4g} N along the press axis, "
            f"{wall.C_t:.4g} N carried by friction across it (split equally)"
        )
    return TractionResult(
        can_hold=hold_reason is None,
        can_climb=climb_reason is None,
        required_press_force=wall.P_climb,
        press_force_hold=wall.P_hold,
        press_force_climb=wall.P_climb,
        required_drive_torque=None if tau_show is None else float(np.max(np.abs(tau_show))),
        drive_torques=None
        if tau_show is None
        else {n: float(v) for n, v in zip(JOINT_NAMES, tau_show, strict=True)},
        sprocket_torque=sprocket,
        limited_by=climb_reason,
        hold_limited_by=hold_reason,
        joints=joints,
        axial_load_climb=wall.A_climb,
        normal_forces=normal,
        max_press_force=max_press,
        notes=notes,
        **inputs,
    )


def _no_fit(inputs: dict, notes: list[str], joints: Joints | None = None) -> TractionResult:
    """The ``fit`` verdict (no pose with both tracks carrying on the wall): only the loads."""
    return TractionResult(
        can_hold=False,
        can_climb=False,
        required_press_force=None,
        press_force_hold=None,
        press_force_climb=None,
        required_drive_torque=None,
        drive_torques=None,
        sprocket_torque=None,
        limited_by="fit",
        hold_limited_by="fit",
        joints=joints,
        axial_load_climb=None,
        normal_forces=None,
        max_press_force=None,
        notes=notes,
        **inputs,
    )
