"""REST and the ORO socket on one server: one knowledge base, one set of models and events.
A write over either is seen over the other, and a subscription made over either fires for a
write made over the other."""

from __future__ import annotations

import json
import queue
from collections.abc import Iterator

import pytest

from clients import Event, KnowledgeClient
from tests.api.oro_socket.conftest import READ_TIMEOUT_S, Live, RawClient


@pytest.fixture
def rest(live: Live) -> Iterator[KnowledgeClient]:
    with KnowledgeClient(live.url) as client:
        yield client


def test_a_write_over_the_socket_is_seen_over_rest(raw: RawClient, rest: KnowledgeClient) -> None:
    assert raw.call("update", '["ball isOn table"]', '{"kwargs": {"models": ["BOB"]}}') == ["ok"]
    assert "BOB" in rest.models()
    assert rest.model("BOB")["ball isOn ?x"] == [{"x": "table"}]


def test_a_write_over_rest_is_seen_over_the_socket(raw: RawClient, rest: KnowledgeClient) -> None:
    rest += ["cup isOn shelf"]
    assert raw.call("find", '["?x isOn shelf"]') == ["ok", '[{"x": "cup"}]']


def test_a_socket_subscription_fires_for_a_rest_write(
    raw: RawClient, rest: KnowledgeClient
) -> None:
    reply = raw.call("subscribe", '["?o isIn room"]')
    assert reply[0] == "ok"
    subscription = json.loads(reply[1])
    rest += ["alfred isIn room"]
    assert raw.message() == ["event", subscription, '[{"o": "alfred"}]']


def test_a_rest_subscription_fires_for_a_socket_write(
    raw: RawClient, rest: KnowledgeClient
) -> None:
    events: queue.Queue[Event] = queue.Queue()
    rest.subscribe(["?o isIn room"], events.put)
    assert raw.call("update", '["alfred isIn room"]') == ["ok"]
    assert events.get(timeout=READ_TIMEOUT_S).bindings == ({"o": "alfred"},)
