"""The app factory: ``create_app(settings)`` builds the FastAPI application.

The knowledge base, the query runner and the expiry timer live in the app's lifespan (no
import-time singletons). Tests pass a ready :class:`KnowledgeBase` to share it with the test.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import AsyncIterator
from typing import Any

from fastapi import FastAPI

from api import activity, docs, viewer
from api.auth import require_token
from api.expiry import ExpiryTimer
from api.hot_paths import HotApp
from api.oro_socket.server import OroSocketServer, refusal
from api.oro_socket.session import Services
from api.query_process import QueryProcesses
from api.responses import app_wide
from api.revision_feed import router as revisions_router
from api.routes import HOT_ROUTES, ROUTERS
from api.runner import QueryRunner
from api.settings import ServerSettings
from api.websockets import EventHub
from api.websockets import router as events_router
from oro_server.kb import KnowledgeBase
from serving import errors
from serving.auth import TokenGuard
from serving.body_limit import BodyLimit
from serving.head import HeadAsGet
from serving.responses import Responses, describe_json_bodies


def create_app(
    settings: ServerSettings | None = None,
    kb: KnowledgeBase | None = None,
    *,
    free_oro_port: bool = False,
) -> FastAPI:
    """The app; its lifespan also serves the ORO socket (:mod:`api.oro_socket`) on
    ``settings.oro_port`` unless it is 0, or, with ``free_oro_port``, on a free loopback port
    (what tests use: ``app.state.oro_socket.port`` says which)."""
    settings = settings or ServerSettings()

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        owned = kb is None
        base = kb if kb is not None else KnowledgeBase(settings.core())
        runner = QueryRunner(settings.query_workers, settings.query_timeout_s)
        processes = QueryProcesses(base.quiescent, settings.process_limits())
        hub = EventHub(base, asyncio.get_running_loop(), settings)
        app.state.kb = base
        app.state.runner = runner
        app.state.processes = processes
        app.state.hub = hub
        expiry = ExpiryTimer(base, asyncio.get_running_loop())
        geometry = None
        try:
            async with _oro_socket(app, base, processes, free_oro_port):
                if settings.scenario is not None:
                    from api.geometry import EmbeddedGeometry  # noqa: PLC0415 - with a scene

                    geometry = app.state.geometry = await EmbeddedGeometry.start(settings, base)
                yield
        finally:
            if geometry is not None:
                geometry.close()
            expiry.close()
            hub.close()
            runner.close()
            processes.close()
            if owned:
                base.close()

    protected = bool(settings.token)
    app = HotApp(
        title="oro-shoes knowledge server",
        summary="One RDF model per agent, OWL-RL inference, beliefs, events.",
        version="0.1.0",
        lifespan=lifespan,
        # the description and its pages are api.docs' (their assets served here, no CDN)
        openapi_url=None,
        docs_url=None,
        redoc_url=None,
    )
    app.state.settings = settings
    errors.install(app)
    # the last added runs first: HEAD as GET, the token (before anything reads the request or
    # tells which routes exist), the body limit, then FastAPI's routing; the hot routes are
    # answered ahead of FastAPI's own layers, through these same ones (api.hot_paths)
    app.answer_first(HOT_ROUTES)
    app.add_middleware(
        BodyLimit, max_bytes=settings.max_body_bytes, max_json_depth=settings.max_json_depth
    )
    if settings.token:
        app.add_middleware(TokenGuard, token=settings.token, open_prefixes=[viewer.PATH])
    app.add_middleware(HeadAsGet)
    # without a token there is nothing to check: no per-request dependency at all
    guard = [require_token] if protected else []
    docs.install(app, guard)
    described = app_wide(protected)  # 414, and 401 with a token, on every route
    for router in ROUTERS:
        describe_json_bodies(router.routes)  # the body limit's 415
        app.include_router(router, dependencies=guard, responses=described)
    _sockets_and_viewer(app, guard, described)
    if settings.scenario is not None:  # the embedded geometry worker's live frames
        from api.geometry import router as geometry_router  # noqa: PLC0415 - only with a scene

        live_routes = geometry_router(settings, guard)
        describe_json_bodies(live_routes.routes)
        app.include_router(live_routes, prefix="/geometry", responses=described)
    return app


def _sockets_and_viewer(app: FastAPI, guard: list[Any], described: Responses) -> None:
    """The websockets (``/events``, ``/revisions``: each checks the token itself), the
    viewer's static page at ``/viewer`` (open: it asks for the token), and the activity log
    (:mod:`api.activity`: what the robot's programs say and do, which the viewer shows)."""
    app.include_router(events_router)
    app.include_router(revisions_router)
    viewer.install(app)
    activity.install(app, guard, described)


@contextlib.asynccontextmanager
async def _oro_socket(
    app: FastAPI, kb: KnowledgeBase, processes: QueryProcesses, free_port: bool
) -> AsyncIterator[None]:
    """The ORO socket on the running loop, as ``app.state.oro_socket``, while held: on a free
    loopback port with ``free_port``, else on ``oro_port`` unless it is 0 or :func:`refusal`
    forbids it (beside a token: ``oro serve`` says so, and refuses an unsafe host before it
    starts)."""
    settings: ServerSettings = app.state.settings
    services = Services(kb, settings, asyncio.get_running_loop(), processes)
    server = None
    if free_port:
        server = await OroSocketServer.start(services, "127.0.0.1", 0)
    elif settings.oro_port and refusal(settings) is None:
        server = await OroSocketServer.start(services, settings.oro_host, settings.oro_port)
    app.state.oro_socket = server
    try:
        yield
    finally:
        if server is not None:
            await server.close()
