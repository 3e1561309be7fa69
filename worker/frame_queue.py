"""Frames waiting for the worker: taken together when it is free, and applied as one.

Perception sends frames at its own rate; the worker takes longer than that when the scene is
large or the machine busy. A robot wants the newest scene, not a growing backlog, so frames are
never made to wait behind one another. The policy:

- every frame that arrives goes into the queue at once (the websocket reads its messages as they
  come, so the protocol's keepalive pings and pongs are read too, whatever the backlog);
- when the worker's thread is free it takes *every* frame waiting as one batch. One frame alone
  is applied as it always was. Several are folded (:func:`fold`): each is read and checked in
  turn against the world the ones before it lead to (what it leaves out carried over from them),
  exactly as if each had been applied; a frame refused gets its own error and changes nothing;
  the others become one frame, the newest's time, that leads the worker to the same world. The
  worker then runs once, on the world the fold built (:attr:`Folded.world`): sight, relations,
  beliefs and the knowledge base's revision are done for that world alone;
- the newest frame of the batch is answered with the changes of the whole batch; each older one
  is answered, in its turn, as *coalesced* (:class:`Coalesced`: its time, and the time of the
  frame whose answer carries its changes). Nothing a frame says is lost: its poses and states are
  in the world the batch leads to. What is shed is the in-between: the facts that held only in
  a coalesced frame's world never reach the models, and an agent who would have seen something
  only then did not see it;
- a call that is not a frame (a tell, an action, a replay, the state) is run after the frames
  that came before it and before those that come after it: a batch never reaches past one.

Frames are not acknowledged writes until answered: an answer (changes, or coalesced) means the
frame's content is in the world the worker holds and in the models. A batch's answers go to the
event loop in one call, with what its revisions leave for the loop (their events: the worker's
thread holds them, :meth:`serving.loop_calls.LoopCalls.held`), in one wake-up of the loop once
the batch is done, the answers first. The count of frames
coalesced, and of those waiting, are in ``GET /state``.

The queue is unbounded in itself; each caller bounds what it has outstanding (the websocket, its
unanswered frames: :data:`worker.live.MAX_WAITING_FRAMES`; an HTTP request, one).
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass
from functools import partial
from typing import Generic, TypeVar

from geometry.exceptions import InvalidFrame
from geometry.scene.frames import apply_frame
from geometry.settings import GeometrySettings
from geometry.types import Frame, Scene, World
from geometry.worker import FrameResult
from serving.loop_calls import calls_on

__all__ = ["Coalesced", "Folded", "FrameQueue", "Outcome", "fold"]

T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class Coalesced:
    """A frame folded into a later one: its changes are in the answer to the frame at ``into``."""

    #: this frame's time
    time: float
    #: the time of the frame whose answer carries this one's changes
    into: float


#: what a frame comes to: its changes, coalesced into a later one, or refused (the error)
Outcome = FrameResult | Coalesced


@dataclass(frozen=True, slots=True)
class Folded:
    """Frames folded into one: the frame, which of them it holds, which were refused."""

    #: leads the worker from the world before to the world after every frame held (``None``:
    #: every frame was refused)
    frame: Frame | None
    #: the indexes of the frames it holds, in order (the last is the newest)
    held: tuple[int, ...]
    #: index -> why that frame was refused
    refused: dict[int, InvalidFrame]
    #: the world after every frame held: what ``apply_frame(world before, frame)`` gives
    #: (``None`` with ``frame``)
    world: World | None = None


def fold(
    items: Sequence[T],
    world: World | None,
    scene: Scene,
    settings: GeometrySettings,
    decode: Callable[[T, World | None], Frame],
) -> Folded:
    """``items`` read in turn (``decode(item, world before it)``: the frame it means there) and
    checked against the world the ones before lead to (:func:`~geometry.scene.frames.apply_frame`,
    which refuses what the worker refuses); one frame for those accepted.

    The frame lists every entity, agent and container any of them listed, as they are in the
    world after the last, and removes what any of them removed that is not back by then:
    ``apply_frame(world, frame)`` is that world. Raises nothing but what ``decode`` raises
    besides :class:`InvalidFrame`."""
    held: list[int] = []
    refused: dict[int, InvalidFrame] = {}
    objects: dict[str, None] = {}
    agents: dict[str, None] = {}
    containers: dict[str, None] = {}
    removed: set[str] = set()
    current = world
    for i, item in enumerate(items):
        try:
            frame = decode(item, current)
            current = apply_frame(current, frame, scene, settings)
        except InvalidFrame as error:
            refused[i] = error
            continue
        held.append(i)
        objects.update(dict.fromkeys(frame.objects))
        agents.update(dict.fromkeys(frame.agents))
        containers.update(dict.fromkeys(frame.containers))
        removed.update(frame.removed)
    if current is None or not held:
        return Folded(None, (), refused)
    placed = current.objects
    folded = Frame(
        time=current.time,
        objects={ident: placed[ident] for ident in objects if ident in placed},
        agents={ident: current.agents[ident] for ident in agents},
        removed=frozenset(ident for ident in removed if ident not in placed),
        containers={ident: current.containers[ident] for ident in containers},
    )
    return Folded(folded, tuple(held), refused, current)


class _Batch(Generic[T]):
    """Frames put while no batch was running: taken together."""

    __slots__ = ("items", "taken")

    def __init__(self) -> None:
        self.items: list[tuple[T, asyncio.Future[Outcome]]] = []
        self.taken = False


def _settle(future: asyncio.Future[Outcome], outcome: Outcome | BaseException) -> None:
    if future.done():  # its caller went away (a cancelled request): the frame was applied
        return
    if isinstance(outcome, BaseException):
        future.set_exception(outcome)
    else:
        future.set_result(outcome)


def _settle_all(settled: list[tuple[asyncio.Future[Outcome], Outcome | BaseException]]) -> None:
    """A batch's outcomes, in the order its frames came (on the loop: one call a batch)."""
    for future, outcome in settled:
        _settle(future, outcome)


