"""Scenario mode on the stand-alone live app (:mod:`worker.live`,
:mod:`geometry.simulation.scenario_mode`): ``POST /actions`` over the paper's Fig. 1 (its story
posted as frames up to ``c_patrick_back``), refusals that change nothing, and a worker on Algorithm
1 whose simulated humans still act on what they really believe (the Algorithm 2 shadow)."""

from __future__ import annotations

import asyncio
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import pytest
from fastapi.testclient import TestClient

from geometry.beliefs import Algorithm
from geometry.exceptions import InvalidAction
from geometry.scenario.loader import paper_scenario
from geometry.simulation.actions import ActionKind, ActionRequest, ActionSettings
from geometry.simulation.scenario_mode import retimed
from geometry.sinks import MemorySink
from geometry.types import Frame, Vec3
from geometry.worker import MYSELF, Worker
from tests.geometry.texts import texts
from worker.live import LiveWorker, create_live_app, frame_json

FIG1 = paper_scenario("paper-fig1")
#: where the white box is behind the grey box (Fig. 1's W_a), and behind the trashbin (W_b)
W_A: Vec3 = (-0.4, 0.26, 0.81)
W_B: Vec3 = (0.7, 0.31, 0.81)


@dataclass
class Live:
    client: TestClient
    worker: Worker
    sink: MemorySink

    def post(self, path: str, body: dict[str, Any]) -> Any:
        answer = self.client.post(path, json=body)
        assert answer.status_code == 200, answer.text
        return answer.json()

    def act(self, action: str, obj: str, target: str | None = None) -> Any:
        body = {"agent": "PATRICK", "action": action, "object": obj, "target": target}
        return self.client.post("/actions", json=body)

    def patrick_at(self) -> Vec3:
        assert self.worker.world is not None
        return self.worker.world.agents["PATRICK"].body.position


def back_in_the_story(algorithm: Algorithm) -> Iterator[Live]:
    sink = MemorySink()
    worker = Worker(FIG1.scene, sink, algorithm=algorithm)
    with TestClient(create_live_app(worker)) as client:
        live = Live(client, worker, sink)
        for step in FIG1.steps:
            for frame in step.frames:
                live.post("/frames", frame_json(frame))
            if step.name == "c_patrick_back":
                break
        yield live


@pytest.fixture
def live() -> Iterator[Live]:
    yield from back_in_the_story(Algorithm.DISTINCT_BELIEFS)


@pytest.fixture
def simple() -> Iterator[Live]:
    """The worker reports with Algorithm 1: every present agent shares the robot's beliefs."""
    yield from back_in_the_story(Algorithm.SIMPLE)


def near(a: Vec3, b: Vec3) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


REACH = ActionSettings().comfortable_reach_m
#: how far from W_a Patrick stands to reach for it: at the table's west end, as near as the edge
#: allows (the robot stands at the north edge, behind W_a)
WEST_END = 0.65


# -- POST /actions --------------------------------------------------------------------------------


def test_an_action_is_answered_like_a_frame_with_its_net_changes(live: Live) -> None:
    answer = live.act("go_to", "W_BOX")
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["time"] == 8.0  # the walk at 7, then a frame standing there
    # at the table's west end: the north edge behind W_a is the robot's place
    assert near(live.patrick_at(), W_A) == pytest.approx(WEST_END)
    # the robot sees Patrick walk around the table; nothing of it is lost on the way
    robot = body["changes"][MYSELF]
    assert robot["added"] == sorted(robot["added"])
    assert live.sink.models[MYSELF] == set(live.worker.facts[MYSELF])
    assert live.client.get("/state").json()["frames"] == 7 + 2


def test_a_refused_action_is_400_naming_agent_action_and_field_and_changes_nothing(
    live: Live,
) -> None:
    live.act("go_to", "W_BOX")
    before = (live.worker.world, live.worker.beliefs, dict(live.worker.facts))
    pushes = len(live.sink.pushes)
    answer = live.act("pick", "W_BOX")
    assert answer.status_code == 400
    body = answer.json()
    assert body["error"] == "invalid_action"
    assert body["detail"] == {"agent": "PATRICK", "action": "pick", "field": "object"}
    assert "PATRICK looked for it next to GREY_BOX" in body["message"]
    assert live.worker.world is before[0] and live.worker.beliefs is before[1]
    assert live.worker.facts == before[2] and len(live.sink.pushes) == pushes


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"agent": "PATRICK", "action": "fly", "object": "W_BOX"}, "body.action"),
        ({"agent": "PATRICK", "action": "pick"}, "body.object"),
        ({"agent": "PATRICK", "action": "pick", "object": "W_BOX", "with": 1}, "body.with"),
        ({"agent": 1, "action": "pick", "object": "W_BOX"}, "body.agent"),
    ],
)
def test_an_action_of_the_wrong_shape_is_422(live: Live, body: dict[str, Any], field: str) -> None:
    answer = live.client.post("/actions", json=body)
    assert answer.status_code == 422
    assert answer.json()["error"] == "schema"
    assert field in [problem["field"] for problem in answer.json()["detail"]]


