"""Designs and the repository that keeps them.

A design is what a user edits in the studio: one robot family's design model (and its
studio set-up) plus a name and notes; the model is a discriminated union on ``family``. The repository is an interface: the API and the viewer use the SQL store
(``app.core.storage.SqlDesignRepository``, the default) or the in-memory one below through it.

The writes a request makes (create, save) also come as ``submit_*``: they return a future
instead of waiting, so that an async route awaits the commit without holding a worker thread.

Every save makes a revision (``revision`` counts them; the store keeps the last
``max_revisions``). Restoring an old revision is a new save whose content is the old one, so
it loses nothing; a fork is a new design (new id, revision 1) whose ``forked_from`` names the
original. ``SCHEMA_VERSION`` is the version of the stored document; older documents are
upgraded when read (``app.core.documents``).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Iterable
from concurrent.futures import Future
from datetime import UTC, datetime
from typing import Annotated, Any, ClassVar, Literal, Protocol, get_args

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import from_json

from app.core.errors import FieldError
from app.core.ids import new_id
from app.core.model_copies import copier
from app.core.rolling import design as rolling_design
from app.core.rolling.design import RollingDesign
from app.core.tracked import params as tracked_params
from app.core.tracked.design import TrackedDesign

Family = Literal["tracked", "sqr", "cqr"]
FAMILIES: tuple[Family, ...] = get_args(Family)
ROLLING_FAMILIES: tuple[Family, ...] = get_args(rolling_design.Family)
SCHEMA_VERSION = 3
"""Version of the design document. 3: one family's model only (a discriminated union on
``family``). 2: ``forked_from``. 1: versioned documents. 0: unversioned."""
FORK_SUFFIX = " (fork)"
NAME_MAX = 200


def _now() -> datetime:
    return datetime.now(UTC)


class Design(BaseModel):
    """A studio design: a name, notes and history, and the model of exactly one robot family.

    The concrete designs are :class:`TrackedStudioDesign`, :class:`SqrStudioDesign` and
    :class:`CqrStudioDesign`, told apart by ``family`` (:data:`AnyDesign` is their union, for
    fields and response models). ``Design(**fields)`` and ``Design.model_validate(doc)`` build
    the variant that ``family`` names (``"tracked"`` when it is omitted); ``ROBOT_FIELD``
    names the field that holds the family's model (``design.robot``).
    """

    model_config = ConfigDict(extra="forbid")
    ROBOT_FIELD: ClassVar[str]
    TITLE: ClassVar[str]
    """What the family's robot is, for people (page taglines, headers)."""

    id: str = Field(default_factory=new_id, description="Unguessable id (UUID4).")
    name: str = Field("Untitled design", min_length=1, max_length=NAME_MAX)
    family: Family
    notes: str = Field("", max_length=20_000)
    schema_version: int = SCHEMA_VERSION
    revision: int = Field(1, ge=1, description="Incremented by every save.")
    created: datetime = Field(default_factory=_now)
    updated: datetime = Field(default_factory=_now)
    forked_from: str | None = Field(
        None, max_length=100, description="Id of the design this one was forked from."
    )

    def __new__(cls, *args: Any, **data: Any) -> Design:
        if cls is Design:
            cls = design_class(data.get("family", "tracked"))
        return super().__new__(cls)

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any) -> Design:  # type: ignore[override]
        if cls is Design:
            family = obj.get("family", "tracked") if isinstance(obj, dict) else None
            if isinstance(obj, Design):
                family = obj.family
            return design_class(family).model_validate(obj, **kwargs)
        return super().model_validate(obj, **kwargs)

    @classmethod
    def model_validate_json(cls, json_data: str | bytes, **kwargs: Any) -> Design:  # type: ignore[override]
        if cls is Design:
            return cls.model_validate(from_json(json_data), **kwargs)
        return super().model_validate_json(json_data, **kwargs)

    @property
    def robot(self) -> TrackedDesign | RollingDesign:
        """The family's model (``tracked`` or ``rolling``)."""
        return getattr(self, self.ROBOT_FIELD)


