"""The hot routes answered before FastAPI's routing: an ASGI middleware, inside the body limit.

FastAPI finds a route by asking every mounted router in turn (twice over: once to match, once to
handle), and wraps each request in its exception and exit-stack layers: on the add and find
routes that costs about as much as a find itself. :class:`HotPaths` matches the lean routes
(:class:`~api.lean.LeanRoute`) first, by their own path patterns and methods, and runs their
handler directly; any other request goes on to FastAPI unchanged (so a wrong method on a hot
path is still FastAPI's 405).

What a hot route answers is what it answers through FastAPI: the same handler (which checks the
token), the same exception handlers (the app's own, looked up as Starlette looks them up), and
an error no handler takes goes on up to the server-error layer (a 500). The app mounts it inside
:class:`~serving.body_limit.BodyLimit`, so the body limit holds as for any route. The routes'
routers must be mounted at the root (no prefix): their paths are matched as they are written.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Coroutine, Iterable, Mapping
from typing import Any

from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import Response
from starlette.types import ASGIApp, Receive, Scope, Send

from api.lean import LeanRoute
from serving.body_limit import route_path

Handler = Callable[[Request], Coroutine[Any, Any, Response]]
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
        #: the app's own (its dict: handlers installed later are seen too)
        self._exception_handlers = exception_handlers

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            path = route_path(scope)
            for hot in self._routes:
                match = hot.route.path_regex.match(path)
                if match is not None and scope["method"] in hot.methods:
                    await self._answer(hot, match.groupdict(), scope, receive, send)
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
