"""Frames that wait for a busy worker (:mod:`worker.frame_queue`): folded into one frame that leads
to the world applying each in turn leads to, each refusal kept; answered in order, the older
ones as coalesced into the newest; and over a real socket, the keepalive pong still comes while
the worker is busy and frames back up."""

from __future__ import annotations

import asyncio
import json
import math
import threading
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
from websockets.sync.client import connect

from api.background import BackgroundServer
from geometry.exceptions import InvalidFrame
from geometry.scene.frames import apply_frame
from geometry.settings import GeometrySettings
from geometry.sinks import MemorySink
from geometry.types import FactChanges, World
from geometry.worker import Worker
from tests.counting_loop import CountingLoop
from tests.worker.test_live import FIG1, FIRST
from worker.frame_queue import Coalesced, FrameQueue, Outcome, fold
from worker.live import FrameIn, LiveWorker, create_live_app, to_frame

SCENE = FIG1.scene
SETTINGS = GeometrySettings()
START = apply_frame(None, to_frame(FrameIn.model_validate(FIRST), None, SCENE), SCENE, SETTINGS)

# --- folding: the same world as each frame in turn ---------------------------------------------

_coordinate = st.floats(-1.0, 1.0, allow_nan=False).map(lambda x: round(x, 2))
_position = st.lists(_coordinate, min_size=3, max_size=3)
_turn = st.floats(0.0, math.pi, allow_nan=False)
_orientation = st.one_of(
    st.none(),
    _turn.map(lambda a: [0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]),
    st.just([0.0, 0.0, 0.5, 0.5]),  # not of unit norm: refused
)


def _pose(position: list[float], orientation: list[float] | None) -> dict[str, Any]:
    pose: dict[str, Any] = {"position": position}
    if orientation is not None:
        pose["orientation"] = orientation
    return pose


_poses = st.builds(_pose, _position, _orientation)
#: the scene's movable objects, one it does not have (refused), and the robot's table
_object_ids = st.sampled_from(["W_BOX", "B_BOX", "TABLE", "NO_SUCH_BOX"])
_agents = st.dictionaries(
    st.sampled_from(["PATRICK", "BOB"]),
    st.fixed_dictionaries({}, optional={"body": _poses, "head": _poses, "present": st.booleans()}),
    max_size=2,
)


#: the scene's one container, opened or closed; the table is none (refused)
_containers = st.dictionaries(
    st.sampled_from(["PINK_TRASHBIN", "PINK_TRASHBIN", "TABLE"]),
    st.sampled_from(["open", "closed"]),
    max_size=1,
)


@st.composite
def _frames(draw: st.DrawFn) -> list[FrameIn]:
    """Partial frames (what each leaves out carried over), times mostly going forward."""
    frames = []
    time = 1.0
    for _ in range(draw(st.integers(1, 6))):
        time += draw(st.sampled_from([0.5, 1.0, 0.0, -2.0]))  # -2: goes back, refused
        objects = draw(st.dictionaries(_object_ids, _poses, max_size=3))
        removed = draw(st.lists(st.sampled_from(["W_BOX", "B_BOX"]), max_size=1, unique=True))
        containers = draw(_containers)
        frame = {
            "time": time,
            "objects": objects,
            "agents": draw(_agents),
            "removed": removed,
            "containers": containers,
        }
        frames.append(FrameIn.model_validate(frame))
    return frames


def _decode(data: FrameIn, world: World | None) -> Any:
    return to_frame(data, world, SCENE)


def _in_turn(frames: list[FrameIn]) -> tuple[World, set[int]]:
    """Each frame applied after the one before, as the worker would: the world, the refused."""
    world, refused = START, set()
    for i, data in enumerate(frames):
        try:
            world = apply_frame(world, _decode(data, world), SCENE, SETTINGS)
        except InvalidFrame:
            refused.add(i)
    return world, refused


@settings(max_examples=300, deadline=None)
@given(_frames())
def test_folded_frames_lead_to_the_world_each_in_turn_leads_to(frames: list[FrameIn]) -> None:
    world, refused = _in_turn(frames)
    folded = fold(frames, START, SCENE, SETTINGS, _decode)
    assert set(folded.refused) == refused
    assert folded.held == tuple(i for i in range(len(frames)) if i not in refused)
    if folded.frame is None:
        assert len(refused) == len(frames)
        assert folded.world is None
        return
    assert folded.frame.time == frames[folded.held[-1]].time
    assert apply_frame(START, folded.frame, SCENE, SETTINGS) == world
    assert folded.world == world  # what the worker takes as the folded frame's world


