"""The real pykb 2.5.0 (from PyPI, unchanged) against a live server's ORO socket: every operation
it exposes, answered as KnowledgeCore answers it.

pykb runs on Python ≤ 3.11 only (it uses ``asyncore``): elsewhere these tests are skipped.
No sleeps: events are waited for on queues, with a bound.
"""

from __future__ import annotations

import queue
import time
from collections.abc import Iterator
from typing import Any

import pytest

from api.settings import ServerSettings
from oro_server.clock import FakeClock
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from tests.api.oro_socket.conftest import READ_TIMEOUT_S, Live, serve

pykb = pytest.importorskip("kb", reason="pykb needs Python <= 3.11 (asyncore)")


@pytest.fixture
def kb(live: Live) -> Iterator[Any]:
    client = pykb.KB(host="127.0.0.1", port=live.oro_port)
    yield client
    client.close()


def test_adds_then_finds_with_an_anonymous_variable(kb: Any) -> None:
    kb += ["ball rdf:type Toy", "ball isOn table"]
    assert kb["* rdf:type Toy"] == [{"var1": "ball"}]


def test_finds_with_named_variables_and_with_several_patterns(kb: Any) -> None:
    kb += ["ball isOn table", "cup isOn table", "table rdf:type Table"]
    assert sorted(r["x"] for r in kb["?x isOn table"]) == ["ball", "cup"]
    rows = kb[["?x isOn ?y", "?y rdf:type Table"]]
    assert sorted((r["x"], r["y"]) for r in rows) == [("ball", "table"), ("cup", "table")]
    assert kb.find(["ball isOn ?where"], ["?where"]) == [{"where": "table"}]


def test_a_find_without_variables_is_the_statements_if_they_hold(kb: Any) -> None:
    kb += ["ball isOn table"]
    assert kb["ball isOn table"] == ["ball isOn table"]
    assert kb["ball isOn floor"] == []


def test_exist_and_in_tell_statements_and_known_names(kb: Any) -> None:
    kb += ["ball isOn table"]
    assert "ball isOn table" in kb
    assert "ball isAt table" in kb  # inferred: isOn ⊑ isAt
    assert "ball isOn floor" not in kb
    assert "ball" in kb
    assert "nothing_by_this_name" not in kb


def test_lookups_by_id_and_by_label(kb: Any) -> None:
    kb += ["ball rdf:type Toy", 'ball rdfs:label "red ball"']
    assert kb["red ball"] == ["ball"]
    assert kb.lookup("ball") == [["ball", "instance"]]
    assert "red ball" in kb


def test_labels_by_language_with_a_default(kb: Any) -> None:
    kb += ['cat rdfs:label "chat"@fr', 'cat rdfs:label "cat"@en']
    assert kb.label("cat") == {"fr": "chat", "en": "cat", "default": "cat"}
    kb += ["dog rdf:type Animal"]
    assert kb.label("dog") == {"default": "dog"}


def test_literals_of_each_kind_come_back_as_json_values(kb: Any) -> None:
    kb += [
        't1 says "bonjour"@fr',
        "t1 weighs 1.5",
        "t1 counts 42",
        "t1 holds true",
        "t1 measures 1.3e2",
        't1 started "2024-01-02"^^xsd:date',
    ]
    found = {row["p"]: row["o"] for row in kb.find(["t1 ?p ?o"])}
    assert found["says"] == "bonjour"
    assert found["weighs"] == 1.5
    assert found["counts"] == 42
    assert found["holds"] is True
    assert found["measures"] == 130.0
    assert found["started"] == "2024-01-02"


def test_more_literals_typed_signed_multiline_and_not_ascii(kb: Any) -> None:
    kb += [
        't2 says "plain"',
        't2 names "typed"^^xsd:string',
        't2 counts "42"^^xsd:integer',
        "t2 owes -5",
        "t2 gains +1",
        't2 wrote """two\nlines"""',
        't2 likes "cr\u00e8me br\u00fbl\u00e9e"',
        't2 noted "issue #5"',
        't2 met "2024-01-02T03:04:05"^^xsd:dateTime',
    ]
    found = {row["p"]: row["o"] for row in kb.find(["t2 ?p ?o"])}
    assert found["says"] == "plain"
    assert found["names"] == "typed"
    assert found["counts"] == 42
    assert found["owes"] == -5
    assert found["gains"] == 1
    assert found["wrote"] == "two\nlines"
    assert found["likes"] == "cr\u00e8me br\u00fbl\u00e9e"
    assert found["noted"] == "issue #5"
    assert found["met"] == "2024-01-02T03:04:05"
    with pytest.raises(pykb.KbError, match="expected 3 terms"):  # pykb's shlex drops quotes
        kb['?who likes "cr\u00e8me br\u00fbl\u00e9e"']
    assert kb.find(['?who likes "cr\u00e8me br\u00fbl\u00e9e"']) == [{"who": "t2"}]


