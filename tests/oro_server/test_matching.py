"""In-memory pattern matching answers exactly what the store's SPARQL engine answers."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oro_server.grammar import parse_patterns
from oro_server.kb import KnowledgeBase
from oro_server.matching import holds, solutions
from oro_server.queries import build_query, run_ask, run_find
from oro_server.settings import CoreSettings
from oro_server.store import Store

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
