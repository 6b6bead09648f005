"""The tables (SQLAlchemy Core). Changing them needs a migration in ``migrations/versions``;
``tests/core/storage`` checks that the migrations build exactly these tables."""

from __future__ import annotations

import sqlalchemy as sa

metadata = sa.MetaData(
    naming_convention={
        "ix": "ix_%(column_0_label)s",
        "uq": "uq_%(table_name)s_%(column_0_name)s",
        "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
        "pk": "pk_%(table_name)s",
    }
)


def _design_columns() -> list[sa.Column]:
    """A design's row: the live table's and the deleted one's (a delete moves it over)."""
    return [
        sa.Column("id", sa.String(100), primary_key=True),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("search_name", sa.String(800), nullable=False),  # name.casefold(), for search
        sa.Column("family", sa.String(32), nullable=False),
        sa.Column("revision", sa.Integer, nullable=False),
        sa.Column("schema_version", sa.Integer, nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated", sa.DateTime(timezone=True), nullable=False),
        sa.Column("forked_from", sa.String(100), nullable=True),
        sa.Column("document", sa.Text, nullable=False),
    ]


def _revision_columns(designs_table: str) -> list[sa.Column]:
    """A revision's row, keyed by its design in ``designs_table``."""
    return [
        sa.Column(
            "design_id",
            sa.String(100),
            sa.ForeignKey(f"{designs_table}.id", ondelete="CASCADE"),
            primary_key=True,
        ),
        sa.Column("revision", sa.Integer, primary_key=True),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("schema_version", sa.Integer, nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.Column("document", sa.Text, nullable=False),
    ]


designs = sa.Table(
    "designs",
    metadata,
    *_design_columns(),
    sa.Index("ix_designs_search_name", "search_name"),
    sa.Index("ix_designs_family", "family"),
    sa.Index("ix_designs_updated", "updated"),
)

revisions = sa.Table("design_revisions", metadata, *_revision_columns("designs"))

# Deleted designs, kept so that a delete can be undone (``undelete``): the design's row and
# all its revisions, moved here by ``delete`` in one transaction and back by ``undelete``.
deleted_designs = sa.Table(
    "deleted_designs",
    metadata,
    *_design_columns(),
    sa.Column("deleted", sa.DateTime(timezone=True), nullable=False),
    sa.Index("ix_deleted_designs_deleted", "deleted"),
)

deleted_revisions = sa.Table(
    "deleted_design_revisions", metadata, *_revision_columns("deleted_designs")
)
