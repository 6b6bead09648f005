"""Tracked robot: kinematics (eqs 3.1–3.6), inverse dynamics (eqs 4.16–4.20), simulation and
the environment's forces (buoyancy, drag, rolling and transverse resistance).

Every analysis route takes ``?format=csv`` (:mod:`app.api.tabular`): ``/simulate`` returns the
same run as CSV (one row per sample, the JSON's columns; its warnings in the
``X-Studio-Warnings`` header, JSON-encoded), ``/kinematics`` and ``/torques``
``quantity,value`` rows.  With an ``environment``, ``/torques`` and ``/simulate`` apply it to
the params first (:func:`app.core.tracked.environment.apply_environment`); the CSV carries the
forces' provenance in ``X-Studio-Warnings`` (``"F_w: ρ g V = ..."``), ``/torques`` the forces as
``environment.forces.<name>`` rows.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from fastapi import APIRouter
from fastapi.responses import Response

from app.api.deps import DesignsDep, SettingsDep
from app.api.encoding import EncodingQuery, encode_arrays, with_arrays_doc
from app.api.errors import FieldError, core_field_error
from app.api.heavy import heavy
from app.api.requests import StudioRoute
from app.api.schemas.tracked import (
    ENVIRONMENT_FORCES,
    EnvironmentForces,
    EnvironmentRequest,
    EnvironmentResponse,
    EnvironmentUsed,
    KinematicsRequest,
    KinematicsResponse,
    TorquesRequest,
    TorquesResponse,
    TrackedSimulateRequest,
    TrackedSimulateResponse,
)
from app.api.tabular import (
    FormatQuery,
    csv_response,
    csv_responses,
    csv_text_response,
    json_or_csv,
)
from app.core import tables
from app.core.designs import DesignNotFound, DesignRepository
from app.core.motion import MotionEvaluationError, MotionSyntaxError, compile_expression
from app.core.results import result_csv
from app.core.tracked.design import TrackedDesign
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.environment import Environment, apply_environment
from app.core.tracked.kinematics import body_velocities
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipe_run import holding_torques, run_in_pipe
from app.core.tracked.simulate import SimulationDiverged, SimulationTimeout, simulate

router = APIRouter(prefix="/tracked", tags=["tracked"], route_class=StudioRoute)


def _apply(
    params: TrackedParams, env: Environment, gamma: float | None = None
) -> tuple[TrackedParams, EnvironmentUsed]:
    """``params`` with the environment's forces (the normal load at ``gamma`` if given, else
    at ``params.gamma``; the params keep their own γ), and what was used; a computed force
    beyond the parameters' bounds is a 422 at ``environment.<force>``."""
    try:
        new, how = apply_environment(params, env, gamma)
    except ValueError as exc:
        # A computed force out of the parameters' bounds is the environment's fault.
        env = ("body", "environment")
        raise core_field_error(exc, under=env, default=env) from None
    forces = EnvironmentForces(**{k: getattr(new, k) for k in ENVIRONMENT_FORCES})
    return new, EnvironmentUsed(forces=forces, how=how)


def _how_texts(used: EnvironmentUsed | None) -> list[str]:
    """The provenance as texts of a CSV's ``X-Studio-Warnings``: ``"<force>: <how>"``."""
    return [] if used is None else [f"{k}: {v}" for k, v in used.how.items()]


