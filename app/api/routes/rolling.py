"""Rolling quadrupeds SQR/CQR: analysis (eqs 28–39), trajectories (constant speed, square,
circle, four motion functions), CQR leg torque (eqs 15, 18, complete) and the crawl gait.

``?format=csv``: analysis and leg torque ``quantity,value`` rows; a run one row per sample
(t, x, y, heading, speed, omega_shell and each motor's speed, angle, torque; its warnings in
``X-Studio-Warnings``); the gait one row per sample (t, body, each leg's hip, knee, foot,
joint angles and stance, the mass centre and the stability margin; ``table=steps`` one row per
step).
"""

from __future__ import annotations

import math
from functools import partial

from fastapi import APIRouter
from fastapi.responses import Response

from app.api.deps import SettingsDep
from app.api.errors import FieldError, core_field_error
from app.api.heavy import heavy
from app.api.requests import StudioRoute
from app.api.schemas.rolling import (
    AnalyzeRequest,
    AnalyzeResponse,
    GaitRequest,
    GaitResponse,
    GaitStepOut,
    LegTorqueRequest,
    LegTorqueResponse,
    RollingSimulateRequest,
    RollingSimulateResponse,
)
from app.api.tabular import FormatQuery, csv_response, csv_responses, json_or_csv, table_query
from app.core import tables
from app.core.rolling import analyze as core_analyze
from app.core.rolling import cqr
from app.core.rolling.design import PRESETS, RollingDesign, get_preset
from app.core.rolling.spatial import SimulationFailed, SimulationTimeout
from app.core.rolling.trajectories import (
    RUN_T_END,
    InputError,
    circle_path,
    constant_speed,
    motor_run,
    square_path,
)
from app.core.rolling.walking import crawl_gait

router = APIRouter(prefix="/rolling", tags=["rolling"], route_class=StudioRoute)

#: A gait sample carries ~56 values (four legs' hips, knees, feet, joints, stance), four times a
#: simulation sample: it gets a quarter of ``max_samples``, so that the response stays within
#: the size (~40 MB) and time of the other runs' (at 200 000 samples it was 140 MB, over 20 s).
GAIT_SAMPLE_SHARE = 4

GaitTable = table_query(tables.GAIT_TABLES, "samples")


def _design(req) -> RollingDesign:
    if req.design is not None:
        return req.design
    if req.preset not in PRESETS:
        raise FieldError(
            ("body", "preset"), f"unknown rolling preset {req.preset!r}; known: {sorted(PRESETS)}"
        )
    return get_preset(req.preset)


def _value_error(exc: ValueError, default: tuple) -> FieldError:
    """A core error → 422 at the field it names (``default`` if it names none)."""
    return core_field_error(exc, default=default)


@router.post(
    "/sqr/analyze", response_model=AnalyzeResponse, responses=csv_responses("quantity,value rows")
)
def analyze(req: AnalyzeRequest, format: FormatQuery = "json") -> AnalyzeResponse | Response:
    """Mass properties, rolling acceleration and slope limit (`paper` or `rigorous`)."""
    design = _design(req)
    try:
        out = core_analyze(
            design,
            model=req.model,
            gamma=req.gamma,
            T_c=req.T_c,
            gamma_v=req.gamma_v,
            omega=req.omega,
        )
    except ValueError as exc:
        raise _value_error(exc, ("body",)) from None
    if not all(math.isfinite(v) for v in out.values()):
        raise FieldError(("body", "design"), "the design gives non-finite mass properties")
    return json_or_csv(AnalyzeResponse(**out), format, tables.sqr_analysis_table, "sqr-analyze")


