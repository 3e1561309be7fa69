"""A live frame's answer and what its revision leaves for the event loop (the subscribers'
events) reach the loop together, once the frame's work is done, in one wake-up, the answer
first (:mod:`serving.loop_calls`); every event still comes, in order."""

from __future__ import annotations

import asyncio
from typing import Any

from api.geometry import EmbeddedGeometry
from api.settings import ServerSettings
from api.websockets import EventHub
from geometry.scenario.loader import SCENARIOS_DIR
from oro_server.kb import KnowledgeBase
from tests.counting_loop import CountingLoop
from worker.live import FrameIn

SETTINGS = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
#: after the story (its last frame at t=7), the white box moved into plain view of everyone,
#: then the black one: each frame adds facts to every model
FRAMES = [
    {"time": 8.0, "objects": {"W_BOX": {"position": [0.2, -0.3, 0.81]}}},
    {"time": 9.0, "objects": {"B_BOX": {"position": [0.35, 0.1, 0.81]}}},
]


def test_a_frames_answer_reaches_the_loop_with_its_events_in_one_call_before_them() -> None:
    async def scenario(kb: KnowledgeBase) -> tuple[list[int], list[list[bool]], list[Any]]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, CountingLoop)
        geometry = await EmbeddedGeometry.start(SETTINGS, kb)
        hub = EventHub(kb, loop, SETTINGS)
        try:
            sockets = [hub.socket() for _ in ("myself", "PATRICK")]
            for socket, model in zip(sockets, ("myself", "PATRICK"), strict=True):
                hub.subscribe({"patterns": ["?s ?p ?o"], "models": [model]}, socket)
            handed: list[int] = []
            #: per frame, for each event put on its socket's queue: was the frame answered?
            settled_when_put: list[list[bool]] = []
            outcome: asyncio.Future[Any] = loop.create_future()
            for socket in sockets:

                def put_event(
                    message: dict[str, Any], one_shot: bool, put: Any = socket.put_event
                ) -> None:
                    settled_when_put[-1].append(outcome.done())
                    put(message, one_shot)

                socket.put_event = put_event  # type: ignore[method-assign]
            for frame in FRAMES:
                before = loop.handed
                settled_when_put.append([])
                outcome = geometry.live.submit(FrameIn.model_validate(frame))
                await outcome  # resumed after the call that settled it, and the events, ran
                handed.append(loop.handed - before)
            events = [socket.queue.get_nowait() for socket in sockets for _ in FRAMES]
            assert all(socket.queue.empty() for socket in sockets)
            return handed, settled_when_put, events
        finally:
            hub.close()
            geometry.close()

    with KnowledgeBase(SETTINGS.core()) as kb, asyncio.Runner(loop_factory=CountingLoop) as run:
        handed, settled_when_put, events = run.run(scenario(kb))

    assert handed == [1, 1]  # per frame: the answer and both models' events, one wake-up
    assert settled_when_put == [[True, True], [True, True]]
    # each model's events, one per frame, in the order of the revisions
    revisions = [e["revision"] for e in events]
    assert [e["model"] for e in events] == ["myself", "myself", "PATRICK", "PATRICK"]
    assert revisions[0] < revisions[1] and revisions[2] < revisions[3]
    assert revisions[0] == revisions[2]
    assert any(b == {"s": "W_BOX", "p": "isMoving", "o": True} for b in events[0]["bindings"])
