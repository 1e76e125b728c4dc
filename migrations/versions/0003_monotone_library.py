"""Monotone library: refine-stage design rows, search leaders, a task's search design

Revision ID: 0003_monotone_library
Revises: 0002_mission_client
Create Date: 2026-12-16 18:40:00
"""
from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = '0003_monotone_library'
down_revision: str | None = '0002_mission_client'
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    # Rows stored before this revision are searches ("search"), with no leaders; their tasks
    # have no refine stage (search_design_id NULL: design_id is the search itself).
    with op.batch_alter_table('designs', schema=None) as batch_op:
        batch_op.add_column(sa.Column('stage', sa.String(length=10), nullable=False, server_default='search'))
        batch_op.add_column(sa.Column('base_id', sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column('leaders', sa.JSON(), nullable=True))
        batch_op.create_index(batch_op.f('ix_designs_stage'), ['stage'], unique=False)
        batch_op.create_foreign_key(batch_op.f('fk_designs_base_id_designs'), 'designs', ['base_id'], ['id'])
    with op.batch_alter_table('design_tasks', schema=None) as batch_op:
        batch_op.add_column(sa.Column('search_design_id', sa.Integer(), nullable=True))
        batch_op.create_index(batch_op.f('ix_design_tasks_search_design_id'), ['search_design_id'], unique=False)
        batch_op.create_foreign_key(batch_op.f('fk_design_tasks_search_design_id_designs'), 'designs',
                                    ['search_design_id'], ['id'])


def downgrade() -> None:
    with op.batch_alter_table('design_tasks', schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f('fk_design_tasks_search_design_id_designs'), type_='foreignkey')
        batch_op.drop_index(batch_op.f('ix_design_tasks_search_design_id'))
        batch_op.drop_column('search_design_id')
    with op.batch_alter_table('designs', schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f('fk_designs_base_id_designs'), type_='foreignkey')
        batch_op.drop_index(batch_op.f('ix_designs_stage'))
        batch_op.drop_column('leaders')
        batch_op.drop_column('base_id')
        batch_op.drop_column('stage')