@router.post(
    "/sqr/simulate",
    response_model=RollingSimulateResponse,
    responses=csv_responses(
        "one row per sample: t, x, y, heading, speed, omega_shell, motor_speeds[k], "
        "motor_angles[k], motor_torques[k] (the 3-vectors omega, quat, com are JSON only)"
    ),
)
@heavy
def simulate(
    req: RollingSimulateRequest, settings: SettingsDep, format: FormatQuery = "json"
) -> RollingSimulateResponse | Response:
    """A run over time: the paper's constant-speed, square and circular runs, or four
    motion functions on the four-motor rig.  Bounded by ``max_samples``, ``t_end`` ≤ 600 s
    and the wall-clock budget ``simulation_timeout_s``."""
    if (req.motors is None) == (req.trajectory is None):
        raise FieldError(("body", "motors"), "give exactly one of 'motors' or 'trajectory'")
    design = _design(req)
    kind = "motors" if req.trajectory is None else req.trajectory.kind
    t_end = req.t_end if req.t_end is not None else RUN_T_END[kind]
    common = dict(
        t_end=t_end,
        dt=req.dt,
        T_c=req.T_c,
        gamma_v=req.gamma_v,
        max_samples=settings.max_samples,
        timeout_s=settings.simulation_timeout_s,
    )
    tr = req.trajectory
    drive = ("body", "motors" if kind == "motors" else "trajectory")
    try:
        if kind == "motors":
            traj = motor_run(design, req.motors, **common)
        elif kind == "constant":
            traj = constant_speed(design, tr.omega, motor_accel=tr.motor_accel, **common)
        elif kind == "square":
            traj = square_path(design, **common)
        else:
            traj = circle_path(design, tr.lam, omega=tr.omega, t_ramp=tr.t_ramp, **common)
    except InputError as exc:
        loc = exc.loc
        if loc[0] in ("lam", "omega", "t_ramp", "motor_accel"):
            loc = ("trajectory", *loc)
        raise FieldError(("body", *loc), exc.msg, exc.kind) from None
    except SimulationTimeout as exc:
        raise FieldError(("body", "t_end"), f"simulation took too long: {exc}", "timeout") from None
    except SimulationFailed as exc:
        # What drives the run (the motor laws or the built-in run) made it fail.
        raise FieldError(drive, f"simulation failed: {exc}", "diverged") from None
    except ValueError as exc:
        raise _value_error(exc, drive) from None
    if not traj.is_finite():
        raise FieldError(drive, "simulation diverged (non-finite state)", "diverged")
    data = traj.as_dict()
    if format == "csv":
        return csv_response(tables.sqr_run_table(data), "sqr-simulate")
    return RollingSimulateResponse(**data)


@router.post(
    "/cqr/leg-torque",
    response_model=LegTorqueResponse,
    responses=csv_responses("quantity,value rows (params.m, ..., eq15, eq18, complete, ...)"),
)
def leg_torque(req: LegTorqueRequest, format: FormatQuery = "json") -> LegTorqueResponse | Response:
    """Leg-1 motor torque of the CQR: eq. 15 and eq. 18 as printed, eq. 15 corrected, and
    the complete derivation (with and without the leg's own inertia), side by side."""
    design = _design(req)
    if design.legs is None:
        raise FieldError(("body", "design", "legs"), "the leg torque needs joint-angle legs")
    p = cqr.leg_parameters(design, req.leg, req.phi_roll)
    for name in (*cqr.LEG_GEOMETRY, "J"):
        v = getattr(req, name)
        if v is not None:
            p[name] = float(v)
    torques = cqr.leg_torques(
        p,
        alpha_s=req.alpha_s,
        alpha_1=req.alpha_1,
        omega_s=req.omega_s,
        omega_1=req.omega_1,
        beta=req.beta,
    )
    out = LegTorqueResponse(params=p, **torques)
    return json_or_csv(out, format, tables.leg_torque_table, "leg-torque")


@router.post(
    "/gait",
    response_model=GaitResponse,
    responses=csv_responses(
        "table=samples (default): one row per sample: t, body[axis], hips/knees/feet[leg][axis], "
        "joint_angles[leg][joint], stance[leg], cm[axis], margin (legs in leg_names order); "
        "table=steps: one row per step (kind, t0, t1, leg, x0, x1)"
    ),
)
@heavy
def gait(
    req: GaitRequest,
    settings: SettingsDep,
    format: FormatQuery = "json",
    table: GaitTable = None,
) -> GaitResponse | Response:
    """A statically stable crawl gait: feet, joints, mass centre and stability margin."""
    design = _design(req)
    try:
        g = crawl_gait(
            design,
            state=req.state,
            stride=req.stride,
            body_height=req.body_height,
            clearance=req.clearance,
            step_height=req.step_height,
            t_shift=req.t_shift,
            t_swing=req.t_swing,
            cycles=req.cycles,
            dt=req.dt,
            body_shift=req.body_shift,
            max_samples=max(1, settings.max_samples // GAIT_SAMPLE_SHARE),
        )
    except ValueError as exc:
        raise _value_error(exc, ("body",)) from None
    i = int(g.margin.argmin())
    out = GaitResponse(
        state=g.state,
        leg_names=[leg.name for leg in design.legs],
        t=g.t.tolist(),
        body=g.body.tolist(),
        hips=g.hips.tolist(),
        knees=g.knees.tolist(),
        feet=g.feet.tolist(),
        joint_angles=g.joint_angles.tolist(),
        stance=g.stance.tolist(),
        cm=g.cm.tolist(),
        margin=g.margin.tolist(),
        min_margin=float(g.margin[i]),
        t_min_margin=float(g.t[i]),
        mass=g.mass,
        steps=[GaitStepOut(**s.__dict__) for s in g.steps],
        params=g.params,
    )
    return json_or_csv(out, format, partial(tables.gait_table, table=table or "samples"), "gait")
