"""Bearer-token access: when a server has a token, every request and every websocket needs it.

:class:`TokenGuard` checks the token first, before anything else sees the request (the body
limit, the routing, the handlers): without it, a request to any path, with any method, is
answered 401, so that neither a 404 nor a 405 tells a client without the token which routes
exist, and no body is read. A websocket handshake without it is refused with the same 401 (or
closed with 1008 before it is accepted, when the server cannot send an HTTP response there).
Nothing is left open: ``/health``, ``/openapi.json`` and ``/docs`` need the token too (a health
probe sends it: see the Dockerfile's and compose's health checks).

The header is ``Authorization: Bearer <token>``; the scheme is case-insensitive (RFC 7235),
the spaces around the token are ignored, and the token is compared in constant time
(:func:`token_matches`).
"""

from __future__ import annotations

import hmac
from typing import Final

from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Receive, Scope, Send

from contracts.error_body import body_of
from contracts.errors import Unauthorized

SCHEME: Final = "bearer"
UNAUTHORIZED_MESSAGE: Final = "this server needs 'Authorization: Bearer <token>'"
#: the websocket close code of a handshake refused before it could be answered in HTTP
POLICY_VIOLATION: Final = 1008


def token_matches(token: str | None, authorization: str | None) -> bool:
    """Whether an ``Authorization`` header carries ``token`` (anything does, when there is no
    token): the scheme ``Bearer`` in any case, the token compared in constant time."""
    if not token:
        return True
    if not authorization:
        return False
    scheme, _, given = authorization.strip().partition(" ")
    if scheme.lower() != SCHEME:
        return False
    return hmac.compare_digest(given.strip().encode(), token.encode())


def unauthorized() -> Unauthorized:
    """The 401 of a request without the server's token."""
    return Unauthorized(UNAUTHORIZED_MESSAGE)


def unauthorized_response() -> JSONResponse:
    """The 401 as an answer (a websocket's denial, or the guard's), ``WWW-Authenticate``
    naming the scheme."""
    return JSONResponse(
        body_of(unauthorized()), Unauthorized.status, headers={"WWW-Authenticate": "Bearer"}
    )


class TokenGuard:
    """ASGI middleware: HTTP requests and websocket handshakes without ``token`` are refused
    before they reach the app (module docstring). An app adds it only when it has a token
    (``oro serve``'s, and ``oro worker --listen``'s)."""

    def __init__(self, app: ASGIApp, token: str) -> None:
        self.app = app
        self.token = token

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        kind = scope["type"]
        if kind not in ("http", "websocket") or token_matches(self.token, _authorization(scope)):
            await self.app(scope, receive, send)
            return
        if kind == "http" or "websocket.http.response" in scope.get("extensions", {}):
            await unauthorized_response()(scope, receive, send)  # for a websocket: its denial
        else:
            close = {"code": POLICY_VIOLATION, "reason": UNAUTHORIZED_MESSAGE}
            await send({"type": "websocket.close", **close})


def _authorization(scope: Scope) -> str | None:
    for name, value in scope.get("headers", ()):
        if name == b"authorization":
            text: str = value.decode("latin-1")
            return text
    return None