class TrackedStudioDesign(Design):
    """A design of the tracked in-pipe robot.

    Its model and studio set-up (pipe, joints, drive set-up, simulation) are in ``tracked``.
    """

    ROBOT_FIELD: ClassVar[str] = "tracked"
    TITLE: ClassVar[str] = "tracked in-pipe robot"
    family: Literal["tracked"] = "tracked"
    tracked: TrackedDesign = Field(
        default_factory=TrackedDesign, description="The tracked robot's design and set-up."
    )


class _RollingStudioDesign(Design):
    ROBOT_FIELD: ClassVar[str] = "rolling"
    rolling: RollingDesign = Field(
        description="The rolling quadruped's design and set-up (its family is the design's)."
    )

    @model_validator(mode="after")
    def _rolling_is_of_the_family(self) -> _RollingStudioDesign:
        if self.rolling.family != self.family:
            raise FieldError(
                ("rolling", "family"),
                f"rolling.family: {self.rolling.family!r} does not match the design's "
                f"family {self.family!r}",
            )
        return self


class SqrStudioDesign(_RollingStudioDesign):
    """A design of the spherical rolling quadruped (SQR)."""

    TITLE: ClassVar[str] = "spherical quadruped (SQR)"

    family: Literal["sqr"] = "sqr"


class CqrStudioDesign(_RollingStudioDesign):
    """A design of the cylindrical rolling quadruped (CQR)."""

    TITLE: ClassVar[str] = "cylindrical quadruped (CQR)"

    family: Literal["cqr"] = "cqr"


DESIGN_CLASSES: dict[Family, type[Design]] = {
    "tracked": TrackedStudioDesign,
    "sqr": SqrStudioDesign,
    "cqr": CqrStudioDesign,
}
AnyDesign = Annotated[
    TrackedStudioDesign | SqrStudioDesign | CqrStudioDesign, Field(discriminator="family")
]
"""A design of any family, for fields and response models (OpenAPI: ``oneOf`` on ``family``)."""


def design_class(family: Any) -> type[Design]:
    """The design model of ``family``; a ``ValidationError`` on ``family`` for anything else."""
    try:
        return DESIGN_CLASSES[family]
    except (KeyError, TypeError):
        expected = ", ".join(repr(f) for f in FAMILIES)
        raise ValidationError.from_exception_data(
            "Design",
            [
                {
                    "type": "literal_error",
                    "loc": ("family",),
                    "input": family,
                    "ctx": {"expected": expected},
                }
            ],
        ) from None


def robot_field(family: Family) -> str:
    """The name of the field that holds ``family``'s model (``tracked`` or ``rolling``)."""
    return DESIGN_CLASSES[family].ROBOT_FIELD


class UnknownPreset(ValueError):
    pass


def default_preset(family: Family) -> str:
    """The preset a new design of ``family`` starts from."""
    return tracked_params.DEFAULT_PRESET if family == "tracked" else f"{family}-default"


def presets_of(family: Family) -> dict[str, str]:
    """Preset name → description for one family."""
    if family == "tracked":
        return dict(tracked_params.PRESET_DESCRIPTIONS)
    return {
        name: rolling_design.PRESET_DESCRIPTIONS.get(name, "")
        for name, preset in rolling_design.PRESETS.items()
        if preset.family == family
    }


def new_design(family: Family, preset: str | None = None, **fields: Any) -> Design:
    """A design of ``family`` started from ``preset`` (the family's default when omitted),
    with ``fields`` (``name``, ``notes``) validated and set; a new id and times.

    The preset's design is validated once (:func:`_preset_design`); each new design is a copy
    of it whose every mutable part is its own (:mod:`app.core.model_copies`): changing one,
    however deep, changes no other design and not the preset."""
    name = preset or default_preset(family)
    template, copy_of = _preset_design(family, name)
    design = copy_of(template)
    now = _now()
    design.__dict__.update(id=new_id(), created=now, updated=now)
    validator = type(design).__pydantic_validator__
    for field, value in fields.items():
        validator.validate_assignment(design, field, value)  # in place, the field's checks
    return design


_PRESET_DESIGNS: dict[tuple[Family, str], tuple[Design, Callable[[Design], Design]]] = {}


