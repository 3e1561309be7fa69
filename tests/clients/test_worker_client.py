"""The geometry worker's client (:class:`clients.WorkerClient`) against the real apps in-process:
the stand-alone live worker (``oro worker --listen``) and the one embedded in
``oro serve --scenario paper-fig1`` (under ``/geometry``); typed results, and errors mapped to the
client's tree."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import (
    ActionRefused,
    BadRequest,
    FrameChanges,
    ModelChanges,
    NotFound,
    ProtocolError,
    Replayed,
    Timeout,
    TransportError,
    Unauthorized,
    WorkerClient,
    WorkerState,
)
from geometry.scenario.loader import SCENARIOS_DIR, paper_scenario
from geometry.simulation.actions import ActionKind
from geometry.sinks import MemorySink
from geometry.worker import Worker
from tests.api.conftest import AppTransport, LiveServer
from worker.live import create_live_app, frame_json

FIG1_FILE = SCENARIOS_DIR / "paper-fig1.yaml"
FIG1 = paper_scenario("paper-fig1")


FIRST = frame_json(next(FIG1.frames()))


@pytest.fixture
def standalone() -> Iterator[WorkerClient]:
    """A client of ``oro worker --listen``'s app, on Fig. 1's scene, no frame yet."""
    with (
        TestClient(create_live_app(Worker(FIG1.scene, MemorySink()))) as http,
        WorkerClient("http://testserver", transport=AppTransport(http)) as worker,
    ):
        yield worker


@pytest.fixture
def server() -> Iterator[TestClient]:
    """``oro serve --scenario paper-fig1``, its story replayed (Patrick back, falsely believing
    the white box is next to the grey box)."""
    with TestClient(create_app(ServerSettings(memory=True, scenario=FIG1_FILE))) as http:
        yield http


@pytest.fixture
def embedded(server: TestClient) -> Iterator[WorkerClient]:
    with WorkerClient("http://testserver/geometry", transport=AppTransport(server)) as worker:
        yield worker


def holds(server: TestClient, model: str, statement: str) -> bool:
    answer = server.post(f"/models/{model}/check", json={"statements": [statement]})
    assert answer.status_code == 200, answer.text
    result: bool = answer.json()["holds"]
    return result


# -- typed results ------------------------------------------------------------------------------


def test_a_frame_gives_each_models_changes_typed(standalone: WorkerClient) -> None:
    first = standalone.frame(FIRST)
    assert isinstance(first, FrameChanges) and first
    assert first.time == 0.0
    # and each pair's chain (the worker's default depth, 2)
    chains = {"PATRICK~BOB", "PATRICK~ROBOT", "BOB~PATRICK", "BOB~ROBOT"}
    assert set(first.changes) == {"myself", "PATRICK", "BOB", *chains}
    robot = first.of("myself")
    assert isinstance(robot, ModelChanges) and robot.removed == ()
    assert "W_BOX isOn TABLE" in robot.added and list(robot.added) == sorted(robot.added)
    again = standalone.frame(FIRST)
    assert not again and again.changes == {} and again.of("myself") == ModelChanges()
    assert standalone.state() == WorkerState(
        time=0.0, frames=2, present=("BOB", "PATRICK", "ROBOT")
    )


def test_a_fresh_worker_s_state(standalone: WorkerClient) -> None:
    assert standalone.state() == WorkerState(time=None, frames=0, present=())


def test_patrick_s_plan_through_the_embedded_worker(
    embedded: WorkerClient, server: TestClient
) -> None:
    walked = embedded.act("PATRICK", "go_to", "W_BOX")
    assert walked.time == 9.0  # the story ends at 7: the walk at 8, then standing there
    with pytest.raises(ActionRefused) as refused:
        embedded.act("PATRICK", "pick", "W_BOX")
    assert isinstance(refused.value, BadRequest) and refused.value.status == 400
    assert refused.value.kind == "invalid_action"
    assert refused.value.detail == {"agent": "PATRICK", "action": "pick", "field": "object"}
    assert "PATRICK looked for it next to GREY_BOX" in refused.value.message

    told = embedded.tell("PATRICK", "W_BOX")
    assert set(told.changes) <= {"PATRICK"}
    # an enum whose values are the wire's strings (the planner's, the worker's) will do
    embedded.act("PATRICK", ActionKind.GO_TO, "W_BOX")
    embedded.act("PATRICK", "pick", "W_BOX")
    thrown = embedded.act("PATRICK", "throw", "W_BOX", "PINK_TRASHBIN")
    assert "W_BOX isIn PINK_TRASHBIN" in thrown.of("myself").added
    assert "W_BOX isIn PINK_TRASHBIN" in thrown.of("PATRICK").added
    assert holds(server, "PATRICK", "W_BOX isIn PINK_TRASHBIN")


def test_telling_in_private_and_in_public(embedded: WorkerClient, server: TestClient) -> None:
    told = embedded.tell("PATRICK", "W_BOX", private=True)
    assert set(told.changes) == {"PATRICK", "PATRICK~ROBOT"}
    assert holds(server, "PATRICK", "W_BOX isNextTo PINK_TRASHBIN")
    assert holds(server, "BOB~PATRICK", "W_BOX isNextTo GREY_BOX")  # Bob did not hear it
    again = embedded.tell("PATRICK", "W_BOX")  # in public: now Bob hears it
    assert set(again.changes) == {"PATRICK~BOB", "BOB~PATRICK"}
    assert holds(server, "BOB~PATRICK", "W_BOX isNextTo PINK_TRASHBIN")


def test_replay_and_play_the_story(embedded: WorkerClient, server: TestClient) -> None:
    replayed = embedded.replay(until="a_all_present")
    assert replayed == Replayed(scenario="paper-fig1", steps=("a_all_present",), frames=2, time=1.0)
    away = embedded.play("b_patrick_away")
    assert away.time == 4.0
    assert embedded.state().present == ("BOB", "ROBOT")
    assert embedded.replay().steps[-1] == "d_patrick_looks_behind_grey_box"
    assert holds(server, "PATRICK", "W_BOX isNextTo GREY_BOX")


# -- errors -------------------------------------------------------------------------------------


def test_refusals_are_the_client_s_errors(standalone: WorkerClient) -> None:
    with pytest.raises(ActionRefused, match="nothing perceived yet"):
        standalone.act("PATRICK", "pick", "W_BOX")
    with pytest.raises(BadRequest) as bad_frame:
        standalone.frame({"time": 0.0, "objects": {"GHOST": {"position": [0, 0, 0]}}})
    assert bad_frame.value.kind == "invalid_frame"
    assert bad_frame.value.detail["entity"] == "GHOST"
    with pytest.raises(BadRequest) as schema:
        standalone.act("PATRICK", "fly", "W_BOX")
    assert schema.value.kind == "schema" and schema.value.status == 422
    # the stand-alone worker has no story to play
    with pytest.raises(NotFound):
        standalone.play("c_patrick_back")


def test_an_unknown_step_is_refused_listing_the_steps(embedded: WorkerClient) -> None:
    with pytest.raises(BadRequest) as refused:
        embedded.play("e_the_end")
    assert "e_the_end" in refused.value.message
    assert refused.value.detail["steps"][0] == "a_all_present"


def test_a_token_is_sent_and_a_wrong_one_refused() -> None:
    app = create_live_app(Worker(FIG1.scene, MemorySink()), token="s3cret")
    with TestClient(app) as http:
        with pytest.raises(Unauthorized):
            WorkerClient("http://testserver", transport=AppTransport(http)).state()
        with WorkerClient(
            "http://testserver", transport=AppTransport(http), token="s3cret"
        ) as worker:
            assert worker.state().frames == 0


def test_no_answer_is_a_transport_error_or_a_timeout() -> None:
    def refuse(request: httpx.Request) -> httpx.Response:
        raise httpx.ConnectError("connection refused", request=request)

    def hang(request: httpx.Request) -> httpx.Response:
        raise httpx.ReadTimeout("no answer", request=request)

    with (
        WorkerClient(transport=httpx.MockTransport(refuse)) as worker,
        pytest.raises(TransportError, match=r"127\.0\.0\.1:6971/state"),
    ):
        worker.state()
    with (
        WorkerClient("http://worker:1", transport=httpx.MockTransport(hang), timeout=0.5) as w,
        pytest.raises(Timeout),
    ):
        w.tell("PATRICK", "W_BOX")


def test_an_answer_of_another_shape_is_a_protocol_error() -> None:
    def odd(request: httpx.Request) -> httpx.Response:
        return httpx.Response(200, json={"time": "soon", "changes": {}})

    with (
        WorkerClient(transport=httpx.MockTransport(odd)) as worker,
        pytest.raises(ProtocolError, match="'time'"),
    ):
        worker.tell("PATRICK", "W_BOX")


def test_a_folded_frame_says_which_frame_carries_its_changes() -> None:
    def folded(request: httpx.Request) -> httpx.Response:
        return httpx.Response(200, json={"time": 1.0, "changes": {}, "coalesced_into": 1.5})

    with WorkerClient(transport=httpx.MockTransport(folded)) as worker:
        answer = worker.frame({"time": 1.0, "objects": {}, "agents": {}})
    assert answer == FrameChanges(time=1.0, coalesced_into=1.5)
    assert not answer


def test_a_frame_applied_on_its_own_is_not_folded(standalone: WorkerClient) -> None:
    assert standalone.frame(FIRST).coalesced_into is None


def test_a_closed_client_sends_nothing(standalone: WorkerClient) -> None:
    standalone.close()
    with pytest.raises(TransportError, match="closed"):
        standalone.state()


def test_over_a_real_socket() -> None:
    app = create_app(ServerSettings(memory=True, scenario=FIG1_FILE))
    with LiveServer(app) as served, WorkerClient(f"{served.url}/geometry") as worker:
        assert worker.state().frames == 8
        assert worker.act("PATRICK", "pick", "B_BOX").of("myself").removed
