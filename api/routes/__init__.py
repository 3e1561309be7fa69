"""The REST routers, one module per concern; :data:`ROUTERS` is what the app mounts."""

from __future__ import annotations

from fastapi import APIRouter

from api.routes import graph, history, knowledge, models, queries, sparql, statements

ROUTERS: list[APIRouter] = [
    models.router,
    statements.router,
    queries.router,
    knowledge.router,
    history.router,
    sparql.router,
    graph.router,
]