def _preset_design(family: Family, name: str) -> tuple[Design, Callable[[Design], Design]]:
    """The validated design of the preset ``name`` (never handed out: copies are) and its
    copier, built on first use; ``UnknownPreset`` for a name the family does not have."""
    key = (family, name)
    held = _PRESET_DESIGNS.get(key)
    if held is not None:
        return held
    if family == "tracked":
        if name not in tracked_params.PRESETS:
            raise UnknownPreset(_unknown(name, family))
        robot: dict[str, Any] = {
            "tracked": TrackedDesign(preset=name, params=tracked_params.PRESETS[name])
        }
    else:
        if name not in presets_of(family):
            raise UnknownPreset(_unknown(name, family))
        robot = {"rolling": rolling_design.get_preset(name)}
    template = Design(family=family, **robot)
    held = (template, copier(template))
    # two threads may build it at once: either result is the same design
    return _PRESET_DESIGNS.setdefault(key, held)


def _unknown(name: str, family: Family) -> str:
    return f"unknown {family} preset {name!r}; known: {', '.join(sorted(presets_of(family)))}"


class RevisionInfo(BaseModel):
    """One entry of a design's history (the document itself: ``get_revision``)."""

    revision: int
    created: datetime = Field(description="When this revision was saved.")
    name: str
    schema_version: int
    summary: str = Field(
        "",
        description="What changed from the revision before, in one line "
        '("pipe.diameter 250 → 300 mm; name"); "created" for the first, "" when the one '
        "before was pruned.",
    )


class DeletedDesign(BaseModel):
    """A deleted design that ``undelete`` can bring back."""

    id: str
    name: str
    family: str
    revision: int
    deleted: datetime = Field(description="When it was deleted.")


class DesignNotFound(KeyError):
    pass


class RevisionNotFound(KeyError):
    def __init__(self, design_id: str, revision: int):
        super().__init__(f"design {design_id!r} has no revision {revision} (or it was pruned)")
        self.design_id = design_id
        self.revision = revision


class RevisionConflict(Exception):
    def __init__(self, current: int, given: int):
        super().__init__(f"design is at revision {current}, the change was based on {given}")
        self.current = current
        self.given = given


class StoreFull(Exception):
    pass


def unique_name(name: str, taken: Iterable[str]) -> str:
    """``name``, or ``"name (2)"``, ``"name (3)"``, … the first that no name in ``taken``
    is (ignoring case), shortened so that it stays a valid name."""
    used = {t.casefold() for t in taken}
    if name.casefold() not in used:
        return name
    n = 2
    while True:
        suffix = f" ({n})"
        candidate = name[: NAME_MAX - len(suffix)] + suffix
        if candidate.casefold() not in used:
            return candidate
        n += 1


def fork_name(name: str) -> str:
    """``"<name> (fork)"``, shortened so that it stays a valid name."""
    return name[: NAME_MAX - len(FORK_SUFFIX)] + FORK_SUFFIX


Change = Callable[["Design"], "Design"]
"""A save given as a function of the stored design (``update_with``): it runs inside the
write, on the design as stored at that moment; what it raises reaches the caller and nothing
is written."""


def settled(call: Callable[..., Design], *args: Any, **kwargs: Any) -> Future[Design]:
    """``call(*args, **kwargs)`` run now, as a finished future (its result or exception)."""
    future: Future[Design] = Future()
    try:
        future.set_result(call(*args, **kwargs))
    except Exception as exc:  # noqa: BLE001 - handed to whoever awaits the future
        future.set_exception(exc)
    return future


