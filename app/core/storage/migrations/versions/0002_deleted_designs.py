"""deleted designs and their revisions (a delete can be undone)

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-21
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "deleted_designs",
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
        sa.Column("deleted", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_deleted_designs"),
    )
    op.create_index("ix_deleted_designs_deleted", "deleted_designs", ["deleted"])
    op.create_table(
        "deleted_design_revisions",
        sa.Column("design_id", sa.String(100), nullable=False),
        sa.Column("revision", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("schema_version", sa.Integer(), nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
        sa.Column("document", sa.Text(), nullable=False),
        sa.ForeignKeyConstraint(
            ["design_id"],
            ["deleted_designs.id"],
            name="fk_deleted_design_revisions_design_id_deleted_designs",
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("design_id", "revision", name="pk_deleted_design_revisions"),
    )


def downgrade() -> None:
    op.drop_table("deleted_design_revisions")
    op.drop_index("ix_deleted_designs_deleted", table_name="deleted_designs")
    op.drop_table("deleted_designs")
