"""initial schema: missions, designs, design tasks, topology evaluations, fleets

Revision ID: 0001
Revises: 
Create Date: 2026-12-12 06:06:11.300902
"""
from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = '0001'
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table('designs',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('cache_key', sa.String(length=64), nullable=False),
    sa.Column('mass_limit_kg', sa.Float(), nullable=False),
    sa.Column('depth_m', sa.Float(), nullable=False),
    sa.Column('key_inputs', sa.JSON(), nullable=False),
    sa.Column('status', sa.String(length=20), nullable=False),
    sa.Column('error', sa.Text(), nullable=True),
    sa.Column('budget', sa.Integer(), nullable=False),
    sa.Column('topologies_done', sa.Integer(), nullable=False),
    sa.Column('best_rate_m2s', sa.Float(), nullable=True),
    sa.Column('submissions', sa.Integer(), nullable=False),
    sa.Column('worker_pid', sa.Integer(), nullable=True),
    sa.Column('worker_node', sa.String(length=100), nullable=True),
    sa.Column('topology_hash', sa.String(length=64), nullable=True),
    sa.Column('explanation', sa.Text(), nullable=True),
    sa.Column('survey_rate_m2s', sa.Float(), nullable=True),
    sa.Column('mass_kg', sa.Float(), nullable=True),
    sa.Column('graph', sa.JSON(), nullable=True),
    sa.Column('theta', sa.JSON(), nullable=True),
    sa.Column('metrics', sa.JSON(), nullable=True),
    sa.Column('candidate', sa.JSON(), nullable=True),
    sa.Column('design_json', sa.JSON(), nullable=True),
    sa.Column('mesh_stl', sa.LargeBinary(), nullable=True),
    sa.Column('mesh_glb', sa.LargeBinary(), nullable=True),
    sa.Column('image_png', sa.LargeBinary(), nullable=True),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.Column('started_at', sa.DateTime(), nullable=True),
    sa.Column('finished_at', sa.DateTime(), nullable=True),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_designs')),
    sa.UniqueConstraint('cache_key', name=op.f('uq_designs_cache_key'))
    )
    with op.batch_alter_table('designs', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_designs_depth_m'), ['depth_m'], unique=False)
        batch_op.create_index(batch_op.f('ix_designs_mass_limit_kg'), ['mass_limit_kg'], unique=False)
        batch_op.create_index(batch_op.f('ix_designs_status'), ['status'], unique=False)
        batch_op.create_index(batch_op.f('ix_designs_survey_rate_m2s'), ['survey_rate_m2s'], unique=False)

    op.create_table('missions',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('name', sa.String(length=200), nullable=False),
    sa.Column('spec', sa.JSON(), nullable=False),
    sa.Column('spec_hash', sa.String(length=64), nullable=False),
    sa.Column('idempotency_key', sa.String(length=200), nullable=True),
    sa.Column('state', sa.String(length=20), nullable=False),
    sa.Column('reason', sa.Text(), nullable=True),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.Column('updated_at', sa.DateTime(), nullable=False),
    sa.Column('started_at', sa.DateTime(), nullable=True),
    sa.Column('finished_at', sa.DateTime(), nullable=True),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_missions')),
    sa.UniqueConstraint('idempotency_key', name=op.f('uq_missions_idempotency_key'))
    )
    with op.batch_alter_table('missions', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_missions_spec_hash'), ['spec_hash'], unique=False)
        batch_op.create_index(batch_op.f('ix_missions_state'), ['state'], unique=False)

    op.create_table('design_tasks',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('mission_id', sa.Integer(), nullable=False),
    sa.Column('design_id', sa.Integer(), nullable=True),
    sa.Column('kind', sa.String(length=20), nullable=False),
    sa.Column('mass_limit_kg', sa.Float(), nullable=False),
    sa.Column('depth_m', sa.Float(), nullable=False),
    sa.Column('vehicle_count', sa.Integer(), nullable=True),
    sa.Column('cached', sa.Boolean(), nullable=False),
    sa.ForeignKeyConstraint(['design_id'], ['designs.id'], name=op.f('fk_design_tasks_design_id_designs')),
    sa.ForeignKeyConstraint(['mission_id'], ['missions.id'], name=op.f('fk_design_tasks_mission_id_missions'), ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_design_tasks')),
    sa.UniqueConstraint('mission_id', 'kind', 'mass_limit_kg', 'depth_m', name=op.f('uq_design_tasks_mission_id_kind_mass_limit_kg_depth_m'))
    )
    with op.batch_alter_table('design_tasks', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_design_tasks_design_id'), ['design_id'], unique=False)
        batch_op.create_index(batch_op.f('ix_design_tasks_mission_id'), ['mission_id'], unique=False)

    op.create_table('fleets',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('mission_id', sa.Integer(), nullable=False),
    sa.Column('mission_time_s', sa.Float(), nullable=False),
    sa.Column('mission_time_days', sa.Float(), nullable=False),
    sa.Column('counts', sa.JSON(), nullable=False),
    sa.Column('sorties', sa.JSON(), nullable=False),
    sa.Column('schedule', sa.JSON(), nullable=False),
    sa.Column('solution', sa.JSON(), nullable=False),
    sa.Column('candidates', sa.JSON(), nullable=False),
    sa.Column('homogeneous', sa.JSON(), nullable=False),
    sa.Column('excluded', sa.JSON(), nullable=False),
    sa.Column('solver_s', sa.Float(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['mission_id'], ['missions.id'], name=op.f('fk_fleets_mission_id_missions'), ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_fleets')),
    sa.UniqueConstraint('mission_id', name=op.f('uq_fleets_mission_id'))
    )
    op.create_table('topology_evaluations',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('design_id', sa.Integer(), nullable=False),
    sa.Column('index', sa.Integer(), nullable=False),
    sa.Column('topology_hash', sa.String(length=64), nullable=False),
    sa.Column('explanation', sa.Text(), nullable=False),
    sa.Column('feasible', sa.Boolean(), nullable=False),
    sa.Column('survey_rate_m2s', sa.Float(), nullable=True),
    sa.Column('objective', sa.Float(), nullable=True),
    sa.Column('max_violation', sa.Float(), nullable=True),
    sa.Column('iterations', sa.Integer(), nullable=False),
    sa.Column('nlopt_code', sa.Integer(), nullable=True),
    sa.Column('wall_s', sa.Float(), nullable=False),
    sa.Column('reason', sa.Text(), nullable=True),
    sa.Column('best_so_far_m2s', sa.Float(), nullable=True),
    sa.Column('new_best', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(), nullable=False),
    sa.ForeignKeyConstraint(['design_id'], ['designs.id'], name=op.f('fk_topology_evaluations_design_id_designs'), ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_topology_evaluations')),
    sa.UniqueConstraint('design_id', 'index', name=op.f('uq_topology_evaluations_design_id_index'))
    )
    with op.batch_alter_table('topology_evaluations', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_topology_evaluations_design_id'), ['design_id'], unique=False)



def downgrade() -> None:
    with op.batch_alter_table('topology_evaluations', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_topology_evaluations_design_id'))

    op.drop_table('topology_evaluations')
    op.drop_table('fleets')
    with op.batch_alter_table('design_tasks', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_design_tasks_mission_id'))
        batch_op.drop_index(batch_op.f('ix_design_tasks_design_id'))

    op.drop_table('design_tasks')
    with op.batch_alter_table('missions', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_missions_state'))
        batch_op.drop_index(batch_op.f('ix_missions_spec_hash'))

    op.drop_table('missions')
    with op.batch_alter_table('designs', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_designs_survey_rate_m2s'))
        batch_op.drop_index(batch_op.f('ix_designs_status'))
        batch_op.drop_index(batch_op.f('ix_designs_mass_limit_kg'))
        batch_op.drop_index(batch_op.f('ix_designs_depth_m'))

    op.drop_table('designs')
