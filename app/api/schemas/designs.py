from __future__ import annotations

from datetime import datetime
from typing import Annotated, ClassVar

from pydantic import BaseModel, ConfigDict, Field

from app.core.designs import AnyDesign, DeletedDesign, Family, RevisionInfo
from app.core.rolling.design import RollingDesign
from app.core.tracked.design import TrackedDesign

Name = Annotated[str, Field(min_length=1, max_length=200)]
Notes = Annotated[str, Field(max_length=20_000)]
# Revision numbers grow by one per save; the bound keeps them within a database INTEGER.
MAX_REVISION = 2**31 - 1


class DesignCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: Name = "Untitled design"
    family: Family = "tracked"
    preset: str | None = Field(
        None, description="Start from this preset's values (see /api/presets)."
    )
    notes: Notes = ""


_READ_ONLY = "Read-only: accepted (and ignored) when it equals the stored design's, else 422."


class DesignUpdate(BaseModel):
    """A change of a design: the fields to change and the revision it was based on.

    The whole design as ``GET /api/designs/{id}`` returned it is a valid update too: its
    read-only fields (``id``, ``family``, ``schema_version``, ``created``, ``forked_from``) are
    accepted when they equal the stored design's and refused with a 422 naming the field when
    they differ; ``updated`` is ignored (it changes with every save; ``revision`` is what
    detects a concurrent save). Any other field is refused.
    """

    model_config = ConfigDict(extra="forbid")

    READ_ONLY: ClassVar[tuple[str, ...]] = (
        "id",
        "family",
        "schema_version",
        "created",
        "forked_from",
    )
    IGNORED: ClassVar[tuple[str, ...]] = ("updated",)

    revision: int = Field(
        ge=1, le=MAX_REVISION, description="The revision this change was based on."
    )
    name: Name | None = None
    notes: Notes | None = None
    tracked: TrackedDesign | None = Field(None, description="A tracked design's model.")
    rolling: RollingDesign | None = Field(None, description="An SQR or CQR design's model.")
    id: str | None = Field(None, max_length=100, description=_READ_ONLY)
    family: Family | None = Field(
        None, description=f"{_READ_ONLY} A design's family cannot change."
    )
    schema_version: int | None = Field(None, description=_READ_ONLY)
    created: datetime | None = Field(None, description=_READ_ONLY)
    forked_from: str | None = Field(None, max_length=100, description=_READ_ONLY)
    updated: datetime | None = Field(None, description="Ignored (set by every save).")


class DesignFork(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: Name | None = Field(None, description='Name of the fork; default "<name> (fork)".')
    revision: int | None = Field(
        None, ge=1, le=MAX_REVISION, description="Fork this revision; default the current one."
    )


class DesignList(BaseModel):
    items: list[AnyDesign]
    total: int
    offset: int
    limit: int


class DeletedList(BaseModel):
    items: list[DeletedDesign] = Field(description="Most recently deleted first.")
    total: int
    offset: int
    limit: int


class RevisionList(BaseModel):
    design_id: str
    current: int = Field(description="The design's current revision.")
    items: list[RevisionInfo] = Field(description="Newest first.")
    total: int = Field(description="Revisions kept (the oldest are pruned past a bound).")
    offset: int
    limit: int


class DesignFile(BaseModel):
    """A design file (``GET /api/designs/{id}/export``; ``POST /api/designs/import`` reads it)."""

    format: str = Field(description="Always `locomotion-studio/design`.")
    format_version: int
    schema_version: int = Field(description="Version of the design document inside.")
    app_version: str
    exported: datetime
    design: AnyDesign
