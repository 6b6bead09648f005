"""Designs: create from a preset (a name left out is the preset's, kept unique), read,
update with optimistic concurrency, delete and undelete, list; revisions (list, show, restore), fork, export to and import from a design file, the scene
as GLB.

A stale ``revision`` on update gets 409 whose ``detail[0].ctx.current_revision`` is the
stored one. Imports are bounded twice: a body over ``max_request_bytes`` gets 413 (the
middleware), a design file over ``max_import_bytes`` or with bad content 422 with the reason.
"""

from __future__ import annotations

import asyncio
from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, Body, Path, Query, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.api.deps import DesignsDep, SettingsDep
from app.api.downloads import attachment
from app.api.errors import FieldError, error_responses, store_full_error
from app.api.requests import StudioRoute
from app.api.schemas.designs import (
    MAX_REVISION,
    DeletedList,
    DesignCreate,
    DesignFile,
    DesignFork,
    DesignList,
    DesignUpdate,
    RevisionList,
)
from app.core.design_names import default_name
from app.core.designs import (
    DESIGN_CLASSES,
    AnyDesign,
    Design,
    DesignNotFound,
    DesignRepository,
    Family,
    RevisionConflict,
    RevisionNotFound,
    StoreFull,
    UnknownPreset,
    default_preset,
    fork_name,
    new_design,
)
from app.core.documents import FILE_FORMAT, DocumentError, export_file, parse_json, read_design_file
from app.core.revision_summary import summaries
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


def _store(request: Request) -> DesignRepository:
    """The design store, for the two write routes: ``DesignsDep`` read from the request
    itself (the store is the same; FastAPI's solving of a sub-dependency was a tenth of a
    write's time on the event loop)."""
    return request.app.state.designs


def _design_response(
    design: Design, status_code: int = 200, designs: DesignRepository | None = None
) -> Response:
    """The design as the response body, encoded once (FastAPI would validate it against
    ``AnyDesign`` again before encoding it the same way): the text the store wrote for it,
    when ``designs`` still holds it (``written_json``: the same JSON)."""
    text = designs.written_json(design) if designs is not None else None
    if text is None:
        text = design.model_dump_json()
    return Response(text, status_code, media_type="application/json")


# The two write routes come first: a request is matched against the routes in order, twice
# (the router, then its route), and the saves are the most frequent requests here. No route
# is shadowed: a route matches fully only with its own method.


@router.post("", response_model=AnyDesign, status_code=201, responses=error_responses(507))
async def create_design(req: DesignCreate, request: Request) -> Response:
    """A new design from a preset; without a ``name``, the preset's ("SQR default"), made
    unique among the stored designs' ("SQR default (2)"). Async: the write is awaited on the
    store's writer (no worker thread is held while it commits)."""
    designs = _store(request)
    try:
        design = new_design(req.family, req.preset, notes=req.notes)
    except UnknownPreset as exc:
        raise FieldError(("body", "preset"), str(exc)) from None
    unique_from = None
    if "name" in req.model_fields_set:
        design.name = req.name
    else:  # made unique inside the write: two creates at once cannot both take one name
        unique_from = default_name(req.family, req.preset or default_preset(req.family))
    try:
        stored = await asyncio.wrap_future(designs.submit_create(design, unique_from=unique_from))
    except StoreFull as exc:
        raise store_full_error(exc) from None
    return _design_response(stored, 201, designs)


def _check_read_only(req: DesignUpdate, current: Design) -> None:
    """The read-only fields a body gives (a design as GET returned it) must be the stored
    ones: a 422 naming the first that differs."""
    for name in req.READ_ONLY:
        if name not in req.model_fields_set:
            continue
        given, stored = getattr(req, name), getattr(current, name)
        if given == stored:
            continue
        if name == "id":
            msg = (
                f"id: the body is design {given!r}, not {stored!r} (the id in the path); "
                "a design's id cannot change"
            )
        elif name == "family":
            msg = (
                f"family: the design is a {stored} design, the body says {given!r}; a design's "
                "family cannot change (create a new design of that family instead)"
            )
        else:
            shown = {"given": given, "stored": stored}
            for key, value in shown.items():
                shown[key] = value.isoformat() if isinstance(value, datetime) else repr(value)
            msg = (
                f"{name} is read-only: the stored design has {shown['stored']}, the body "
                f"{shown['given']}"
            )
        raise FieldError(("body", name), msg, "read_only")


