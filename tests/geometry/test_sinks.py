"""The fact sink contract, over every sink: the fake (:class:`MemorySink`), the in-process
knowledge base (:class:`KnowledgeBaseSink`) and a knowledge server over HTTP
(:class:`ClientSink`, on the app in-process). Facts go in as values, the scene's statements as
text; what a model holds comes back as the geometry's facts only, as values."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.geometry_sink import KnowledgeBaseSink
from api.settings import ServerSettings
from clients import KnowledgeClient
from contracts.facts import ModelFact, Predicate, SceneStatement
from geometry.sinks import FactSink, MemorySink
from geometry.types import FactChanges
from oro_server.kb import KnowledgeBase
from tests.api.conftest import AppTransport
from worker.http_sink import ClientSink

ON = ("W_BOX", Predicate.IS_ON, "TABLE")
UNKNOWN = ("B_BOX", Predicate.HAS_KNOWN_LOCATION, "false")
MOVING = ("W_BOX", Predicate.IS_MOVING, "true")
LOOKS = ("PATRICK", Predicate.LOOKS_AT, "W_BOX")
SCENE: frozenset[ModelFact] = frozenset(
    {
        SceneStatement("PATRICK rdf:type Human"),
        SceneStatement("W_BOX rdf:type Box"),
        SceneStatement('W_BOX hasColor "light grey"'),
    }
)


@pytest.fixture(params=["memory", "knowledge base", "http"])
def sink(request: pytest.FixtureRequest) -> Iterator[FactSink]:
    if request.param == "memory":
        yield MemorySink()
    elif request.param == "knowledge base":
        with KnowledgeBase() as kb:
            yield KnowledgeBaseSink(kb)
    else:
        with (
            TestClient(create_app(ServerSettings(memory=True))) as http,
            KnowledgeClient(transport=AppTransport(http)) as client,
        ):
            yield ClientSink(client)


def added(*facts: ModelFact) -> FactChanges:
    return FactChanges(added=frozenset(facts))


def test_what_was_pushed_is_held_as_facts_and_the_scenes_statements_are_not(
    sink: FactSink,
) -> None:
    sink.push({"myself": added(ON, UNKNOWN, MOVING, LOOKS, *SCENE), "PATRICK": added(LOOKS)})
    held = sink.held(["myself", "PATRICK"])
    assert held == {"myself": {ON, UNKNOWN, MOVING, LOOKS}, "PATRICK": {LOOKS}}
    assert all(type(p) is Predicate for _, p, _ in held["myself"])


def test_removed_facts_are_held_no_more(sink: FactSink) -> None:
    sink.push({"myself": added(ON, UNKNOWN, *SCENE)})
    sink.push({"myself": FactChanges(added=frozenset({MOVING}), removed=frozenset({ON}))})
    assert sink.held(["myself"]) == {"myself": {UNKNOWN, MOVING}}


def test_a_model_never_pushed_to_is_left_out(sink: FactSink) -> None:
    sink.push({"myself": added(ON)})
    sink.push({})  # nothing to send
    assert sink.held(["myself", "NOBODY"]) == {"myself": {ON}}
