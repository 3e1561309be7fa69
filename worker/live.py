"""Live perception input: frames over HTTP and a websocket, into one geometry worker.

::

    POST /frames   one frame (JSON, below)   -> {"time": t, "changes": {model: {"added": [...],
                                                                            "removed": [...]}}}
    WS   /frames   frames as JSON text messages, each answered, in order, with its changes,
                   as coalesced, or with an error; the socket stays open after a bad frame
    POST /tell     {"agent": "PATRICK", "object": "W_BOX", "private": false}: inform /
                   contradict (the agent now believes the robot's position of the object, and
                   who is within hearing, unless ``private``, believes it and that he does:
                   :mod:`geometry.announcements`); answered like a frame
    GET  /state    {"time": the last frame's time (null before the first), "frames": how many
                   times the worker applied frames, "coalesced": how many frames were folded
                   into a later one, "waiting": how many wait for the worker, "present": the
                   agents present}
    POST /actions  {"agent": "PATRICK", "action": "go_to" | "pick" | "throw", "object": "W_BOX",
                   "target": null | a container}: scenario mode, the action simulated as
                   perception would report it (:mod:`geometry.simulation.scenario_mode`); answered
                   like a frame, with the net changes of its frames; refused: 400 ``invalid_action``
                   (``detail``: ``agent``, ``action``, ``field``), nothing changed

A frame::

    {"time": 12.5,
     "objects": {"W_BOX": {"position": [0.6, -0.25, 0.81], "orientation": [0, 0, 0, 1]}},
     "agents": {"PATRICK": {"body": {"position": [...], "orientation": [...]},
                            "head": {"position": [...], "orientation": [...]},
                            "present": true}},
     "removed": ["B_BOX"],
     "containers": {"PINK_TRASHBIN": "closed"}}

Units and axes are :mod:`geometry.types`'s (metres, right-handed, z up, quaternions
``[x, y, z, w]``, the gaze along the head's +x). What a frame leaves out is carried over, as in
:class:`~geometry.types.Frame`: an entity not listed keeps its pose, an agent not listed its state;
within an entry, an ``orientation`` left out keeps the last one (identity for an entity never
placed; the body's for a head never given), an agent's ``body``, ``head`` or ``present`` left out
keeps the last (an agent never seen needs its body and head; ``present`` defaults to true);
a container not in ``containers`` keeps its state (``open`` or ``closed``: an open one shows what
is in it, :mod:`geometry.scene.containers`).

Errors are the server's ``{"error", "message", "detail"}``: a request of the wrong shape (a
missing field, an unknown one, a string for a number) is 422 ``schema``, each problem naming its
field (``objects.W_BOX.position.0``); a frame the worker refuses (an unknown id, a NaN, a
quaternion that is not unit, a time going back) is 400 ``invalid_frame`` naming the entity and
the field (``detail``: ``entity``, ``field``, ``time``); a body nested deeper than the depth limit
is 400 ``json_too_deep`` (:func:`contracts.limits.json_too_deep`), before it is parsed. Either way
the worker is left exactly as it was. On the websocket the same bodies come back as messages.
An error body echoing what was sent can always be encoded (a lone surrogate, JSON's
``"\\ud800"``, comes back escaped: :func:`contracts.error_body.body`).

When frames come faster than the worker takes them, the worker takes every frame waiting at
once and applies them as one (:mod:`worker.frame_queue`): the newest is answered with the
changes of them all, each older one, in its turn, with ``{"time": its time, "changes": {},
"coalesced_into": the newest's time}``; a frame refused among them still gets its own error.
The websocket reads its messages as they come (its keepalive pings are answered whatever the
backlog); a client that leaves more than :data:`MAX_WAITING_FRAMES` frames unanswered (it does not
read its answers) is no longer read from until it does.

The worker is not thread-safe and its calls are CPU work: :class:`LiveWorker` runs every call on
one thread of its own, in the order they came, off the event loop. Beside the worker it keeps
scenario mode's :class:`~geometry.simulation.scenario_mode.Simulation` (who holds what, and the
Algorithm 2 shadow of a worker on Algorithm 1), which takes every frame and tell the worker takes.

:func:`create_live_app` is the stand-alone app (``oro worker --listen``, through
:func:`serve_live`); :func:`live_router` the same endpoints for another app to mount
(``oro serve --scenario`` mounts them under ``/geometry``, see :mod:`api.geometry`).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import os
import sys
from collections.abc import AsyncIterator, Awaitable, Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Annotated, Any, Literal, TypeVar

import uvicorn
from fastapi import APIRouter, Depends, FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.requests import HTTPConnection

from clients import OroClientError
from contracts.error_body import body, body_of, schema_body
from contracts.errors import BadGateway, OroError
from contracts.facts import fact_text
from contracts.limits import (
    DEFAULT_MAX_BODY_BYTES,
    DEFAULT_MAX_JSON_DEPTH,
    DEFAULT_MAX_WAITING_FRAMES,
    json_too_deep,
)
from geometry.exceptions import InvalidFrame
from geometry.simulation.actions import ActionRequest, ActionSettings
from geometry.simulation.scenario_mode import ActionIn, Simulation, retimed
from geometry.types import (
    IDENTITY,
    AgentState,
    ContainerState,
    FactChanges,
    Frame,
    Pose,
    Scene,
    World,
)
from geometry.worker import FrameResult, Worker
from serving import errors, responses
from serving.auth import TokenGuard, token_matches, unauthorized, unauthorized_response
from serving.body_limit import BodyLimit
from serving.head import HeadAsGet
from serving.http_protocol import HttpProtocol
from worker.frame_queue import Coalesced, FrameQueue, Outcome, fold

_log = logging.getLogger(__name__)

__all__ = [
    "ActionIn",
    "AgentIn",
    "FrameIn",
    "FrameOut",
    "LiveWorker",
    "PoseIn",
    "TellIn",
    "create_live_app",
    "frame_json",
    "live_router",
    "serve_live",
    "to_frame",
]

T = TypeVar("T")

#: the largest request body the stand-alone app accepts, bytes
MAX_BODY_BYTES = DEFAULT_MAX_BODY_BYTES
#: the largest websocket message, bytes
MAX_MESSAGE_BYTES = 1024 * 1024
#: the deepest a request body or websocket message may nest, levels
MAX_JSON_DEPTH = DEFAULT_MAX_JSON_DEPTH
#: the most frames one websocket may have sent and not had answered before it is no longer read
MAX_WAITING_FRAMES = DEFAULT_MAX_WAITING_FRAMES


# --- the wire's shapes -------------------------------------------------------------------------


class _Strict(BaseModel):
    """Unknown fields refused, no coercion (``"1"`` is not a number, ``"yes"`` not a boolean)."""

    model_config = ConfigDict(extra="forbid", strict=True)


Position = Annotated[list[float], Field(min_length=3, max_length=3)]
Orientation = Annotated[list[float], Field(min_length=4, max_length=4)]


class PoseIn(_Strict):
    """A pose: ``position`` ``[x, y, z]`` in metres, ``orientation`` ``[x, y, z, w]``."""

    position: Position
    orientation: Orientation | None = None


class AgentIn(_Strict):
    """An agent's state; what is left out is carried over from its last state."""

    body: PoseIn | None = None
    head: PoseIn | None = None
    present: bool | None = None


