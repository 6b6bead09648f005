"""Design-space sweeps (background jobs).

``POST /sweeps`` validates and starts a sweep (422 naming the field for a bad spec, or when it
has more points than ``STUDIO_MAX_SWEEP_POINTS`` and no Dask scheduler is configured; 429
with ``Retry-After`` when the process runs and queues as many sweeps as it may);
``GET /sweeps/{id}`` status, progress and rows (partial while running); ``DELETE`` cancels,
``DELETE ?purge=true`` removes the sweep and its files;
``GET /sweeps/analyses`` lists the registered analyses (families, outputs, descriptions);
``GET /sweeps/{id}/result.csv|.parquet`` downloads; ``POST /sweeps/{id}/points/{index}/design``
stores the configuration of one point as a design (once per point; ``app.core.sweeps.points``);
The optimisation routes (``/optimize``, ``/optimize/jobs``) are in
:mod:`app.api.routes.optimize`.
"""

from __future__ import annotations

import threading
from typing import Annotated, Any

from fastapi import APIRouter, Body, Path, Query, Request
from fastapi.responses import JSONResponse, Response

from app.api.deps import DesignsDep, SettingsDep
from app.api.downloads import result_attachment
from app.api.errors import FieldError, error_body, error_responses, store_full_error
from app.api.requests import StudioRoute
from app.api.schemas.sweeps import (
    AnalysisList,
    PointDesignRequest,
    SweepCancelled,
    SweepCreated,
    SweepList,
    SweepRequest,
    SweepStatus,
)
from app.api.tabular import table_query
from app.core.designs import AnyDesign, Design, DesignNotFound, Family, StoreFull
from app.core.sweeps import ANALYSES, JobManager, JobNotFound, JobsFull, SweepSpecError, plan
from app.core.sweeps.analyses import BOOL
from app.core.sweeps.points import PointError, open_point
from app.core.tables import OPTIMIZE_TABLES

router = APIRouter(tags=["sweeps"], route_class=StudioRoute)
_lock = threading.Lock()
ROWS_LIMIT = 100_000
OptimizeTable = table_query(OPTIMIZE_TABLES, "evaluations")
SweepId = Annotated[str, Path(min_length=1, max_length=100)]
PointIndex = Annotated[int, Path(ge=0, le=10**12, description="The point's row index.")]


def manager(request: Request) -> JobManager:
    """The app's job manager (one per app, made on first use; jobs persist in the sweeps
    directory, which studio processes sharing a database share too)."""
    app = request.app
    with _lock:
        m = getattr(app.state, "sweeps", None)
        if m is None:
            s = app.state.settings
            m = JobManager(
                s.data_dir,
                dask_scheduler=s.dask_scheduler,
                sweeps_dir=s.resolved_sweeps_dir(),
                max_running=s.max_running_sweeps,
                max_queued=s.max_queued_sweeps,
                max_age_s=s.sweep_max_age_days * 86400 or None,
            )
            app.state.sweeps = m
    return m


def _spec_error(exc: SweepSpecError) -> FieldError:
    return FieldError(("body", *exc.loc), exc.msg)


def _stored(designs, design_id: str | None):
    if design_id is None:
        return None
    try:
        return designs.get(design_id)
    except DesignNotFound:
        raise FieldError(("body", "design_id"), f"no design {design_id!r}", status=404) from None


def _job(request: Request, sweep_id: str):
    try:
        return manager(request).get(sweep_id)
    except JobNotFound:
        raise FieldError(("path", "sweep_id"), f"no sweep {sweep_id!r}", status=404) from None


@router.post(
    "/sweeps",
    response_model=SweepCreated,
    status_code=202,
    responses={429: {"description": "This server runs and queues as many sweeps as it may."}},
)
def create_sweep(
    req: SweepRequest, request: Request, settings: SettingsDep, designs: DesignsDep
) -> SweepCreated | JSONResponse:
    """Start a sweep: one row per point, inputs and outputs as dotted names."""
    stored = _stored(designs, req.design_id)
    limit = (
        settings.max_sweep_points
        if not settings.dask_scheduler
        else 100 * settings.max_sweep_points
    )
    try:
        p = plan(req, max_points=limit, stored=stored)
    except SweepSpecError as exc:
        raise _spec_error(exc) from None
    try:
        job = manager(request).submit(p, design_id=req.design_id)
    except JobsFull as exc:
        return JSONResponse(
            error_body(("body",), str(exc), "too_many_sweeps"),
            status_code=429,
            headers={"Retry-After": str(exc.retry_after_s)},
        )
    return SweepCreated(id=job.id, status=job.status, total=job.total)


@router.get("/sweeps", response_model=SweepList)
def list_sweeps(
    request: Request, design_id: Annotated[str | None, Query(max_length=100)] = None
) -> dict[str, Any]:
    """Sweeps (of one design with ``design_id``), newest first."""
    jobs = sorted(manager(request).list(design_id), key=lambda j: j.created, reverse=True)
    return {
        "items": [
            {
                "id": j.id,
                "status": j.status,
                "design_id": j.design_id,
                "created": j.created,
                "progress": j.progress(),
            }
            for j in jobs
        ]
    }


