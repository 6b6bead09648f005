from __future__ import annotations

import pytest

from app.core.designs import InMemoryDesignRepository
from app.core.storage import SqlDesignRepository
from tests.conftest import BACKENDS, make_database_url


def sqlite_url(tmp_path) -> str:
    return f"sqlite:///{tmp_path / 'studio.db'}"


@pytest.fixture
def sql_repo(database_url):
    """The SQL store on each back-end (SQLite, PostgreSQL), on an empty database."""
    repo = SqlDesignRepository.open(database_url)
    yield repo
    repo.close()


@pytest.fixture(params=[*BACKENDS, "memory"])
def any_repo(request, tmp_path):
    """Both stores: they implement the same protocol with the same behaviour (the SQL one on
    each back-end)."""
    if request.param == "memory":
        yield InMemoryDesignRepository(max_revisions=5)
        return
    url = make_database_url(request.param, request, tmp_path)
    repo = SqlDesignRepository.open(url, max_revisions=5)
    yield repo
    repo.close()
