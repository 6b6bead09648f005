"""Persistent design storage: SQLAlchemy 2 (Core) on SQLite by default, migrations by alembic.

* :func:`open_repository` - the repository the settings ask for (``storage = sql``: the
  database at ``settings.resolved_database_url()``, migrated to the newest schema first;
  ``memory``: :class:`~app.core.designs.InMemoryDesignRepository`).
* :class:`SqlDesignRepository` - the :class:`~app.core.designs.DesignRepository` protocol on
  a database: each design's document as JSON plus indexed columns, a revision per save,
  compare-and-set updates in one transaction.
* :func:`migrate` - ``alembic upgrade head`` on a URL (also run by ``open_repository``).

The SQL is portable (SQLite and PostgreSQL): no SQLite-only statements outside the
connection set-up in :mod:`app.core.storage.engine`.
"""

from __future__ import annotations

from app.core.config import Settings
from app.core.designs import DesignRepository, InMemoryDesignRepository
from app.core.storage.engine import make_engine
from app.core.storage.migrate import migrate
from app.core.storage.repository import SqlDesignRepository


def open_repository(settings: Settings) -> DesignRepository:
    if settings.storage == "memory":
        return InMemoryDesignRepository(
            max_designs=settings.max_designs, max_revisions=settings.max_revisions
        )
    return SqlDesignRepository.open(
        settings.resolved_database_url(),
        max_designs=settings.max_designs,
        max_revisions=settings.max_revisions,
    )


__all__ = ["SqlDesignRepository", "make_engine", "migrate", "open_repository"]
