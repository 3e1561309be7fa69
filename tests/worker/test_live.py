"""The live endpoints (:mod:`worker.live`) over the paper's Fig. 1 scene, into a MemorySink:
a frame gives changes, the same frame again none; a bad frame is refused naming the entity and
the field and leaves the worker as it was; the websocket answers each frame and stays open after
a bad one; telling ends a false belief."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import pytest
from fastapi.testclient import TestClient
from websockets.sync.client import connect

from api.background import BackgroundServer
from geometry.scenario.loader import Scenario, paper_scenario
from geometry.sinks import MemorySink
from geometry.types import FactChanges, Pose
from geometry.worker import MYSELF, Worker
from tests.geometry.texts import texts
from worker.live import FrameIn, create_live_app, frame_json, to_frame

FIG1 = paper_scenario("paper-fig1")


FIRST = frame_json(next(FIG1.frames()))
#: the chains of two agents the worker writes at its default depth (the robot is ROBOT)
CHAINS = ("PATRICK~BOB", "PATRICK~ROBOT", "BOB~PATRICK", "BOB~ROBOT")


class ThreadSink(MemorySink):
    """A MemorySink that notes which thread each push came from."""

    def __init__(self) -> None:
        super().__init__()
        self.threads: list[str] = []

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        self.threads.append(threading.current_thread().name)
        super().push(changes)


@dataclass
class Live:
    client: TestClient
    worker: Worker
    sink: ThreadSink


@pytest.fixture
def live() -> Iterator[Live]:
    sink = ThreadSink()
    worker = Worker(FIG1.scene, sink)
    with TestClient(create_live_app(worker)) as client:
        yield Live(client, worker, sink)


def snapshot(worker: Worker) -> tuple[object, ...]:
    """Everything a frame may change (compared by identity: a refused frame replaces nothing)."""
    return (worker.world, worker.beliefs, dict(worker.facts))


def assert_unchanged(before: tuple[object, ...], worker: Worker) -> None:
    after = snapshot(worker)
    assert after[0] is before[0]
    assert after[1] is before[1]
    assert after[2] == before[2]


# --- frames over HTTP ------------------------------------------------------------------------


def test_a_first_frame_gives_every_models_facts(live: Live) -> None:
    answer = live.client.post("/frames", json=FIRST)
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["time"] == 0.0
    assert set(body["changes"]) == {MYSELF, "PATRICK", "BOB", *CHAINS}
    robot = body["changes"][MYSELF]
    assert robot["removed"] == []
    assert "W_BOX isOn TABLE" in robot["added"]
    assert 'W_BOX hasColor "white"' in robot["added"]  # the scene's static facts
    assert robot["added"] == sorted(robot["added"])
    assert texts(live.sink.models[MYSELF]) == set(robot["added"])


def test_the_same_frame_again_changes_nothing(live: Live) -> None:
    assert live.client.post("/frames", json=FIRST).json()["changes"]
    pushes = len(live.sink.pushes)
    again = live.client.post("/frames", json=FIRST)
    assert again.status_code == 200
    assert again.json() == {"time": 0.0, "changes": {}}
    assert len(live.sink.pushes) == pushes  # nothing sent


def test_a_moved_object_changes_only_what_changed(live: Live) -> None:
    live.client.post("/frames", json=FIRST)
    # Bob puts the white box behind the grey box (the orientation is kept when not given)
    moved = live.client.post(
        "/frames", json={"time": 1.0, "objects": {"W_BOX": {"position": [-0.4, 0.26, 0.81]}}}
    ).json()
    robot = moved["changes"][MYSELF]
    # behind the grey box, it is within the robot's reach (the robot stands behind it)
    assert robot["added"] == ["W_BOX isMoving true", "W_BOX isReachableBy ROBOT"]
    assert "W_BOX isVisibleBy PATRICK" in robot["removed"]  # hidden from him now
    assert "B_BOX isNextTo W_BOX" in robot["removed"]
    assert "W_BOX isOn TABLE" in texts(live.sink.models[MYSELF])  # unchanged, not sent again
    assert live.worker.world is not None
    assert live.worker.world.objects["W_BOX"].orientation == (0.0, 0.0, 0.0, 1.0)


def test_what_a_frame_leaves_out_is_carried_over(live: Live) -> None:
    live.client.post("/frames", json=FIRST)
    answer = live.client.post(
        "/frames", json={"time": 1.0, "agents": {"PATRICK": {"present": False}}}
    )
    assert answer.status_code == 200
    assert live.worker.world is not None
    patrick = live.worker.world.agents["PATRICK"]
    assert not patrick.present
    assert patrick.body == FIG1.worlds["a_all_present"].agents["PATRICK"].body
    state = live.client.get("/state").json()
    assert state == {
        "time": 1.0,
        "frames": 2,
        "coalesced": 0,
        "waiting": 0,
        "present": ["BOB", "ROBOT"],
    }


def test_the_worker_runs_on_its_own_thread(live: Live) -> None:
    live.client.post("/frames", json=FIRST)
    assert live.sink.threads and all(t.startswith("oro-geometry") for t in live.sink.threads)


# --- bad frames ----------------------------------------------------------------------------------


BAD_FRAMES: dict[str, tuple[str | dict[str, Any], int, str, str]] = {
    # name: (body, status, entity (or "" for a schema error), field)
    "unknown object": (
        {"time": 1.0, "objects": {"GHOST": {"position": [0, 0, 1]}}},
        400,
        "GHOST",
        "objects['GHOST']",
    ),
    "unknown agent": (
        {"time": 1.0, "agents": {"ALICE": {"present": True}}},
        400,
        "ALICE",
        "agents['ALICE']",
    ),
    "an agent as an object": (
        {"time": 1.0, "objects": {"PATRICK": {"position": [0, 0, 1]}}},
        400,
        "PATRICK",
        "objects['PATRICK']",
    ),
    "NaN": (
        '{"time": 1.0, "objects": {"W_BOX": {"position": [NaN, 0, 0.81]}}}',
        400,
        "W_BOX",
        "objects['W_BOX'].position[0]",
    ),
    "infinite time": ('{"time": Infinity}', 400, "frame", "time"),
    "non-unit quaternion": (
        {
            "time": 1.0,
            "objects": {"W_BOX": {"position": [0, 0, 0.81], "orientation": [0, 0, 1, 1]}},
        },
        400,
        "W_BOX",
        "objects['W_BOX'].orientation",
    ),
    "time going back": ({"time": -1.0}, 400, "frame", "time"),
    "removed and perceived": (
        {"time": 1.0, "objects": {"W_BOX": {"position": [0, 0, 0.81]}}, "removed": ["W_BOX"]},
        400,
        "W_BOX",
        "removed['W_BOX']",
    ),
    "missing time": ({"objects": {}}, 422, "", "body.time"),
    "missing position": (
        {"time": 1.0, "objects": {"W_BOX": {"orientation": [0, 0, 0, 1]}}},
        422,
        "",
        "body.objects.W_BOX.position",
    ),
    "two coordinates": (
        {"time": 1.0, "objects": {"W_BOX": {"position": [0, 0]}}},
        422,
        "",
        "body.objects.W_BOX.position",
    ),
    "a string for a number": (
        {"time": 1.0, "objects": {"W_BOX": {"position": ["0", 0, 0.81]}}},
        422,
        "",
        "body.objects.W_BOX.position.0",
    ),
    "an unknown field": (
        {"time": 1.0, "objects": {"W_BOX": {"position": [0, 0, 0.81], "colour": "white"}}},
        422,
        "",
        "body.objects.W_BOX.colour",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD_FRAMES))
def test_a_bad_frame_is_refused_naming_entity_and_field_and_changes_nothing(
    live: Live, name: str
) -> None:
    live.client.post("/frames", json=FIRST)
    before = snapshot(live.worker)
    pushes = len(live.sink.pushes)
    frame, status, entity, field = BAD_FRAMES[name]
    if isinstance(frame, str):
        answer = live.client.post(
            "/frames", content=frame, headers={"content-type": "application/json"}
        )
    else:
        answer = live.client.post("/frames", json=frame)
    assert answer.status_code == status, answer.text
    body = answer.json()
    assert set(body) == {"error", "message", "detail"}
    if status == 400:
        assert body["error"] == "invalid_frame"
        assert body["detail"]["time"] in (1.0, -1.0, "inf")
        assert body["detail"]["entity"] == entity
        assert body["detail"]["field"] == field
        assert entity in body["message"] and field in body["message"]
    else:
        assert body["error"] == "schema"
        assert field in [problem["field"] for problem in body["detail"]]
    assert_unchanged(before, live.worker)
    assert len(live.sink.pushes) == pushes
    assert live.client.get("/state").json()["frames"] == 1


def test_an_agent_never_seen_needs_its_body_and_head(live: Live) -> None:
    answer = live.client.post(
        "/frames", json={"time": 0.0, "agents": {"PATRICK": {"present": True}}}
    )
    assert answer.status_code == 400
    assert answer.json()["detail"] == {
        "entity": "PATRICK",
        "field": "agents['PATRICK'].body",
        "time": 0.0,
    }
    assert live.worker.world is None


# --- the websocket -------------------------------------------------------------------------------


def test_the_websocket_answers_each_frame_and_stays_open_after_a_bad_one(live: Live) -> None:
    with live.client.websocket_connect("/frames") as socket:
        socket.send_text(json.dumps(FIRST))
        first = socket.receive_json()
        assert first["time"] == 0.0 and set(first["changes"]) == {
            MYSELF,
            "PATRICK",
            "BOB",
            *CHAINS,
        }

        socket.send_text(json.dumps(FIRST))
        assert socket.receive_json() == {"time": 0.0, "changes": {}}

        before = snapshot(live.worker)
        socket.send_text('{"time": 1.0, "objects": {"W_BOX": {"position": [NaN, 0, 0.81]}}}')
        refused = socket.receive_json()
        assert refused["error"] == "invalid_frame"
        assert refused["detail"]["entity"] == "W_BOX"
        assert refused["detail"]["field"] == "objects['W_BOX'].position[0]"
        socket.send_text('{"time": 1.0, "objects": {"W_BOX": {}}}')
        schema = socket.receive_json()
        assert schema["error"] == "schema"
        assert [p["field"] for p in schema["detail"]] == ["objects.W_BOX.position"]
        socket.send_text("not json")
        assert socket.receive_json()["error"] == "parse_error"
        socket.send_bytes(b"{}")
        assert socket.receive_json()["error"] == "invalid_argument"
        assert_unchanged(before, live.worker)

        # still open, and the worker carries on
        socket.send_text(json.dumps({"time": 1.0, "agents": {"PATRICK": {"present": False}}}))
        left = socket.receive_json()
        assert left["time"] == 1.0
        assert "PATRICK" not in left["changes"]  # an agent away keeps his model as it was
    assert live.client.get("/state").json()["frames"] == 3  # the refused ones do not count


def test_an_oversized_websocket_message_is_answered_not_applied() -> None:
    worker = Worker(FIG1.scene, MemorySink())
    with (
        TestClient(create_live_app(worker, max_message_bytes=64)) as client,
        client.websocket_connect("/frames") as socket,
    ):
        socket.send_text(json.dumps(FIRST))
        assert socket.receive_json()["error"] == "too_large"
    assert worker.world is None


# --- text no encoding carries, JSON nested too deep -----------------------------------------

LONE = "\\ud800"  # a lone surrogate, as JSON writes it

#: frames with a lone surrogate where an id goes, and the field the refusal names
SURROGATE_FRAMES = {
    "an object id": (
        f'{{"time": 1.0, "objects": {{"{LONE}": {{"position": [0, 0, 0]}}}}}}',
        "objects",
    ),
    "an agent id": (f'{{"time": 1.0, "agents": {{"{LONE}": {{"present": false}}}}}}', "agents"),
    "a removed id": (f'{{"time": 1.0, "removed": ["{LONE}"]}}', "removed"),
}


@pytest.mark.parametrize("case", sorted(SURROGATE_FRAMES))
def test_a_lone_surrogate_in_a_frame_is_400_naming_the_field_and_changes_nothing(
    live: Live, case: str
) -> None:
    live.client.post("/frames", json=FIRST)
    before = snapshot(live.worker)
    frame, field = SURROGATE_FRAMES[case]

    answer = live.client.post(
        "/frames", content=frame, headers={"content-type": "application/json"}
    )

    assert answer.status_code == 400, answer.text
    answer.content.decode("utf-8")
    body = answer.json()
    assert body["error"] == "invalid_frame"
    assert body["detail"]["field"] == f"{field}['\\ud800']"
    assert body["detail"]["entity"] == "\\ud800"  # written out
    assert_unchanged(before, live.worker)


@pytest.mark.parametrize("depth", [65, 1_000, 100_000])
def test_a_frame_nested_too_deep_is_400_over_http_and_the_websocket(live: Live, depth: int) -> None:
    live.client.post("/frames", json=FIRST)
    before = snapshot(live.worker)
    frame = '{"time": 1.0, "objects": ' + "[" * depth + "]" * depth + "}"

    answer = live.client.post(
        "/frames", content=frame, headers={"content-type": "application/json"}
    )
    assert answer.status_code == 400, answer.text
    assert answer.json()["error"] == "json_too_deep"
    assert answer.json()["detail"]["max_json_depth"] == 64
    with live.client.websocket_connect("/frames") as socket:
        socket.send_text('{"a":' * depth + "1" + "}" * depth)
        refused = socket.receive_json()
        assert refused["error"] == "json_too_deep"
        assert_unchanged(before, live.worker)
        socket.send_text(json.dumps(FIRST))  # still open
        assert socket.receive_json() == {"time": 0.0, "changes": {}}


def test_over_a_real_socket_a_refusal_echoing_a_surrogate_arrives_and_the_socket_stays_open() -> (
    None
):
    worker = Worker(FIG1.scene, MemorySink())
    with BackgroundServer(create_live_app(worker)) as server:
        url = server.url.replace("http", "ws") + "/frames"
        with connect(url) as socket:
            for frame, _field in SURROGATE_FRAMES.values():
                socket.send(frame)
                reply = json.loads(socket.recv(timeout=10))
                assert reply["error"] == "invalid_frame"
            socket.send("[" * 5_000 + "]" * 5_000)
            assert json.loads(socket.recv(timeout=10))["error"] == "json_too_deep"
            socket.send(json.dumps(FIRST))
            assert json.loads(socket.recv(timeout=10))["time"] == 0.0
    assert worker.world is not None and worker.world.time == 0.0


# --- tell --------------------------------------------------------------------------------------


def replay_over_http(client: TestClient, scenario: Scenario) -> None:
    for frame in scenario.frames():
        assert client.post("/frames", json=frame_json(frame)).status_code == 200


def test_telling_ends_a_false_belief(live: Live) -> None:
    replay_over_http(live.client, FIG1)
    # back, Patrick still believes the white box is next to the grey box
    assert "GREY_BOX isNextTo W_BOX" in texts(live.sink.models["PATRICK"])
    assert "GREY_BOX isNextTo W_BOX" not in texts(live.sink.models[MYSELF])
    told = live.client.post("/tell", json={"agent": "PATRICK", "object": "W_BOX"})
    assert told.status_code == 200, told.text
    body = told.json()
    # said in public: Bob, beside the robot, hears it, so he believes Patrick knows, and
    # Patrick believes Bob heard and that the robot knows what it said
    assert set(body["changes"]) == {"PATRICK", "PATRICK~ROBOT", "PATRICK~BOB", "BOB~PATRICK"}
    for model in body["changes"]:
        assert "PINK_TRASHBIN isNextTo W_BOX" in texts(live.sink.models[model]), model
    assert "GREY_BOX isNextTo W_BOX" in body["changes"]["PATRICK"]["removed"]
    assert "PINK_TRASHBIN isNextTo W_BOX" in body["changes"]["PATRICK"]["added"]


def test_telling_in_private_reaches_only_the_listener(live: Live) -> None:
    replay_over_http(live.client, FIG1)
    told = live.client.post("/tell", json={"agent": "PATRICK", "object": "W_BOX", "private": True})
    assert told.status_code == 200, told.text
    assert set(told.json()["changes"]) == {"PATRICK", "PATRICK~ROBOT"}
    # Bob still believes Patrick believes the box is by the grey box
    assert "GREY_BOX isNextTo W_BOX" in texts(live.sink.models["BOB~PATRICK"])
    assert "PINK_TRASHBIN isNextTo W_BOX" not in texts(live.sink.models["BOB~PATRICK"])


@pytest.mark.parametrize("private", ["yes", 1, None, [True]])
def test_a_tell_whose_private_is_no_boolean_is_refused_naming_it(
    live: Live, private: object
) -> None:
    replay_over_http(live.client, FIG1)
    before = snapshot(live.worker)
    told = {"agent": "PATRICK", "object": "W_BOX", "private": private}
    answer = live.client.post("/tell", json=told)
    assert answer.status_code == 422, answer.text
    body = answer.json()
    assert body["error"] == "schema"
    assert [problem["field"] for problem in body["detail"]] == ["body.private"]
    assert_unchanged(before, live.worker)


@pytest.mark.parametrize(
    ("told", "status"),
    [
        ({"agent": "ALICE", "object": "W_BOX"}, 400),
        ({"agent": "PATRICK", "object": "TABLE"}, 400),  # not a movable object
        ({"agent": "PATRICK"}, 422),
        ({"agent": "PATRICK", "object": "W_BOX", "loudly": True}, 422),
    ],
)
def test_a_bad_tell_is_refused(live: Live, told: dict[str, Any], status: int) -> None:
    live.client.post("/frames", json=FIRST)
    before = snapshot(live.worker)
    answer = live.client.post("/tell", json=told)
    assert answer.status_code == status
    assert set(answer.json()) == {"error", "message", "detail"}
    assert_unchanged(before, live.worker)


def test_telling_before_any_frame_is_refused(live: Live) -> None:
    answer = live.client.post("/tell", json={"agent": "PATRICK", "object": "W_BOX"})
    assert answer.status_code == 400
    assert "nothing perceived yet" in answer.json()["message"]


# --- the token, the conversion -----------------------------------------------------------------


def test_with_a_token_every_endpoint_needs_it() -> None:
    worker = Worker(FIG1.scene, MemorySink())
    with TestClient(create_live_app(worker, token="s3cret")) as client:
        assert client.post("/frames", json=FIRST).status_code == 401
        assert client.get("/health").status_code == 401
        assert client.get("/state").status_code == 401
        with pytest.raises(Exception), client.websocket_connect("/frames"):  # noqa: B017
            pass
        assert worker.world is None
        good = {"Authorization": "Bearer s3cret"}
        assert client.post("/frames", json=FIRST, headers=good).status_code == 200
        assert client.get("/health", headers=good).json()["frames"] == 1
        with client.websocket_connect("/frames", headers=good) as socket:
            socket.send_text(json.dumps(FIRST))
            assert socket.receive_json()["changes"] == {}


@pytest.fixture
def guarded() -> Iterator[TestClient]:
    with TestClient(create_live_app(Worker(FIG1.scene, MemorySink()), token="s3cret")) as client:
        yield client


GOOD = {"Authorization": "Bearer s3cret"}


@pytest.mark.parametrize(
    ("method", "path"),
    [
        ("GET", "/nope"),
        ("POST", "/admin"),
        ("DELETE", "/health"),
        ("PUT", "/frames"),
        ("OPTIONS", "/state"),
        ("HEAD", "/health"),
        ("HEAD", "/frames"),
    ],
)
def test_with_a_token_any_path_and_method_without_it_is_401_not_404_or_405(
    guarded: TestClient, method: str, path: str
) -> None:
    response = guarded.request(method, path)

    assert response.status_code == 401
    assert "allow" not in response.headers
    if method != "HEAD":
        assert response.json()["error"] == "unauthorized"


def test_with_the_token_unknown_paths_are_404_and_wrong_methods_405_naming_the_methods(
    guarded: TestClient,
) -> None:
    unknown = guarded.get("/nope", headers=GOOD)
    wrong = guarded.put("/frames", headers=GOOD)

    assert unknown.status_code == 404
    assert wrong.status_code == 405
    assert wrong.headers["allow"] == "POST"


def test_the_scheme_of_the_token_is_case_insensitive(guarded: TestClient) -> None:
    assert guarded.get("/health", headers={"Authorization": "bearer s3cret"}).status_code == 200


@pytest.mark.parametrize("path", ["/health", "/state"])
def test_head_answers_where_get_does_without_a_body(guarded: TestClient, path: str) -> None:
    got = guarded.get(path, headers=GOOD)
    head = guarded.head(path, headers=GOOD)

    assert head.status_code == got.status_code == 200
    assert head.content == b""
    assert head.headers["content-length"] == str(len(got.content))


def test_a_frame_not_sent_as_json_is_415_and_one_not_utf8_400(live: Live) -> None:
    text = live.client.post("/frames", content=json.dumps(FIRST).encode())
    not_utf8 = live.client.post(
        "/frames",
        content=b'{"time": 0, "removed": ["\xff"]}',
        headers={"content-type": "application/json"},
    )

    assert text.status_code == 415
    assert text.json()["detail"]["content_type"] is None
    assert not_utf8.status_code == 400
    assert not_utf8.json()["detail"] == {
        "encoding": "UTF-8",
        "byte_offset": 25,
        "reason": "invalid start byte",
    }
    assert live.worker.world is None


def test_to_frame_keeps_orientations_and_states() -> None:
    frame = next(FIG1.frames())
    world = FIG1.worlds["a_all_present"]
    data = FrameIn.model_validate(
        {
            "time": 9.0,
            "objects": {
                "W_BOX": {"position": [0.1, 0.0, 0.81]},
                "B_BOX": {"position": [0, 0, 1], "orientation": [0, 0, 0, 1]},
            },
            "agents": {"BOB": {"head": {"position": [1.15, -0.55, 1.6]}}},
        }
    )
    converted = to_frame(data, world, FIG1.scene)
    assert converted.objects["W_BOX"] == Pose((0.1, 0.0, 0.81), world.objects["W_BOX"].orientation)
    assert converted.objects["B_BOX"] == Pose((0, 0, 1))
    bob = converted.agents["BOB"]
    assert bob.body == world.agents["BOB"].body
    assert bob.head.orientation == world.agents["BOB"].head.orientation
    assert bob.present
    assert set(converted.agents) == {"BOB"}  # the others are carried over by the worker
    assert frame.time == 0.0
