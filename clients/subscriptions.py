"""Pattern subscriptions over the server's events websocket (``WS /events``).

A client opens one socket, lazily, on its first :meth:`~clients.KnowledgeClient.subscribe`, and
shares it between all its subscriptions (and all its model views). The server answers requests in
the order they were sent, so each reply settles the oldest pending request; events are routed to
their subscription by id.

Sync (:class:`EventStream`): ``websockets.sync.client``; a reader thread takes the socket's
messages and a dispatcher thread runs the callbacks, one at a time, in the order the events came.
A callback may itself call the client (subscribe, cancel, make requests).

Async (:class:`AsyncEventStream`): ``websockets.asyncio.client``; a reader task and a dispatcher
task. A callback may be a plain function or a coroutine function.

A callback that raises is logged (``logging.exception`` on the ``clients.subscriptions`` logger)
and the next events are still delivered. When the socket closes under its subscriptions (the
server went away), a warning is logged, every subscription becomes inactive with
:attr:`Subscription.error` set to a :class:`~clients.errors.TransportError`, and each one's
``on_close`` callback (if given) is called with that error. There is no reconnection: the next
``subscribe`` opens a new socket, and the old subscriptions must be made again.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import inspect
import logging
import queue
import threading
from collections import deque
from collections.abc import Awaitable, Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import websockets.asyncio.client
import websockets.sync.client
from websockets.exceptions import ConnectionClosed, InvalidStatus, WebSocketException

from clients import _protocol as P
from clients.errors import OroClientError, ProtocolError, Timeout, TransportError
from clients.types import Event
from contracts.enums import Trigger

_log = logging.getLogger(__name__)

#: A sync subscription's callback.
EventCallback = Callable[[Event], None]
#: An async subscription's callback: a function or a coroutine function.
AsyncEventCallback = Callable[[Event], Awaitable[None] | None]
#: Called once when a subscription's socket closes under it.
CloseCallback = Callable[[OroClientError], None]
AsyncCloseCallback = Callable[[OroClientError], Awaitable[None] | None]

C = TypeVar("C")
F = TypeVar("F")


class _Base(Generic[C, F]):
    """What both subscription kinds hold: what they watch and whether they still fire."""

    def __init__(
        self,
        subscription_id: str,
        patterns: Sequence[str],
        models: Sequence[str],
        trigger: Trigger | str,
        one_shot: bool,
        callback: C,
        on_close: F | None,
    ) -> None:
        #: the server's id of this subscription
        self.id = subscription_id
        self.patterns = tuple(patterns)
        #: the models it watches, as the server resolved them
        self.models = tuple(models)
        self.trigger = Trigger(trigger)
        self.one_shot = one_shot
        self._callback = callback
        self._on_close = on_close
        # registered with the server and not yet over (cancelled, fired once, socket closed)
        self._active = True
        # no callback may run any more (cancel(), close())
        self._silenced = False
        self._error: OroClientError | None = None

    @property
    def active(self) -> bool:
        """Whether events may still come (not cancelled, not a spent one-shot, socket open)."""
        return self._active

    @property
    def error(self) -> OroClientError | None:
        """Why the subscription ended, when its socket closed under it; else ``None``."""
        return self._error

    def __repr__(self) -> str:
        state = "active" if self._active else "inactive"
        return (
            f"<{type(self).__name__} {self.id} {list(self.patterns)!r} on "
            f"{','.join(self.models)} {self.trigger.value} {state}>"
        )


class Subscription(_Base[EventCallback, CloseCallback]):
    """One subscription of a sync client; ``cancel()`` it (or use it as a context manager)."""

    def __init__(
        self,
        stream: EventStream,
        subscription_id: str,
        patterns: Sequence[str],
        models: Sequence[str],
        trigger: Trigger | str,
        one_shot: bool,
        callback: EventCallback,
        on_close: CloseCallback | None,
    ) -> None:
        super().__init__(subscription_id, patterns, models, trigger, one_shot, callback, on_close)
        self._stream = stream

    def cancel(self) -> None:
        """Stop it: once this returns, its callback is not called again. Idempotent."""
        self._stream._cancel(self)

    def __enter__(self) -> Subscription:
        return self

    def __exit__(self, *exc: object) -> None:
        self.cancel()


class AsyncSubscription(_Base[AsyncEventCallback, AsyncCloseCallback]):
    """One subscription of an async client; ``await cancel()`` it (or ``async with`` it)."""

    def __init__(
        self,
        stream: AsyncEventStream,
        subscription_id: str,
        patterns: Sequence[str],
        models: Sequence[str],
        trigger: Trigger | str,
        one_shot: bool,
        callback: AsyncEventCallback,
        on_close: AsyncCloseCallback | None,
    ) -> None:
        super().__init__(subscription_id, patterns, models, trigger, one_shot, callback, on_close)
        self._stream = stream

    async def cancel(self) -> None:
        """Stop it: once this returns, its callback is not called again. Idempotent."""
        await self._stream._cancel(self)

    async def __aenter__(self) -> AsyncSubscription:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.cancel()


@dataclass(eq=False)  # compared by identity: each is one request
class _Request(Generic[C, F]):
    """A request waiting for its reply: a subscribe (with what to register) or an unsubscribe."""

    settle: Callable[[object], None]
    fail: Callable[[OroClientError], None]
    patterns: Sequence[str] = ()
    trigger: Trigger | str = Trigger.NEW_MATCHES
    one_shot: bool = False
    callback: C | None = None
    on_close: F | None = None
    subscribe: bool = False
    #: the caller stopped waiting (timed out): a late subscription is cancelled at once
    abandoned: bool = False


def _closed_error(url: str, error: BaseException | None) -> TransportError:
    reason = f": {error}" if error is not None and str(error) else ""
    return TransportError(
        "connection_closed", f"the events socket {url} closed{reason}", {"url": url}
    )


def _connect_error(url: str, error: Exception, timeout: float | None) -> OroClientError:
    if isinstance(error, InvalidStatus):
        response = error.response
        return P.error_from_payload(
            response.status_code, bytes(response.body or b""), response.reason_phrase
        )
    return P.transport_error(error, url, timeout)


class EventStream:
    """One events socket of a sync client (see the module's docstring)."""

    def __init__(self, url: str, headers: Mapping[str, str], timeout: float | None) -> None:
        self.url = url
        self._timeout = timeout
        try:
            connection = websockets.sync.client.connect(
                url, additional_headers=dict(headers), open_timeout=timeout
            )
            # entered as the context manager it is (websockets >= 17.1 warns otherwise); closed,
            # which is all its exit does, by close()
            self._ws = connection.__enter__()
        except (OSError, TimeoutError, WebSocketException) as error:
            raise _connect_error(url, error, timeout) from error
        self._state = threading.Lock()  # the pending requests, the subscriptions, the flags
        self._sending = threading.Lock()  # a request's place in the queue and its send, together
        self._pending: deque[_Request[EventCallback, CloseCallback]] = deque()
        self._subscriptions: dict[str, Subscription] = {}
        self._closing = False
        self._closed = False
        self._work: queue.SimpleQueue[tuple[Subscription, Event | OroClientError] | None] = (
            queue.SimpleQueue()
        )
        self._reader = threading.Thread(target=self._read, name="oro-events-reader", daemon=True)
        self._dispatcher = threading.Thread(
            target=self._dispatch, name="oro-events-callbacks", daemon=True
        )
        self._reader.start()
        self._dispatcher.start()

    @property
    def closed(self) -> bool:
        return self._closed

    # -- requests ------------------------------------------------------------------------------

    def subscribe(
        self,
        patterns: Sequence[str],
        callback: EventCallback,
        *,
        models: Sequence[str],
        trigger: Trigger | str = Trigger.NEW_MATCHES,
        one_shot: bool = False,
        on_close: CloseCallback | None = None,
    ) -> Subscription:
        message = P.subscribe_message(patterns, models, trigger, one_shot)
        future: concurrent.futures.Future[object] = concurrent.futures.Future()
        request: _Request[EventCallback, CloseCallback] = _Request(
            future.set_result,
            future.set_exception,
            patterns=list(patterns),
            trigger=trigger,
            one_shot=one_shot,
            callback=callback,
            on_close=on_close,
            subscribe=True,
        )
        self._send(message, request)
        try:
            result = future.result(self._timeout)
        except concurrent.futures.TimeoutError:
            request.abandoned = True
            raise self._timed_out("subscribe") from None
        assert isinstance(result, Subscription)
        return result

    def _cancel(self, subscription: Subscription) -> None:
        with self._state:
            subscription._silenced = True
            if not subscription._active:
                return
            subscription._active = False
            self._subscriptions.pop(subscription.id, None)
            if self._closed or self._closing:
                return
        future: concurrent.futures.Future[object] = concurrent.futures.Future()
        try:
            self._send(
                P.unsubscribe_message(subscription.id),
                _Request(future.set_result, future.set_exception),
            )
            future.result(self._timeout)
        except TransportError:
            pass  # the socket closed meanwhile: the server dropped the subscription with it
        except concurrent.futures.TimeoutError:
            raise self._timed_out("unsubscribe") from None
        except OroClientError as error:
            _log.debug("unsubscribing %s: %s", subscription.id, error)

    def _send(self, message: str, request: _Request[EventCallback, CloseCallback]) -> None:
        with self._sending:
            with self._state:
                if self._closed or self._closing:
                    raise _closed_error(self.url, None)
                self._pending.append(request)
            try:
                self._ws.send(message)
            except (ConnectionClosed, OSError) as error:
                with self._state:
                    if request in self._pending:
                        self._pending.remove(request)
                raise _closed_error(self.url, error) from error

    def _timed_out(self, what: str) -> Timeout:
        return Timeout(
            "client_timeout",
            f"no answer to {what} on {self.url} within {self._timeout} s",
            {"url": self.url, "timeout_s": self._timeout},
        )

    # -- the reader thread ---------------------------------------------------------------------

    def _read(self) -> None:
        error: BaseException | None = None
        try:
            while True:
                self._handle(P.parse_incoming(self._ws.recv()))
        except ConnectionClosed as closed:
            error = closed
        except (OSError, WebSocketException) as failure:
            error = failure
        finally:
            self._shutdown(error)

    def _handle(self, message: P.Incoming) -> None:
        if isinstance(message, Event):
            with self._state:
                subscription = self._subscriptions.get(message.subscription)
                if subscription is None or not subscription._active:
                    _log.debug("event for an inactive subscription %s", message.subscription)
                    return
                if subscription.one_shot:
                    subscription._active = False
                    del self._subscriptions[subscription.id]
            self._work.put((subscription, message))
            return
        with self._state:
            request = self._pending.popleft() if self._pending else None
        if request is None:
            if isinstance(message, OroClientError):
                _log.error("events socket %s: %s", self.url, message)
            else:
                _log.error("events socket %s: unexpected reply %r", self.url, message)
            return
        if isinstance(message, OroClientError):
            request.fail(message)
        elif request.subscribe and isinstance(message, P.Subscribed):
            assert request.callback is not None
            subscription = Subscription(
                self,
                message.id,
                request.patterns,
                message.models,
                request.trigger,
                request.one_shot,
                request.callback,
                request.on_close,
            )
            with self._state:
                self._subscriptions[subscription.id] = subscription
            if request.abandoned:
                threading.Thread(target=subscription.cancel, daemon=True).start()
            request.settle(subscription)
        elif not request.subscribe and isinstance(message, P.Unsubscribed):
            request.settle(None)
        else:
            request.fail(
                ProtocolError("protocol", f"events socket {self.url}: unexpected reply {message!r}")
            )

    def _shutdown(self, cause: BaseException | None) -> None:
        with self._state:
            expected = self._closing
            self._closed = True
            pending = list(self._pending)
            self._pending.clear()
            subscriptions = list(self._subscriptions.values())
            self._subscriptions.clear()
        error = _closed_error(self.url, cause)
        for request in pending:
            request.fail(error)
        if subscriptions and not expected:
            _log.warning("%s; %d subscription(s) dropped", error, len(subscriptions))
        for subscription in subscriptions:
            subscription._active = False
            if not expected:
                subscription._error = error
                self._work.put((subscription, error))
        self._work.put(None)

    # -- the dispatcher thread -----------------------------------------------------------------

    def _dispatch(self) -> None:
        while True:
            item = self._work.get()
            if item is None:
                return
            subscription, payload = item
            try:
                if isinstance(payload, Event):
                    if not subscription._silenced:
                        subscription._callback(payload)
                elif subscription._on_close is not None and not subscription._silenced:
                    subscription._on_close(payload)
            except Exception:  # noqa: BLE001 -- a user callback may raise anything: logged
                _log.exception("callback of subscription %s failed", subscription.id)

    # -- closing -------------------------------------------------------------------------------

    def close(self) -> None:
        """Close the socket; every subscription stops (no callback runs after this returns,
        unless it is called from a callback)."""
        with self._state:
            self._closing = True
            for subscription in self._subscriptions.values():
                subscription._silenced = True
        self._ws.close()
        here = threading.current_thread()
        for thread in (self._reader, self._dispatcher):
            if thread is not here:
                thread.join(self._timeout)


class AsyncEventStream:
    """One events socket of an async client (see the module's docstring)."""

    def __init__(self, url: str, timeout: float | None) -> None:
        self.url = url
        self._timeout = timeout
        self._ws: websockets.asyncio.client.ClientConnection | None = None
        self._sending = asyncio.Lock()
        self._pending: deque[_Request[AsyncEventCallback, AsyncCloseCallback]] = deque()
        self._subscriptions: dict[str, AsyncSubscription] = {}
        self._closing = False
        self._closed = False
        self._work: asyncio.Queue[tuple[AsyncSubscription, Event | OroClientError] | None] = (
            asyncio.Queue()
        )
        self._tasks: list[asyncio.Task[None]] = []

    @classmethod
    async def open(
        cls, url: str, headers: Mapping[str, str], timeout: float | None
    ) -> AsyncEventStream:
        stream = cls(url, timeout)
        try:
            stream._ws = await websockets.asyncio.client.connect(
                url, additional_headers=dict(headers), open_timeout=timeout
            )
        except (OSError, TimeoutError, WebSocketException) as error:
            raise _connect_error(url, error, timeout) from error
        stream._tasks = [
            asyncio.create_task(stream._read(), name="oro-events-reader"),
            asyncio.create_task(stream._dispatch(), name="oro-events-callbacks"),
        ]
        return stream

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def _socket(self) -> websockets.asyncio.client.ClientConnection:
        assert self._ws is not None, "use AsyncEventStream.open()"
        return self._ws

    async def subscribe(
        self,
        patterns: Sequence[str],
        callback: AsyncEventCallback,
        *,
        models: Sequence[str],
        trigger: Trigger | str = Trigger.NEW_MATCHES,
        one_shot: bool = False,
        on_close: AsyncCloseCallback | None = None,
    ) -> AsyncSubscription:
        message = P.subscribe_message(patterns, models, trigger, one_shot)
        future: asyncio.Future[object] = asyncio.get_running_loop().create_future()
        request: _Request[AsyncEventCallback, AsyncCloseCallback] = _Request(
            _settler(future),
            _failer(future),
            patterns=list(patterns),
            trigger=trigger,
            one_shot=one_shot,
            callback=callback,
            on_close=on_close,
            subscribe=True,
        )
        await self._send(message, request)
        try:
            result = await asyncio.wait_for(asyncio.shield(future), self._timeout)
        except TimeoutError:
            request.abandoned = True
            raise self._timed_out("subscribe") from None
        assert isinstance(result, AsyncSubscription)
        return result

    async def _cancel(self, subscription: AsyncSubscription) -> None:
        subscription._silenced = True
        if not subscription._active:
            return
        subscription._active = False
        self._subscriptions.pop(subscription.id, None)
        if self._closed or self._closing:
            return
        future: asyncio.Future[object] = asyncio.get_running_loop().create_future()
        try:
            await self._send(
                P.unsubscribe_message(subscription.id), _Request(_settler(future), _failer(future))
            )
            await asyncio.wait_for(asyncio.shield(future), self._timeout)
        except TransportError:
            pass  # the socket closed meanwhile: the server dropped the subscription with it
        except TimeoutError:
            raise self._timed_out("unsubscribe") from None
        except OroClientError as error:
            _log.debug("unsubscribing %s: %s", subscription.id, error)

    async def _send(
        self, message: str, request: _Request[AsyncEventCallback, AsyncCloseCallback]
    ) -> None:
        async with self._sending:
            if self._closed or self._closing:
                raise _closed_error(self.url, None)
            self._pending.append(request)
            try:
                await self._socket.send(message)
            except (ConnectionClosed, OSError) as error:
                if request in self._pending:
                    self._pending.remove(request)
                raise _closed_error(self.url, error) from error

    def _timed_out(self, what: str) -> Timeout:
        return Timeout(
            "client_timeout",
            f"no answer to {what} on {self.url} within {self._timeout} s",
            {"url": self.url, "timeout_s": self._timeout},
        )

    async def _read(self) -> None:
        error: BaseException | None = None
        try:
            while True:
                self._handle(P.parse_incoming(await self._socket.recv()))
        except ConnectionClosed as closed:
            error = closed
        except (OSError, WebSocketException) as failure:
            error = failure
        finally:
            self._shutdown(error)

    def _handle(self, message: P.Incoming) -> None:
        if isinstance(message, Event):
            subscription = self._subscriptions.get(message.subscription)
            if subscription is None or not subscription._active:
                _log.debug("event for an inactive subscription %s", message.subscription)
                return
            if subscription.one_shot:
                subscription._active = False
                del self._subscriptions[subscription.id]
            self._work.put_nowait((subscription, message))
            return
        request = self._pending.popleft() if self._pending else None
        if request is None:
            if isinstance(message, OroClientError):
                _log.error("events socket %s: %s", self.url, message)
            else:
                _log.error("events socket %s: unexpected reply %r", self.url, message)
            return
        if isinstance(message, OroClientError):
            request.fail(message)
        elif request.subscribe and isinstance(message, P.Subscribed):
            assert request.callback is not None
            subscription = AsyncSubscription(
                self,
                message.id,
                request.patterns,
                message.models,
                request.trigger,
                request.one_shot,
                request.callback,
                request.on_close,
            )
            self._subscriptions[subscription.id] = subscription
            if request.abandoned:
                self._tasks.append(asyncio.create_task(subscription.cancel()))
            request.settle(subscription)
        elif not request.subscribe and isinstance(message, P.Unsubscribed):
            request.settle(None)
        else:
            request.fail(
                ProtocolError("protocol", f"events socket {self.url}: unexpected reply {message!r}")
            )

    def _shutdown(self, cause: BaseException | None) -> None:
        expected = self._closing
        self._closed = True
        pending = list(self._pending)
        self._pending.clear()
        subscriptions = list(self._subscriptions.values())
        self._subscriptions.clear()
        error = _closed_error(self.url, cause)
        for request in pending:
            request.fail(error)
        if subscriptions and not expected:
            _log.warning("%s; %d subscription(s) dropped", error, len(subscriptions))
        for subscription in subscriptions:
            subscription._active = False
            if not expected:
                subscription._error = error
                self._work.put_nowait((subscription, error))
        self._work.put_nowait(None)

    async def _dispatch(self) -> None:
        while True:
            item = await self._work.get()
            if item is None:
                return
            subscription, payload = item
            try:
                result: Awaitable[None] | None = None
                if isinstance(payload, Event):
                    if not subscription._silenced:
                        result = subscription._callback(payload)
                elif subscription._on_close is not None and not subscription._silenced:
                    result = subscription._on_close(payload)
                if inspect.isawaitable(result):
                    await result
            except Exception:  # noqa: BLE001 -- a user callback may raise anything: logged
                _log.exception("callback of subscription %s failed", subscription.id)

    async def close(self) -> None:
        """Close the socket; every subscription stops (no callback runs after this returns,
        unless it is called from a callback)."""
        self._closing = True
        for subscription in self._subscriptions.values():
            subscription._silenced = True
        if self._ws is not None:
            await self._ws.close()
        here = asyncio.current_task()
        for task in self._tasks:
            if task is not here:
                with contextlib.suppress(asyncio.CancelledError):
                    await asyncio.wait_for(task, self._timeout)


def _settler(future: asyncio.Future[object]) -> Callable[[object], None]:
    def settle(value: object) -> None:
        if not future.done():
            future.set_result(value)

    return settle


def _failer(future: asyncio.Future[object]) -> Callable[[OroClientError], None]:
    def fail(error: OroClientError) -> None:
        if not future.done():
            future.set_exception(error)

    return fail