class FrameIn(_Strict):
    """One perception frame (see the module's documentation)."""

    time: float
    objects: dict[str, PoseIn] = Field(default_factory=dict)
    agents: dict[str, AgentIn] = Field(default_factory=dict)
    removed: list[str] = Field(default_factory=list)
    containers: dict[str, Literal["open", "closed"]] = Field(default_factory=dict)


class TellIn(_Strict):
    """Inform or contradict: ``agent`` now believes the robot's position of ``object``; said
    in public (``private`` false, the default), whoever is present within hearing learns it
    too, and each believes the others heard; in private, only ``agent`` hears it."""

    agent: str
    object: str
    private: bool = False


class ChangesOut(BaseModel):
    added: list[str]
    removed: list[str]


class FrameOut(BaseModel):
    """What a frame (or a tell) changed: per model, the facts gained and lost (only the models
    that changed; none when nothing did). A frame folded into a later one (it came while the
    worker was busy, and so did a newer one) has no changes of its own: ``coalesced_into`` is
    the time of the frame whose answer carries them."""

    time: float
    changes: dict[str, ChangesOut]
    coalesced_into: float | None = None


class StateOut(BaseModel):
    time: float | None
    #: how many times the worker applied frames (a batch folded into one counts once)
    frames: int
    #: frames folded into a later one since the start (:mod:`worker.frame_queue`)
    coalesced: int = 0
    #: frames received and not yet taken by the worker
    waiting: int = 0
    present: list[str]