def _check_robot_fields(changes: dict, current: Design) -> None:
    """Drop another family's model given as ``null`` (as older clients send it); refuse one
    given with content: a 422 naming it."""
    for name in {c.ROBOT_FIELD for c in DESIGN_CLASSES.values()} - {current.ROBOT_FIELD}:
        if name not in changes:
            continue
        if changes.pop(name) is not None:
            raise FieldError(
                ("body", name),
                f"{name}: a {current.family} design has no {name} section (its model is "
                f"{current.ROBOT_FIELD!r})",
                "extra_forbidden",
            )


def _changed(req: DesignUpdate, current: Design) -> Design:
    """``current`` with the changes ``req`` gives (run by the store inside the save, on the
    design as stored at that moment)."""
    _check_read_only(req, current)
    given = req.model_fields_set - {"revision", *req.READ_ONLY, *req.IGNORED}
    changes = {name: getattr(req, name) for name in given}  # validated models, not dumps
    _check_robot_fields(changes, current)
    try:
        # The whole design is checked again: a change may break a cross-field rule (family ↔
        # model). Its parts are validated models already: they are taken as they are.
        return type(current).model_validate({**dict(current), **changes})
    except ValidationError as exc:
        raise RequestValidationError(
            [{**e, "loc": ("body", *e["loc"])} for e in exc.errors(include_url=False)]
        ) from None


@router.put("/{design_id}", response_model=AnyDesign, responses=error_responses(409))
async def update_design(design_id: DesignId, req: DesignUpdate, request: Request) -> Response:
    """Save a change. Async like ``create_design``: the stored design is read, changed and
    written by the store in one transaction."""
    designs = _store(request)
    future = designs.submit_update(
        design_id, lambda current: _changed(req, current), base_revision=req.revision
    )
    try:
        stored = await asyncio.wrap_future(future)
    except RevisionConflict as exc:
        raise _conflict(exc) from None
    except DesignNotFound:
        raise _not_found(design_id) from None
    return _design_response(stored, designs=designs)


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


_UPLOAD_FIELD = "file"
_UPLOAD_SCHEMA = {
    "type": "object",
    "properties": {_UPLOAD_FIELD: {"type": "string", "format": "binary"}},
    "required": [_UPLOAD_FIELD],
}


@router.post(
    "/import",
    response_model=AnyDesign,
    status_code=201,
    responses=error_responses(507),
    openapi_extra={
        "requestBody": {
            "required": True,
            "description": f"A design file (`format: {FILE_FORMAT}`), as written by "
            "`GET /api/designs/{id}/export`: the body itself (JSON), or a multipart/form-data "
            f"upload with one file field `{_UPLOAD_FIELD}` (`curl -F {_UPLOAD_FIELD}=@x.design.json`).",
            "content": {
                "application/json": {"schema": {"type": "object"}},
                "multipart/form-data": {"schema": _UPLOAD_SCHEMA},
            },
        }
    },
)
async def import_design(request: Request, designs: DesignsDep, settings: SettingsDep) -> Design:
    """Make a new design (new id, revision 1, new times) from a design file: the request body,
    or the file field ``file`` of a multipart/form-data upload. Both are bounded by
    ``max_import_bytes`` (422) and the whole request by ``max_request_bytes`` (413)."""
    content_type = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if content_type == "multipart/form-data":
        raw, loc, label = await _uploaded_file(request, settings.max_import_bytes)
    else:
        raw, loc, label = await request.body(), ("body",), None
    try:
        # up to max_import_bytes to parse and validate: on a worker thread, not the event loop
        design = await run_in_threadpool(_read_file, raw, settings.max_import_bytes)
    except DocumentError as exc:
        msg = exc.msg if label is None else f"{label}: {exc.msg}"
        raise FieldError((*loc, *exc.loc), msg, exc.type) from None
    except ValidationError as exc:
        errors = []
        for err in exc.errors():
            err = dict(err)
            err["loc"] = (*loc, "design", *err["loc"])
            errors.append(err)
        raise RequestValidationError(errors) from None
    fresh = type(design)(**design.model_dump(exclude={"id", "created", "updated", "revision"}))
    try:
        return await run_in_threadpool(designs.create, fresh)
    except StoreFull as exc:
        raise store_full_error(exc) from None


