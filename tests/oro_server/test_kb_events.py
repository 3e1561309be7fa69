"""Events through the knowledge base: subscriptions fire inside the change that causes them.

There is no polling: when ``kb.add`` returns, every callback the change concerns has been called.
"""

from __future__ import annotations

import logging
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from contracts.enums import Trigger
from oro_server import matching
from oro_server.clock import FakeClock
from oro_server.events import Event
from oro_server.exceptions import InvalidArgument, ParseError, UnknownModel
from oro_server.grammar import parse_patterns
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import oro
from oro_server.queries import build_query
from oro_server.settings import CoreSettings
from oro_server.types import Term

CUP, BOOK, W_BOX, TABLE = oro("CUP"), oro("BOOK"), oro("W_BOX"), oro("TABLE")


class Recorder:
    """A callback that keeps the events it gets."""

    def __init__(self) -> None:
        self.events: list[Event] = []

    def __call__(self, event: Event) -> None:
        self.events.append(event)

    def bindings(self) -> list[list[dict[str, Term]]]:
        return [[dict(b) for b in e.bindings] for e in self.events]


def test_a_subscription_fires_when_add_returns_with_only_the_new_bindings(
    kb: KnowledgeBase,
) -> None:
    kb.add(["CUP isOn TABLE"])
    seen = Recorder()
    sub = kb.subscribe(["?x isOn TABLE"], seen)
    assert seen.events == []  # what already holds does not fire

    revision = kb.add(["BOOK isOn TABLE"])

    assert len(seen.events) == 1
    (event,) = seen.events
    assert event.subscription == sub
    assert event.model == "myself"
    assert event.revision == revision.number
    assert event.trigger is Trigger.NEW_MATCHES
    assert seen.bindings() == [[{"x": BOOK}]]


def test_a_change_that_gives_no_new_match_does_not_fire(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen)

    kb.add(["CUP isIn W_BOX"])
    kb.add(["CUP rdf:type Box"])

    assert seen.events == []


def test_each_change_fires_once_with_its_own_new_matches(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen)

    kb.add(["CUP isOn TABLE", "BOOK isOn TABLE"])
    kb.add(["W_BOX isOn TABLE"])
    kb.add(["W_BOX isOn TABLE"])  # nothing new

    assert seen.bindings() == [[{"x": BOOK}, {"x": CUP}], [{"x": W_BOX}]]


