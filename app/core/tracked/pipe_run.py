"""The tracked robot's run in its pipe: slope from the pipe, wall contacts, hold or slide.

The equations of sections 3–4 describe a robot on a plane inclined by γ.  In a pipe that plane
is the plane of motion through the pipe axis (:mod:`.wall_contacts`): its up-slope direction is
the axis, so γ is the axis' inclination — 0 horizontal, 90° vertical, the inclination of an
inclined pipe — unless the caller overrides it, and then the pipe is taken tilted to match
(:func:`pipe_at`).  :func:`run_in_pipe`:

1. γ from the pipe (or the override) into the parameters; ``hold`` mode: the sprocket torques
   that hold the robot at rest on that slope (eq. 4.19/4.20 at α̇ = α̈ = 0,
   :func:`holding_torques`);
2. the run (:func:`.simulate.simulate`), whose result gives s_C, v_s, a_s along the axis;
3. the wall check at every output sample (:func:`.wall_contacts.wall_check`); policy
   ``stop`` (default) cuts the run at the first contact, ``continue`` keeps it and reports
   every contact;
4. the traction verdict (:func:`traction_verdict`): whether the wall friction can carry what
   the sprockets transmit, and whether the robot climbs, holds, rolls back or slides.

Traction.  The wall's tangential force on the tracks along the heading is, from the momentum
balance of the whole robot, ``F = (m_R + 2m) V̇ + (G − F_w) ż/V + P_u + F_D sgn V`` (ż/V =
sin γ for the printed slope form, sin γ cos β corrected).  The wall can give ``μ N``: N the
normal forces of :func:`.traction.traction` for a resting robot (the weight on the tracks'
wedge), ``2 P`` for a pressing one (P the press force per track: the drive set-up's payload,
by default the robot's weight); a pressing robot in an inclined pipe must also carry the
cross weight ``(G − F_w) cos γ`` by friction (``|F|`` becomes ``√(F² + C²)``, conservative).
Where ``|F| > μ N`` the tracks slip on the wall — the equations, which assume the tracks
roll with the slip s of eq. 3.3, no longer hold from there.  A sprocket torque below the
holding torque lets the robot roll back: the equations have no motor brake, so a robot with
zero torque back-drives its track motors and rolls down with the acceleration of eq. 4.20
(less than free fall: the sprocket inertia I_X turns with it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, Field

from app.core.control.tracked import TrackedController, TrackedDisturbance
from app.core.control.tracked_run import simulate_controlled
from app.core.control.tracked_trace import ControlTrace
from app.core.errors import FieldError

from .drives import DEFAULT_G, default_payload
from .dynamics import TrackedModel
from .fit import resolve_mode
from .mechanism import Joints, Mechanism
from .params import SlopeForm, TrackedParams, Variant
from .pipes import Pipe
from .profiles import ArcProfile, StraightProfile, TurnProfile
from .simulate import InitialState, SimulationResult, TorqueSpec, simulate
from .traction import friction_coefficient, traction
from .wall_contacts import WallCheck, WallContact, wall_check

__all__ = [
    "ContactPolicy",
    "Motion",
    "PipeRun",
    "TractionVerdict",
    "gamma_for",
    "holding_torques",
    "pipe_at",
    "run_in_pipe",
    "traction_verdict",
]

ContactPolicy = Literal["stop", "continue"]
Motion = Literal["climbs", "holds", "rolls_back", "slides", "drives", "rests"]

_STILL = 1e-9  # m/s: |v_s| below this is at rest


class TractionVerdict(BaseModel):
    """Whether the wall carries the run, and how the robot moves along the axis."""

    motion: Motion = Field(
        description="`climbs`, `holds`, `rolls_back` (torque below the holding torque: the "
        "track motors are back-driven), `slides` (the tracks need more wall friction than "
        "μN), in a horizontal pipe `drives` or `rests`."
    )
    text: str = Field(description="The verdict in words.")
    mu: float | None = Field(None, description="Friction coefficient of the pipe's surface.")
    normal_force: float | None = Field(
        None, description="Total normal force of the wall on the tracks (N)."
    )
    friction_capacity: float | None = Field(None, description="μ N (N).")
    friction_needed: float | None = Field(
        None, description="Largest wall friction force the run needs (N)."
    )
    slip_time: float | None = Field(
        None, description="First instant the tracks need more than μ N (s); none: never."
    )
    holding_torques: tuple[float, float] = Field(
        description="Sprocket torques that hold the robot at rest on this slope (N·m)."
    )
    sprocket_torque_limit: float | None = Field(
        None, description="Track motor limit checked (N·m); none: not checked."
    )
    over_motor_limit: bool = Field(
        False, description="A sprocket torque of the run exceeds the track motor limit."
    )


@dataclass(frozen=True)
class PipeRun:
    """A run in the pipe: the (possibly stopped) result, the slope used, contacts, verdicts."""

    result: SimulationResult
    gamma: float
    gamma_source: str  # "pipe" or "override"
    pipe: Pipe  # the pipe as run (tilted to γ when overridden)
    wall: WallCheck
    contacts: list[WallContact]
    stopped_at: float | None
    traction: TractionVerdict
    verdict: str
    warnings: tuple[str, ...]
    control: ControlTrace | None = None  # a closed-loop run's controller side

    @property
    def clearance(self) -> np.ndarray:
        """Smallest part clearance per kept sample (m)."""
        return self.wall.min_clearance[: self.result.t.size]


def gamma_for(pipe: Pipe, override: float | None = None) -> tuple[float, str]:
    """The slope of the dynamics: the override if given, else the pipe axis' inclination."""
    if override is not None:
        if not (math.isfinite(override) and abs(override) <= math.pi / 2):
            raise FieldError(("gamma",), f"gamma: {override} must be within [−π/2, π/2] rad")
        return float(override), "override"
    return pipe.gamma, "pipe"


