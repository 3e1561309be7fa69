from __future__ import annotations

import logging
from collections.abc import Collection, Sequence

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contracts.enums import Trigger
from oro_server import events as events_module
from oro_server.event_index import Touched
from oro_server.events import Event, EventBus
from oro_server.exceptions import InvalidArgument
from oro_server.facts import SetFacts
from oro_server.grammar import is_generated_variable
from oro_server.matching import ModelMatcher
from oro_server.namespaces import V, oro
from oro_server.types import Binding, Delta, ModelChange, Pattern, Revision, Term, Triple, Variable

IS_IN = oro("isIn")
LIKES = oro("likes")
CUP, BOOK, TABLE, SHELF = oro("cup"), oro("book"), oro("table"), oro("shelf")
X, Y = Variable("x"), Variable("y")


class World:
    """Mutable sets of triples per model, and a naive evaluator over them that counts calls."""

    def __init__(self, *models: str) -> None:
        self.models: dict[str, set[Triple]] = {m: set() for m in models}
        self.calls = 0
        self.revision = 0

    def evaluate(self, model: str, patterns: Sequence[Pattern]) -> list[Binding]:
        self.calls += 1
        solutions: list[dict[str, Term]] = [{}]
        for pattern in patterns:
            extended: list[dict[str, Term]] = []
            for solution in solutions:
                for triple in self.models[model]:
                    binding = _unify(pattern, triple, solution)
                    if binding is not None:
                        extended.append(binding)
            solutions = extended
        return list(solutions)

    def commit(
        self,
        model: str,
        added: Sequence[Triple] = (),
        removed: Sequence[Triple] = (),
        *,
        created: bool = False,
    ) -> Revision:
        if created:
            self.models[model] = set()
        facts = self.models[model]
        facts.difference_update(removed)
        facts.update(added)
        self.revision += 1
        change = ModelChange(model, asserted=Delta(frozenset(added), frozenset(removed)))
        return Revision(self.revision, float(self.revision), (change,), (model,) if created else ())


def _unify(pattern: Pattern, triple: Triple, solution: dict[str, Term]) -> dict[str, Term] | None:
    result = dict(solution)
    for p, t in zip(pattern, triple, strict=True):
        if isinstance(p, Variable):
            bound = result.get(p.value)
            if bound is None:
                result[p.value] = t
            elif bound != t:
                return None
        elif p != t:
            return None
    return result


def test_new_matches_fire_once_with_only_new_bindings() -> None:
    world = World("myself")
    world.models["myself"].add((CUP, IS_IN, TABLE))
    bus = EventBus()
    received: list[Event] = []
    sub = bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)

    events = bus.notify(world.commit("myself", [(BOOK, IS_IN, SHELF)]), world.evaluate)

    assert events == received
    assert len(received) == 1
    event = received[0]
    assert event.subscription == sub
    assert event.model == "myself"
    assert event.revision == 1
    assert event.trigger is Trigger.NEW_MATCHES
    assert event.bindings == ({"x": BOOK, "y": SHELF},)

    # the same state again: nothing new
    assert bus.notify(world.commit("myself", [(BOOK, IS_IN, SHELF)]), world.evaluate) == []
    assert len(received) == 1


def test_new_matches_sorted_and_refire_after_disappearing() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (BOOK, IS_IN, SHELF)]), world.evaluate)
    assert received[0].bindings == (
        {"x": BOOK, "y": SHELF},
        {"x": CUP, "y": TABLE},
    )
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), world.evaluate)
    assert len(received) == 1
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert len(received) == 2
    assert received[1].bindings == ({"x": CUP, "y": TABLE},)


def test_unrelated_predicate_does_not_evaluate() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)
    calls = world.calls

    bus.notify(world.commit("myself", [(CUP, LIKES, BOOK)]), world.evaluate)
    assert world.calls == calls
    assert received == []


def test_type_patterns_check_the_class() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, V.type, oro("Cup"))], ["myself"], received.append, world.evaluate)
    calls = world.calls

    bus.notify(world.commit("myself", [(BOOK, V.type, oro("Book"))]), world.evaluate)
    assert world.calls == calls
    bus.notify(world.commit("myself", [(CUP, V.type, oro("Cup"))]), world.evaluate)
    assert world.calls == calls + 1
    assert [e.bindings for e in received] == [({"x": CUP},)]


