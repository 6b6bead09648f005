"""Engines for the design store: SQLite set up for safe concurrent use, anything else as is.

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
"""

from __future__ import annotations

from pathlib import Path

import sqlalchemy as sa
from sqlalchemy.engine import Engine, make_url

BUSY_TIMEOUT_MS = 30_000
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


def make_engine(url: str | sa.URL) -> Engine:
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
