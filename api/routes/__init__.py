"""The REST routers, one module per concern; :data:`ROUTERS` is what the app mounts.

:data:`HOT_ROUTES` are the lean routes (add, find) that :class:`~api.hot_paths.HotPaths`
answers ahead of FastAPI's routing; their routers are in :data:`ROUTERS` too, for the API
description (and for FastAPI to answer them where no ``HotPaths`` is installed).
"""

from __future__ import annotations

from fastapi import APIRouter

from api.lean import LeanRoute
from api.routes import (
    finds,
    graph,
    history,
    knowledge,
    model_state,
    models,
    queries,
    sparql,
    statements,
)

_HOT_ROUTERS: list[APIRouter] = [statements.hot_router, queries.hot_router]

#: the hot routes first: a request is matched against the routes in this order
ROUTERS: list[APIRouter] = [
    *_HOT_ROUTERS,
    models.router,
    statements.router,
    queries.router,
    finds.router,
    knowledge.router,
    history.router,
    model_state.router,
    sparql.router,
    graph.router,
]

HOT_ROUTES: list[LeanRoute] = [
    route for router in _HOT_ROUTERS for route in router.routes if isinstance(route, LeanRoute)
]