def test_variable_predicate_always_evaluates() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(CUP, X, Y)], ["myself"], received.append, world.evaluate)
    calls = world.calls

    bus.notify(world.commit("myself", [(BOOK, LIKES, CUP)]), world.evaluate)
    assert world.calls == calls + 1
    assert received == []


def test_change_in_unwatched_model_is_ignored() -> None:
    world = World("myself", "bob")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)
    calls = world.calls
    bus.notify(world.commit("bob", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert world.calls == calls
    assert received == []


def test_one_shot_fires_once() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    sub = bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate, one_shot=True)
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)
    bus.notify(world.commit("myself", [(BOOK, IS_IN, SHELF)]), world.evaluate)
    assert len(received) == 1
    assert bus.subscriptions() == []
    assert not bus.unsubscribe(sub)


def test_becomes_true_and_false() -> None:
    world = World("myself")
    bus = EventBus()
    became_true: list[Event] = []
    became_false: list[Event] = []
    patterns: list[Pattern] = [(X, IS_IN, TABLE)]
    bus.subscribe(
        patterns, ["myself"], became_true.append, world.evaluate, trigger=Trigger.BECOMES_TRUE
    )
    bus.subscribe(
        patterns, ["myself"], became_false.append, world.evaluate, trigger=Trigger.BECOMES_FALSE
    )

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert [e.bindings for e in became_true] == [({"x": CUP},)]
    assert became_false == []

    # still true: neither fires
    bus.notify(world.commit("myself", [(BOOK, IS_IN, TABLE)]), world.evaluate)
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), world.evaluate)
    assert len(became_true) == 1
    assert became_false == []

    bus.notify(world.commit("myself", removed=[(BOOK, IS_IN, TABLE)]), world.evaluate)
    assert len(became_false) == 1
    assert became_false[0].bindings == ()
    assert became_false[0].trigger is Trigger.BECOMES_FALSE

    bus.notify(world.commit("myself", [(BOOK, IS_IN, TABLE)]), world.evaluate)
    assert len(became_true) == 2


def test_existing_matches_do_not_fire_becomes_true() -> None:
    world = World("myself")
    world.models["myself"].add((CUP, IS_IN, TABLE))
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe(
        [(X, IS_IN, TABLE)],
        ["myself"],
        received.append,
        world.evaluate,
        trigger=Trigger.BECOMES_TRUE,
    )
    bus.notify(world.commit("myself", [(BOOK, IS_IN, TABLE)]), world.evaluate)
    assert received == []


def test_raising_callback_does_not_stop_others(caplog: pytest.LogCaptureFixture) -> None:
    world = World("myself")
    bus = EventBus()

    def broken(event: Event) -> None:
        raise RuntimeError("subscriber bug")

    received: list[Event] = []
    bad = bus.subscribe([(X, IS_IN, Y)], ["myself"], broken, world.evaluate)
    bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)

    with caplog.at_level(logging.ERROR, logger="oro_server.events"):
        events = bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)

    assert len(events) == 2
    assert len(received) == 1
    [record] = caplog.records
    assert bad in record.getMessage()
    assert isinstance(record.exc_info, tuple)
    assert isinstance(record.exc_info[1], RuntimeError)


def test_all_models_picks_up_created_model() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    sub = bus.subscribe(
        [(X, IS_IN, Y)], ["myself"], received.append, world.evaluate, all_models=True
    )

    world.models["bob"] = {(CUP, IS_IN, TABLE)}
    bus.model_created("bob", world.evaluate)
    assert bus.subscriptions()[0].models == ("myself", "bob")
    # the baseline was evaluated: the existing match does not fire
    bus.notify(world.commit("bob", [(BOOK, IS_IN, SHELF)]), world.evaluate)
    assert [(e.model, e.bindings) for e in received] == [("bob", ({"x": BOOK, "y": SHELF},))]

    bus.model_deleted("bob")
    assert bus.subscriptions()[0].models == ("myself",)
    assert bus.subscriptions()[0].id == sub


def test_all_models_created_in_the_revision_starts_empty() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate, all_models=True)
    bus.notify(world.commit("alice", [(CUP, IS_IN, TABLE)], created=True), world.evaluate)
    assert [(e.model, e.bindings) for e in received] == [("alice", ({"x": CUP, "y": TABLE},))]


