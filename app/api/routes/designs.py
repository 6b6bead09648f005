"""Designs: create from a preset, read, update with optimistic concurrency, delete, list;
revisions (list, show, restore), fork, export to and import from a design file, the scene
as GLB.

A stale ``revision`` on update gets 409 whose ``detail[0].ctx.current_revision`` is the
stored one. Imports are bounded twice: a body over ``max_request_bytes`` gets 413 (the
middleware), a design file over ``max_import_bytes`` or with bad content 422 with the reason.
"""

from __future__ import annotations

import re
from typing import Annotated
from urllib.parse import quote

from fastapi import APIRouter, Body, Path, Query, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError

from app.api.deps import DesignsDep, SettingsDep
from app.api.errors import FieldError
from app.api.requests import StudioRoute
from app.api.schemas.designs import (
    MAX_REVISION,
    DesignCreate,
    DesignFork,
    DesignList,
    DesignUpdate,
    RevisionList,
)
from app.core.designs import (
    Design,
    DesignNotFound,
    DesignRepository,
    Family,
    RevisionConflict,
    RevisionNotFound,
    StoreFull,
    UnknownPreset,
    new_design,
)
from app.core.documents import FILE_FORMAT, DocumentError, export_file, parse_json, read_design_file
from app.core.scene import design_scene_glb

router = APIRouter(prefix="/designs", tags=["designs"], route_class=StudioRoute)

DesignId = Annotated[str, Path(min_length=1, max_length=100)]
RevisionNo = Annotated[int, Path(ge=1, le=MAX_REVISION)]
PAGE_MAX = 200


def _not_found(design_id: str) -> FieldError:
    return FieldError(("path", "design_id"), f"no design with id {design_id!r}", "not_found", 404)


def _get(designs: DesignRepository, design_id: str) -> Design:
    try:
        return designs.get(design_id)
    except DesignNotFound:
        raise _not_found(design_id) from None


def _conflict(exc: RevisionConflict) -> FieldError:
    return FieldError(
        ("body", "revision"),
        str(exc),
        "revision_conflict",
        409,
        ctx={"current_revision": exc.current, "given_revision": exc.given},
    )


def _store_full(exc: StoreFull) -> FieldError:
    return FieldError(("body",), str(exc), "store_full", 507)


@router.post("", response_model=Design, status_code=201)
def create_design(req: DesignCreate, designs: DesignsDep) -> Design:
    try:
        design = new_design(req.family, req.preset, name=req.name, notes=req.notes)
    except UnknownPreset as exc:
        raise FieldError(("body", "preset"), str(exc)) from None
    try:
        return designs.create(design)
    except StoreFull as exc:
        raise _store_full(exc) from None


@router.get("", response_model=DesignList)
def list_designs(
    designs: DesignsDep,
    offset: Annotated[int, Query(ge=0, le=10_000_000)] = 0,
    limit: Annotated[int, Query(ge=1, le=PAGE_MAX)] = 50,
    q: Annotated[
        str, Query(max_length=200, description="Search in names (case-insensitive).")
    ] = "",
    family: Annotated[Family | None, Query(description="Only designs of this family.")] = None,
) -> DesignList:
    items, total = designs.list(offset=offset, limit=limit, query=q, family=family)
    return DesignList(items=items, total=total, offset=offset, limit=limit)


@router.post(
    "/import",
    response_model=Design,
    status_code=201,
    openapi_extra={
        "requestBody": {
            "required": True,
            "description": f"A design file (`format: {FILE_FORMAT}`), as written by "
            "`GET /api/designs/{id}/export`.",
            "content": {"application/json": {"schema": {"type": "object"}}},
        }
    },
)
async def import_design(request: Request, designs: DesignsDep, settings: SettingsDep) -> Design:
    """Make a new design (new id, revision 1, new times) from a design file."""
    raw = await request.body()
    try:
        design = read_design_file(parse_json(raw, max_bytes=settings.max_import_bytes))
    except DocumentError as exc:
        raise FieldError(("body", *exc.loc), exc.msg, exc.type) from None
    except ValidationError as exc:
        errors = []
        for err in exc.errors():
            err = dict(err)
            err["loc"] = ("body", "design", *err["loc"])
            errors.append(err)
        raise RequestValidationError(errors) from None
    fresh = Design(**design.model_dump(exclude={"id", "created", "updated", "revision"}))
    try:
        return await run_in_threadpool(designs.create, fresh)
    except StoreFull as exc:
        raise _store_full(exc) from None


@router.get("/{design_id}", response_model=Design)
def get_design(design_id: DesignId, designs: DesignsDep) -> Design:
    return _get(designs, design_id)


@router.put("/{design_id}", response_model=Design)
def update_design(design_id: DesignId, req: DesignUpdate, designs: DesignsDep) -> Design:
    current = _get(designs, design_id)
    changes = req.model_dump(exclude_unset=True, exclude={"revision"})
    try:
        # Re-validate the whole design: a change may break a cross-field rule (family ↔ model).
        updated = Design.model_validate({**current.model_dump(), **changes})
    except ValidationError as exc:
        raise RequestValidationError(
            [{**e, "loc": ("body", *e["loc"])} for e in exc.errors(include_url=False)]
        ) from None
    try:
        return designs.update(updated, base_revision=req.revision)
    except RevisionConflict as exc:
        raise _conflict(exc) from None
    except DesignNotFound:
        raise _not_found(design_id) from None