@router.get("/sweeps/analyses", response_model=AnalysisList)
def list_analyses(
    family: Annotated[Family | None, Query(description="Only the analyses of this family.")] = None,
) -> dict[str, Any]:
    """The analyses a sweep can run (of one family with ``family``): outputs and kinds."""
    return {
        "items": [
            {
                "name": a.name,
                "families": list(a.families),
                "description": a.description,
                "outputs": {
                    k: ("bool" if kind == BOOL else "float") for k, kind in a.columns().items()
                },
                "vectorized": a.vectorized,
            }
            for a in ANALYSES.values()
            if family is None or family in a.families
        ]
    }


@router.get("/sweeps/{sweep_id}", response_model=SweepStatus)
def get_sweep(
    sweep_id: SweepId,
    request: Request,
    offset: Annotated[int, Query(ge=0)] = 0,
    limit: Annotated[int, Query(ge=0, le=ROWS_LIMIT)] = 10_000,
    summary: bool = False,
) -> dict[str, Any]:
    """Status, progress (points done/total, ETA) and the rows computed so far."""
    m = manager(request)
    job = _job(request, sweep_id)
    table = m.table(job)
    rows = table.rows(offset=offset, limit=limit) if table is not None else []
    return {
        "id": job.id,
        "status": job.status,
        "error": job.error,
        "design_id": job.design_id,
        "design_revision": job.design_revision,
        "progress": job.progress(),
        "spec": job.spec.model_dump(mode="json"),
        "columns": table.columns() if table is not None else [],
        "rows": rows,
        "rows_offset": offset,
        "rows_total": table.n_done if table is not None else 0,
        "summary": table.summary() if (summary and table is not None) else None,
    }


@router.delete(
    "/sweeps/{sweep_id}",
    response_model=SweepCancelled,
    responses={204: {"description": "purge=true: the sweep and its stored results are gone."}},
)
def cancel_sweep(
    sweep_id: SweepId,
    request: Request,
    purge: Annotated[
        bool, Query(description="Also remove the sweep and its stored results.")
    ] = False,
) -> Any:
    """Cancel a queued or running sweep (the rows done so far are kept); with
    ``purge=true`` remove it and its files as well (204; designs made from its points stay)."""
    _job(request, sweep_id)
    m = manager(request)
    try:
        if purge:
            m.purge(sweep_id)
            return Response(status_code=204)
        job = m.cancel(sweep_id)
    except JobNotFound:
        raise FieldError(("path", "sweep_id"), f"no sweep {sweep_id!r}", status=404) from None
    return {"id": job.id, "status": job.status, "progress": job.progress()}


def _design_name(designs, design_id: str | None) -> str:
    """The name of the design a sweep started from ("" without one, or once it is deleted)."""
    if design_id is None:
        return ""
    try:
        return designs.get(design_id).name
    except DesignNotFound:
        return ""


def _download(request: Request, designs, sweep_id: str, kind: str) -> Response:
    """The sweep's rows as a file named after its design: ``"<design> - sweep-<id>.csv"``."""
    m = manager(request)
    job = _job(request, sweep_id)
    table = m.table(job)
    if table is None:
        raise FieldError(("path", "sweep_id"), "the sweep has no rows", status=404)
    if kind == "csv":
        body, media = table.csv_bytes(), "text/csv; charset=utf-8"
    else:
        body, media = table.parquet_bytes(), "application/vnd.apache.parquet"
    return Response(
        body,
        media_type=media,
        headers={
            "Content-Disposition": result_attachment(
                _design_name(designs, job.design_id), f"sweep-{job.id[:8]}", f".{kind}"
            ),
            "X-Sweep-Status": job.status,
        },
    )


@router.get(
    "/sweeps/{sweep_id}/result.csv",
    response_class=Response,
    responses={200: {"content": {"text/csv": {"schema": {"type": "string"}}}}},
)
def result_csv(sweep_id: SweepId, request: Request, designs: DesignsDep) -> Response:
    return _download(request, designs, sweep_id, "csv")


@router.get(
    "/sweeps/{sweep_id}/result.parquet",
    response_class=Response,
    responses={
        200: {
            "content": {
                "application/vnd.apache.parquet": {"schema": {"type": "string", "format": "binary"}}
            }
        }
    },
)
def result_parquet(sweep_id: SweepId, request: Request, designs: DesignsDep) -> Response:
    return _download(request, designs, sweep_id, "parquet")


@router.post(
    "/sweeps/{sweep_id}/points/{index}/design",
    response_model=AnyDesign,
    status_code=201,
    responses={
        **error_responses(507),
        200: {"model": AnyDesign, "description": "The design made earlier for the point."},
    },
)
def point_design(
    sweep_id: SweepId,
    index: PointIndex,
    request: Request,
    response: Response,
    designs: DesignsDep,
    req: Annotated[PointDesignRequest | None, Body()] = None,
) -> Design:
    """The configuration of point ``index`` as a stored design: the design the sweep started
    from (as it was swept; the family's default without ``design_id``) with the fixed values
    and the point's, ``forked_from`` the swept design.  Made once per point: 201 when made
    now, 200 with the same design while it exists; a new one if it was deleted."""
    job = _job(request, sweep_id)
    try:
        design, made = open_point(
            manager(request), job, index, designs, name=req.name if req else None
        )
    except PointError as exc:
        raise FieldError(("path", *exc.loc), exc.msg) from None
    except StoreFull as exc:
        raise store_full_error(exc) from None
    if not made:
        response.status_code = 200
    return design
