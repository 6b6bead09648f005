"""Tracked robot: kinematics (eqs 3.1–3.6), inverse dynamics (eqs 4.16–4.20) and simulation.

Every route takes ``?format=csv`` (:mod:`app.api.tabular`): ``/simulate`` returns the same run
as CSV (one row per sample, the JSON's columns; its warnings in the ``X-Studio-Warnings``
header, JSON-encoded), ``/kinematics`` and ``/torques`` ``quantity,value`` rows.
"""

from __future__ import annotations

import numpy as np
from fastapi import APIRouter
from fastapi.responses import Response

from app.api.deps import SettingsDep
from app.api.errors import FieldError, core_field_error
from app.api.requests import StudioRoute
from app.api.schemas.tracked import (
    KinematicsRequest,
    KinematicsResponse,
    SimulateRequest,
    SimulateResponse,
    TorquesRequest,
    TorquesResponse,
)
from app.api.tabular import FormatQuery, csv_responses, csv_text_response, json_or_csv
from app.core import tables
from app.core.motion import MotionEvaluationError, MotionSyntaxError, compile_expression
from app.core.results import result_csv
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.kinematics import body_velocities
from app.core.tracked.simulate import SimulationDiverged, SimulationTimeout, simulate

router = APIRouter(prefix="/tracked", tags=["tracked"], route_class=StudioRoute)


@router.post(
    "/kinematics",
    response_model=KinematicsResponse,
    responses=csv_responses("quantity,value rows"),
)
def kinematics(
    req: KinematicsRequest, format: FormatQuery = "json"
) -> KinematicsResponse | Response:
    """Velocities of C, F and G (eqs 3.1, 3.2, 3.4–3.6) for given sprocket speeds."""
    v = body_velocities(
        req.params,
        req.alpha_dot[0],
        req.alpha_dot[1],
        req.beta,
        req.gamma,
        slope_form=req.slope_form,
    )
    out = KinematicsResponse(**{k: float(getattr(v, k)) for k in KinematicsResponse.model_fields})
    return json_or_csv(out, format, tables.kinematics_table, "kinematics")


@router.post(
    "/torques",
    response_model=TorquesResponse,
    responses=csv_responses("quantity,value rows (M_n[0], mass_matrix[0][1], ...)"),
)
def torques(req: TorquesRequest, format: FormatQuery = "json") -> TorquesResponse | Response:
    """Inverse dynamics: sprocket torques M_n1, M_n2 for a state (Maggi, eqs 4.16–4.20)."""
    model = TrackedModel(req.params, variant=req.variant, slope_form=req.slope_form)
    inv = model.inverse_dynamics(
        np.asarray(req.alpha_dot), np.asarray(req.alpha_ddot), req.beta, req.gamma
    )
    out = TorquesResponse(
        M_n=np.asarray(inv.M_n).tolist(),
        mass_matrix=np.asarray(inv.mass_matrix).tolist(),
        velocity_terms=np.asarray(inv.velocity_terms).tolist(),
        generalized_forces=np.asarray(inv.generalized_forces).tolist(),
    )
    return json_or_csv(out, format, tables.torques_table, "torques")


@router.post(
    "/simulate",
    response_model=SimulateResponse,
    responses=csv_responses("one row per sample, the JSON's columns"),
)
def run_simulation(
    req: SimulateRequest, settings: SettingsDep, format: FormatQuery = "json"
) -> SimulateResponse | Response:
    """Forward dynamics under sprocket torques, or a motion profile with inverse-dynamics torques."""
    if (req.torques is None) == (req.profile is None):
        raise FieldError(("body", "torques"), "give exactly one of 'torques' or 'profile'")
    if req.torques is not None and req.t_end is None:
        raise FieldError(("body", "t_end"), "t_end is required with torques")
    for i, value in enumerate(req.torques or ()):
        if isinstance(value, str):
            try:
                compile_expression(value)
            except MotionSyntaxError as exc:
                raise FieldError(("body", "torques", i), str(exc), "motion_syntax") from None
    model = TrackedModel(req.params, variant=req.variant, slope_form=req.slope_form)
    drive = ("body", "torques" if req.torques is not None else "profile")
    try:
        result = simulate(
            model,
            torques=req.torques,
            profile=req.profile,
            t_end=req.t_end,
            dt=req.dt,
            initial=req.initial,
            max_samples=settings.max_samples,
            timeout_s=settings.simulation_timeout_s,
        )
    except MotionEvaluationError as exc:
        raise FieldError(("body", "torques"), str(exc), "motion_domain") from None
    except SimulationTimeout as exc:
        raise FieldError(("body", "t_end"), f"simulation took too long: {exc}", "timeout") from None
    except SimulationDiverged as exc:
        # What drives the run (the torques or the profile) made it diverge.
        raise FieldError(drive, f"simulation diverged: {exc}", "diverged") from None
    except ValueError as exc:
        raise core_field_error(exc, default=drive) from None
    data = result.as_dict()
    if format == "csv":
        return csv_text_response(result_csv(data), "simulation", data["warnings"])
    return SimulateResponse(**data)