@router.delete("/{design_id}", status_code=204)
def delete_design(design_id: DesignId, designs: DesignsDep) -> Response:
    try:
        designs.delete(design_id)
    except DesignNotFound:
        raise _not_found(design_id) from None
    return Response(status_code=204)


# -- revisions and forks --------------------------------------------------------------------


@router.get("/{design_id}/revisions", response_model=RevisionList)
def list_revisions(
    design_id: DesignId,
    designs: DesignsDep,
    offset: Annotated[int, Query(ge=0, le=10_000_000)] = 0,
    limit: Annotated[int, Query(ge=1, le=PAGE_MAX)] = 50,
) -> RevisionList:
    """The design's saved revisions, newest first."""
    current = _get(designs, design_id)
    try:
        items, total = designs.revisions(design_id, offset=offset, limit=limit)
    except DesignNotFound:
        raise _not_found(design_id) from None
    return RevisionList(
        design_id=design_id,
        current=current.revision,
        items=items,
        total=total,
        offset=offset,
        limit=limit,
    )


def _revision_error(exc: RevisionNotFound) -> FieldError:
    return FieldError(("path", "revision"), str(exc), "not_found", 404)


@router.get("/{design_id}/revisions/{revision}", response_model=Design)
def get_revision(design_id: DesignId, revision: RevisionNo, designs: DesignsDep) -> Design:
    """The design as it was saved in ``revision``."""
    try:
        return designs.get_revision(design_id, revision)
    except DesignNotFound:
        raise _not_found(design_id) from None
    except RevisionNotFound as exc:
        raise _revision_error(exc) from None


@router.post("/{design_id}/revisions/{revision}/restore", response_model=Design)
def restore_revision(design_id: DesignId, revision: RevisionNo, designs: DesignsDep) -> Design:
    """Save the content of ``revision`` as a new revision (nothing is lost: the revision
    replaced stays in the history)."""
    try:
        return designs.restore(design_id, revision)
    except DesignNotFound:
        raise _not_found(design_id) from None
    except RevisionNotFound as exc:
        raise _revision_error(exc) from None
    except RevisionConflict as exc:  # a save raced the restore (not on SQLite)
        raise _conflict(exc) from None


@router.post("/{design_id}/fork", response_model=Design, status_code=201)
def fork_design(
    design_id: DesignId, designs: DesignsDep, req: Annotated[DesignFork | None, Body()] = None
) -> Design:
    """A new design (new id, revision 1) with this one's content; ``forked_from`` names it."""
    req = req or DesignFork()
    try:
        return designs.fork(design_id, name=req.name, revision=req.revision)
    except DesignNotFound:
        raise _not_found(design_id) from None
    except RevisionNotFound as exc:
        raise FieldError(("body", "revision"), str(exc), "not_found", 404) from None
    except StoreFull as exc:
        raise _store_full(exc) from None


# -- design files ---------------------------------------------------------------------------


def _filename(name: str, suffix: str = ".design.json") -> str:
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.")[:80] or "design"
    return f"{stem}{suffix}"


def _disposition(name: str, suffix: str) -> str:
    utf8_name = quote(f"{name[:80]}{suffix}", safe="")
    return f"attachment; filename=\"{_filename(name, suffix)}\"; filename*=UTF-8''{utf8_name}"


@router.get(
    "/{design_id}/export",
    responses={200: {"content": {"application/json": {}}, "description": "A design file."}},
)
def export_design(design_id: DesignId, designs: DesignsDep) -> JSONResponse:
    """The design as a file to download (re-import it with `POST /api/designs/import`)."""
    design = _get(designs, design_id)
    return JSONResponse(
        export_file(design),
        headers={
            "Content-Disposition": _disposition(design.name, ".design.json"),
            "Cache-Control": "no-store",
        },
    )


@router.get(
    "/{design_id}/scene.glb",
    responses={
        200: {"content": {"model/gltf-binary": {}}, "description": "The scene as a GLB file."},
        404: {"description": "No design with this id."},
    },
    response_class=Response,
)
def scene_glb_download(design_id: DesignId, designs: DesignsDep) -> Response:
    """The design's 3D scene as binary glTF (z up, metres), one node per part: the tracked
    robot in its pipe (nodes as `POST /api/tracked/export/glb`, and `pipe`); a rolling
    quadruped's shell halves `shell_lower`/`shell_upper` (the lid opened in the open state),
    legs `leg_<name>_thigh`/`_shank`/`_foot` and the legs' mass centre `cm`."""
    design = _get(designs, design_id)
    try:
        data = design_scene_glb(design)
    except ValueError as exc:
        raise FieldError(("path", "design_id"), f"the design has no scene: {exc}") from None
    return Response(
        data,
        media_type="model/gltf-binary",
        headers={
            "Content-Disposition": _disposition(design.name, ".glb"),
            "Cache-Control": "no-store",
        },
    )
