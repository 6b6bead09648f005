"""Statements run on the driver's cursor write and read exactly what SQLAlchemy's execution
does, inside the connection's transaction."""

from __future__ import annotations

from datetime import UTC, datetime

import pytest
import sqlalchemy as sa

from app.core.storage import make_engine, migrate
from app.core.storage.engine import WRITE
from app.core.storage.prepared import Prepared
from app.core.storage.tables import revisions


@pytest.fixture
def engine(database_url):
    engine = make_engine(database_url)
    migrate(engine)
    yield engine
    engine.dispose()


def _revision(design_id: str, when: datetime) -> dict:
    return {
        "design_id": design_id,
        "revision": 1,
        "name": "a ‘name’",
        "schema_version": 3,
        "created": when,
        "document": '{"x": 1.5}',
    }


def _raw_rows(engine) -> list[tuple]:
    with engine.connect() as conn:
        return [
            tuple(r)
            for r in conn.exec_driver_sql(
                "SELECT design_id, revision, name, schema_version, created, document "
                "FROM design_revisions ORDER BY design_id"
            )
        ]


def _add_designs(conn, *ids: str) -> None:
    now = datetime(2026, 1, 2, tzinfo=UTC)
    for design_id in ids:
        conn.exec_driver_sql(
            "INSERT INTO designs (id, name, search_name, family, revision, schema_version, "
            "created, updated, forked_from, document) VALUES "
            f"('{design_id}', 'n', 'n', 'tracked', 1, 3, '{now}', '{now}', NULL, '{{}}')"
        )


def test_the_rows_written_and_read_are_sqlalchemys(engine):
    when = datetime(2026, 12, 22, 0, 20, 2, 123456, tzinfo=UTC)
    insert = Prepared(sa.insert(revisions))
    select = Prepared(
        sa.select(revisions.c.revision, revisions.c.created, revisions.c.document).where(
            revisions.c.design_id == sa.bindparam("b_id")
        )
    )
    with engine.connect().execution_options(**WRITE) as conn, conn.begin():
        _add_designs(conn, "a", "b")
        conn.execute(sa.insert(revisions), _revision("a", when))
        insert.rowcount(conn, _revision("b", when))
    rows = _raw_rows(engine)
    assert rows[0][1:] == rows[1][1:]  # the same text, date-time included, whichever path wrote it
    with engine.connect() as conn, conn.begin():
        ours = select.one_or_none(conn, {"b_id": "b"})
        theirs = conn.execute(select.statement, {"b_id": "a"}).one()
        assert (ours.revision, ours.created, ours.document) == tuple(theirs)
        assert select.one_or_none(conn, {"b_id": "none"}) is None


def test_statements_take_part_in_the_transaction_and_its_savepoints(engine):
    when = datetime(2026, 12, 22, tzinfo=UTC)
    insert = Prepared(sa.insert(revisions))
    with engine.connect().execution_options(**WRITE) as conn:
        with conn.begin():
            _add_designs(conn, "a", "b", "c")
        with conn.begin() as tx:
            insert.rowcount(conn, _revision("a", when))
            tx.rollback()
        with conn.begin():
            with conn.begin_nested() as savepoint:
                insert.rowcount(conn, _revision("b", when))
                savepoint.rollback()
            insert.rowcount(conn, _revision("c", when))
    assert [r[0] for r in _raw_rows(engine)] == ["c"]


def test_a_driver_error_is_sqlalchemys(engine):
    insert = Prepared(sa.insert(revisions))
    with engine.connect().execution_options(**WRITE) as conn, conn.begin():
        _add_designs(conn, "a")
        insert.rowcount(conn, _revision("a", datetime(2026, 1, 1, tzinfo=UTC)))
        with pytest.raises(sa.exc.IntegrityError):
            insert.rowcount(conn, _revision("a", datetime(2026, 1, 1, tzinfo=UTC)))
