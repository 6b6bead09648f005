"""The rolling studio's calls into ``app.core.rolling`` (no physics in the viewer).

Everything the studio shows about a rolling quadruped comes from here: the geometry to draw
(shell radii, joint positions, the legs' mass centre), the analysis of both models (paper
and rigorous), runs (constant motor speed, the paper's square path, circular paths for a
lateral tilt λ, four motor functions of time) and the crawl gait. This module turns a
stored :class:`RollingDesign` into core calls and the core's results into plain arrays the
scene can play back; the core's errors become messages a user can act on
(:class:`DesignError`, :class:`RunError`).

What is computed here is drawing geometry only: the drawn rig arms from the core's motor
angles. Where each leg is during a run is the core's (:mod:`app.core.rolling.leg_poses`),
as are the equations of motion, the mass properties, the slope limits and the gait.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from app.core.errors import error_loc, error_message
from app.core.rolling import analyze, leg_poses, shell_check, spatial, trajectories, walking
from app.core.rolling import design as core_design
from app.core.rolling.design import RollingDesign, RunSetup
from app.core.rolling.mass import mass_properties
from app.core.rolling.runs import GaitRun, RollingRun, run_gait, run_rolling
from app.viewer import expressions
from app.viewer.expressions import ExpressionCheck

KIND_CONSTANT = "constant"
KIND_SQUARE = "square"
KIND_CIRCLE = "circle"
KIND_FUNCTIONS = "functions"
KINDS = (KIND_CONSTANT, KIND_SQUARE, KIND_CIRCLE, KIND_FUNCTIONS)

#: The paper's four motor functions of the square path, its lateral tilts of the circular
#: paths (degrees) and the constant-speed levels (rad/s): the core's.
PAPER_SQUARE_MOTORS: tuple[str, ...] = tuple(trajectories.PAPER_SQUARE_MOTORS)
PAPER_TILTS_DEG: tuple[float, ...] = tuple(trajectories.PAPER_TILTS_DEG)
CONSTANT_SPEEDS: dict[str, float] = dict(trajectories.SPEED_LEVELS)
DEFAULT_GAMMA_V = trajectories.DEFAULT_GAMMA_V
#: Most samples of a run's output that the studio keeps (the playback needs no more).
MAX_RUN_SAMPLES = 20_000


class DesignError(ValueError):
    """A design change the core rejects; the message names the field and says why."""


class RunError(Exception):
    """A run the user can fix (bad input, too long, failed); the message says how and
    ``loc`` (if known) names the input, e.g. ``("motors", 2)``."""

    def __init__(self, message: str, loc: tuple[Any, ...] | None = None) -> None:
        super().__init__(message)
        self.loc = loc


# ----------------------------------------------------------------------------- design


def presets_for(family: str) -> dict[str, str]:
    """The rolling presets of one family: name → description."""
    return {
        name: core_design.PRESET_DESCRIPTIONS.get(name, "")
        for name, preset in core_design.PRESETS.items()
        if preset.family == family
    }


def preset(name: str) -> RollingDesign:
    return core_design.get_preset(name)


def matching_preset(design: RollingDesign) -> str | None:
    """The preset this design's robot equals (unchanged since it was started), if any; the
    set-up of the Rolling, Runs and Walk tabs (``setup``) is not part of the robot."""
    for name, candidate in core_design.PRESETS.items():
        if candidate.same_robot(design):
            return name
    return None


def _validation_text(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors():
        msg = str(err.get("msg", "invalid value")).removeprefix("Value error, ")
        loc = ".".join(str(p) for p in err.get("loc", ()) if p != "__root__")
        parts.append(f"{loc}: {msg}" if loc and not msg.startswith(loc.split(".")[0]) else msg)
    return "; ".join(parts)


def validate(data: dict[str, Any]) -> RollingDesign:
    """The core's validation of a whole rolling design; :class:`DesignError` if rejected."""
    try:
        return RollingDesign.model_validate(data)
    except ValidationError as exc:
        raise DesignError(_validation_text(exc)) from None
    except ValueError as exc:
        raise DesignError(str(exc)) from None


