"""The whole loop at perception rate: frames in over the websocket, every model revised, events out.

Run ``python -m bench.pipeline [--quick] [--rows N[,N...]] [--server-cpus CPUS] [--clients-cpus
CPUS]`` (pinned: ``taskset -c 1 python -m bench.pipeline``; ``--rows 1``: the paper's size alone,
the rows numbered as in :data:`ROWS`). By default the server's process (this one) runs on the
first CPU it may run on and the clients' process on the same; ``--server-cpus 0,1
--clients-cpus 1`` places each on CPUs of its own (``os.sched_setaffinity`` in each process), as
a robot's server has the whole machine. The header says where each ran.
It prints one table: per row, the frame time of the geometry worker alone, the end-to-end frame
time through a real server, the knowledge base's share of it, the delay from a frame to its
events, the frames that queued, and the server's CPU time per frame, beside the targets of
issue 13 and whether they are met. Progress goes to stderr, the table to stdout.

Each row is one of :mod:`bench.geometry`'s stories (its :class:`~bench.geometry.Case`, scene and
frames, from the same seed). For each row:

- the bench's scene is written as a scenario file (:func:`write_scenario`: the meshes beside it,
  every pose in full, one step holding the scene's initial frame) and a fresh server is made by
  the app factory with that scenario (``ServerSettings(scenario=...)``), on a temporary data
  directory (the durable store) or in memory, with one model per agent (belief depth 1), and
  served by uvicorn on a free loopback port in a thread of this process (:class:`Served`:
  ``oro serve``'s uvicorn configuration). Its start-up replays the scenario through the
  embedded worker, as ``oro serve --scenario`` does; the worker's beliefs are then set to the
  story's start (:func:`bench.geometry.everyone_knows`), as :mod:`bench.geometry` sets them;
- one subscriber per model (an :class:`~clients.knowledge.AsyncKnowledgeClient` each, so one
  events socket each) subscribes ``?s ?p ?o`` with ``new_matches``: every fact a model gains is
  an event;
- a perception client opens the live websocket ``/geometry/frames`` and sends the warm-up frames
  one at a time, each after the last one's answer; then the timed frames paced at 30 Hz (frame
  ``i`` sent at ``start + i / 30`` s, whether or not the last one was answered: the server
  reads them as they come, and those that wait for the busy worker are applied as one, the
  older ones answered as coalesced: :mod:`worker.frame_queue`), the answers read as they come;
- the geometry worker alone then takes the same frames, into a
  :class:`~geometry.sinks.MemorySink`, in the same process (the server stopped).

The columns:

- *geometry alone*: :meth:`Worker.process` into a MemorySink, p50 / p99;
- *end-to-end*: frame sent -> its answer received on the frames socket, p50 / p99, over every
  frame (a frame that waits behind the one before counts its wait; a coalesced one, the wait
  until the frame it went into is answered);
- *KB p50 (share)*: the time the embedded worker's sink
  (:class:`~api.geometry_sink.KnowledgeBaseSink`: the revision of every model with its
  inferences, the subscriptions matched and their events handed to the loop) took per frame,
  p50; in brackets, its sum over the sum of the frames' service times (from a frame's arrival,
  or the answer to the one before when that came later, to its answer: the end-to-end time
  without the wait behind earlier frames);
- *events*: frame sent -> that model's subscriber's event for the frame (the next event, in
  the model's order, that brings one of the facts the frame added to it), p50 / p99 over every
  (frame, model) that gained a fact;
- *queued / coalesced*: the frames not answered before the next one was due (1/30 s after being
  sent); and of them, those the server shed, answered as coalesced into a newer one (their
  poses are applied with it; the world between them is never computed);
- *server CPU/frame*: the CPU time of the server's process (``time.process_time``: every
  thread, the event loop's, the geometry worker's, the store's), from just before the first
  timed frame is sent until its last answer and events are in, over the frames the worker
  applied (the timed frames less the coalesced ones). The clients (the perception client and
  the subscribers, on one uvloop loop) run in a process of their
  own (``multiprocessing``, spawned), which tells the server's when it starts and ends, so
  their CPU time is not counted and they do not share the server's GIL; by default both
  processes share the core.

Below the table, per row: the server's CPU time over the run's wall-clock time (above 1: its
threads ran at once, on more than one core: the GIL released) and its CPU time per applied
frame by thread (the event loop's ``oro-bench-server``, the worker's ``oro-geometry``, which
revises the models too, the store's applier ``oro-store-apply``...), from each thread's CPU
clock (``time.pthread_getcpuclockid``).

Python's collector runs with ``oro serve``'s thresholds (``ServerSettings.gc_thresholds``,
after a freeze), for the server and the worker alone alike.

A row whose run fails (the frames socket or a subscriber's events socket closed, the clients'
process failed) is reported, with why, in its status column; the other rows go on.
"""

from __future__ import annotations

