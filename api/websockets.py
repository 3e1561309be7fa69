"""``WS /events``: pattern subscriptions over a websocket.

Protocol (JSON text messages):

- client: ``{"subscribe": {"patterns": [...], "models": ["myself"], "one_shot": false,
  "trigger": "new_matches"}}`` → server: ``{"subscribed": "<id>", "models": [...]}``
- client: ``{"unsubscribe": "<id>"}`` → server: ``{"unsubscribed": "<id>"}``
- server, right after each change that causes it: ``{"event": "<id>", "model": "PATRICK",
  "revision": 12, "trigger": "new_matches", "bindings": [{"x": "W_BOX"}]}``

Every client message gets exactly one reply, in order. A bad message gets
``{"error": kind, "message": ..., "detail": ...}`` naming what is wrong, and the socket stays
open, its other subscriptions fed: not JSON (``parse_error``), nested deeper than
``max_json_depth`` (``json_too_deep``), over ``max_ws_message_bytes`` (``too_large``), a string
holding a lone surrogate such as ``"\\ud800"``, which is not Unicode text
(``invalid_argument``, the field named), the wrong shape, a pattern that does not parse, an
unknown model, one subscription past a cap (``too_many_subscriptions``, below). Text the server
sends is always valid UTF-8: a lone surrogate it would echo is written as the six characters
``\\ud800``. The protocol layer itself closes the socket with a close frame, before the app sees
the message, for a text frame that is not UTF-8 (1007, invalid payload) and, under ``oro serve``,
for a message over twice the size limit (1009, message too big).

Resources, all in :class:`~api.settings.ServerSettings`:

- a socket holds at most ``max_ws_subscriptions_per_socket`` subscriptions, the server at most
  ``max_ws_subscriptions`` over all its sockets; a subscription counts until it is unsubscribed,
  fires (one-shot), or its socket closes;
- each socket's outgoing queue (replies and events not yet written) holds at most
  ``max_ws_queued_messages``. The policy for a reader that falls behind: an event that finds its
  socket's queue full drops that socket's subscriptions and closes the socket with 1008 (policy
  violation) and the reason ``send queue over N messages``, after what was already written.
  Nothing else waits for a slow reader: the committing thread only hands events to the loop,
  and the loop never waits on a socket's queue for an event. (A reply waits for room in its own
  socket's queue: the client that sends requests faster than it reads is the one held back.)

A closed socket drops its subscriptions. The core calls subscribers on the committing thread;
the hub writes each event's JSON text there (the text of its bindings once for the events of a
revision that share them: every model a frame changed the same way) and hands the revision's
events, every socket's, to the event loop in one call once the core has delivered them all
(:meth:`EventHub.hand_off`, a revision listener, through :func:`serving.loop_calls.calls_on`:
one wake-up of the loop for the calls waiting, not one per event; a geometry frame's events
wait for the frame's work to end, and follow its answer), where each goes to its socket's queue
in the order the core delivered them; a failure writing one closes its socket with 1011, as a
failure sending it does.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import re
from collections.abc import Callable
from enum import IntEnum
from functools import partial
from typing import Any

from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from api import terms
from api.auth import accepted_subprotocol, websocket_allowed
from api.settings import ServerSettings
from contracts.enums import Trigger
from contracts.error_body import body, body_of, wire_safe, wire_text
from contracts.errors import OroError
from contracts.limits import json_too_deep
from oro_server.events import Event
from oro_server.exceptions import InvalidArgument
from oro_server.kb import KnowledgeBase
from oro_server.types import Binding, Revision
from serving.auth import unauthorized_response
from serving.loop_calls import calls_on

router = APIRouter()

_log = logging.getLogger(__name__)

#: the error kind of a subscription past a cap
TOO_MANY = "too_many_subscriptions"


class CloseCode(IntEnum):
    """The close codes the app sends (RFC 6455, section 7.4.1)."""

    #: the client did not keep up with its events (its send queue is full)
    POLICY_VIOLATION = 1008
    #: the server failed while writing to the socket
    INTERNAL_ERROR = 1011


class EventMessage(dict[str, Any]):
    """An event as it is queued for its socket: the message, and its JSON text (written once,
    where the event is handed over, on the committing thread)."""

    text: str = ""


class EventSocket:
    """One open socket's side of the hub: its send queue, its live subscriptions, and, once it
    must close (its queue overflowed, or writing to it failed), the code and reason."""

    def __init__(self, hub: EventHub) -> None:
        self.hub = hub
        self.queue: asyncio.Queue[dict[str, Any]] = asyncio.Queue(
            maxsize=hub.settings.max_ws_queued_messages
        )
        #: the subscriptions whose events go to the queue (checked on the loop, so that no
        #: event follows the ``unsubscribed`` reply)
        self.live: set[str] = set()
        self.close_reason: tuple[CloseCode, str] | None = None
        #: the socket and its sender task, once the endpoint runs them
        self.websocket: WebSocket | None = None
        self.sender: asyncio.Task[None] | None = None
        self._closing: asyncio.Task[None] | None = None

    def put_event(self, message: dict[str, Any], one_shot: bool) -> None:
        """Queue an event (on the loop). A full queue closes the socket (module docstring)."""
        subscription = message["event"]
        if subscription not in self.live or self.close_reason is not None:
            return
        if one_shot:  # the core has dropped it already: it no longer counts
            self.forget(subscription)
        if self.queue.full():
            limit = self.hub.settings.max_ws_queued_messages
            self.close(CloseCode.POLICY_VIOLATION, f"send queue over {limit} messages")
            return
        self.queue.put_nowait(message)

    def forget(self, subscription: str) -> None:
        if subscription in self.live:
            self.live.discard(subscription)
            self.hub.count -= 1

    def drop_all(self) -> None:
        """Unsubscribe every subscription of this socket (closing, or closed)."""
        for subscription in list(self.live):
            self.hub.kb.unsubscribe(subscription)
            self.forget(subscription)

    def close(self, code: CloseCode, reason: str) -> None:
        """Stop feeding this socket at once, and close it with ``code`` and ``reason`` after
        what was already written (on the loop)."""
        if self.close_reason is not None:
            return
        self.close_reason = (code, reason)
        self.drop_all()
        if self.websocket is not None:
            self._closing = self.hub.loop.create_task(self._send_close(self.websocket))

    async def closed(self) -> None:
        """Wait until the close frame :meth:`close` asked for is written (if it asked)."""
        if self._closing is not None:
            await asyncio.wait({self._closing})

    async def _send_close(self, websocket: WebSocket) -> None:
        if self.sender is not None:
            self.sender.cancel()
            await asyncio.wait({self.sender})
        while not self.queue.empty():  # what was not written yet never will be
            self.queue.get_nowait()
        assert self.close_reason is not None
        code, reason = self.close_reason
        with contextlib.suppress(WebSocketDisconnect):  # the client went away meanwhile
            await websocket.close(code, reason)

    def sender_done(self, sender: asyncio.Task[None]) -> None:
        """The sender stopped: cancelled, the client gone, or failed (the socket is closed)."""
        if sender.cancelled():
            return
        failure = sender.exception()
        if failure is not None and not isinstance(failure, WebSocketDisconnect):
            _log.error("writing to an events socket failed", exc_info=failure)
            self.close(CloseCode.INTERNAL_ERROR, "the server failed to write to this socket")


class EventHub:
    """The open sockets' subscriptions, and the hand-off from core threads to the loop."""

    def __init__(
        self, kb: KnowledgeBase, loop: asyncio.AbstractEventLoop, settings: ServerSettings
    ) -> None:
        self.kb = kb
        self.loop = loop
        self.settings = settings
        #: the live subscriptions over every socket (changed on the loop only)
        self.count = 0
        self._closed = False
        self._wire: tuple[tuple[Binding, ...], list[dict[str, Any]], str] | None = None
        #: what the revision being delivered brings for the loop, in delivery order (on the
        #: committing thread, under the core's lock: commits come one at a time)
        self._outbox: list[Callable[[], None]] = []
        self._calls = calls_on(loop)
        kb.add_revision_listener(self.hand_off)

    def hand_off(self, revision: Revision) -> None:
        """The revision's events, delivered by the core just before, to the loop in one call
        (a revision listener: on the committing thread, after the core's delivery)."""
        if not self._outbox:
            return
        outbox, self._outbox = self._outbox, []
        self._calls.post(partial(_run_all, outbox))  # a closed loop drops it: no socket is open

    def _message(self, event: Event) -> EventMessage:
        """The event's message and its text (on the committing thread)."""
        bindings, text = self._wire_bindings(event.bindings)
        message = EventMessage(
            event=event.subscription,
            model=event.model,
            revision=event.revision,
            trigger=event.trigger.value,
            bindings=bindings,
        )
        head = encode({k: v for k, v in message.items() if k != "bindings"})
        message.text = f'{head[:-1]},"bindings":{text}}}'
        return message

    def _wire_bindings(self, bindings: tuple[Binding, ...]) -> tuple[list[dict[str, Any]], str]:
        """An event's bindings on the wire, and as JSON text; the last ones are kept (a
        revision's events share their bindings over the models: :class:`EventBus`)."""
        kept = self._wire
        if kept is not None and kept[0] is bindings:
            return kept[1], kept[2]
        wire = [terms.binding(b) for b in bindings]
        text = encode(wire)
        self._wire = (bindings, wire, text)
        return wire, text

    def socket(self) -> EventSocket:
        return EventSocket(self)

    def subscribe(self, request: Any, socket: EventSocket) -> tuple[str, list[str]]:
        """Subscribe for one socket; its events go to the socket's queue while it holds them.
        The caller checks the caps first (:meth:`over_a_cap`)."""
        if not isinstance(request, dict):
            raise InvalidArgument("'subscribe' takes an object", field="subscribe")
        patterns = request.get("patterns")
        if not isinstance(patterns, list) or not all(isinstance(p, str) for p in patterns):
            raise InvalidArgument("'patterns' must be a list of strings", field="patterns")
        models = request.get("models", ["myself"])
        if isinstance(models, str):
            models = [models]
        if not isinstance(models, list) or not all(isinstance(m, str) for m in models):
            raise InvalidArgument("'models' must be a list of model names", field="models")
        one_shot = request.get("one_shot", False)
        if not isinstance(one_shot, bool):
            raise InvalidArgument("'one_shot' must be true or false", field="one_shot")
        trigger_name = request.get("trigger", Trigger.NEW_MATCHES.value)
        try:
            trigger = Trigger(trigger_name)
        except ValueError:
            choices = ", ".join(t.value for t in Trigger)
            raise InvalidArgument(
                f"unknown trigger {trigger_name!r} (one of {choices})", field="trigger"
            ) from None

        def deliver(event: Event) -> None:
            if self._closed:
                return
            try:
                message = self._message(event)
            except Exception:  # noqa: BLE001 -- the server failed on this socket: it is told
                _log.exception("writing an event for an events socket failed")
                reason = "the server failed to write to this socket"
                self._outbox.append(partial(socket.close, CloseCode.INTERNAL_ERROR, reason))
                return
            self._outbox.append(partial(socket.put_event, message, one_shot))

        subscription = self.kb.subscribe(
            patterns, deliver, models=models, trigger=trigger, one_shot=one_shot
        )
        socket.live.add(subscription)
        self.count += 1
        return subscription, models

    def over_a_cap(self, socket: EventSocket) -> dict[str, Any] | None:
        """The ``too_many_subscriptions`` error body if one more subscription on ``socket``
        would pass the socket's or the server's cap, else ``None``."""
        per_socket = self.settings.max_ws_subscriptions_per_socket
        if len(socket.live) >= per_socket:
            return body(
                TOO_MANY,
                f"this socket already holds {per_socket} subscriptions, the most one socket may "
                "hold (max_ws_subscriptions_per_socket): unsubscribe one first",
                {"field": "subscribe", "limit": per_socket, "scope": "socket"},
            )
        per_server = self.settings.max_ws_subscriptions
        if self.count >= per_server:
            return body(
                TOO_MANY,
                f"the server already holds {per_server} subscriptions over all its sockets, the "
                "most it takes (max_ws_subscriptions)",
                {"field": "subscribe", "limit": per_server, "scope": "server"},
            )
        return None

    def close(self) -> None:
        self._closed = True
        self.kb.remove_revision_listener(self.hand_off)