def test_model_created_ignored_without_all_models() -> None:
    world = World("myself", "bob")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)
    bus.model_created("bob", world.evaluate)
    bus.notify(world.commit("bob", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert received == []


def test_deleting_the_only_model_drops_the_subscription() -> None:
    world = World("bob")
    bus = EventBus()
    bus.subscribe([(X, IS_IN, Y)], ["bob"], lambda event: None, world.evaluate)
    bus.model_deleted("bob")
    assert bus.subscriptions() == []


def test_unsubscribe_stops_events() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    sub = bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)
    assert bus.unsubscribe(sub)
    assert not bus.unsubscribe(sub)
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert received == []


def test_callback_may_unsubscribe_another() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    second = ""

    def first(event: Event) -> None:
        bus.unsubscribe(second)

    bus.subscribe([(X, IS_IN, Y)], ["myself"], first, world.evaluate)
    second = bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)
    events = bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert len(events) == 1
    assert received == []


def test_join_patterns() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe(
        [(X, IS_IN, Y), (Y, V.type, oro("Table"))], ["myself"], received.append, world.evaluate
    )
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)
    assert received == []
    bus.notify(world.commit("myself", [(TABLE, V.type, oro("Table"))]), world.evaluate)
    assert [e.bindings for e in received] == [({"x": CUP, "y": TABLE},)]


def test_subscriptions_listing() -> None:
    world = World("myself", "bob")
    bus = EventBus()
    sub = bus.subscribe(
        [(X, IS_IN, Y)],
        ["myself", "bob", "myself"],
        lambda event: None,
        world.evaluate,
        trigger=Trigger.BECOMES_TRUE,
        one_shot=True,
    )
    [info] = bus.subscriptions()
    assert info.id == sub
    assert len(sub) == 32
    assert info.patterns == ((X, IS_IN, Y),)
    assert info.models == ("myself", "bob")
    assert info.trigger is Trigger.BECOMES_TRUE
    assert info.one_shot
    assert not info.all_models


def test_empty_patterns_or_models_rejected() -> None:
    world = World("myself")
    bus = EventBus()
    with pytest.raises(InvalidArgument) as error:
        bus.subscribe([], ["myself"], lambda event: None, world.evaluate)
    assert error.value.detail["field"] == "patterns"
    with pytest.raises(InvalidArgument):
        bus.subscribe([(X, IS_IN, Y)], [], lambda event: None, world.evaluate)
    assert bus.subscriptions() == []


# -- incremental evaluation (a Matcher) ---------------------------------------------------------

STAR, STAR2 = Variable("_star0"), Variable("_star1")  # what the grammar makes of ``*``
Z = Variable("z")


class CountingMatcher:
    """The knowledge base's matcher over a World's sets, counting each kind of evaluation."""

    def __init__(self, world: World) -> None:
        self.inner = ModelMatcher(lambda model: SetFacts(world.models[model]))
        self.full = 0
        self.incremental = 0

    def solutions(self, model: str, patterns: Sequence[Pattern]) -> list[Binding]:
        self.full += 1
        return self.inner.solutions(model, patterns)

    def new_solutions(
        self, model: str, patterns: Sequence[Pattern], added: Collection[Triple]
    ) -> list[Binding]:
        self.incremental += 1
        return self.inner.new_solutions(model, patterns, added)

    def lost_candidates(
        self, model: str, patterns: Sequence[Pattern], removed: Collection[Triple]
    ) -> list[Binding]:
        self.incremental += 1
        return self.inner.lost_candidates(model, patterns, removed)

    def holds(self, model: str, patterns: Sequence[Pattern], binding: Binding) -> bool:
        self.incremental += 1
        return self.inner.holds(model, patterns, binding)

    def holds_each(
        self, model: str, patterns: Sequence[Pattern], bindings: Sequence[Binding]
    ) -> list[bool]:
        self.incremental += len(bindings)
        return self.inner.holds_each(model, patterns, bindings)


def _oracle(
    world: World, model: str, patterns: Sequence[Pattern]
) -> set[frozenset[tuple[str, Term]]]:
    """A full evaluation by the World's naive join (not the matcher's), ``*`` projected out."""
    return {
        frozenset((k, v) for k, v in binding.items() if not is_generated_variable(k))
        for binding in world.evaluate(model, patterns)
    }


def _stored(bus: EventBus, sub: str, model: str) -> set[frozenset[tuple[str, Term]]]:
    stored = bus._subscriptions[sub].solutions[model]  # what the bus keeps, to compare
    assert isinstance(stored, set)
    return stored