import argparse
import asyncio
import enum
import gc
import json
import math
import multiprocessing
import os
import random
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from pathlib import Path
from typing import Any, Final, TextIO

import uvicorn
import uvloop
import websockets.asyncio.client
import yaml

from api.app import create_app
from api.background import START_TIMEOUT_S, ServerDidNotStart
from api.cli import uvicorn_config
from api.geometry import EmbeddedGeometry
from api.settings import ServerSettings
from bench import process_cpu
from bench._table import Summary, Table, format_duration, machine_line, reference, time_steps
from bench.geometry import (
    CASES,
    MAIN,
    RATE_HZ,
    Bench,
    Case,
    everyone_knows,
    make_frames,
    make_scene,
    one_core,
)
from clients.errors import OroClientError
from clients.knowledge import AsyncKnowledgeClient
from clients.types import Event
from contracts.enums import Trigger
from geometry.scenario.loader import Scenario, load_scenario
from geometry.settings import GeometrySettings
from geometry.sinks import MemorySink
from geometry.types import BoxShape, Frame, MeshShape, Pose, Shape
from geometry.worker import Worker
from worker.live import frame_json

#: one model per agent (no chains), as issue 13's targets were set; deeper: bench.geometry
BELIEF_DEPTH: Final = 1

# --- targets (issue 13), seconds ---------------------------------------------------------------

#: target size, durable store: end-to-end p99
E2E_P99_TARGET: Final = 33e-3
#: target size, durable store: events p99 after the frame arrives
EVENTS_P99_TARGET: Final = 40e-3
#: target size, durable store: the knowledge base's share of the end-to-end frame
KB_SHARE_TARGET: Final = 0.30
#: geometry alone at the target size
GEOMETRY_P50_TARGET: Final = 15e-3
GEOMETRY_P99_TARGET: Final = 20e-3
#: the paper's size: end-to-end p99
PAPER_E2E_P99_TARGET: Final = 8e-3

#: every fact a model gains fires the subscriber
PATTERN: Final = "?s ?p ?o"
#: how long to wait for the last events after the last answer, seconds
EVENTS_WAIT_S: Final = 10.0
#: the pause after the warm-up frames, for their events to arrive, seconds
WARMUP_SETTLE_S: Final = 0.5
#: how long to wait for one answer, seconds
ANSWER_TIMEOUT_S: Final = 120.0
#: how long the clients' process may be silent (starting, subscribing, the warm-up), seconds
CLIENTS_TIMEOUT_S: Final = 600.0


class Store(enum.StrEnum):
    DURABLE = "durable"
    MEMORY = "memory"


class Goal(enum.Enum):
    """Which targets a row is checked against."""

    NONE = "none"
    #: the target size, durable store: end-to-end, events, KB share, geometry alone
    TARGET = "target"
    #: the paper's size: end-to-end p99
    PAPER = "paper"


@dataclass(frozen=True, slots=True)
class Row:
    """One row: a story of :mod:`bench.geometry` on a store."""

    case: Case
    store: Store
    goal: Goal = Goal.NONE

    @property
    def name(self) -> str:
        return f"{self.case.name}, {self.store.value}"


def _case(name: str) -> Case:
    return next(c for c in (MAIN, *CASES) if c.name == name)


ROWS: Final = (
    Row(_case("the paper's size"), Store.DURABLE, Goal.PAPER),
    Row(MAIN, Store.DURABLE, Goal.TARGET),
    Row(MAIN, Store.MEMORY),
    Row(_case("target size, 20 of 200 moving"), Store.DURABLE),
    Row(_case("distinct beliefs"), Store.DURABLE),
)


@dataclass(frozen=True, slots=True)
class Config:
    quick: bool = False
    #: timed frames per row, after the warm-up (paced at 30 Hz, they back up where the server
    #: is slower: ``oro serve`` closes a socket whose keepalive pong it has not read in 20 s)
    frames: int = 120
    #: frames sent one at a time (each after the last one's answer) before the timed ones
    warmup: int = 30
    seed: int = 1
    rows: tuple[Row, ...] = ROWS
    #: the CPUs of the server's process (this one: the server's threads, the worker alone);
    #: ``None``: the first CPU this process may run on (:func:`bench.geometry.one_core`)
    server_cpus: frozenset[int] | None = None
    #: the CPUs of the clients' process; ``None``: the server's
    clients_cpus: frozenset[int] | None = None

    @classmethod
    def quick_config(cls, **overrides: object) -> Config:
        quick = cls(quick=True, frames=45, warmup=5)
        return replace(quick, **overrides)  # type: ignore[arg-type]


# --- the scene as a scenario file --------------------------------------------------------------


def _shape_yaml(shape: Shape, directory: Path) -> dict[str, Any]:
    if isinstance(shape, BoxShape):
        return {"box": list(shape.size)}
    assert isinstance(shape, MeshShape)
    mesh: dict[str, Any] = {"mesh": os.path.relpath(shape.path, directory)}
    if shape.scale != 1.0:
        mesh["scale"] = shape.scale
    return mesh


