"""Tracked robot: positioning-drive torques, traction in pipes, robot export.

``?format=csv``: ``/drive-torques`` the per-drive table or the torques over time
(``table=drives|time_series``; default time_series with a trajectory, else drives; the
trajectory's warnings in ``X-Studio-Warnings``), ``/traction`` ``quantity,value`` rows (its
notes in ``X-Studio-Warnings``).
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import Response
from pydantic import BaseModel

from app.api.deps import SettingsDep
from app.api.downloads import DownloadName, attachment
from app.api.errors import core_field_error as field_error
from app.api.heavy import heavy
from app.api.requests import StudioRoute
from app.api.schemas.tracked_drives import (
    DriveTorquesRequest,
    DriveTorquesResponse,
    ExportRequest,
    PipeExportRequest,
    TractionRequest,
    TractionResponse,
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
from app.core.tracked.drives import drive_torques
from app.core.tracked.export import MEDIA_TYPES, SUFFIXES, RobotFormat, pipe_file, robot_file
from app.core.tracked.mechanism import check_joints
from app.core.tracked.traction import traction

router = APIRouter(prefix="/tracked", tags=["tracked drives"], route_class=StudioRoute)

DriveTable = table_query(tables.DRIVE_TABLES, "time_series with a trajectory, else drives")
_DRIVE_ROWS = (
    "table=drives: one row per drive (name, kind, torque, peak_torque, rated_torque, "
    "stall_torque, margin, ok, servo); table=time_series: t and the six torques (N·m), one "
    "row per sample (without a trajectory one row at t = 0, the holding torques). Default: "
    "time_series with a trajectory, else drives"
)


def _fields(req: BaseModel, names: str) -> dict[str, Any]:
    """The request's fields ``names`` (space-separated) as the core call's keywords of the
    same names (the models as they are, not dumped)."""
    return {name: getattr(req, name) for name in names.split()}


@router.post(
    "/drive-torques",
    response_model=DriveTorquesResponse,
    responses=csv_responses(_DRIVE_ROWS),
)
@heavy
def run_drive_torques(
    req: DriveTorquesRequest,
    settings: SettingsDep,
    format: FormatQuery = "json",
    name: ResultName = "",
    table: DriveTable = None,
) -> DriveTorquesResponse | Response:
    """Holding torques of the six positioning drives for a load case (paper section 5) with
    its force at ``placement`` on the running surface (a design's ``tracked.drives``), the
    torques along imposed drive motions, peaks and servo margins."""
    try:
        # The design's joints first: with a trajectory a joint named by the run is its drive's.
        check_joints(req.mechanism, req.joints)
    except ValueError as exc:
        raise field_error(exc) from None
    try:
        result = drive_torques(
            req.mechanism,
            req.joints,
            req.load_case,
            max_samples=settings.max_samples,
            **_fields(req, "payload placement loads trajectory servo servos rated_fraction"),
        )
    except ValueError as exc:  # a trajectory's motion errors too, at their drive
        raise field_error(exc) from None
    if format == "csv":
        data = result.to_dict(series=True)
        return csv_response(tables.drive_torques_table(data, table), "drive-torques", name)
    return DriveTorquesResponse.model_validate(result.to_dict(series=req.include_series))


@router.post(
    "/traction",
    response_model=TractionResponse,
    responses=csv_responses("quantity,value rows; the notes in X-Studio-Warnings"),
)
@heavy
def run_traction(
    req: TractionRequest, format: FormatQuery = "json", name: ResultName = ""
) -> TractionResponse | Response:
    """Can the design hold / climb this pipe: press force, drive and sprocket torques, limit."""
    try:
        result = traction(
            req.mechanism,
            req.pipe,
            mode=None if req.mode == "auto" else req.mode,
            **_fields(
                req,
                "joints surface mu safety_factor params environment servo rated_fraction "
                "sprocket_torque_limit",
            ),
        )
    except ValueError as exc:
        raise field_error(exc) from None
    return json_or_csv(
        TractionResponse.model_validate(result), format, tables.traction_table, "traction", name
    )


def _download(data: bytes, media_type: str, name: str, suffix: str, fallback: str) -> Response:
    """``data`` as the file ``<name><suffix>`` (``fallback`` when no name is given)."""
    return Response(
        data,
        media_type=media_type,
        headers={"Content-Disposition": attachment(name, suffix, fallback)},
    )


@router.post(
    "/export/pipe",
    responses={200: {"content": {"model/stl": {}, "model/gltf-binary": {}}}},
    response_class=Response,
)
@heavy
def export_pipe(req: PipeExportRequest, name: DownloadName = "") -> Response:
    """A straight piece of the pipe as a mesh (STL or GLB), world frame; the file is named
    ``<name> pipe`` (``pipe`` without a name)."""
    try:
        data = pipe_file(req.pipe, req.format, req.length)
    except ValueError as exc:
        raise field_error(exc) from None
    stem = f"{name} pipe" if name.strip() else ""
    return _download(data, MEDIA_TYPES[req.format], stem, SUFFIXES[req.format], "pipe")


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
@heavy
def export_robot(fmt: RobotFormat, req: ExportRequest, name: DownloadName = "") -> Response:
    """The robot in the given configuration as URDF, MJCF, STL or GLB; the file is named
    after ``name`` (the design's), ``tracked_robot`` without one."""
    try:
        data = robot_file(
            fmt, req.mechanism, req.joints, pipe=req.pipe, servo=req.servo, floating=req.floating
        )
    except ValueError as exc:
        raise field_error(exc) from None
    suffix = ".mjcf.xml" if fmt == "mjcf" else SUFFIXES[fmt]
    media = MEDIA_TYPES[fmt]
    if fmt in ("urdf", "mjcf"):
        media += "; charset=utf-8"
    return _download(data, media, name, suffix, "tracked_robot")
