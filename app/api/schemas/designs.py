from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from app.core.designs import Design, Family, RevisionInfo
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


class DesignUpdate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    revision: int = Field(
        ge=1, le=MAX_REVISION, description="The revision this change was based on."
    )
    name: Name | None = None
    notes: Notes | None = None
    tracked: TrackedDesign | None = None
    rolling: RollingDesign | None = None


class DesignFork(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: Name | None = Field(None, description='Name of the fork; default "<name> (fork)".')
    revision: int | None = Field(
        None, ge=1, le=MAX_REVISION, description="Fork this revision; default the current one."
    )


class DesignList(BaseModel):
    items: list[Design]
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