def test_models_default_named_and_all(kb: Any) -> None:
    kb.update(["ball isOn floor"], models=["BOB"])
    kb += ["ball isOn table"]
    assert kb["?x isOn floor", ["BOB"]] == [{"x": "ball"}]
    assert kb["?x isOn floor"] == []
    assert kb.find(["ball isOn ?y"], models=["default"]) == [{"y": "table"}]
    assert sorted(r["y"] for r in kb.find(["ball isOn ?y"], models=["all"])) == ["floor", "table"]
    assert kb.exist(["ball isOn floor"], models=["BOB"]) is True


def test_an_update_replaces_a_functional_property_value(kb: Any) -> None:
    kb += ["box hasKnownLocation true"]
    kb += ["box hasKnownLocation false"]
    assert kb.find(["box hasKnownLocation ?v"]) == [{"v": False}]


def test_removal_with_a_wildcard_retracts_every_match(kb: Any) -> None:
    kb += ["ball isOn table", "ball hasColor blue", "cup isOn table"]
    kb -= ["ball ?p ?o"]
    assert kb["ball ?p ?o"] == []
    assert kb["?x isOn table"] == [{"x": "cup"}]


def test_revise_with_policies(kb: Any) -> None:
    kb.revise(["ball likes cup"], {"method": "update", "models": ["default"], "lifespan": 0})
    assert "ball likes cup" in kb
    kb.revise(["ball likes cup"], {"method": "retract"})
    assert "ball likes cup" not in kb
    with pytest.raises(pykb.KbError) as refused:
        kb.revise(["ball likes cup"], {"models": []})
    assert "the policy has no 'method'" in refused.value.value


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock(start=time.time())


@pytest.fixture
def timed(clock: FakeClock) -> Iterator[Live]:
    """A live server whose knowledge base reads a clock the test moves."""
    with KnowledgeBase(CoreSettings(), clock=clock) as core:
        yield from serve(ServerSettings(memory=True), core)


@pytest.fixture
def timed_kb(timed: Live) -> Iterator[Any]:
    client = pykb.KB(host="127.0.0.1", port=timed.oro_port)
    yield client
    client.close()


def test_a_statement_with_a_lifespan_is_gone_once_it_has_passed(
    timed_kb: Any, timed: Live, clock: FakeClock
) -> None:
    timed_kb.update(["ball looksAt cup"], lifespan=30)
    timed_kb += ["ball isOn table"]
    clock.advance(29)
    timed.kb.expire()
    assert "ball looksAt cup" in timed_kb
    clock.advance(2)
    timed.kb.expire()
    assert "ball looksAt cup" not in timed_kb
    assert "ball isOn table" in timed_kb  # no lifespan: forever


def test_a_lifespan_in_a_policy_and_in_another_model(
    timed_kb: Any, timed: Live, clock: FakeClock
) -> None:
    timed_kb.revise(["ball looksAt cup"], {"method": "add", "models": ["BOB"], "lifespan": 10})
    assert timed_kb.exist(["ball looksAt cup"], models=["BOB"]) is True
    clock.advance(11)
    timed.kb.expire()
    assert timed_kb.exist(["ball looksAt cup"], models=["BOB"]) is False


def test_saying_it_again_moves_the_expiry(timed_kb: Any, timed: Live, clock: FakeClock) -> None:
    timed_kb.update(["ball looksAt cup"], lifespan=30)
    clock.advance(20)
    timed_kb.update(["ball looksAt cup"], lifespan=30)
    clock.advance(20)  # 40 s after the first, 20 after the second
    timed.kb.expire()
    assert "ball looksAt cup" in timed_kb


def test_an_error_is_a_kberror_and_the_client_goes_on(kb: Any) -> None:
    with pytest.raises(pykb.KbError) as refused:
        kb += ["abc"]
    assert refused.value.value.startswith("kberror: ")
    assert "update(stmts, models=None, lifespan=0)" in refused.value.value
    assert "cannot parse statement 'abc'" in refused.value.value
    kb += ["ball isOn table"]
    assert "ball isOn table" in kb


def test_events_reach_a_callback(kb: Any) -> None:
    got: queue.Queue[Any] = queue.Queue()
    kb.subscribe(["?o isIn room"], got.put)
    kb += ["alfred isIn room"]
    assert got.get(timeout=READ_TIMEOUT_S) == [{"o": "alfred"}]


