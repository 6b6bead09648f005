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
    ResultName,
    csv_response,
    csv_responses,
    csv_text_response,
    json_or_csv,
)
from app.core import tables
from app.core.designs import DesignNotFound, DesignRepository
from app.core.results import columns_csv
from app.core.tracked import simulation_run
from app.core.tracked.design import TrackedDesign
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.environment import Environment, apply_environment, environment_used
from app.core.tracked.kinematics import body_velocities
from app.core.tracked.params import TrackedParams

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
    return new, environment_used(new, how)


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
    req: EnvironmentRequest, format: FormatQuery = "json", name: ResultName = ""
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
        return csv_response(table, "environment", name)
    return out


@router.post(
    "/kinematics",
    response_model=KinematicsResponse,
    responses=csv_responses("quantity,value rows"),
)
def kinematics(
    req: KinematicsRequest, format: FormatQuery = "json", name: ResultName = ""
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
    return json_or_csv(out, format, tables.kinematics_table, "kinematics", name)


@router.post(
    "/torques",
    response_model=TorquesResponse,
    response_model_exclude_none=True,
    responses=csv_responses("quantity,value rows (M_n[0], mass_matrix[0][1], ...)"),
)
async def torques(
    req: TorquesRequest, format: FormatQuery = "json", name: ResultName = ""
) -> TorquesResponse | Response:
    """Inverse dynamics: sprocket torques M_n1, M_n2 for a state (Maggi, eqs 4.16–4.20).

    With ``environment`` (see ``POST /api/tracked/environment``) its forces replace those of
    ``params`` first (normal load at the request's γ); ``environment`` in the response gives
    the forces used and how (CSV: ``environment.forces.*`` rows, the provenance in
    ``X-Studio-Warnings``).  One state's closed forms: computed on the event loop."""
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
    return csv_response(replace(table, texts=[*table.texts, *_how_texts(used)]), "torques", name)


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


#: The design fields a simulation request may set (each also the request's own field).
_DESIGN_FIELDS = ("params", "variant", "slope_form", "pipe", "mechanism", "joints")


def _design_of(req: TrackedSimulateRequest, stored: TrackedDesign | None) -> TrackedDesign:
    """The design the request runs: its own fields over the stored design's (or the
    defaults'); its environment's forces applied to the params."""
    base = stored if stored is not None else TrackedDesign()
    given = req.model_fields_set
    update = {
        name: getattr(req, name)
        for name in _DESIGN_FIELDS
        if (stored is None or name in given) and getattr(req, name) is not None
    }
    try:
        update["simulation"] = req.setup_over(base.simulation)
    except ValueError as exc:  # the set-up fields are the request's of the same names
        raise core_field_error(exc) from None
    return base.model_copy(update=update)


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
    name: ResultName = "",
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
    stored = None if req.design_id is None else _stored_design(designs, req.design_id)
    design = _design_of(req, stored)
    env = req.environment if req.environment is not None or stored is None else stored.environment
    used = None
    if env is not None:
        params, used = _apply(design.params, env)
        design = design.model_copy(update={"params": params})
    try:
        run = simulation_run.run_simulation(
            design,
            in_pipe=req.pipe is not None or stored is not None,
            initial=req.initial,
            press_force=req.press_force,
            sprocket_torque_limit=req.sprocket_torque_limit,
            max_samples=settings.max_samples,
            timeout_s=settings.simulation_timeout_s,
        )
    except ValueError as exc:
        raise core_field_error(exc) from None
    if format == "csv":
        texts = [*run.warnings, *_how_texts(used)]
        design_name = name or (designs.get(req.design_id).name if req.design_id else "")
        return csv_text_response(columns_csv(run.columns()), "simulation", texts, design_name)
    return encode_arrays(run.report(environment=used), encoding)
