"""Planning a change (pure functions): wildcard removals, updates, and the agents to model."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from oro_server.changes import Plan, matching_asserted, new_agents, plan_change
from oro_server.grammar import parse_pattern, parse_statement
from oro_server.namespaces import V, oro
from oro_server.ontology import load_ontology
from oro_server.reasoner import IncrementalReasoner
from oro_server.tbox import CompiledTBox
from oro_server.types import Triple

TBOX = CompiledTBox.compile(load_ontology([]).triples)


def T(statement: str) -> Triple:
    return parse_statement(statement)


def model(*statements: str) -> IncrementalReasoner:
    """A model holding the statements and their closure under the common-sense ontology."""
    return IncrementalReasoner(TBOX, [T(s) for s in statements])


def plan(
    reasoner: IncrementalReasoner,
    add: Sequence[str] = (),
    remove: Sequence[str] = (),
    update: Sequence[str] = (),
) -> Plan:
    return plan_change(
        reasoner.facts,
        reasoner.asserted,
        reasoner.tbox,
        [T(s) for s in add],
        [parse_pattern(p) for p in remove],
        [T(s) for s in update],
    )


# --- matching_asserted --------------------------------------------------------------------------


def test_a_wildcard_matches_only_asserted_statements() -> None:
    r = model("W_BOX isOn TABLE", "B_BOX isIn TABLE")

    found = matching_asserted(r.facts, r.asserted, parse_pattern("?x ?p TABLE"))

    assert set(found) == {T("W_BOX isOn TABLE"), T("B_BOX isIn TABLE")}
    assert T("W_BOX isAt TABLE") in r.facts  # inferred, so not matched


def test_a_star_matches_anything_asserted() -> None:
    r = model("W_BOX isOn TABLE", "B_BOX isOn TABLE", "B_BOX isOn SHELF")

    found = matching_asserted(r.facts, r.asserted, parse_pattern("* isOn TABLE"))

    assert set(found) == {T("W_BOX isOn TABLE"), T("B_BOX isOn TABLE")}


def test_a_repeated_variable_binds_one_term() -> None:
    r = model("W_BOX isNextTo W_BOX", "W_BOX isNextTo B_BOX")

    found = matching_asserted(r.facts, r.asserted, parse_pattern("?x isNextTo ?x"))

    assert found == [T("W_BOX isNextTo W_BOX")]


def test_a_ground_pattern_matches_itself_when_asserted() -> None:
    r = model("W_BOX isOn TABLE")

    assert matching_asserted(r.facts, r.asserted, parse_pattern("W_BOX isOn TABLE")) == [
        T("W_BOX isOn TABLE")
    ]
    assert matching_asserted(r.facts, r.asserted, parse_pattern("W_BOX isAt TABLE")) == []


# --- plan_change --------------------------------------------------------------------------------


def test_removal_with_wildcards_plans_every_asserted_match() -> None:
    r = model("B_BOX rdf:type Box", 'B_BOX hasColor "black"', "W_BOX isNextTo B_BOX")

    p = plan(r, remove=["B_BOX ?p ?o"])

    assert p.remove == {T("B_BOX rdf:type Box"), T('B_BOX hasColor "black"')}
    assert p.add == set()


def test_update_of_a_functional_property_replaces_the_asserted_value() -> None:
    r = model("B_BOX hasKnownLocation false")

    p = plan(r, update=["B_BOX hasKnownLocation true"])

    assert p.add == {T("B_BOX hasKnownLocation true")}
    assert p.remove == {T("B_BOX hasKnownLocation false")}


def test_update_of_a_functional_property_removes_every_old_value() -> None:
    r = model("B_BOX hasKnownLocation false", "B_BOX hasKnownLocation true")

    p = plan(r, update=["B_BOX hasKnownLocation false"])

    assert p.add == {T("B_BOX hasKnownLocation false")}
    assert p.remove == {T("B_BOX hasKnownLocation true")}


def test_update_of_a_value_asserted_on_an_alias_replaces_it() -> None:
    r = model("myself owl:sameAs ROBOT", "myself hasKnownLocation true")

    p = plan(r, update=["ROBOT hasKnownLocation false"])

    assert p.remove == {T("myself hasKnownLocation true")}
    assert p.add == {T("ROBOT hasKnownLocation false")}


def test_update_of_a_property_that_is_not_functional_only_adds() -> None:
    r = model('B_BOX hasColor "black"')

    p = plan(r, update=['B_BOX hasColor "dark"'])

    assert p.add == {T('B_BOX hasColor "dark"')}
    assert p.remove == set()


def test_update_with_the_current_value_removes_nothing() -> None:
    r = model("B_BOX hasKnownLocation true")

    p = plan(r, update=["B_BOX hasKnownLocation true"])

    assert p.add == {T("B_BOX hasKnownLocation true")}
    assert p.remove == set()


def test_update_of_another_subject_leaves_this_one() -> None:
    r = model("B_BOX hasKnownLocation false", "W_BOX hasKnownLocation false")

    p = plan(r, update=["W_BOX hasKnownLocation true"])

    assert p.remove == {T("W_BOX hasKnownLocation false")}


def test_what_is_added_is_never_also_removed() -> None:
    r = model("W_BOX isOn TABLE", "B_BOX isOn TABLE")

    p = plan(r, remove=["* isOn TABLE"], add=["W_BOX isOn TABLE"])

    assert p.remove == {T("B_BOX isOn TABLE")}
    assert p.add == {T("W_BOX isOn TABLE")}


def test_a_plan_does_not_touch_the_model() -> None:
    r = model("W_BOX isOn TABLE")
    before = set(r.facts)

    plan(r, remove=["* ?p ?o"], add=["B_BOX isOn TABLE"], update=["W_BOX hasKnownLocation true"])

    assert set(r.facts) == before


# --- new_agents ---------------------------------------------------------------------------------


def agent(name: str) -> Triple:
    return (oro(name), V.type, V.Agent)


def test_each_new_agent_gets_a_model_in_a_stable_order() -> None:
    added = {agent("PATRICK"), agent("BOB"), T("PATRICK rdf:type Human"), agent("ANNA")}

    assert new_agents(added, "ROBOT", {"myself"}) == ["ANNA", "BOB", "PATRICK"]


def test_only_instances_of_agent_count() -> None:
    added = [T("PATRICK rdf:type Human"), T("TABLE rdf:type Table"), T("BOB sees W_BOX")]

    assert new_agents(added, "ROBOT", {"myself"}) == []


@pytest.mark.parametrize("existing", [{"myself", "PATRICK"}, {"PATRICK"}])
def test_known_agents_and_the_robot_get_no_new_model(existing: set[str]) -> None:
    added = [agent("ROBOT"), agent("myself"), (V.myself, V.type, V.Agent), agent("PATRICK")]

    assert new_agents(added, "ROBOT", existing) == []


def test_an_agent_mentioned_twice_is_listed_once() -> None:
    assert new_agents([agent("BOB"), agent("BOB")], "ROBOT", set()) == ["BOB"]


def test_another_robot_id_is_an_agent_like_any_other() -> None:
    assert new_agents([agent("ROBOT"), agent("PR2")], "PR2", set()) == ["ROBOT"]


def test_an_agent_outside_the_default_namespace_is_named_by_its_iri() -> None:
    added = [T("<http://example.org/bob> rdf:type Agent")]

    assert new_agents(added, "ROBOT", set()) == ["<http://example.org/bob>"]