class FrameQueue(Generic[T]):
    """The frames waiting for one worker thread (``pool``: one thread; see the module docstring).

    ``apply``: on the worker's thread, a batch's frames in, each one's outcome out (an exception
    for a frame refused); it raising fails every frame of the batch."""

    def __init__(
        self, pool: Executor, apply: Callable[[Sequence[T]], list[Outcome | Exception]]
    ) -> None:
        self._pool = pool
        self._apply = apply
        self._lock = threading.Lock()
        self._open: _Batch[T] | None = None
        self._waiting = 0
        #: frames coalesced into a later one, since the queue was made
        self.coalesced = 0

    @property
    def waiting(self) -> int:
        """Frames put and not taken by the worker yet."""
        return self._waiting

    def put(self, item: T) -> asyncio.Future[Outcome]:
        """Queue ``item`` (on the event loop); its outcome, once the worker took it."""
        loop = asyncio.get_running_loop()
        future: asyncio.Future[Outcome] = loop.create_future()
        with self._lock:
            batch = self._open
            start = batch is None or batch.taken
            if start:
                batch = self._open = _Batch()
            assert batch is not None
            batch.items.append((item, future))
            self._waiting += 1
        if start:
            try:
                job = self._pool.submit(self._take, batch, loop)
            except RuntimeError:  # the pool is shut down: nothing will take it
                with self._lock:
                    self._open = None
                    self._waiting -= 1
                raise
            job.add_done_callback(lambda done: self._dropped(done, batch, loop))
        return future

    def cut(self) -> None:
        """A call other than a frame was just queued on the pool: the frames put from now on go
        in a batch after it."""
        with self._lock:
            self._open = None

    def _dropped(
        self, job: Future[None], batch: _Batch[T], loop: asyncio.AbstractEventLoop
    ) -> None:
        """The batch's job was cancelled (the pool shut down before it ran): so are its frames."""
        if not job.cancelled():
            return
        with self._lock:
            batch.taken = True
            items = list(batch.items)
            self._waiting -= len(items)
        for _, future in items:
            with contextlib.suppress(RuntimeError):  # the loop has closed: nobody is waiting
                loop.call_soon_threadsafe(future.cancel)

    def _take(self, batch: _Batch[T], loop: asyncio.AbstractEventLoop) -> None:
        with self._lock:
            batch.taken = True
            items = list(batch.items)
            self._waiting -= len(items)
        calls = calls_on(loop)
        # what the batch's revisions hand the loop (their events) waits for the answers
        with calls.held():
            outcomes: list[Outcome | Exception]
            try:
                outcomes = self._apply([item for item, _ in items])
            except Exception as error:  # noqa: BLE001 -- every frame of the batch is told
                outcomes = [error] * len(items)
            self.coalesced += sum(isinstance(o, Coalesced) for o in outcomes)
            settled: list[tuple[asyncio.Future[Outcome], Outcome | BaseException]] = [
                (future, outcome) for (_, future), outcome in zip(items, outcomes, strict=True)
            ]
            calls.post(partial(_settle_all, settled), first=True)
