"""The validation report: ``GET /validation`` (the page), ``GET /api/validation`` (the
committed report, typed), ``GET /api/validation/report.html`` (the self-contained file to
download) and ``GET /api/validation/plot.svg?row=ID`` (one row's plot).

The report is the one ``make validate`` commits (``docs/validation/report.json``); these
routes only read it, so they stay cheap.
"""

from __future__ import annotations

from fastapi import APIRouter, Query
from fastapi.responses import FileResponse, Response

from app.api.errors import FieldError
from app.api.paths import STATIC_DIR
from app.api.requests import StudioRoute
from app.core.validation import Report
from app.core.validation.stored import stored_html, stored_plot_svg, stored_report

router = APIRouter(tags=["validation"], route_class=StudioRoute)
page_router = APIRouter(include_in_schema=False)

_MISSING = "no validation report yet: run `make validate`"


@page_router.get("/validation")
def validation_page() -> FileResponse:
    return FileResponse(
        STATIC_DIR / "validation.html",
        media_type="text/html",
        headers={"Cache-Control": "no-cache"},
    )


@router.get(
    "/validation",
    response_model=Report,
    responses={404: {"description": "No report has been written yet."}},
)
def validation_report() -> Report:
    """The committed validation report: every figure and number of the two papers beside
    the studio's value(s) and an independent check, with the verdicts."""
    report = stored_report()
    if report is None:
        raise FieldError(("report",), _MISSING, "not_found", status=404)
    return report


@router.get(
    "/validation/report.html",
    response_class=Response,
    responses={200: {"content": {"text/html": {}}}, 404: {"description": "No report yet."}},
)
def validation_report_html() -> Response:
    """The report as one self-contained HTML file (plots as inline SVG, no network)."""
    html = stored_html()
    if html is None:
        raise FieldError(("report",), _MISSING, "not_found", status=404)
    return Response(
        html,
        media_type="text/html; charset=utf-8",
        headers={"Content-Disposition": 'attachment; filename="validation-report.html"'},
    )


@router.get(
    "/validation/plot.svg",
    response_class=Response,
    responses={200: {"content": {"image/svg+xml": {}}}, 404: {"description": "No such plot."}},
)
def validation_plot(row: str = Query(..., max_length=200, description="The row's id.")) -> Response:
    """One row's plot as SVG."""
    svg = stored_plot_svg(row)
    if svg is None:
        raise FieldError(("query", "row"), f"no plot for row {row!r}", "not_found", status=404)
    return Response(svg, media_type="image/svg+xml", headers={"Cache-Control": "no-cache"})
