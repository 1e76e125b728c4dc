"""The FastAPI application: `create_app(settings)`; `uvicorn services.api.app:create_app --factory`.

Start-up: `alembic upgrade head`, connect to Ray, start the controller (which
resumes missions left running). HTML pages (issue 7) plug in as `services.web.router`.
"""
from __future__ import annotations

import importlib
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI
from starlette.concurrency import run_in_threadpool

from ..controller import Controller
from ..db.engine import open_database
from ..db.migrate import upgrade
from ..ray_runtime import shutdown_ray
from ..settings import Settings
from . import designs, health, missions
from .errors import BodySizeLimit, install_error_handlers

log = logging.getLogger("auvfleet.api")


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        db = open_database(settings.database_url, settings.db_busy_timeout_ms)
        await run_in_threadpool(upgrade, db)
        controller = Controller(db, settings)
        # In the event-loop thread, not a pool thread: a local Ray instance's processes
        # die with the thread that started them (parent-death signal), and idle pool
        # threads exit after a while.
        controller.start()
        app.state.db, app.state.controller, app.state.settings = db, controller, settings
        log.info("auvfleet API ready: db %s, %d Ray CPUs", db.url, controller.parallelism)
        try:
            yield
        finally:
            controller.stop()
            shutdown_ray(settings)
            db.dispose()

    app = FastAPI(
        title="auvfleet",
        version="1",
        summary="Batch service: AUV design library and fleet optimisation",
        lifespan=lifespan,
    )
    install_error_handlers(app)
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    app.include_router(health.router)
    app.include_router(missions.router)
    app.include_router(designs.router)
    web = _optional_web_router()
    if web is not None:
        app.include_router(web)
    return app


def _optional_web_router():  # noqa: ANN202
    """`services.web.router` (server-rendered HTML pages), if that package exists."""
    try:
        module = importlib.import_module("services.web")
    except ModuleNotFoundError as exc:
        if exc.name in ("services.web",):
            return None
        raise
    return getattr(module, "router", None)
