"""Bearer-token access: when the server has a token, every endpoint and the websocket need it."""

from __future__ import annotations

import hmac
from typing import Any

from fastapi import Depends, Request, WebSocket

from api.errors import ApiError
from api.settings import ServerSettings


def token_ok(settings: ServerSettings, authorization: str | None) -> bool:
    if not settings.token:
        return True
    if not authorization or not authorization.startswith("Bearer "):
        return False
    given = authorization[len("Bearer ") :].strip()
    return hmac.compare_digest(given.encode(), settings.token.encode())


def check_token(request: Request) -> None:
    """Raise the 401 unless the request carries the server's token (or the server has none)."""
    settings: ServerSettings = request.app.state.settings
    if not token_ok(settings, request.headers.get("authorization")):
        raise ApiError(
            401,
            "unauthorized",
            "this server needs 'Authorization: Bearer <token>'",
        )


async def _check(request: Request) -> None:
    check_token(request)


def websocket_allowed(websocket: WebSocket) -> bool:
    settings: ServerSettings = websocket.app.state.settings
    return token_ok(settings, websocket.headers.get("authorization"))


require_token = Depends(_check)


def is_token_check(dependency: Any) -> bool:
    """Whether a route's dependency is :data:`require_token` (or a copy of it)."""
    return getattr(dependency, "dependency", None) is _check
