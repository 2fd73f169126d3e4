"""Base revision: the library layout of schema version 1 (bodies, poses, movements, steps, classes).

Revision ID: 0001
Revises: (none)
"""

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    meta = op.create_table("motive_meta", sa.Column("key", sa.String(64), primary_key=True), sa.Column("value", sa.Text(), nullable=False))
    op.create_table("bodies",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("name", sa.String(200), nullable=False, unique=True),
                    sa.Column("description", sa.Text(), nullable=False),
                    sa.Column("source", sa.String(500), nullable=False),
                    sa.Column("data", sa.Text(), nullable=False))
    op.create_table("poses",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("name", sa.String(200), nullable=False, unique=True),
                    sa.Column("description", sa.Text(), nullable=False),
                    sa.Column("body", sa.String(200), nullable=True),
                    sa.Column("source", sa.String(500), nullable=False),
                    sa.Column("data", sa.Text(), nullable=False))
    op.create_table("movements",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("name", sa.String(200), nullable=False, unique=True),
                    sa.Column("simple", sa.Boolean(), nullable=False),
                    sa.Column("is_open", sa.Boolean(), nullable=False),
                    sa.Column("description", sa.Text(), nullable=False),
                    sa.Column("pose", sa.String(200), nullable=True),
                    sa.Column("body", sa.String(200), nullable=True),
                    sa.Column("joints_key", sa.String(1000), nullable=False),
                    sa.Column("joint_count", sa.Integer(), nullable=False),
                    sa.Column("step_count", sa.Integer(), nullable=False),
                    sa.Column("source", sa.String(500), nullable=False),
                    sa.Column("data", sa.Text(), nullable=False))
    op.create_index("ix_movements_is_open", "movements", ["is_open"])
    op.create_index("ix_movements_shape", "movements", ["simple", "joints_key", "step_count"])
    op.create_table("movement_steps",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("movement_id", sa.Integer(), sa.ForeignKey("movements.id", ondelete="CASCADE"), nullable=False),
                    sa.Column("joint", sa.String(200), nullable=False),
                    sa.Column("idx", sa.Integer(), nullable=False),
                    *[sa.Column(f"{a}_{b}", sa.Float(), nullable=False) for a in ("angle", "duration", "delay") for b in ("lo", "hi")],
                    *[sa.Column(f"axis_{c}", sa.Float(), nullable=True) for c in "xyz"])
    op.create_index("ix_steps_bounds", "movement_steps",
                    ["movement_id", "joint", "idx", "angle_lo", "angle_hi", "duration_lo", "duration_hi", "delay_lo", "delay_hi"])
    op.create_table("classes",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("name", sa.String(200), nullable=False, unique=True),
                    sa.Column("description", sa.Text(), nullable=False),
                    sa.Column("symbol", sa.String(200), nullable=True),
                    sa.Column("adverb", sa.String(200), nullable=True),
                    sa.Column("source", sa.String(500), nullable=False),
                    sa.Column("data", sa.Text(), nullable=False))
    op.create_table("class_exemplars",
                    sa.Column("id", sa.Integer(), primary_key=True),
                    sa.Column("class_id", sa.Integer(), sa.ForeignKey("classes.id", ondelete="CASCADE"), nullable=False),
                    sa.Column("movement", sa.String(200), nullable=False),
                    sa.Column("position", sa.Integer(), nullable=False))
    op.create_index("ix_class_exemplars_class_id", "class_exemplars", ["class_id"])
    op.create_index("ix_class_exemplars_movement", "class_exemplars", ["movement"])
    op.bulk_insert(meta, [{"key": "schema_version", "value": "1"}])


def downgrade() -> None:
    for t in ("class_exemplars", "classes", "movement_steps", "movements", "poses", "bodies", "motive_meta"):
        op.drop_table(t)
