"""``alembic upgrade head`` from code: the migrations live in ``migrations/`` beside this file.

No ``alembic.ini`` is needed at run time; ``alembic.ini`` beside this file is for developers
writing a new migration (``alembic -c app/core/storage/alembic.ini revision -m "..."``).
"""

from __future__ import annotations

import contextlib
import fcntl
from collections.abc import Iterator
from pathlib import Path

import sqlalchemy as sa
from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory

from app.core.storage.engine import WRITE, make_engine, schema_lock, sqlite_path

MIGRATIONS = Path(__file__).resolve().parent / "migrations"


def alembic_config() -> Config:
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    return config


def head_revision() -> str:
    head = ScriptDirectory.from_config(alembic_config()).get_current_head()
    assert head is not None
    return head


def current_revision(engine: sa.Engine) -> str | None:
    with engine.connect() as conn:
        return MigrationContext.configure(conn).get_current_revision()


@contextlib.contextmanager
def _sqlite_file_lock(url: str | sa.URL) -> Iterator[None]:
    """On a SQLite file: an OS lock beside it for the whole migration, from the first
    connection on (two processes creating the same new file race on its journal mode before
    any transaction can wait for the other). Elsewhere: nothing."""
    path = sqlite_path(url)
    if path is None:
        yield
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(path.name + ".migrate-lock"), "a+b") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _run(target: str | sa.Engine, step, revision: str) -> None:  # type: ignore[no-untyped-def]
    with _sqlite_file_lock(target if isinstance(target, str) else target.url):
        _run_locked(target, step, revision)


def _run_locked(target: str | sa.Engine, step, revision: str) -> None:  # type: ignore[no-untyped-def]
    engine = make_engine(target) if isinstance(target, str) else target
    try:
        if (
            step is command.upgrade
            and revision == "head"
            and current_revision(engine) == head_revision()
        ):
            return
        config = alembic_config()
        with engine.connect().execution_options(**WRITE) as conn:
            schema_lock(conn)  # the upgrade below runs in this transaction, under the lock
            config.attributes["connection"] = conn
            step(config, revision)
            conn.commit()
    finally:
        if isinstance(target, str):
            engine.dispose()


def migrate(target: str | sa.Engine, revision: str = "head") -> None:
    """Upgrade the database to ``revision`` (default: the newest). Safe to run at every start
    and from several processes at once (the whole upgrade holds the write lock on SQLite, an
    advisory lock on PostgreSQL: the second process then finds the schema up to date)."""
    _run(target, command.upgrade, revision)


def downgrade(target: str | sa.Engine, revision: str) -> None:
    """Downgrade the database to ``revision`` (``"base"``: no tables)."""
    _run(target, command.downgrade, revision)
