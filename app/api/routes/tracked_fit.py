"""Tracked robot in a pipe: fit check, auto-fit, envelope, elbow passage.

``?format=csv``: fit and auto-fit one row per part (``name,clearance``; ``table=tracks``,
``self_clearance`` or ``summary`` the other tables; the reasons, and auto-fit's message, in
``X-Studio-Warnings``), envelope and elbow ``quantity,value`` rows.
"""

from __future__ import annotations

from functools import partial

from fastapi import APIRouter
from fastapi.responses import Response

from app.api.errors import core_field_error as field_error
from app.api.heavy import heavy
from app.api.requests import StudioRoute
from app.api.schemas.tracked_fit import AutofitRequest, ElbowRequest, EnvelopeRequest, FitRequest
from app.api.tabular import FormatQuery, ResultName, csv_responses, json_or_csv, table_query
from app.core import tables
from app.core.tracked.fit_cache import fit_report
from app.core.tracked.pipe_checks import autofit_of, elbow_of, envelope_of
from app.core.tracked.reports import AutofitReport, ElbowReport, EnvelopeReport, FitReport

router = APIRouter(prefix="/tracked", tags=["tracked fit"], route_class=StudioRoute)


def _mode(mode: str) -> str | None:
    return None if mode == "auto" else mode


FitTable = table_query(tables.FIT_TABLES, "parts")
_PARTS = (
    "table=parts (default): one row per part, name, clearance (m, negative = interference); "
    "tracks: one row per track; self_clearance: one row per pair of parts; summary: "
    "quantity,value rows of the scalar entries. The reasons in X-Studio-Warnings"
)
_SCALARS = "quantity,value rows (nested entries as dotted names)"


@router.post("/fit", response_model=FitReport, responses=csv_responses(_PARTS))
async def fit(
    req: FitRequest, format: FormatQuery = "json", name: ResultName = "", table: FitTable = None
) -> FitReport | Response:
    """Does the robot in this configuration fit the pipe, and do both tracks touch the wall?"""
    # on the event loop: one bounded check (about a millisecond), a repeated one remembered
    try:
        result = fit_report(req.mechanism, req.joints, req.pipe, _mode(req.mode))
    except ValueError as exc:
        raise field_error(exc) from None
    fit_table = partial(tables.fit_table, table=table or "parts")
    return json_or_csv(result, format, fit_table, "fit", name)


@router.post("/autofit", response_model=AutofitReport, responses=csv_responses(_PARTS))
@heavy
def run_autofit(
    req: AutofitRequest, format: FormatQuery = "json", name: ResultName = "", table: FitTable = None
) -> AutofitReport | Response:
    """Joint angles that put both tracks on the wall (widest resting stance, or pressing)."""
    try:
        result = AutofitReport.model_validate(autofit_of(req, req.mode))
    except ValueError as exc:
        raise field_error(exc) from None
    fit_table = partial(tables.fit_table, table=table or "parts")
    return json_or_csv(result, format, fit_table, "autofit", name)


@router.post("/envelope", response_model=EnvelopeReport, responses=csv_responses(_SCALARS))
@heavy
def run_envelope(
    req: EnvelopeRequest, format: FormatQuery = "json", name: ResultName = ""
) -> EnvelopeReport | Response:
    """Smallest round pipe and duct, vertical-pipe range and parallel-extension range."""
    try:
        result = EnvelopeReport.model_validate(envelope_of(req))
    except ValueError as exc:
        raise field_error(exc) from None
    return json_or_csv(result, format, tables.envelope_table, "envelope", name)


@router.post(
    "/elbow",
    response_model=ElbowReport,
    responses=csv_responses(_SCALARS + "; the worst pose's transform is JSON only"),
)
@heavy
def elbow(
    req: ElbowRequest, format: FormatQuery = "json", name: ResultName = ""
) -> ElbowReport | Response:
    """Can the robot pass a 90° elbow, the worst clearance and where, the smallest radius."""
    try:
        result = ElbowReport.model_validate(
            elbow_of(req, req, fixed=req.joints is not None, mode=req.mode)
        )
    except ValueError as exc:
        raise field_error(exc) from None
    return json_or_csv(result, format, tables.elbow_table, "elbow", name)
