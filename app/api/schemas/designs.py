from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from app.core.designs import Design, Family
from app.core.tracked.design import TrackedDesign


class DesignCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: Annotated[str, Field(min_length=1, max_length=200)] = "Untitled design"
    family: Family = "tracked"
    preset: str | None = Field(None, description="Start from this preset's values (see /api/presets).")
    notes: Annotated[str, Field(max_length=20_000)] = ""


class DesignUpdate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    revision: int = Field(ge=1, description="The revision this change was based on.")
    name: Annotated[str, Field(min_length=1, max_length=200)] | None = None
    notes: Annotated[str, Field(max_length=20_000)] | None = None
    tracked: TrackedDesign | None = None


class DesignList(BaseModel):
    items: list[Design]
    total: int
    offset: int
    limit: int
