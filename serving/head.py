"""``HEAD`` answered wherever ``GET`` is: an ASGI middleware.

FastAPI's routes take only the methods they declare, so a ``HEAD`` to a ``GET`` route was a
405. :class:`HeadAsGet` hands a ``HEAD`` request to the app as a ``GET`` (on a copy of the
scope: the server still knows it answers a ``HEAD``) and sends the answer's status and headers,
``Content-Length`` included, without its body (RFC 9110, section 9.3.2). Whatever ``GET`` would
answer, ``HEAD`` answers the same way: 200 where it works, 404 on an unknown path, 405 (with its
``Allow``) on a route that takes no ``GET``.
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send


class HeadAsGet:
    """ASGI middleware: ``HEAD`` is ``GET`` without the body (module docstring)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] != "HEAD":
            await self.app(scope, receive, send)
            return

        async def without_body(message: Message) -> None:
            if message["type"] == "http.response.body":
                message = {**message, "body": b""}
            await send(message)

        await self.app({**scope, "method": "GET"}, receive, without_body)
