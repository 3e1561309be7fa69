"""In-memory pattern matching answers exactly what the store's SPARQL engine answers."""

from __future__ import annotations

from collections.abc import Mapping

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oro_server.facts import SetFacts
from oro_server.grammar import parse_patterns, pattern_variables
from oro_server.index import TripleIndex
from oro_server.kb import KnowledgeBase
from oro_server.matching import (
    ModelMatcher,
    WithTriples,
    holds,
    holds_with,
    solutions,
    solutions_using,
)
from oro_server.namespaces import oro
from oro_server.queries import build_query, run_ask, run_find
from oro_server.settings import CoreSettings
from oro_server.store import Store
from oro_server.types import Pattern, Term, Triple, Variable

NAMES = ["A", "B", "C", "TABLE"]
CLASSES = ["Box", "Container", "Table", "Human", "Agent"]
PROPS = ["isOn", "isAt", "isNextTo", "isUnder", "sees"]

fact = st.one_of(
    st.builds(lambda s, p, o: f"{s} {p} {o}", *(st.sampled_from(x) for x in (NAMES, PROPS, NAMES))),
    st.builds(lambda s, c: f"{s} rdf:type {c}", st.sampled_from(NAMES), st.sampled_from(CLASSES)),
)
slot = st.sampled_from(["?x", "?y", "?z", "*"])
term = st.one_of(slot, st.sampled_from(NAMES))
pattern = st.one_of(
    st.builds(lambda s, p, o: f"{s} {p} {o}", term, st.one_of(slot, st.sampled_from(PROPS)), term),
    st.builds(lambda s, c: f"{s} rdf:type {c}", term, st.one_of(slot, st.sampled_from(CLASSES))),
)


def _store(kb: KnowledgeBase) -> Store:
    store: Store = kb._store  # the test compares the two engines over one model
    return store


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(fact, min_size=1, max_size=12), st.lists(pattern, min_size=1, max_size=3))
def test_in_memory_solutions_equal_the_store_sparql_solutions(
    facts: list[str], patterns: list[str]
) -> None:
    with KnowledgeBase(CoreSettings()) as kb:
        kb.add(facts)
        parsed = parse_patterns(patterns)
        query = build_query(parsed, None, ())
        model = kb._registry.get("myself")
        view = kb._view(model)
        in_memory = solutions(view, query.patterns, query.variables)
        by_sparql = run_find(_store(kb), "myself", query)
        as_set = {frozenset(row.items()) for row in in_memory}
        assert len(as_set) == len(in_memory)  # distinct
        assert as_set == {frozenset(row.items()) for row in by_sparql}
        assert holds(view, parsed) == run_ask(_store(kb), "myself", query)


# -- the incremental pieces the event bus uses -------------------------------------------------

A, B, C = oro("A"), oro("B"), oro("C")
P, Q = oro("p"), oro("q")
VX, VY, VSTAR = Variable("x"), Variable("y"), Variable("_star0")
ground = st.tuples(st.sampled_from([A, B, C]), st.sampled_from([P, Q]), st.sampled_from([A, B, C]))
part = st.sampled_from([A, B, VX, VY, VSTAR])
part_term = st.sampled_from([A, B, C])
bgp = st.lists(st.tuples(part, st.sampled_from([P, Q, VY]), part), min_size=1, max_size=3)


def _substitute(pattern: Pattern, binding: Mapping[str, Term]) -> Triple:
    s, p, o = (binding[t.value] if isinstance(t, Variable) else t for t in pattern)
    return (s, p, o)


def _full(facts: set[Triple], patterns: list[Pattern]) -> list[dict[str, Term]]:
    """Every solution, nothing projected out (``*`` included)."""
    names = sorted({t.value for p in patterns for t in p if isinstance(t, Variable)})
    return solutions(SetFacts(facts), patterns, names)


@settings(max_examples=300, deadline=None)
@given(st.sets(ground, max_size=10), st.sets(ground, max_size=4), bgp)
def test_solutions_using_are_the_projected_solutions_with_one_of_the_triples(
    facts: set[Triple], triples: set[Triple], patterns: list[Pattern]
) -> None:
    variables = pattern_variables(patterns)
    expected = {
        frozenset((v, b[v]) for v in variables)
        for b in _full(facts, patterns)
        if any(_substitute(p, b) in triples for p in patterns)
    }
    got = solutions_using(SetFacts(facts), patterns, variables, triples)
    assert len({frozenset(row.items()) for row in got}) == len(got)  # distinct
    assert {frozenset(row.items()) for row in got} == expected
    # over the facts plus the triples (what the bus asks after a removal)
    plus = WithTriples(SetFacts(facts), triples)
    expected_plus = {
        frozenset((v, b[v]) for v in variables)
        for b in _full(facts | triples, patterns)
        if any(_substitute(p, b) in triples for p in patterns)
    }
    assert {frozenset(r.items()) for r in solutions_using(plus, patterns, variables, triples)} == (
        expected_plus
    )


@settings(max_examples=300, deadline=None)
@given(st.sets(ground, max_size=10), bgp, st.dictionaries(st.sampled_from(["x", "y"]), part_term))
def test_holds_with_a_binding_is_some_solution_agreeing_with_it(
    facts: set[Triple], patterns: list[Pattern], binding: dict[str, Term]
) -> None:
    expected = any(
        all(b.get(k, v) == v for k, v in binding.items()) for b in _full(facts, patterns)
    )
    assert holds_with(SetFacts(facts), patterns, binding) is expected


@settings(max_examples=300, deadline=None)
@given(st.sets(ground, max_size=10), bgp, st.dictionaries(st.sampled_from(["x", "y"]), part_term))
def test_the_event_matcher_holds_as_holds_with_does_a_ground_pattern_by_one_look_up(
    facts: set[Triple], patterns: list[Pattern], binding: dict[str, Term]
) -> None:
    view = SetFacts(facts)
    matcher = ModelMatcher(lambda _model: view)
    assert matcher.holds("m", patterns, binding) is holds_with(view, patterns, binding)
    # and by the batch, over the facts indexed, for this binding and the ones it grounds
    indexed = ModelMatcher(lambda _model: TripleIndex(facts))
    bindings = [binding, *_full(facts, patterns)]
    expected = [holds_with(view, patterns, b) for b in bindings]
    assert indexed.holds_each("m", patterns, bindings) == expected
    assert matcher.holds_each("m", patterns, bindings) == expected
