"""What one call sees: the server's shared services, and its connection's session.

:class:`Services` are shared by every connection: the knowledge base (the same one REST
serves), the settings, the query processes (finds past the inline budget and SPARQL run there,
as over REST) and the event loop the server runs on.

A :class:`Session` is one connection's state: where its messages go and its subscriptions (wire
id to the core's subscription id). Messages are written whole, so an event never lands inside a
reply. An event raised by a write made on the loop itself (a write over this socket, or over
REST) is written at once, before that write's reply; one raised on another thread is handed to
the loop. A connection whose unread output passes ``oro_max_output_bytes`` is closed: nothing
else waits for a slow reader.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from api.query_process import QueryProcesses
from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase

_log = logging.getLogger(__name__)


@dataclass
class Services:
    kb: KnowledgeBase
    settings: ServerSettings
    loop: asyncio.AbstractEventLoop
    #: where long queries run (``None``: in the calling thread, on the store's engine)
    processes: QueryProcesses | None = None
    #: the loop's thread (events raised on it are written at once)
    loop_thread: int = field(default_factory=threading.get_ident)
    #: every open connection's session (``clear`` drops all their subscriptions)
    sessions: set[Session] = field(default_factory=set)
    #: when the server started (``stats``), epoch seconds
    started_at: float = field(default_factory=time.time)


@dataclass(frozen=True, slots=True)
class Watch:
    """One subscription of a connection: the core's subscriptions behind it (two for an
    oro-server ``ON_TOGGLE``), and the models they watch."""

    core_ids: tuple[str, ...]
    models: tuple[str, ...]


class Offload(Exception):
    """A handler run eagerly (outside any task) has reached a query it must hand to its
    process: the connection runs the request again, in a task."""


class Session:
    """One connection's side: its output and its subscriptions."""

    def __init__(
        self,
        services: Services,
        peer: str,
        write: Callable[[bytes], None],
        output_bytes: Callable[[], int],
        abort: Callable[[], None],
    ) -> None:
        self.services = services
        self.peer = peer
        self._write = write
        self._output_bytes = output_bytes
        self._abort = abort
        #: wire id -> what it watches
        self.subscriptions: dict[str, Watch] = {}
        self.closed = False
        #: whether the request being answered runs eagerly, outside any task
        self.eager = False

    async def offload(self, run: Callable[[], bytes], what: str) -> bytes:
        """``run`` in a query process (under the query time limit); :class:`Offload` when the
        request runs eagerly (a process is waited for in a task)."""
        if self.eager:
            raise Offload(what)
        processes = self.services.processes
        assert processes is not None
        return await processes.run(run, what, self.peer)

    def send(self, message: bytes) -> None:
        """Write one whole message (on the loop); once the client has left more than the output
        limit unread, close the connection instead."""
        if self.closed:
            return
        limit = self.services.settings.oro_max_output_bytes
        if self._output_bytes() > limit:
            _log.warning(
                "ORO socket %s: over %d bytes unread, closing it (oro_max_output_bytes)",
                self.peer,
                limit,
            )
            self.close()
            self._abort()
            return
        self._write(message)

    def send_from_any_thread(self, message: bytes) -> None:
        """:meth:`send`, at once on the loop's thread, else handed to the loop."""
        if threading.get_ident() == self.services.loop_thread:
            self.send(message)
        elif not self.services.loop.is_closed():
            self.services.loop.call_soon_threadsafe(self.send, message)

    def forget(self, wire_id: str) -> None:
        """Forget a subscription the core has dropped (a one-shot that fired)."""
        self.subscriptions.pop(wire_id, None)

    def unsubscribe(self, wire_id: str) -> bool:
        watch = self.subscriptions.pop(wire_id, None)
        if watch is None:
            return False
        for core_id in watch.core_ids:
            self.services.kb.unsubscribe(core_id)
        return True

    def unsubscribe_all(self, model: str | None = None) -> None:
        """Drop this connection's subscriptions (only those watching ``model``, if given)."""
        for wire_id, watch in list(self.subscriptions.items()):
            if model is None or model in watch.models:
                self.unsubscribe(wire_id)

    def close(self) -> None:
        """Drop every subscription of this connection (it is closing, or gone)."""
        self.closed = True
        self.unsubscribe_all()
