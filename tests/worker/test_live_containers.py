"""Live frames that open and close containers (:mod:`worker.live`): the wire's ``containers``
field, what it changes in the models, and its refusals (a state that is neither is a 422 naming
the field, what is no container a 400 ``invalid_frame`` naming the entity and the field), each
leaving the worker as it was."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from geometry.scenario.loader import load_scenario
from geometry.sinks import MemorySink
from geometry.types import ContainerState, Frame
from geometry.worker import MYSELF, Worker
from worker.live import FrameIn, create_live_app, frame_json, to_frame

OPEN_BIN = load_scenario(Path(__file__).parents[1] / "geometry" / "stories" / "open-bin.yaml")
START = frame_json(OPEN_BIN.steps[0].frames[0])


@pytest.fixture
def live() -> Iterator[tuple[TestClient, Worker]]:
    worker = Worker(OPEN_BIN.scene, MemorySink())
    with TestClient(create_live_app(worker)) as client:
        assert client.post("/frames", json=START).status_code == 200
        yield client, worker


def changes(client: TestClient, frame: dict[str, object]) -> dict[str, dict[str, list[str]]]:
    answer = client.post("/frames", json=frame)
    assert answer.status_code == 200, answer.text
    result: dict[str, dict[str, list[str]]] = answer.json()["changes"]
    return result


def test_closing_the_bin_hides_the_box_and_opening_it_shows_it_again(
    live: tuple[TestClient, Worker],
) -> None:
    client, worker = live
    assert ("W_BOX", "isVisibleBy", "PATRICK") in worker.facts[MYSELF]
    closed = changes(client, {"time": 1.0, "containers": {"BIN": "closed"}})
    assert "W_BOX isVisibleBy PATRICK" in closed[MYSELF]["removed"]
    assert "W_BOX isVisibleBy PATRICK" in closed["PATRICK"]["removed"]
    assert "W_BOX isIn BIN" not in closed["PATRICK"]["removed"]  # he keeps his belief
    assert worker.world is not None
    assert worker.world.containers == {"BIN": ContainerState.CLOSED}
    assert changes(client, {"time": 2.0}) == {}  # carried over: nothing changes
    opened = changes(client, {"time": 3.0, "containers": {"BIN": "open"}})
    assert "W_BOX isVisibleBy PATRICK" in opened[MYSELF]["added"]


@pytest.mark.parametrize(
    ("frame", "status", "field"),
    [
        ({"time": 1.0, "containers": {"BIN": "ajar"}}, 422, "body.containers.BIN"),
        ({"time": 1.0, "containers": {"BIN": True}}, 422, "body.containers.BIN"),
        ({"time": 1.0, "containers": ["BIN"]}, 422, "body.containers"),
        ({"time": 1.0, "containers": {"W_BOX": "open"}}, 400, "containers['W_BOX']"),
        ({"time": 1.0, "containers": {"GHOST": "open"}}, 400, "containers['GHOST']"),
        ({"time": 1.0, "containers": {"PATRICK": "open"}}, 400, "containers['PATRICK']"),
    ],
)
def test_a_bad_container_state_is_refused_naming_the_field(
    live: tuple[TestClient, Worker], frame: dict[str, object], status: int, field: str
) -> None:
    client, worker = live
    world, facts = worker.world, dict(worker.facts)
    answer = client.post("/frames", json=frame)
    assert answer.status_code == status, answer.text
    body = answer.json()
    if status == 400:
        assert body["error"] == "invalid_frame"
        assert body["detail"]["field"] == field
        assert field in body["message"]
    else:
        assert body["error"] == "schema"
        assert field in [problem["field"] for problem in body["detail"]]
    assert worker.world is world
    assert worker.facts == facts


def test_a_frame_with_containers_goes_to_the_wire_and_back() -> None:
    frame = Frame(time=4.0, containers={"BIN": ContainerState.CLOSED})
    wire = frame_json(frame)
    assert wire["containers"] == {"BIN": "closed"}
    back = to_frame(FrameIn.model_validate(wire), None, OPEN_BIN.scene)
    assert back == frame