def frame_out(result: Outcome) -> dict[str, Any]:
    """A :class:`FrameResult` as :class:`FrameOut`'s JSON (facts sorted); a
    :class:`~worker.frame_queue.Coalesced` frame with no changes and the frame it went into."""
    if isinstance(result, Coalesced):
        return {"time": result.time, "changes": {}, "coalesced_into": result.into}
    return {
        "time": result.time,
        "changes": {model: _changes(c) for model, c in sorted(result.changes.items())},
    }


def _changes(change: FactChanges) -> dict[str, list[str]]:
    return {
        "added": sorted(map(fact_text, change.added)),
        "removed": sorted(map(fact_text, change.removed)),
    }


# --- from the wire to a frame ------------------------------------------------------------------


def _missing(time: float, agent: str, part: str) -> InvalidFrame:
    where = f"agents[{agent!r}].{part}"
    reason = "missing, and there is no earlier state to carry over"
    return InvalidFrame(
        f"frame at t={time}: {agent}: {where}: {reason}", entity=agent, field=where, time=time
    )


def _pose(given: PoseIn, previous: Pose | None, default: Pose | None = None) -> Pose:
    p = given.position
    if given.orientation is not None:
        q = given.orientation
        return Pose((p[0], p[1], p[2]), (q[0], q[1], q[2], q[3]))
    kept = previous or default
    return Pose((p[0], p[1], p[2]), IDENTITY if kept is None else kept.orientation)


def _pose_json(pose: Pose) -> dict[str, list[float]]:
    return {"position": list(pose.position), "orientation": list(pose.orientation)}


def frame_json(frame: Frame) -> dict[str, Any]:
    """A :class:`~geometry.types.Frame` as the wire's JSON (what ``POST /frames`` takes): every
    pose in full, so nothing is carried over."""
    return {
        "time": frame.time,
        "objects": {ident: _pose_json(pose) for ident, pose in frame.objects.items()},
        "agents": {
            agent: {"body": _pose_json(s.body), "head": _pose_json(s.head), "present": s.present}
            for agent, s in frame.agents.items()
        },
        "removed": sorted(frame.removed),
        "containers": {ident: state.value for ident, state in frame.containers.items()},
    }


