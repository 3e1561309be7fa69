"""``WS /revisions``: every committed revision, as it commits, its changes per model.

Where ``WS /events`` answers "tell me when this pattern matches", this socket answers "tell me
everything that changes", removals included: what a viewer needs to keep a model's facts live
(``GET /models/{model}/state`` first, then each revision after its ``revision`` on top).

Protocol (JSON text messages, server to client only):

- on connect: ``{"revision": n}``, the last revision committed (``GET /health``'s);
- after each committed revision that changes one of the models asked for:
  ``{"revision": n, "time": t, "created_models": [...], "changes": {model: {"added": [...],
  "removed": [...], "inferred_added": [...], "inferred_removed": [...]}}}`` (sorted statements,
  only the models asked for, only those it changed).

The query parameter ``models`` (``?models=PATRICK,myself``) names the models to follow (model
names, comma-separated; default: every model); a name that is no model name closes the socket
with 1008 and the reason naming it. A message from the client is answered with an
``invalid_argument`` error (this socket takes nothing). A reader that falls behind (its queue
over ``max_ws_queued_messages``) is closed with 1008, reason ``send queue over N messages``; it
can connect again and start from ``/state``. With a token, the handshake needs it
(:func:`api.auth.websocket_allowed`: the header, or the bearer subprotocol a browser can send).
"""

from __future__ import annotations

import asyncio
from functools import partial
from typing import Any

from fastapi import APIRouter, WebSocket

from api import terms
from api.auth import accepted_subprotocol, websocket_allowed
from api.send_queue import POLICY_VIOLATION, SendQueue
from api.settings import ServerSettings
from contracts.error_body import body
from contracts.errors import OroError
from oro_server.kb import KnowledgeBase
from oro_server.types import Revision
from serving.auth import unauthorized_response
from serving.loop_calls import calls_on

router = APIRouter()


def revision_message(revision: Revision, models: frozenset[str] | None) -> dict[str, Any] | None:
    """The message of one revision for a reader of ``models`` (``None``: every model), or
    ``None`` when it changed none of them."""
    changes = {
        change.model: {
            "added": terms.statements(change.asserted.added),
            "removed": terms.statements(change.asserted.removed),
            "inferred_added": terms.statements(change.inferred.added),
            "inferred_removed": terms.statements(change.inferred.removed),
        }
        for change in revision.changes
        if change and (models is None or change.model in models)
    }
    created = [m for m in revision.created_models if models is None or m in models]
    if not changes and not created:
        return None
    return {
        "revision": revision.number,
        "time": revision.time,
        "created_models": created,
        "changes": changes,
    }


class _Reader(SendQueue):
    """One socket's queue, fed from committing threads through the loop."""

    def __init__(
        self, loop: asyncio.AbstractEventLoop, models: frozenset[str] | None, limit: int
    ) -> None:
        super().__init__(limit)
        self._calls = calls_on(loop)
        self.models = models

    def on_revision(self, revision: Revision) -> None:
        """On the committing thread: hand the revision to the loop (nothing else here;
        :func:`serving.loop_calls.calls_on`: with the other calls waiting for the loop)."""
        self._calls.post(partial(self._put, revision))

    def _put(self, revision: Revision) -> None:
        if self.overflowed:
            return
        message = revision_message(revision, self.models)
        if message is not None:
            self.put(message)


@router.websocket("/revisions")
async def revisions(websocket: WebSocket) -> None:
    if not websocket_allowed(websocket):
        await websocket.send_denial_response(unauthorized_response())
        return
    kb: KnowledgeBase = websocket.app.state.kb
    settings: ServerSettings = websocket.app.state.settings
    await websocket.accept(subprotocol=accepted_subprotocol(websocket))
    try:
        models = terms.models_asked(websocket.query_params.get("models"))
    except OroError as error:
        await websocket.close(POLICY_VIOLATION, error.message[:120])
        return
    reader = _Reader(asyncio.get_running_loop(), models, settings.max_ws_queued_messages)
    kb.add_revision_listener(reader.on_revision)
    reader.put({"revision": kb.revision})
    sender = asyncio.create_task(reader.drain(websocket))
    try:
        while True:
            received = await websocket.receive()
            if received["type"] == "websocket.disconnect":
                break
            if reader.queue.qsize() < reader.limit:  # else it is closing anyway
                reader.queue.put_nowait(
                    body("invalid_argument", "this socket only sends: it takes no message", {})
                )
    finally:
        kb.remove_revision_listener(reader.on_revision)
        sender.cancel()
        await asyncio.wait({sender})
