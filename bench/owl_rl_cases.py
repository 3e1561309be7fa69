"""OWL 2 RL conformance cases of this project's own, one or more per rule of the profile's
rule tables (OWL 2 Profiles, section 4.3, tables 4 to 9), in the statement syntax.

These are **ours**, written from the rule tables, not the W3C OWL 2 test cases (see
:mod:`bench.owl_conformance` for why those are not vendored here). Each case is one rule's
premise and its conclusion (an entailment: statements that must then hold), or a premise the
rule finds inconsistent, or a premise that must stay consistent (the datatype rules' value
spaces: one value in two spellings is no clash). Names are in the default namespace; ``_:``
blank nodes build the restrictions and lists.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

Kind = Literal["entailment", "inconsistency", "consistency"]


@dataclass(frozen=True, slots=True)
class Case:
    rule: str
    family: str
    kind: Kind
    premise: tuple[str, ...]
    #: for an entailment: what must hold
    conclusion: tuple[str, ...] = ()


def _e(rule: str, family: str, premise: list[str], conclusion: list[str]) -> Case:
    return Case(rule, family, "entailment", tuple(premise), tuple(conclusion))


def _i(rule: str, family: str, premise: list[str]) -> Case:
    return Case(rule, family, "inconsistency", tuple(premise))


def _c(rule: str, family: str, premise: list[str]) -> Case:
    return Case(rule, family, "consistency", tuple(premise))


def _list(name: str, *items: str) -> list[str]:
    """An RDF list ``_:name0 .. _:nameN`` of the items."""
    out = []
    for i, item in enumerate(items):
        rest = f"_:{name}{i + 1}" if i + 1 < len(items) else "rdf:nil"
        out += [f"_:{name}{i} rdf:first {item}", f"_:{name}{i} rdf:rest {rest}"]
    return out


EQ: Final = "equality"
PRP: Final = "properties"
CLS: Final = "classes"
CAX: Final = "class axioms"
SCM: Final = "schema"
DT: Final = "datatypes"

CASES: Final[tuple[Case, ...]] = (
    # --- table 4: equality ----------------------------------------------------------------------
    _e("eq-sym", EQ, ["a owl:sameAs b"], ["b owl:sameAs a"]),
    _e("eq-trans", EQ, ["a owl:sameAs b", "b owl:sameAs c"], ["a owl:sameAs c"]),
    _e("eq-rep-s", EQ, ["a owl:sameAs b", "a p1 c"], ["b p1 c"]),
    _e("eq-rep-p", EQ, ["p1 owl:sameAs p2", "a p1 c"], ["a p2 c"]),
    _e("eq-rep-o", EQ, ["a owl:sameAs b", "c p1 a"], ["c p1 b"]),
    _i("eq-diff1", EQ, ["a owl:sameAs b", "a owl:differentFrom b"]),
    _i(
        "eq-diff2",
        EQ,
        [
            "_:x rdf:type owl:AllDifferent",
            "_:x owl:members _:m0",
            *_list("m", "a", "b"),
            "a owl:sameAs b",
        ],
    ),
    _i(
        "eq-diff3",
        EQ,
        [
            "_:x rdf:type owl:AllDifferent",
            "_:x owl:distinctMembers _:m0",
            *_list("m", "a", "b"),
            "a owl:sameAs b",
        ],
    ),
    # --- table 5: properties -------------------------------------------------------------------
    _e("prp-dom", PRP, ["p1 rdfs:domain C1", "a p1 b"], ["a rdf:type C1"]),
    _e("prp-rng", PRP, ["p1 rdfs:range C1", "a p1 b"], ["b rdf:type C1"]),
    _e(
        "prp-fp",
        PRP,
        ["p1 rdf:type owl:FunctionalProperty", "a p1 b", "a p1 c"],
        ["b owl:sameAs c"],
    ),
    _e(
        "prp-ifp",
        PRP,
        ["p1 rdf:type owl:InverseFunctionalProperty", "a p1 c", "b p1 c"],
        ["a owl:sameAs b"],
    ),
    _i("prp-irp", PRP, ["p1 rdf:type owl:IrreflexiveProperty", "a p1 a"]),
    _e("prp-symp", PRP, ["p1 rdf:type owl:SymmetricProperty", "a p1 b"], ["b p1 a"]),
    _i("prp-asyp", PRP, ["p1 rdf:type owl:AsymmetricProperty", "a p1 b", "b p1 a"]),
    _e("prp-trp", PRP, ["p1 rdf:type owl:TransitiveProperty", "a p1 b", "b p1 c"], ["a p1 c"]),
    _e("prp-spo1", PRP, ["p1 rdfs:subPropertyOf p2", "a p1 b"], ["a p2 b"]),
    _e(
        "prp-spo2",
        PRP,
        ["p3 owl:propertyChainAxiom _:c0", *_list("c", "p1", "p2"), "a p1 b", "b p2 c"],
        ["a p3 c"],
    ),
    _e("prp-eqp1", PRP, ["p1 owl:equivalentProperty p2", "a p1 b"], ["a p2 b"]),
    _e("prp-eqp2", PRP, ["p1 owl:equivalentProperty p2", "a p2 b"], ["a p1 b"]),
    _i("prp-pdw", PRP, ["p1 owl:propertyDisjointWith p2", "a p1 b", "a p2 b"]),
    _i(
        "prp-adp",
        PRP,
        [
            "_:x rdf:type owl:AllDisjointProperties",
            "_:x owl:members _:m0",
            *_list("m", "p1", "p2"),
            "a p1 b",
            "a p2 b",
        ],
    ),
    _e("prp-inv1", PRP, ["p1 owl:inverseOf p2", "a p1 b"], ["b p2 a"]),
    _e("prp-inv2", PRP, ["p1 owl:inverseOf p2", "a p2 b"], ["b p1 a"]),
    _e(
        "prp-key",
        PRP,
        [
            "C1 owl:hasKey _:k0",
            *_list("k", "p1"),
            "a rdf:type C1",
            "b rdf:type C1",
            "a p1 v",
            "b p1 v",
        ],
        ["a owl:sameAs b"],
    ),
    _i(
        "prp-npa1",
        PRP,
        [
            "_:x owl:sourceIndividual a",
            "_:x owl:assertionProperty p1",
            "_:x owl:targetIndividual b",
            "a p1 b",
        ],
    ),
    _i(
        "prp-npa2",
        PRP,
        [
            "_:x owl:sourceIndividual a",
            "_:x owl:assertionProperty p1",
            '_:x owl:targetValue "v"',
            'a p1 "v"',
        ],
    ),
    # --- table 6: classes ----------------------------------------------------------------------
    _i("cls-nothing2", CLS, ["a rdf:type owl:Nothing"]),
    _e(
        "cls-int1",
        CLS,
        ["C3 owl:intersectionOf _:l0", *_list("l", "C1", "C2"), "a rdf:type C1", "a rdf:type C2"],
        ["a rdf:type C3"],
    ),
    _e(
        "cls-int2",
        CLS,
        ["C3 owl:intersectionOf _:l0", *_list("l", "C1", "C2"), "a rdf:type C3"],
        ["a rdf:type C1", "a rdf:type C2"],
    ),
    _e(
        "cls-uni",
        CLS,
        ["C3 owl:unionOf _:l0", *_list("l", "C1", "C2"), "a rdf:type C2"],
        ["a rdf:type C3"],
    ),
    _i("cls-com", CLS, ["C2 owl:complementOf C1", "a rdf:type C1", "a rdf:type C2"]),
    _e(
        "cls-svf1",
        CLS,
        ["R owl:someValuesFrom C1", "R owl:onProperty p1", "a p1 b", "b rdf:type C1"],
        ["a rdf:type R"],
    ),
    _e(
        "cls-svf2",
        CLS,
        ["R owl:someValuesFrom owl:Thing", "R owl:onProperty p1", "a p1 b"],
        ["a rdf:type R"],
    ),
    _e(
        "cls-avf",
        CLS,
        ["R owl:allValuesFrom C1", "R owl:onProperty p1", "a rdf:type R", "a p1 b"],
        ["b rdf:type C1"],
    ),
    _e("cls-hv1", CLS, ["R owl:hasValue v", "R owl:onProperty p1", "a rdf:type R"], ["a p1 v"]),
    _e("cls-hv2", CLS, ["R owl:hasValue v", "R owl:onProperty p1", "a p1 v"], ["a rdf:type R"]),
    _i(
        "cls-maxc1",
        CLS,
        [
            'R owl:maxCardinality "0"^^xsd:nonNegativeInteger',
            "R owl:onProperty p1",
            "a rdf:type R",
            "a p1 b",
        ],
    ),
    _e(
        "cls-maxc2",
        CLS,
        [
            'R owl:maxCardinality "1"^^xsd:nonNegativeInteger',
            "R owl:onProperty p1",
            "a rdf:type R",
            "a p1 b",
            "a p1 c",
        ],
        ["b owl:sameAs c"],
    ),
    _i(
        "cls-maxqc1",
        CLS,
        [
            'R owl:maxQualifiedCardinality "0"^^xsd:nonNegativeInteger',
            "R owl:onProperty p1",
            "R owl:onClass C1",
            "a rdf:type R",
            "a p1 b",
            "b rdf:type C1",
        ],
    ),
    _i(
        "cls-maxqc2",
        CLS,
        [
            'R owl:maxQualifiedCardinality "0"^^xsd:nonNegativeInteger',
            "R owl:onProperty p1",
            "R owl:onClass owl:Thing",
            "a rdf:type R",
            "a p1 b",
        ],
    ),
    _e(
        "cls-maxqc3",
        CLS,
        [
            'R owl:maxQualifiedCardinality "1"^^xsd:nonNegativeInteger',
            "R owl:onProperty p1",
            "R owl:onClass C1",
            "a rdf:type R",
            "a p1 b",
            "b rdf:type C1",
            "a p1 c",
            "c rdf:type C1",
        ],
        ["b owl:sameAs c"],
    ),
    _e(
        "cls-maxqc4",
        CLS,
        [
            'R owl:maxQualifiedCardinality "1"^^xsd:nonNegativeInteger',
            "R owl:onProperty p1",
            "R owl:onClass owl:Thing",
            "a rdf:type R",
            "a p1 b",
            "a p1 c",
        ],
        ["b owl:sameAs c"],
    ),
    _e("cls-oo", CLS, ["C1 owl:oneOf _:l0", *_list("l", "a", "b")], ["a rdf:type C1"]),
    # --- table 7: class axioms -----------------------------------------------------------------
    _e("cax-sco", CAX, ["C1 rdfs:subClassOf C2", "a rdf:type C1"], ["a rdf:type C2"]),
    _e("cax-eqc1", CAX, ["C1 owl:equivalentClass C2", "a rdf:type C1"], ["a rdf:type C2"]),
    _e("cax-eqc2", CAX, ["C1 owl:equivalentClass C2", "a rdf:type C2"], ["a rdf:type C1"]),
    _i("cax-dw", CAX, ["C1 owl:disjointWith C2", "a rdf:type C1", "a rdf:type C2"]),
    _i(
        "cax-adc",
        CAX,
        [
            "_:x rdf:type owl:AllDisjointClasses",
            "_:x owl:members _:m0",
            *_list("m", "C1", "C2"),
            "a rdf:type C1",
            "a rdf:type C2",
        ],
    ),
    # --- table 9: schema -----------------------------------------------------------------------
    _e("scm-cls", SCM, ["C1 rdf:type owl:Class"], ["C1 rdfs:subClassOf C1"]),
    _e(
        "scm-sco",
        SCM,
        ["C1 rdfs:subClassOf C2", "C2 rdfs:subClassOf C3"],
        ["C1 rdfs:subClassOf C3"],
    ),
    _e(
        "scm-eqc1",
        SCM,
        ["C1 owl:equivalentClass C2"],
        ["C1 rdfs:subClassOf C2", "C2 rdfs:subClassOf C1"],
    ),
    _e(
        "scm-eqc2",
        SCM,
        ["C1 rdfs:subClassOf C2", "C2 rdfs:subClassOf C1"],
        ["C1 owl:equivalentClass C2"],
    ),
    _e("scm-op", SCM, ["p1 rdf:type owl:ObjectProperty"], ["p1 rdfs:subPropertyOf p1"]),
    _e("scm-dp", SCM, ["p1 rdf:type owl:DatatypeProperty"], ["p1 rdfs:subPropertyOf p1"]),
    _e(
        "scm-spo",
        SCM,
        ["p1 rdfs:subPropertyOf p2", "p2 rdfs:subPropertyOf p3"],
        ["p1 rdfs:subPropertyOf p3"],
    ),
    _e(
        "scm-eqp1",
        SCM,
        ["p1 owl:equivalentProperty p2"],
        ["p1 rdfs:subPropertyOf p2", "p2 rdfs:subPropertyOf p1"],
    ),
    _e(
        "scm-eqp2",
        SCM,
        ["p1 rdfs:subPropertyOf p2", "p2 rdfs:subPropertyOf p1"],
        ["p1 owl:equivalentProperty p2"],
    ),
    _e("scm-dom1", SCM, ["p1 rdfs:domain C1", "C1 rdfs:subClassOf C2"], ["p1 rdfs:domain C2"]),
    _e("scm-dom2", SCM, ["p2 rdfs:domain C1", "p1 rdfs:subPropertyOf p2"], ["p1 rdfs:domain C1"]),
    _e("scm-rng1", SCM, ["p1 rdfs:range C1", "C1 rdfs:subClassOf C2"], ["p1 rdfs:range C2"]),
    _e("scm-rng2", SCM, ["p2 rdfs:range C1", "p1 rdfs:subPropertyOf p2"], ["p1 rdfs:range C1"]),
    _e(
        "scm-hv",
        SCM,
        [
            "R1 owl:hasValue v",
            "R1 owl:onProperty p1",
            "R2 owl:hasValue v",
            "R2 owl:onProperty p2",
            "p1 rdfs:subPropertyOf p2",
        ],
        ["R1 rdfs:subClassOf R2"],
    ),
    _e(
        "scm-svf1",
        SCM,
        [
            "R1 owl:someValuesFrom C1",
            "R1 owl:onProperty p1",
            "R2 owl:someValuesFrom C2",
            "R2 owl:onProperty p1",
            "C1 rdfs:subClassOf C2",
        ],
        ["R1 rdfs:subClassOf R2"],
    ),
    _e(
        "scm-avf1",
        SCM,
        [
            "R1 owl:allValuesFrom C1",
            "R1 owl:onProperty p1",
            "R2 owl:allValuesFrom C2",
            "R2 owl:onProperty p1",
            "C1 rdfs:subClassOf C2",
        ],
        ["R1 rdfs:subClassOf R2"],
    ),
    _e(
        "scm-int",
        SCM,
        ["C3 owl:intersectionOf _:l0", *_list("l", "C1", "C2")],
        ["C3 rdfs:subClassOf C1", "C3 rdfs:subClassOf C2"],
    ),
    _e(
        "scm-uni",
        SCM,
        ["C3 owl:unionOf _:l0", *_list("l", "C1", "C2")],
        ["C1 rdfs:subClassOf C3", "C2 rdfs:subClassOf C3"],
    ),
    # --- table 8: datatypes --------------------------------------------------------------------
    _i("dt-not-type (range)", DT, ["p1 rdfs:range xsd:nonNegativeInteger", "a p1 -1"]),
    _i("dt-not-type (range, string)", DT, ["p1 rdfs:range xsd:integer", 'a p1 "abc"']),
    _i("dt-not-type (range, float)", DT, ["p1 rdfs:range xsd:decimal", 'a p1 "1.5"^^xsd:float']),
    _i(
        "dt-not-type (range, super-property)",
        DT,
        ["p2 rdfs:range xsd:unsignedByte", "p1 rdfs:subPropertyOf p2", "a p1 300"],
    ),
    _i("dt-not-type (ill-typed)", DT, ['a p1 "abc"^^xsd:integer']),
    _i(
        "dt-diff (functional)",
        DT,
        ["p1 rdf:type owl:FunctionalProperty", "a p1 1", "a p1 2"],
    ),
    _c("dt-eq (functional)", DT, ["p1 rdf:type owl:FunctionalProperty", "a p1 1", "a p1 1.0"]),
    _c(
        "dt-eq (functional, derived type)",
        DT,
        ["p1 rdf:type owl:FunctionalProperty", 'a p1 "01"^^xsd:byte', "a p1 1"],
    ),
    _c("dt-type2 (range, decimal is integer)", DT, ["p1 rdfs:range xsd:integer", "a p1 2.0"]),
    _c("dt-type2 (range, token)", DT, ["p1 rdfs:range xsd:token", 'a p1 "a b"']),
)
