"""Engines for the design store: SQLite set up for safe concurrent use, PostgreSQL as a server
shared by several studio processes.

SQLite connections get, on connect:

* ``journal_mode=WAL`` - readers never block the writer nor the writer the readers, and a
  process killed mid-write leaves the last committed state (the WAL is replayed on open);
* ``synchronous=FULL`` - a commit is on disk when it returns (a save the client saw
  acknowledged survives a crash of the process *and* of the machine);
* ``foreign_keys=ON`` - revisions go with their design;
* ``busy_timeout`` - a writer waits for the lock instead of failing at once.

The driver's own transaction handling is switched off (``isolation_level = None``) and
SQLAlchemy's ``begin`` emits the ``BEGIN``: writes run in ``BEGIN IMMEDIATE`` transactions
(connections with the ``write`` execution option), which take the write lock at their
start, so a transaction that reads and then writes can never fail half-way with "database is
locked" (SQLITE_BUSY_SNAPSHOT) - it waits its turn instead. Reads run in plain ``BEGIN``
(deferred) transactions and see one consistent snapshot.

PostgreSQL (``postgresql+psycopg://user:password@host:port/database``) runs at ``READ
COMMITTED``: a save's ``SELECT ... FOR UPDATE`` of its design row makes concurrent savers of
the same design wait for each other, and the compare-and-set on the revision then lets exactly
one of them win (the others get a conflict), across any number of processes. Connections are
checked before use (``pool_pre_ping``: a restarted server costs one retry, not an error) and
time out after ``CONNECT_TIMEOUT_S`` instead of hanging a request. :func:`schema_lock`
serializes migrations run by several processes starting at once.
"""

from __future__ import annotations

from pathlib import Path

import sqlalchemy as sa
from sqlalchemy.engine import Engine, make_url

BUSY_TIMEOUT_MS = 30_000
CONNECT_TIMEOUT_S = 10
MIGRATION_LOCK = 0x5354_5544_494F  # pg_advisory_xact_lock key of schema changes ("STUDIO")
WRITE = {"write": True}  # execution option of connections that write


def is_sqlite(url: str | sa.URL) -> bool:
    return make_url(url).get_backend_name() == "sqlite"


def sqlite_path(url: str | sa.URL) -> Path | None:
    """The database file of a SQLite URL (``None``: in memory, or not SQLite)."""
    u = make_url(url)
    if u.get_backend_name() != "sqlite" or not u.database or u.database == ":memory:":
        return None
    if u.database.startswith("file:"):
        return None
    return Path(u.database)


def is_postgresql(url: str | sa.URL) -> bool:
    return make_url(url).get_backend_name() == "postgresql"


def schema_lock(conn: sa.Connection) -> None:
    """Hold, until ``conn``'s transaction ends, the lock under which the schema is changed:
    a second process migrating at the same time waits, then finds the schema up to date.
    (SQLite: the write transaction's ``BEGIN IMMEDIATE`` is that lock already.)"""
    if conn.dialect.name == "postgresql":
        conn.execute(sa.text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK})


def make_engine(url: str | sa.URL) -> Engine:
    if is_postgresql(url):
        return sa.create_engine(
            url,
            pool_pre_ping=True,
            pool_size=8,
            max_overflow=16,
            isolation_level="READ COMMITTED",
            connect_args={"connect_timeout": CONNECT_TIMEOUT_S},
        )
    if not is_sqlite(url):
        return sa.create_engine(url, pool_pre_ping=True)
    path = sqlite_path(url)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
    engine = sa.create_engine(
        url,
        connect_args={"timeout": BUSY_TIMEOUT_MS / 1000, "check_same_thread": False},
        pool_size=8,
        max_overflow=16,
    )

    @sa.event.listens_for(engine, "connect")
    def _on_connect(dbapi_connection, _record) -> None:  # type: ignore[no-untyped-def]
        dbapi_connection.isolation_level = None  # SQLAlchemy emits BEGIN, see below
        cursor = dbapi_connection.cursor()
        try:
            cursor.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
            if path is not None:
                cursor.execute("PRAGMA journal_mode = WAL")
            cursor.execute("PRAGMA synchronous = FULL")
            cursor.execute("PRAGMA foreign_keys = ON")
        finally:
            cursor.close()

    @sa.event.listens_for(engine, "begin")
    def _on_begin(conn: sa.Connection) -> None:
        if conn.get_execution_options().get("write"):
            conn.exec_driver_sql("BEGIN IMMEDIATE")
        else:
            conn.exec_driver_sql("BEGIN")

    return engine
