"""One ORO socket connection: an asyncio protocol that answers each request as its bytes come.

The bytes a read brings are cut into frames (:mod:`api.oro_socket.framing`) and answered in
order, at once, in the read's own turn of the event loop (:func:`~api.oro_socket.dispatch.answer`
is run eagerly): a request costs no task, no queue and no extra turn of the loop. A request whose
handler hands a query to its process (:class:`~api.oro_socket.session.Offload`: that needs a
task) is run again in a task, as is the rest of one that suspends; the requests behind it wait
their turn, so replies keep request order (pipelining works).

Flow control: while more than ``oro_max_pending_requests`` requests are read and not answered,
or while the client does not read what it is sent (the transport's write buffer is full), the
connection stops reading (TCP holds the client back) and, for the latter, answering. A request
begun and not ended within ``oro_partial_request_timeout_s`` of its last bytes is answered with
an error and discarded. ``close`` gets no reply: the connection closes once its output is
written; at EOF, once what came before is answered. Either way its subscriptions go.
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import logging
from collections.abc import Callable, Coroutine
from typing import Any, cast

from api.oro_socket import framing
from api.oro_socket.dispatch import answer, error_reply
from api.oro_socket.methods import Closing
from api.oro_socket.session import Offload, Services, Session

_log = logging.getLogger(__name__)

Reply = bytes | Closing


class Connection(asyncio.Protocol):
    """The protocol of one client's connection; ``gone`` is set once it is closed."""

    def __init__(self, services: Services, forget: Callable[[Connection], None]) -> None:
        self.services = services
        settings = services.settings
        self._forget = forget
        self._frames = framing.FrameReader(
            settings.oro_max_request_bytes, settings.oro_max_line_bytes
        )
        self._pending: collections.deque[framing.Frame] = collections.deque()
        self._transport: asyncio.Transport | None = None
        self._session: Session | None = None
        #: the task finishing a handler that suspended (the requests behind it wait)
        self._running: asyncio.Task[Reply] | None = None
        self._write_paused = False
        self._reading_paused = False
        self._eof = False
        self._closing = False
        self._stall_timer: asyncio.TimerHandle | None = None
        self.gone: asyncio.Future[None] = services.loop.create_future()

    # -- the transport's calls ------------------------------------------------------------------

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        transport = cast(asyncio.Transport, transport)  # uvloop's is no subclass of it
        self._transport = transport
        peer = transport.get_extra_info("peername")
        self._session = Session(
            self.services,
            f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) else str(peer),
            transport.write,
            transport.get_write_buffer_size,
            transport.abort,
        )
        self.services.sessions.add(self._session)

    def data_received(self, data: bytes) -> None:
        if self._closing:
            return
        self._pending.extend(self._frames.feed(data))
        self._arm_stall_timer()
        self._work()

    def eof_received(self) -> bool:
        self._eof = True
        if self._idle():
            self._close_session()
            return False  # the transport closes, once its output is written
        return True  # kept open until what came before is answered

    def pause_writing(self) -> None:
        self._write_paused = True

    def resume_writing(self) -> None:
        self._write_paused = False
        self._work()

    def connection_lost(self, exc: Exception | None) -> None:
        self._closing = True
        self._pending.clear()
        if self._stall_timer is not None:
            self._stall_timer.cancel()
        if self._running is not None:
            self._running.cancel()
        self._close_session()
        self._forget(self)
        if not self.gone.done():
            self.gone.set_result(None)

    # -- answering ------------------------------------------------------------------------------

    def abort(self) -> None:
        """Close the connection now (the server stops)."""
        self._closing = True
        self._close_session()
        if self._transport is not None:
            self._transport.abort()

    def _idle(self) -> bool:
        return not self._pending and self._running is None

    def _close_session(self) -> None:
        if self._session is not None:
            self.services.sessions.discard(self._session)
            self._session.close()

    def _work(self) -> None:
        """Answer the pending requests in order, until one suspends or the client stops
        reading; then read on, or not."""
        session = self._session
        assert session is not None and self._transport is not None
        while self._pending and self._running is None and not self._write_paused:
            if self._closing or session.closed:
                self._pending.clear()
                break
            frame = self._pending.popleft()
            running = answer(session, frame)
            session.eager = True
            try:
                suspended_on = running.send(None)
            except StopIteration as done:
                self._reply(done.value)
                continue
            except Offload:  # a query for its process: the request again, in a task
                later = answer(session, frame)
            except Exception:  # noqa: BLE001 - one request's failure, answered; the rest go on
                _log.exception("ORO socket %s: a request failed", session.peer)
                self._reply(error_reply("the server failed on this call (its log says why)"))
                continue
            else:
                later = _finish(running, suspended_on)
            finally:
                session.eager = False
            self._running = self.services.loop.create_task(later)
            self._running.add_done_callback(self._finished)
        self._flow()

    def _finished(self, task: asyncio.Task[Reply]) -> None:
        self._running = None
        if self._closing:
            return
        if task.cancelled():
            self._reply(error_reply("the server gave up on this call (cancelled)"))
            self._work()
            return
        if (error := task.exception()) is not None:
            _log.error("ORO socket: a request failed", exc_info=error)
            self._reply(error_reply("the server failed on this call (its log says why)"))
        else:
            self._reply(task.result())
        if not self._closing:
            self._work()

    def _reply(self, reply: Reply) -> None:
        assert self._session is not None and self._transport is not None
        if isinstance(reply, Closing):
            self._close()
            return
        self._session.send(reply)

    def _close(self) -> None:
        """``close``: no reply; the output written, then the connection closed."""
        assert self._transport is not None
        self._closing = True
        self._pending.clear()
        self._close_session()
        self._transport.close()

    def _flow(self) -> None:
        """Stop reading while too much is pending or the client reads nothing; close at EOF
        once everything is answered."""
        transport = self._transport
        if self._closing or transport is None or transport.is_closing():
            return
        if self._eof:
            if self._idle():
                self._close()
            return
        limit = self.services.settings.oro_max_pending_requests
        hold = len(self._pending) >= limit or self._write_paused
        if hold and not self._reading_paused:
            transport.pause_reading()
            self._reading_paused = True
            if self._stall_timer is not None:  # the rest may be waiting, unread: no stall
                self._stall_timer.cancel()
                self._stall_timer = None
        elif not hold and self._reading_paused:
            transport.resume_reading()
            self._reading_paused = False
            self._arm_stall_timer()

    def _arm_stall_timer(self) -> None:
        """Wait for the rest of a begun request for at most the timeout after its last bytes."""
        if self._stall_timer is not None:
            self._stall_timer.cancel()
            self._stall_timer = None
        if self._frames.holds_partial:
            timeout_s = self.services.settings.oro_partial_request_timeout_s
            self._stall_timer = self.services.loop.call_later(timeout_s, self._stalled)

    def _stalled(self) -> None:
        self._stall_timer = None
        timeout_s = self.services.settings.oro_partial_request_timeout_s
        stalled = self._frames.drop_partial(
            f"incomplete request: no terminator within {timeout_s:g} s (discarded)"
        )
        if stalled is not None and not self._closing:
            self._pending.append(stalled)
            self._work()


async def _finish(running: Coroutine[Any, Any, Reply], suspended_on: Any) -> Reply:
    """Drive to its end a coroutine begun eagerly that suspended on ``suspended_on`` (a future,
    or ``None`` for a bare yield): wait for it, then resume the coroutine, which reads the
    future's outcome itself."""
    try:
        while True:
            if suspended_on is None:
                await asyncio.sleep(0)
            else:
                # taken over as a task takes a future a coroutine yields (which marks it so)
                suspended_on._asyncio_future_blocking = False
                with contextlib.suppress(Exception):  # the coroutine reads the outcome itself
                    await suspended_on
            suspended_on = running.send(None)
    except StopIteration as done:
        reply: Reply = done.value
        return reply
    finally:
        running.close()
