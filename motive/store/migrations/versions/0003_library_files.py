"""Schema version 3: the ``library_files`` table, the text of each loaded library file.

``motive export`` into a folder that does not hold a file yet starts from the
stored text, so the file's comments and entry order survive a round trip
through the database. A library upgraded from version 2 has no texts until
its files are loaded again; its export writes fresh files, as before.

Revision ID: 0003
Revises: 0002
"""

import sqlalchemy as sa
from alembic import op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table("library_files",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("path", sa.String(500), nullable=False, unique=True),
                    sa.Column("text", sa.Text(), nullable=False))
    op.execute(sa.text("UPDATE motive_meta SET value = '3' WHERE key = 'schema_version'"))


def downgrade() -> None:
    op.drop_table("library_files")
    op.execute(sa.text("UPDATE motive_meta SET value = '2' WHERE key = 'schema_version'"))
