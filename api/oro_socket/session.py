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
        #: wire id -> the core's subscription id
        self.subscriptions: dict[str, str] = {}
        self.closed = False

    def send(self, message: bytes) -> None:
        """Write one whole message (on the loop); past the output limit, close the connection."""
        if self.closed:
            return
        limit = self.services.settings.oro_max_output_bytes
        if self._output_bytes() + len(message) > limit:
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
        self.subscriptions.pop(wire_id, None)

    def close(self) -> None:
        """Drop every subscription of this connection (it is closing, or gone)."""
        self.closed = True
        for core_id in self.subscriptions.values():
            self.services.kb.unsubscribe(core_id)
        self.subscriptions.clear()
