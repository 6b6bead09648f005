"""designs and their revisions

Revision ID: 0001
Revises:
Create Date: 2026-01-01
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "designs",
        sa.Column("id", sa.String(100), nullable=False),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("search_name", sa.String(800), nullable=False),
        sa.Column("family", sa.String(32), nullable=False),
        sa.Column("revision", sa.Integer(), nullable=False),
        sa.Column("schema_version", sa.Integer(), nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated", sa.DateTime(timezone=True), nullable=False),
        sa.Column("forked_from", sa.String(100), nullable=True),
        sa.Column("document", sa.Text(), nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_designs"),
    )
    op.create_index("ix_designs_search_name", "designs", ["search_name"])
    op.create_index("ix_designs_family", "designs", ["family"])
    op.create_index("ix_designs_updated", "designs", ["updated"])
    op.create_table(
        "design_revisions",
        sa.Column("design_id", sa.String(100), nullable=False),
        sa.Column("revision", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("schema_version", sa.Integer(), nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.Column("document", sa.Text(), nullable=False),
        sa.ForeignKeyConstraint(
            ["design_id"],
            ["designs.id"],
            name="fk_design_revisions_design_id_designs",
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("design_id", "revision", name="pk_design_revisions"),
    )


def downgrade() -> None:
    op.drop_table("design_revisions")
    op.drop_index("ix_designs_updated", table_name="designs")
    op.drop_index("ix_designs_family", table_name="designs")
    op.drop_index("ix_designs_search_name", table_name="designs")
    op.drop_table("designs")