def _read_file(raw: bytes, max_bytes: int) -> Design:
    return read_design_file(parse_json(raw, max_bytes=max_bytes))


async def _uploaded_file(request: Request, max_bytes: int) -> tuple[bytes, tuple[str, ...], str]:
    """The content of a multipart upload's one field ``file``, its loc and a label naming it
    (the file name) for error messages. The parser spools a file to disk as it arrives (the
    request is bounded by the size middleware); its size is checked before it is read."""
    loc = ("body", _UPLOAD_FIELD)
    try:
        form = await request.form(max_files=1, max_fields=1, max_part_size=max_bytes + 1)
    except StarletteHTTPException as exc:  # the parser's MultiPartException
        too_large = "maximum size" in str(exc.detail)  # a text field over the bound
        raise FieldError(
            ("body",),
            f"not a valid multipart upload: {exc.detail}",
            "too_large" if too_large else "multipart_invalid",
        ) from None
    try:
        unknown = sorted(set(form.keys()) - {_UPLOAD_FIELD})
        if unknown:
            raise FieldError(
                ("body", unknown[0]),
                f"unknown field {unknown[0]!r}: the upload has one file field, {_UPLOAD_FIELD!r}",
                "extra_forbidden",
            )
        values = form.getlist(_UPLOAD_FIELD)
        if not values:
            raise FieldError(
                loc, f"the upload has no file field {_UPLOAD_FIELD!r} (the design file)", "missing"
            )
        if len(values) > 1:
            raise FieldError(
                loc, f"the upload has {len(values)} fields {_UPLOAD_FIELD!r}; one design file"
            )
        value = values[0]
        if isinstance(value, str):  # a text field (curl -F 'file=<x.design.json')
            return value.encode(), loc, f"field {_UPLOAD_FIELD!r}"
        label = f"file {value.filename!r}" if value.filename else f"field {_UPLOAD_FIELD!r}"
        if value.size is not None and value.size > max_bytes:
            raise FieldError(
                loc,
                f"{label}: the design file is {value.size} bytes; at most {max_bytes} are accepted",
                "too_large",
            )
        raw = await value.read(max_bytes + 1)
        if len(raw) > max_bytes:
            raise FieldError(
                loc,
                f"{label}: the design file is over {max_bytes} bytes; at most {max_bytes} are "
                "accepted",
                "too_large",
            )
        return raw, loc, label
    finally:
        await form.close()


@router.get("/deleted", response_model=DeletedList)
def list_deleted(
    designs: DesignsDep,
    offset: Annotated[int, Query(ge=0, le=10_000_000)] = 0,
    limit: Annotated[int, Query(ge=1, le=PAGE_MAX)] = 50,
) -> DeletedList:
    """The deleted designs, most recently deleted first (``POST /api/designs/{id}/undelete``
    brings one back)."""
    items, total = designs.deleted(offset=offset, limit=limit)
    return DeletedList(items=items, total=total, offset=offset, limit=limit)


@router.get("/{design_id}", response_model=AnyDesign)
def get_design(design_id: DesignId, designs: DesignsDep) -> Design:
    return _get(designs, design_id)


