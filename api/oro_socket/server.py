"""The ORO socket server: asyncio, on the app's event loop, beside REST.

Each connection is read by one task and answered by another, in request order (pipelining
works): the reader cuts frames (:mod:`api.oro_socket.framing`) and queues at most
``oro_max_pending_requests`` of them, then stops reading (TCP holds the client back); the
answerer runs each request's handler (:mod:`api.oro_socket.methods`) and writes its reply. Every
request gets exactly one reply except ``close``, which gets none: the connection closes once its
output is written, and its subscriptions go, as they go when the client hangs up.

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
import contextlib
import logging
from typing import Final

from api.oro_socket import framing
from api.oro_socket.arguments import ArgumentError
from api.oro_socket.methods import CLOSE, Closing
from api.oro_socket.session import Services, Session
from api.oro_socket.table import METHODS
from api.settings import LOOPBACK, ServerSettings
from contracts.errors import OroError

_log = logging.getLogger(__name__)

#: KnowledgeCore's name for every error
ERROR_NAME: Final = "kberror"
#: how much one read takes from a socket, in bytes
_READ_BYTES: Final = 64 * 1024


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


def error_reply(message: str) -> bytes:
    """An error as KnowledgeCore writes it: its name, then the ``repr`` of the text."""
    return framing.error(ERROR_NAME, repr(message))


class OroSocketServer:
    """``await OroSocketServer.start(services, host, port)``; ``await server.close()``."""

    def __init__(self, services: Services) -> None:
        self.services = services
        self._server: asyncio.Server | None = None
        self._connections: dict[asyncio.Task[None], _Connection] = {}

    @classmethod
    async def start(cls, services: Services, host: str, port: int) -> OroSocketServer:
        self = cls(services)
        self._server = await asyncio.start_server(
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
        for connection in list(self._connections.values()):
            connection.abort()
        if self._connections:
            await asyncio.wait(list(self._connections))
        if self._server is not None:
            await self._server.wait_closed()

    async def _accept(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        assert task is not None
        limit = self.services.settings.oro_max_connections
        if len(self._connections) >= limit:
            writer.write(
                error_reply(
                    f"too many connections: this server takes {limit} at once"
                    " (oro_max_connections); try again later"
                )
            )
            await _closed(writer)
            return
        connection = self._connections[task] = _Connection(self.services, reader, writer)
        try:
            await connection.run()
        finally:
            del self._connections[task]


class _Connection:
    def __init__(
        self, services: Services, reader: asyncio.StreamReader, writer: asyncio.StreamWriter
    ) -> None:
        settings = services.settings
        self.settings = settings
        self.reader = reader
        self.writer = writer
        peer = writer.get_extra_info("peername")
        transport = writer.transport
        self.session = Session(
            services,
            f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) else str(peer),
            writer.write,
            transport.get_write_buffer_size,
            transport.abort,
        )
        self.frames = framing.FrameReader(
            settings.oro_max_request_bytes, settings.oro_max_line_bytes
        )
        self.queue: asyncio.Queue[framing.Frame | None] = asyncio.Queue(
            maxsize=settings.oro_max_pending_requests
        )

    def abort(self) -> None:
        """Close the connection now (the server stops): its tasks end on their own."""
        self.session.close()
        self.writer.transport.abort()
        if not self.queue.full():  # else the answerer is busy: it sees the session closed
            self.queue.put_nowait(None)

    async def run(self) -> None:
        sessions = self.session.services.sessions
        sessions.add(self.session)
        reading = asyncio.create_task(self._read())
        try:
            await self._answer_all()
        finally:
            sessions.discard(self.session)
            self.session.close()
            reading.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await reading
            await _closed(self.writer)

    async def _read(self) -> None:
        timeout_s = self.settings.oro_partial_request_timeout_s
        try:
            while True:
                waiting = timeout_s if self.frames.holds_partial else None
                try:
                    data = await asyncio.wait_for(self.reader.read(_READ_BYTES), waiting)
                except TimeoutError:
                    stalled = self.frames.drop_partial(
                        f"incomplete request: no terminator within {timeout_s:g} s (discarded)"
                    )
                    if stalled is not None:
                        await self.queue.put(stalled)
                    continue
                if not data:
                    break
                for frame in self.frames.feed(data):
                    await self.queue.put(frame)
        except (ConnectionError, OSError):
            pass  # the client went away: what it sent before is still answered
        await self.queue.put(None)

    async def _answer_all(self) -> None:
        while True:
            frame = await self.queue.get()
            if frame is None or self.session.closed:
                return
            reply = await self._answer(frame)
            if reply is CLOSE:
                return
            self.session.send(reply)
            try:
                await self.writer.drain()
            except (ConnectionError, OSError):
                return

    async def _answer(self, frame: framing.Frame) -> bytes | Closing:
        if isinstance(frame, framing.BadFrame):
            where = f"{frame.method}: " if frame.method else ""
            return error_reply(where + frame.message)
        method = METHODS.get(frame.method)
        if method is None:
            return error_reply(
                f"unknown method {frame.method!r} (names are case-sensitive): methods() lists"
                " KnowledgeCore's with their arguments, listMethods() every one served"
            )
        signature = method.signature.text()
        try:
            positional, keywords = method.decode(method.signature, frame.lines)
            method = method.resolve(positional, keywords)
            signature = method.signature.text()
            arguments = method.signature.bind(positional, keywords)
            result = await method.handler(self.session, arguments)
            if isinstance(result, Closing):
                return result
            return framing.ok(result)
        except ArgumentError as error:
            return error_reply(error.message)
        except OroError as error:  # the core's, and the query processes' (cut, busy, crashed)
            return error_reply(f"{signature}: {error.message}")
        except (TypeError, ValueError) as error:  # a value JSON cannot hold
            _log.exception("ORO socket: %s failed", frame.method)
            return error_reply(f"{signature}: the server failed on this call ({error})")


async def _closed(writer: asyncio.StreamWriter) -> None:
    with contextlib.suppress(ConnectionError, OSError):
        await writer.drain()
    writer.close()
    with contextlib.suppress(ConnectionError, OSError):
        await writer.wait_closed()