def test_inferred_matches_fire(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isAt TABLE"], seen)

    kb.add(["CUP isOn TABLE"])  # isOn is a sub-property of isAt

    assert seen.bindings() == [[{"x": CUP}]]


def test_class_inferences_fire_a_type_pattern(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x rdf:type Container"], seen)

    kb.add(["W_BOX rdf:type Box"])

    assert seen.bindings() == [[{"x": W_BOX}]]


def test_a_conjunction_fires_when_all_its_patterns_hold(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE", "?x rdf:type Box"], seen)

    kb.add(["W_BOX isOn TABLE"])
    assert seen.events == []
    kb.add(["W_BOX rdf:type Box"])

    assert seen.bindings() == [[{"x": W_BOX}]]


def test_a_match_that_went_away_fires_again_when_it_comes_back(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen)

    kb.add(["CUP isOn TABLE"])
    kb.remove(["CUP isOn TABLE"])
    kb.add(["CUP isOn TABLE"])

    assert seen.bindings() == [[{"x": CUP}], [{"x": CUP}]]


def test_a_one_shot_subscription_fires_once_and_is_gone(kb: KnowledgeBase) -> None:
    seen = Recorder()
    sub = kb.subscribe(["?x isOn TABLE"], seen, one_shot=True)

    kb.add(["CUP isOn TABLE"])
    kb.add(["BOOK isOn TABLE"])

    assert seen.bindings() == [[{"x": CUP}]]
    assert kb.unsubscribe(sub) is False


def test_becomes_true_fires_when_the_patterns_start_to_hold_only(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, trigger=Trigger.BECOMES_TRUE)

    first = kb.add(["CUP isOn TABLE"])
    kb.add(["BOOK isOn TABLE"])  # already true: no event
    kb.remove(["?x isOn TABLE"])
    third = kb.add(["W_BOX isOn TABLE"])

    assert [(e.revision, e.trigger) for e in seen.events] == [
        (first.number, Trigger.BECOMES_TRUE),
        (third.number, Trigger.BECOMES_TRUE),
    ]
    assert seen.bindings() == [[{"x": CUP}], [{"x": W_BOX}]]


def test_becomes_false_fires_when_the_last_match_goes_without_bindings(
    kb: KnowledgeBase,
) -> None:
    kb.add(["CUP isOn TABLE", "BOOK isOn TABLE"])
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, trigger=Trigger.BECOMES_FALSE)

    kb.add(["W_BOX isOn TABLE"])
    kb.remove(["CUP isOn TABLE"])
    assert seen.events == []  # still true
    revision = kb.remove(["?x isOn TABLE"])

    assert [(e.revision, e.trigger, e.bindings) for e in seen.events] == [
        (revision.number, Trigger.BECOMES_FALSE, ())
    ]


def test_becomes_false_fires_when_an_inference_is_withdrawn(kb: KnowledgeBase) -> None:
    kb.add(["CUP isOn TABLE"])
    seen = Recorder()
    kb.subscribe(["CUP isAt TABLE"], seen, trigger=Trigger.BECOMES_FALSE)

    kb.remove(["CUP isOn TABLE"])

    assert len(seen.events) == 1


def test_expiry_fires_becomes_false(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    seen = Recorder()
    kb.subscribe(["?x isAt TABLE"], seen, trigger=Trigger.BECOMES_FALSE)
    clock.advance(11)

    revision = kb.expire()

    assert revision is not None
    assert [(e.revision, e.trigger) for e in seen.events] == [
        (revision.number, Trigger.BECOMES_FALSE)
    ]


def test_expiry_during_another_operation_fires_too(kb: KnowledgeBase, clock: FakeClock) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=10)
    seen = Recorder()
    kb.subscribe(["CUP isOn TABLE"], seen, trigger=Trigger.BECOMES_FALSE)
    clock.advance(11)

    kb.check(["CUP isOn TABLE"])

    assert len(seen.events) == 1


# -- which models a subscription watches -----------------------------------------------------


def test_a_subscription_watches_the_robots_model_by_default_only(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human"])
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen)

    kb.add(["CUP isOn TABLE"], models="PATRICK")
    assert seen.events == []
    kb.add(["CUP isOn TABLE"])

    assert [e.model for e in seen.events] == ["myself"]


def test_a_subscription_to_one_agents_model_fires_for_that_model_only(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human"])
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, models="PATRICK")

    kb.add(["CUP isOn TABLE"])
    assert seen.events == []
    revision = kb.add(["BOOK isOn TABLE"], models="PATRICK")

    assert [(e.model, e.revision) for e in seen.events] == [("PATRICK", revision.number)]
    assert seen.bindings() == [[{"x": BOOK}]]


def test_models_all_watches_the_existing_models(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human"])
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, models="all")

    kb.add(["CUP isOn TABLE"])
    kb.add(["BOOK isOn TABLE"], models="PATRICK")

    assert [(e.model, e.bindings) for e in seen.events] == [
        ("myself", ({"x": CUP},)),
        ("PATRICK", ({"x": BOOK},)),
    ]


def test_models_all_picks_up_an_agent_model_created_later(kb: KnowledgeBase) -> None:
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, models="all")

    kb.add(["PATRICK rdf:type Human"])  # PATRICK gets a model
    assert kb.has_model("PATRICK")
    revision = kb.add(["BOOK isOn TABLE"], models="PATRICK")

    assert [(e.model, e.revision) for e in seen.events] == [("PATRICK", revision.number)]
    assert seen.bindings() == [[{"x": BOOK}]]


def test_models_all_sees_what_the_revision_creating_a_model_puts_in_it(
    kb: KnowledgeBase,
) -> None:
    seen = Recorder()
    kb.subscribe(["myself owl:sameAs ?who"], seen, models="all")

    revision = kb.add(["PATRICK rdf:type Human"])

    assert [(e.model, e.revision) for e in seen.events] == [("PATRICK", revision.number)]
    assert seen.bindings() == [[{"who": oro("PATRICK")}]]


def test_a_subscription_to_several_models_tells_which_model_matched(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human", "ANNA rdf:type Human"])
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, models=["PATRICK", "ANNA"])

    kb.add(["CUP isOn TABLE"], models="all")

    assert sorted(e.model for e in seen.events) == ["ANNA", "PATRICK"]


def test_a_subscription_to_an_unknown_model_is_refused(kb: KnowledgeBase) -> None:
    seen = Recorder()
    with pytest.raises(UnknownModel):
        kb.subscribe(["?x isOn TABLE"], seen, models="NOBODY")

    kb.create_model("NOBODY")
    kb.add(["CUP isOn TABLE"], models="NOBODY")
    assert seen.events == []


def test_deleting_a_watched_model_stops_its_events(kb: KnowledgeBase) -> None:
    kb.create_model("ANNA")
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen, models="ANNA")

    kb.delete_model("ANNA")
    kb.create_model("ANNA")
    kb.add(["CUP isOn TABLE"], models="ANNA")

    assert seen.events == []


