"""Optimisation over design parameters: in one request, or as a job a page follows.

``POST /optimize`` runs scipy.optimize and answers when it has finished (``?format=csv``: one
row per evaluation).  ``POST /optimize/jobs`` validates the same body (422 naming the field)
and starts it as a background job (202; 429 with ``Retry-After`` when as many run as may):
``GET /optimize/jobs/{id}`` its status, progress, the evaluations so far and the result;
``DELETE`` cancels it (the best feasible point so far is the result);
``GET /optimize/jobs/{id}/result.csv`` the evaluations as a file named after the design;
``POST /optimize/jobs/{id}/design`` stores the optimum as a design (once per job), to open
it in the studio.  At most ``optimize_jobs`` jobs wait or run (see that setting): in the
heavy pool, leaving a worker free for the other heavy routes, or, with a single heavy worker,
in their own process at a lower priority (:mod:`app.core.sweeps.optimize_jobs`).
"""

from __future__ import annotations

import threading
import uuid
from functools import partial
from typing import Annotated, Any

from fastapi import APIRouter, Path, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, Response

from app.api.deps import DesignsDep, SettingsDep
from app.api.errors import ErrorBody, FieldError, error_body, error_responses, store_full_error
from app.api.heavy import PRELOAD, offload
from app.api.requests import StudioRoute
from app.api.routes.sweeps import _spec_error, _stored
from app.api.schemas.sweeps import (
    OptimizeJobCreated,
    OptimizeJobStatus,
    OptimizeRequest,
    OptimizeResult,
)
from app.api.tabular import (
    FormatQuery,
    ResultName,
    csv_response,
    csv_responses,
    json_or_csv,
    table_query,
)
from app.core.bounded_pool import BoundedPool
from app.core.designs import NAME_MAX, AnyDesign, Design, DesignNotFound, StoreFull
from app.core.sweeps import SweepSpecError
from app.core.sweeps.optimize import best_so_far, optimize, validate
from app.core.sweeps.optimize_jobs import (
    OptimizationNotFound,
    OptimizationsFull,
    OptimizeJob,
    OptimizeJobs,
    optimum_design,
)
from app.core.tables import OPTIMIZE_TABLES, optimize_table

router = APIRouter(tags=["sweeps"], route_class=StudioRoute)
OptimizeTable = table_query(OPTIMIZE_TABLES, "evaluations")
JobId = Annotated[str, Path(min_length=1, max_length=100)]
_lock = threading.Lock()


@router.post(
    "/optimize",
    response_model=OptimizeResult,
    responses=csv_responses(
        "table=evaluations (default): one row per evaluation: point.<field>, objective, "
        "constraints[k], error; table=summary: quantity,value rows of the rest (success, "
        "optimum, objective, constraints, ...). The message in X-Studio-Warnings when the "
        "optimisation did not succeed"
    ),
)
async def run_optimize(
    req: OptimizeRequest,
    request: Request,
    designs: DesignsDep,
    settings: SettingsDep,
    format: FormatQuery = "json",
    name: ResultName = "",
    table: OptimizeTable = None,
) -> OptimizeResult | Response:
    """scipy.optimize (COBYLA) over design parameters with output constraints.

    Runs in the heavy pool within ``optimize_budget_s`` (no evaluation starts after it; the
    best feasible point so far is the answer and the message says the budget ran out); the
    request is stopped outright (422 ``timeout``) ``heavy_timeout_s`` after that."""
    stored = await run_in_threadpool(_stored, designs, req.design_id)  # not on the event loop
    budget = settings.optimize_budget_s
    result = await offload(
        request, _optimize, req, stored, budget, timeout_s=budget + settings.heavy_timeout_s
    )
    evaluations = partial(optimize_table, table=table or "evaluations")
    design_name = name or (stored.name if stored is not None else "")
    return json_or_csv(result, format, evaluations, "optimize", design_name)


def _optimize(req: OptimizeRequest, stored: Design | None, budget_s: float) -> OptimizeResult:
    """In a heavy worker: the optimisation, a bad spec as the 422 naming its field."""
    try:
        return optimize(req, stored, time_budget_s=budget_s)
    except SweepSpecError as exc:
        raise _spec_error(exc) from None


# ------------------------------------------------------------------------------ jobs
def jobs(request: Request) -> OptimizeJobs:
    """The app's optimisation jobs (made on first use)."""
    app = request.app
    with _lock:
        found = getattr(app.state, "optimizations", None)
        if found is None:
            s = app.state.settings
            found = app.state.optimizations = OptimizeJobs(
                s.resolved_sweeps_dir() / "optimize",
                max_active=s.resolved_optimize_jobs(),
                idle_s=s.optimize_idle_s,
                # a job ends within its budget, or is stopped heavy_timeout_s later
                stale_s=s.optimize_budget_s + s.heavy_timeout_s + s.optimize_idle_s,
            )
    return found


def job_pool(request: Request) -> BoundedPool:
    """Where the jobs run: the heavy pool when it has 2+ workers (the jobs' bound leaves one
    free); with one, a pool of the jobs' own, niced below the heavy worker so that a heavy
    route's request gets the cores first (``app.state.optimize_pool``, shut down with the
    app); its processes start with the first job."""
    app = request.app
    s = app.state.settings
    if s.heavy_workers >= 2:
        return app.state.heavy
    with _lock:
        pool = getattr(app.state, "optimize_pool", None)
        if pool is None:
            pool = app.state.optimize_pool = BoundedPool(
                s.resolved_optimize_jobs(),
                0,
                queue_timeout_s=s.heavy_timeout_s,
                preload=PRELOAD,
                nice=19,
            )
    return pool