def test_events_without_a_callback_are_polled(kb: Any) -> None:
    subscription = kb.subscribe(["?o isIn room"])
    kb += ["alfred isIn room"]
    assert kb.events.get(timeout=READ_TIMEOUT_S) == (subscription, [{"o": "alfred"}])


def test_a_polled_match_that_goes_and_comes_back_fires_again(kb: Any) -> None:
    kb += ["bob isIn kitchen"]
    subscription = kb.subscribe(["?o isIn room"])
    kb += ["bob isIn room"]  # isIn is no functional property: bob is in both now
    kb -= ["bob isIn room"]
    kb += ["bob isIn room"]
    assert kb.events.get(timeout=READ_TIMEOUT_S) == (subscription, [{"o": "bob"}])
    assert kb.events.get(timeout=READ_TIMEOUT_S) == (subscription, [{"o": "bob"}])
    assert kb.events.empty()


def test_a_match_that_held_before_the_subscription_is_not_reported(kb: Any) -> None:
    kb += ["alfred isIn room"]
    subscription = kb.subscribe(["?o isIn room"])
    kb += ["bob isIn room"]
    assert kb.events.get(timeout=READ_TIMEOUT_S) == (subscription, [{"o": "bob"}])


def test_polled_events_from_several_subscriptions_come_in_order(kb: Any) -> None:
    rooms = kb.subscribe(["?o isIn room"])
    humans = kb.subscribe(["?h rdf:type Human"])
    kb += ["alfred isIn room"]
    kb += ["alfred rdf:type Human"]
    kb += ["bob isIn room", "bob rdf:type Human"]
    got = [kb.events.get(timeout=READ_TIMEOUT_S) for _ in range(4)]
    assert got[:2] == [(rooms, [{"o": "alfred"}]), (humans, [{"h": "alfred"}])]
    assert sorted(got[2:]) == sorted([(rooms, [{"o": "bob"}]), (humans, [{"h": "bob"}])])


def test_a_write_by_one_pykb_client_fires_the_other_s_callback(kb: Any, live: Live) -> None:
    got: queue.Queue[Any] = queue.Queue()
    kb.subscribe(["?o isIn room"], got.put)
    with pykb.KB(host="127.0.0.1", port=live.oro_port) as other:
        other += ["alfred isIn room"]
    assert got.get(timeout=READ_TIMEOUT_S) == [{"o": "alfred"}]


def test_a_one_shot_subscription_fires_once_on_its_first_match(kb: Any) -> None:
    once: queue.Queue[Any] = queue.Queue()
    always: queue.Queue[Any] = queue.Queue()
    kb.subscribe(["?o isIn room"], once.put, one_shot=True)
    kb.subscribe(["?o isIn room", "?o rdf:type Human"], always.put)
    kb += ["alfred isIn garden"]  # a write that does not match does not spend it
    kb += ["alfred isIn room"]
    assert once.get(timeout=READ_TIMEOUT_S) == [{"o": "alfred"}]
    kb += ["bob isIn room", "bob rdf:type Human"]
    # events come in order: once the later one is here, a second one-shot event would be too
    assert always.get(timeout=READ_TIMEOUT_S) == [{"o": "bob"}]
    assert once.empty()


def test_events_in_another_model(kb: Any) -> None:
    got: queue.Queue[Any] = queue.Queue()
    kb.subscribe(["?o isIn room"], got.put, models=["BOB"])
    kb.update(["alfred isIn room"], models=["BOB"])
    assert got.get(timeout=READ_TIMEOUT_S) == [{"o": "alfred"}]


def test_about_classesof_details_sparql_hello(kb: Any) -> None:
    kb += ["ball rdf:type Toy", "ball isOn table"]
    assert ["ball", "isOn", "table"] in kb.about("ball")
    assert "Toy" in kb.classesof("ball", True)
    details = kb.details("ball")
    assert details["id"] == "ball" and details["type"] == "instance"
    assert details["attributes"][0]["id"] == "classes"
    answer = kb.sparql("SELECT ?o WHERE { :ball :isOn ?o . }")
    assert answer["results"]["bindings"] == [
        {"o": {"type": "uri", "value": "http://kb.openrobots.org#table"}}
    ]
    assert kb.version() == "2.10.1"
    assert "KnowledgeCore" in kb.hello()


def test_single_statements_and_clear(kb: Any) -> None:
    kb += "ball isOn table"
    assert "ball isOn table" in kb
    kb -= "ball isOn table"
    assert "ball isOn table" not in kb
    kb.update(["cup isOn table"], models=["BOB"])
    kb += ["ball isOn table"]
    kb.clear()
    assert "ball isOn table" not in kb
    assert kb.exist(["cup isOn table"], models=["BOB"]) is False
