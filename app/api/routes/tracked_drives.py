"""Tracked robot: positioning-drive torques, traction in pipes, robot export (issue 4).

``?format=csv``: ``/drive-torques`` the per-drive table or the torques over time
(``table=drives|time_series``; default time_series with a trajectory, else drives; the
trajectory's warnings in ``X-Studio-Warnings``), ``/traction`` ``quantity,value`` rows (its
notes in ``X-Studio-Warnings``).
"""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter
from fastapi.responses import Response
from pydantic import ValidationError

from app.api.deps import SettingsDep
from app.api.errors import FieldError
from app.api.requests import StudioRoute
from app.api.schemas.tracked_drives import (
    DriveTorquesRequest,
    DriveTorquesResponse,
    ExportRequest,
    PipeExportRequest,
    TractionRequest,
    TractionResponse,
)
from app.api.tabular import FormatQuery, csv_response, csv_responses, table_query
from app.core import tables
from app.core.motion import MotionEvaluationError, MotionSyntaxError
from app.core.tracked.drives import drive_torques
from app.core.tracked.export import MEDIA_TYPES, SUFFIXES, pipe_file, robot_file
from app.core.tracked.mechanism import JOINT_NAMES
from app.core.tracked.traction import traction

router = APIRouter(prefix="/tracked", tags=["tracked drives"], route_class=StudioRoute)

_PIPE_FIELDS = {"diameter", "width", "height", "inclination", "shape", "orientation"}
_TOP = {
    "load_case",
    "payload",
    "loads",
    "servo",
    "servos",
    "rated_fraction",
    "surface",
    "mu",
    "safety_factor",
    "sprocket_torque_limit",
    "mode",
    "format",
    "length",
    "gravity",
    "margin",
}


def _message(exc: Exception) -> str:
    if isinstance(exc, ValidationError):
        return exc.errors(include_url=False)[0]["msg"].removeprefix("Value error, ")
    return str(exc)


def _field_error(exc: Exception, *, trajectory: bool = False) -> FieldError:
    """Core errors read "<field>: <why>"; put the field where it lives in the request."""
    msg = _message(exc)
    name = msg.split(":", 1)[0].strip() if ":" in msg else ""
    if name in JOINT_NAMES:
        loc: tuple = (
            ("body", "trajectory", "drives", name) if trajectory else ("body", "joints", name)
        )
    elif name == "dt" and trajectory:
        loc = ("body", "trajectory", "dt")
    elif name in _PIPE_FIELDS:
        loc = ("body", "pipe", name)
    elif name in _TOP:
        loc = ("body", name)
    elif name.isidentifier():
        loc = ("body", name)
    else:
        loc = ("body",)
    return FieldError(loc, msg)


DriveTable = table_query(tables.DRIVE_TABLES, "time_series with a trajectory, else drives")
_DRIVE_ROWS = (
    "table=drives: one row per drive (name, kind, torque, peak_torque, rated_torque, "
    "stall_torque, margin, ok, servo); table=time_series: t and the six torques (N·m), one "
    "row per sample (without a trajectory one row at t = 0, the holding torques). Default: "
    "time_series with a trajectory, else drives"
)


@router.post(
    "/drive-torques",
    response_model=DriveTorquesResponse,
    responses=csv_responses(_DRIVE_ROWS),
)
def run_drive_torques(
    req: DriveTorquesRequest,
    settings: SettingsDep,
    format: FormatQuery = "json",
    table: DriveTable = None,
) -> DriveTorquesResponse | Response:
    """Holding torques of the six positioning drives for a load case (paper section 5), the
    torques along imposed drive motions, peaks and servo margins."""
    try:
        from app.core.tracked.mechanism import check_joints

        check_joints(req.mechanism, req.joints)
    except ValueError as exc:
        raise _field_error(exc) from None
    if req.trajectory is not None and req.trajectory.samples > settings.max_samples:
        raise FieldError(
            ("body", "trajectory", "dt"),
            f"t_end/dt gives {req.trajectory.samples} samples; at most {settings.max_samples}",
        )
    try:
        result = drive_torques(
            req.mechanism,
            req.joints,
            req.load_case,
            payload=req.payload,
            loads=req.loads,
            trajectory=req.trajectory,
            servo=req.servo,
            servos=req.servos,
            rated_fraction=req.rated_fraction,
            max_samples=settings.max_samples,
        )
    except (MotionSyntaxError, MotionEvaluationError) as exc:  # pragma: no cover - wrapped below
        raise FieldError(("body", "trajectory"), str(exc), "motion") from None
    except ValueError as exc:
        raise _field_error(exc, trajectory=req.trajectory is not None) from None
    if format == "csv":
        if table is None:
            table = "time_series" if req.trajectory is not None else "drives"
        data = result.to_dict(series=True)
        return csv_response(tables.drive_torques_table(data, table), "drive-torques")
    return DriveTorquesResponse(**result.to_dict(series=req.include_series))


@router.post(
    "/traction",
    response_model=TractionResponse,
    responses=csv_responses("quantity,value rows; the notes in X-Studio-Warnings"),
)
def run_traction(req: TractionRequest, format: FormatQuery = "json") -> TractionResponse | Response:
    """Can the design hold / climb this pipe: press force, drive and sprocket torques, limit."""
    try:
        result = traction(
            req.mechanism,
            req.pipe,
            joints=req.joints,
            surface=req.surface,
            mu=req.mu,
            safety_factor=req.safety_factor,
            params=req.params,
            environment=req.environment,
            servo=req.servo,
            rated_fraction=req.rated_fraction,
            sprocket_torque_limit=req.sprocket_torque_limit,
            mode=None if req.mode == "auto" else req.mode,
        )
    except ValueError as exc:
        raise _field_error(exc) from None
    data = result.to_dict()
    if format == "csv":
        return csv_response(tables.traction_table(data), "traction")
    return TractionResponse(**data)


def _download(data: bytes, media_type: str, filename: str) -> Response:
    return Response(
        data,
        media_type=media_type,
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


@router.post(
    "/export/pipe",
    responses={200: {"content": {"model/stl": {}, "model/gltf-binary": {}}}},
    response_class=Response,
)
def export_pipe(req: PipeExportRequest) -> Response:
    """A straight piece of the pipe as a mesh (STL or GLB), world frame."""
    try:
        data = pipe_file(req.pipe, req.format, req.length)
    except ValueError as exc:
        raise _field_error(exc) from None
    return _download(data, MEDIA_TYPES[req.format], f"pipe{SUFFIXES[req.format]}")


@router.post(
    "/export/{fmt}",
    responses={
        200: {
            "content": {
                "application/xml": {},
                "model/stl": {},
                "model/gltf-binary": {},
            },
            "description": "The file (URDF/MJCF as XML, STL, GLB), as a download.",
        }
    },
    response_class=Response,
)
def export_robot(fmt: Literal["urdf", "mjcf", "stl", "glb"], req: ExportRequest) -> Response:
    """The robot in the given configuration as URDF, MJCF, STL or GLB."""
    try:
        data = robot_file(
            fmt, req.mechanism, req.joints, pipe=req.pipe, servo=req.servo, floating=req.floating
        )
    except ValueError as exc:
        raise _field_error(exc) from None
    name = "tracked_robot" + (".mjcf.xml" if fmt == "mjcf" else SUFFIXES[fmt])
    media = MEDIA_TYPES[fmt]
    if fmt in ("urdf", "mjcf"):
        media += "; charset=utf-8"
    return _download(data, media, name)
