"""missions.client: who submitted a mission (per-client limit on active missions)

Revision ID: 0002_mission_client
Revises: 0001
Create Date: 2026-12-14 16:00:00
"""
from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = '0002_mission_client'
down_revision: str | None = '0001'
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    # Nullable: missions stored before this revision have no client and count for none.
    with op.batch_alter_table('missions', schema=None) as batch_op:
        batch_op.add_column(sa.Column('client', sa.String(length=200), nullable=True))
        batch_op.create_index(batch_op.f('ix_missions_client'), ['client'], unique=False)


def downgrade() -> None:
    with op.batch_alter_table('missions', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_missions_client'))
        batch_op.drop_column('client')
