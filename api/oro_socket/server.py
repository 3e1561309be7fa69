"""The ORO socket server: asyncio, on the app's event loop, beside REST.

Each connection is an asyncio protocol (:mod:`api.oro_socket.connection`) that answers its
requests in order as their bytes come (pipelining works), each through
:func:`~api.oro_socket.dispatch.answer`. Every request gets exactly one reply except ``close``,
which gets none: the connection closes once its output is written, and its subscriptions go, as
they go when the client hangs up.

Nothing a client sends stops the server or its connection: an unknown method, arguments that do
not fit, a bad statement, a frame with no method, one that is not UTF-8, one over
``oro_max_request_bytes`` or with a line over ``oro_max_line_bytes``, and a request begun and not
ended within ``oro_partial_request_timeout_s`` each get an ``error`` reply naming the method and
what it takes; the connection goes on. Past ``oro_max_connections`` a new connection is told so
in an ``error`` message and closed. The listen backlog is ``oro_backlog``.

Security: the protocol has no authentication. It binds loopback by default; another host is
refused unless ``oro_insecure`` (``--oro-insecure``) says so, and so is serving it beside a
``--token`` (which it cannot check): :func:`refusal` says why.
"""

from __future__ import annotations

import asyncio
from typing import cast

from api.oro_socket.connection import Connection
from api.oro_socket.dispatch import error_reply
from api.oro_socket.session import Services
from api.settings import LOOPBACK, ServerSettings


def refusal(settings: ServerSettings) -> str | None:
    """Why the socket must not be served as configured (``None``: it may)."""
    if settings.oro_port == 0 or settings.oro_insecure:
        return None
    if settings.oro_host not in LOOPBACK:
        return (
            f"the ORO socket has no authentication: it binds loopback only, not"
            f" {settings.oro_host!r}, unless --oro-insecure (ORO_ORO_INSECURE) says so"
        )
    if settings.token:
        return (
            "the ORO socket cannot check --token: it is off beside one, unless --oro-insecure"
            " (ORO_ORO_INSECURE) serves it anyway, unauthenticated"
        )
    return None


class _Refused(asyncio.Protocol):
    """A connection past the limit: told so in an ``error`` message, then closed."""

    def __init__(self, limit: int) -> None:
        self.limit = limit

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        transport = cast(asyncio.Transport, transport)  # uvloop's is no subclass of it
        transport.write(
            error_reply(
                f"too many connections: this server takes {self.limit} at once"
                " (oro_max_connections); try again later"
            )
        )
        transport.close()


class OroSocketServer:
    """``await OroSocketServer.start(services, host, port)``; ``await server.close()``."""

    def __init__(self, services: Services) -> None:
        self.services = services
        self._server: asyncio.Server | None = None
        self._connections: set[Connection] = set()

    @classmethod
    async def start(cls, services: Services, host: str, port: int) -> OroSocketServer:
        self = cls(services)
        self._server = await services.loop.create_server(
            self._accept, host, port, backlog=services.settings.oro_backlog
        )
        return self

    @property
    def port(self) -> int:
        assert self._server is not None
        port: int = self._server.sockets[0].getsockname()[1]
        return port

    async def close(self) -> None:
        """Stop listening, close every connection (their subscriptions go) and wait for them."""
        if self._server is not None:
            self._server.close()
        connections = list(self._connections)
        for connection in connections:
            connection.abort()
        if connections:
            await asyncio.wait([c.gone for c in connections])
        if self._server is not None:
            await self._server.wait_closed()

    def _accept(self) -> asyncio.Protocol:
        limit = self.services.settings.oro_max_connections
        if len(self._connections) >= limit:
            return _Refused(limit)
        connection = Connection(self.services, self._connections.discard)
        self._connections.add(connection)
        return connection
