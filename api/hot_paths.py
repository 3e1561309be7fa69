"""The hot routes answered before FastAPI's routing and its own middleware layers.

FastAPI finds a route by asking every mounted router in turn (twice over: once to match, once to
handle), and wraps each request in its exception, telemetry and exit-stack layers: on the add and
find routes that costs about as much as a find itself. :class:`HotPaths` matches the lean routes
(:class:`~api.lean.LeanRoute`) first, by their own path patterns and methods, and runs their
handler directly; any other request goes on to FastAPI unchanged (so a wrong method on a hot
path is still FastAPI's 405).

What a hot route answers is what it answers through FastAPI: the same handler (which checks the
token), the same exception handlers (the app's own, looked up as Starlette looks them up), and
an error no handler takes goes on up to the server-error layer (a 500). As a middleware, the app
mounts it inside :class:`~serving.body_limit.BodyLimit`, so the body limit holds as for any
route. :class:`HotApp` goes further: a FastAPI app that answers a request for a hot route ahead
of its whole stack, through its own middleware (the token guard, the body limit: the app's
``user_middleware``, in their order) and Starlette's server-error layer, and hands every other
request to FastAPI. The routes' routers must be mounted at the root (no prefix): their paths are
matched as they are written.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Coroutine, Iterable, Mapping
from typing import Any

from fastapi import FastAPI
from starlette.exceptions import HTTPException
from starlette.middleware.errors import ServerErrorMiddleware
from starlette.requests import Request
from starlette.responses import Response
from starlette.types import ASGIApp, Receive, Scope, Send

from api.lean import LeanRoute
from serving.body_limit import route_path

Handler = Callable[[Request], Coroutine[Any, Any, Response]]
#: the scope's key for the hot route :class:`HotApp` matched (so that it is matched once)
_MATCHED = "oro.hot_route"
ErrorHandler = Callable[[Request, Exception], Any]


class _HotRoute:
    __slots__ = ("handler", "methods", "route")

    def __init__(self, route: LeanRoute) -> None:
        self.route = route
        self.methods = frozenset(route.methods or ())
        self.handler: Handler = route.lean_handler()


class HotPaths:
    """ASGI middleware: requests for ``routes`` answered by their lean handler (module doc)."""

    def __init__(
        self,
        app: ASGIApp,
        routes: Iterable[LeanRoute],
        exception_handlers: Mapping[Any, Callable[..., Any]],
    ) -> None:
        self.app = app
        self._routes = [_HotRoute(route) for route in routes]
        self._methods = frozenset(m for hot in self._routes for m in hot.methods)
        #: the app's own (its dict: handlers installed later are seen too)
        self._exception_handlers = exception_handlers

    def match(self, scope: Scope) -> tuple[_HotRoute, dict[str, str]] | None:
        """The hot route the HTTP request of ``scope`` is for, and its path's parameters."""
        method = scope["method"]
        if method not in self._methods:
            return None
        path = route_path(scope)
        for hot in self._routes:
            if method in hot.methods:
                found = hot.route.path_regex.match(path)
                if found is not None:
                    return hot, found.groupdict()
        return None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            matched: tuple[_HotRoute, dict[str, str]] | None = scope.pop(_MATCHED, None)
            if matched is None:
                matched = self.match(scope)
            if matched is not None:
                hot, params = matched
                await self._answer(hot, params, scope, receive, send)
                return
        await self.app(scope, receive, send)

    async def _answer(
        self, hot: _HotRoute, params: dict[str, str], scope: Scope, receive: Receive, send: Send
    ) -> None:
        convertors = hot.route.param_convertors
        scope["path_params"] = {name: convertors[name].convert(v) for name, v in params.items()}
        scope["route"] = hot.route
        scope["endpoint"] = hot.route.endpoint
        request = Request(scope, receive, send)
        try:
            response = await hot.handler(request)
        except Exception as error:
            handler = self._handler_for(error)
            if handler is None:
                raise  # to the server-error layer, as from any route
            answer = handler(request, error)
            response = await answer if inspect.isawaitable(answer) else answer
        await response(scope, receive, send)

    def _handler_for(self, error: Exception) -> ErrorHandler | None:
        """The app's handler for ``error``, found as Starlette finds it: by status for an
        ``HTTPException``, then by the error's classes, most specific first. A handler for
        ``Exception`` (or 500) is the server-error layer's: it is left to that layer."""
        handlers = self._exception_handlers
        if isinstance(error, HTTPException) and error.status_code in handlers:
            found: ErrorHandler = handlers[error.status_code]
            return found
        for cls in type(error).__mro__:
            if cls is Exception:
                break
            if cls in handlers:
                by_class: ErrorHandler = handlers[cls]
                return by_class
        return None


class HotApp(FastAPI):
    """A FastAPI app whose hot routes (given to :meth:`answer_first`) are answered ahead of
    its own middleware stack, through its user middleware and the server-error layer only
    (module doc). Until then, or without hot routes, it is FastAPI as it is."""

    _hot_paths: HotPaths | None = None
    _hot_stack: ASGIApp | None = None

    def answer_first(self, routes: Iterable[LeanRoute]) -> None:
        """Answer requests for ``routes`` ahead of FastAPI's own layers (call once the app's
        exception handlers are installed; its middleware is read at the first such request)."""
        self._hot_paths = HotPaths(super().__call__, routes, self.exception_handlers)
        self._hot_stack = None

    def _build_hot_stack(self, hot_paths: HotPaths) -> ASGIApp:
        """The hot routes' stack: the server-error layer as FastAPI builds it (the app's
        handler for 500 or ``Exception``, if any), the user middleware, then the routes."""
        error_handler = None
        for key, value in self.exception_handlers.items():
            if key in (500, Exception):
                error_handler = value
        app: ASGIApp = hot_paths
        for cls, args, kwargs in reversed(self.user_middleware):
            app = cls(app, *args, **kwargs)
        return ServerErrorMiddleware(app, handler=error_handler, debug=self.debug)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        hot_paths = self._hot_paths
        if hot_paths is not None and scope["type"] == "http":
            if self.root_path:
                scope["root_path"] = self.root_path
            matched = hot_paths.match(scope)
            if matched is not None:
                scope["app"] = self
                scope[_MATCHED] = matched
                stack = self._hot_stack
                if stack is None:
                    stack = self._hot_stack = self._build_hot_stack(hot_paths)
                await stack(scope, receive, send)
                return
        await super().__call__(scope, receive, send)
