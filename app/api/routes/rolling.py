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
    LegTorqueRequest,
    LegTorqueResponse,
    RollingSimulateRequest,
    RollingSimulateResponse,
)
from app.api.tabular import (
    FormatQuery,
    ResultName,
    csv_response,
    csv_responses,
    json_or_csv,
    table_query,
)
from app.core import tables
from app.core.rolling import analyze as core_analyze
from app.core.rolling import cqr
from app.core.rolling.design import PRESETS, RollingDesign, get_preset
from app.core.rolling.runs import run_gait, run_rolling

router = APIRouter(prefix="/rolling", tags=["rolling"], route_class=StudioRoute)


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
def analyze(
    req: AnalyzeRequest, format: FormatQuery = "json", name: ResultName = ""
) -> AnalyzeResponse | Response:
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
    return json_or_csv(
        AnalyzeResponse(**out), format, tables.sqr_analysis_table, "sqr-analyze", name
    )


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
    req: RollingSimulateRequest,
    settings: SettingsDep,
    format: FormatQuery = "json",
    name: ResultName = "",
) -> RollingSimulateResponse | Response:
    """A run over time: the paper's constant-speed, square and circular runs, or four
    motion functions on the four-motor rig (the design's run set-up, run by the core's
    ``run_rolling``; an open design runs closed).  Bounded by ``max_samples``, ``t_end`` ≤
    600 s and the wall-clock budget ``simulation_timeout_s``."""
    design = _design(req)
    try:
        traj = run_rolling(
            design, req, max_samples=settings.max_samples, timeout_s=settings.simulation_timeout_s
        )
    except ValueError as exc:
        raise core_field_error(exc) from None
    data = traj.as_dict()
    if format == "csv":
        return csv_response(tables.sqr_run_table(data), "sqr-simulate", name)
    return RollingSimulateResponse(**data)


@router.post(
    "/cqr/leg-torque",
    response_model=LegTorqueResponse,
    responses=csv_responses("quantity,value rows (params.m, ..., eq15, eq18, complete, ...)"),
)
def leg_torque(
    req: LegTorqueRequest, format: FormatQuery = "json", name: ResultName = ""
) -> LegTorqueResponse | Response:
    """Leg-1 motor torque of the CQR: eq. 15 and eq. 18 as printed, eq. 15 corrected, and
    the complete derivation (with and without the leg's own inertia), side by side."""
    try:
        p, torques = cqr.leg_torque_of(_design(req), req)
    except ValueError as exc:
        raise core_field_error(exc) from None
    out = LegTorqueResponse(params=p, **torques)
    return json_or_csv(out, format, tables.leg_torque_table, "leg-torque", name)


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
    name: ResultName = "",
    table: GaitTable = None,
) -> GaitResponse | Response:
    """A statically stable crawl gait: feet, joints, mass centre and stability margin."""
    design = _design(req)
    try:
        g = run_gait(design, req, max_samples=settings.max_samples)
    except ValueError as exc:
        raise _value_error(exc, ("body",)) from None
    out = GaitResponse.of(g, [leg.name for leg in design.legs])
    return json_or_csv(
        out, format, partial(tables.gait_table, table=table or "samples"), "gait", name
    )
