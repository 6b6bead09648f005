"""The FastAPI application: API routers, pages, and the viewer's lifecycle."""

from __future__ import annotations

import contextlib
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles

from app import __version__
from app.api.docs import install_docs
from app.api.errors import install_error_handlers
from app.api.heavy import install_heavy_handlers, make_pool, stop_workers
from app.api.limits import BodySizeLimitMiddleware
from app.api.paths import STATIC_DIR
from app.api.routes import (
    control,
    designs,
    health,
    motion,
    optimize,
    pages,
    presets,
    rolling,
    sweeps,
    tracked,
    tracked_drives,
    tracked_fit,
    validation,
    viewer,
)
from app.api.security import EdgeGuard
from app.core.config import Settings, get_settings
from app.core.designs import DesignRepository
from app.core.tracked.warmup import warm_in_background

log = logging.getLogger(__name__)


def create_app(
    settings: Settings | None = None, repository: DesignRepository | None = None
) -> FastAPI:
    """The studio app. Designs live in ``repository`` if given, else where the settings say
    (``app.core.storage.open_repository``: the SQL database, migrated here, by default)."""
    settings = settings or get_settings()
    owns_repository = repository is None
    if repository is None:
        from app.core.storage import open_repository

        repository = open_repository(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        warm_in_background()  # the first Run must not wait for numba's compiler
        studio_viewer = None
        if settings.viewer_enabled:
            from app.viewer.server import StudioViewer

            studio_viewer = StudioViewer(settings=settings, designs=repository)
            studio_viewer.start()
            log.info("viewer running on internal port %d", studio_viewer.port)
        app.state.viewer = studio_viewer
        try:
            yield
        finally:
            # each release runs even when an earlier one fails: no child process outlives
            # the app, whatever the viewer or the store do on their way out
            with contextlib.ExitStack() as releases:
                releases.callback(stop_workers, app.state.heavy)
                own = getattr(app.state, "optimize_pool", None)  # optimisation jobs' pool
                if own is not None:
                    releases.callback(own.shutdown)
                jobs = getattr(app.state, "sweeps", None)
                if jobs is not None:
                    # cancels running sweeps; the rows computed so far are kept
                    releases.callback(jobs.close)
                close = getattr(repository, "close", None)
                if owns_repository and close is not None:
                    releases.callback(close)  # pooled connections; a later request reconnects
                if studio_viewer is not None:
                    releases.callback(studio_viewer.stop)

    app = FastAPI(
        title="Locomotion Studio",
        version=__version__,
        description="Design studio for a tracked in-pipe robot and rolling quadrupeds. "
        "SI units throughout (m, kg, s, N, N·m, rad).",
        lifespan=lifespan,
        # FastAPI's OpenTelemetry logs: their default provider counts as configured, which
        # wrapped every request in telemetry no exporter reads (a tenth of a cheap request's
        # time). Traces and metrics still follow a provider that is set up.
        telemetry={"logs": False},
        docs_url=None,  # served with local assets: app.api.docs
        redoc_url=None,
    )
    app.state.settings = settings
    app.state.designs = repository
    app.state.viewer = None
    app.state.heavy = make_pool(settings)
    app.add_middleware(
        BodySizeLimitMiddleware,
        max_bytes=settings.max_request_bytes,
        large_bytes=settings.large_body_bytes,
        max_large=settings.max_large_bodies,
    )
    app.add_middleware(EdgeGuard, settings=settings)  # added last: runs first
    install_error_handlers(app)
    install_heavy_handlers(app)
    install_docs(app)

    # A request is matched against the routers in this order, each router's routes in turn
    # (about 15 µs a router): the frequent ones first - health, the tracked analyses and
    # fit, the design store (its saves) - then the rest. No two routers share a path.
    for module in (
        health,
        tracked,
        tracked_fit,
        designs,
        presets,
        motion,
        tracked_drives,
        rolling,
        sweeps,
        optimize,
        control,
        validation,
    ):
        app.include_router(module.router, prefix="/api")
    app.include_router(validation.page_router)
    app.include_router(viewer.router)
    app.include_router(pages.router)
    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")
    return app