def to_frame(data: FrameIn, world: World | None, scene: Scene) -> Frame:
    """The :class:`~geometry.types.Frame` a wire frame means after ``world`` (what it leaves out
    carried over, see the module's documentation). Raises :class:`InvalidFrame` for an agent
    never seen whose body or head is missing; every other check is the worker's
    (:func:`geometry.scene.frames.validate_frame`), ids it does not know included."""
    objects_before: Mapping[str, Pose] = {} if world is None else world.objects
    agents_before: Mapping[str, AgentState] = {} if world is None else world.agents
    objects = {
        ident: _pose(pose, objects_before.get(ident)) for ident, pose in data.objects.items()
    }
    agents: dict[str, AgentState] = {}
    for ident, given in data.agents.items():
        previous = agents_before.get(ident)
        if ident not in scene.agents and previous is None:
            # let the frame check refuse the id itself (it names what the id is, if anything)
            placeholder = Pose((0.0, 0.0, 0.0))
            agents[ident] = AgentState(placeholder, placeholder, bool(given.present))
            continue
        if given.body is not None:
            body_pose = _pose(given.body, None if previous is None else previous.body)
        elif previous is not None:
            body_pose = previous.body
        else:
            raise _missing(data.time, ident, "body")
        if given.head is not None:
            head = _pose(given.head, None if previous is None else previous.head, body_pose)
        elif previous is not None:
            head = previous.head
        else:
            raise _missing(data.time, ident, "head")
        present = given.present
        if present is None:
            present = True if previous is None else previous.present
        agents[ident] = AgentState(body_pose, head, present)
    return Frame(
        time=data.time,
        objects=objects,
        agents=agents,
        removed=frozenset(data.removed),
        containers={ident: ContainerState(state) for ident, state in data.containers.items()},
    )


# --- the worker, on one thread -----------------------------------------------------------------