def test_the_whole_plan_over_http(live: Live) -> None:
    live.post("/tell", {"agent": "PATRICK", "object": "W_BOX"})
    assert live.act("go_to", "W_BOX").status_code == 200
    assert near(live.patrick_at(), W_B) == pytest.approx(REACH)
    picked = live.act("pick", "W_BOX").json()
    assert "W_BOX isOn TABLE" in picked["changes"][MYSELF]["removed"]
    thrown = live.act("throw", "W_BOX", "PINK_TRASHBIN").json()
    for model in (MYSELF, "PATRICK"):
        assert "W_BOX isIn PINK_TRASHBIN" in thrown["changes"][model]["added"]
        assert "W_BOX isIn PINK_TRASHBIN" in texts(live.sink.models[model])


def test_a_frame_that_takes_the_object_out_of_his_hand_ends_the_hold(live: Live) -> None:
    assert live.act("pick", "B_BOX").status_code == 200
    live.post("/frames", {"time": 8.0, "objects": {"B_BOX": {"position": [0.22, -0.16, 0.81]}}})
    answer = live.act("throw", "B_BOX", "PINK_TRASHBIN")
    assert answer.status_code == 400
    assert "PATRICK does not hold B_BOX (PATRICK is empty-handed)" in answer.json()["message"]


def test_before_any_frame_there_is_nothing_to_act_in() -> None:
    with TestClient(create_live_app(Worker(FIG1.scene, MemorySink()))) as client:
        answer = client.post("/actions", json={"agent": "BOB", "action": "pick", "object": "W_BOX"})
    assert answer.status_code == 400
    assert answer.json()["detail"]["field"] == "action"
    assert "nothing perceived yet" in answer.json()["message"]


def test_with_a_token_actions_need_it() -> None:
    app = create_live_app(Worker(FIG1.scene, MemorySink()), token="s3cret")
    action = {"agent": "BOB", "action": "pick", "object": "W_BOX"}
    with TestClient(app) as client:
        assert client.post("/actions", json=action).status_code == 401
        good = {"Authorization": "Bearer s3cret"}
        assert client.post("/actions", json=action, headers=good).status_code == 400


# -- Algorithm 1 reporting: the humans act on what they really believe ---------------------------


def test_with_algorithm_1_patrick_s_model_is_right_yet_he_walks_behind_the_grey_box(
    simple: Live,
) -> None:
    # without belief management, Patrick's model shares the robot's: the box is by the trashbin
    assert "PINK_TRASHBIN isNextTo W_BOX" in texts(simple.sink.models["PATRICK"])
    assert "GREY_BOX isNextTo W_BOX" not in texts(simple.sink.models["PATRICK"])
    # but he did not see it move: he walks to the grey box for it, and finds nothing there
    assert simple.act("go_to", "W_BOX").status_code == 200
    assert near(simple.patrick_at(), W_A) == pytest.approx(WEST_END)
    refused = simple.act("pick", "W_BOX")
    assert refused.status_code == 400
    assert "PATRICK looked for it next to GREY_BOX" in refused.json()["message"]


def test_with_algorithm_1_a_tell_reaches_what_he_really_believes(simple: Live) -> None:
    simple.post("/tell", {"agent": "PATRICK", "object": "W_BOX"})
    assert simple.act("go_to", "W_BOX").status_code == 200
    assert near(simple.patrick_at(), W_B) == pytest.approx(REACH)
    assert simple.act("pick", "W_BOX").status_code == 200


def test_a_worker_on_algorithm_1_handed_over_with_a_history_starts_its_shadow_there() -> None:
    # the frames before the wrapper are lost to the shadow: it starts from the worker's world as
    # from a first frame, where each agent present knows what it sees
    worker = Worker(FIG1.scene, MemorySink(), algorithm=Algorithm.SIMPLE)
    for frame in FIG1.frames():
        worker.process(frame)
    live = LiveWorker(worker)
    try:
        picked = asyncio.run(live.act(ActionRequest("PATRICK", ActionKind.PICK, "B_BOX")))
        assert "B_BOX isOn TABLE" in texts(picked.changes[MYSELF].removed)
        with pytest.raises(InvalidAction, match="PATRICK does not know where W_BOX is"):
            asyncio.run(live.act(ActionRequest("PATRICK", ActionKind.GO_TO, "W_BOX")))
    finally:
        live.close()


# -- playing frames now --------------------------------------------------------------------------


def test_played_frames_follow_the_last_one_keeping_their_gaps() -> None:
    frames = [Frame(time=2.0), Frame(time=3.0), Frame(time=4.5)]
    assert [f.time for f in retimed(frames, 10.0, 1.0)] == [11.0, 12.0, 13.5]
    assert [f.time for f in retimed(frames, 0.5, 0.5)] == [1.0, 2.0, 3.5]
    assert [f.time for f in retimed(frames, None, 1.0)] == [2.0, 3.0, 4.5]
    assert retimed([], 3.0, 1.0) == []