def _pose_yaml(pose: Pose) -> dict[str, list[float]]:
    return {"position": list(pose.position), "orientation": list(pose.orientation)}


def write_scenario(bench: Bench, path: Path) -> None:
    """``bench``'s scene as a scenario file at ``path`` (its meshes must be in ``path``'s
    directory or below): every entity and agent with its pose in full, one step ``start``
    holding the scene's initial frame (:func:`bench.geometry.make_frames`'s first)."""
    directory = path.parent
    scene = bench.scene
    entities = []
    for entity in scene.entities.values():
        item: dict[str, Any] = {
            "id": entity.id,
            "class": entity.cls,
            "shape": _shape_yaml(entity.shape, directory),
            "pose": _pose_yaml(bench.poses[entity.id]),
            "movable": entity.movable,
        }
        if entity.container is not None:
            item["container"] = entity.container.value
        entities.append(item)
    agents = []
    for spec in scene.agents.values():
        state = bench.agents[spec.id]
        agent: dict[str, Any] = {
            "id": spec.id,
            "class": spec.cls,
            "shape": _shape_yaml(spec.shape, directory),
            "body": _pose_yaml(state.body),
            "head": _pose_yaml(state.head),
            "present": state.present,
        }
        for option in ("fov_deg", "range_m", "reach_m"):
            value = getattr(spec, option)
            if value is not None:
                agent[option] = value
        agents.append(agent)
    document = {
        "name": path.stem,
        "entities": entities,
        "agents": agents,
        "steps": [{"name": "start"}],
    }
    path.write_text(yaml.safe_dump(document, sort_keys=False), encoding="utf-8")


def scenario_of(bench: Bench, first: Frame, directory: Path) -> Scenario:
    """``bench`` written as a scenario file in ``directory`` and loaded again; raises
    :class:`RuntimeError` unless it is the same scene and its one frame is ``first``."""
    path = directory / "bench-scene.yaml"
    write_scenario(bench, path)
    scenario = load_scenario(path)
    if scenario.scene != bench.scene:
        raise RuntimeError(f"{path}: the scenario's scene is not the bench's")
    loaded = [frame for step in scenario.steps for frame in step.frames]
    if len(loaded) != 1 or not _same_frame(loaded[0], first):
        raise RuntimeError(f"{path}: the scenario's frame is not the bench's first")
    return scenario


def _close(a: Pose, b: Pose) -> bool:
    """The same pose, to a few ulps (the loader normalises quaternions again)."""
    pairs = zip((*a.position, *a.orientation), (*b.position, *b.orientation), strict=True)
    return all(math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-12) for x, y in pairs)


def _same_frame(a: Frame, b: Frame) -> bool:
    if a.objects.keys() != b.objects.keys() or a.agents.keys() != b.agents.keys():
        return False
    if not all(_close(a.objects[k], b.objects[k]) for k in a.objects):
        return False
    return all(
        x.present == y.present and _close(x.body, y.body) and _close(x.head, y.head)
        for x, y in ((a.agents[k], b.agents[k]) for k in a.agents)
    )


# --- the measures ------------------------------------------------------------------------------


@dataclass(slots=True)
class Result:
    row: Row
    frames: int
    geometry: Summary
    end_to_end: Summary
    #: the embedded sink's time per push (the timed frames')
    kb: Summary
    #: the sink's time over the frames' service time (from a frame's arrival, or the answer
    #: to the one before if later, to its answer), summed over the timed frames
    kb_share: float
    #: frame sent -> its event, every (frame, model) that gained a fact; empty: none arrived
    events: list[float]
    #: (frame, model) pairs that gained a fact and got no event in time
    events_missing: int
    queued: int
    #: timed frames answered as coalesced into a newer one (shed: never applied on their own)
    coalesced: int
    #: the server's CPU time over the frames the worker applied (timed less coalesced)
    server_cpu_per_frame: float
    #: mean facts added + removed per applied timed frame, over every model
    changes: float
    models: int
    #: model -> why its subscriber's socket closed during the run (its events stopped)
    subscribers_closed: dict[str, str] = field(default_factory=dict)
    #: the server's process over the timed run: wall-clock and CPU time, seconds (CPU over
    #: wall above 1: its threads ran at the same time, on more than one core)
    server_wall: float = 0.0
    server_cpu: float = 0.0
    #: the CPUs the clients' process ran on
    clients_cpus: frozenset[int] = frozenset()
    #: the server's CPU time per applied frame, per kind of thread
    #: (:func:`bench.process_cpu.thread_cpu_between`)
    threads_per_frame: dict[str, float] = field(default_factory=dict)

    @property
    def events_summary(self) -> Summary | None:
        return Summary.of(self.events) if self.events else None

    def misses(self) -> list[str]:
        """The targets this row misses (empty: all met; none checked: ``[]`` too)."""
        missed: list[str] = []
        goal = self.row.goal
        if goal is Goal.PAPER and self.end_to_end.p99 > PAPER_E2E_P99_TARGET:
            missed.append("e2e")
        if goal is Goal.TARGET:
            events = self.events_summary
            if self.end_to_end.p99 > E2E_P99_TARGET:
                missed.append("e2e")
            if events is None or events.p99 > EVENTS_P99_TARGET or self.events_missing:
                missed.append("events")
            if self.kb_share > KB_SHARE_TARGET:
                missed.append("KB share")
            geometry = self.geometry
            if geometry.p50 > GEOMETRY_P50_TARGET or geometry.p99 > GEOMETRY_P99_TARGET:
                missed.append("geometry")
        return missed

    def status(self) -> str:
        closed = ""
        if self.subscribers_closed:
            model, why = next(iter(self.subscribers_closed.items()))
            closed = (
                f"subscriber closed ({len(self.subscribers_closed)} of {self.models}; "
                f"{model}: {why})"
            )
        if self.row.goal is Goal.NONE:
            return closed or "—"
        missed = self.misses()
        verdict = "ok" if not missed else "MISSED: " + ", ".join(missed)
        return f"{verdict}; {closed}" if closed else verdict


