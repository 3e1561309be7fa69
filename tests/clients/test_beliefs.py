"""Reading every agent's beliefs from the server: the paper's cases, from the models the
geometry worker fills (the embedded worker on the paper's scenarios, in-process)."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.beliefs import MAX_READS, BeliefSnapshot, Knowledge, read_beliefs
from clients.errors import Conflict, UnknownAgent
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


class ChangesAtEveryRead(httpx.BaseTransport):
    """The app, where another client adds a fact before every read of Patrick's model: the
    server never stands still while the beliefs are read."""

    def __init__(self, http: TestClient) -> None:
        self._app = AppTransport(http)
        self._other = KnowledgeClient(transport=AppTransport(http))
        self.changes = 0

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        if request.url.path == "/models/PATRICK/find":
            self.changes += 1
            self._other.add([f"CHANGE_{self.changes} rdf:type Thing"])
        return self._app.handle_request(request)


def test_beliefs_read_while_the_server_keeps_changing_are_refused_not_half_read() -> None:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
    with TestClient(create_app(settings)) as http:
        transport = ChangesAtEveryRead(http)
        with (
            KnowledgeClient(transport=transport) as kb,
            pytest.raises(Conflict, match=f"changed while .* {MAX_READS} times in a row"),
        ):
            read_beliefs(kb, humans=["PATRICK"])
        # it read again each time, and never more than it says
        assert transport.changes == MAX_READS * 4