@router.post(
    "/environment",
    response_model=EnvironmentResponse,
    responses=csv_responses(
        "quantity,value rows (params.F_w, ..., forces.F_w, ...); the provenance in "
        "X-Studio-Warnings"
    ),
)
def environment(
    req: EnvironmentRequest, format: FormatQuery = "json"
) -> EnvironmentResponse | Response:
    """The resistive forces of eq. 4.19 from physical inputs, each overridable by a number.

    * buoyancy ``F_w = ρ g V`` (ρ from ``density`` or the ``fluid`` preset: air 1.204, water
      998.2, seawater 1025, sewage 1010, oil 850 kg/m³; V ``displaced_volume``, default
      0.0019 m³);
    * drag at a constant speed ``F_D = ½ ρ C_d A v²`` (``drag_coefficient``,
      ``frontal_area``, ``speed``);
    * rolling resistance per track ``W_ti = f N`` with ``N = W cos γ / 2``, ``W = G − F_w``
      (``normal_load`` ``net``, default, clamped at 0) or ``G`` (``gross``);
    * skid-steer moment ``M_p = μ_t W L / 4`` (``transverse_coefficient``, ``contact_length``).

    A force is computed when all its inputs are given, else the value of ``params`` is kept;
    an explicit ``F_w``, ``F_D``, ``W_t1``, ``W_t2`` or ``M_p`` always wins.  Returns
    ``params`` with the forces, the five ``forces`` and ``how`` each was set (the formula with
    its numbers, ``given`` or ``kept from params (no ...)``); ``?format=csv``:
    ``quantity,value`` rows of params and forces, the provenance in ``X-Studio-Warnings``.
    A bad input gets a 422 naming the field (``["body", "environment", "density"]``); a
    computed force beyond the parameters' bounds one naming the force
    (``["body", "environment", "F_w"]``).
    """
    params, used = _apply(req.params, req.environment)
    out = EnvironmentResponse(params=params, forces=used.forces, how=used.how)
    if format == "csv":
        table = tables.scalar_table(out.model_dump(), skip=("how",), texts=_how_texts(used))
        return csv_response(table, "environment")
    return out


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
    response_model_exclude_none=True,
    responses=csv_responses("quantity,value rows (M_n[0], mass_matrix[0][1], ...)"),
)
def torques(req: TorquesRequest, format: FormatQuery = "json") -> TorquesResponse | Response:
    """Inverse dynamics: sprocket torques M_n1, M_n2 for a state (Maggi, eqs 4.16–4.20).

    With ``environment`` (see ``POST /api/tracked/environment``) its forces replace those of
    ``params`` first (normal load at the request's γ); ``environment`` in the response gives
    the forces used and how (CSV: ``environment.forces.*`` rows, the provenance in
    ``X-Studio-Warnings``)."""
    params, used = req.params, None
    if req.environment is not None:
        params, used = _apply(req.params, req.environment, req.gamma)
    model = TrackedModel(params, variant=req.variant, slope_form=req.slope_form)
    inv = model.inverse_dynamics(
        np.asarray(req.alpha_dot), np.asarray(req.alpha_ddot), req.beta, req.gamma
    )
    out = TorquesResponse(
        M_n=np.asarray(inv.M_n).tolist(),
        mass_matrix=np.asarray(inv.mass_matrix).tolist(),
        velocity_terms=np.asarray(inv.velocity_terms).tolist(),
        generalized_forces=np.asarray(inv.generalized_forces).tolist(),
        environment=used,
    )
    if format != "csv":
        return out
    data = out.model_dump(exclude_none=True)
    if used is not None:  # the forces as rows, their provenance as texts
        data["environment"] = {"forces": data["environment"]["forces"]}
    table = tables.torques_table(data)
    return csv_response(replace(table, texts=[*table.texts, *_how_texts(used)]), "torques")


def _stored_design(designs: DesignRepository, design_id: str) -> TrackedDesign:
    """The tracked model of a stored design (404 if none, 422 if of another family)."""
    try:
        design = designs.get(design_id)
    except DesignNotFound:
        raise FieldError(
            ("body", "design_id"), f"no design with id {design_id!r}", "not_found", 404
        ) from None
    if design.family != "tracked":
        raise FieldError(
            ("body", "design_id"), f"design {design_id!r} is a {design.family} design, not tracked"
        )
    return design.tracked


def _drive_of(req: TrackedSimulateRequest, design: TrackedDesign | None) -> dict:
    """The run's drive (torques, profile or hold, and t_end): the request's, else the
    design's simulation set-up."""
    own = req.torques is not None or req.profile is not None or req.hold
    if own or design is None:
        if sum((req.torques is not None, req.profile is not None, req.hold)) != 1:
            raise FieldError(
                ("body", "torques"), "give exactly one of 'torques', 'profile' or 'hold'"
            )
        if req.profile is None and req.t_end is None:
            raise FieldError(("body", "t_end"), "t_end is required with torques or hold")
        return {
            "torques": req.torques,
            "profile": req.profile,
            "hold": req.hold,
            "t_end": req.t_end,
        }
    s = design.simulation
    t_end = req.t_end if req.t_end is not None else s.t_end
    if s.mode == "profile":
        return {"torques": None, "profile": s.profile, "hold": False, "t_end": req.t_end}
    if s.mode == "hold":
        return {"torques": None, "profile": None, "hold": True, "t_end": t_end}
    return {"torques": tuple(s.torques), "profile": None, "hold": False, "t_end": t_end}