@dataclass(slots=True)
class Failed:
    """A row whose run failed: the frames socket closed, or the clients' process failed."""

    row: Row
    why: str

    def status(self) -> str:
        return f"FAILED: {self.why}"


def target_text(goal: Goal) -> str:
    if goal is Goal.TARGET:
        return (
            f"e2e p99 ≤ {E2E_P99_TARGET * 1e3:g} ms, events p99 ≤ "
            f"{EVENTS_P99_TARGET * 1e3:g} ms, KB ≤ {KB_SHARE_TARGET:.0%}, geometry p50 ≤ "
            f"{GEOMETRY_P50_TARGET * 1e3:g} / p99 ≤ {GEOMETRY_P99_TARGET * 1e3:g} ms"
        )
    if goal is Goal.PAPER:
        return f"e2e p99 ≤ {PAPER_E2E_P99_TARGET * 1e3:g} ms"
    return "—"


@contextmanager
def served_gc(settings: ServerSettings) -> Iterator[None]:
    """The collector as ``oro serve`` sets it (collect, freeze, its thresholds) for the block."""
    before = gc.get_threshold()
    gc.collect()
    gc.freeze()
    gc.set_threshold(*settings.gc_thresholds)
    try:
        yield
    finally:
        gc.set_threshold(*before)
        gc.unfreeze()


