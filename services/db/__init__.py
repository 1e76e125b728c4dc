"""Database: SQLAlchemy models, SQLite engines, Alembic migrations, read queries."""
