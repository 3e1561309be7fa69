"""The knowledge server's token checks: its routes' own dependency and its websockets'.

The server's token is ``ServerSettings.token``; when it has one, :class:`serving.auth.TokenGuard`
refuses every request without it before anything else sees it (:mod:`serving.auth`). Routes
keep their own check (:data:`require_token`) as well, for an app mounted without the guard.
"""

from __future__ import annotations

from typing import Any

from fastapi import Depends, Request, WebSocket

from api.settings import ServerSettings
from serving.auth import offered_bearer, subprotocol_authorization, token_matches, unauthorized


def token_ok(settings: ServerSettings, authorization: str | None) -> bool:
    return token_matches(settings.token, authorization)


def check_token(request: Request) -> None:
    """Raise the 401 unless the request carries the server's token (or the server has none)."""
    settings: ServerSettings = request.app.state.settings
    if not token_ok(settings, request.headers.get("authorization")):
        raise unauthorized()


async def _check(request: Request) -> None:
    check_token(request)


def websocket_allowed(websocket: WebSocket) -> bool:
    """Whether the handshake carries the token: its ``Authorization`` header, or the bearer
    subprotocol a browser offers (:func:`serving.auth.subprotocol_authorization`)."""
    settings: ServerSettings = websocket.app.state.settings
    given = websocket.headers.get("authorization")
    if given is None:
        given = subprotocol_authorization(websocket.headers.get("sec-websocket-protocol"))
    return token_ok(settings, given)


def accepted_subprotocol(websocket: WebSocket) -> str | None:
    """The subprotocol to accept the handshake with: the bearer one, if the client offered it
    (a browser fails a handshake whose offered subprotocol is not accepted)."""
    return offered_bearer(websocket.headers.get("sec-websocket-protocol"))


require_token = Depends(_check)


def is_token_check(dependency: Any) -> bool:
    """Whether a route's dependency is :data:`require_token` (or a copy of it)."""
    return getattr(dependency, "dependency", None) is _check
