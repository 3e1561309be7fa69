"""The same sugar through pykb 2.5.0 over the ORO socket and through our client over REST, on
one server: ``kb[...]``, ``in``, ``+=``, ``-=`` and polled events give the same answers.

Rows are compared as multisets (neither protocol promises an order). Keys where the two differ
on purpose are left out: a quoted literal (pykb's ``shlex`` drops the quotes) and a list of
patterns whose variables are all ``*`` (pykb numbers them in a set's order).

pykb runs on Python ≤ 3.11 only (it uses ``asyncore``): elsewhere these tests are skipped.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest

from clients import KnowledgeClient
from tests.api.oro_socket.conftest import READ_TIMEOUT_S, Live
from tests.clients.conftest import SCENE

pykb = pytest.importorskip("kb", reason="pykb needs Python <= 3.11 (asyncore)")

#: keys whose answers are compared
KEYS: list[Any] = [
    "* isOn TABLE",
    "?x isOn TABLE",
    "* * TABLE",
    "?x isOn *",
    "* rdf:type Container",
    "W_BOX isOn TABLE",
    "W_BOX isAt TABLE",
    "W_BOX isOn SHELF",
    "white box",
    "W_BOX",
    "box",
    "nothing here by this name",
    ["?x isOn TABLE"],
    ["?x isOn ?y", "?y rdf:type Table"],
    ["* isOn ?y", "?y rdf:type Table"],
    ("?x isOn ?y", ["PATRICK"]),
    ("?x isOn ?y", ["default"]),
    ("?x isOn ?y", ["all"]),
    ("white box", ["PATRICK"]),
]

#: the keys that find nothing
EMPTY: list[Any] = ["W_BOX isOn SHELF", "nothing here by this name", ("white box", ["PATRICK"])]

#: what ``in`` is asked of
MEMBERS = [
    "W_BOX",
    "white box",
    "NOTHING_BY_THIS_NAME",
    "W_BOX isOn TABLE",
    "W_BOX isAt TABLE",
    "W_BOX isOn SHELF",
    "* isOn TABLE",
    "* isOn SHELF",
]


@pytest.fixture
def socket_kb(live: Live) -> Iterator[Any]:
    client = pykb.KB(host="127.0.0.1", port=live.oro_port)
    yield client
    client.close()


@pytest.fixture
def rest_kb(live: Live) -> Iterator[KnowledgeClient]:
    with KnowledgeClient(live.url) as client:
        yield client


@pytest.fixture
def scene(socket_kb: Any) -> None:
    socket_kb += SCENE
    socket_kb.update(["W_BOX isOn SHELF"], models=["PATRICK"])


def same(answer: list[Any]) -> list[str]:
    """An answer as a multiset, for comparing."""
    return sorted(json.dumps(item, sort_keys=True) for item in answer)


@pytest.mark.usefixtures("scene")
@pytest.mark.parametrize("key", KEYS, ids=repr)
def test_getitem_answers_alike(key: Any, socket_kb: Any, rest_kb: KnowledgeClient) -> None:
    over_socket = socket_kb[key]
    over_rest = rest_kb[key]
    assert same(over_rest) == same(over_socket)
    assert (over_socket == []) == (key in EMPTY)  # the comparison is not of two nothings


@pytest.mark.usefixtures("scene")
def test_in_answers_alike(socket_kb: Any, rest_kb: KnowledgeClient) -> None:
    assert {m: m in rest_kb for m in MEMBERS} == {m: m in socket_kb for m in MEMBERS}
    assert {m for m in MEMBERS if m in rest_kb} == {
        "W_BOX",
        "white box",
        "W_BOX isOn TABLE",
        "W_BOX isAt TABLE",
        "* isOn TABLE",
    }


@pytest.mark.parametrize("first", ["socket", "rest"])
def test_plus_equals_replaces_a_functional_value_over_either(
    first: str, socket_kb: Any, rest_kb: KnowledgeClient
) -> None:
    clients: list[Any] = [socket_kb, rest_kb] if first == "socket" else [rest_kb, socket_kb]
    clients[0] += ["box hasKnownLocation true"]
    clients[1] += ["box hasKnownLocation false"]

    assert socket_kb["box hasKnownLocation ?v"] == [{"v": False}]
    assert rest_kb["box hasKnownLocation ?v"] == [{"v": False}]


def test_minus_equals_with_a_pattern_retracts_alike(
    socket_kb: Any, rest_kb: KnowledgeClient
) -> None:
    socket_kb += ["ball isOn table", "ball hasColor blue", "cup isOn table", "cup hasColor red"]
    socket_kb -= ["ball ?p ?o"]
    rest_kb -= ["cup ?p ?o"]

    assert socket_kb["?x isOn table"] == rest_kb["?x isOn table"] == []
    assert socket_kb["* hasColor *"] == rest_kb["* hasColor *"] == []


def test_polled_events_carry_the_same_rows(socket_kb: Any, rest_kb: KnowledgeClient) -> None:
    socket_id = socket_kb.subscribe(["?o isIn room"])
    subscription = rest_kb.subscribe(["?o isIn room"])

    rest_kb += ["alfred isIn room"]
    socket_kb += ["bob isIn room"]

    polled = [socket_kb.events.get(timeout=READ_TIMEOUT_S) for _ in range(2)]
    assert polled == [(socket_id, [{"o": "alfred"}]), (socket_id, [{"o": "bob"}])]
    events = [rest_kb.events.get(timeout=READ_TIMEOUT_S) for _ in range(2)]
    assert [e.subscription for e in events] == [subscription.id] * 2
    assert [list(e.bindings) for e in events] == [rows for _, rows in polled]
