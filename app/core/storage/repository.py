"""``SqlDesignRepository``: the design store on a SQL database (SQLite by default).

Each design is one row of ``designs`` (the document as JSON and the columns lists and
searches need) plus one row of ``design_revisions`` per save. Every write is one
transaction:

* ``update`` is a compare-and-set: ``UPDATE designs ... WHERE id = :id AND revision = :base``
  and, in the same transaction, the new revision row. If no row matched, the design is gone
  (``DesignNotFound``) or someone saved first (``RevisionConflict`` naming the current
  revision); nothing is written. Two writers can therefore never both succeed from the same
  base: no save is lost silently.
* ``restore`` and ``fork`` read and write in one (SQLite: ``BEGIN IMMEDIATE``) transaction.
* revisions beyond ``max_revisions`` per design are pruned, oldest first, by the save that
  goes past the bound.
* on SQLite (one writer at a time, an fsync per commit) the writes of the process go through
  one writer thread that commits those waiting together
  (:mod:`app.core.storage.group_commit`); each still returns only once committed.
  ``submit_create`` and ``submit_update`` hand the write to that thread and return its
  future at once (elsewhere they run the write on a small pool of this repository's own).
* ``update_with`` reads the stored design, applies the change and writes the result in one
  transaction; a stored document that this process wrote is not parsed again
  (:mod:`app.core.storage.recent`).
* ``delete`` moves the design and its revisions to ``deleted_designs`` (and
  ``deleted_design_revisions``) in one transaction; ``undelete`` moves them back, as they
  were. The deleted designs kept are bounded by ``max_designs``, the oldest deleted purged.

Documents are upgraded to the current schema when read (``app.core.documents``).
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from datetime import UTC, datetime
from typing import Any, TypeVar

import sqlalchemy as sa
from pydantic_core import from_json
from sqlalchemy.engine import Engine

from app.core.designs import (
    SCHEMA_VERSION,
    Change,
    DeletedDesign,
    Design,
    DesignNotFound,
    RevisionConflict,
    RevisionInfo,
    RevisionNotFound,
    StoreFull,
    fork_name,
    unique_name,
)
from app.core.documents import dump_design, load_design
from app.core.ids import new_id
from app.core.storage.engine import WRITE, make_engine, sqlite_path
from app.core.storage.group_commit import GroupCommitWriter
from app.core.storage.migrate import migrate
from app.core.storage.prepared import Prepared
from app.core.storage.recent import RecentDesigns
from app.core.storage.tables import deleted_designs as t_deleted
from app.core.storage.tables import deleted_revisions as t_deleted_revisions
from app.core.storage.tables import designs as t_designs
from app.core.storage.tables import revisions as t_revisions

T = TypeVar("T")


def _now() -> datetime:
    return datetime.now(UTC)


def _utc(value: datetime) -> datetime:
    return value.astimezone(UTC) if value.tzinfo is not None else value.replace(tzinfo=UTC)


def _escape_like(text: str) -> str:
    return text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")


def _like_pattern(text: str) -> str:
    return f"%{_escape_like(text)}%"


def _prefix_pattern(text: str) -> str:
    return f"{_escape_like(text)}%"


#: First key of the PostgreSQL advisory locks under which a default name is chosen (the
#: second is the name's hash): apart from the schema lock's single key.
NAME_LOCK_SPACE = 0x5354_4E4D  # "STNM"
_NAME_LOCK = sa.text("SELECT pg_advisory_xact_lock(CAST(:space AS integer), CAST(:key AS integer))")


def _name_key(name: str) -> int:
    """A signed 32-bit key for ``name`` (stable across processes, unlike ``hash``)."""
    return int.from_bytes(hashlib.blake2b(name.encode(), digest_size=4).digest(), signed=True)


def _row_values(design: Design, document: str) -> dict:
    return {
        "name": design.name,
        "search_name": design.name.casefold(),
        "family": design.family,
        "revision": design.revision,
        "schema_version": design.schema_version,
        "created": _utc(design.created),
        "updated": _utc(design.updated),
        "forked_from": design.forked_from,
        "document": document,
    }


def _revision_values(design: Design, document: str) -> dict:
    return {
        "design_id": design.id,
        "revision": design.revision,
        "name": design.name,
        "schema_version": design.schema_version,
        "created": _utc(design.updated),
        "document": document,
    }


# The write path's statements, built once: built per call (``.values(**row)``), SQLAlchemy's
# coercion and cache keys cost more than SQLite's own work, all of it in the one writer thread;
# and run on the driver's cursor (:mod:`app.core.storage.prepared`).
_COUNT_DESIGNS = sa.select(sa.func.count()).select_from(t_designs)
_INSERT_DESIGN = Prepared(sa.insert(t_designs))
_INSERT_REVISION = Prepared(sa.insert(t_revisions))
_CURRENT = Prepared(
    sa.select(t_designs.c.revision, t_designs.c.created)
    .where(t_designs.c.id == sa.bindparam("b_id"))
    .with_for_update()
)
_UPDATE_DESIGN = Prepared(
    sa.update(t_designs).where(
        t_designs.c.id == sa.bindparam("b_id"), t_designs.c.revision == sa.bindparam("b_base")
    )
)
_STORED = Prepared(
    sa.select(t_designs.c.revision, t_designs.c.created, t_designs.c.document)
    .where(t_designs.c.id == sa.bindparam("b_id"))
    .with_for_update()
)
_LAST = "\U0010ffff"  # after every text starting with the prefix (names_starting's range)


def _move(
    conn: sa.Connection,
    design_id: str,
    source: tuple[sa.Table, sa.Table],
    target: tuple[sa.Table, sa.Table],
) -> None:
    """Copy a design's row and its revisions from one pair of tables (designs, revisions) to
    the other; the deleted designs' table has one column more, ``deleted``."""
    (rows, revs), (to_rows, to_revs) = source, target
    columns = [c.name for c in t_designs.c]
    select = sa.select(*(rows.c[n] for n in columns)).where(rows.c.id == design_id)
    if "deleted" in to_rows.c:
        columns = [*columns, "deleted"]
        select = select.add_columns(sa.literal(_now(), sa.DateTime(timezone=True)))
    conn.execute(sa.insert(to_rows).from_select(columns, select))
    rev_columns = [c.name for c in t_revisions.c]
    conn.execute(
        sa.insert(to_revs).from_select(
            rev_columns,
            sa.select(*(revs.c[n] for n in rev_columns)).where(revs.c.design_id == design_id),
        )
    )


