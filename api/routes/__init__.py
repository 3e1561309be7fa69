"""The REST routers, one module per concern; :data:`ROUTERS` is what the app mounts."""

from __future__ import annotations

from fastapi import APIRouter

from api.routes import graph, history, knowledge, models, queries, sparql, statements

#: the hot routes first: a request is matched against the routes in this order
ROUTERS: list[APIRouter] = [
    statements.hot_router,
    queries.hot_router,
    models.router,
    statements.router,
    queries.router,
    knowledge.router,
    history.router,
    sparql.router,
    graph.router,
]
