"""Facts as values: each geometry predicate is a property of the ontology, of the kind its
facts need; a fact's text is the statement a user reads, and reads back as the same fact."""

from __future__ import annotations

from pathlib import Path

import pyoxigraph as ox
import pytest

from contracts.facts import (
    GEOMETRY_PREDICATES,
    LITERAL_PREDICATES,
    Fact,
    ModelFact,
    Predicate,
    SceneStatement,
    fact_text,
    parse_fact,
)

ONTOLOGIES = Path(__file__).resolve().parents[2] / "ontologies"
ORO = "http://kb.openrobots.org#"
OWL = "http://www.w3.org/2002/07/owl#"
RDF_TYPE = ox.NamedNode("http://www.w3.org/1999/02/22-rdf-syntax-ns#type")
OBJECT_PROPERTY = ox.NamedNode(OWL + "ObjectProperty")
DATATYPE_PROPERTY = ox.NamedNode(OWL + "DatatypeProperty")


def declared_kinds() -> dict[str, set[ox.NamedNode]]:
    """Every ``oro:`` name of the shipped ontologies, with the property kinds it is declared."""
    kinds: dict[str, set[ox.NamedNode]] = {}
    files = sorted(ONTOLOGIES.glob("*.ttl"))
    assert files, f"no ontology in {ONTOLOGIES}"
    for path in files:
        for triple in ox.parse(path=str(path), format=ox.RdfFormat.TURTLE):
            s, p, o = triple.subject, triple.predicate, triple.object
            oro_name = isinstance(s, ox.NamedNode) and s.value.startswith(ORO)
            if oro_name and p == RDF_TYPE and o in (OBJECT_PROPERTY, DATATYPE_PROPERTY):
                assert isinstance(s, ox.NamedNode) and isinstance(o, ox.NamedNode)
                kinds.setdefault(s.value[len(ORO) :], set()).add(o)
    return kinds


@pytest.mark.parametrize("predicate", list(Predicate), ids=lambda p: p.value)
def test_every_geometry_predicate_is_a_property_of_the_kind_its_facts_need(
    predicate: Predicate,
) -> None:
    kinds = declared_kinds()
    assert predicate.value in kinds, f"oro:{predicate.value} is not declared as a property"
    expected = DATATYPE_PROPERTY if predicate in LITERAL_PREDICATES else OBJECT_PROPERTY
    assert kinds[predicate.value] == {expected}


def test_the_geometry_predicates_are_the_enums_members() -> None:
    assert frozenset(Predicate) == GEOMETRY_PREDICATES
    assert len({p.value for p in Predicate}) == len(Predicate)


def test_a_fact_is_written_as_the_statement_a_user_reads() -> None:
    assert fact_text(("W_BOX", Predicate.IS_ON, "TABLE")) == "W_BOX isOn TABLE"
    assert fact_text(("B_BOX", Predicate.HAS_KNOWN_LOCATION, "false")) == (
        "B_BOX hasKnownLocation false"
    )
    assert fact_text(SceneStatement('W_BOX hasColor "light grey"')) == (
        'W_BOX hasColor "light grey"'
    )


def test_a_facts_text_reads_back_as_the_same_fact() -> None:
    facts: list[Fact] = [
        ("W_BOX", Predicate.IS_ON, "TABLE"),
        ("W_BOX", Predicate.IS_MOVING, "true"),
        ("PATRICK", Predicate.LOOKS_AT, "W_BOX"),
    ]
    for fact in facts:
        parsed = parse_fact(fact_text(fact))
        assert parsed == fact
        assert parsed is not None and parsed[1] is fact[1]


@pytest.mark.parametrize(
    "text",
    ["W_BOX hasColor white", "W_BOX rdf:type Box", 'W_BOX isOn "a table"', "W_BOX isOn", ""],
)
def test_other_statements_are_no_geometry_fact(text: str) -> None:
    assert parse_fact(text) is None


def test_facts_are_equal_and_hash_as_values() -> None:
    a = ("W_BOX", Predicate.IS_ON, "TABLE")
    b = ("W_BOX", Predicate("isOn"), "TAB" + "LE")
    assert a == b and hash(a) == hash(b) and b in {a}
    held: set[ModelFact] = {a}
    assert SceneStatement("W_BOX isOn TABLE") not in held  # a scene's text is not a fact