def pipe_at(pipe: Pipe, gamma: float) -> Pipe:
    """``pipe`` with its axis inclined by ``gamma`` (horizontal at 0, vertical at ±90°)."""
    if abs(gamma - pipe.gamma) < 1e-15:
        return pipe
    if gamma == 0.0:
        update = {"orientation": "horizontal", "inclination": 0.0}
    elif abs(abs(gamma) - math.pi / 2) < 1e-12:
        update = {"orientation": "vertical", "inclination": 0.0}
    else:
        update = {"orientation": "inclined", "inclination": gamma}
    return Pipe.model_validate({**pipe.model_dump(), **update})


def holding_torques(model: TrackedModel, beta: float = 0.0) -> tuple[float, float]:
    """Sprocket torques that keep the robot at rest on its slope (eq. 4.20 at α̇ = α̈ = 0:
    ``½ ((G − F_w) sin γ + P_u) r (1 − s_i)`` for the printed slope form)."""
    M = model.inverse_dynamics(np.zeros(2), np.zeros(2), beta).M_n
    return float(M[0]), float(M[1])


def _wall_normal(
    mech: Mechanism, joints: Joints, pipe: Pipe, params: TrackedParams, mode: str, press: float
) -> tuple[float | None, float, list[str]]:
    """Total normal force of the wall on the tracks (N), the cross weight friction must also
    carry, and notes."""
    W = params.G - params.F_w
    if mode == "pressing":
        cross = abs(W * math.cos(pipe.gamma)) if pipe.orientation != "vertical" else 0.0
        return 2 * press, cross, [f"press force {press:.4g} N per track"]
    tr = traction(mech, pipe, joints=joints, params=params, mode=mode)
    if tr.normal_forces is None:
        return None, 0.0, tr.notes
    return float(sum(tr.normal_forces.values())), 0.0, ["normal forces from the weight"]