def _run_all(calls: list[Callable[[], None]]) -> None:
    """Each of a revision's hand-offs, in order (on the loop); one that fails is logged, as the
    loop logs a callback that raises, and the others still run."""
    for call in calls:
        try:
            call()
        except Exception:  # noqa: BLE001 -- one socket's failure must not starve the others
            _log.exception("handing an event to an events socket failed")


@router.websocket("/events")
async def events(websocket: WebSocket) -> None:
    if not websocket_allowed(websocket):
        await websocket.send_denial_response(unauthorized_response())
        return
    hub: EventHub = websocket.app.state.hub
    await websocket.accept(subprotocol=accepted_subprotocol(websocket))
    socket = hub.socket()
    socket.websocket = websocket
    socket.sender = sender = asyncio.create_task(_send_messages(websocket, socket.queue))
    sender.add_done_callback(socket.sender_done)
    try:
        while True:
            received = await websocket.receive()
            if received["type"] == "websocket.disconnect":
                break
            text = received.get("text")
            if text is None:
                reply = body("invalid_argument", "send JSON in text messages, not binary", {})
            else:
                reply = _handle(hub, text, socket)
            if socket.close_reason is None:  # closing: nothing more is written
                await socket.queue.put(reply)
    except Exception:
        # a failure of the server's own (not of the client's input, which gets its reply): the
        # client is told with a close frame, and the error goes on up to be logged
        socket.close(CloseCode.INTERNAL_ERROR, "the server failed on this socket")
        raise
    finally:
        socket.drop_all()
        sender.cancel()
        # the sender stops when cancelled, or stopped earlier (see EventSocket.sender_done)
        await asyncio.wait({sender})
        await socket.closed()


