"""The reasoner contract, run against both reasoners, and the incremental one against owlrl."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import owlrl
import pytest
import rdflib
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from pyoxigraph import Literal, NamedNode

from oro_server.namespaces import V
from oro_server.ontology import rdflib_to_term, term_to_rdflib
from oro_server.reasoner import IncrementalReasoner, Reasoner, RecomputingReasoner
from oro_server.tbox import CompiledTBox
from oro_server.types import Triple
from tests.oro_server.reasoning_fixtures import (
    AGENT,
    BOX,
    CLASSES,
    CONTAINER,
    FALSE,
    FURNITURE,
    HAS_ID,
    HUMAN,
    INDIVIDUALS,
    IS_AT,
    IS_ON,
    IS_UNDER,
    KNOWN,
    NEAR,
    NEXT_TO,
    OBJECT_PROPERTIES,
    OWNER,
    PART_OF,
    PHYSICAL,
    TABLE_C,
    TBOX,
    TRUE,
)

A, B, C, D, E = INDIVIDUALS
SHARED = CompiledTBox.compile(TBOX)
Factory = Callable[[], Reasoner]
FACTORIES: dict[str, Factory] = {
    "incremental": lambda: IncrementalReasoner(SHARED),
    "recomputing": lambda: RecomputingReasoner(SHARED),
}


@pytest.fixture(params=sorted(FACTORIES))
def reasoner(request: pytest.FixtureRequest) -> Reasoner:
    return FACTORIES[request.param]()


def holds(r: Reasoner, *triples: Triple) -> bool:
    return all(t in r.facts for t in triples)


def test_subproperty_and_domain_are_inferred(reasoner: Reasoner) -> None:
    reasoner.apply([(A, IS_ON, B)], [])
    assert holds(reasoner, (A, IS_AT, B), (A, V.type, PHYSICAL), (B, IS_UNDER, A))
    assert reasoner.is_inferred((A, IS_AT, B))
    assert not reasoner.is_inferred((A, IS_ON, B))


def test_superclasses_are_inferred(reasoner: Reasoner) -> None:
    reasoner.apply([(A, V.type, BOX)], [])
    assert holds(reasoner, (A, V.type, CONTAINER), (A, V.type, PHYSICAL))


def test_removing_the_support_withdraws_the_inference(reasoner: Reasoner) -> None:
    reasoner.apply([(A, IS_ON, B)], [])
    asserted, inferred = reasoner.apply([], [(A, IS_ON, B)])
    assert asserted.removed == {(A, IS_ON, B)}
    assert (A, IS_AT, B) in inferred.removed
    assert (A, IS_AT, B) not in reasoner.facts
    assert (B, IS_UNDER, A) not in reasoner.facts


def test_an_inference_with_another_support_stays(reasoner: Reasoner) -> None:
    reasoner.apply([(A, IS_ON, B), (A, V.type, BOX)], [])
    reasoner.apply([], [(A, IS_ON, B)])
    assert (A, V.type, PHYSICAL) in reasoner.facts  # still a Box, so still a PhysicalObject


def test_a_removed_assertion_that_is_still_entailed_becomes_inferred(reasoner: Reasoner) -> None:
    reasoner.apply([(A, IS_ON, B), (A, IS_AT, B)], [])
    asserted, inferred = reasoner.apply([], [(A, IS_AT, B)])
    assert asserted.removed == {(A, IS_AT, B)}
    assert inferred.added == {(A, IS_AT, B)}
    assert reasoner.is_inferred((A, IS_AT, B))


def test_asserting_an_inferred_fact_moves_it_to_the_asserted_side(reasoner: Reasoner) -> None:
    reasoner.apply([(A, IS_ON, B)], [])
    asserted, inferred = reasoner.apply([(A, IS_AT, B)], [])
    assert asserted.added == {(A, IS_AT, B)}
    assert inferred.removed == {(A, IS_AT, B)}
    assert not reasoner.is_inferred((A, IS_AT, B))


def test_symmetric_and_equivalent_properties(reasoner: Reasoner) -> None:
    reasoner.apply([(A, NEAR, B)], [])
    assert holds(reasoner, (A, NEXT_TO, B), (B, NEXT_TO, A), (B, NEAR, A))


def test_transitive_property_chains_and_unchains(reasoner: Reasoner) -> None:
    reasoner.apply([(A, PART_OF, B), (B, PART_OF, C), (C, PART_OF, D)], [])
    assert holds(reasoner, (A, PART_OF, D), (B, PART_OF, D))
    reasoner.apply([], [(B, PART_OF, C)])
    assert (A, PART_OF, D) not in reasoner.facts
    assert (A, PART_OF, C) not in reasoner.facts
    assert holds(reasoner, (A, PART_OF, B), (C, PART_OF, D))


def test_equivalent_classes_share_instances(reasoner: Reasoner) -> None:
    reasoner.apply([(A, V.type, HUMAN)], [])
    assert holds(
        reasoner, (A, V.type, AGENT), (A, V.type, NamedNode(str(AGENT.value)[:-5] + "Actor"))
    )


def test_same_as_copies_every_fact(reasoner: Reasoner) -> None:
    reasoner.apply([(A, V.sameAs, B), (A, IS_ON, C), (D, IS_ON, B)], [])
    assert holds(reasoner, (B, V.sameAs, A), (B, IS_ON, C), (D, IS_ON, A), (C, IS_UNDER, B))
    reasoner.apply([], [(A, V.sameAs, B)])
    assert (B, IS_ON, C) not in reasoner.facts
    assert (D, IS_ON, A) not in reasoner.facts


def test_a_reflexive_same_as_goes_with_its_assertion(reasoner: Reasoner) -> None:
    # found by hypothesis: the re-derivation once kept B sameAs B through A sameAs B (eq-rep-s)
    reasoner.apply([(A, V.sameAs, B), (B, V.sameAs, B)], [])
    reasoner.apply([], [(B, V.sameAs, B)])
    assert (B, V.sameAs, B) not in reasoner.facts
    assert holds(reasoner, (A, V.sameAs, B), (B, V.sameAs, A))


def test_functional_object_property_identifies_its_values(reasoner: Reasoner) -> None:
    reasoner.apply([(A, OWNER, B), (A, OWNER, C)], [])
    assert holds(reasoner, (B, V.sameAs, C), (C, V.sameAs, B))


def test_inverse_functional_property_identifies_its_subjects(reasoner: Reasoner) -> None:
    reasoner.apply([(A, HAS_ID, Literal("7")), (B, HAS_ID, Literal("7"))], [])
    assert holds(reasoner, (A, V.sameAs, B))


def test_conflicting_functional_literals_are_reported(reasoner: Reasoner) -> None:
    reasoner.apply([(A, KNOWN, TRUE), (A, KNOWN, FALSE)], [])
    found = reasoner.inconsistencies()
    assert [i.rule for i in found] == ["prp-fp"]
    assert set(found[0].triples) == {(A, KNOWN, TRUE), (A, KNOWN, FALSE)}


def test_disjoint_classes_are_reported(reasoner: Reasoner) -> None:
    reasoner.apply([(A, V.type, HUMAN), (A, V.type, TABLE_C)], [])
    rules = {i.rule for i in reasoner.inconsistencies()}
    assert rules == {"cax-dw"}
    assert reasoner.inconsistencies(among=[(B, V.type, BOX)]) == []


def test_a_consistent_model_reports_nothing(reasoner: Reasoner) -> None:
    reasoner.apply([(A, V.type, HUMAN), (B, V.type, TABLE_C), (A, KNOWN, TRUE)], [])
    assert reasoner.inconsistencies() == []


def test_revert_restores_the_exact_previous_closure(reasoner: Reasoner) -> None:
    reasoner.apply([(A, IS_ON, B), (A, V.type, BOX)], [])
    before = set(reasoner.facts)
    asserted, inferred = reasoner.apply([(C, V.type, FURNITURE), (A, IS_AT, B)], [(A, IS_ON, B)])
    reasoner.revert(asserted, inferred)
    assert set(reasoner.facts) == before
    assert set(reasoner.asserted) == {(A, IS_ON, B), (A, V.type, BOX)}


def test_local_schema_axioms_extend_the_shared_tbox(reasoner: Reasoner) -> None:
    cup = NamedNode(BOX.value[:-3] + "Cup")
    reasoner.apply([(A, V.type, cup)], [])
    assert (A, V.type, CONTAINER) not in reasoner.facts
    reasoner.apply([(cup, V.subClassOf, CONTAINER)], [])
    assert (A, V.type, PHYSICAL) in reasoner.facts
    reasoner.apply([], [(cup, V.subClassOf, CONTAINER)])
    assert (A, V.type, CONTAINER) not in reasoner.facts
    assert SHARED.superclasses.get(cup) is None  # the shared T-box is untouched


def test_literals_never_become_subjects(reasoner: Reasoner) -> None:
    reasoner.apply([(A, KNOWN, TRUE), (A, V.sameAs, B)], [])
    assert all(not isinstance(t[0], Literal) for t in reasoner.facts)
    assert (B, KNOWN, TRUE) in reasoner.facts


# -- the incremental reasoner against owlrl's closure --------------------------------------


_ABOX_PREDICATES = {*OBJECT_PROPERTIES, HAS_ID, KNOWN, V.type, V.sameAs}
_INDIVIDUALS = set(INDIVIDUALS)


def _abox(triples: Iterable[Triple]) -> set[Triple]:
    """The A-box facts both reasoners are compared on: about individuals, no reflexive sameAs."""
    out = set()
    for s, p, o in triples:
        if s not in _INDIVIDUALS or p not in _ABOX_PREDICATES:
            continue
        if p == V.type and o not in CLASSES:
            continue
        if p == V.sameAs and (s == o or o not in _INDIVIDUALS):
            continue
        out.add((s, p, o))
    return out


def owlrl_closure(asserted: Iterable[Triple]) -> set[Triple]:
    graph = rdflib.Graph()
    for t in [*TBOX, *asserted]:
        graph.add((term_to_rdflib(t[0]), term_to_rdflib(t[1]), term_to_rdflib(t[2])))
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    individuals = {rdflib.URIRef(i.value) for i in INDIVIDUALS}
    return _abox(
        (rdflib_to_term(s), rdflib_to_term(p), rdflib_to_term(o))
        for s, p, o in graph
        if s in individuals  # owlrl also adds axioms and error reports we do not compare
    )


individual = st.sampled_from(INDIVIDUALS)
abox_triple = st.one_of(
    st.tuples(individual, st.sampled_from(OBJECT_PROPERTIES), individual),
    st.tuples(individual, st.just(V.type), st.sampled_from(CLASSES)),
    st.tuples(individual, st.just(HAS_ID), st.sampled_from([Literal("1"), Literal("2")])),
    st.tuples(individual, st.just(KNOWN), st.sampled_from([TRUE, FALSE])),
    st.tuples(individual, st.just(V.sameAs), individual),
)
step = st.tuples(st.booleans(), st.lists(abox_triple, min_size=1, max_size=4))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(step, min_size=1, max_size=8))
def test_incremental_closure_equals_owlrl_after_adds_and_removes(
    steps: list[tuple[bool, list[Triple]]],
) -> None:
    reasoner = IncrementalReasoner(SHARED)
    for is_add, triples in steps:
        if is_add:
            reasoner.apply(triples, [])
        else:
            reasoner.apply([], triples)
    # owlrl identifies two conflicting literals of a functional property (generalised RDF) and
    # copies every fact through them; we report the inconsistency instead: nothing to compare.
    assume(not any(i.rule == "prp-fp" for i in reasoner.inconsistencies()))
    assert _abox(reasoner.facts) == owlrl_closure(reasoner.asserted)


@settings(max_examples=80, deadline=None)
@given(st.lists(step, min_size=1, max_size=10))
def test_incremental_and_recomputing_reasoners_agree(
    steps: list[tuple[bool, list[Triple]]],
) -> None:
    incremental = IncrementalReasoner(SHARED)
    recomputing = RecomputingReasoner(SHARED)
    for is_add, triples in steps:
        add, remove = (triples, []) if is_add else ([], triples)
        inc_delta = incremental.apply(add, remove)
        rec_delta = recomputing.apply(add, remove)
        assert set(incremental.facts) == set(recomputing.facts)
        assert inc_delta == rec_delta
        assert {t for t in incremental.facts if incremental.is_inferred(t)} == {
            t for t in recomputing.facts if recomputing.is_inferred(t)
        }
