"""The activity log: what the robot's programs say and do, for a viewer and any other client.

A client that talks or acts for the robot (``oro demo``'s dialogue, planner and executive, or a
robot's own) posts what happens as entries; a viewer reads them, live. The log is the server's
memory only: the last :data:`KEPT` entries, numbered from 1 in the order they came, gone when
the server stops (the models' history is where facts are kept).

    POST /activity   ``{"entries": [{"kind", "text", "who"?, "to"?}, ...]}`` (1 to
                     :data:`MOST_PER_POST`): appended in order; the answer is the entries as kept
                     (with their ``number`` and ``time``, epoch seconds)
    GET  /activity   ``?after=n``: the entries kept numbered above ``n`` (default: all kept), and
                     ``last``, the number of the last entry ever appended (0: none)
    WS   /activity   on connect ``{"entries": [...all kept], "last": n}``, then for each post
                     ``{"entries": [...the new ones], "last": n}``; a message from the client is
                     answered with an ``invalid_argument`` error (this socket takes nothing); a
                     reader that falls behind (``max_ws_queued_messages``) is closed with 1008

An entry's ``kind`` (:class:`ActivityKind`) says what it is: a line of dialogue (``said``: ``who``
says it, to ``to``), a plan (``plan``: its text, one step a line), an executed step (``step``:
its outcome, ``who`` the agent acting), or a step of the story played (``story``). With a token,
every route needs it (the websocket as ``/revisions`` does: :func:`api.auth.websocket_allowed`).
"""

from __future__ import annotations

import asyncio
import enum
import time
from collections import deque
from collections.abc import Sequence
from typing import Annotated, Any, Final

from fastapi import APIRouter, FastAPI, Query, Request, WebSocket
from pydantic import BaseModel, ConfigDict, Field

from api.auth import accepted_subprotocol, websocket_allowed
from api.responses import errors
from api.send_queue import SendQueue
from api.settings import ServerSettings
from contracts.error_body import body
from contracts.limits import ACTIVITY_ENTRIES_PER_POST, ACTIVITY_TEXT_CHARS
from serving.auth import unauthorized_response
from serving.responses import Responses, describe_json_bodies

__all__ = ["KEPT", "ActivityKind", "ActivityLog", "install"]

#: how many entries the log keeps (the oldest go first)
KEPT: Final = 1000
#: the most entries one post may hold
MOST_PER_POST: Final = ACTIVITY_ENTRIES_PER_POST
#: the longest text of an entry, characters
LONGEST_TEXT: Final = ACTIVITY_TEXT_CHARS


class ActivityKind(enum.StrEnum):
    """What an entry is."""

    #: a line of dialogue: ``who`` says ``text`` to ``to``
    SAID = "said"
    #: a plan: its text, one step a line
    PLAN = "plan"
    #: a step executed (or skipped, or failed): its outcome; ``who``: the agent acting
    STEP = "step"
    #: a step of the story played (a scenario's step: its name and what happens)
    STORY = "story"


Name = Annotated[str, Field(min_length=1, max_length=100)]


class EntryIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    kind: ActivityKind
    text: Annotated[str, Field(min_length=1, max_length=LONGEST_TEXT)]
    #: who says it, or acts
    who: Name | None = None
    #: to whom it is said
    to: Name | None = None


class Entry(EntryIn):
    #: its place in the log, from 1
    number: int
    #: when the server appended it, epoch seconds
    time: float


class PostIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    entries: Annotated[list[EntryIn], Field(min_length=1, max_length=MOST_PER_POST)]


class EntriesOut(BaseModel):
    entries: list[Entry]
    #: the number of the last entry ever appended (0: none yet)
    last: int


class ActivityLog:
    """The last :data:`KEPT` entries, and the readers told of each new one. Used on the
    server's event loop only."""

    def __init__(self, kept: int = KEPT) -> None:
        self._entries: deque[Entry] = deque(maxlen=kept)
        self.last = 0
        self._readers: set[SendQueue] = set()

    def append(self, entries: Sequence[EntryIn]) -> list[Entry]:
        """Append ``entries`` in order, numbered; every reader gets them."""
        now = time.time()
        added = []
        for entry in entries:
            self.last += 1
            added.append(Entry(**entry.model_dump(), number=self.last, time=now))
        self._entries.extend(added)
        message = EntriesOut(entries=added, last=self.last).model_dump(mode="json")
        for reader in self._readers:
            reader.put(message)
        return added

    def after(self, number: int) -> list[Entry]:
        """The entries kept numbered above ``number``."""
        return [entry for entry in self._entries if entry.number > number]

    def follow(self, reader: SendQueue) -> None:
        self._readers.add(reader)

    def forget(self, reader: SendQueue) -> None:
        self._readers.discard(reader)


def _log(app: Any) -> ActivityLog:
    log: ActivityLog = app.state.activity
    return log


def rest_router() -> APIRouter:
    routes = APIRouter(tags=["activity"])

    @routes.post(
        "/activity",
        summary="Append what the robot's programs said or did (dialogue, plans, steps)",
        responses=errors(413, 422),
    )
    async def post_activity(request: Request, posted: PostIn) -> EntriesOut:
        log = _log(request.app)
        return EntriesOut(entries=log.append(posted.entries), last=log.last)

    @routes.get(
        "/activity",
        summary="The activity entries kept, those after `after`",
        responses=errors(422),
    )
    async def get_activity(
        request: Request,
        after: Annotated[int, Query(ge=0, description="give the entries numbered above it")] = 0,
    ) -> EntriesOut:
        log = _log(request.app)
        return EntriesOut(entries=log.after(after), last=log.last)

    return routes


socket_router = APIRouter()


@socket_router.websocket("/activity")
async def activity_socket(websocket: WebSocket) -> None:
    if not websocket_allowed(websocket):
        await websocket.send_denial_response(unauthorized_response())
        return
    log = _log(websocket.app)
    settings: ServerSettings = websocket.app.state.settings
    await websocket.accept(subprotocol=accepted_subprotocol(websocket))
    reader = SendQueue(settings.max_ws_queued_messages)
    reader.put(EntriesOut(entries=log.after(0), last=log.last).model_dump(mode="json"))
    log.follow(reader)
    sender = asyncio.create_task(reader.drain(websocket))
    try:
        while True:
            received = await websocket.receive()
            if received["type"] == "websocket.disconnect":
                break
            reader.put(body("invalid_argument", "this socket only sends: it takes no message", {}))
    finally:
        log.forget(reader)
        sender.cancel()
        await asyncio.wait({sender})


def install(app: FastAPI, dependencies: Sequence[Any], responses: Responses) -> None:
    """The log (``app.state.activity``) and its routes: the REST ones with the app's token
    ``dependencies``, the websocket checking the token itself."""
    app.state.activity = ActivityLog()
    routes = rest_router()
    describe_json_bodies(routes.routes)  # the body limit's 415
    app.include_router(routes, dependencies=list(dependencies), responses=responses)
    app.include_router(socket_router)