def traction_verdict(
    model: TrackedModel,
    result: SimulationResult,
    mech: Mechanism,
    joints: Joints,
    pipe: Pipe,
    *,
    mode: str | None = None,
    press_force: float | None = None,
    mu: float | None = None,
    sprocket_torque_limit: float | None = None,
) -> TractionVerdict:
    """Hold / climb / roll back / slide of a run (module docstring)."""
    p = model.params
    m = resolve_mode(pipe, mode)
    mu_v, _ = friction_coefficient(pipe.surface if mu is None else None, mu)
    press = default_payload(mech) if press_force is None else float(press_force)
    N, cross, _notes = _wall_normal(mech, joints, pipe, p, m, press)
    hold = holding_torques(model, float(result.beta[0]))
    # the wall's tangential force along the heading (module docstring)
    rho = p.r * np.array([1 - p.s1, 1 - p.s2])
    V = 0.5 * (np.stack([result.alpha_dot1, result.alpha_dot2], -1) @ rho)
    rates = np.stack([result.alpha_dot1, result.alpha_dot2], -1)
    M_n = np.stack([result.M_n1, result.M_n2], -1)
    V_dot = 0.5 * (model.accelerations(rates, result.beta, M_n) @ rho)
    g_along = math.sin(p.gamma) * (np.cos(result.beta) if model.slope_form == "corrected" else 1)
    F = model.translational_mass * V_dot + (p.G - p.F_w) * g_along + p.P_u + p.F_D * np.sign(V)
    need = np.hypot(F, cross)
    capacity = None if N is None else mu_v * N
    slip = None
    if capacity is not None:
        over = np.flatnonzero(need > capacity * (1 + 1e-9))
        slip = float(result.t[over[0]]) if over.size else None
    torques = np.stack([result.M_n1, result.M_n2], -1)
    over_motor = sprocket_torque_limit is not None and bool(
        np.any(np.abs(torques) > sprocket_torque_limit)
    )
    motion, text = _motion_words(result, p.gamma, hold, slip, capacity, need, mu_v, N)
    if sprocket_torque_limit is None:
        text += " Track motor not checked (no sprocket torque limit given)."
    elif over_motor:
        text += (
            f" The sprocket torques reach {np.max(np.abs(torques)):.3g} N·m, beyond the track "
            f"motor limit of {sprocket_torque_limit:.3g} N·m."
        )
    return TractionVerdict(
        motion=motion,
        text=text,
        mu=mu_v,
        normal_force=N,
        friction_capacity=capacity,
        friction_needed=float(np.max(need)),
        slip_time=slip,
        holding_torques=hold,
        sprocket_torque_limit=sprocket_torque_limit,
        over_motor_limit=over_motor,
    )


def _motion_words(result, gamma, hold, slip, capacity, need, mu, N) -> tuple[Motion, str]:
    ds = float(result.s_C[-1] - result.s_C[0])
    still = bool(np.all(np.abs(result.v_s) <= _STILL))
    hold_txt = f"holding torque {hold[0]:.4g} / {hold[1]:.4g} N·m"
    if slip is not None:
        return "slides", (
            f"At t = {slip:.3g} s the tracks slide on the wall: they need "
            f"{float(np.max(need)):.4g} N of friction, the wall gives μN = {mu:g} × {N:.4g} N = "
            f"{capacity:.4g} N; the equations (tracks rolling without sliding) do not hold from "
            "there."
        )
    cap = (
        ""
        if capacity is None
        else f" (wall friction used: up to {float(np.max(need)):.3g} of μN = {capacity:.3g} N)"
    )
    if abs(gamma) < 1e-12:
        if still:
            return "rests", "The robot stays at rest" + cap + "."
        return "drives", f"The robot drives {ds:+.4g} m along the axis{cap}."
    up = "up" if gamma > 0 else "down"
    if still:
        return "holds", f"The sprocket torques hold the robot in place ({hold_txt}){cap}."
    if ds * math.copysign(1.0, gamma) > 0:
        return "climbs", f"The robot climbs {abs(ds):.4g} m {up} the pipe{cap}."
    a = float(np.mean(result.a_s)) if result.t.size else 0.0
    zero = bool(np.all(result.M_n1 == 0) and np.all(result.M_n2 == 0))
    how = (
        "with zero sprocket torque the equations have no brake: the track motors are "
        "back-driven and the robot rolls down"
        if zero
        else f"the sprocket torques are below the {hold_txt}: the robot rolls back, "
        "back-driving the track motors,"
    )
    return "rolls_back", (
        f"{how[0].upper()}{how[1:]} {abs(ds):.4g} m (mean acceleration {a:.3g} m/s² along the "
        f"axis; free fall along it would be {DEFAULT_G * math.sin(abs(gamma)):.3g} m/s²){cap}."
    )