class DesignRepository(Protocol):
    """``create(design, unique_from=base)`` names the design ``unique_name(base, <the
    stored names>)``, chosen inside the write, so that concurrent creates from one preset
    never get the same name (``fork(id, unique_from=base)`` likewise).
    ``update_with(id, change, base_revision=n)`` saves ``change(stored)`` as revision
    ``n + 1`` (``RevisionConflict`` if the stored one is not ``n``); ``submit_create`` and ``submit_update`` are ``create`` and ``update_with``
    returning a future; ``written_json`` gives the JSON text a store wrote for a design one
    of them returned (None if it has none). ``delete`` keeps the design and its revisions
    aside (at most ``max_designs`` deleted designs, the oldest forgotten first);
    ``undelete`` brings it back as it was."""

    def create(self, design: Design, *, unique_from: str | None = None) -> Design: ...
    def get(self, design_id: str) -> Design: ...
    def list(
        self, *, offset: int = 0, limit: int = 50, query: str = "", family: str | None = None
    ) -> tuple[list[Design], int]: ...
    def update(self, design: Design, *, base_revision: int) -> Design: ...
    def update_with(self, design_id: str, change: Change, *, base_revision: int) -> Design: ...
    def submit_create(
        self, design: Design, *, unique_from: str | None = None
    ) -> Future[Design]: ...
    def submit_update(
        self, design_id: str, change: Change, *, base_revision: int
    ) -> Future[Design]: ...
    def written_json(self, design: Design) -> str | None: ...
    def delete(self, design_id: str) -> None: ...
    def undelete(self, design_id: str) -> Design: ...
    def deleted(self, *, offset: int = 0, limit: int = 50) -> tuple[list[DeletedDesign], int]: ...
    def names_starting(self, prefix: str, *, limit: int = 200) -> list[str]: ...
    def revisions(
        self, design_id: str, *, offset: int = 0, limit: int = 50
    ) -> tuple[list[RevisionInfo], int]: ...
    def get_revision(self, design_id: str, revision: int) -> Design: ...
    def restore(self, design_id: str, revision: int) -> Design: ...
    def fork(
        self,
        design_id: str,
        *,
        name: str | None = None,
        revision: int | None = None,
        unique_from: str | None = None,
    ) -> Design: ...


