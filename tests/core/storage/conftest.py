from __future__ import annotations

import pytest

from app.core.designs import InMemoryDesignRepository
from app.core.storage import SqlDesignRepository


def sqlite_url(tmp_path) -> str:
    return f"sqlite:///{tmp_path / 'studio.db'}"


@pytest.fixture
def sql_repo(tmp_path):
    repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    yield repo
    repo.close()


@pytest.fixture(params=["sql", "memory"])
def any_repo(request, tmp_path):
    """Both stores: they implement the same protocol with the same behaviour."""
    if request.param == "memory":
        yield InMemoryDesignRepository(max_revisions=5)
        return
    repo = SqlDesignRepository.open(sqlite_url(tmp_path), max_revisions=5)
    yield repo
    repo.close()