def _keys(event: Event) -> set[frozenset[tuple[str, Term]]]:
    return {frozenset(b.items()) for b in event.bindings}


def test_a_matcher_is_used_incrementally_and_fires_like_a_full_evaluation() -> None:
    world = World("myself")
    for i in range(1000):
        world.models["myself"].add((oro(f"obj{i}"), IS_IN, TABLE))
    matcher = CountingMatcher(world)
    bus = EventBus()
    received: list[Event] = []
    sub = bus.subscribe([(X, IS_IN, TABLE)], ["myself"], received.append, matcher)
    assert matcher.full == 1  # the baseline

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", [(CUP, IS_IN, SHELF)]), matcher)  # isIn, but no match
    bus.notify(world.commit("myself", removed=[(oro("obj7"), IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, SHELF)]), matcher)
    bus.notify(world.commit("myself", [(oro("obj7"), IS_IN, TABLE)]), matcher)

    assert matcher.full == 1  # no revision re-evaluated the subscription in full
    assert [e.bindings for e in received] == [({"x": CUP},), ({"x": oro("obj7")},)]
    assert _stored(bus, sub, "myself") == _oracle(world, "myself", [(X, IS_IN, TABLE)])


def test_a_revision_unrelated_to_the_matches_costs_no_full_evaluation() -> None:
    world = World("myself")
    world.models["myself"].update({(CUP, IS_IN, TABLE), (TABLE, V.type, oro("Table"))})
    matcher = CountingMatcher(world)
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(X, IS_IN, Y), (Y, V.type, oro("Table"))], ["myself"], received.append, matcher)
    full = matcher.full

    bus.notify(world.commit("myself", [(BOOK, IS_IN, SHELF)]), matcher)
    bus.notify(world.commit("myself", removed=[(BOOK, IS_IN, SHELF)]), matcher)
    bus.notify(world.commit("myself", [(SHELF, V.type, oro("Shelf"))]), matcher)

    assert matcher.full == full
    assert received == []


def test_projected_stars_keep_a_match_while_one_support_is_left() -> None:
    world = World("myself")
    matcher = CountingMatcher(world)
    bus = EventBus()
    received: list[Event] = []
    sub = bus.subscribe([(X, IS_IN, STAR)], ["myself"], received.append, matcher)

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (CUP, IS_IN, SHELF)]), matcher)
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), matcher)
    assert _stored(bus, sub, "myself") == {frozenset({("x", CUP)})}  # still in the shelf
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)  # nothing new
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE), (CUP, IS_IN, SHELF)]), matcher)
    assert _stored(bus, sub, "myself") == set()
    bus.notify(world.commit("myself", [(CUP, IS_IN, SHELF)]), matcher)  # back: fires again

    assert [e.bindings for e in received] == [({"x": CUP},), ({"x": CUP},)]


