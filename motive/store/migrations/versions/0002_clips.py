"""Schema version 2: the ``clips`` table of batch work (content hash, task, file, result or error).

Revision ID: 0002
Revises: 0001
"""

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table("clips",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("sha256", sa.String(64), nullable=False),
                    sa.Column("task", sa.String(32), nullable=False),
                    sa.Column("path", sa.Text(), nullable=False),
                    sa.Column("ok", sa.Boolean(), nullable=False),
                    sa.Column("result", sa.Text(), nullable=True),
                    sa.Column("error", sa.Text(), nullable=True),
                    sa.Column("seconds", sa.Float(), nullable=False),
                    sa.UniqueConstraint("sha256", "task", name="uq_clips_sha256_task"))
    op.execute(sa.text("UPDATE motive_meta SET value = '2' WHERE key = 'schema_version'"))


def downgrade() -> None:
    op.drop_table("clips")
    op.execute(sa.text("UPDATE motive_meta SET value = '1' WHERE key = 'schema_version'"))