# -- subscribing and unsubscribing -------------------------------------------------------------


def test_unsubscribe_stops_the_events(kb: KnowledgeBase) -> None:
    seen = Recorder()
    sub = kb.subscribe(["?x isOn TABLE"], seen)
    kb.add(["CUP isOn TABLE"])

    assert kb.unsubscribe(sub) is True
    kb.add(["BOOK isOn TABLE"])

    assert seen.bindings() == [[{"x": CUP}]]
    assert kb.unsubscribe(sub) is False


def test_unsubscribing_an_unknown_id_is_false(kb: KnowledgeBase) -> None:
    assert kb.unsubscribe("no-such-subscription") is False


def test_subscriptions_get_distinct_ids(kb: KnowledgeBase) -> None:
    seen = Recorder()
    ids = {kb.subscribe(["?x isOn TABLE"], seen) for _ in range(5)}

    kb.add(["CUP isOn TABLE"])

    assert len(ids) == 5
    assert {e.subscription for e in seen.events} == ids


def test_a_bad_pattern_is_a_parse_error_and_subscribes_nothing(kb: KnowledgeBase) -> None:
    seen = Recorder()

    with pytest.raises(ParseError):
        kb.subscribe(["?x isOn TABLE", "?x isOn"], seen)

    kb.add(["CUP isOn TABLE"])
    assert seen.events == []


def test_no_patterns_is_refused(kb: KnowledgeBase) -> None:
    with pytest.raises(InvalidArgument):
        kb.subscribe([], Recorder())


def test_one_string_instead_of_a_list_is_refused(kb: KnowledgeBase) -> None:
    with pytest.raises(InvalidArgument):
        kb.subscribe("?x isOn TABLE", Recorder())


def test_a_subscription_made_by_a_callback_sees_the_next_change_only(kb: KnowledgeBase) -> None:
    later = Recorder()

    def subscribe_more(event: Event) -> None:
        kb.subscribe(["?x isOn TABLE"], later)

    kb.subscribe(["?x isOn TABLE"], subscribe_more, one_shot=True)
    kb.add(["CUP isOn TABLE"])
    assert later.events == []
    kb.add(["BOOK isOn TABLE"])

    assert later.bindings() == [[{"x": BOOK}]]


def test_a_callback_may_change_the_knowledge_base(kb: KnowledgeBase) -> None:
    def react(event: Event) -> None:
        for binding in event.bindings:
            kb.add([f"{binding['x'].value.split('#')[1]} isVisibleBy ROBOT"])

    kb.subscribe(["?x isOn TABLE"], react)

    kb.add(["CUP isOn TABLE"])

    assert kb.check(["ROBOT sees CUP"])


# -- failing callbacks -------------------------------------------------------------------------


def test_a_callback_that_raises_breaks_neither_the_add_nor_the_other_subscribers(
    kb: KnowledgeBase, caplog: pytest.LogCaptureFixture
) -> None:
    def broken(event: Event) -> None:
        raise RuntimeError("subscriber bug")

    before, after = Recorder(), Recorder()
    kb.subscribe(["?x isOn TABLE"], before)
    broken_id = kb.subscribe(["?x isOn TABLE"], broken)
    kb.subscribe(["?x isOn TABLE"], after)

    with caplog.at_level(logging.ERROR, logger="oro_server.events"):
        revision = kb.add(["CUP isOn TABLE"])

    assert revision.change_for("myself") is not None
    assert kb.check(["CUP isOn TABLE", "CUP isAt TABLE"])
    assert kb.history(about="CUP")[-1].revision == revision.number
    assert before.bindings() == after.bindings() == [[{"x": CUP}]]
    assert any(broken_id in record.getMessage() for record in caplog.records)
    # and the knowledge base goes on working, the broken subscriber included
    kb.add(["BOOK isOn TABLE"])
    assert after.bindings() == [[{"x": CUP}], [{"x": BOOK}]]


# -- incremental evaluation ------------------------------------------------------------------