class LiveWorker:
    """A :class:`~geometry.worker.Worker` behind one thread: every call runs there, in order.

    ``actions``: the simulated actions' settings (their frames' time step included)."""

    def __init__(self, worker: Worker, *, actions: ActionSettings | None = None) -> None:
        self.worker = worker
        #: frames applied since this wrapper was made (or :meth:`replace`): simulated ones too
        self.frames = 0
        #: scenario mode's state beside the worker
        self.simulation = Simulation.of(worker, actions)
        #: called on the worker's thread with the worker after each frame and each tell
        #: (what a viewer of the beliefs follows); they must be quick and must not raise
        self.observers: list[Callable[[Worker], None]] = []
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="oro-geometry")
        self._frames: FrameQueue[FrameIn] = FrameQueue(self._pool, self._apply_batch)

    @property
    def coalesced(self) -> int:
        """Frames folded into a later one since this wrapper was made."""
        return self._frames.coalesced

    def run(self, call: Callable[[Worker], T]) -> asyncio.Future[T]:
        """``call(worker)`` on the worker's thread, after every call and frame submitted before
        this one (on the event loop; submitted now: await the answer)."""
        loop = asyncio.get_running_loop()
        future = loop.run_in_executor(self._pool, lambda: call(self.worker))
        self._frames.cut()
        return future

    def apply(self, frame: Frame, perceived: World | None = None) -> FrameResult:
        """One frame into the worker, then the simulation (on the worker's thread);
        ``perceived``: the world the frame leads to, when the caller built it already
        (:meth:`Worker.process`)."""
        result = self.worker.process(frame, perceived=perceived)
        self.frames += 1
        self.simulation.observe(self.worker, frame)
        for observer in self.observers:
            observer(self.worker)
        return result

    def submit(self, data: FrameIn) -> asyncio.Future[Outcome]:
        """Queue a frame (on the event loop, in the order frames are to be applied); its outcome
        once the worker took it (:mod:`worker.frame_queue`): its changes, coalesced, or the
        error refusing it."""
        return self._frames.put(data)

    async def process(self, data: FrameIn) -> Outcome:
        return await self.submit(data)

    def _apply_batch(self, batch: Sequence[FrameIn]) -> list[Outcome | Exception]:
        """The frames waiting, on the worker's thread: one applied as it is, several folded
        into one (:func:`~worker.frame_queue.fold`)."""
        worker = self.worker
        if len(batch) == 1:
            try:
                return [self.apply(to_frame(batch[0], worker.world, worker.scene))]
            except Exception as error:  # noqa: BLE001 -- the frame's answer
                return [error]
        folded = fold(
            batch,
            worker.world,
            worker.scene,
            worker.settings,
            lambda data, world: to_frame(data, world, worker.scene),
        )
        outcomes: list[Outcome | Exception | None] = [
            folded.refused.get(i) for i in range(len(batch))
        ]
        if folded.frame is not None:
            try:
                result = self.apply(folded.frame, folded.world)
            except Exception as error:  # noqa: BLE001 -- the answer of every frame it holds
                for i in folded.held:
                    outcomes[i] = error
            else:
                *older, newest = folded.held
                for i in older:
                    outcomes[i] = Coalesced(batch[i].time, result.time)
                outcomes[newest] = result
        assert all(o is not None for o in outcomes)
        return [o for o in outcomes if o is not None]

    async def tell(self, agent: str, obj: str, *, private: bool = False) -> FrameResult:
        def told(worker: Worker) -> FrameResult:
            result = worker.tell(agent, obj, private=private)
            self.simulation.told(agent, obj, private=private)
            for observer in self.observers:
                observer(worker)
            return result

        return await self.run(told)

    async def act(self, request: ActionRequest) -> FrameResult:
        """The action simulated (:func:`geometry.simulation.actions.perform`) and its frames
        applied: their net changes. :class:`~geometry.exceptions.InvalidAction` changes nothing; a
        sink that fails on one of its frames (a walk has two) leaves the frames before it
        applied."""

        def act(worker: Worker) -> FrameResult:
            outcome = self.simulation.plan(worker, request)
            return self.simulation.run(worker, outcome.frames, self.apply, outcome.actors)

        return await self.run(act)

    async def play(self, frames: Sequence[Frame]) -> FrameResult:
        """Scripted frames now: re-timed to follow the worker's last frame (the gaps between
        them kept), then applied; their net changes (a frame refused, or a sink failing, stops
        the play there: the frames before it stay applied)."""

        def play(worker: Worker) -> FrameResult:
            after = None if worker.world is None else worker.world.time
            now = retimed(frames, after, self.simulation.settings.time_step_s)
            return self.simulation.run(worker, now, self.apply)

        return await self.run(play)

    async def state(self) -> StateOut:
        """The last frame's time, the frames applied and coalesced, those waiting, who is
        present: answered at once, on the event loop (not behind the frames waiting), as of the
        last frame the worker finished (one being applied meanwhile may be counted already)."""
        world = self.worker.world
        present = [] if world is None else sorted(a for a, s in world.agents.items() if s.present)
        return StateOut(
            time=None if world is None else world.time,
            frames=self.frames,
            coalesced=self.coalesced,
            waiting=self._frames.waiting,
            present=present,
        )

    def replace(self, worker: Worker, frames: int = 0) -> None:
        """Use ``worker`` from now on, with a new simulation (nobody holds anything; see
        :meth:`Simulation.of` for a worker on Algorithm 1 that has taken frames already; call it
        on the worker's thread, through :meth:`run`)."""
        self.worker = worker
        self.frames = frames
        self.simulation = Simulation.of(worker, self.simulation.settings)

    def restart(self, worker: Worker, frames: Iterable[Frame]) -> int:
        """``worker`` (new, no frame yet) and a new simulation take ``frames``, then replace the
        current ones; how many frames. If one fails, the current worker stays (on the worker's
        thread, through :meth:`run`)."""
        previous = (self.worker, self.frames, self.simulation)
        self.worker, self.frames = worker, 0
        self.simulation = Simulation.of(worker, previous[2].settings)
        try:
            for frame in frames:
                self.apply(frame)
        except BaseException:
            self.worker, self.frames, self.simulation = previous
            raise
        return self.frames

    def close(self) -> None:
        """Stop the thread (after the call running, if any; the queued ones are dropped)."""
        self._pool.shutdown(wait=True, cancel_futures=True)


# --- the endpoints -----------------------------------------------------------------------------


class KnowledgeServerRefused(BadGateway):
    """The knowledge server behind a client sink refused the facts (``detail``:
    ``server_error``, its kind, and ``server_status``)."""

    kind = "knowledge_server"


