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
(:func:`token_matches`). A browser cannot set that header on a websocket: a handshake without
it may offer the subprotocol ``oro.bearer.<token in unpadded base64url>`` instead
(:func:`subprotocol_authorization`), which the endpoint then accepts. A guard may leave a few
path prefixes open to ``GET`` and ``HEAD`` (``open_prefixes``: the knowledge server's viewer
page, the same static files for every server, which then asks for the token).
"""

from __future__ import annotations

import base64
import binascii
import hmac
from collections.abc import Sequence
from typing import Final

from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Receive, Scope, Send

from contracts.error_body import body_of
from contracts.errors import Unauthorized

SCHEME: Final = "bearer"
UNAUTHORIZED_MESSAGE: Final = "this server needs 'Authorization: Bearer <token>'"
#: the prefix of the websocket subprotocol that carries the token (browsers set no header)
BEARER_SUBPROTOCOL: Final = "oro.bearer."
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

    def __init__(self, app: ASGIApp, token: str, open_prefixes: Sequence[str] = ()) -> None:
        self.app = app
        self.token = token
        self.open_prefixes = tuple(open_prefixes)

    def _open(self, scope: Scope) -> bool:
        if scope["type"] != "http" or scope.get("method") not in ("GET", "HEAD"):
            return False
        path: str = scope.get("path", "")
        return any(path == p or path.startswith(p + "/") for p in self.open_prefixes)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        kind = scope["type"]
        if (
            kind not in ("http", "websocket")
            or self._open(scope)
            or token_matches(self.token, _authorization(scope))
        ):
            await self.app(scope, receive, send)
            return
        if kind == "http" or "websocket.http.response" in scope.get("extensions", {}):
            await unauthorized_response()(scope, receive, send)  # for a websocket: its denial
        else:
            close = {"code": POLICY_VIOLATION, "reason": UNAUTHORIZED_MESSAGE}
            await send({"type": "websocket.close", **close})


def offered_bearer(protocols: str | None) -> str | None:
    """The bearer subprotocol (``oro.bearer.…``) among a ``Sec-WebSocket-Protocol`` header's
    comma-separated ``protocols``, if one is offered."""
    for offered in (protocols or "").split(","):
        if offered.strip().startswith(BEARER_SUBPROTOCOL):
            return offered.strip()
    return None


def subprotocol_authorization(protocols: str | None) -> str | None:
    """``Bearer <token>`` from the bearer subprotocol offered in ``protocols`` (``None``: none
    offered, or not base64url)."""
    offered = offered_bearer(protocols)
    if offered is None:
        return None
    encoded = offered[len(BEARER_SUBPROTOCOL) :]
    try:
        token = base64.urlsafe_b64decode(encoded + "=" * (-len(encoded) % 4)).decode()
    except (binascii.Error, UnicodeDecodeError):
        return None
    return f"Bearer {token}"


def _authorization(scope: Scope) -> str | None:
    protocols = None
    for name, value in scope.get("headers", ()):
        if name == b"authorization":
            text: str = value.decode("latin-1")
            return text
        if name == b"sec-websocket-protocol":
            protocols = value.decode("latin-1")
    if scope["type"] == "websocket":
        return subprotocol_authorization(protocols)
    return None
