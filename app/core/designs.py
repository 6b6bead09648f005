"""Designs and the repository that keeps them.

A design is what a user edits in the studio: a robot family's design model plus a name and
notes. The repository is an interface so that a persistent store can replace the in-memory one
without touching the API or the viewer.
"""

from __future__ import annotations

import threading
import uuid
from collections import OrderedDict
from datetime import UTC, datetime
from typing import Literal, Protocol

from pydantic import BaseModel, ConfigDict, Field

from app.core.tracked.design import TrackedDesign

Family = Literal["tracked"]
SCHEMA_VERSION = 1


def _now() -> datetime:
    return datetime.now(UTC)


class Design(BaseModel):
    model_config = ConfigDict(extra="forbid")

    id: str = Field(default_factory=lambda: uuid.uuid4().hex, description="Unguessable id (UUID4).")
    name: str = Field("Untitled design", min_length=1, max_length=200)
    family: Family = "tracked"
    notes: str = Field("", max_length=20_000)
    schema_version: int = SCHEMA_VERSION
    revision: int = Field(1, ge=1, description="Incremented by every save.")
    created: datetime = Field(default_factory=_now)
    updated: datetime = Field(default_factory=_now)
    tracked: TrackedDesign = Field(default_factory=TrackedDesign)


class DesignNotFound(KeyError):
    pass


class RevisionConflict(Exception):
    def __init__(self, current: int, given: int):
        super().__init__(f"design is at revision {current}, the change was based on {given}")
        self.current = current
        self.given = given


class StoreFull(Exception):
    pass


class DesignRepository(Protocol):
    def create(self, design: Design) -> Design: ...
    def get(self, design_id: str) -> Design: ...
    def list(self, *, offset: int = 0, limit: int = 50, query: str = "") -> tuple[list[Design], int]: ...
    def update(self, design: Design, *, base_revision: int) -> Design: ...
    def delete(self, design_id: str) -> None: ...


class InMemoryDesignRepository:
    """Thread-safe in-process store (viser callbacks and API requests run on different threads)."""

    def __init__(self, max_designs: int = 10_000) -> None:
        self._designs: OrderedDict[str, Design] = OrderedDict()
        self._lock = threading.Lock()
        self._max = max_designs

    def create(self, design: Design) -> Design:
        with self._lock:
            if len(self._designs) >= self._max:
                raise StoreFull(f"the store holds its maximum of {self._max} designs")
            stored = design.model_copy(update={"revision": 1, "created": _now(), "updated": _now()})
            self._designs[stored.id] = stored
            return stored.model_copy(deep=True)

    def get(self, design_id: str) -> Design:
        with self._lock:
            try:
                return self._designs[design_id].model_copy(deep=True)
            except KeyError:
                raise DesignNotFound(design_id) from None

    def list(self, *, offset: int = 0, limit: int = 50, query: str = "") -> tuple[list[Design], int]:
        q = query.strip().lower()
        with self._lock:
            hits = [d for d in self._designs.values() if not q or q in d.name.lower()]
        hits.sort(key=lambda d: d.updated, reverse=True)
        return [d.model_copy(deep=True) for d in hits[offset : offset + limit]], len(hits)

    def update(self, design: Design, *, base_revision: int) -> Design:
        with self._lock:
            current = self._designs.get(design.id)
            if current is None:
                raise DesignNotFound(design.id)
            if current.revision != base_revision:
                raise RevisionConflict(current.revision, base_revision)
            stored = design.model_copy(
                update={"revision": current.revision + 1, "created": current.created, "updated": _now()}
            )
            self._designs[design.id] = stored
            return stored.model_copy(deep=True)

    def delete(self, design_id: str) -> None:
        with self._lock:
            if self._designs.pop(design_id, None) is None:
                raise DesignNotFound(design_id)