def _client_error(error: OroClientError) -> KnowledgeServerRefused:
    """The knowledge server behind a client sink failed: 502, with its answer."""
    return KnowledgeServerRefused(
        f"the knowledge server refused the facts: {error.message}",
        server_error=error.kind,
        server_status=error.status,
    )


_NOT_RUNNING = (503, "no geometry worker is running")
#: what a frame, a tell or an action may answer besides its changes
_FRAME_ERRORS = responses.errors(
    (400, "refused: `invalid_frame` or `invalid_action`, naming the entity and the field"),
    413,
    422,
    (502, "the knowledge server behind the worker refused its facts"),
    _NOT_RUNNING,
)


def live_router(
    get: Callable[[HTTPConnection], LiveWorker],
    *,
    dependencies: Sequence[Any] = (),
    authorize: Callable[[WebSocket], bool] | None = None,
    max_message_bytes: int = MAX_MESSAGE_BYTES,
    max_json_depth: int = MAX_JSON_DEPTH,
    max_waiting_frames: int = MAX_WAITING_FRAMES,
) -> APIRouter:
    """The live endpoints, over the worker ``get(request)`` returns (it may raise
    :class:`~contracts.errors.OroError`, e.g. 503 while there is none). ``dependencies``: of the
    HTTP routes (a token check); ``authorize``: whether a websocket may connect;
    ``max_message_bytes``, ``max_json_depth``: what a websocket message may be (the HTTP
    bodies' limits are the app's :class:`~serving.body_limit.BodyLimit`);
    ``max_waiting_frames``: the messages a websocket may have unanswered before it is no longer
    read from (the module docstring)."""
    router = APIRouter(tags=["geometry"])
    guard = list(dependencies)

    # the answers are sent as built (FrameOut documents them): no second validation
    @router.post(
        "/frames",
        response_model=FrameOut,
        dependencies=guard,
        summary="One perception frame in, every model's fact changes out",
        responses=_FRAME_ERRORS,
    )
    async def post_frame(frame: FrameIn, request: Request) -> JSONResponse:
        return await _changes_of(get(request).process(frame))

    @router.post(
        "/tell",
        response_model=FrameOut,
        dependencies=guard,
        summary="Inform or contradict an agent: it now believes the robot's position",
        responses=_FRAME_ERRORS,
    )
    async def post_tell(told: TellIn, request: Request) -> JSONResponse:
        return await _changes_of(get(request).tell(told.agent, told.object, private=told.private))

    @router.post(
        "/actions",
        response_model=FrameOut,
        dependencies=guard,
        summary="Scenario mode: an agent's action simulated, as perception would report it",
        responses=_FRAME_ERRORS,
    )
    async def post_action(action: ActionIn, request: Request) -> JSONResponse:
        return await _changes_of(get(request).act(action.request()))

    @router.get(
        "/state",
        dependencies=guard,
        summary="The last frame's time, how many frames, who is present",
        responses=responses.errors(_NOT_RUNNING),
    )
    async def get_state(request: Request) -> StateOut:
        return await get(request).state()

    @router.websocket("/frames")
    async def frames_socket(websocket: WebSocket) -> None:
        if authorize is not None and not authorize(websocket):
            await websocket.send_denial_response(unauthorized_response())
            return
        try:
            live = get(websocket)
        except OroError as error:
            await websocket.send_denial_response(errors.response_of(error))
            return
        await websocket.accept()
        # every message is read as it comes and queued for the worker; its answer waits here,
        # in order, for the writer (the module docstring)
        answers: asyncio.Queue[Answer] = asyncio.Queue(max_waiting_frames)
        writer = asyncio.create_task(_write_answers(websocket, answers))
        try:
            while True:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    break
                text = message.get("text")
                answer: Answer
                if text is None:
                    answer = body("invalid_argument", "send JSON in text messages, not binary", {})
                else:
                    answer = _answer(live, text, max_message_bytes, max_json_depth)
                if not await _queued(answer, answers, writer):
                    _forget(answer)
                    break  # the writer stopped: the client went away
        finally:
            writer.cancel()
            with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect):
                await writer
            while not answers.empty():  # the client went away: nobody reads these answers
                _forget(answers.get_nowait())

    return router