def test_a_star_only_subscription_fires_once_when_it_starts_to_match() -> None:
    world = World("myself")
    matcher = CountingMatcher(world)
    bus = EventBus()
    received: list[Event] = []
    bus.subscribe([(STAR, IS_IN, TABLE)], ["myself"], received.append, matcher)

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (BOOK, IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), matcher)  # still matches
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)
    assert [e.bindings for e in received] == [({},)]
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE), (BOOK, IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", [(BOOK, IS_IN, TABLE)]), matcher)
    assert [e.bindings for e in received] == [({},), ({},)]


def test_a_callback_that_commits_during_delivery_leaves_every_subscription_exact() -> None:
    """The later subscriptions catch up with both revisions at once, in the nested delivery."""
    world = World("myself")
    world.models["myself"].update({(CUP, IS_IN, TABLE), (TABLE, V.type, oro("Table"))})
    matcher = CountingMatcher(world)
    bus = EventBus()
    patterns: list[Pattern] = [(X, IS_IN, Y), (Y, V.type, oro("Table"))]
    nested: list[Event] = []

    def commit_more(event: Event) -> None:
        # removes the other support of the match the first revision's removal also breaks
        nested.extend(
            bus.notify(world.commit("myself", removed=[(TABLE, V.type, oro("Table"))]), matcher)
        )

    bus.subscribe([(BOOK, IS_IN, SHELF)], ["myself"], commit_more, matcher, one_shot=True)
    later = [
        bus.subscribe(patterns, ["myself"], lambda e: None, matcher, trigger=t) for t in Trigger
    ]

    outer = bus.notify(
        world.commit("myself", [(BOOK, IS_IN, SHELF)], removed=[(CUP, IS_IN, TABLE)]), matcher
    )

    for sub in later:
        assert _stored(bus, sub, "myself") == _oracle(world, "myself", patterns) == set()
    # the BECOMES_FALSE subscription fired once, in the nested revision
    assert [(e.revision, e.trigger) for e in nested] == [(2, Trigger.BECOMES_FALSE)]
    assert [e.revision for e in outer] == [1]


# Random subscriptions and random changes: after each revision the stored solutions are what a
# full evaluation gives, and the events are what the set differences say.

_NODES = [CUP, BOOK, TABLE, SHELF]
_PREDICATES = [IS_IN, LIKES, V.type]
_VARIABLES = [X, Y, Z, STAR, STAR2]
_triples = st.tuples(st.sampled_from(_NODES), st.sampled_from(_PREDICATES), st.sampled_from(_NODES))
_slot = st.one_of(st.sampled_from(_VARIABLES), st.sampled_from(_NODES))
_patterns = st.lists(
    st.tuples(_slot, st.one_of(st.sampled_from(_PREDICATES), st.sampled_from([X, Y, STAR])), _slot),
    min_size=1,
    max_size=3,
)
_changes = st.lists(
    st.tuples(st.sets(_triples, max_size=4), st.sets(_triples, max_size=4)), min_size=1, max_size=12
)


@settings(max_examples=300, deadline=None)
@given(
    st.sets(_triples, max_size=10),
    st.lists(_patterns, min_size=1, max_size=3),
    _changes,
)
def test_incremental_updates_equal_full_re_evaluation(
    initial: set[Triple],
    subscriptions: list[list[Pattern]],
    changes: list[tuple[set[Triple], set[Triple]]],
) -> None:
    world = World("myself")
    world.models["myself"].update(initial)
    matcher = CountingMatcher(world)
    bus = EventBus()
    received: dict[str, list[Event]] = {}
    subs: list[tuple[str, list[Pattern], Trigger]] = []
    for patterns in subscriptions:
        for trigger in Trigger:
            events: list[Event] = []
            sub = bus.subscribe(patterns, ["myself"], events.append, matcher, trigger=trigger)
            received[sub] = events
            subs.append((sub, patterns, trigger))
    full = matcher.full

    for added, removed in changes:
        before = {sub: _oracle(world, "myself", patterns) for sub, patterns, _ in subs}
        # what a revision reports: the visible difference (a triple both added and removed is
        # added); the ones that were already there (or absent) are reported too, sometimes
        revision = world.commit("myself", sorted(added, key=str), sorted(removed - added, key=str))
        for events in received.values():
            events.clear()
        bus.notify(revision, matcher)

        for sub, patterns, trigger in subs:
            after = _oracle(world, "myself", patterns)
            assert _stored(bus, sub, "myself") == after
            fired = received[sub]
            if trigger is Trigger.NEW_MATCHES:
                expected = after - before[sub]
                assert [_keys(e) for e in fired] == ([expected] if expected else [])
            elif trigger is Trigger.BECOMES_TRUE:
                assert [_keys(e) for e in fired] == ([after] if after and not before[sub] else [])
            else:
                assert [_keys(e) for e in fired] == ([set()] if before[sub] and not after else [])
    assert matcher.full == full  # never a full evaluation after the baselines


def test_a_match_added_and_withdrawn_during_delivery_does_not_fire_later_subscriptions() -> None:
    world = World("myself")
    matcher = CountingMatcher(world)
    bus = EventBus()

    def withdraw(event: Event) -> None:
        bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), matcher)

    bus.subscribe([(CUP, IS_IN, TABLE)], ["myself"], withdraw, matcher, one_shot=True)
    later: list[Event] = []
    sub = bus.subscribe([(X, IS_IN, TABLE)], ["myself"], later.append, matcher)

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)

    assert later == []  # by the time it is visited, the match is gone
    assert _stored(bus, sub, "myself") == set()
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)
    assert [e.bindings for e in later] == [({"x": CUP},)]


# --- the index: a revision visits only the subscriptions it may concern -------------------------