async def _send_messages(websocket: WebSocket, queue: asyncio.Queue[dict[str, Any]]) -> None:
    while True:
        message = await queue.get()
        text = message.text if isinstance(message, EventMessage) else encode(message)
        await websocket.send_text(text)


def _handle(hub: EventHub, text: str, socket: EventSocket) -> dict[str, Any]:
    settings = hub.settings
    limit = settings.max_ws_message_bytes
    if len(text.encode("utf-8", "surrogatepass")) > limit:
        return body("too_large", f"message over the {limit} byte limit", {"limit_bytes": limit})
    if (too_deep := json_too_deep(text, settings.max_json_depth)) is not None:
        return body_of(too_deep)
    try:
        message = json.loads(text)
    except json.JSONDecodeError as error:
        return body("parse_error", f"not JSON: {error}", {"column": error.colno})
    if (where := lone_surrogate_at(message)) is not None:
        return body(
            "invalid_argument",
            f"{where or 'the message'} holds a lone surrogate (a \\ud800-\\udfff escape not "
            "part of a pair): not Unicode text",
            {"field": where},
        )
    if not isinstance(message, dict) or len(message) != 1:
        return body(
            "invalid_argument",
            "send one of {'subscribe': {...}} or {'unsubscribe': id}",
            {},
        )
    try:
        if "subscribe" in message:
            if (refusal := hub.over_a_cap(socket)) is not None:
                return refusal
            subscription, models = hub.subscribe(message["subscribe"], socket)
            return {"subscribed": subscription, "models": models}
        if "unsubscribe" in message:
            subscription = message["unsubscribe"]
            if not isinstance(subscription, str) or subscription not in socket.live:
                raise InvalidArgument(
                    f"no subscription {subscription!r} on this socket", field="unsubscribe"
                )
            hub.kb.unsubscribe(subscription)
            socket.forget(subscription)
            return {"unsubscribed": subscription}
    except OroError as error:
        return body_of(error)
    return body("invalid_argument", f"unknown request {next(iter(message))!r}", {})


