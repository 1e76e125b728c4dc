"""Alembic environment and versions of the auvfleet schema (see services/db/migrate.py)."""
