"""A contract test per OWL 2 RL rule: its premise, its conclusion, its retraction.

Each runs four ways: on the incremental reasoner and on its recomputing twin, with the T-box
loaded as the shared ontology and told to the model at run time (``apply``, as ``add`` does).
A retraction removes the last support, fact or axiom, and the inference must go.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from pyoxigraph import BlankNode, Literal, NamedNode

from oro_server.namespaces import OWL, RDFS, XSD, V, oro
from oro_server.reasoner import Reasoner
from oro_server.rules import RULES
from oro_server.types import Triple
from tests.oro_server.owl_fixtures import WAYS, Build, builder, clashes, ttl

A, B, C, D = oro("A"), oro("B"), oro("C"), oro("D")
X, Y, Y2, Z, W = oro("x"), oro("y"), oro("y2"), oro("z"), oro("w")
P, Q, R, S = oro("p"), oro("q"), oro("r"), oro("s")


@pytest.fixture(params=WAYS, ids=["-".join(w) for w in WAYS])
def build(request: pytest.FixtureRequest) -> Build:
    return builder(*request.param)


@pytest.fixture(params=["incremental", "recomputing"])
def told(request: pytest.FixtureRequest) -> Build:
    """The T-box told to the model, so that a retraction can remove an axiom."""
    return builder(request.param, "told")


def add(r: Reasoner, *triples: Triple) -> set[Triple]:
    """Add facts; what the change added (asserted and inferred), as the server checks it."""
    asserted, inferred = r.apply(list(triples), [])
    return set(asserted.added | inferred.added)


def remove(r: Reasoner, *triples: Triple) -> None:
    r.apply([], list(triples))


def entails(r: Reasoner, t: Triple) -> bool:
    """Whether the model, with its T-box, holds ``t`` (a fact, or a schema triple)."""
    return t in r.facts or t in r.tbox.axioms or t in r.tbox.entailed


def restriction(r: Reasoner, cls: NamedNode) -> BlankNode | NamedNode:
    """The class a test T-box defines ``cls`` as equivalent to (its restriction node)."""
    for s, p, o in r.tbox.axioms:
        if s == cls and p == V.equivalentClass:
            assert isinstance(o, BlankNode | NamedNode)
            return o
    raise AssertionError(f"no definition of {cls}")


# --- class expressions -------------------------------------------------------------------------


def test_cls_int1_every_member_class_makes_the_intersection(build: Build) -> None:
    r = build(":C owl:intersectionOf (:A :B) .")
    add(r, (X, V.type, A))
    assert (X, V.type, C) not in r.facts
    add(r, (X, V.type, B))
    assert (X, V.type, C) in r.facts
    remove(r, (X, V.type, A))
    assert (X, V.type, C) not in r.facts


def test_cls_int2_the_intersection_makes_each_member(build: Build) -> None:
    r = build(":C owl:intersectionOf (:A :B) .")
    add(r, (X, V.type, C))
    assert {(X, V.type, A), (X, V.type, B)} <= set(r.facts)
    remove(r, (X, V.type, C))
    assert (X, V.type, A) not in r.facts


def test_cls_uni_a_member_makes_the_union(build: Build) -> None:
    r = build(":C owl:unionOf (:A :B) .")
    add(r, (X, V.type, B))
    assert (X, V.type, C) in r.facts
    remove(r, (X, V.type, B))
    assert (X, V.type, C) not in r.facts


def test_cls_com_a_class_and_its_complement_clash(build: Build) -> None:
    r = build(":C owl:complementOf :A .")
    add(r, (X, V.type, A))
    assert not clashes(r, "cls-com")
    added = add(r, (X, V.type, C))
    [clash] = clashes(r, "cls-com", added)
    assert set(clash.triples) == {(X, V.type, A), (X, V.type, C)}
    remove(r, (X, V.type, A))
    assert not clashes(r, "cls-com")


def test_cls_svf1_a_value_of_the_class_makes_the_restriction(build: Build) -> None:
    r = build(":R owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom :D ] .")
    add(r, (X, P, Y))
    assert (X, V.type, oro("R")) not in r.facts
    add(r, (Y, V.type, D))
    assert (X, V.type, oro("R")) in r.facts
    remove(r, (Y, V.type, D))
    assert (X, V.type, oro("R")) not in r.facts


def test_cls_svf1_a_literal_of_the_datatype_is_a_value(build: Build) -> None:
    r = build(":R owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom xsd:integer ] .")
    add(r, (X, P, Literal("x")))
    assert (X, V.type, oro("R")) not in r.facts
    add(r, (X, P, Literal(3)))
    assert (X, V.type, oro("R")) in r.facts


def test_cls_svf1_a_literal_of_a_derived_type_is_a_value_of_its_base(build: Build) -> None:
    r = build(":R owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom xsd:integer ] .")
    add(r, (X, P, Literal("7", datatype=NamedNode(XSD + "byte"))))
    assert (X, V.type, oro("R")) in r.facts


def test_cls_hv2_a_literal_of_the_same_value_gives_the_restriction(build: Build) -> None:
    r = build(':R owl:equivalentClass [ owl:onProperty :p ; owl:hasValue "1"^^xsd:integer ] .')
    one = Literal("1.0", datatype=NamedNode(XSD + "decimal"))
    add(r, (X, P, one))
    assert (X, V.type, oro("R")) in r.facts
    remove(r, (X, P, one))
    assert (X, V.type, oro("R")) not in r.facts


def test_cls_maxc2_two_literals_of_one_value_do_not_clash(build: Build) -> None:
    r = build(_MAX1)
    add(r, (X, V.type, oro("R")), (X, P, Literal(1)))
    added = add(r, (X, P, Literal("01", datatype=NamedNode(XSD + "integer"))))
    assert not clashes(r, "cls-maxc2", added)


def test_cls_svf2_any_value_makes_a_restriction_on_thing(build: Build) -> None:
    r = build(":R owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom owl:Thing ] .")
    add(r, (X, P, Y))
    assert (X, V.type, oro("R")) in r.facts
    remove(r, (X, P, Y))
    assert (X, V.type, oro("R")) not in r.facts


def test_cls_svf_a_type_stays_while_an_asserted_value_gives_it(build: Build) -> None:
    r = build(
        ":N owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom owl:Thing ] ."
        ":p a owl:SymmetricProperty ."
    )
    add(r, (X, P, Y), (Z, P, X))  # x's values: y told, z inferred (p is symmetric)
    remove(r, (Z, P, X))
    assert (X, P, Z) not in r.facts
    assert (X, V.type, oro("N")) in r.facts
    assert (Y, V.type, oro("N")) in r.facts
    remove(r, (X, P, Y))
    assert (X, V.type, oro("N")) not in r.facts


def test_cls_svf1_a_told_value_of_an_inferred_type_goes_with_the_type(build: Build) -> None:
    r = build(
        ":R owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom :D ] ."
        ":A rdfs:subClassOf :D ."
    )
    add(r, (X, P, Y), (Y, V.type, A))
    assert (X, V.type, oro("R")) in r.facts
    remove(r, (Y, V.type, A))
    assert (X, V.type, oro("R")) not in r.facts
    add(r, (Y, V.type, D))
    assert (X, V.type, oro("R")) in r.facts


def test_cls_avf_every_value_gets_the_class(build: Build) -> None:
    r = build(":R owl:equivalentClass [ owl:onProperty :p ; owl:allValuesFrom :D ] .")
    add(r, (X, P, Y), (X, P, Literal(1)))
    assert (Y, V.type, D) not in r.facts
    add(r, (X, V.type, oro("R")))
    assert (Y, V.type, D) in r.facts
    assert all(not isinstance(t[0], Literal) for t in r.facts)
    remove(r, (X, V.type, oro("R")))
    assert (Y, V.type, D) not in r.facts


def test_cls_hv1_the_restriction_gives_the_value(build: Build) -> None:
    r = build(":R owl:equivalentClass [ owl:onProperty :p ; owl:hasValue :z ] .")
    add(r, (X, V.type, oro("R")))
    assert (X, P, Z) in r.facts
    remove(r, (X, V.type, oro("R")))
    assert (X, P, Z) not in r.facts


def test_cls_hv2_the_value_gives_the_restriction(build: Build) -> None:
    r = build(':R owl:equivalentClass [ owl:onProperty :p ; owl:hasValue "yes" ] .')
    add(r, (X, P, Literal("no")))
    assert (X, V.type, oro("R")) not in r.facts
    add(r, (X, P, Literal("yes")))
    assert (X, V.type, oro("R")) in r.facts
    remove(r, (X, P, Literal("yes")))
    assert (X, V.type, oro("R")) not in r.facts


def _maxc(n: int) -> str:
    return (
        ":R owl:equivalentClass [ owl:onProperty :p ;"
        f' owl:maxCardinality "{n}"^^xsd:nonNegativeInteger ] .'
    )


_MAX0, _MAX1 = _maxc(0), _maxc(1)


def _maxqc(n: int, on_class: str) -> str:
    return (
        ":R owl:equivalentClass [ owl:onProperty :p ; owl:onClass "
        f'{on_class} ; owl:maxQualifiedCardinality "{n}"^^xsd:nonNegativeInteger ] .'
    )


def test_cls_maxc1_a_value_where_none_is_allowed_clashes(build: Build) -> None:
    r = build(_MAX0)
    add(r, (X, P, Y))
    assert not clashes(r, "cls-maxc1")
    added = add(r, (X, V.type, oro("R")))
    [clash] = clashes(r, "cls-maxc1", added)
    assert set(clash.triples) == {(X, V.type, restriction(r, oro("R"))), (X, P, Y)}
    remove(r, (X, P, Y))
    assert not clashes(r, "cls-maxc1")


def test_cls_maxc2_two_values_of_at_most_one_are_the_same(build: Build) -> None:
    r = build(_MAX1)
    add(r, (X, V.type, oro("R")), (X, P, Y))
    add(r, (X, P, Y2))
    assert {(Y, V.sameAs, Y2), (Y2, V.sameAs, Y)} <= set(r.facts)
    remove(r, (X, P, Y2))
    assert (Y, V.sameAs, Y2) not in r.facts


def test_cls_maxc2_two_literals_of_at_most_one_clash(build: Build) -> None:
    r = build(_MAX1)
    add(r, (X, V.type, oro("R")), (X, P, Literal(1)))
    added = add(r, (X, P, Literal(2)))
    assert clashes(r, "cls-maxc2", added)
    remove(r, (X, P, Literal(2)))
    assert not clashes(r, "cls-maxc2")


def test_cls_maxqc1_a_qualified_value_where_none_is_allowed_clashes(build: Build) -> None:
    r = build(_maxqc(0, ":D"))
    add(r, (X, V.type, oro("R")), (X, P, Y))
    assert not clashes(r, "cls-maxqc1")
    added = add(r, (Y, V.type, D))
    [clash] = clashes(r, "cls-maxqc1", added)
    assert set(clash.triples) == {(X, V.type, restriction(r, oro("R"))), (X, P, Y), (Y, V.type, D)}
    remove(r, (Y, V.type, D))
    assert not clashes(r, "cls-maxqc1")


def test_cls_maxqc2_any_value_where_none_of_thing_is_allowed_clashes(build: Build) -> None:
    r = build(_maxqc(0, "owl:Thing"))
    add(r, (X, V.type, oro("R")))
    added = add(r, (X, P, Y))
    assert clashes(r, "cls-maxqc2", added)
    remove(r, (X, P, Y))
    assert not clashes(r, "cls-maxqc2")


def test_cls_maxqc3_two_qualified_values_of_at_most_one_are_the_same(build: Build) -> None:
    r = build(_maxqc(1, ":D"))
    add(r, (X, V.type, oro("R")), (X, P, Y), (X, P, Y2), (Y, V.type, D))
    assert (Y, V.sameAs, Y2) not in r.facts  # y2 is not a D
    add(r, (Y2, V.type, D))
    assert {(Y, V.sameAs, Y2), (Y2, V.sameAs, Y)} <= set(r.facts)
    remove(r, (Y2, V.type, D))
    assert (Y, V.sameAs, Y2) not in r.facts


def test_cls_maxqc4_two_values_of_at_most_one_thing_are_the_same(build: Build) -> None:
    r = build(_maxqc(1, "owl:Thing"))
    add(r, (X, P, Y), (X, P, Y2))
    add(r, (X, V.type, oro("R")))
    assert (Y, V.sameAs, Y2) in r.facts
    remove(r, (X, V.type, oro("R")))
    assert (Y, V.sameAs, Y2) not in r.facts


def test_cls_oo_the_members_of_an_enumeration_are_its_instances(build: Build) -> None:
    r = build(":C owl:oneOf (:y :y2) . :C rdfs:subClassOf :D .")
    assert {(Y, V.type, C), (Y2, V.type, C), (Y, V.type, D)} <= set(r.facts)
    assert r.is_inferred((Y, V.type, C))
    add(r, (Y, V.type, C))
    remove(r, (Y, V.type, C))  # an assertion of it goes; the T-box still entails it
    assert (Y, V.type, C) in r.facts


def test_cls_oo_the_first_change_reports_the_enumerations_instances(build: Build) -> None:
    r = builder("incremental", "loaded")(":C owl:oneOf (:y) .")
    _, inferred = r.apply([(X, P, Z)], [])
    assert (Y, V.type, C) in inferred.added
    _, inferred = r.apply([(X, Q, Z)], [])
    assert (Y, V.type, C) not in inferred.added


def test_cls_oo_a_reverted_change_keeps_the_enumerations_instances(build: Build) -> None:
    r = build(":C owl:oneOf (:y) . :C rdfs:subClassOf :D .")
    before = set(r.facts)
    r.revert(*r.apply([(Y, V.type, C), (Y, P, Z)], []))
    assert set(r.facts) == before
    r.revert(*r.apply([], [(Y, V.type, C)]))
    assert set(r.facts) == before


def test_cls_oo_withdrawn_with_the_enumeration(told: Build) -> None:
    r = told(":C owl:oneOf (:y :y2) .")
    oo = next(t for t in r.asserted if t[1] == NamedNode(V.OwlClass.value[:-5] + "oneOf"))
    remove(r, oo)
    assert (Y, V.type, C) not in r.facts


def test_cls_thing_and_cls_nothing1_are_axiomatic(build: Build) -> None:
    r = build(":A rdfs:subClassOf :B .")
    assert entails(r, (V.Thing, V.type, V.OwlClass))
    assert entails(r, (V.Nothing, V.type, V.OwlClass))


def test_prp_ap_the_annotation_properties_are_axiomatic(build: Build) -> None:
    r = build(":A rdfs:subClassOf :B .")
    for name in ("label", "comment", "seeAlso", "isDefinedBy"):
        assert entails(r, (NamedNode(RDFS + name), V.type, V.AnnotationProperty))
    for name in ("deprecated", "versionInfo", "priorVersion", "backwardCompatibleWith"):
        assert entails(r, (NamedNode(OWL + name), V.type, V.AnnotationProperty))
    assert entails(r, (NamedNode(OWL + "incompatibleWith"), V.type, V.AnnotationProperty))


def test_cls_nothing2_an_instance_of_nothing_clashes(build: Build) -> None:
    r = build(":A rdfs:subClassOf owl:Nothing .")
    added = add(r, (X, V.type, A))
    assert clashes(r, "cls-nothing2", added)
    remove(r, (X, V.type, A))
    assert not clashes(r, "cls-nothing2")


# --- class axioms ------------------------------------------------------------------------------


def test_cax_adc_members_of_all_disjoint_classes_clash(build: Build) -> None:
    r = build("[] a owl:AllDisjointClasses ; owl:members (:A :B :C) .")
    add(r, (X, V.type, A))
    added = add(r, (X, V.type, C))
    [clash] = clashes(r, "cax-adc", added)
    assert set(clash.triples) == {(X, V.type, A), (X, V.type, C)}
    remove(r, (X, V.type, C))
    assert not clashes(r, "cax-adc")


# --- properties --------------------------------------------------------------------------------


def test_prp_spo2_a_chain_of_any_length_makes_its_property(build: Build) -> None:
    r = build(":s owl:propertyChainAxiom (:p :q :r) .")
    add(r, (X, P, Y), (Z, R, W))
    assert (X, S, W) not in r.facts
    add(r, (Y, Q, Z))  # the middle link comes last
    assert (X, S, W) in r.facts
    remove(r, (Y, Q, Z))
    assert (X, S, W) not in r.facts


def test_prp_spo2_a_two_link_chain_whichever_link_comes_last(build: Build) -> None:
    r = build(":s owl:propertyChainAxiom (:p :q) .")
    add(r, (X, P, Y))
    add(r, (Y, Q, Z))  # the second link last: joined to the left
    assert (X, S, Z) in r.facts
    remove(r, (X, P, Y))
    assert (X, S, Z) not in r.facts
    add(r, (X, P, Y))  # the first link last: joined to the right
    assert (X, S, Z) in r.facts
    remove(r, (Y, Q, Z))
    assert (X, S, Z) not in r.facts
    add(r, (Z, P, Y))  # a link alone makes nothing
    assert not list(r.facts.match(None, S, None))


def test_prp_spo2_a_chain_of_one_property_repeated(build: Build) -> None:
    r = build(":s owl:propertyChainAxiom (:p :p) .")
    add(r, (X, P, Y), (Y, P, Z))
    assert (X, S, Z) in r.facts
    remove(r, (X, P, Y))
    assert (X, S, Z) not in r.facts


def test_prp_key_two_instances_with_the_same_key_are_the_same(build: Build) -> None:
    r = build(":C owl:hasKey (:p :q) .")
    add(r, (X, V.type, C), (Y, V.type, C), (X, P, Literal("k")), (Y, P, Literal("k")))
    add(r, (X, Q, Z))
    assert (X, V.sameAs, Y) not in r.facts  # y has no q yet
    add(r, (Y, Q, Z))
    assert {(X, V.sameAs, Y), (Y, V.sameAs, X)} <= set(r.facts)
    remove(r, (Y, V.type, C))
    assert (X, V.sameAs, Y) not in r.facts


def test_prp_asyp_both_ways_clash(build: Build) -> None:
    r = build(":p a owl:AsymmetricProperty .")
    add(r, (X, P, Y))
    added = add(r, (Y, P, X))
    [clash] = clashes(r, "prp-asyp", added)
    assert set(clash.triples) == {(X, P, Y), (Y, P, X)}
    remove(r, (X, P, Y))
    assert not clashes(r, "prp-asyp")


def test_prp_irp_a_link_to_itself_clashes(build: Build) -> None:
    r = build(":p a owl:IrreflexiveProperty .")
    add(r, (X, P, Y))
    assert not clashes(r, "prp-irp")
    added = add(r, (X, P, X))
    assert clashes(r, "prp-irp", added)
    remove(r, (X, P, X))
    assert not clashes(r, "prp-irp")


def test_prp_npa1_a_negative_assertion_clashes_with_its_fact(build: Build) -> None:
    r = build(
        "[] a owl:NegativePropertyAssertion ; owl:sourceIndividual :x ;"
        " owl:assertionProperty :p ; owl:targetIndividual :y ."
    )
    add(r, (X, P, Z))
    added = add(r, (X, P, Y))
    [clash] = clashes(r, "prp-npa1", added)
    assert (X, P, Y) in clash.triples and len(clash.triples) == 4
    remove(r, (X, P, Y))
    assert not clashes(r, "prp-npa1")


def test_prp_npa2_a_negative_value_assertion_clashes_with_its_fact(build: Build) -> None:
    r = build(
        "[] a owl:NegativePropertyAssertion ; owl:sourceIndividual :x ;"
        ' owl:assertionProperty :p ; owl:targetValue "5"^^xsd:integer .'
    )
    five = Literal("5", datatype=NamedNode(XSD + "integer"))
    added = add(r, (X, P, five))
    assert clashes(r, "prp-npa2", added)
    remove(r, (X, P, five))
    assert not clashes(r, "prp-npa2")


def test_prp_adp_members_of_all_disjoint_properties_clash(build: Build) -> None:
    r = build("[] a owl:AllDisjointProperties ; owl:members (:p :q :r) .")
    add(r, (X, P, Y))
    added = add(r, (X, R, Y))
    [clash] = clashes(r, "prp-adp", added)
    assert set(clash.triples) == {(X, P, Y), (X, R, Y)}
    remove(r, (X, R, Y))
    assert not clashes(r, "prp-adp")


def test_prp_pdw_disjoint_properties_clash(build: Build) -> None:
    r = build(":p owl:propertyDisjointWith :q .")
    added = add(r, (X, P, Y), (X, Q, Y))
    assert clashes(r, "prp-pdw", added)
    remove(r, (X, Q, Y))
    assert not clashes(r, "prp-pdw")


# --- equality ----------------------------------------------------------------------------------


def test_eq_diff2_members_of_all_different_cannot_be_the_same(build: Build) -> None:
    r = build("[] a owl:AllDifferent ; owl:members (:x :y :z) .")
    added = add(r, (X, V.sameAs, Z))
    assert clashes(r, "eq-diff2", added)
    remove(r, (X, V.sameAs, Z))
    assert not clashes(r, "eq-diff2")


def test_eq_diff3_distinct_members_cannot_be_the_same(build: Build) -> None:
    r = build("[] a owl:AllDifferent ; owl:distinctMembers (:x :y) .")
    added = add(r, (Y, V.sameAs, X))
    assert clashes(r, "eq-diff3", added)
    remove(r, (Y, V.sameAs, X))
    assert not clashes(r, "eq-diff3")


def test_eq_ref_reflexive_same_as_is_not_materialised(build: Build) -> None:
    r = build(":A rdfs:subClassOf :B .")
    add(r, (X, P, Y))
    assert not any(t[1] == V.sameAs for t in r.facts)


# --- schema rules ------------------------------------------------------------------------------


def _schema_case(
    r: Reasoner, conclusion: Triple, instance: Triple | None, derived: Triple | None
) -> None:
    assert entails(r, conclusion)
    if instance is not None and derived is not None:
        add(r, instance)
        assert derived in r.facts


def test_scm_int_an_intersection_is_a_subclass_of_its_members(build: Build) -> None:
    r = build(":C owl:intersectionOf (:A :B) .")
    _schema_case(r, (C, V.subClassOf, A), None, None)


def test_scm_uni_members_are_subclasses_of_their_union(build: Build) -> None:
    r = build(":C owl:unionOf (:A :B) .")
    _schema_case(r, (B, V.subClassOf, C), None, None)


def test_scm_svf1_a_narrower_filler_makes_a_subclass(build: Build) -> None:
    r = build(
        ":R1 owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom :A ] ."
        ":R2 owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom :B ] ."
        ":A rdfs:subClassOf :B ."
    )
    _schema_case(
        r,
        (restriction(r, oro("R1")), V.subClassOf, restriction(r, oro("R2"))),
        (X, V.type, oro("R1")),
        (X, V.type, oro("R2")),
    )


def test_scm_svf2_a_narrower_property_makes_a_subclass(build: Build) -> None:
    r = build(
        ":R1 owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom :A ] ."
        ":R2 owl:equivalentClass [ owl:onProperty :q ; owl:someValuesFrom :A ] ."
        ":p rdfs:subPropertyOf :q ."
    )
    _schema_case(
        r,
        (restriction(r, oro("R1")), V.subClassOf, restriction(r, oro("R2"))),
        (X, V.type, oro("R1")),
        (X, V.type, oro("R2")),
    )


def test_scm_avf1_a_narrower_filler_makes_a_subclass(build: Build) -> None:
    r = build(
        ":R1 owl:equivalentClass [ owl:onProperty :p ; owl:allValuesFrom :A ] ."
        ":R2 owl:equivalentClass [ owl:onProperty :p ; owl:allValuesFrom :B ] ."
        ":A rdfs:subClassOf :B ."
    )
    _schema_case(
        r,
        (restriction(r, oro("R1")), V.subClassOf, restriction(r, oro("R2"))),
        (X, V.type, oro("R1")),
        (X, V.type, oro("R2")),
    )


def test_scm_avf2_a_narrower_property_makes_a_superclass(build: Build) -> None:
    r = build(
        ":R1 owl:equivalentClass [ owl:onProperty :p ; owl:allValuesFrom :A ] ."
        ":R2 owl:equivalentClass [ owl:onProperty :q ; owl:allValuesFrom :A ] ."
        ":p rdfs:subPropertyOf :q ."
    )
    _schema_case(
        r,
        (restriction(r, oro("R2")), V.subClassOf, restriction(r, oro("R1"))),
        (X, V.type, oro("R2")),
        (X, V.type, oro("R1")),
    )


def test_scm_hv_a_narrower_property_makes_a_subclass(build: Build) -> None:
    r = build(
        ":R1 owl:equivalentClass [ owl:onProperty :p ; owl:hasValue :z ] ."
        ":R2 owl:equivalentClass [ owl:onProperty :q ; owl:hasValue :z ] ."
        ":p rdfs:subPropertyOf :q ."
    )
    _schema_case(
        r,
        (restriction(r, oro("R1")), V.subClassOf, restriction(r, oro("R2"))),
        (X, V.type, oro("R1")),
        (X, V.type, oro("R2")),
    )


def test_scm_eqc2_mutual_subclasses_are_equivalent(build: Build) -> None:
    r = build(":A rdfs:subClassOf :B . :B rdfs:subClassOf :A .")
    _schema_case(r, (A, V.equivalentClass, B), None, None)


def test_scm_eqp2_mutual_subproperties_are_equivalent(build: Build) -> None:
    r = build(":p rdfs:subPropertyOf :q . :q rdfs:subPropertyOf :p .")
    _schema_case(r, (P, V.equivalentProperty, Q), None, None)


def test_scm_cls_a_class_is_under_thing_and_over_nothing(build: Build) -> None:
    r = build(":A a owl:Class .")
    assert entails(r, (A, V.subClassOf, V.Thing))
    add(r, (X, V.type, A))
    assert (X, V.type, V.Thing) in r.facts
    # the reflexive part holds of every class alike: listed, not materialised
    trivial = {(A, V.subClassOf, A), (A, V.equivalentClass, A), (V.Nothing, V.subClassOf, A)}
    assert trivial <= r.tbox.trivial_axioms()
    assert not any(entails(r, t) for t in trivial)


def test_scm_op_and_scm_dp_a_property_is_its_own_subproperty(build: Build) -> None:
    r = build(":p a owl:ObjectProperty . :q a owl:DatatypeProperty .")
    for prop in (P, Q):  # reflexive, as eq-ref: listed, not materialised
        assert (prop, V.subPropertyOf, prop) in r.tbox.trivial_axioms()
        assert (prop, V.equivalentProperty, prop) in r.tbox.trivial_axioms()
        assert not entails(r, (prop, V.subPropertyOf, prop))


@pytest.mark.parametrize(
    ("tbox", "conclusion"),
    [
        (":C owl:intersectionOf (:A :B) .", (C, V.subClassOf, A)),
        (":C owl:unionOf (:A :B) .", (A, V.subClassOf, C)),
        (":A rdfs:subClassOf :B . :B rdfs:subClassOf :A .", (A, V.equivalentClass, B)),
        (":p rdfs:subPropertyOf :q . :q rdfs:subPropertyOf :p .", (P, V.equivalentProperty, Q)),
        (":A a owl:Class .", (A, V.subClassOf, V.Thing)),
    ],
    ids=["scm-int", "scm-uni", "scm-eqc2", "scm-eqp2", "scm-cls"],
)
def test_a_schema_inference_goes_with_any_of_its_told_axioms(
    told: Build, tbox: str, conclusion: Triple
) -> None:
    for i in range(len(ttl(tbox))):
        r = told(tbox)  # a new parse: new blank nodes, found again by their place
        axiom = sorted(r.asserted, key=_without_blank_nodes)[i]
        assert conclusion in r.facts
        remove(r, axiom)
        assert conclusion not in r.facts, axiom


def _without_blank_nodes(t: Triple) -> tuple[str, ...]:
    return tuple("" if isinstance(term, BlankNode) else str(term) for term in (t[1], t[2], t[0]))


def test_a_restriction_told_a_triple_at_a_time_reasons_once_whole(told: Build) -> None:
    r = told(":A rdfs:subClassOf :B .")
    parts = ttl(":R owl:equivalentClass [ owl:onProperty :p ; owl:someValuesFrom :D ] .")
    add(r, (X, P, Y), (Y, V.type, D))
    for part in parts[:-1]:
        add(r, part)
        assert (X, V.type, oro("R")) not in r.facts
    add(r, parts[-1])
    assert (X, V.type, oro("R")) in r.facts
    remove(r, parts[0])
    assert (X, V.type, oro("R")) not in r.facts


def test_an_intersection_list_told_a_cell_at_a_time(told: Build) -> None:
    r = told(":A rdfs:subClassOf :D .")
    cells = ttl(":C owl:intersectionOf (:A :B) .")
    add(r, (X, V.type, A), (X, V.type, B))
    for cell in cells[:-1]:
        add(r, cell)
    assert (X, V.type, C) not in r.facts  # half a list defines nothing
    add(r, cells[-1])
    assert (X, V.type, C) in r.facts
    remove(r, next(t for t in cells if t[1] == V.rest and t[2] == V.nil))
    assert (X, V.type, C) not in r.facts


def test_a_told_axiom_that_makes_old_facts_clash_is_found_among_its_change(told: Build) -> None:
    r = told(":A rdfs:subClassOf :D .")
    add(r, (X, V.type, A), (X, V.type, B))
    added = add(r, *ttl("[] a owl:AllDisjointClasses ; owl:members (:A :B) ."))
    assert clashes(r, "cax-adc", added)
    assert r.inconsistencies(added)


# --- one place names every rule; each has its test ---------------------------------------------

#: rules whose contract test is in another module (module, test function)
_ELSEWHERE = {
    "eq-sym": ("test_reasoner", "test_same_as_copies_every_fact"),
    "eq-trans": ("test_reasoner", "test_same_as_copies_every_fact"),
    "eq-rep-s": ("test_reasoner", "test_same_as_copies_every_fact"),
    "eq-rep-p": ("test_reasoner", "test_same_as_copies_every_fact"),
    "eq-rep-o": ("test_reasoner", "test_same_as_copies_every_fact"),
    "eq-diff1": ("test_reasoner", "test_a_consistent_model_reports_nothing"),
    "prp-dom": ("test_reasoner", "test_subproperty_and_domain_are_inferred"),
    "prp-rng": ("test_runtime_tbox", "test_scm_rng1_a_range_extends_to_its_superclasses"),
    "prp-fp": ("test_reasoner", "test_functional_object_property_identifies_its_values"),
    "prp-ifp": ("test_reasoner", "test_inverse_functional_property_identifies_its_subjects"),
    "prp-symp": ("test_reasoner", "test_symmetric_and_equivalent_properties"),
    "prp-trp": ("test_reasoner", "test_transitive_property_chains_and_unchains"),
    "prp-spo1": ("test_reasoner", "test_subproperty_and_domain_are_inferred"),
    "prp-eqp1": ("test_reasoner", "test_symmetric_and_equivalent_properties"),
    "prp-eqp2": ("test_reasoner", "test_symmetric_and_equivalent_properties"),
    "prp-inv1": ("test_reasoner", "test_subproperty_and_domain_are_inferred"),
    "prp-inv2": ("test_reasoner", "test_removing_the_support_withdraws_the_inference"),
    "cax-sco": ("test_reasoner", "test_superclasses_are_inferred"),
    "cax-eqc1": ("test_reasoner", "test_equivalent_classes_share_instances"),
    "cax-eqc2": ("test_reasoner", "test_equivalent_classes_share_instances"),
    "cax-dw": ("test_reasoner", "test_disjoint_classes_are_reported"),
    "scm-sco": ("test_runtime_tbox", "test_scm_sco_a_chain_of_told_subclasses_is_closed"),
    "scm-eqc1": (
        "test_runtime_tbox",
        "test_scm_eqc1_equivalent_classes_are_subclasses_of_each_other",
    ),
    "scm-spo": ("test_runtime_tbox", "test_scm_spo_a_chain_of_told_subproperties_is_closed"),
    "scm-eqp1": (
        "test_runtime_tbox",
        "test_scm_eqp1_equivalent_properties_are_subproperties_of_each_other",
    ),
    "scm-dom1": ("test_runtime_tbox", "test_scm_dom1_a_domain_extends_to_its_superclasses"),
    "scm-dom2": ("test_runtime_tbox", "test_scm_dom2_a_subproperty_inherits_the_domain"),
    "scm-rng1": ("test_runtime_tbox", "test_scm_rng1_a_range_extends_to_its_superclasses"),
    "scm-rng2": ("test_runtime_tbox", "test_scm_rng2_a_subproperty_inherits_the_range"),
    "scm-dp": ("test_owl_rules", "test_scm_op_and_scm_dp_a_property_is_its_own_subproperty"),
    "scm-op": ("test_owl_rules", "test_scm_op_and_scm_dp_a_property_is_its_own_subproperty"),
    "cls-thing": ("test_owl_rules", "test_cls_thing_and_cls_nothing1_are_axiomatic"),
    "cls-nothing1": ("test_owl_rules", "test_cls_thing_and_cls_nothing1_are_axiomatic"),
}


def _test_names(module: str) -> set[str]:
    tree = ast.parse((Path(__file__).parent / f"{module}.py").read_text())
    return {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}


def test_every_rule_of_the_registry_has_a_contract_test() -> None:
    here = _test_names("test_owl_rules")
    missing = []
    for rule in RULES:
        if rule in _ELSEWHERE:
            module, name = _ELSEWHERE[rule]
            if name not in _test_names(module):
                missing.append(f"{rule}: {module}.{name}")
        elif not any(n.startswith("test_" + rule.replace("-", "_") + "_") for n in here):
            missing.append(rule)
    assert not missing
