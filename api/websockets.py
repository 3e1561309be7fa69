"""``WS /events``: pattern subscriptions over a websocket.

Protocol (JSON text messages):

- client: ``{"subscribe": {"patterns": [...], "models": ["myself"], "one_shot": false,
  "trigger": "new_matches"}}`` → server: ``{"subscribed": "<id>", "models": [...]}``
- client: ``{"unsubscribe": "<id>"}`` → server: ``{"unsubscribed": "<id>"}``
- server, right after each change that causes it: ``{"event": "<id>", "model": "PATRICK",
  "revision": 12, "trigger": "new_matches", "bindings": [{"x": "W_BOX"}]}``
- on bad input: ``{"error": kind, "message": ..., "detail": ...}``; the socket stays open (a message
  over twice the size limit is refused by the protocol layer: the socket closes with 1009).

A closed socket drops its subscriptions. The core calls subscribers on the committing thread;
the hub hands each event to the socket's queue on the event loop, thread-safely.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from typing import Any

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse

from api import terms
from api.auth import websocket_allowed
from api.errors import body
from api.settings import ServerSettings
from oro_server.events import Event
from oro_server.exceptions import InvalidArgument, OroError
from oro_server.kb import KnowledgeBase
from oro_server.types import Trigger

router = APIRouter()


class EventHub:
    """The open sockets' subscriptions, and the hand-off from core threads to the loop."""

    def __init__(
        self, kb: KnowledgeBase, loop: asyncio.AbstractEventLoop, settings: ServerSettings
    ) -> None:
        self.kb = kb
        self.loop = loop
        self.settings = settings
        self._closed = False

    def subscribe(
        self, request: Any, queue: asyncio.Queue[dict[str, Any]], live: set[str]
    ) -> tuple[str, list[str]]:
        """Subscribe for one socket; its events go to ``queue`` while their id is in ``live``
        (checked on the loop, so that no event follows the ``unsubscribed`` reply)."""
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
            message = {
                "event": event.subscription,
                "model": event.model,
                "revision": event.revision,
                "trigger": event.trigger.value,
                "bindings": [terms.binding(b) for b in event.bindings],
            }
            if not self._closed:
                self.loop.call_soon_threadsafe(_put_if_live, queue, live, message)

        subscription = self.kb.subscribe(
            patterns, deliver, models=models, trigger=trigger, one_shot=one_shot
        )
        return subscription, models

    def close(self) -> None:
        self._closed = True


def _put_if_live(
    queue: asyncio.Queue[dict[str, Any]], live: set[str], message: dict[str, Any]
) -> None:
    if message["event"] in live:
        queue.put_nowait(message)


@router.websocket("/events")
async def events(websocket: WebSocket) -> None:
    if not websocket_allowed(websocket):
        denial = JSONResponse(
            body("unauthorized", "this server needs 'Authorization: Bearer <token>'", {}), 401
        )
        await websocket.send_denial_response(denial)
        return
    hub: EventHub = websocket.app.state.hub
    await websocket.accept()
    queue: asyncio.Queue[dict[str, Any]] = asyncio.Queue()
    mine: set[str] = set()
    sender = asyncio.create_task(_send_events(websocket, queue))
    try:
        while True:
            received = await websocket.receive()
            if received["type"] == "websocket.disconnect":
                break
            text = received.get("text")
            if text is None:
                reply = body("invalid_argument", "send JSON in text messages, not binary", {})
            else:
                reply = _handle(hub, text, queue, mine)
            await queue.put(reply)
    finally:
        for subscription in mine:
            hub.kb.unsubscribe(subscription)
        sender.cancel()
        # the sender stops when cancelled, or earlier if the client went away mid-send
        with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect):
            await sender


def _handle(
    hub: EventHub, text: str, queue: asyncio.Queue[dict[str, Any]], mine: set[str]
) -> dict[str, Any]:
    limit = hub.settings.max_ws_message_bytes
    if len(text.encode()) > limit:
        return body("too_large", f"message over the {limit} byte limit", {"limit_bytes": limit})
    try:
        message = json.loads(text)
    except json.JSONDecodeError as error:
        return body("parse_error", f"not JSON: {error}", {"column": error.colno})
    if not isinstance(message, dict) or len(message) != 1:
        return body(
            "invalid_argument",
            "send one of {'subscribe': {...}} or {'unsubscribe': id}",
            {},
        )
    try:
        if "subscribe" in message:
            subscription, models = hub.subscribe(message["subscribe"], queue, mine)
            mine.add(subscription)
            return {"subscribed": subscription, "models": models}
        if "unsubscribe" in message:
            subscription = message["unsubscribe"]
            if not isinstance(subscription, str) or subscription not in mine:
                raise InvalidArgument(
                    f"no subscription {subscription!r} on this socket", field="unsubscribe"
                )
            hub.kb.unsubscribe(subscription)
            mine.discard(subscription)
            return {"unsubscribed": subscription}
    except OroError as error:
        return body(error.kind, error.message, dict(error.detail))
    return body("invalid_argument", f"unknown request {next(iter(message))!r}", {})


async def _send_events(websocket: WebSocket, queue: asyncio.Queue[dict[str, Any]]) -> None:
    while True:
        message = await queue.get()
        await websocket.send_json(message)