def _text(value: object) -> str:
    """A binding's value as it is written in a fact (``true``, not ``True``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


@dataclass(slots=True)
class _Received:
    """What the subscribers received: per model, (arrival time, the facts the event brings)."""

    events: dict[str, list[tuple[float, frozenset[str]]]] = field(default_factory=dict)
    #: model -> why its subscriber's events socket closed during the run
    closed: dict[str, str] = field(default_factory=dict)

    def on_close(self, model: str) -> Callable[[OroClientError], None]:
        def closed(error: OroClientError) -> None:
            self.closed.setdefault(model, f"{error.kind}: {error}")

        return closed

    def callback(self, model: str) -> Callable[[Event], None]:
        kept = self.events.setdefault(model, [])

        def on_event(event: Event) -> None:
            arrived = time.perf_counter()
            facts = frozenset(" ".join(_text(b[v]) for v in "spo") for b in event.bindings)
            kept.append((arrived, facts))

        return on_event


def _event_delays(
    sent: Sequence[float], answers: Sequence[Mapping[str, Any]], received: _Received
) -> tuple[list[float], int]:
    """For each timed frame and model it added facts to: the delay from the frame sent to that
    model's event for it; and how many such (frame, model) got none. A model's events come in
    the order of its revisions, so they are matched in turn: frame after frame, the next event
    (none before the first timed frame was sent) that brings one of the facts the frame added."""
    delays: list[float] = []
    missing = 0
    for model, events in received.events.items():
        k = next((j for j, (t, _) in enumerate(events) if t >= sent[0]), len(events))
        for i, answer in enumerate(answers):
            change = answer["changes"].get(model)
            added = set(change["added"]) if change is not None else set()
            if not added:
                continue
            j = next((j for j in range(k, len(events)) if not added.isdisjoint(events[j][1])), None)
            if j is None:
                missing += 1
                continue
            delays.append(events[j][0] - sent[i])
            k = j + 1
    return delays, missing


def _coalesced(answer: Mapping[str, Any]) -> bool:
    return answer.get("coalesced_into") is not None


def _changes(answer: Mapping[str, Any]) -> int:
    return sum(len(c["added"]) + len(c["removed"]) for c in answer["changes"].values())


def _checked(answer: Mapping[str, Any], index: int) -> Mapping[str, Any]:
    if "error" in answer:
        raise RuntimeError(f"frame {index} refused: {answer}")
    return answer


@dataclass(slots=True)
class _Run:
    sent: list[float]
    answered: list[float]
    answers: list[Mapping[str, Any]]
    received: _Received
    #: the CPUs the clients' process ran on
    cpus: frozenset[int] = frozenset()


async def _through_server(
    url: str, models: Sequence[str], texts: Sequence[str], warmup: int, mark: Callable[[str], None]
) -> _Run:
    """Subscribe on every model, send the warm-up frames one by one, then the timed ones paced
    at :data:`RATE_HZ`; what came back. ``mark("start")`` is called before the first timed
    frame is sent, ``mark("end")`` once its last answer and events are in."""
    received = _Received()
    clients = [AsyncKnowledgeClient(url, model=model, timeout=30.0) for model in models]
    try:
        for client, model in zip(clients, models, strict=True):
            await client.subscribe(
                [PATTERN],
                received.callback(model),
                trigger=Trigger.NEW_MATCHES,
                on_close=received.on_close(model),
            )
        socket_url = url.replace("http://", "ws://", 1) + "/geometry/frames"
        connect = websockets.asyncio.client.connect(socket_url, max_size=None)
        async with connect as frames:
            for k in range(warmup):
                await frames.send(texts[k])
                _checked(json.loads(await frames.recv()), k)
            # the warm-up's last events in before the timed frames (earlier events are
            # never matched: a timed frame's event arrives after it is sent)
            await asyncio.sleep(WARMUP_SETTLE_S)
            timed = texts[warmup:]
            sent = [0.0] * len(timed)
            answered = [0.0] * len(timed)
            answers: list[Mapping[str, Any]] = []
            mark("start")
            start = time.perf_counter() + 0.05

            async def send() -> None:
                for i, text in enumerate(timed):
                    delay = start + i / RATE_HZ - time.perf_counter()
                    if delay > 0:
                        await asyncio.sleep(delay)
                    sent[i] = time.perf_counter()
                    await frames.send(text)

            async def receive() -> None:
                for i in range(len(timed)):
                    # awaited in this task (no task of its own, as wait_for makes): the answer
                    # is timed as soon as the client's loop reads it
                    async with asyncio.timeout(ANSWER_TIMEOUT_S):
                        message = await frames.recv()
                    answered[i] = time.perf_counter()
                    answers.append(_checked(json.loads(message), warmup + i))

            await asyncio.gather(send(), receive())
            await _wait_for_events(sent, answers, received)
            mark("end")
            return _Run(sent, answered, answers, received)
    finally:
        for client in clients:
            await client.close()


async def _wait_for_events(
    sent: Sequence[float], answers: Sequence[Mapping[str, Any]], received: _Received
) -> None:
    """Until every (frame, model) that gained facts has its event, or :data:`EVENTS_WAIT_S`
    (or a subscriber's socket closed: its events will not come)."""
    deadline = time.perf_counter() + EVENTS_WAIT_S
    while time.perf_counter() < deadline and not received.closed:
        _, missing = _event_delays(sent, answers, received)
        if not missing:
            return
        await asyncio.sleep(0.01)


def _clients(
    conn: Connection,
    url: str,
    models: Sequence[str],
    texts: Sequence[str],
    warmup: int,
    cpus: frozenset[int] | None,
) -> None:
    """The clients' process: :func:`_through_server`, its marks and its result sent on
    ``conn`` as ``("start",)``, ``("end",)``, then ``("done", run)`` or ``("failed", why)``.
    ``cpus``: the CPUs it runs on (``None``: those it was started with, the server's).
    The clients' loop is uvloop, as the server's: by default they share its core, so their own
    cost is kept low (it counts in the end-to-end and events columns, not in the server's CPU)."""
    try:
        if cpus is not None:
            os.sched_setaffinity(0, cpus)
        with asyncio.Runner(loop_factory=uvloop.new_event_loop) as runner:
            run = runner.run(
                _through_server(url, models, texts, warmup, lambda what: conn.send((what,)))
            )
    except BaseException as error:
        conn.send(("failed", f"{type(error).__name__}: {error}"))
        raise
    run.cpus = frozenset(os.sched_getaffinity(0))
    conn.send(("done", run))


class RunFailed(RuntimeError):
    """The clients' run failed (a socket closed, a frame refused): why, for the row's status."""


class _ServerSide:
    """The server's process while the clients' runs: its CPU time between their marks, in all
    and per thread, and the wall-clock time between them."""

    def __init__(self, pushes: list[float]) -> None:
        self.pushes = pushes
        self.cpu = 0.0
        self.wall = 0.0
        self.threads: dict[str, float] = {}

    def follow(self, conn: Connection, process: BaseProcess) -> _Run:
        cpu_before = wall_before = 0.0
        threads_before: dict[int, tuple[str, float]] = {}
        while True:
            if not conn.poll(CLIENTS_TIMEOUT_S):
                raise RuntimeError(f"the clients' process said nothing in {CLIENTS_TIMEOUT_S} s")
            message = conn.recv()
            match message:
                case ("start",):
                    self.pushes.clear()
                    threads_before = process_cpu.thread_cpu()
                    wall_before = time.perf_counter()
                    cpu_before = time.process_time()
                case ("end",):
                    self.cpu = time.process_time() - cpu_before
                    self.wall = time.perf_counter() - wall_before
                    self.threads = process_cpu.thread_cpu_between(
                        threads_before, process_cpu.thread_cpu()
                    )
                case ("done", _Run() as run):
                    process.join()
                    return run
                case ("failed", str(why)):
                    process.join()
                    raise RunFailed(why)
                case _:
                    raise RuntimeError(f"the clients' process sent {message!r:.200}")


class Served:
    """``app`` served as ``oro serve`` serves it (:func:`api.cli.uvicorn_config`: uvloop,
    httptools, websockets-sansio, its keepalive pings), on a free loopback port, in a thread of
    this process, for the time of a ``with`` block."""

    def __init__(self, app: Any, settings: ServerSettings) -> None:
        config = uvicorn_config(app, settings.model_copy(update={"host": "127.0.0.1", "port": 0}))
        self.server = uvicorn.Server(config)
        self._thread = threading.Thread(target=self.server.run, name="oro-bench-server")

    def __enter__(self) -> Served:
        self._thread.start()
        deadline = time.perf_counter() + START_TIMEOUT_S
        while not self.server.started:
            if not self._thread.is_alive() or time.perf_counter() > deadline:
                self.__exit__()
                raise ServerDidNotStart(f"the server did not start in {START_TIMEOUT_S} s")
            self._thread.join(0.01)
        return self

    @property
    def url(self) -> str:
        port: int = self.server.servers[0].sockets[0].getsockname()[1]
        return f"http://127.0.0.1:{port}"

    def __exit__(self, *exc: object) -> None:
        self.server.should_exit = True
        self._thread.join()


def _timed_push(geometry: EmbeddedGeometry, pushes: list[float]) -> None:
    """Time every push of the embedded worker's sink (into ``pushes``, seconds)."""
    sink = geometry.sink
    push = sink.push

    def timed(changes: Any) -> None:
        start = time.perf_counter()
        try:
            push(changes)
        finally:
            pushes.append(time.perf_counter() - start)

    sink.push = timed  # type: ignore[method-assign]


def _geometry_alone(
    scenario: Scenario, bench: Bench, frames: Sequence[Frame], warmup: int
) -> Summary:
    """The worker alone over the same frames, into a MemorySink, as the server's took them:
    the scenario's frame, the story's beliefs, the warm-up frames, then the timed ones."""
    worker = Worker(
        scenario.scene, MemorySink(), settings=GeometrySettings(belief_depth=BELIEF_DEPTH)
    )
    for frame in (f for step in scenario.steps for f in step.frames):
        worker.process(frame)
    worker.beliefs = everyone_knows(bench.scene)
    for frame in frames[:warmup]:
        worker.process(frame)
    timed = frames[warmup:]

    def process(i: int) -> None:
        worker.process(timed[i])

    return Summary.of(time_steps([process], samples=len(timed), pause_gc=False)[0])


def bench_row(row: Row, cfg: Config, progress: Callable[[str], None]) -> Result | Failed:
    rng = random.Random(cfg.seed)
    case = row.case
    with tempfile.TemporaryDirectory(prefix="oro-bench-pipeline-") as tmp:
        directory = Path(tmp).resolve()
        bench = make_scene(case, directory, rng)
        frames = make_frames(bench, case, cfg.warmup + cfg.frames + 1, rng)
        scenario = scenario_of(bench, frames[0], directory)
        live = frames[1:]
        texts = [json.dumps(frame_json(frame)) for frame in live]
        settings = ServerSettings(
            scenario=scenario.path,
            data_dir=directory / "data",
            memory=row.store is Store.MEMORY,
            oro_port=0,
            robot_id=bench.scene.robot,
            belief_depth=BELIEF_DEPTH,
            token=None,
        )
        progress(
            f"{row.name}: {case.agents} agents, {case.objects} objects, {case.furniture} "
            f"furniture, {cfg.warmup} + {cfg.frames} frames"
        )
        pushes: list[float] = []
        with served_gc(settings):
            app = create_app(settings)
            with Served(app, settings) as server:
                geometry: EmbeddedGeometry = app.state.geometry
                worker = geometry.live.worker
                # the story's start, as bench.geometry's (the worker is idle: set up, no frame)
                worker.beliefs = everyone_knows(bench.scene)
                models = worker.models
                _timed_push(geometry, pushes)
                side = _ServerSide(pushes)
                context = multiprocessing.get_context("spawn")
                ours, theirs = context.Pipe()
                clients = context.Process(
                    target=_clients,
                    args=(theirs, server.url, models, texts, cfg.warmup, cfg.clients_cpus),
                    name="oro-bench-clients",
                )
                clients.start()
                try:
                    run = side.follow(ours, clients)
                except RunFailed as failure:
                    progress(f"{row.name}: failed: {failure}")
                    return Failed(row, str(failure))
                finally:
                    if clients.is_alive():
                        clients.kill()
                        clients.join()
            progress(f"{row.name}: the geometry worker alone")
            geometry_alone = _geometry_alone(scenario, bench, live, cfg.warmup)
    e2e = [a - s for s, a in zip(run.sent, run.answered, strict=True)]
    # the time the server had each frame for: from its arrival, or the last one's answer
    service = [
        a - max(s, run.answered[i - 1] if i else s)
        for i, (s, a) in enumerate(zip(run.sent, run.answered, strict=True))
    ]
    delays, missing = _event_delays(run.sent, run.answers, run.received)
    period = 1.0 / RATE_HZ
    queued = sum(1 for s, a in zip(run.sent, run.answered, strict=True) if a - s > period)
    coalesced = sum(map(_coalesced, run.answers))
    applied = [a for a in run.answers if not _coalesced(a)]
    return Result(
        row=row,
        frames=len(e2e),
        geometry=geometry_alone,
        end_to_end=Summary.of(e2e),
        kb=Summary.of(pushes),
        kb_share=math.fsum(pushes) / math.fsum(service),
        events=delays,
        events_missing=missing,
        queued=queued,
        coalesced=coalesced,
        server_cpu_per_frame=side.cpu / len(applied),
        server_wall=side.wall,
        clients_cpus=run.cpus,
        server_cpu=side.cpu,
        threads_per_frame={k: v / len(applied) for k, v in side.threads.items()},
        changes=sum(map(_changes, applied)) / len(applied),
        models=len(models),
        subscribers_closed=dict(run.received.closed),
    )


def run(cfg: Config, progress: Callable[[str], None]) -> list[Result | Failed]:
    return [bench_row(row, cfg, progress) for row in cfg.rows]


# --- the report --------------------------------------------------------------------------------

COLUMNS: Final = (
    "row",
    "agents",
    "objects",
    "frames",
    "changes/frame",
    "geometry alone p50 / p99",
    "end-to-end p50 / p99",
    "KB p50 (share)",
    "events p50 / p99",
    "queued / coalesced",
    "server CPU/frame",
    "target",
    "status",
)


def _pair(summary: Summary | None) -> str:
    if summary is None:
        return "—"
    return f"{format_duration(summary.p50)} / {format_duration(summary.p99)}"


def render(results: Sequence[Result | Failed], cfg: Config, elapsed: float, pinned: str) -> str:
    table = Table(COLUMNS, align="lrrrrrrrrrrll")
    for r in results:
        c = r.row.case
        if isinstance(r, Failed):
            dashes = ["—"] * (len(COLUMNS) - 5)
            table.add_row(
                r.row.name, c.agents, c.objects, *dashes, target_text(r.row.goal), r.status()
            )
            continue
        events = _pair(r.events_summary)
        if r.events_missing:
            events += f" ({r.events_missing} missing)"
        table.add_row(
            r.row.name,
            c.agents,
            c.objects,
            r.frames,
            f"{r.changes:,.0f}",
            _pair(r.geometry),
            _pair(r.end_to_end),
            f"{format_duration(r.kb.p50)} ({r.kb_share:.0%})",
            events,
            f"{r.queued} / {r.coalesced} of {r.frames}",
            format_duration(r.server_cpu_per_frame),
            target_text(r.row.goal),
            r.status(),
        )
    mode = "quick" if cfg.quick else "full"
    lines = [
        f"oro-shoes pipeline benchmark ({mode} run, frames paced at {RATE_HZ:g} Hz over the live "
        f"websocket into a server on loopback; took {elapsed:.0f} s; {pinned})",
        machine_line(["numpy", "trimesh", "embreex", "pyoxigraph", "uvicorn", "websockets"]),
        reference(),
        f"caveat: wall-clock timings on a shared {os.cpu_count() or '?'}-core machine are noisy; "
        "compare figures from one run. The clients run in a process of their own.",
        "",
        table.render(),
        "",
        *_thread_lines(results),
        "notes: geometry alone = Worker.process into a MemorySink, the same frames, after the",
        "  server run; end-to-end = frame sent on WS /geometry/frames -> its answer; KB = the",
        "  embedded sink's time per frame (every model revised with inference, subscriptions",
        "  matched, events handed out), its share = summed over the frames' service times",
        "  (end-to-end less the wait behind earlier frames); events = frame sent -> that model's",
        f"  subscriber's event for it ({PATTERN!r}, new_matches; one socket per model), every",
        f"  (frame, model) that gained a fact; queued = answered more than 1/{RATE_HZ:g} s after",
        "  being sent; coalesced = shed by the server, folded into a newer frame that came while",
        "  the worker was busy (their poses applied with it); server CPU = the server process's",
        "  CPU time (the clients run in another process) from the first timed frame to its last",
        "  event, over the frames applied (timed less coalesced); changes/frame, over them too.",
        f"  Warm-up frames ({cfg.warmup}) go one at a time, untimed. 'durable': the store in a",
        "  temporary data directory; 'memory': the in-memory store.",
    ]
    return "\n".join(lines)


def _thread_lines(results: Sequence[Result | Failed]) -> list[str]:
    """Per row run: the server's CPU over wall-clock time and its CPU per applied frame by
    thread."""
    lines = []
    for r in results:
        if not isinstance(r, Result) or not r.server_wall:
            continue
        threads = ", ".join(
            f"{name} {format_duration(cpu)}" for name, cpu in r.threads_per_frame.items() if cpu
        )
        lines.append(
            f"server threads, {r.row.name}: CPU / wall {r.server_cpu / r.server_wall:.2f}; "
            f"CPU per applied frame: {threads}"
        )
    return [*lines, ""] if lines else []


def cpu_list(value: str) -> frozenset[int]:
    """A CPU list's value (``0,1``, ``0-1``, ``1``): the CPUs, each one this machine has."""
    cpus: set[int] = set()
    try:
        for part in value.split(","):
            first, _, last = part.partition("-")
            cpus.update(range(int(first), int(last or first) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{value!r}: CPU numbers, comma-separated, or ranges such as 0-1"
        ) from None
    count = os.cpu_count() or 1
    wrong = sorted(c for c in cpus if not 0 <= c < count)
    if wrong or not cpus:
        raise argparse.ArgumentTypeError(
            f"{value!r}: no CPU {wrong[0] if wrong else value} here (CPUs 0-{count - 1})"
        )
    return frozenset(cpus)


def _cpus_text(cpus: frozenset[int]) -> str:
    return ("CPU " if len(cpus) == 1 else "CPUs ") + ",".join(map(str, sorted(cpus)))


@contextmanager
def placement(cfg: Config) -> Iterator[str]:
    """This process (the server's) on ``cfg.server_cpus`` for the block, or on one core as
    :func:`bench.geometry.one_core` pins it; yields the placement of the server's process and
    the clients' as the header says it. Threads started in the block inherit it."""
    if cfg.server_cpus is None:
        with one_core() as pinned:
            clients = "the same" if cfg.clients_cpus is None else _cpus_text(cfg.clients_cpus)
            yield f"server process {pinned}, clients process on {clients}"
        return
    before = os.sched_getaffinity(0)
    os.sched_setaffinity(0, cfg.server_cpus)
    try:
        clients = _cpus_text(cfg.clients_cpus or cfg.server_cpus)
        yield f"server process on {_cpus_text(cfg.server_cpus)}, clients process on {clients}"
    finally:
        os.sched_setaffinity(0, before)


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(
        prog="python -m bench.pipeline",
        description="The whole loop: 30 Hz frames into a server, models revised, events out.",
    )
    parser.add_argument("--quick", action="store_true", help="a few frames a row")
    parser.add_argument(
        "--rows",
        metavar="N[,N...]",
        type=_row_numbers,
        help=f"only these rows, by number (1-{len(ROWS)}, in the table's order: "
        + "; ".join(f"{i} {row.name}" for i, row in enumerate(ROWS, 1))
        + ")",
    )
    parser.add_argument(
        "--server-cpus",
        metavar="CPUS",
        type=cpu_list,
        help="the CPUs of the server's process (e.g. 0,1 or 0-1); default: this process's "
        "first CPU alone",
    )
    parser.add_argument(
        "--clients-cpus",
        metavar="CPUS",
        type=cpu_list,
        help="the CPUs of the clients' process (e.g. 1); default: the server's",
    )
    args = parser.parse_args(argv)
    cfg = Config.quick_config() if args.quick else Config()
    cfg = replace(cfg, server_cpus=args.server_cpus, clients_cpus=args.clients_cpus)
    if args.rows is not None:
        cfg = replace(cfg, rows=tuple(ROWS[i - 1] for i in args.rows))
    return cfg


def _row_numbers(value: str) -> tuple[int, ...]:
    """``--rows``' value: row numbers, comma-separated, each in 1..len(ROWS)."""
    try:
        numbers = tuple(int(part) for part in value.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r}: row numbers, comma-separated") from None
    wrong = [n for n in numbers if not 1 <= n <= len(ROWS)]
    if wrong:
        raise argparse.ArgumentTypeError(f"no row {wrong[0]} (rows 1-{len(ROWS)})")
    return numbers


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    with placement(cfg) as pinned:
        results = run(cfg, progress)
    print(render(results, cfg, time.perf_counter() - started, pinned), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