class InMemoryDesignRepository:
    """Thread-safe in-process store (viser callbacks and API requests run on different threads).

    Nothing survives the process: for tests and demos (``STUDIO_STORAGE=memory``).
    """

    def __init__(self, max_designs: int = 10_000, max_revisions: int = 1000) -> None:
        self._designs: OrderedDict[str, Design] = OrderedDict()
        self._history: dict[str, OrderedDict[int, Design]] = {}
        # deleted designs, oldest deleted first: id → (design, its revisions, when deleted)
        self._deleted: OrderedDict[str, tuple[Design, OrderedDict[int, Design], datetime]] = (
            OrderedDict()
        )
        self._lock = threading.Lock()
        self._max = max_designs
        self._max_revisions = max_revisions

    def _record(self, design: Design) -> None:
        history = self._history.setdefault(design.id, OrderedDict())
        history[design.revision] = design
        while len(history) > self._max_revisions:
            history.popitem(last=False)

    def create(self, design: Design, *, unique_from: str | None = None) -> Design:
        with self._lock:
            if len(self._designs) >= self._max:
                raise StoreFull(f"the store holds its maximum of {self._max} designs")
            now = _now()
            update: dict[str, Any] = {
                "revision": 1,
                "created": now,
                "updated": now,
                "schema_version": SCHEMA_VERSION,
            }
            if unique_from is not None:
                taken = (d.name for d in self._designs.values())
                update["name"] = unique_name(unique_from, taken)
            stored = design.model_copy(update=update)
            self._designs[stored.id] = stored
            self._record(stored)
            return stored.model_copy(deep=True)

    def get(self, design_id: str) -> Design:
        with self._lock:
            try:
                return self._designs[design_id].model_copy(deep=True)
            except KeyError:
                raise DesignNotFound(design_id) from None

    def list(
        self, *, offset: int = 0, limit: int = 50, query: str = "", family: str | None = None
    ) -> tuple[list[Design], int]:
        q = query.strip().casefold()
        with self._lock:
            hits = [
                d
                for d in self._designs.values()
                if (not q or q in d.name.casefold()) and (family is None or d.family == family)
            ]
        hits.sort(key=lambda d: (d.updated, d.id), reverse=True)
        return [d.model_copy(deep=True) for d in hits[offset : offset + limit]], len(hits)

    def update(self, design: Design, *, base_revision: int) -> Design:
        with self._lock:
            return self._update(design, base_revision)

    def update_with(self, design_id: str, change: Change, *, base_revision: int) -> Design:
        with self._lock:
            current = self._designs.get(design_id)
            if current is None:
                raise DesignNotFound(design_id)
            changed = change(current.model_copy(deep=True))
            if changed.id != design_id:
                raise ValueError(f"a change of design {design_id!r} gave design {changed.id!r}")
            return self._update(changed, base_revision)

    def submit_create(self, design: Design, *, unique_from: str | None = None) -> Future[Design]:
        # microseconds under the lock: no thread needed
        return settled(self.create, design, unique_from=unique_from)

    def submit_update(
        self, design_id: str, change: Change, *, base_revision: int
    ) -> Future[Design]:
        return settled(self.update_with, design_id, change, base_revision=base_revision)

    def written_json(self, design: Design) -> str | None:
        return None  # nothing is written as text here

    def _update(self, design: Design, base_revision: int) -> Design:
        """Compare-and-set ``design`` as the next revision (the lock held)."""
        current = self._designs.get(design.id)
        if current is None:
            raise DesignNotFound(design.id)
        if current.revision != base_revision:
            raise RevisionConflict(current.revision, base_revision)
        stored = design.model_copy(
            update={
                "revision": current.revision + 1,
                "created": current.created,
                "updated": _now(),
                "schema_version": SCHEMA_VERSION,
            }
        )
        self._designs[design.id] = stored
        self._record(stored)
        return stored.model_copy(deep=True)

    def delete(self, design_id: str) -> None:
        with self._lock:
            design = self._designs.pop(design_id, None)
            if design is None:
                raise DesignNotFound(design_id)
            history = self._history.pop(design_id, OrderedDict())
            self._deleted[design_id] = (design, history, _now())
            while len(self._deleted) > self._max:
                self._deleted.popitem(last=False)

    def undelete(self, design_id: str) -> Design:
        with self._lock:
            if design_id not in self._deleted:
                raise DesignNotFound(design_id)
            if len(self._designs) >= self._max:
                raise StoreFull(f"the store holds its maximum of {self._max} designs")
            design, history, _ = self._deleted.pop(design_id)
            self._designs[design_id] = design
            self._history[design_id] = history
            return design.model_copy(deep=True)

    def deleted(self, *, offset: int = 0, limit: int = 50) -> tuple[list[DeletedDesign], int]:
        with self._lock:
            newest = list(reversed(self._deleted.values()))
        items = [
            DeletedDesign(id=d.id, name=d.name, family=d.family, revision=d.revision, deleted=t)
            for d, _, t in newest[offset : offset + limit]
        ]
        return items, len(newest)

    def names_starting(self, prefix: str, *, limit: int = 200) -> list[str]:
        start = prefix.casefold()
        with self._lock:
            names = [d.name for d in self._designs.values()]
        return sorted(n for n in names if n.casefold().startswith(start))[:limit]

    def revisions(
        self, design_id: str, *, offset: int = 0, limit: int = 50
    ) -> tuple[list[RevisionInfo], int]:
        with self._lock:
            if design_id not in self._designs:
                raise DesignNotFound(design_id)
            history = list(reversed(self._history.get(design_id, {}).values()))
        items = [
            RevisionInfo(
                revision=d.revision, created=d.updated, name=d.name, schema_version=d.schema_version
            )
            for d in history[offset : offset + limit]
        ]
        return items, len(history)

    def get_revision(self, design_id: str, revision: int) -> Design:
        with self._lock:
            if design_id not in self._designs:
                raise DesignNotFound(design_id)
            try:
                return self._history[design_id][revision].model_copy(deep=True)
            except KeyError:
                raise RevisionNotFound(design_id, revision) from None

    def restore(self, design_id: str, revision: int) -> Design:
        with self._lock:
            current = self._designs.get(design_id)
            if current is None:
                raise DesignNotFound(design_id)
            old = self._history.get(design_id, {}).get(revision)
            if old is None:
                raise RevisionNotFound(design_id, revision)
            stored = old.model_copy(
                update={
                    "revision": current.revision + 1,
                    "created": current.created,
                    "updated": _now(),
                },
                deep=True,
            )
            self._designs[design_id] = stored
            self._record(stored)
            return stored.model_copy(deep=True)

    def fork(
        self,
        design_id: str,
        *,
        name: str | None = None,
        revision: int | None = None,
        unique_from: str | None = None,
    ) -> Design:
        source = self.get(design_id) if revision is None else self.get_revision(design_id, revision)
        forked = source.model_copy(
            update={
                "id": new_id(),
                "name": name or fork_name(source.name),
                "forked_from": design_id,
            },
            deep=True,
        )
        return self.create(forked, unique_from=unique_from)
