"""A model's T-box can change while it runs: the OWL 2 RL schema rules on asserted axioms.

Axioms told to a model (``add``), not loaded as an ontology, reason as the loaded ontology's do:
each schema rule below has its premise, its conclusion and its retraction, seen through the
knowledge base's public API (``add``, ``remove``, ``check``, ``find``), on both reasoners.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from oro_server.clock import FakeClock
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.reasoner import IncrementalReasoner, RecomputingReasoner
from oro_server.settings import CoreSettings


@pytest.fixture(params=["incremental", "recomputing"])
def kb(request: pytest.FixtureRequest, clock: FakeClock) -> Iterator[KnowledgeBase]:
    """A knowledge base (common-sense ontology) on each reasoner."""
    factory = IncrementalReasoner if request.param == "incremental" else RecomputingReasoner
    with KnowledgeBase(CoreSettings(), clock=clock, reasoner=factory) as knowledge:
        yield knowledge


def classes(kb: KnowledgeBase, individual: str, model: str = "myself") -> set[str]:
    return {short_name(row["c"]) for row in kb.find([f"{individual} rdf:type ?c"], model=model)}


# --- scm-sco: subClassOf is transitive ---------------------------------------------------------


def test_scm_sco_a_chain_of_told_subclasses_is_closed(kb: KnowledgeBase) -> None:
    kb.add(["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"])
    kb.add(["ball1 rdf:type Ball"])

    assert kb.check(["Ball rdfs:subClassOf Thing_made"])
    assert {short_name(r["c"]) for r in kb.find(["Ball rdfs:subClassOf ?c"])} == {
        "Toy",
        "Thing_made",
    }
    assert {"Ball", "Toy", "Thing_made"} <= classes(kb, "ball1")

    kb.remove(["Toy rdfs:subClassOf Thing_made"])

    assert not kb.check(["Ball rdfs:subClassOf Thing_made"])
    assert "Thing_made" not in classes(kb, "ball1")
    assert {"Ball", "Toy"} <= classes(kb, "ball1")


def test_scm_sco_the_subclass_stays_while_another_chain_supports_it(kb: KnowledgeBase) -> None:
    kb.add(
        [
            "Ball rdfs:subClassOf Toy",
            "Toy rdfs:subClassOf Thing_made",
            "Ball rdfs:subClassOf Sphere",
            "Sphere rdfs:subClassOf Thing_made",
            "ball1 rdf:type Ball",
        ]
    )

    kb.remove(["Toy rdfs:subClassOf Thing_made"])

    assert kb.check(["Ball rdfs:subClassOf Thing_made", "ball1 rdf:type Thing_made"])

    kb.remove(["Sphere rdfs:subClassOf Thing_made"])

    assert not kb.check(["Ball rdfs:subClassOf Thing_made"])
    assert not kb.check(["ball1 rdf:type Thing_made"])


def test_scm_sco_a_told_subclass_reaches_the_loaded_ontologys_classes(kb: KnowledgeBase) -> None:
    assert kb.check(["Box rdfs:subClassOf Container"])  # from the common-sense ontology

    kb.add(["Crate rdfs:subClassOf Box", "crate1 rdf:type Crate"])

    assert kb.check(["Crate rdfs:subClassOf Container", "crate1 rdf:type Container"])

    kb.remove(["Crate rdfs:subClassOf Box"])

    assert not kb.check(["Crate rdfs:subClassOf Container"])
    assert not kb.check(["crate1 rdf:type Container"])
    assert kb.check(["Box rdfs:subClassOf Container"])


def test_a_told_subclass_that_is_also_entailed_stays_entailed_once_removed(
    kb: KnowledgeBase,
) -> None:
    kb.add(["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"])
    kb.add(["Ball rdfs:subClassOf Thing_made"])

    kb.remove(["Ball rdfs:subClassOf Thing_made"])

    assert kb.check(["Ball rdfs:subClassOf Thing_made"])
    inferred_only = set(kb.facts(inferred=True)) - set(kb.facts(inferred=False))
    assert any(
        short_name(t[0]) == "Ball" and short_name(t[2]) == "Thing_made" for t in inferred_only
    )


def test_a_fact_change_leaves_the_models_schema_inferences_alone(kb: KnowledgeBase) -> None:
    """An equality that rewrites an entailed axiom, then goes: the axiom is still entailed."""
    kb.add(["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"])
    kb.add(["Balloon owl:sameAs Ball"])
    assert kb.check(["Balloon rdfs:subClassOf Thing_made"])

    kb.remove(["Balloon owl:sameAs Ball"])

    assert kb.check(["Ball rdfs:subClassOf Thing_made"])
    assert not kb.check(["Balloon rdfs:subClassOf Thing_made"])


# --- scm-spo: subPropertyOf is transitive -------------------------------------------------------


def test_scm_spo_a_chain_of_told_subproperties_is_closed(kb: KnowledgeBase) -> None:
    kb.add(["playsWith rdfs:subPropertyOf handles", "handles rdfs:subPropertyOf touches"])
    kb.add(["kid1 playsWith ball1"])

    assert kb.check(["playsWith rdfs:subPropertyOf touches", "kid1 touches ball1"])

    kb.remove(["handles rdfs:subPropertyOf touches"])

    assert not kb.check(["playsWith rdfs:subPropertyOf touches"])
    assert not kb.check(["kid1 touches ball1"])
    assert kb.check(["kid1 handles ball1"])


# --- scm-eqc1 / scm-eqp1: an equivalence is a subsumption both ways ----------------------------


def test_scm_eqc1_equivalent_classes_are_subclasses_of_each_other(kb: KnowledgeBase) -> None:
    kb.add(["Ball owl:equivalentClass Sphere", "ball1 rdf:type Ball", "globe1 rdf:type Sphere"])

    assert kb.check(["Ball rdfs:subClassOf Sphere", "Sphere rdfs:subClassOf Ball"])
    assert kb.check(["ball1 rdf:type Sphere", "globe1 rdf:type Ball"])

    kb.remove(["Ball owl:equivalentClass Sphere"])

    assert not kb.check(["Ball rdfs:subClassOf Sphere"])
    assert not kb.check(["Sphere rdfs:subClassOf Ball"])
    assert not kb.check(["ball1 rdf:type Sphere"])
    assert not kb.check(["globe1 rdf:type Ball"])


def test_scm_eqp1_equivalent_properties_are_subproperties_of_each_other(
    kb: KnowledgeBase,
) -> None:
    kb.add(["playsWith owl:equivalentProperty amuses", "kid1 playsWith ball1"])

    assert kb.check(
        [
            "playsWith rdfs:subPropertyOf amuses",
            "amuses rdfs:subPropertyOf playsWith",
            "kid1 amuses ball1",
        ]
    )

    kb.remove(["playsWith owl:equivalentProperty amuses"])

    assert not kb.check(["playsWith rdfs:subPropertyOf amuses"])
    assert not kb.check(["kid1 amuses ball1"])


# --- scm-dom1/2, scm-rng1/2: domains and ranges through super-classes and super-properties --------


def test_scm_dom1_a_domain_extends_to_its_superclasses(kb: KnowledgeBase) -> None:
    kb.add(["playsWith rdfs:domain Kid", "Kid rdfs:subClassOf Person_small", "kid1 playsWith b"])

    assert kb.check(["playsWith rdfs:domain Person_small", "kid1 rdf:type Person_small"])

    kb.remove(["Kid rdfs:subClassOf Person_small"])

    assert not kb.check(["playsWith rdfs:domain Person_small"])
    assert not kb.check(["kid1 rdf:type Person_small"])
    assert kb.check(["kid1 rdf:type Kid"])


def test_scm_dom2_a_subproperty_inherits_the_domain(kb: KnowledgeBase) -> None:
    kb.add(["handles rdfs:domain Kid", "playsWith rdfs:subPropertyOf handles", "kid1 playsWith b"])

    assert kb.check(["playsWith rdfs:domain Kid", "kid1 rdf:type Kid"])

    kb.remove(["playsWith rdfs:subPropertyOf handles"])

    assert not kb.check(["playsWith rdfs:domain Kid"])
    assert not kb.check(["kid1 rdf:type Kid"])


def test_scm_rng1_a_range_extends_to_its_superclasses(kb: KnowledgeBase) -> None:
    kb.add(["playsWith rdfs:range Toy", "Toy rdfs:subClassOf Thing_made", "kid1 playsWith b"])

    assert kb.check(["playsWith rdfs:range Thing_made", "b rdf:type Thing_made"])

    kb.remove(["Toy rdfs:subClassOf Thing_made"])

    assert not kb.check(["playsWith rdfs:range Thing_made"])
    assert not kb.check(["b rdf:type Thing_made"])
    assert kb.check(["b rdf:type Toy"])


def test_scm_rng2_a_subproperty_inherits_the_range(kb: KnowledgeBase) -> None:
    kb.add(["handles rdfs:range Toy", "playsWith rdfs:subPropertyOf handles", "kid1 playsWith b"])

    assert kb.check(["playsWith rdfs:range Toy", "b rdf:type Toy"])

    kb.remove(["handles rdfs:range Toy"])

    assert not kb.check(["playsWith rdfs:range Toy"])
    assert not kb.check(["b rdf:type Toy"])


# --- what is shared and what is per model ------------------------------------------------------


def test_axioms_told_to_one_model_reason_in_that_model_only(kb: KnowledgeBase) -> None:
    kb.create_model("PATRICK")
    kb.add(["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"], models="PATRICK")
    kb.add(["ball1 rdf:type Ball"], models=["myself", "PATRICK"])

    assert kb.check(
        ["Ball rdfs:subClassOf Thing_made", "ball1 rdf:type Thing_made"], model="PATRICK"
    )
    assert not kb.check(["Ball rdfs:subClassOf Thing_made"])
    assert classes(kb, "ball1") == {"Ball"}


def test_the_models_schema_inferences_are_in_its_inferred_facts_and_the_store(
    kb: KnowledgeBase,
) -> None:
    kb.add(["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"])

    assert kb.check(["Ball rdfs:subClassOf Thing_made"], use_store=True)
    stored = kb.find(["Ball rdfs:subClassOf ?c"], use_store=True)
    assert {short_name(r["c"]) for r in stored} == {"Toy", "Thing_made"}

    kb.remove(["Ball rdfs:subClassOf Toy"])

    assert not kb.check(["Ball rdfs:subClassOf Thing_made"], use_store=True)


def test_a_past_state_re_derives_the_schema_inferences_it_had(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["Ball rdfs:subClassOf Toy", "Toy rdfs:subClassOf Thing_made"])
    told = clock.now()
    clock.advance(10)
    kb.remove(["Toy rdfs:subClassOf Thing_made"])

    _, inferred_then = kb.facts_at(told)
    _, inferred_now = kb.facts_at(clock.now())

    entailed = {(short_name(s), short_name(o)) for s, _, o in inferred_then}
    assert ("Ball", "Thing_made") in entailed
    assert ("Ball", "Thing_made") not in {
        (short_name(s), short_name(o)) for s, _, o in inferred_now
    }
    assert {short_name(r["c"]) for r in kb.find_at(told, ["Ball rdfs:subClassOf ?c"])} == {
        "Toy",
        "Thing_made",
    }
