"""Fixtures shared by every test folder: the database back-ends.

``database_url`` is parametrized over SQLite (a file in the test's temporary directory) and
PostgreSQL (a fresh database in a throwaway cluster started once per session, see
``tests/support/postgres.py``). Without PostgreSQL's binaries or the psycopg driver the
PostgreSQL cases are skipped with the reason - or fail with it when
``STUDIO_REQUIRE_POSTGRES=1`` (what ``make test`` sets after installing them).

Starlette's TestClient sends ``Host: testserver``: the tests trust that name besides the
studio's defaults (the live servers of tests/viewer and tests/browser use 127.0.0.1).
"""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("STUDIO_TRUSTED_HOSTS", '["localhost", "127.0.0.1", "::1", "testserver"]')

BACKENDS = ["sqlite", "postgresql"]


def _unavailable(reason: str):
    if os.environ.get("STUDIO_REQUIRE_POSTGRES") == "1":
        pytest.fail(
            f"PostgreSQL tests required (STUDIO_REQUIRE_POSTGRES=1) but {reason}", pytrace=False
        )
    pytest.skip(
        f"PostgreSQL tests skipped: {reason} (STUDIO_REQUIRE_POSTGRES=1 makes this an error)"
    )


@pytest.fixture(scope="session")
def postgres_cluster():
    """One throwaway PostgreSQL server for the session (skipped when it cannot run)."""
    from tests.support.postgres import PostgresCluster, driver_missing, server_bin

    reason = driver_missing()
    if reason is None and server_bin() is None:
        reason = "PostgreSQL's initdb/pg_ctl are not installed (scripts/ensure-postgres.sh)"
    if reason is not None:
        _unavailable(reason)
    cluster = PostgresCluster()
    try:
        cluster.start()
    except (RuntimeError, OSError) as exc:
        cluster.stop()
        _unavailable(f"the throwaway cluster did not start: {exc}")
    yield cluster
    cluster.stop()


def make_database_url(backend: str, request, directory) -> str:
    """A fresh database of ``backend`` (``sqlite``: a file in ``directory``)."""
    if backend == "sqlite":
        return f"sqlite:///{directory / 'studio.db'}"
    return request.getfixturevalue("postgres_cluster").new_database()


def _dropped_after(request, url: str):  # type: ignore[no-untyped-def]
    """Yield ``url``; a PostgreSQL database is dropped after its test (disk stays small)."""
    is_pg = url.startswith("postgresql")
    cluster = request.getfixturevalue("postgres_cluster") if is_pg else None
    yield url
    if cluster is not None:
        cluster.drop_database(url)


@pytest.fixture(params=BACKENDS)
def database_url(request, tmp_path):
    """A fresh, empty database of each back-end (SQLAlchemy URL)."""
    yield from _dropped_after(request, make_database_url(request.param, request, tmp_path))


@pytest.fixture(scope="module", params=BACKENDS)
def module_database_url(request, tmp_path_factory):
    """``database_url`` shared by the tests of one module."""
    url = make_database_url(request.param, request, tmp_path_factory.mktemp("db"))
    yield from _dropped_after(request, url)


@pytest.fixture
def postgres_url(request, postgres_cluster):
    """A fresh PostgreSQL database only (tests of what concerns PostgreSQL alone)."""
    yield from _dropped_after(request, postgres_cluster.new_database())
