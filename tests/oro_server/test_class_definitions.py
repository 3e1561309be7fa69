"""Class definitions in the style of ORO's common-sense ontology (``oro.owl``) classify individuals.

``oro.owl`` defines classes as intersections with ``hasValue`` and ``someValuesFrom``
restrictions, and enumerations (``oneOf``), in RDF/XML collections. The definitions below are
written the way ``oro.owl`` writes its ``Obstacle``, ``PhysicalSupport`` and ``Posture``: loaded
as an ontology file, or told to a model at run time, they classify what the model is told, on
both reasoners, through the knowledge base's public API, and a definition's removal withdraws
what it classified.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from oro_server.clock import FakeClock
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.reasoner import IncrementalReasoner, RecomputingReasoner
from oro_server.settings import CoreSettings

DEFINITIONS = """<?xml version="1.0"?>
<rdf:RDF xmlns="http://kb.openrobots.org#"
     xml:base="http://kb.openrobots.org"
     xmlns:owl="http://www.w3.org/2002/07/owl#"
     xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
     xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">
    <owl:Ontology rdf:about="http://kb.openrobots.org/definitions"/>
    <owl:Class rdf:about="http://kb.openrobots.org#Obstacle">
        <owl:equivalentClass>
            <owl:Class>
                <owl:intersectionOf rdf:parseType="Collection">
                    <rdf:Description rdf:about="http://kb.openrobots.org#PhysicalObject"/>
                    <owl:Restriction>
                        <owl:onProperty rdf:resource="http://kb.openrobots.org#isTraversable"/>
                        <owl:hasValue rdf:datatype="http://www.w3.org/2001/XMLSchema#boolean"
                            >false</owl:hasValue>
                    </owl:Restriction>
                </owl:intersectionOf>
            </owl:Class>
        </owl:equivalentClass>
    </owl:Class>
    <owl:Class rdf:about="http://kb.openrobots.org#LookedAtThing">
        <owl:equivalentClass>
            <owl:Restriction>
                <owl:onProperty rdf:resource="http://kb.openrobots.org#isFocusOf"/>
                <owl:someValuesFrom rdf:resource="http://kb.openrobots.org#Agent"/>
            </owl:Restriction>
        </owl:equivalentClass>
    </owl:Class>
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


@pytest.fixture(params=["incremental", "recomputing"])
def kb(request: pytest.FixtureRequest, clock: FakeClock, tmp_path: Path) -> Iterator[KnowledgeBase]:
    """The common-sense ontology and the definitions, loaded, on each reasoner."""
    path = tmp_path / "definitions.owl"
    path.write_text(DEFINITIONS)
    factory = IncrementalReasoner if request.param == "incremental" else RecomputingReasoner
    settings = CoreSettings(ontology_files=(path,))
    with KnowledgeBase(settings, clock=clock, reasoner=factory) as knowledge:
        yield knowledge


@pytest.fixture(params=["incremental", "recomputing"])
def plain_kb(request: pytest.FixtureRequest, clock: FakeClock) -> Iterator[KnowledgeBase]:
    factory = IncrementalReasoner if request.param == "incremental" else RecomputingReasoner
    with KnowledgeBase(CoreSettings(), clock=clock, reasoner=factory) as knowledge:
        yield knowledge


def classes(kb: KnowledgeBase, individual: str) -> set[str]:
    return {short_name(row["c"]) for row in kb.find([f"{individual} rdf:type ?c"])}


def test_a_has_value_definition_classifies_an_individual(kb: KnowledgeBase) -> None:
    kb.add(["WALL rdf:type Table", "WALL isTraversable false"])

    assert "Obstacle" in classes(kb, "WALL")
    assert kb.check(["WALL rdf:type Obstacle"])

    kb.add(["DOOR rdf:type PhysicalObject", "DOOR isTraversable true"])
    assert "Obstacle" not in classes(kb, "DOOR")

    kb.remove(["WALL isTraversable false"])
    assert "Obstacle" not in classes(kb, "WALL")


def test_the_defined_class_gives_its_definitions_facts(kb: KnowledgeBase) -> None:
    kb.add(["ROCK rdf:type Obstacle"])  # cls-int2 and cls-hv1

    assert kb.check(["ROCK rdf:type PhysicalObject", "ROCK isTraversable false"])


def test_a_some_values_from_definition_classifies_an_individual(kb: KnowledgeBase) -> None:
    kb.add(["CUP isFocusOf BOB"])
    assert "LookedAtThing" not in classes(kb, "CUP")

    kb.add(["BOB rdf:type Human"])  # a Human is an Agent (common-sense ontology)
    assert "LookedAtThing" in classes(kb, "CUP")

    kb.remove(["BOB rdf:type Human"])
    assert "LookedAtThing" not in classes(kb, "CUP")


def test_an_enumeration_types_its_members_in_every_model(kb: KnowledgeBase) -> None:
    assert kb.check(["sitting rdf:type Posture", "standing rdf:type Posture"])
    kb.create_model("BOB")
    assert kb.check(["sitting rdf:type Posture"], model="BOB")
    assert kb.find(["?p rdf:type Posture"], model="BOB")


def test_definitions_told_at_run_time_classify_and_go_with_their_axioms(
    plain_kb: KnowledgeBase,
) -> None:
    kb = plain_kb
    kb.add(["WALL rdf:type Table", "WALL isTraversable false"])
    definition = [
        "Obstacle owl:equivalentClass _:i",
        "_:i owl:intersectionOf _:l1",
        "_:l1 rdf:first PhysicalObject",
        "_:l1 rdf:rest _:l2",
        "_:l2 rdf:first _:r",
        "_:l2 rdf:rest rdf:nil",
        "_:r owl:onProperty isTraversable",
        "_:r owl:hasValue false",
    ]
    kb.add(definition)
    assert "Obstacle" in classes(kb, "WALL")

    kb.remove(["_:r owl:hasValue false"])
    assert "Obstacle" not in classes(kb, "WALL")
