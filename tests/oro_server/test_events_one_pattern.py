"""Subscriptions to one pattern, delivered from the changes alone (no solutions kept).

The bus is given a :class:`~oro_server.events.DeltaMatcher` (a matcher that says what every view
holds whatever the model's facts: the T-box) and exact changes, as the knowledge base gives; the
events must be those a full evaluation before and after each revision gives, and those the same
bus gives when it keeps every solution (a plain :class:`~oro_server.events.Matcher`).
"""

from __future__ import annotations

from collections.abc import Collection, Sequence, Set
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from contracts.enums import Trigger
from oro_server.events import DeltaMatcher, Event, EventBus, Matcher
from oro_server.facts import SetFacts
from oro_server.grammar import is_generated_variable
from oro_server.kb import KnowledgeBase
from oro_server.matching import ModelMatcher
from oro_server.namespaces import V, oro
from oro_server.settings import CoreSettings
from oro_server.single_pattern import SinglePattern
from oro_server.types import Binding, Delta, ModelChange, Pattern, Revision, Term, Triple, Variable

IS_IN, LIKES = oro("isIn"), oro("likes")
CUP, BOOK, TABLE, SHELF = oro("cup"), oro("book"), oro("table"), oro("shelf")
CONTAINER = oro("Container")
X, Y, P = Variable("x"), Variable("y"), Variable("p")
STAR = Variable("_star0")  # what the grammar makes of ``*``
#: what every model's view holds, whatever its facts
TBOX = frozenset({(oro("Box"), V.subClassOf, CONTAINER), (CUP, LIKES, CUP)})

_Keys = set[frozenset[tuple[str, Term]]]


class World:
    """Per model a set of facts, seen beside a fixed T-box; commits report exact changes."""

    def __init__(self, *models: str) -> None:
        self.facts: dict[str, set[Triple]] = {m: set() for m in models}
        self.revision = 0

    def view(self, model: str) -> SetFacts:
        return SetFacts(self.facts[model] | TBOX)

    def commit(
        self, model: str, added: Collection[Triple] = (), removed: Collection[Triple] = ()
    ) -> Revision:
        """Remove, then add; the revision reports what changed in the model's own facts."""
        facts = self.facts[model]
        before = set(facts)
        facts.difference_update(removed)
        facts.update(added)
        self.revision += 1
        change = ModelChange(
            model, asserted=Delta(frozenset(facts - before), frozenset(before - facts))
        )
        return Revision(self.revision, float(self.revision), (change,))

    def solutions(self, model: str, pattern: Pattern) -> _Keys:
        """A full evaluation by a naive scan (``*`` projected out)."""
        found: _Keys = set()
        for triple in self.facts[model] | TBOX:
            binding: dict[str, Term] = {}
            for part, term in zip(pattern, triple, strict=True):
                if isinstance(part, Variable):
                    if binding.setdefault(part.value, term) != term:
                        break
                elif part != term:
                    break
            else:
                found.add(
                    frozenset((k, v) for k, v in binding.items() if not is_generated_variable(k))
                )
        return found


class Kept:
    """The knowledge base's matcher without the T-box: the bus keeps every solution."""

    def __init__(self, world: World) -> None:
        self.inner = ModelMatcher(world.view)

    def solutions(self, model: str, patterns: Sequence[Pattern]) -> list[Binding]:
        return self.inner.solutions(model, patterns)

    def new_solutions(
        self, model: str, patterns: Sequence[Pattern], added: Collection[Triple]
    ) -> list[Binding]:
        return self.inner.new_solutions(model, patterns, added)

    def lost_candidates(
        self, model: str, patterns: Sequence[Pattern], removed: Collection[Triple]
    ) -> list[Binding]:
        return self.inner.lost_candidates(model, patterns, removed)

    def holds(self, model: str, patterns: Sequence[Pattern], binding: Binding) -> bool:
        return self.inner.holds(model, patterns, binding)

    def holds_each(
        self, model: str, patterns: Sequence[Pattern], bindings: Sequence[Binding]
    ) -> list[bool]:
        return self.inner.holds_each(model, patterns, bindings)


class FromChanges(Kept):
    """The same, saying what the T-box is: one-pattern subscriptions keep no solutions."""

    def fixed(self, model: str) -> Set[Triple]:
        return TBOX