def test_a_change_costs_no_full_evaluation_of_a_subscription_with_many_matches(
    kb: KnowledgeBase, monkeypatch: pytest.MonkeyPatch
) -> None:
    kb.add([f"OBJ_{i} isOn TABLE" for i in range(1000)])
    seen = Recorder()
    kb.subscribe(["?x isOn TABLE"], seen)
    on_table = kb.subscribe(["* isOn TABLE"], Recorder(), trigger=Trigger.BECOMES_FALSE)
    calls: list[int] = []
    full = matching.solutions

    def counted(*args: Any, **kwargs: Any) -> list[dict[str, Term]]:
        calls.append(1)
        return full(*args, **kwargs)

    monkeypatch.setattr(matching, "solutions", counted)

    kb.add(["CUP isOn TABLE"])
    kb.add(["BOOK isOn W_BOX"])  # isOn, but unrelated to the matches
    kb.remove(["OBJ_7 isOn TABLE"])
    kb.remove(["BOOK isOn W_BOX"])
    kb.add(["OBJ_7 isOn TABLE"])

    assert calls == []
    assert seen.bindings() == [[{"x": CUP}], [{"x": oro("OBJ_7")}]]
    assert kb._bus.subscriptions()[1].id == on_table


FACT_NAMES = ["CUP", "BOOK", "W_BOX", "TABLE"]
FACT_PROPS = ["isOn", "isAt", "isIn", "isNextTo"]
FACT_CLASSES = ["Box", "Container", "Table"]
kb_fact = st.one_of(
    st.builds(
        lambda s, p, o: f"{s} {p} {o}",
        *(st.sampled_from(x) for x in (FACT_NAMES, FACT_PROPS, FACT_NAMES)),
    ),
    st.builds(
        lambda s, c: f"{s} rdf:type {c}", st.sampled_from(FACT_NAMES), st.sampled_from(FACT_CLASSES)
    ),
)
kb_slot = st.sampled_from(["?x", "?y", "*"])
kb_term = st.one_of(kb_slot, st.sampled_from(FACT_NAMES))
kb_pattern = st.one_of(
    st.builds(
        lambda s, p, o: f"{s} {p} {o}",
        kb_term,
        st.one_of(st.sampled_from(["?p", "*"]), st.sampled_from(FACT_PROPS)),
        kb_term,
    ),
    st.builds(
        lambda s, c: f"{s} rdf:type {c}", kb_term, st.one_of(kb_slot, st.sampled_from(FACT_CLASSES))
    ),
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.lists(kb_pattern, min_size=1, max_size=3), min_size=1, max_size=3),
    st.lists(
        st.tuples(st.booleans(), st.lists(kb_fact, min_size=1, max_size=3)), min_size=1, max_size=10
    ),
)
def test_incremental_events_equal_full_re_evaluation_with_inference(
    subscriptions: list[list[str]], changes: list[tuple[bool, list[str]]]
) -> None:
    """After every revision (inferences added and withdrawn too), each subscription keeps what a
    full evaluation gives (or, on one pattern, whether it holds), and each trigger fires as the
    full evaluations before and after say."""
    with KnowledgeBase(CoreSettings()) as kb:
        model = kb._registry.get("myself")

        def full(patterns: list[str]) -> set[frozenset[tuple[str, Term]]]:
            query = build_query(parse_patterns(patterns), None, ())
            rows = matching.solutions(kb._view(model), query.patterns, query.variables)
            return {frozenset(row.items()) for row in rows}

        subs: list[tuple[str, list[str], Trigger, Recorder]] = []
        for patterns in subscriptions:
            for trigger in Trigger:
                seen = Recorder()
                subs.append(
                    (kb.subscribe(patterns, seen, trigger=trigger), patterns, trigger, seen)
                )
        for add, statements in changes:
            before = [full(patterns) for _, patterns, _, _ in subs]
            for *_, seen in subs:
                seen.events.clear()
            if add:
                kb.add(statements)
            else:
                kb.remove(statements)
            for (sub, patterns, trigger, seen), was in zip(subs, before, strict=True):
                now = full(patterns)
                stored = kb._bus._subscriptions[sub].solutions["myself"]
                if isinstance(stored, set):
                    assert stored == now
                else:  # one pattern: nothing kept (new matches), or whether one holds
                    assert len(patterns) == 1
                    assert stored is None if trigger is Trigger.NEW_MATCHES else stored == bool(now)
                fired = [{frozenset(b.items()) for b in e.bindings} for e in seen.events]
                if trigger is Trigger.NEW_MATCHES:
                    new = now - was
                    assert fired == ([new] if new else [])
                elif trigger is Trigger.BECOMES_TRUE:
                    assert fired == ([now] if now and not was else [])
                else:
                    assert fired == ([set()] if was and not now else [])
