"""FastAPI dependencies: the read session, the controller, the settings."""
from __future__ import annotations

from collections.abc import Iterator

from fastapi import Request
from sqlalchemy.orm import Session

from ..controller import Controller
from ..db.engine import Database, session_scope


def get_db(request: Request) -> Database:
    return request.app.state.db


def get_session(request: Request) -> Iterator[Session]:
    """A read-only session per request (writes go through the controller)."""
    yield from session_scope(request.app.state.db.read_session)


def get_controller(request: Request) -> Controller:
    return request.app.state.controller
