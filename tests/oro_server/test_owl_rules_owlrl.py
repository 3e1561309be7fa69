"""The whole-profile reasoner against owlrl, over small generated ontologies.

Each example draws a T-box from the profile's constructs (intersections, unions, someValuesFrom
with a class and with ``owl:Thing``, allValuesFrom, hasValue, max (qualified) cardinality 1,
oneOf, property chains, keys, and the hierarchies and property characteristics) over a few
named classes, properties and individuals, then an A-box changed in steps. The closures are
compared on what both promise: the types of the named individuals by named classes, their
property triples, and ``sameAs`` between two of them (reflexive ``sameAs``, eq-ref, is not
materialised here: :mod:`oro_server.rules`).

Where owlrl is wrong, keys are left out of its comparison: owlrl 7.6.2's prp-key compares a
candidate ``y``'s values for every key property but the last (``for i in range(0, len(pis) -
1)``), so a one-property key makes every two instances of the class the same. The profile's
rule reads "T(?c, owl:hasKey, ?u) LIST[?u, ?p1, ..., ?pn] T(?x, rdf:type, ?c) T(?x, ?p1, ?z1)
... T(?x, ?pn, ?zn) T(?y, rdf:type, ?c) T(?y, ?p1, ?z1) ... T(?y, ?pn, ?zn) ⇒ T(?x,
owl:sameAs, ?y)": every key property, the last included. Keys are in the other two properties:
the incremental reasoner against its recomputing twin, and a T-box told to a model against the
same T-box loaded.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import owlrl
import rdflib
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from pyoxigraph import BlankNode, Literal, NamedNode

from oro_server.namespaces import XSD, V, oro
from oro_server.ontology import rdflib_to_term, term_to_rdflib
from oro_server.owl_axioms import W
from oro_server.reasoner import IncrementalReasoner, RecomputingReasoner
from oro_server.tbox import CompiledTBox
from oro_server.types import Term, Triple

CLASSES = [oro(n) for n in ("A", "B", "C", "D", "E")]
PROPS = [oro(n) for n in ("p", "q", "r", "s")]
PEOPLE = [oro(n) for n in ("a", "b", "c", "d")]
_ONE = Literal("1", datatype=NamedNode(XSD + "nonNegativeInteger"))

cls = st.sampled_from(CLASSES)
prop = st.sampled_from(PROPS)
person = st.sampled_from(PEOPLE)


def _list(members: Sequence[Term]) -> tuple[Term, list[Triple]]:
    cells = [BlankNode() for _ in members]
    triples: list[Triple] = []
    for i, (cell, member) in enumerate(zip(cells, members, strict=True)):
        triples.append((cell, V.first, member))
        triples.append((cell, V.rest, cells[i + 1] if i + 1 < len(cells) else V.nil))
    return cells[0], triples


def _restriction(defined: Term, on: Term, *facets: tuple[Term, Term]) -> list[Triple]:
    node = BlankNode()
    out: list[Triple] = [(defined, V.equivalentClass, node), (node, W.onProperty, on)]
    out.extend((node, k, v) for k, v in facets)
    return out


@st.composite
def axiom(draw: st.DrawFn, keys: bool) -> list[Triple]:
    kinds = [
        "sub",
        "subprop",
        "inverse",
        "symmetric",
        "transitive",
        "int",
        "uni",
        "svf",
        "svf-thing",
        "avf",
        "hv",
        "maxc",
        "maxqc",
        "oo",
        "chain",
    ] + (["key"] if keys else [])
    kind = draw(st.sampled_from(kinds))
    c, c2, c3 = draw(cls), draw(cls), draw(cls)
    p, p2 = draw(prop), draw(prop)
    if kind == "sub":
        return [(c, V.subClassOf, c2)]
    if kind == "subprop":
        return [(p, V.subPropertyOf, p2)]
    if kind == "inverse":
        return [(p, V.inverseOf, p2)]
    if kind in ("symmetric", "transitive"):
        characteristic = V.SymmetricProperty if kind == "symmetric" else V.TransitiveProperty
        return [(p, V.type, characteristic)]
    if kind in ("int", "uni"):
        head, cells = _list([c2, c3])
        return [(c, W.intersectionOf if kind == "int" else W.unionOf, head), *cells]
    if kind == "svf":
        return _restriction(c, p, (W.someValuesFrom, c2))
    if kind == "svf-thing":
        return _restriction(c, p, (W.someValuesFrom, V.Thing))
    if kind == "avf":
        return _restriction(c, p, (W.allValuesFrom, c2))
    if kind == "hv":
        return _restriction(c, p, (W.hasValue, draw(person)))
    if kind == "maxc":
        return _restriction(c, p, (W.maxCardinality, _ONE))
    if kind == "maxqc":
        return _restriction(c, p, (W.maxQualifiedCardinality, _ONE), (W.onClass, c2))
    if kind == "oo":
        head, cells = _list(draw(st.lists(person, min_size=1, max_size=2, unique=True)))
        return [(c, W.oneOf, head), *cells]
    if kind == "chain":
        head, cells = _list([p, p2])
        return [(draw(prop), W.propertyChainAxiom, head), *cells]
    head, cells = _list(draw(st.lists(prop, min_size=1, max_size=2, unique=True)))
    return [(c, W.hasKey, head), *cells]


def ontology(keys: bool) -> st.SearchStrategy[list[Triple]]:
    return st.lists(axiom(keys), min_size=1, max_size=5).map(lambda xs: [t for x in xs for t in x])


fact = st.one_of(
    st.tuples(person, st.just(V.type), cls),
    st.tuples(person, prop, person),
    st.tuples(person, st.just(V.sameAs), person),
)
step = st.tuples(st.booleans(), st.lists(fact, min_size=1, max_size=4))
steps = st.lists(step, min_size=1, max_size=6)


def named(triples: Iterable[Triple]) -> set[Triple]:
    """The facts compared: about named individuals, by named classes and properties."""
    out = set()
    for s, p, o in triples:
        if s not in PEOPLE:
            continue
        typed = p == V.type and o in CLASSES
        linked = p in PROPS and o in PEOPLE
        same = p == V.sameAs and o in PEOPLE and o != s
        if typed or linked or same:
            out.add((s, p, o))
    return out


def owlrl_closure(triples: Iterable[Triple]) -> set[Triple]:
    graph = rdflib.Graph()
    for t in triples:
        graph.add((term_to_rdflib(t[0]), term_to_rdflib(t[1]), term_to_rdflib(t[2])))
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(graph)
    return named((rdflib_to_term(s), rdflib_to_term(p), rdflib_to_term(o)) for s, p, o in graph)


def run(
    reasoner: IncrementalReasoner | RecomputingReasoner, changes: list[tuple[bool, list[Triple]]]
) -> None:
    for is_add, triples in changes:
        reasoner.apply(*((triples, []) if is_add else ([], triples)))


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ontology(keys=False), steps)
def test_the_closure_equals_owlrl_s_on_generated_ontologies(
    tbox: list[Triple], changes: list[tuple[bool, list[Triple]]]
) -> None:
    reasoner = IncrementalReasoner(CompiledTBox.compile(tbox))
    run(reasoner, changes)
    assume(not reasoner.inconsistencies())
    assert named(reasoner.facts) == owlrl_closure([*tbox, *reasoner.asserted])


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ontology(keys=True), steps)
def test_incremental_and_recomputing_agree_on_generated_ontologies(
    tbox: list[Triple], changes: list[tuple[bool, list[Triple]]]
) -> None:
    shared = CompiledTBox.compile(tbox)
    incremental, recomputing = IncrementalReasoner(shared), RecomputingReasoner(shared)
    for is_add, triples in changes:
        args = (triples, []) if is_add else ([], triples)
        assert incremental.apply(*args) == recomputing.apply(*args)
        assert set(incremental.facts) == set(recomputing.facts)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ontology(keys=True), st.lists(fact, min_size=1, max_size=8))
def test_a_told_tbox_reasons_as_the_same_tbox_loaded_and_goes_with_it(
    tbox: list[Triple], facts: list[Triple]
) -> None:
    loaded = IncrementalReasoner(CompiledTBox.compile(tbox))
    loaded.apply(facts, [])
    told = IncrementalReasoner(CompiledTBox.compile([]))
    told.apply(facts, [])
    told.apply(tbox, [])
    assert named(told.facts) == named(loaded.facts)
    told.apply([], tbox)
    bare = IncrementalReasoner(CompiledTBox.compile([]))
    bare.apply(facts, [])
    assert set(told.facts) == set(bare.facts)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ontology(keys=True), st.data())
def test_axioms_and_facts_told_and_retracted_together_leave_a_fresh_closure(
    tbox: list[Triple], data: st.DataObject
) -> None:
    """Whatever the order axioms and facts come and go in, the closure is the one a new model
    makes of what is asserted at the end (a removed axiom leaves nothing it entailed)."""
    pool = st.sampled_from(tbox) | fact
    for factory in (IncrementalReasoner, RecomputingReasoner):
        reasoner = factory(CompiledTBox.compile([]))
        for _ in range(data.draw(st.integers(1, 6))):
            held = sorted(reasoner.asserted, key=str)
            if held and not data.draw(st.booleans()):  # retract some of what is asserted
                reasoner.apply([], data.draw(st.lists(st.sampled_from(held), max_size=4)))
            else:
                reasoner.apply(data.draw(st.lists(pool, min_size=1, max_size=5)), [])
        fresh = IncrementalReasoner(CompiledTBox.compile([]), reasoner.asserted)
        assert set(reasoner.facts) == set(fresh.facts)


def test_owlrl_s_prp_key_identifies_instances_whose_last_key_value_differs() -> None:
    """The owlrl bug the comparison works around (module docstring), and the profile's reading."""
    key_head, key_cells = _list([PROPS[0]])
    tbox = [(CLASSES[0], W.hasKey, key_head), *key_cells]
    a, b = PEOPLE[:2]
    facts = [
        (a, V.type, CLASSES[0]),
        (b, V.type, CLASSES[0]),
        (a, PROPS[0], PEOPLE[2]),
        (b, PROPS[0], PEOPLE[3]),
    ]
    assert (a, V.sameAs, b) in owlrl_closure([*tbox, *facts])
    reasoner = IncrementalReasoner(CompiledTBox.compile(tbox))
    reasoner.apply(facts, [])
    assert (a, V.sameAs, b) not in reasoner.facts
    reasoner.apply([(b, PROPS[0], PEOPLE[2])], [])
    assert (a, V.sameAs, b) in reasoner.facts