def _keys(event: Event) -> _Keys:
    return {frozenset(b.items()) for b in event.bindings}


def _subscribe(
    bus: EventBus,
    pattern: Pattern,
    matcher: Matcher,
    trigger: Trigger = Trigger.NEW_MATCHES,
    model: str = "myself",
) -> list[Event]:
    events: list[Event] = []
    bus.subscribe([pattern], [model], events.append, matcher, trigger=trigger)
    return events


def test_the_matchers_are_what_they_say() -> None:
    world = World("myself")
    assert isinstance(FromChanges(world), DeltaMatcher)
    assert not isinstance(Kept(world), DeltaMatcher)


def test_a_one_pattern_subscription_keeps_nothing_and_fires_the_new_triples() -> None:
    world = World("myself")
    world.facts["myself"].add((BOOK, IS_IN, SHELF))
    matcher = FromChanges(world)
    bus = EventBus()
    events = _subscribe(bus, (X, IS_IN, Y), matcher)
    (sub,) = bus._subscriptions.values()
    assert sub.solutions == {"myself": None}  # nothing kept

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (CUP, LIKES, BOOK)]), matcher)
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (TABLE, IS_IN, SHELF)]), matcher)

    assert [e.bindings for e in events] == [
        ({"x": CUP, "y": TABLE},),
        ({"x": CUP, "y": TABLE}, {"x": TABLE, "y": SHELF}),  # in the order of the terms
    ]
    assert [e.revision for e in events] == [1, 3]


def test_a_t_box_triple_asserted_in_a_model_is_no_new_match_nor_gone_when_retracted() -> None:
    world = World("myself")
    matcher = FromChanges(world)
    bus = EventBus()
    new = _subscribe(bus, (X, V.subClassOf, CONTAINER), matcher)
    true = _subscribe(bus, (X, V.subClassOf, CONTAINER), matcher, Trigger.BECOMES_TRUE)
    false = _subscribe(bus, (X, V.subClassOf, CONTAINER), matcher, Trigger.BECOMES_FALSE)
    box = (oro("Box"), V.subClassOf, CONTAINER)

    revision = world.commit("myself", [box])
    assert revision.changes[0].visible_added == {box}  # new to the model's facts, not its view
    bus.notify(revision, matcher)
    bus.notify(world.commit("myself", removed=[box]), matcher)
    assert new == true == false == []

    bag = (oro("Bag"), V.subClassOf, CONTAINER)
    bus.notify(world.commit("myself", [bag, box]), matcher)
    assert [e.bindings for e in new] == [({"x": oro("Bag")},)]
    bus.notify(world.commit("myself", removed=[bag, box]), matcher)
    assert true == false == []  # the T-box's match holds throughout


def test_becomes_true_and_false_on_one_pattern() -> None:
    world = World("myself")
    matcher = FromChanges(world)
    bus = EventBus()
    true = _subscribe(bus, (X, IS_IN, TABLE), matcher, Trigger.BECOMES_TRUE)
    false = _subscribe(bus, (X, IS_IN, TABLE), matcher, Trigger.BECOMES_FALSE)
    subs = list(bus._subscriptions.values())
    assert [sub.solutions for sub in subs] == [{"myself": False}] * 2

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (BOOK, IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", [(SHELF, IS_IN, TABLE)]), matcher)  # true already
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), matcher)  # others left
    assert [sub.solutions for sub in subs] == [{"myself": True}] * 2
    bus.notify(
        world.commit("myself", removed=[(BOOK, IS_IN, TABLE), (SHELF, IS_IN, TABLE)]), matcher
    )
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)

    assert [(e.revision, e.bindings) for e in true] == [
        (1, ({"x": BOOK}, {"x": CUP})),  # every solution, sorted
        (5, ({"x": CUP},)),
    ]
    assert [(e.revision, e.bindings) for e in false] == [(4, ())]


def test_a_repeated_variable_and_constants_match_only_their_triples() -> None:
    world = World("myself")
    matcher = FromChanges(world)
    bus = EventBus()
    same = _subscribe(bus, (X, P, X), matcher)
    on_table = _subscribe(bus, (X, IS_IN, TABLE), matcher)
    ground = _subscribe(bus, (BOOK, IS_IN, TABLE), matcher)

    bus.notify(
        world.commit(
            "myself",
            [(BOOK, IS_IN, BOOK), (BOOK, IS_IN, TABLE), (CUP, IS_IN, SHELF), (CUP, LIKES, CUP)],
        ),
        matcher,
    )

    assert [e.bindings for e in same] == [({"x": BOOK, "p": IS_IN},)]  # cup likes cup: T-box
    assert [e.bindings for e in on_table] == [({"x": BOOK},)]
    assert [e.bindings for e in ground] == [({},)]


