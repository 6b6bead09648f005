"""Tracked robot in a pipe: fit check, auto-fit, envelope, elbow passage (issue 3)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from app.api.errors import FieldError
from app.api.requests import StudioRoute
from app.api.schemas.tracked_fit import AutofitRequest, ElbowRequest, EnvelopeRequest, FitRequest
from app.core.errors import error_message
from app.core.tracked.autofit import autofit
from app.core.tracked.elbow import elbow_passage
from app.core.tracked.envelope import envelope
from app.core.tracked.fit import check_fit
from app.core.tracked.mechanism import JOINT_NAMES

router = APIRouter(prefix="/tracked", tags=["tracked fit"], route_class=StudioRoute)

_PIPE_FIELDS = {"diameter", "width", "height", "inclination", "shape", "orientation"}


def _field_error(exc: ValueError) -> FieldError:
    """Core errors read "<field>: <why>"; put the field where it lives in the request."""
    msg = error_message(exc)
    name = msg.split(":", 1)[0].strip() if ":" in msg else ""
    if name in JOINT_NAMES:
        loc: tuple[str, ...] = ("body", "joints", name)
    elif name in _PIPE_FIELDS:
        loc = ("body", "pipe", name)
    elif name.isidentifier():
        loc = ("body", name)
    else:
        loc = ("body",)
    return FieldError(loc, msg)


def _mode(mode: str) -> str | None:
    return None if mode == "auto" else mode


@router.post("/fit")
def fit(req: FitRequest) -> dict[str, Any]:
    """Does the robot in this configuration fit the pipe, and do both tracks touch the wall?"""
    try:
        return check_fit(req.mechanism, req.joints, req.pipe, mode=_mode(req.mode)).to_dict()
    except ValueError as exc:
        raise _field_error(exc) from None


@router.post("/autofit")
def run_autofit(req: AutofitRequest) -> dict[str, Any]:
    """Joint angles that put both tracks on the wall (widest resting stance, or pressing)."""
    try:
        return autofit(req.mechanism, req.pipe, mode=_mode(req.mode)).to_dict()
    except ValueError as exc:
        raise _field_error(exc) from None


@router.post("/envelope")
def run_envelope(req: EnvelopeRequest) -> dict[str, Any]:
    """Smallest round pipe and duct, vertical-pipe range and parallel-extension range."""
    try:
        return envelope(req.mechanism).to_dict()
    except ValueError as exc:
        raise _field_error(exc) from None


@router.post("/elbow")
def elbow(req: ElbowRequest) -> dict[str, Any]:
    """Can the robot pass a 90° elbow, the worst clearance and where, the smallest radius."""
    try:
        return elbow_passage(
            req.mechanism, req.joints, req.pipe, req.bend_radius, req.plane, mode=_mode(req.mode)
        ).to_dict()
    except ValueError as exc:
        raise _field_error(exc) from None