def test_a_refused_frame_among_folded_ones_keeps_its_own_error() -> None:
    frames = [
        FrameIn.model_validate({"time": 1.0, "objects": {"W_BOX": {"position": [0.1, 0, 0.8]}}}),
        FrameIn.model_validate({"time": 2.0, "objects": {"NO_SUCH_BOX": {"position": [0, 0, 0]}}}),
        FrameIn.model_validate({"time": 3.0, "removed": ["B_BOX"]}),
    ]
    folded = fold(frames, START, SCENE, SETTINGS, _decode)
    assert folded.held == (0, 2)
    assert folded.refused[1].detail["entity"] == "NO_SUCH_BOX"
    assert folded.frame is not None
    assert folded.frame.removed == {"B_BOX"} and set(folded.frame.objects) == {"W_BOX"}


# --- the queue: frames that came while the worker was busy -----------------------------------


class GatedSink(MemorySink):
    """A MemorySink whose pushes wait, once :attr:`hold` is set, until :attr:`gate` opens."""

    def __init__(self) -> None:
        super().__init__()
        self.hold = False
        self.entered = threading.Event()
        self.gate = threading.Event()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        if self.hold:
            self.entered.set()
            if not self.gate.wait(timeout=30):
                raise RuntimeError("the test never opened the gate")
        super().push(changes)


def _moved(time: float, obj: str, x: float) -> dict[str, Any]:
    return {"time": time, "objects": {obj: {"position": [x, -0.25, 0.81]}}}


def test_frames_waiting_for_a_busy_worker_are_applied_as_one_and_answered_in_order() -> None:
    sink = GatedSink()
    worker = Worker(SCENE, sink)
    live = LiveWorker(worker)
    later = [_moved(1.0, "W_BOX", 0.5), _moved(2.0, "B_BOX", 0.4), _moved(3.0, "W_BOX", 0.6)]

    async def scenario() -> tuple[list[Any], Any, Any]:
        first = live.submit(FrameIn.model_validate(FIRST))
        await first
        sink.hold = True
        busy = live.submit(FrameIn.model_validate(_moved(0.5, "W_BOX", 0.55)))
        await asyncio.to_thread(sink.entered.wait, 30)  # the worker is in that frame's push
        waiting = [live.submit(FrameIn.model_validate(frame)) for frame in later]
        during = await live.state()  # answered at once, behind nothing
        sink.gate.set()
        outcomes = [await busy, *[await w for w in waiting]]
        return outcomes, during, await live.state()

    try:
        outcomes, during, after = asyncio.run(scenario())
    finally:
        live.close()
    assert (during.frames, during.waiting, during.coalesced) == (1, 3, 0)
    assert outcomes[1:3] == [Coalesced(1.0, 3.0), Coalesced(2.0, 3.0)]
    assert outcomes[3].time == 3.0
    assert (after.frames, after.waiting, after.coalesced) == (3, 0, 2)
    # the newest frame's answer carries the changes of all three: both boxes moved
    assert worker.world is not None
    assert worker.world.objects["W_BOX"].position == (0.6, -0.25, 0.81)
    assert worker.world.objects["B_BOX"].position == (0.4, -0.25, 0.81)
    # what the models were told is what the worker holds
    assert {m: set(f) for m, f in worker.facts.items() if f} == {
        m: f for m, f in sink.models.items() if f
    }


def test_over_a_real_socket_the_pong_comes_while_frames_back_up_and_each_is_answered() -> None:
    sink = GatedSink()
    worker = Worker(SCENE, sink)
    later = [_moved(1.0 + i, "W_BOX", 0.5 + i / 100) for i in range(20)]
    with (
        BackgroundServer(create_live_app(worker)) as server,
        connect(server.url.replace("http", "ws") + "/frames") as socket,
    ):
        socket.send(json.dumps(FIRST))
        assert json.loads(socket.recv(timeout=10))["time"] == 0.0
        sink.hold = True
        socket.send(json.dumps(_moved(0.5, "W_BOX", 0.55)))
        assert sink.entered.wait(timeout=10)
        for frame in later:
            socket.send(json.dumps(frame))
        # the server reads on while the worker is busy: the ping behind the frames is answered
        assert socket.ping().wait(timeout=10)
        assert not sink.gate.is_set()
        sink.gate.set()
        answers = [json.loads(socket.recv(timeout=10)) for _ in range(1 + len(later))]
    assert [a["time"] for a in answers] == [0.5] + [f["time"] for f in later]
    newest = answers[-1]
    assert "coalesced_into" not in newest
    for answer in answers[:-1]:
        into = answer.get("coalesced_into")
        assert into is None or (into > answer["time"] and answer["changes"] == {})
    assert any("coalesced_into" in a for a in answers)
    assert worker.world is not None
    assert worker.world.objects["W_BOX"].position == (0.69, -0.25, 0.81)