#: a websocket message's answer: an error body at once, or the frame's outcome to come
Answer = dict[str, Any] | asyncio.Future[Outcome]


def _forget(answer: Answer) -> None:
    """An answer nobody will send (the client went away): a frame's outcome to come is
    cancelled (the worker applies the frame all the same: :mod:`worker.frame_queue`), one that
    came is dropped, its error, if any, never raised."""
    if isinstance(answer, dict):
        return
    if not answer.done():
        answer.cancel()
    elif not answer.cancelled():
        answer.exception()  # retrieved: asyncio does not log it as never retrieved


async def _queued(
    answer: Answer, answers: asyncio.Queue[Answer], writer: asyncio.Task[None]
) -> bool:
    """``answer`` queued for the writer, once there is room (``False``: the writer stopped)."""
    if writer.done():
        return False
    if not answers.full():
        answers.put_nowait(answer)
        return True
    putting = asyncio.ensure_future(answers.put(answer))
    await asyncio.wait({putting, writer}, return_when=asyncio.FIRST_COMPLETED)
    if putting.done():
        return True
    putting.cancel()
    return False


async def _write_answers(websocket: WebSocket, answers: asyncio.Queue[Answer]) -> None:
    """Send each message's answer as it comes, in the order the messages came. A frame's
    outcome is awaited here, in this task: its answer is written as soon as the loop runs the
    call that settles it (no task between them)."""
    while True:
        answer = await answers.get()
        await websocket.send_json(answer if isinstance(answer, dict) else await _outcome(answer))


async def _changes_of(call: Awaitable[Outcome]) -> JSONResponse:
    """An HTTP answer: what a frame, a tell or an action changed (the sink's failure, the
    knowledge server's error, mapped)."""
    try:
        result = await call
    except OroClientError as error:
        raise _client_error(error) from error
    return JSONResponse(frame_out(result))


def _answer(live: LiveWorker, text: str, limit: int, max_depth: int) -> Answer:
    """One websocket message, read and queued for the worker now (on the loop, so frames are
    queued in the order they came); its answer: an error body (a message over the size limit,
    nested deeper than ``max_depth``, not JSON, of the wrong shape), or the frame's outcome to
    await (its changes, coalesced, or the error refusing it: :func:`_outcome`)."""
    if len(text.encode("utf-8", "surrogatepass")) > limit:
        return body("too_large", f"message over the {limit} byte limit", {"limit_bytes": limit})
    too_deep = json_too_deep(text, max_depth)
    if too_deep is not None:
        return body_of(too_deep)
    try:
        data = _frame_in(text)
    except json.JSONDecodeError as error:
        return body("parse_error", f"not JSON: {error}", {"column": error.colno})
    except ValidationError as error:
        return schema_body(error.errors(include_url=False))
    return live.submit(data)


def _frame_in(text: str) -> FrameIn:
    """The frame a message holds: parsed and validated in one pass (pydantic's JSON parser);
    a message it refuses is read again the plain way (``json.loads``, then the model), whose
    errors are the ones answered (:class:`json.JSONDecodeError`, or
    :class:`~pydantic.ValidationError`): a lone surrogate, which the fast parser refuses, is
    then read as Python's ``json`` reads it."""
    try:
        return FrameIn.model_validate_json(text)
    except ValidationError:
        return FrameIn.model_validate(json.loads(text))


async def _outcome(outcome: Awaitable[Outcome]) -> dict[str, Any]:
    """A queued frame's answer: its changes (or coalesced), or the error refusing it; a failure
    no error of the project names is logged and answered ``internal`` (the socket's later
    answers still go: the client waiting on this one is not left waiting)."""
    try:
        return frame_out(await outcome)
    except OroError as error:
        return body_of(error)
    except OroClientError as error:
        return body_of(_client_error(error))
    except Exception as error:  # noqa: BLE001 -- answered, and the writer carries on
        _log.exception("a frame failed")
        return body("internal", f"the frame failed: {type(error).__name__}: {error}", {})


