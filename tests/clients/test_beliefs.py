"""Reading every agent's beliefs from the server: the paper's cases, from the models the
geometry worker fills (the embedded worker on the paper's scenarios, in-process)."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.beliefs import MAX_READS, BeliefSnapshot, Knowledge, read_beliefs
from clients.errors import Conflict, UnknownAgent, UnknownModel
from geometry.scenario.loader import SCENARIOS_DIR
from tests.api.conftest import AppTransport


def beliefs_in(scenario: str) -> Iterator[BeliefSnapshot]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / f"{scenario}.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
    ):
        yield read_beliefs(kb)


@pytest.fixture(scope="module")
def fig1() -> Iterator[BeliefSnapshot]:
    yield from beliefs_in("paper-fig1")


@pytest.fixture(scope="module")
def fig2() -> Iterator[BeliefSnapshot]:
    yield from beliefs_in("paper-fig2")


def test_the_snapshot_names_the_robot_the_humans_and_the_movable_objects(
    fig1: BeliefSnapshot,
) -> None:
    assert fig1.robot == "ROBOT"
    assert fig1.humans == ("BOB", "PATRICK")
    # the grey box is a Box too, but it is furniture-like: not belief-tracked
    assert fig1.objects == ("B_BOX", "W_BOX")


def test_patrick_back_holds_a_distinct_belief_about_the_white_box(fig1: BeliefSnapshot) -> None:
    assert fig1.knowledge("PATRICK", "W_BOX") is Knowledge.DISTINCT
    assert ("isNextTo", "GREY_BOX") in fig1.location("W_BOX", "PATRICK")
    assert ("isNextTo", "PINK_TRASHBIN") in fig1.location("W_BOX")
    assert fig1.knowledge("PATRICK", "B_BOX") is Knowledge.SHARED
    assert fig1.knowledge("BOB", "W_BOX") is Knowledge.SHARED
    assert fig1.knowledge("ROBOT", "W_BOX") is Knowledge.SHARED


def test_patrick_back_knows_he_does_not_know_where_the_black_box_is(
    fig2: BeliefSnapshot,
) -> None:
    assert fig2.knowledge("PATRICK", "B_BOX") is Knowledge.UNKNOWN
    assert fig2.knowledge("PATRICK", "W_BOX") is Knowledge.SHARED


def test_telling_makes_a_belief_shared(fig1: BeliefSnapshot, fig2: BeliefSnapshot) -> None:
    assert fig1.with_shared("PATRICK", "W_BOX").knowledge("PATRICK", "W_BOX") is Knowledge.SHARED
    assert fig2.with_shared("PATRICK", "B_BOX").knowledge("PATRICK", "B_BOX") is Knowledge.SHARED
    # the snapshot itself is unchanged
    assert fig1.knowledge("PATRICK", "W_BOX") is Knowledge.DISTINCT


def test_reach_comes_from_the_robot_s_model(fig1: BeliefSnapshot) -> None:
    assert fig1.reaches("PATRICK", "B_BOX")
    assert not fig1.reaches("PATRICK", "W_BOX")


def test_an_object_the_robot_does_not_locate_is_robot_unknown(fig1: BeliefSnapshot) -> None:
    assert fig1.knowledge("PATRICK", "GREY_BOX") is Knowledge.ROBOT_UNKNOWN


def test_an_unknown_human_is_refused_by_name() -> None:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
        pytest.raises(UnknownAgent, match="NOBODY"),
    ):
        read_beliefs(kb, humans=["NOBODY"])


def test_a_name_that_is_a_model_but_no_human_is_refused_with_the_humans() -> None:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
        pytest.raises(UnknownAgent, match=r"BOB~PATRICK is not a human .*humans: BOB, PATRICK"),
    ):
        read_beliefs(kb, humans=["BOB~PATRICK"])


def move_white_box(kb: KnowledgeClient, spot: str) -> None:
    """Bob puts the white box on ``spot`` in front of everyone: one revision of the robot's
    and Patrick's models, as a frame is."""
    place = {
        "remove": ["W_BOX isNextTo *", "* isNextTo W_BOX", "W_BOX isOn *", "W_BOX isIn *"],
        "add": [f"W_BOX isOn {spot}"],
    }
    kb.revise_each({"myself": place, "PATRICK": place})