def test_a_call_queued_between_frames_is_never_reached_past() -> None:
    sink = GatedSink()
    worker = Worker(SCENE, sink)
    live = LiveWorker(worker)

    async def scenario() -> list[Any]:
        await live.submit(FrameIn.model_validate(FIRST))
        sink.hold = True
        busy = live.submit(FrameIn.model_validate(_moved(0.5, "W_BOX", 0.55)))
        await asyncio.to_thread(sink.entered.wait, 30)
        before = [live.submit(FrameIn.model_validate(_moved(t, "W_BOX", 0.5))) for t in (1, 2)]
        # what the worker has seen when the call runs: the frames queued before it, no later
        seen = asyncio.ensure_future(live.run(lambda w: None if w.world is None else w.world.time))
        after = live.submit(FrameIn.model_validate(_moved(3.0, "W_BOX", 0.6)))
        sink.gate.set()
        return [await busy, *[await f for f in before], await seen, await after]

    try:
        _busy, first, second, seen, after = asyncio.run(scenario())
    finally:
        live.close()
    assert first == Coalesced(1.0, 2.0) and second.time == 2.0
    assert seen == 2.0
    assert not isinstance(after, Coalesced) and after.time == 3.0


def test_a_batchs_answers_reach_the_loop_in_one_call_in_the_order_the_frames_came() -> None:
    pool = ThreadPoolExecutor(max_workers=1)
    gate = threading.Event()

    def apply(items: Sequence[float]) -> list[Outcome | Exception]:
        return [Coalesced(t, items[-1]) for t in items]

    queue: FrameQueue[float] = FrameQueue(pool, apply)

    async def scenario() -> tuple[list[Outcome], int]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, CountingLoop)
        pool.submit(gate.wait, 30)  # the worker is busy: the frames wait, as one batch
        waiting = [queue.put(t) for t in (1.0, 2.0, 3.0)]
        gate.set()
        outcomes = [await w for w in waiting]
        return outcomes, loop.handed

    try:
        with asyncio.Runner(loop_factory=CountingLoop) as runner:
            outcomes, handed = runner.run(scenario())
    finally:
        pool.shutdown()
    assert outcomes == [Coalesced(1.0, 3.0), Coalesced(2.0, 3.0), Coalesced(3.0, 3.0)]
    assert handed == 1


def test_a_client_gone_with_its_frames_unanswered_leaves_them_applied() -> None:
    sink = GatedSink()
    worker = Worker(SCENE, sink)
    frames = [_moved(1.0, "W_BOX", 0.5), _moved(2.0, "NO_SUCH_BOX", 0.4), _moved(3.0, "B_BOX", 0.3)]
    with BackgroundServer(create_live_app(worker)) as server:
        url = server.url.replace("http", "ws") + "/frames"
        with connect(url) as socket:
            socket.send(json.dumps(FIRST))
            assert json.loads(socket.recv(timeout=10))["time"] == 0.0
            sink.hold = True
            socket.send(json.dumps(_moved(0.5, "W_BOX", 0.55)))
            assert sink.entered.wait(timeout=10)
            for frame in frames:  # one refused among them: its error is never read
                socket.send(json.dumps(frame))
            assert socket.ping().wait(timeout=10)  # read by the server: queued for the worker
        sink.gate.set()  # the client has gone; the worker goes on
        with connect(url) as socket:
            socket.send(json.dumps(_moved(4.0, "W_BOX", 0.6)))
            answer = json.loads(socket.recv(timeout=10))
    assert answer["time"] == 4.0 and "coalesced_into" not in answer
    assert worker.world is not None
    # every frame the client sent before it went away was applied, the refused one excepted
    assert worker.world.objects["B_BOX"].position == (0.3, -0.25, 0.81)
    assert worker.world.objects["W_BOX"].position == (0.6, -0.25, 0.81)