# --- the stand-alone app -----------------------------------------------------------------------


def create_live_app(
    worker: Worker,
    *,
    token: str | None = None,
    max_body_bytes: int = MAX_BODY_BYTES,
    max_message_bytes: int = MAX_MESSAGE_BYTES,
    max_json_depth: int = MAX_JSON_DEPTH,
    max_waiting_frames: int = MAX_WAITING_FRAMES,
) -> FastAPI:
    """The live endpoints at the root, over ``worker``, plus ``GET /health``. With a ``token``,
    every request and the websocket need ``Authorization: Bearer <token>``, checked first, as
    the server checks it (:class:`~serving.auth.TokenGuard`: without it, any path and any method
    is 401, no 404 or 405); ``HEAD`` is answered wherever ``GET`` is
    (:class:`~serving.head.HeadAsGet`); a body to a JSON route must be JSON, in UTF-8
    (:class:`~serving.body_limit.BodyLimit`)."""
    live = LiveWorker(worker)

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        try:
            yield
        finally:
            live.close()

    def token_ok(connection: HTTPConnection) -> bool:
        return token_matches(token, connection.headers.get("authorization"))

    async def check_token(request: Request) -> None:
        if not token_ok(request):
            raise unauthorized()

    app = FastAPI(
        title="oro-shoes geometry worker",
        summary="Perception frames in; each agent's fact changes out, into a knowledge server.",
        version="0.1.0",
        lifespan=lifespan,
    )
    app.state.live = live
    errors.install(app)
    # the last added runs first: HEAD as GET, the token, then the body limit (as the server's)
    app.add_middleware(BodyLimit, max_bytes=max_body_bytes, max_json_depth=max_json_depth)
    if token:
        app.add_middleware(TokenGuard, token=token)
    app.add_middleware(HeadAsGet)
    guard = [Depends(check_token)] if token else []
    router = live_router(
        lambda connection: live,
        dependencies=guard,
        authorize=token_ok,
        max_message_bytes=max_message_bytes,
        max_json_depth=max_json_depth,
        max_waiting_frames=max_waiting_frames,
    )
    responses.describe_json_bodies(router.routes)  # the body limit's 415
    app.include_router(router, responses=responses.app_wide(bool(token)))

    @app.get(
        "/health",
        summary="Whether the worker answers",
        dependencies=guard,
        responses=responses.app_wide(bool(token)),
    )
    async def health() -> StateOut:
        return await live.state()

    return app


def serve_live(
    worker: Worker, host: str = "127.0.0.1", port: int = 6971, *, token: str | None = None
) -> None:
    """Serve :func:`create_live_app` on uvicorn until stopped (``oro worker --listen``).

    :param token: required on every endpoint; default: ``ORO_TOKEN`` from the environment, as
        ``oro serve`` reads it (none: a warning when ``host`` is beyond loopback)
    """
    if token is None:
        token = os.environ.get("ORO_TOKEN") or None
    if token is None and host not in ("127.0.0.1", "localhost", "::1"):
        print(
            f"warning: live frames on {host} without a token: anyone who can reach this address"
            " can send frames (set ORO_TOKEN)",
            file=sys.stderr,
        )
    config = uvicorn.Config(
        create_live_app(worker, token=token),
        host=host,
        port=port,
        http=HttpProtocol,  # httptools, its own refusals in JSON (414 past the URL limit)
        ws="websockets-sansio",
        ws_max_size=2 * MAX_MESSAGE_BYTES,
        ws_per_message_deflate=False,  # frames are small: compressing costs more than it saves
        log_level="warning",
    )
    uvicorn.Server(config).run()