def _job(request: Request, job_id: str) -> OptimizeJob:
    try:
        return jobs(request).get(job_id)
    except OptimizationNotFound:
        raise FieldError(
            ("path", "job_id"), f"no optimisation {job_id!r} (jobs are kept a while)", status=404
        ) from None


def _status(job: OptimizeJob) -> dict[str, Any]:
    evaluations = job.evaluations()
    running = best_so_far(job.spec, evaluations)
    result = job.result.model_dump(exclude={"evaluations"}) if job.result is not None else None
    return {
        "id": job.id,
        "status": job.status,
        "error": job.error,
        "design_id": job.design_id,
        "design_name": job.design_name,
        "created": job.created,
        "spec": job.spec,
        "progress": job.progress(len(evaluations)),
        "evaluations": evaluations,
        "best": running[-1] if running else None,
        "best_so_far": running,
        "result": result,
        "optimum_design_id": job.optimum_design_id,
    }


@router.post(
    "/optimize/jobs",
    response_model=OptimizeJobCreated,
    status_code=202,
    responses={
        429: {"description": "This server runs as many optimisations as it may."},
        **error_responses(404),
    },
)
def start_optimization(
    req: OptimizeRequest, request: Request, designs: DesignsDep, settings: SettingsDep
) -> OptimizeJobCreated | JSONResponse:
    """Start an optimisation (the body of ``POST /optimize``) as a job: a bad spec is a 422
    naming its field now; follow it with ``GET /optimize/jobs/{id}``."""
    stored = _stored(designs, req.design_id)
    try:
        validate(req, stored)
    except SweepSpecError as exc:
        raise _spec_error(exc) from None
    pool = job_pool(request)
    budget = settings.optimize_budget_s
    run = partial(pool.submit, timeout_s=budget + settings.heavy_timeout_s)
    spec = OptimizeRequest.model_validate(req.model_dump())  # the core's model, for the worker
    try:
        job = jobs(request).submit(spec, stored, budget_s=budget, run=run)
    except OptimizationsFull as exc:
        return JSONResponse(
            error_body(("body",), str(exc), "too_many_optimizations"),
            status_code=429,
            headers={"Retry-After": str(exc.retry_after_s)},
        )
    return OptimizeJobCreated(id=job.id, status=job.status)


@router.get("/optimize/jobs/{job_id}", response_model=OptimizeJobStatus)
def get_optimization(job_id: JobId, request: Request) -> dict[str, Any]:
    """Status, progress, the evaluations so far and (once finished) the result without its
    evaluations (they are ``evaluations``). A job nobody asks about for ``optimize_idle_s``
    is cancelled."""
    job = _job(request, job_id)
    job.polled()
    return _status(job)


@router.delete("/optimize/jobs/{job_id}", response_model=OptimizeJobStatus)
def cancel_optimization(job_id: JobId, request: Request) -> dict[str, Any]:
    """Cancel: the job starts no further evaluation (within one evaluation) and its result
    is the best feasible point so far; a finished job is left as it is."""
    job = _job(request, job_id)
    job.cancel()
    return _status(job)


@router.get(
    "/optimize/jobs/{job_id}/result.csv",
    response_class=Response,
    responses={
        200: {"content": {"text/csv": {"schema": {"type": "string"}}}},
        **error_responses(404),
        409: {
            "model": ErrorBody,
            "description": "The optimisation has no result: it still runs (retry once it has "
            "finished) or it failed.",
        },
    },
)
def optimization_csv(job_id: JobId, request: Request, table: OptimizeTable = None) -> Response:
    """The finished job's result as CSV (the tables of ``POST /optimize?format=csv``), named
    after the design optimised; 409 while it runs (or when it failed): no result yet."""
    job = _job(request, job_id)
    if job.result is None:
        raise FieldError(
            ("path", "job_id"),
            f"the optimisation is {job.status}: it has no result to download"
            + (" yet; retry once it has finished" if job.active else ""),
            status=409,
        )
    data = job.result.model_dump()
    return csv_response(optimize_table(data, table or "evaluations"), "optimize", job.design_name)


@router.post(
    "/optimize/jobs/{job_id}/design",
    response_model=AnyDesign,
    status_code=201,
    responses={
        **error_responses(507),
        200: {"model": AnyDesign, "description": "The design made earlier of the optimum."},
    },
)
def optimum_as_design(
    job_id: JobId, request: Request, response: Response, designs: DesignsDep
) -> Design:
    """The optimum as a stored design (to open it in the studio): the design optimised (the
    family's default without ``design_id``) with the fixed values and the optimum's,
    ``forked_from`` the design optimised.  Made once per job: 201 when made now, 200 with
    the same design while it exists."""
    job = _job(request, job_id)
    with job.design_lock:  # two requests at once: one makes it, the other answers it
        return _store_optimum(job, response, designs)


def _store_optimum(job: OptimizeJob, response: Response, designs: DesignsDep) -> Design:
    if job.optimum_design_id is not None:
        try:
            response.status_code = 200
            return designs.get(job.optimum_design_id)
        except DesignNotFound:
            response.status_code = 201  # deleted since: made again
    try:
        design = optimum_design(job)
    except ValueError as exc:
        raise FieldError(("path", "job_id"), f"job_id: {exc}") from None
    base = (job.design_name or design.name)[: NAME_MAX - 20]
    fresh = design.model_copy(
        update={
            "id": uuid.uuid4().hex,
            "name": f"{base} · optimum {job.id[:8]}",
            "forked_from": job.design_id,
        }
    )
    try:
        stored = designs.create(fresh)
    except StoreFull as exc:
        raise store_full_error(exc) from None
    job.optimum_design_id = stored.id
    return stored