@dataclass(frozen=True)
class Geometry:
    """What the scene draws of a design, from the core's design model (shell frame, SI).

    ``joints (4, 3, 3)`` hip, knee, foot per leg (``joint_positions()``; ``None`` for a
    design given by leg masses, then ``leg_points (4, 3)``), ``mc`` the legs' mass centre
    (eq. 26), ``r_axis``/``theta_mc`` its distance from the rolling axis and its tilt
    (rigorous), ``r_mc`` its distance from the centre (eq. 27).
    """

    family: str
    state: str
    R1: float
    R2: float
    length: float
    open_angle: float
    joints: np.ndarray | None
    leg_points: np.ndarray | None
    leg_names: tuple[str, ...]
    leg_masses: np.ndarray
    end_masses: np.ndarray
    mc: np.ndarray
    M_mc: float
    r_axis: float
    r_mc: float
    theta_mc: float


def geometry(design: RollingDesign) -> Geometry:
    mp = mass_properties(design)
    s = design.shell
    if design.legs is not None:
        joints = design.joint_positions()
        points = None
        names = tuple(leg.name for leg in design.legs)
        ends = np.array([leg.m_end for leg in design.legs])
    else:
        joints = None
        points = np.array([lm.position for lm in design.leg_masses], dtype=float)
        names = tuple(f"mass {i + 1}" for i in range(len(design.leg_masses)))
        ends = np.array([lm.mass for lm in design.leg_masses])
    return Geometry(
        family=design.family,
        state=design.state,
        R1=s.R1,
        R2=s.R2,
        length=s.length,
        open_angle=s.open_angle if design.state == "open" else 0.0,
        joints=joints,
        leg_points=points,
        leg_names=names,
        leg_masses=np.asarray(mp.leg_mass, dtype=float),
        end_masses=ends,
        mc=np.asarray(mp.mc, dtype=float),
        M_mc=mp.M_mc,
        r_axis=mp.r_axis,
        r_mc=mp.r_mc,
        theta_mc=mp.theta_mc,
    )


# --------------------------------------------------------------------------- analysis


@dataclass(frozen=True)
class Analysis:
    """``analyze`` of both models for the same inputs (``None`` with ``error`` if the
    design cannot roll). ``closed_copy``: the design is open, the figures are those of the
    same robot closed (halves joined, legs folded)."""

    paper: dict[str, float] | None
    rigorous: dict[str, float] | None
    closed_copy: bool
    error: str | None
    elapsed_s: float


def analyze_both(
    design: RollingDesign,
    *,
    gamma: float = 0.0,
    T_c: float = 0.0,
    gamma_v: float = 0.0,
    omega: float = 0.0,
) -> Analysis:
    started = time.perf_counter()
    closed_copy = design.state != "closed"
    try:
        rolling = design.closed() if closed_copy else design
    except (ValidationError, ValueError) as exc:
        text = _validation_text(exc) if isinstance(exc, ValidationError) else str(exc)
        return Analysis(
            None, None, True, f"the robot cannot close: {text}", time.perf_counter() - started
        )
    try:
        kw = dict(gamma=gamma, T_c=T_c, gamma_v=gamma_v, omega=omega)
        paper = analyze(rolling, model="paper", **kw)
        rigorous = analyze(rolling, model="rigorous", **kw)
    except ValueError as exc:
        return Analysis(None, None, closed_copy, str(exc), time.perf_counter() - started)
    return Analysis(paper, rigorous, closed_copy, None, time.perf_counter() - started)


# ------------------------------------------------------------------------------- runs


def check_expression(text: str) -> ExpressionCheck:
    """Parse a motor function of ``time``; on a syntax error say where (1-based column)."""
    return expressions.check_expression(text, example="IF(time-19: 1, 5, 0)")


_RUN = core_design.RunSetup()  # the defaults of a run are the set-up's


#: A run of the studio's *Runs* tab: the design's run set-up (the core's model, its bounds
#: and defaults) with what only a run sets.
RunRequest = RollingRun


@dataclass
class RunResult:
    """A run as arrays over ``t`` (world: x forward, y left, z up; the shell centre at
    height R1 above ``(x, y)``), from :mod:`app.core.rolling.trajectories`.

    ``shell_wxyz (n, 4)`` the shell's orientation; ``leg_wxyz (n, 4, 4)`` each leg's
    rotation from the design pose about the centre (the core's ``leg_quat``: every leg by
    its own motor angles); ``com (n, 3)`` the legs' mass centre relative to the shell centre (world axes);
    ``arms (n, k, 3)`` the rig's leg mass centres relative to the centre, if any;
    ``torques (k, n)`` motor torques named ``torque_names``; ``spin (n, 3)`` the shell's
    angular velocity (world).
    """

    kind: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    shell_wxyz: np.ndarray
    leg_wxyz: np.ndarray
    com: np.ndarray
    arms: np.ndarray | None
    torques: np.ndarray
    torque_names: tuple[str, ...]
    spin: np.ndarray
    R1: float
    elapsed_s: float
    summary: str = ""
    warnings: tuple[str, ...] = ()
    #: the closed robot's joints (4, 3, 3) that ``leg_wxyz`` turns (None: leg masses)
    joints: np.ndarray | None = None
    extras: dict[str, Any] = field(default_factory=dict)
    trajectory: Any = None  # the core's Trajectory, as the API returns it (downloads)

    @property
    def t_end(self) -> float:
        return float(self.t[-1])