@router.delete("/{design_id}", status_code=204)
def delete_design(design_id: DesignId, designs: DesignsDep) -> Response:
    """Delete the design: it and its revisions are kept aside, and
    ``POST /api/designs/{id}/undelete`` brings them back."""
    try:
        designs.delete(design_id)
    except DesignNotFound:
        raise _not_found(design_id) from None
    return Response(status_code=204)


@router.post("/{design_id}/undelete", response_model=AnyDesign, responses=error_responses(404, 507))
def undelete_design(design_id: DesignId, designs: DesignsDep) -> Response:
    """Bring a deleted design back as it was, with its revisions (404 if no deleted design
    has this id: never deleted, brought back already, or forgotten as one of the oldest
    beyond the store's bound)."""
    try:
        return _design_response(designs.undelete(design_id))
    except DesignNotFound:
        raise FieldError(
            ("path", "design_id"), f"no deleted design with id {design_id!r}", "not_found", 404
        ) from None
    except StoreFull as exc:
        raise store_full_error(exc) from None


# -- revisions and forks --------------------------------------------------------------------


@router.get("/{design_id}/revisions", response_model=RevisionList)
def list_revisions(
    design_id: DesignId,
    designs: DesignsDep,
    offset: Annotated[int, Query(ge=0, le=10_000_000)] = 0,
    limit: Annotated[int, Query(ge=1, le=PAGE_MAX)] = 50,
) -> RevisionList:
    """The design's saved revisions, newest first, each with a one-line summary of what
    changed from the revision before."""
    current = _get(designs, design_id)
    try:
        items, total = designs.revisions(design_id, offset=offset, limit=limit)
    except DesignNotFound:
        raise _not_found(design_id) from None

    def load(revision: int) -> Design | None:
        try:
            return designs.get_revision(design_id, revision)
        except (DesignNotFound, RevisionNotFound):
            return None

    texts = summaries([i.revision for i in items], load)
    items = [i.model_copy(update={"summary": texts[i.revision]}) for i in items]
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


@router.get("/{design_id}/revisions/{revision}", response_model=AnyDesign)
def get_revision(design_id: DesignId, revision: RevisionNo, designs: DesignsDep) -> Design:
    """The design as it was saved in ``revision``."""
    try:
        return designs.get_revision(design_id, revision)
    except DesignNotFound:
        raise _not_found(design_id) from None
    except RevisionNotFound as exc:
        raise _revision_error(exc) from None


@router.post(
    "/{design_id}/revisions/{revision}/restore",
    response_model=AnyDesign,
    responses=error_responses(409, 507),
)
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


@router.post(
    "/{design_id}/fork", response_model=AnyDesign, status_code=201, responses=error_responses(507)
)
def fork_design(
    design_id: DesignId, designs: DesignsDep, req: Annotated[DesignFork | None, Body()] = None
) -> Design:
    """A new design (new id, revision 1) with this one's content; ``forked_from`` names it.
    Without a ``name``: ``"<name> (fork)"``, unique among the designs (``"… (fork) (2)"``)."""
    req = req or DesignFork()
    unique_from = None
    if req.name is None:  # made unique inside the write, as a create's default name
        unique_from = fork_name(_get(designs, design_id).name)
    try:
        return designs.fork(
            design_id, name=req.name, revision=req.revision, unique_from=unique_from
        )
    except DesignNotFound:
        raise _not_found(design_id) from None
    except RevisionNotFound as exc:
        raise FieldError(("body", "revision"), str(exc), "not_found", 404) from None
    except StoreFull as exc:
        raise store_full_error(exc) from None


# -- design files ---------------------------------------------------------------------------


@router.get(
    "/{design_id}/export",
    responses={200: {"model": DesignFile, "description": "A design file."}},
)
def export_design(design_id: DesignId, designs: DesignsDep) -> JSONResponse:
    """The design as a file to download (re-import it with `POST /api/designs/import`)."""
    design = _get(designs, design_id)
    return JSONResponse(
        export_file(design),
        headers={
            "Content-Disposition": attachment(design.name, ".design.json"),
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
            "Content-Disposition": attachment(design.name, ".glb"),
            "Cache-Control": "no-store",
        },
    )
