"""Designs: create from a preset, read, update with optimistic concurrency, delete, list."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response

from app.api.deps import DesignsDep
from app.api.errors import FieldError
from app.api.schemas.designs import DesignCreate, DesignList, DesignUpdate
from app.core.designs import Design, DesignNotFound, RevisionConflict, StoreFull
from app.core.tracked.design import TrackedDesign
from app.core.tracked.params import PRESETS

router = APIRouter(prefix="/designs", tags=["designs"])


def _get(designs: DesignsDep, design_id: str) -> Design:
    try:
        return designs.get(design_id)
    except DesignNotFound:
        raise FieldError(("path", "design_id"), f"no design with id {design_id!r}", "not_found", 404) from None


@router.post("", response_model=Design, status_code=201)
def create_design(req: DesignCreate, designs: DesignsDep) -> Design:
    preset = req.preset or "paper-section-8"
    if preset not in PRESETS:
        raise FieldError(("body", "preset"), f"unknown preset {preset!r}; known: {', '.join(sorted(PRESETS))}")
    design = Design(
        name=req.name,
        family=req.family,
        notes=req.notes,
        tracked=TrackedDesign(preset=preset, params=PRESETS[preset]),
    )
    try:
        return designs.create(design)
    except StoreFull as exc:
        raise FieldError(("body",), str(exc), "store_full", 507) from None


@router.get("", response_model=DesignList)
def list_designs(
    designs: DesignsDep,
    offset: Annotated[int, Query(ge=0)] = 0,
    limit: Annotated[int, Query(ge=1, le=200)] = 50,
    q: Annotated[str, Query(max_length=200, description="Search in names.")] = "",
) -> DesignList:
    items, total = designs.list(offset=offset, limit=limit, query=q)
    return DesignList(items=items, total=total, offset=offset, limit=limit)


@router.get("/{design_id}", response_model=Design)
def get_design(design_id: str, designs: DesignsDep) -> Design:
    return _get(designs, design_id)


@router.put("/{design_id}", response_model=Design)
def update_design(design_id: str, req: DesignUpdate, designs: DesignsDep) -> Design:
    current = _get(designs, design_id)
    changes = req.model_dump(exclude_unset=True, exclude={"revision"})
    if "tracked" in changes:
        changes["tracked"] = req.tracked
    try:
        return designs.update(current.model_copy(update=changes), base_revision=req.revision)
    except RevisionConflict as exc:
        raise FieldError(("body", "revision"), str(exc), "revision_conflict", 409) from None
    except DesignNotFound:
        raise FieldError(("path", "design_id"), f"no design with id {design_id!r}", "not_found", 404) from None


@router.delete("/{design_id}", status_code=204)
def delete_design(design_id: str, designs: DesignsDep) -> Response:
    try:
        designs.delete(design_id)
    except DesignNotFound:
        raise FieldError(("path", "design_id"), f"no design with id {design_id!r}", "not_found", 404) from None
    return Response(status_code=204)