def test_a_star_keeps_the_solutions_of_new_matches_but_not_of_becomes_true() -> None:
    world = World("myself")
    matcher = FromChanges(world)
    bus = EventBus()
    new = _subscribe(bus, (X, IS_IN, STAR), matcher)
    _subscribe(bus, (X, IS_IN, STAR), matcher, Trigger.BECOMES_TRUE)

    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE), (CUP, IS_IN, SHELF)]), matcher)
    bus.notify(world.commit("myself", removed=[(CUP, IS_IN, TABLE)]), matcher)
    bus.notify(world.commit("myself", [(CUP, IS_IN, TABLE)]), matcher)  # cup was in, still

    kept, flag = (sub.solutions["myself"] for sub in bus._subscriptions.values())
    assert kept == {frozenset({("x", CUP)})} and flag is True
    assert [e.bindings for e in new] == [({"x": CUP},)]


def test_a_nested_delivery_composes_both_changes_for_the_later_subscriptions() -> None:
    """A callback commits while the first revision is delivered: the subscriptions not visited
    yet see both at once, with the nested revision's number."""
    world = World("myself")
    world.facts["myself"].update({(BOOK, IS_IN, SHELF), (SHELF, IS_IN, TABLE)})
    matcher = FromChanges(world)
    bus = EventBus()
    nested: list[Event] = []

    def commit_more(event: Event) -> None:
        # withdraws what the first added, puts back what it removed, adds one more
        revision = world.commit(
            "myself", [(BOOK, IS_IN, SHELF), (TABLE, IS_IN, SHELF)], removed=[(CUP, IS_IN, TABLE)]
        )
        nested.extend(bus.notify(revision, matcher))

    bus.subscribe([(CUP, IS_IN, TABLE)], ["myself"], commit_more, matcher, one_shot=True)
    new = _subscribe(bus, (X, IS_IN, Y), matcher)
    false = _subscribe(bus, (BOOK, IS_IN, Y), matcher, Trigger.BECOMES_FALSE)
    true = _subscribe(bus, (X, IS_IN, SHELF), matcher, Trigger.BECOMES_TRUE)
    gone = _subscribe(bus, (SHELF, IS_IN, Y), matcher, Trigger.BECOMES_FALSE)

    outer = bus.notify(
        world.commit(
            "myself", [(CUP, IS_IN, TABLE)], removed=[(BOOK, IS_IN, SHELF), (SHELF, IS_IN, TABLE)]
        ),
        matcher,
    )

    assert [e.revision for e in outer] == [1]  # the one-shot only
    assert [(e.revision, e.bindings) for e in new] == [(2, ({"x": TABLE, "y": SHELF},))]
    assert false == true == []  # the book left the shelf and came back
    assert [(e.revision, e.trigger) for e in gone] == [(2, Trigger.BECOMES_FALSE)]
    assert [e.revision for e in nested] == [2, 2]


def test_a_subscription_made_after_some_changes_starts_from_them() -> None:
    world = World("myself", "bob")
    world.facts["bob"].add((CUP, IS_IN, TABLE))
    matcher = FromChanges(world)
    bus = EventBus()
    events: list[Event] = []
    bus.subscribe(
        [(X, IS_IN, TABLE)],
        [],
        events.append,
        matcher,
        trigger=Trigger.BECOMES_TRUE,
        all_models=True,
    )
    bus.model_created("bob", matcher)  # true already: nothing to fire
    bus.notify(world.commit("bob", [(BOOK, IS_IN, TABLE)]), matcher)
    assert events == []


def test_deleting_the_only_model_drops_a_subscription_that_keeps_nothing() -> None:
    world = World("myself", "bob")
    matcher = FromChanges(world)
    bus = EventBus()
    sub = bus.subscribe([(X, IS_IN, Y)], ["bob"], lambda e: None, matcher)
    assert bus._subscriptions[sub].solutions == {"bob": None}

    bus.model_deleted("bob")

    assert len(bus) == 0
    assert bus.unsubscribe(sub) is False


