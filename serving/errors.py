"""The one place that maps errors to HTTP answers, for every server of the project: each error
is answered with the error body ``{"error", "message", "detail"}`` (:mod:`contracts.error_body`).

=====================================  ======================================================
error                                  status
=====================================  ======================================================
any :class:`~contracts.errors.OroError`  its ``status`` (:mod:`contracts.errors`: the class's,
                                       from its branch: 400, 401, 404, 409, 413, 415, 503...),
                                       ``WWW-Authenticate`` on a 401
a request that does not fit its schema 422 ``schema``, each problem's field
unknown path / method                  404 / 405 (``Allow``: every method the path takes,
                                       :func:`allowed`)
=====================================  ======================================================

An error of 500 or more is logged with the request's method and path.
"""

from __future__ import annotations

import logging
from typing import Any, Final

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from fastapi.routing import iter_route_contexts
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import Match
from starlette.types import Scope

from contracts.error_body import body, body_of, schema_body
from contracts.errors import OroError, Unauthorized

_log = logging.getLogger(__name__)

#: the order ``Allow`` lists methods in (any other after these, by name)
_METHOD_ORDER: Final = ("GET", "HEAD", "POST", "PUT", "PATCH", "DELETE")


def allowed(app: Any, scope: Scope) -> list[str]:
    """Every method the path of ``scope`` takes, over all of ``app``'s routes (Starlette's 405
    names only the first route whose path matches), with ``HEAD`` wherever ``GET`` is (the
    server answers it as ``GET``: :mod:`serving.head`)."""
    methods: set[str] = set()
    for route in iter_route_contexts(getattr(getattr(app, "router", None), "routes", ())):
        takes = getattr(route, "methods", None)
        if takes and route.matches({**scope, "type": "http"})[0] is not Match.NONE:
            methods |= set(takes)
    if "GET" in methods:
        methods.add("HEAD")
    rank = {method: index for index, method in enumerate(_METHOD_ORDER)}
    return sorted(methods, key=lambda method: (rank.get(method, len(rank)), method))


def response_of(error: OroError) -> JSONResponse:
    """The answer to ``error``: its body, with its status (module docstring)."""
    headers = {"WWW-Authenticate": "Bearer"} if error.status == Unauthorized.status else None
    return JSONResponse(body_of(error), error.status, headers=headers)


def install(app: FastAPI) -> None:
    """Answer every error ``app`` raises as the module docstring's table says."""

    @app.exception_handler(OroError)
    async def oro_error(request: Request, error: OroError) -> JSONResponse:
        if error.status >= 500:
            _log.error("%s %s: %s", request.method, request.url.path, error.message)
        return response_of(error)

    @app.exception_handler(RequestValidationError)
    async def schema_error(request: Request, error: RequestValidationError) -> JSONResponse:
        return JSONResponse(schema_body(error.errors()), 422)

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, error: StarletteHTTPException) -> JSONResponse:
        kind = {404: "not_found", 405: "method_not_allowed"}.get(error.status_code, "http")
        detail: dict[str, Any] = {"path": request.url.path}
        headers = dict(getattr(error, "headers", None) or {})
        message = str(error.detail)
        if error.status_code == 405:
            methods = allowed(request.app, request.scope)
            if methods:
                headers["Allow"] = ", ".join(methods)
                detail["allowed"] = methods
                message = (
                    f"the method {request.method} is not allowed on {request.url.path}: it takes "
                    + ", ".join(methods)
                )
        return JSONResponse(body(kind, message, detail), error.status_code, headers=headers or None)