def run_in_pipe(
    params: TrackedParams,
    pipe: Pipe,
    mech: Mechanism,
    joints: Joints,
    *,
    torques: tuple[TorqueSpec, TorqueSpec] | None = None,
    profile: StraightProfile | TurnProfile | ArcProfile | None = None,
    hold: bool = False,
    t_end: float | None = None,
    dt: float,
    initial: InitialState | None = None,
    variant: Variant = "consistent",
    slope_form: SlopeForm = "printed",
    gamma: float | None = None,
    contact_policy: ContactPolicy = "stop",
    fit_mode: str | None = None,
    press_force: float | None = None,
    sprocket_torque_limit: float | None = None,
    max_samples: int | None = None,
    timeout_s: float | None = None,
    controller: TrackedController | None = None,
    disturbance: TrackedDisturbance | None = None,
    feedback: bool = True,
) -> PipeRun:
    """Run the robot in ``pipe`` (module docstring).  Exactly one of ``torques``, ``profile``
    and ``hold``.  Raises what :func:`.simulate.simulate` raises, ``ValueError`` for a bad
    γ or policy.  With a ``controller`` or a ``disturbance`` the run is the sampled one of
    :func:`app.core.control.tracked_run.simulate_controlled` (``feedback=False``: its open
    loop), and the verdict checks the controller's torque limit unless one is given."""
    if sum((torques is not None, profile is not None, bool(hold))) != 1:
        raise ValueError("give exactly one of 'torques', 'profile' or 'hold'")
    if contact_policy not in ("stop", "continue"):
        raise FieldError(
            ("contacts",), f"contacts: {contact_policy!r} must be 'stop' or 'continue'"
        )
    g, source = gamma_for(pipe, gamma)
    run_pipe = pipe_at(pipe, g) if source == "override" else pipe
    p = params.model_copy(update={"gamma": g})
    model = TrackedModel(p, variant=variant, slope_form=slope_form)
    beta0 = 0.0 if initial is None else initial.beta
    if hold:
        torques = holding_torques(model, beta0)
    kw = {} if max_samples is None else {"max_samples": max_samples}
    control = None
    if controller is not None or disturbance is not None:
        if profile is not None:
            raise FieldError(
                ("controller",),
                "controller: a profile run follows its motion by inverse dynamics; control "
                "and disturbances act on a torque or hold run",
            )
        controlled = simulate_controlled(
            model,
            controller or TrackedController(),
            torques=torques,
            t_end=t_end,
            dt=dt,
            initial=initial,
            disturbance=disturbance,
            feedback=feedback,
            timeout_s=timeout_s,
            **kw,
        )
        result, control = controlled.result, controlled.trace
        if sprocket_torque_limit is None and controller is not None:
            sprocket_torque_limit = controller.torque_limit
    else:
        result = simulate(
            model,
            torques=torques,
            profile=profile,
            t_end=t_end,
            dt=dt,
            initial=initial,
            timeout_s=timeout_s,
            **kw,
        )
    wall = wall_check(
        mech,
        joints,
        run_pipe,
        result.t,
        result.x_C,
        result.beta,
        mode=fit_mode,
        until_first=contact_policy == "stop",
    )
    contacts = list(wall.contacts)
    stopped = None
    warnings = list(result.warnings)
    if contacts and contact_policy == "stop":
        first = contacts[0]
        contacts = [c for c in contacts if c.index == first.index]
        if first.index + 1 < result.t.size:
            stopped = first.time
            result = result.cut(first.index + 1)
            control = None if control is None else control.cut(first.index + 1)
            warnings.append(f"run stopped at the first wall contact, t = {first.time:.3g} s")
    tv = traction_verdict(
        model,
        result,
        mech,
        joints,
        run_pipe,
        mode=fit_mode,
        press_force=press_force,
        sprocket_torque_limit=sprocket_torque_limit,
    )
    if contacts:
        verdict = contacts[0].text[0].upper() + contacts[0].text[1:] + "."
        if stopped is not None:
            verdict += " The run stops there."
        elif len(contacts) > 1:
            verdict += f" {len(contacts)} contacts in all."
    else:
        verdict = f"No wall contact in {result.t[-1]:.3g} s."
    return PipeRun(
        result=result,
        gamma=g,
        gamma_source=source,
        pipe=run_pipe,
        wall=wall,
        contacts=contacts,
        stopped_at=stopped,
        traction=tv,
        verdict=verdict,
        warnings=tuple(warnings),
        control=control,
    )