def run(
    design: RollingDesign, req: RunSetup, *, timeout_s: float | None, max_samples: int
) -> RunResult:
    """Run ``req`` for the design (the core's ``run_rolling``: closed first if it is open).

    :class:`RunError` for what the user can fix; its ``loc`` is the set-up field the core
    names (e.g. ``("functions", 2)`` for the third motor function)."""
    started = time.perf_counter()
    try:
        traj = run_rolling(
            design, req, max_samples=min(max_samples, MAX_RUN_SAMPLES), timeout_s=timeout_s
        )
        rolling = design if design.state == "closed" else design.closed()
    except ValueError as exc:
        raise RunError(error_message(exc), loc=error_loc(exc)) from None
    if req.kind == KIND_CONSTANT:
        result = _constant_result(rolling, traj)
    elif req.kind == KIND_CIRCLE:
        result = _circle_result(rolling, traj)
    else:
        result = _cross_result(rolling, traj)
    result.kind = req.kind
    result.elapsed_s = time.perf_counter() - started
    return result


def _float_arrays(source: Any, *names: str) -> dict[str, np.ndarray]:
    """The named arrays of a core result as float arrays (same names in the viewer's result)."""
    return {name: np.asarray(getattr(source, name), float) for name in names}


def _base(design: RollingDesign, traj: Any, **fields: Any) -> RunResult:
    return RunResult(
        kind=traj.kind,
        **_float_arrays(traj, "t", "x", "y", "heading", "speed", "com"),
        shell_wxyz=np.asarray(traj.quat, float),
        leg_wxyz=np.asarray(
            traj.leg_quat if traj.leg_quat is not None else leg_poses.leg_rotations(design, traj),
            float,
        ),
        torques=np.atleast_2d(np.asarray(traj.motor_torques, float)),
        torque_names=tuple(traj.motor_names),
        spin=np.asarray(traj.omega, float),
        R1=design.shell.R1,
        joints=design.joint_positions() if design.legs is not None else None,
        elapsed_s=0.0,
        warnings=tuple(w for w in traj.warnings),
        extras={"summary": dict(traj.summary), "compute_s": traj.compute_s},
        trajectory=traj,
        **fields,
    )


def _constant_result(design: RollingDesign, traj: Any) -> RunResult:
    s = traj.summary
    text = (
        f"Constant motor speed ω = {s['omega']:.3g} rad/s (reached at {s['motor_accel']:.3g} "
        f"rad/s² in {s['t_ramp']:.2g} s), planar rigorous model: steady speed ω·R1 = "
        f"{s['v_steady']:.4g} m/s; mean speed over the second half "
        f"{s['mean_speed_tail']:.4g} m/s; shell speed fluctuation after the ramp "
        f"±{100 * s['fluctuation_after_ramp']:.3g} % of ω; distance {float(traj.x[-1]):.4g} m."
    )
    return _base(design, traj, arms=None, summary=text)


def _cross_result(design: RollingDesign, traj: Any) -> RunResult:
    # Drawing: the rig's leg mass centres ρ_k = r_k (sin θ_k e_k − cos θ_k ẑ), e_k = a_k × ẑ
    # (the cross rig of app.core.rolling.spatial, placed by the core's motor angles θ_k).
    rig = spatial.cross_rig(design)
    th = np.asarray(traj.motor_angles, float).T  # (n, k)
    z = np.array([0.0, 0.0, 1.0])
    e = np.cross(rig.axes, z)
    arms = rig.offsets + rig.arm[None, :, None] * (
        np.sin(th)[..., None] * e - np.cos(th)[..., None] * z
    )
    x, y = np.asarray(traj.x), np.asarray(traj.y)
    length = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    label = "the paper's square path" if traj.kind == KIND_SQUARE else "four motor functions"
    text = (
        f"3-D model, {label}: {len(x)} samples; end at x = {x[-1]:.3g} m, y = {y[-1]:.3g} m; "
        f"path length {length:.3g} m; max speed {float(np.max(traj.speed)):.3g} m/s."
    )
    corners = traj.summary.get("corners")
    if corners:
        text += (
            " Corners (at the switch times): "
            + ", ".join(f"({cx:.2f}, {cy:.2f})" for cx, cy in corners)
            + " m."
        )
    return _base(design, traj, arms=arms, summary=text)