def _count_filter_calls(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The ids of the subscriptions the bus asks whether a change may affect them."""
    asked: list[str] = []
    original = events_module._Subscription.may_be_affected

    def counting(self: events_module._Subscription, touched: Touched) -> bool:
        asked.append(self.id)
        return original(self, touched)

    monkeypatch.setattr(events_module._Subscription, "may_be_affected", counting)
    return asked


def test_a_revision_asks_only_the_subscriptions_its_predicates_and_classes_concern(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    world = World("myself", "bob")
    bus = EventBus()
    for i in range(200):  # none of these can match a change to isIn, nor a Cup
        bus.subscribe([(X, oro(f"watches{i}"), Y)], ["myself"], lambda e: None, world.evaluate)
        bus.subscribe([(X, V.type, oro(f"Kind{i}"))], ["myself"], lambda e: None, world.evaluate)
        bus.subscribe([(X, IS_IN, Y)], ["bob"], lambda e: None, world.evaluate)  # other model
    received: list[Event] = []
    on_is_in = bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate)
    on_cups = bus.subscribe([(X, V.type, oro("Cup"))], ["myself"], received.append, world.evaluate)
    asked = _count_filter_calls(monkeypatch)

    bus.notify(
        world.commit("myself", [(CUP, IS_IN, TABLE), (CUP, V.type, oro("Cup"))]), world.evaluate
    )

    assert sorted(asked) == sorted([on_is_in, on_cups])
    assert [e.subscription for e in received] == [on_is_in, on_cups]


def test_subscriptions_with_a_variable_predicate_or_class_are_still_asked(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    any_predicate = bus.subscribe([(CUP, X, Y)], ["myself"], received.append, world.evaluate)
    any_class = bus.subscribe([(CUP, V.type, Y)], ["myself"], received.append, world.evaluate)
    everywhere = bus.subscribe(
        [(X, IS_IN, Y)], ["myself"], received.append, world.evaluate, all_models=True
    )
    asked = _count_filter_calls(monkeypatch)

    bus.notify(world.commit("myself", [(CUP, V.type, oro("Cup"))]), world.evaluate)
    assert sorted(asked) == sorted([any_predicate, any_class])
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)

    assert [e.subscription for e in received] == [
        any_predicate,
        any_class,
        any_predicate,
        everywhere,
    ]


def test_events_of_one_revision_come_in_subscription_order_whatever_index_found_them() -> None:
    world = World("myself")
    bus = EventBus()
    received: list[Event] = []
    made = [
        bus.subscribe([(X, V.type, oro("Cup"))], ["myself"], received.append, world.evaluate),
        bus.subscribe([(X, IS_IN, Y)], ["myself"], received.append, world.evaluate),
        bus.subscribe([(CUP, X, Y)], ["myself"], received.append, world.evaluate),
        bus.subscribe([(X, V.type, Y)], ["myself"], received.append, world.evaluate),
        bus.subscribe(
            [(X, IS_IN, Y)], ["myself"], received.append, world.evaluate, all_models=True
        ),
        bus.subscribe([(X, IS_IN, TABLE)], ["myself"], received.append, world.evaluate),
    ]

    bus.notify(
        world.commit("myself", [(CUP, IS_IN, TABLE), (CUP, V.type, oro("Cup"))]), world.evaluate
    )

    assert [e.subscription for e in received] == made


def test_a_dropped_subscription_leaves_nothing_in_the_index() -> None:
    world = World("myself", "bob")
    bus = EventBus()
    kinds: list[Sequence[Pattern]] = [
        [(X, IS_IN, Y)],
        [(X, V.type, oro("Cup"))],
        [(CUP, X, Y)],
        [(X, V.type, Y)],
    ]
    gone = [bus.subscribe(p, ["myself", "bob"], lambda e: None, world.evaluate) for p in kinds]
    gone += [bus.subscribe(p, [], lambda e: None, world.evaluate, all_models=True) for p in kinds]
    fired: list[Event] = []
    once = bus.subscribe([(X, IS_IN, Y)], ["myself"], fired.append, world.evaluate, one_shot=True)
    for sub in gone:
        bus.unsubscribe(sub)
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), world.evaluate)  # fires `once`
    bus.subscribe([(X, IS_IN, Y)], ["bob"], lambda e: None, world.evaluate)
    bus.model_deleted("bob")  # drops the last

    assert [e.subscription for e in fired] == [once]
    assert len(bus) == 0
    assert bus._indexes == {}
    every = bus._every_model
    assert (every.by_predicate, every.by_type, every.any_type, every.any_predicate) == (
        {},
        {},
        {},
        {},
    )
    assert bus._all_models == {} and bus._pending == {}