def test_a_model_created_by_a_revision_fires_what_it_was_created_with() -> None:
    world = World("myself")
    matcher = FromChanges(world)
    bus = EventBus()
    new: list[Event] = []
    true: list[Event] = []
    bus.subscribe([(X, IS_IN, Y)], ["myself"], new.append, matcher, all_models=True)
    bus.subscribe(
        [(X, IS_IN, Y)],
        ["myself"],
        true.append,
        matcher,
        trigger=Trigger.BECOMES_TRUE,
        all_models=True,
    )
    world.facts["bob"] = set()
    created = world.commit("bob", [(CUP, IS_IN, TABLE)])
    bus.notify(Revision(created.number, created.time, created.changes, ("bob",)), matcher)
    bus.notify(world.commit("bob", [(BOOK, IS_IN, TABLE)]), matcher)

    assert [(e.model, e.revision, e.bindings) for e in new] == [
        ("bob", 1, ({"x": CUP, "y": TABLE},)),
        ("bob", 2, ({"x": BOOK, "y": TABLE},)),
    ]
    assert [(e.model, e.revision) for e in true] == [("bob", 1)]  # true since


# Random single patterns, random exact changes: the bus that keeps nothing fires as the one
# that keeps every solution, and as full evaluations before and after say.

_NODES = [CUP, BOOK, TABLE, oro("Box"), CONTAINER]
_PREDICATES = [IS_IN, LIKES, V.subClassOf]
_triples = st.tuples(st.sampled_from(_NODES), st.sampled_from(_PREDICATES), st.sampled_from(_NODES))
_slot = st.one_of(st.sampled_from([X, Y, STAR]), st.sampled_from(_NODES))
_patterns = st.tuples(
    _slot, st.one_of(st.sampled_from([X, P, STAR]), st.sampled_from(_PREDICATES)), _slot
)
_changes = st.lists(
    st.tuples(st.sets(_triples, max_size=4), st.sets(_triples, max_size=4)), min_size=1, max_size=10
)


@settings(max_examples=300, deadline=None)
@given(st.sets(_triples, max_size=8), st.lists(_patterns, min_size=1, max_size=3), _changes)
def test_delivered_from_the_changes_equals_kept_solutions_and_full_evaluation(
    initial: set[Triple], patterns: list[Pattern], changes: list[tuple[set[Triple], set[Triple]]]
) -> None:
    world = World("myself")
    world.facts["myself"].update(initial)
    kept, light = EventBus(), EventBus()
    kept_matcher, light_matcher = Kept(world), FromChanges(world)
    pairs: list[tuple[Pattern, Trigger, list[Event], list[Event]]] = []
    for pattern in patterns:
        for trigger in Trigger:
            pairs.append(
                (
                    pattern,
                    trigger,
                    _subscribe(kept, pattern, kept_matcher, trigger),
                    _subscribe(light, pattern, light_matcher, trigger),
                )
            )
    for added, removed in changes:
        before = [world.solutions("myself", pattern) for pattern, *_ in pairs]
        revision = world.commit("myself", sorted(added, key=str), sorted(removed, key=str))
        for *_, a, b in pairs:
            a.clear()
            b.clear()
        kept.notify(revision, kept_matcher)
        light.notify(revision, light_matcher)
        for (pattern, trigger, by_kept, by_light), was in zip(pairs, before, strict=True):
            now = world.solutions("myself", pattern)
            assert [(e.revision, e.trigger, e.bindings) for e in by_light] == [
                (e.revision, e.trigger, e.bindings) for e in by_kept
            ]
            fired = [_keys(e) for e in by_light]
            if trigger is Trigger.NEW_MATCHES:
                assert fired == ([now - was] if now - was else [])
            elif trigger is Trigger.BECOMES_TRUE:
                assert fired == ([now] if now and not was else [])
            else:
                assert fired == ([set()] if was and not now else [])


def test_single_pattern_bindings_are_shared_between_its_uses() -> None:
    pattern = SinglePattern((X, IS_IN, Y))
    first = pattern.rows([(CUP, IS_IN, TABLE), (BOOK, IS_IN, SHELF)])
    again = pattern.rows([(CUP, IS_IN, TABLE)])
    assert first == ({"x": BOOK, "y": SHELF}, {"x": CUP, "y": TABLE})
    assert again[0] is first[1]  # one binding per triple, whichever model it came in
    assert SinglePattern((X, IS_IN, STAR)).one_to_one is False
    assert SinglePattern((X, P, X)).one_to_one is True