#: Threads running ``submit_*`` writes when there is no writer thread (PostgreSQL).
SUBMIT_THREADS = 8


def _load(document: str) -> Design:
    return load_design(from_json(document))


class SqlDesignRepository:
    """The :class:`~app.core.designs.DesignRepository` protocol on a database; thread-safe
    (one pooled connection per call) and safe to share the database between processes."""

    def __init__(
        self,
        engine: Engine,
        *,
        max_designs: int = 10_000,
        max_revisions: int = 1000,
        group_commit: bool | None = None,
    ) -> None:
        """``group_commit``: writes through one writer thread (default: on for a SQLite
        file, whose single writer made concurrent saves queue in its busy handler)."""
        self.engine = engine
        self.max_designs = max_designs
        self.max_revisions = max_revisions
        if group_commit is None:
            group_commit = sqlite_path(engine.url) is not None
        self._writer = GroupCommitWriter(engine) if group_commit else None
        self._recent = RecentDesigns()
        self._pool: ThreadPoolExecutor | None = None
        self._counted: tuple[sa.RootTransaction | None, int] | None = None  # _designs_held
        self._pool_lock = threading.Lock()

    @classmethod
    def open(
        cls, url: str, *, max_designs: int = 10_000, max_revisions: int = 1000
    ) -> SqlDesignRepository:
        """Connect to ``url`` and migrate it to the newest schema."""
        engine = make_engine(url)
        migrate(engine)
        return cls(engine, max_designs=max_designs, max_revisions=max_revisions)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()  # the queued writes first
            self._writer = GroupCommitWriter(self.engine)  # a later write reopens
        with self._pool_lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True)
        self.engine.dispose()

    def _write(self, op: Callable[[sa.Connection], T]) -> T:
        """``op(connection)`` in a write transaction, committed when this returns."""
        if self._writer is not None:
            return self._writer.run(op)
        return self._write_now(op)

    def _write_now(self, op: Callable[[sa.Connection], T]) -> T:
        with self.engine.connect().execution_options(**WRITE) as conn, conn.begin():
            return op(conn)

    def _submit(self, op: Callable[[sa.Connection], T]) -> Future[T]:
        """``_write(op)`` without waiting: the future of its result."""
        if self._writer is not None:
            return self._writer.submit(op)
        with self._pool_lock:
            if self._pool is None:
                self._pool = ThreadPoolExecutor(SUBMIT_THREADS, thread_name_prefix="design-write")
            return self._pool.submit(self._write_now, op)

    @contextmanager
    def _read(self) -> Iterator[sa.Connection]:
        with self.engine.connect() as conn, conn.begin():
            yield conn

    # -- designs -------------------------------------------------------------------------

    def create(self, design: Design, *, unique_from: str | None = None) -> Design:
        return self._write(self._creating(design, unique_from))

    def submit_create(self, design: Design, *, unique_from: str | None = None) -> Future[Design]:
        return self._submit(self._creating(design, unique_from))

    def _creating(
        self, design: Design, unique_from: str | None = None
    ) -> Callable[[sa.Connection], Design]:
        now = _now()
        stored = design.model_copy(
            update={"revision": 1, "created": now, "updated": now, "schema_version": SCHEMA_VERSION}
        )

        def op(conn: sa.Connection) -> Design:
            named = stored
            if unique_from is not None:  # chosen under the write lock: no other create between
                taken = self._names_taken(conn, unique_from)
                named = stored.model_copy(update={"name": unique_name(unique_from, taken)})
            self._insert(conn, named)
            return named

        return op

    def _names_taken(self, conn: sa.Connection, base: str) -> list[str]:
        """Inside a write transaction: the stored names (case-folded) that start with
        ``base``, all of them. SQLite: ``BEGIN IMMEDIATE`` holds the one write lock already.
        PostgreSQL (read committed): an advisory lock on ``base`` held to the end of the
        transaction makes creates from one base take turns; the select after it sees the
        names the one before committed."""
        start = base.casefold()
        if conn.dialect.name == "postgresql":
            conn.execute(_NAME_LOCK, {"space": NAME_LOCK_SPACE, "key": _name_key(start)})
            where = t_designs.c.search_name.like(_prefix_pattern(start), escape="\\")
        else:  # binary collation: the range is the prefix (and uses the index)
            where = sa.and_(
                t_designs.c.search_name >= start, t_designs.c.search_name < start + _LAST
            )
        names = conn.execute(sa.select(t_designs.c.search_name).where(where)).scalars()
        return [n for n in names if n.startswith(start)]

    def _insert(self, conn: sa.Connection, design: Design) -> None:
        count = self._designs_held(conn)
        if count >= self.max_designs:
            raise StoreFull(f"the store holds its maximum of {self.max_designs} designs")
        document = dump_design(design)  # the row and its first revision hold the same text
        _INSERT_DESIGN.rowcount(conn, {"id": design.id, **_row_values(design, document)})
        _INSERT_REVISION.rowcount(conn, _revision_values(design, document))
        self._counted = (conn.get_transaction(), count + 1)
        self._recent.put(design, document)

    def written_json(self, design: Design) -> str | None:
        """``design.model_dump_json()`` as this store wrote it (a design that ``create`` or
        a save returned), or None once it no longer holds that text."""
        return self._recent.text(design)

    def _designs_held(self, conn: sa.Connection) -> int:
        """How many designs the store holds, inside ``conn``'s write transaction: counted
        once per transaction (a count reads the whole table: per create, its cost grew with
        the store), then kept by this transaction's inserts and deletes. The write lock is
        held from the count on, so no other process changes it meanwhile."""
        tx = conn.get_transaction()
        counted = self._counted
        if counted is not None and counted[0] is tx:
            return counted[1]
        count = conn.execute(_COUNT_DESIGNS).scalar_one()
        self._counted = (tx, count)
        return count

    def get(self, design_id: str) -> Design:
        with self._read() as conn:
            document = conn.execute(
                sa.select(t_designs.c.document).where(t_designs.c.id == design_id)
            ).scalar_one_or_none()
        if document is None:
            raise DesignNotFound(design_id)
        return _load(document)

    def list(
        self, *, offset: int = 0, limit: int = 50, query: str = "", family: str | None = None
    ) -> tuple[list[Design], int]:
        conditions = []
        q = query.strip().casefold()
        if q:  # casefold in Python: SQLite's lower() knows ASCII only
            conditions.append(t_designs.c.search_name.like(_like_pattern(q), escape="\\"))
        if family is not None:
            conditions.append(t_designs.c.family == family)
        with self._read() as conn:
            total = conn.execute(
                sa.select(sa.func.count()).select_from(t_designs).where(*conditions)
            ).scalar_one()
            documents = conn.execute(
                sa.select(t_designs.c.document)
                .where(*conditions)
                .order_by(t_designs.c.updated.desc(), t_designs.c.id.desc())
                .offset(offset)
                .limit(limit)
            ).scalars()
            items = [_load(d) for d in documents]
        return items, total

    def update(self, design: Design, *, base_revision: int) -> Design:
        return self._write(lambda conn: self._save(conn, design, base_revision))

    def update_with(self, design_id: str, change: Change, *, base_revision: int) -> Design:
        return self._write(self._changing(design_id, change, base_revision))

    def submit_update(
        self, design_id: str, change: Change, *, base_revision: int
    ) -> Future[Design]:
        return self._submit(self._changing(design_id, change, base_revision))

    def _changing(
        self, design_id: str, change: Change, base_revision: int
    ) -> Callable[[sa.Connection], Design]:
        def op(conn: sa.Connection) -> Design:
            row = _STORED.one_or_none(conn, {"b_id": design_id})
            if row is None:
                raise DesignNotFound(design_id)
            current = self._recent.get(design_id, row.document) or _load(row.document)
            changed = change(current)
            if changed.id != design_id:
                raise ValueError(f"a change of design {design_id!r} gave design {changed.id!r}")
            return self._save(conn, changed, base_revision, current=row)

        return op

    def _save(
        self, conn: sa.Connection, design: Design, base_revision: int, current: Any = None
    ) -> Design:
        """Compare-and-set ``design`` as revision ``base_revision + 1`` (inside ``conn``'s
        write transaction); keeps the stored ``created``. ``current``: the design's row, if
        already read in this transaction."""
        if current is None:
            current = _CURRENT.one_or_none(conn, {"b_id": design.id})
        if current is None:
            raise DesignNotFound(design.id)
        if current.revision != base_revision:
            raise RevisionConflict(current.revision, base_revision)
        stored = design.model_copy(
            update={
                "revision": base_revision + 1,
                "created": _utc(current.created),
                "updated": _now(),
                "schema_version": SCHEMA_VERSION,
            }
        )
        document = dump_design(stored)
        values = _row_values(stored, document)
        values.pop("created")
        changed = _UPDATE_DESIGN.rowcount(
            conn, {"b_id": design.id, "b_base": base_revision, **values}
        )
        if changed != 1:
            raise RevisionConflict(current.revision, base_revision)
        _INSERT_REVISION.rowcount(conn, _revision_values(stored, document))
        self._recent.put(stored, document)
        oldest_kept = stored.revision - self.max_revisions
        if oldest_kept > 0:
            conn.execute(
                sa.delete(t_revisions).where(
                    t_revisions.c.design_id == design.id, t_revisions.c.revision <= oldest_kept
                )
            )
        return stored

    def delete(self, design_id: str) -> None:
        """Move the design and its revisions to the deleted designs (``undelete`` brings
        them back)."""

        def op(conn: sa.Connection) -> None:
            _move(conn, design_id, (t_designs, t_revisions), (t_deleted, t_deleted_revisions))
            conn.execute(sa.delete(t_revisions).where(t_revisions.c.design_id == design_id))
            result = conn.execute(sa.delete(t_designs).where(t_designs.c.id == design_id))
            if result.rowcount != 1:
                raise DesignNotFound(design_id)
            counted = self._counted
            if counted is not None and counted[0] is conn.get_transaction():
                self._counted = (counted[0], counted[1] - 1)
            self._purge_deleted(conn)

        self._write(op)

    def _purge_deleted(self, conn: sa.Connection) -> None:
        """Forget the oldest deleted designs beyond ``max_designs`` of them."""
        held = conn.execute(sa.select(sa.func.count()).select_from(t_deleted)).scalar_one()
        if held <= self.max_designs:
            return
        oldest = (
            conn.execute(
                sa.select(t_deleted.c.id)
                .order_by(t_deleted.c.deleted, t_deleted.c.id)
                .limit(held - self.max_designs)
            )
            .scalars()
            .all()
        )
        conn.execute(
            sa.delete(t_deleted_revisions).where(t_deleted_revisions.c.design_id.in_(oldest))
        )
        conn.execute(sa.delete(t_deleted).where(t_deleted.c.id.in_(oldest)))

    def undelete(self, design_id: str) -> Design:
        """Bring a deleted design back as it was, with its revisions (``DesignNotFound`` if
        no deleted design has this id)."""

        def op(conn: sa.Connection) -> Design:
            document = conn.execute(
                sa.select(t_deleted.c.document).where(t_deleted.c.id == design_id)
            ).scalar_one_or_none()
            if document is None:
                raise DesignNotFound(design_id)
            count = self._designs_held(conn)
            if count >= self.max_designs:
                raise StoreFull(f"the store holds its maximum of {self.max_designs} designs")
            _move(conn, design_id, (t_deleted, t_deleted_revisions), (t_designs, t_revisions))
            conn.execute(
                sa.delete(t_deleted_revisions).where(t_deleted_revisions.c.design_id == design_id)
            )
            conn.execute(sa.delete(t_deleted).where(t_deleted.c.id == design_id))
            self._counted = (conn.get_transaction(), count + 1)
            return _load(document)

        return self._write(op)

    def deleted(self, *, offset: int = 0, limit: int = 50) -> tuple[list[DeletedDesign], int]:
        """The deleted designs, most recently deleted first."""
        with self._read() as conn:
            total = conn.execute(sa.select(sa.func.count()).select_from(t_deleted)).scalar_one()
            rows = conn.execute(
                sa.select(
                    t_deleted.c.id,
                    t_deleted.c.name,
                    t_deleted.c.family,
                    t_deleted.c.revision,
                    t_deleted.c.deleted,
                )
                .order_by(t_deleted.c.deleted.desc(), t_deleted.c.id.desc())
                .offset(offset)
                .limit(limit)
            ).all()
        items = [
            DeletedDesign(
                id=r.id, name=r.name, family=r.family, revision=r.revision, deleted=_utc(r.deleted)
            )
            for r in rows
        ]
        return items, total

    def names_starting(self, prefix: str, *, limit: int = 200) -> list[str]:
        """Names of designs that start with ``prefix`` (ignoring case), at most ``limit``."""
        start = prefix.casefold()
        with self._read() as conn:
            names = conn.execute(
                sa.select(t_designs.c.name)
                .where(t_designs.c.search_name >= start, t_designs.c.search_name < start + _LAST)
                .order_by(t_designs.c.search_name)
                .limit(limit)
            ).scalars()
            return [n for n in names if n.casefold().startswith(start)]

    # -- revisions -----------------------------------------------------------------------

    def _exists(self, conn: sa.Connection, design_id: str) -> bool:
        return (
            conn.execute(sa.select(t_designs.c.id).where(t_designs.c.id == design_id)).first()
            is not None
        )

    def revisions(
        self, design_id: str, *, offset: int = 0, limit: int = 50
    ) -> tuple[list[RevisionInfo], int]:
        where = t_revisions.c.design_id == design_id
        with self._read() as conn:
            if not self._exists(conn, design_id):
                raise DesignNotFound(design_id)
            total = conn.execute(
                sa.select(sa.func.count()).select_from(t_revisions).where(where)
            ).scalar_one()
            rows = conn.execute(
                sa.select(
                    t_revisions.c.revision,
                    t_revisions.c.created,
                    t_revisions.c.name,
                    t_revisions.c.schema_version,
                )
                .where(where)
                .order_by(t_revisions.c.revision.desc())
                .offset(offset)
                .limit(limit)
            ).all()
        items = [
            RevisionInfo(
                revision=r.revision,
                created=_utc(r.created),
                name=r.name,
                schema_version=r.schema_version,
            )
            for r in rows
        ]
        return items, total

    def _revision_document(self, conn: sa.Connection, design_id: str, revision: int) -> str:
        document = conn.execute(
            sa.select(t_revisions.c.document).where(
                t_revisions.c.design_id == design_id, t_revisions.c.revision == revision
            )
        ).scalar_one_or_none()
        if document is None:
            if not self._exists(conn, design_id):
                raise DesignNotFound(design_id)
            raise RevisionNotFound(design_id, revision)
        return document

    def get_revision(self, design_id: str, revision: int) -> Design:
        with self._read() as conn:
            return _load(self._revision_document(conn, design_id, revision))

    def restore(self, design_id: str, revision: int) -> Design:
        def op(conn: sa.Connection) -> Design:
            old = _load(self._revision_document(conn, design_id, revision))
            current = conn.execute(
                sa.select(t_designs.c.revision).where(t_designs.c.id == design_id).with_for_update()
            ).scalar_one()
            return self._save(conn, old, current)

        return self._write(op)

    def fork(
        self,
        design_id: str,
        *,
        name: str | None = None,
        revision: int | None = None,
        unique_from: str | None = None,
    ) -> Design:
        def op(conn: sa.Connection) -> Design:
            if revision is None:
                document = conn.execute(
                    sa.select(t_designs.c.document).where(t_designs.c.id == design_id)
                ).scalar_one_or_none()
                if document is None:
                    raise DesignNotFound(design_id)
            else:
                document = self._revision_document(conn, design_id, revision)
            source = _load(document)
            now = _now()
            forked = source.model_copy(
                update={
                    "id": new_id(),
                    "name": name or fork_name(source.name),
                    "forked_from": design_id,
                    "revision": 1,
                    "created": now,
                    "updated": now,
                    "schema_version": SCHEMA_VERSION,
                }
            )
            if unique_from is not None:  # as a create's: chosen under the write lock
                taken = self._names_taken(conn, unique_from)
                forked = forked.model_copy(update={"name": unique_name(unique_from, taken)})
            self._insert(conn, forked)
            return forked

        return self._write(op)

    # -- maintenance ---------------------------------------------------------------------

    def integrity_check(self) -> list[str]:
        """SQLite's ``PRAGMA integrity_check`` (``["ok"]`` when sound); ``[]`` elsewhere."""
        if self.engine.dialect.name != "sqlite":
            return []
        with self.engine.connect() as conn:
            return [row[0] for row in conn.exec_driver_sql("PRAGMA integrity_check")]