@router.post(
    "/simulate",
    response_model=TrackedSimulateResponse,
    response_model_exclude_none=True,
    responses=with_arrays_doc(csv_responses("one row per sample, the JSON's columns")),
)
@heavy
def run_simulation(
    req: TrackedSimulateRequest,
    settings: SettingsDep,
    designs: DesignsDep,
    format: FormatQuery = "json",
    encoding: EncodingQuery = "json",
) -> TrackedSimulateResponse | Response:
    """Forward dynamics under sprocket torques, a motion profile with inverse-dynamics torques,
    or hold position (the torques that hold the robot at rest on its slope).

    **In the pipe** (``pipe``, or a stored ``design_id``): the plane of the equations is the
    plane of motion through the pipe axis, so γ is the axis' inclination (``gamma``
    overrides it, the pipe is then tilted to match); ``s_C``, ``v_s``, ``a_s`` are C's
    displacement, velocity and acceleration along the axis (signed); every output sample is
    checked against the wall (``clearance``, ``contacts`` with time, part, clearance, wall and
    words; ``contacts: stop`` ends the run at the first one, ``continue`` reports them all);
    ``traction`` says whether the sprocket torques climb, hold, roll back (back-driving the
    track motors) or slide (more wall friction than μN of the pipe's surface).  With a
    ``design_id`` the fields the request leaves out are the design's.

    With ``environment`` (see ``POST /api/tracked/environment``) its forces replace those of
    ``params`` before the model is built; ``environment`` in the response gives the forces
    used and how (CSV: the provenance after the warnings in ``X-Studio-Warnings``)."""
    design = None if req.design_id is None else _stored_design(designs, req.design_id)
    given = req.model_fields_set

    def pick(name: str):
        own = getattr(req, name)
        return (
            own if design is None or (name in given and own is not None) else getattr(design, name)
        )

    drive_of = _drive_of(req, design)
    for i, value in enumerate(drive_of["torques"] or ()):
        if isinstance(value, str):
            try:
                compile_expression(value)
            except MotionSyntaxError as exc:
                raise FieldError(("body", "torques", i), str(exc), "motion_syntax") from None
    params, used = pick("params"), None
    env = req.environment if req.environment is not None or design is None else design.environment
    if env is not None:
        params, used = _apply(params, env)
    pipe = req.pipe if req.pipe is not None else (design.pipe if design is not None else None)
    gamma = req.gamma
    if gamma is None and design is not None and "gamma" not in given:
        gamma = design.simulation.gamma
    drive = ("body", "torques" if drive_of["profile"] is None else "profile")
    kw = dict(
        dt=req.dt if design is None or "dt" in given else design.simulation.dt,
        initial=req.initial,
        max_samples=settings.max_samples,
        timeout_s=settings.simulation_timeout_s,
    )
    run = None
    try:
        if pipe is None:
            if gamma is not None:
                params = params.model_copy(update={"gamma": gamma})
            model = TrackedModel(params, variant=pick("variant"), slope_form=pick("slope_form"))
            if drive_of["hold"]:
                drive_of["torques"] = holding_torques(
                    model, 0.0 if req.initial is None else req.initial.beta
                )
            result = simulate(
                model,
                torques=drive_of["torques"],
                profile=drive_of["profile"],
                t_end=drive_of["t_end"],
                **kw,
            )
        else:
            contacts = req.contacts or (design.simulation.contacts if design else "stop")
            press = req.press_force
            if press is None and design is not None:
                press = design.drives.payload
            run = run_in_pipe(
                params,
                pipe,
                req.mechanism or (design.mechanism if design else Mechanism()),
                req.joints or (design.joints if design else Joints()),
                variant=pick("variant"),
                slope_form=pick("slope_form"),
                gamma=gamma,
                contact_policy=contacts,
                press_force=press,
                sprocket_torque_limit=req.sprocket_torque_limit,
                **drive_of,
                **kw,
            )
            result = run.result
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
    if run is not None:
        data["warnings"] = list(run.warnings)
    if format == "csv":
        texts = [*data["warnings"], *_how_texts(used)]
        if run is not None:
            data["clearance"] = run.clearance.tolist()
        return csv_text_response(result_csv(data), "simulation", texts)
    if run is None:
        out = TrackedSimulateResponse(
            **data,
            environment=used,
            gamma=params.gamma,
            gamma_source="override" if gamma is not None else "params",
        )
        return encode_arrays(out, encoding)
    out = TrackedSimulateResponse(
        **data,
        environment=used,
        gamma=run.gamma,
        gamma_source=run.gamma_source,
        pipe=run.pipe,
        clearance=run.clearance.tolist(),
        contacts=run.contacts,
        stopped_at=run.stopped_at,
        verdict=run.verdict,
        traction=run.traction,
    )
    return encode_arrays(out, encoding)