# -- through the knowledge base, with its reasoner and T-box --------------------------------------


class Recorder:
    def __init__(self) -> None:
        self.events: list[Event] = []

    def __call__(self, event: Event) -> None:
        self.events.append(event)


def test_kb_a_t_box_axiom_asserted_again_in_a_model_fires_nothing(kb: KnowledgeBase) -> None:
    new, false = Recorder(), Recorder()
    kb.subscribe(["?x rdfs:subClassOf Container"], new)
    kb.subscribe(["Box rdfs:subClassOf Container"], false, trigger=Trigger.BECOMES_FALSE)

    kb.add(["Box rdfs:subClassOf Container"])
    kb.remove(["Box rdfs:subClassOf Container"])
    kb.add(["Bag rdfs:subClassOf Container"])

    assert [[dict(b) for b in e.bindings] for e in new.events] == [[{"x": oro("Bag")}]]
    assert false.events == []


def test_kb_removing_an_assertion_that_is_still_inferred_fires_nothing(kb: KnowledgeBase) -> None:
    new, false = Recorder(), Recorder()
    kb.subscribe(["?x rdf:type Container"], new)
    kb.subscribe(["?x rdf:type Container"], false, trigger=Trigger.BECOMES_FALSE)

    kb.add(["CUP rdf:type Box"])  # a Box is a Container: inferred
    kb.add(["CUP rdf:type Container"])  # asserted too: no new match
    kb.remove(["CUP rdf:type Container"])  # still inferred: not gone
    assert [[dict(b) for b in e.bindings] for e in new.events] == [[{"x": oro("CUP")}]]
    assert false.events == []

    kb.remove(["CUP rdf:type Box"])
    assert [e.trigger for e in false.events] == [Trigger.BECOMES_FALSE]
    kb.add(["CUP rdf:type Box"])
    assert len(new.events) == 2  # gone, then back: fires again


def test_kb_one_pattern_subscriptions_keep_no_solutions(kb: KnowledgeBase) -> None:
    kb.add(["CUP isOn TABLE", "BOOK isOn TABLE"])
    everything = kb.subscribe(["?s ?p ?o"], Recorder())
    star = kb.subscribe(["?x isOn *"], Recorder())
    subs = kb._bus._subscriptions
    assert subs[everything].solutions == {"myself": None}
    assert subs[star].solutions["myself"] == {
        frozenset({("x", oro("CUP"))}),
        frozenset({("x", oro("BOOK"))}),
    }


POSTURES = """<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:owl="http://www.w3.org/2002/07/owl#">
    <owl:Class rdf:about="http://kb.openrobots.org#Posture">
        <owl:equivalentClass>
            <owl:Class>
                <owl:oneOf rdf:parseType="Collection">
                    <rdf:Description rdf:about="http://kb.openrobots.org#sitting"/>
                    <rdf:Description rdf:about="http://kb.openrobots.org#standing"/>
                </owl:oneOf>
            </owl:Class>
        </owl:equivalentClass>
    </owl:Class>
</rdf:RDF>
"""


def test_kb_what_every_model_holds_from_the_t_box_alone_never_fires(tmp_path: Path) -> None:
    """``sitting rdf:type Posture`` holds in every model from its creation (an ``owl:oneOf``):
    neither a model reopened with no assertion of its own nor its first change fires it."""
    ontology = tmp_path / "postures.owl"
    ontology.write_text(POSTURES)
    settings = CoreSettings(data_dir=tmp_path / "kb", ontology_files=(ontology,))
    with KnowledgeBase(settings) as kb:
        kb.remove(["myself owl:sameAs ROBOT"])  # nothing asserted left
    with KnowledgeBase(settings) as kb:
        new, false = Recorder(), Recorder()
        kb.subscribe(["?x rdf:type Posture"], new)
        kb.subscribe(["?x rdf:type Posture"], false, trigger=Trigger.BECOMES_FALSE)

        kb.add(["CUP isOn TABLE"])
        kb.add(["lying rdf:type Posture"])

        assert [[dict(b) for b in e.bindings] for e in new.events] == [[{"x": oro("lying")}]]
        assert false.events == []