def cross_result(design: RollingDesign, traj: Any) -> RunResult:
    """A four-motor-rig trajectory computed elsewhere (the Control tab's closed loop) as a
    run result the playback can show."""
    result = _cross_result(design, traj)
    result.kind = traj.kind
    result.elapsed_s = traj.compute_s
    return result


def _circle_result(design: RollingDesign, traj: Any) -> RunResult:
    s = traj.summary
    text = (
        f"3-D model, drive α̇ = {s['omega']:.3g} rad/s, lateral tilt λ = "
        f"{math.degrees(s['lam']):.1f}°: {len(traj.t)} samples, end at x = {traj.x[-1]:.3g} m, "
        f"y = {traj.y[-1]:.3g} m."
    )
    if "radius" in s:
        text += (
            f" Circle fitted from t = {s['fit_from']:.3g} s: radius {s['radius']:.3g} m (RMS "
            f"{s['fit_rms']:.2g} m); kinematic radius {s['radius_kinematic']:.3g} m, "
            f"quasi-static R1/tan λ = {s['radius_quasi_static']:.3g} m."
        )
    return _base(design, traj, arms=None, summary=text)


# ------------------------------------------------------------------------------ gait


#: A crawl gait of the studio's *Walk* tab: the design's gait set-up (the core's model).
WalkRequest = GaitRun


@dataclass
class WalkResult:
    """The core's crawl gait (world: x forward, z up, ground z = 0; ``body`` the shell
    centre) plus the support polygon of every sample."""

    state: str
    t: np.ndarray
    body: np.ndarray
    hips: np.ndarray
    knees: np.ndarray
    feet: np.ndarray
    stance: np.ndarray
    cm: np.ndarray
    margin: np.ndarray
    polygons: list[np.ndarray]
    min_margin: float
    open_angle: float
    elapsed_s: float
    summary: str = ""
    #: (n, 4) whether each leg passes through a half-shell at each sample (the core's
    #: ``shell_check.gait_crossings``)
    clash: np.ndarray | None = None

    @property
    def t_end(self) -> float:
        return float(self.t[-1])


def walk(design: RollingDesign, req: WalkRequest, *, max_samples: int) -> WalkResult:
    started = time.perf_counter()
    try:
        g = run_gait(design, req, max_samples=min(max_samples, MAX_RUN_SAMPLES))
    except ValueError as exc:
        raise RunError(error_message(exc), loc=error_loc(exc)) from None
    polygons = [walking.support_polygon(g.feet[i, g.stance[i], :2]) for i in range(len(g.t))]
    crossings = shell_check.gait_crossings(design, g)
    worst = int(np.argmin(g.margin))
    summary = (
        f"Crawl gait, {req.state} state: {len(g.t)} samples over {g.t[-1]:.3g} s, body "
        f"height {g.params.get('body_height', float('nan')) * 1e3:.0f} mm, distance "
        f"{(g.body[-1, 0] - g.body[0, 0]) * 1e3:.0f} mm. Smallest stability margin "
        f"**{g.min_margin * 1e3:.1f} mm** at t = {g.t[worst]:.2f} s"
        + (" (statically stable throughout)." if g.min_margin > 0 else " — **not stable**.")
        + _crossings_summary(crossings)
    )
    return WalkResult(
        state=g.state,
        **_float_arrays(g, "t", "body", "hips", "knees", "feet", "cm", "margin"),
        stance=np.asarray(g.stance, bool),
        polygons=polygons,
        min_margin=g.min_margin,
        open_angle=design.shell.open_angle if req.state == "open" else 0.0,
        elapsed_s=time.perf_counter() - started,
        summary=summary,
        clash=crossings.clash,
    )


def _crossings_summary(crossings: shell_check.GaitCrossings) -> str:
    """The legs that pass through a half-shell during the gait, in words (Markdown)."""
    if not crossings.first:
        return " No leg passes through the shell."
    share = crossings.clash.mean(axis=0)
    lines = [
        f"{c.name} (leg {c.leg + 1}) passes through {shell_check.HALVES[c.half]} at t = "
        f"{t:.2f} s (link {c.link}; in {100 * share[c.leg]:.0f} % of the gait)"
        for t, c in crossings.first
    ]
    return "\n\n⚠ **Legs through the shell:** " + "; ".join(lines) + "."