# -- the text's own checks ------------------------------------------------------------------------

_SURROGATE = re.compile("[\ud800-\udfff]")
_COMPACT = (",", ":")


def lone_surrogate_at(value: Any, path: str = "") -> str | None:
    """The dotted path (``subscribe.patterns[0]``; ``""`` for the value itself) of the first
    string or key in ``value`` holding a lone surrogate, or ``None`` if there is none."""
    if isinstance(value, str):
        return path if _SURROGATE.search(value) else None
    if isinstance(value, dict):
        for key, item in value.items():
            inner = f"{path}.{key}" if path else str(key)
            if _SURROGATE.search(key):
                return wire_text(inner)
            if (found := lone_surrogate_at(item, inner)) is not None:
                return found
    elif isinstance(value, list):
        for i, item in enumerate(value):
            if (found := lone_surrogate_at(item, f"{path}[{i}]")) is not None:
                return found
    return None


def encode(message: dict[str, Any] | list[Any]) -> str:
    """``message`` as JSON text that is valid UTF-8: a lone surrogate in it (echoed input) is
    written as its escape's six characters, ``\\ud800`` (:func:`contracts.error_body.wire_safe`)."""
    text = json.dumps(message, ensure_ascii=False, separators=_COMPACT)
    if text.isascii():
        return text
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return json.dumps(wire_safe(message), ensure_ascii=False, separators=_COMPACT)
    return text
