"""Bearer-token access: when the server has a token, every endpoint and the websocket need it."""

from __future__ import annotations

import hmac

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


async def _check(request: Request) -> None:
    settings: ServerSettings = request.app.state.settings
    if not token_ok(settings, request.headers.get("authorization")):
        raise ApiError(
            401,
            "unauthorized",
            "this server needs 'Authorization: Bearer <token>'",
        )


def websocket_allowed(websocket: WebSocket) -> bool:
    settings: ServerSettings = websocket.app.state.settings
    return token_ok(settings, websocket.headers.get("authorization"))


require_token = Depends(_check)
