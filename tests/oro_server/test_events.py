from __future__ import annotations

import logging
from collections.abc import Sequence

import pytest

from oro_server.events import Event, EventBus
from oro_server.exceptions import InvalidArgument
from oro_server.namespaces import V, oro
from oro_server.types import (
    Binding,
    Delta,
    ModelChange,
    Pattern,
    Revision,
    Term,
    Trigger,
    Triple,
    Variable,
)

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
    assert record.exc_info is not None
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