class MovesBeforeEveryRequest(httpx.BaseTransport):
    """The app, where another client moves the white box (in every model at once) before every
    request of the reader, and ``also`` happens before each ``POST /finds``: the server never
    stands still between two of the reader's requests."""

    def __init__(self, http: TestClient, also: Callable[[KnowledgeClient], None] | None = None):
        self._app = AppTransport(http)
        self.other = KnowledgeClient(transport=AppTransport(http))
        self._also = also
        #: the reader's requests, ``METHOD path``
        self.requests: list[str] = []

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        self.requests.append(f"{request.method} {request.url.path}")
        move_white_box(self.other, f"SPOT_{len(self.requests)}")
        if self._also is not None and request.url.path == "/finds":
            self._also(self.other)
        return self._app.handle_request(request)


@pytest.fixture
def fig1_http() -> Iterator[TestClient]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
    with TestClient(create_app(settings)) as http:
        yield http


def test_beliefs_read_while_the_box_keeps_moving_are_one_revision_s(
    fig1_http: TestClient,
) -> None:
    """Finds one by one would see the robot's model before a move and Patrick's after it (a
    false belief that never was), or never stand still; the one request sees one revision."""
    transport = MovesBeforeEveryRequest(fig1_http)
    with KnowledgeClient(transport=transport) as kb:
        beliefs = read_beliefs(kb, humans=["PATRICK"])

    assert transport.requests == ["POST /finds"]
    assert beliefs.location("W_BOX") == {("isOn", "SPOT_1")}
    assert beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.SHARED


def test_every_human_s_beliefs_are_read_in_one_request_after_the_models(
    fig1_http: TestClient,
) -> None:
    transport = MovesBeforeEveryRequest(fig1_http)
    with KnowledgeClient(transport=transport) as kb:
        beliefs = read_beliefs(kb)

    assert transport.requests == ["GET /models", "POST /finds"]
    assert beliefs.humans == ("BOB", "PATRICK")
    assert beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.SHARED
    assert beliefs.location("W_BOX") == {("isOn", "SPOT_2")}


def test_a_human_who_appears_after_the_models_were_listed_is_read_again(
    fig1_http: TestClient,
) -> None:
    arrived: list[str] = []

    def someone_arrives_once(other: KnowledgeClient) -> None:
        if not arrived:
            arrived.append("ALICE")
            other.add(["ALICE rdf:type Human", "ALICE isNextTo TABLE"])

    transport = MovesBeforeEveryRequest(fig1_http, someone_arrives_once)
    with KnowledgeClient(transport=transport) as kb:
        beliefs = read_beliefs(kb)

    assert transport.requests == ["GET /models", "POST /finds", "POST /finds"]
    assert beliefs.humans == ("ALICE", "BOB", "PATRICK")
    assert beliefs.knowledge("ALICE", "W_BOX") is Knowledge.UNKNOWN
    assert beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.SHARED


def test_humans_who_keep_appearing_are_refused_not_half_read(fig1_http: TestClient) -> None:
    def someone_arrives(other: KnowledgeClient) -> None:
        other.add([f"HUMAN_{other.health().revision} rdf:type Human"])

    transport = MovesBeforeEveryRequest(fig1_http, someone_arrives)
    with (
        KnowledgeClient(transport=transport) as kb,
        pytest.raises(Conflict, match=f"agents changed .* {MAX_READS} times in a row"),
    ):
        read_beliefs(kb)
    # it read again each time, and never more than it says
    assert transport.requests == ["GET /models", *["POST /finds"] * MAX_READS]


def test_a_model_listed_then_gone_is_listed_again(fig1_http: TestClient) -> None:
    def the_visitor_s_model_goes_once(other: KnowledgeClient) -> None:
        if "VISITOR" in other.models():
            other.delete_model("VISITOR")

    transport = MovesBeforeEveryRequest(fig1_http, the_visitor_s_model_goes_once)
    with KnowledgeClient(transport=transport) as kb:
        transport.other.create_model("VISITOR")  # an agent's model, no human's
        beliefs = read_beliefs(kb)

    assert transport.requests == ["GET /models", "POST /finds"] * 2
    assert beliefs.humans == ("BOB", "PATRICK")


def test_a_human_with_no_model_is_an_unknown_model(fig1_http: TestClient) -> None:
    """Bob is still a human of the robot's model once his model is gone: his beliefs cannot be
    read, and reading again would not change that."""
    with KnowledgeClient(transport=AppTransport(fig1_http)) as kb:
        kb.delete_model("BOB")
        assert "BOB rdf:type Human" in kb
        with pytest.raises(UnknownModel, match="BOB"):
            read_beliefs(kb)
