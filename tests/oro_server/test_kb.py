"""The knowledge base as a robot uses it: the paper's scene, step by step, in every agent's model.

The scene of "When the robot puts itself in your shoes": the robot, two humans (PATRICK, BOB), a
table, a grey box, a pink trashbin, a white box and a black box. After each step the tests look
at what the robot believes (``myself``) and at what it believes PATRICK believes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import pytest

from contracts.enums import LookupKind
from contracts.errors import OroError
from oro_server.clock import FakeClock
from oro_server.exceptions import (
    FilterError,
    IllTypedLiteral,
    InconsistentChange,
    InvalidArgument,
    InvalidModelName,
    InvalidStatement,
    ParseError,
    UnknownModel,
    UnknownPrefix,
    UnknownTerm,
)
from oro_server.grammar import parse_statement
from oro_server.kb import KnowledgeBase
from oro_server.models import MODEL_NAME_RULE
from oro_server.namespaces import oro, python_value, short_name
from oro_server.rdflib_store import RdflibStore
from oro_server.settings import CoreSettings
from oro_server.types import Edit, Term, Triple

SCENE = [
    "ROBOT rdf:type Robot",
    "PATRICK rdf:type Human",
    "BOB rdf:type Human",
    "TABLE rdf:type Table",
    "GREY_BOX rdf:type Box",
    "PINK_TRASHBIN rdf:type Trashbin",
    "W_BOX rdf:type Box",
    'W_BOX hasColor "white"',
    "B_BOX rdf:type Box",
    'B_BOX hasColor "black"',
]


def T(statement: str) -> Triple:
    """A statement in ORO's short syntax, as a triple."""
    return parse_statement(statement)


def facts(kb: KnowledgeBase, model: str = "myself", *, inferred: bool = True) -> set[Triple]:
    return set(kb.facts(model=model, inferred=inferred))


def values(rows: Sequence[dict[str, Term]], var: str) -> set[str | int | float | bool]:
    """The values one variable takes in a find's solutions, written short."""
    return {python_value(row[var]) for row in rows}


def snapshot(kb: KnowledgeBase) -> tuple[list[str], dict[str, set[Triple]], int]:
    """Everything a failed change must leave as it was: the models, their facts, the revision."""
    models = kb.models()
    return models, {m: facts(kb, m) for m in models}, kb.revise().number


def names(terms: Sequence[Term]) -> list[str]:
    return [short_name(t) for t in terms]


@pytest.fixture
def scene(kb: KnowledgeBase) -> KnowledgeBase:
    kb.add(SCENE)
    return kb


@pytest.fixture(params=["oxigraph", "rdflib"])
def any_kb(request: pytest.FixtureRequest, clock: FakeClock) -> Iterator[KnowledgeBase]:
    """A knowledge base on each store: the default (pyoxigraph) one and the rdflib one."""
    store = RdflibStore() if request.param == "rdflib" else None
    with KnowledgeBase(CoreSettings(), clock=clock, store=store) as knowledge:
        yield knowledge


# --- inference, seen through find and check ---------------------------------------------------


def test_putting_a_box_on_the_table_makes_it_at_the_table_and_the_table_under_it(
    any_kb: KnowledgeBase,
) -> None:
    kb = any_kb
    kb.add(SCENE)
    kb.add(["W_BOX isOn TABLE"])

    assert kb.check(["W_BOX isAt TABLE"])
    assert kb.check(["TABLE isUnder W_BOX"])
    assert values(kb.find(["?x isAt TABLE"]), "x") == {"W_BOX"}
    assert values(kb.find(["TABLE isUnder ?x"]), "x") == {"W_BOX"}
    # inferred, not asserted
    assert T("W_BOX isAt TABLE") in facts(kb)
    assert T("W_BOX isAt TABLE") not in facts(kb, inferred=False)


def test_a_box_is_a_container(any_kb: KnowledgeBase) -> None:
    kb = any_kb
    kb.add(["W_BOX rdf:type Box"])

    assert kb.check(["W_BOX rdf:type Container"])
    assert kb.check(["W_BOX rdf:type PhysicalObject"])
    assert values(kb.find(["?x rdf:type Container"]), "x") == {"W_BOX"}
    assert not kb.check(["W_BOX rdf:type Furniture"])


def test_being_next_to_goes_both_ways(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isNextTo B_BOX"])

    assert kb.check(["B_BOX isNextTo W_BOX"])
    assert values(kb.find(["?x isNextTo W_BOX"]), "x") == {"B_BOX"}


def test_what_an_agent_sees_is_visible_by_it_and_back(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK sees W_BOX", "B_BOX isVisibleBy BOB"])

    assert kb.check(["W_BOX isVisibleBy PATRICK"])
    assert kb.check(["BOB sees B_BOX"])
    # sees has the domain Agent: whoever sees is an agent
    assert kb.check(["PATRICK rdf:type Agent", "BOB rdf:type Agent"])


def test_removing_is_on_withdraws_the_inferred_is_at(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE"])
    kb.remove(["W_BOX isOn TABLE"])

    assert not kb.check(["W_BOX isOn TABLE"])
    assert not kb.check(["W_BOX isAt TABLE"])
    assert not kb.check(["TABLE isUnder W_BOX"])
    assert kb.find(["?x isAt TABLE"]) == []


def test_an_inference_stays_while_another_support_remains(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE", "W_BOX isIn TABLE"])  # both say: W_BOX isAt TABLE
    kb.remove(["W_BOX isOn TABLE"])

    assert kb.check(["W_BOX isAt TABLE"])
    assert not kb.check(["TABLE isUnder W_BOX"])

    kb.remove(["W_BOX isIn TABLE"])
    assert not kb.check(["W_BOX isAt TABLE"])


def test_a_class_asserted_and_inferred_stays_when_the_subclass_goes(kb: KnowledgeBase) -> None:
    kb.add(["B_BOX rdf:type Box", "B_BOX rdf:type Container"])
    kb.remove(["B_BOX rdf:type Box"])

    assert kb.check(["B_BOX rdf:type Container"])
    assert not kb.check(["B_BOX rdf:type Box"])


def test_removing_what_is_only_inferred_changes_nothing(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE"])
    before = snapshot(kb)

    revision = kb.remove(["W_BOX isAt TABLE"])

    assert revision.changes == ()
    assert snapshot(kb) == before
    assert kb.check(["W_BOX isAt TABLE"])


def test_an_assertion_that_is_also_inferred_stays_inferred_once_removed(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE", "W_BOX isAt TABLE"])
    kb.remove(["W_BOX isAt TABLE"])

    assert kb.check(["W_BOX isAt TABLE"])
    assert T("W_BOX isAt TABLE") not in facts(kb, inferred=False)


def test_what_is_said_of_the_robot_id_holds_of_myself(kb: KnowledgeBase) -> None:
    kb.add(["ROBOT sees B_BOX"])

    assert kb.check(["myself sees B_BOX"])
    assert kb.check(["B_BOX isVisibleBy myself"])
    assert values(kb.find(["?who sees B_BOX"]), "who") == {"ROBOT", "myself"}


def test_a_revision_tells_what_was_asserted_and_what_was_inferred(kb: KnowledgeBase) -> None:
    revision = kb.add(["W_BOX isOn TABLE"])

    change = revision.change_for("myself")
    assert change is not None
    assert change.asserted.added == {T("W_BOX isOn TABLE")}
    assert {T("W_BOX isAt TABLE"), T("TABLE isUnder W_BOX")} <= change.inferred.added
    assert revision.number == kb.revise().number

    again = kb.add(["W_BOX isOn TABLE"])
    assert again.changes == ()
    assert again.number == revision.number


# --- agent models -------------------------------------------------------------------------------


def test_a_human_in_the_robots_model_gets_a_model_of_their_own(kb: KnowledgeBase) -> None:
    revision = kb.add(["PATRICK rdf:type Human"])

    assert revision.created_models == ("PATRICK",)
    assert kb.models() == ["myself", "PATRICK"]
    assert kb.has_model("PATRICK")


def test_the_scene_gives_each_human_a_model_but_not_the_robot(kb: KnowledgeBase) -> None:
    revision = kb.add(SCENE)

    assert revision.created_models == ("BOB", "PATRICK")
    assert kb.models() == ["myself", "BOB", "PATRICK"]
    assert not kb.has_model("TABLE")


def test_a_new_agent_model_holds_only_myself_same_as_the_agent(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human", "W_BOX isOn TABLE"])

    assert facts(kb, "PATRICK", inferred=False) == {T("myself owl:sameAs PATRICK")}
    assert facts(kb, "PATRICK") == {T("myself owl:sameAs PATRICK"), T("PATRICK owl:sameAs myself")}
    assert not kb.check(["W_BOX isOn TABLE"], model="PATRICK")


def test_every_agent_model_shares_the_ontology(scene: KnowledgeBase) -> None:
    kb = scene
    rows = kb.find(["?c rdfs:subClassOf Container"], model="PATRICK")
    assert values(rows, "c") == {"Box", "Trashbin"}
    assert kb.check(["Human rdfs:subClassOf Agent"], model="PATRICK")

    kb.add(["W_BOX rdf:type Box", "W_BOX isOn TABLE"], models="PATRICK")
    assert kb.check(["W_BOX rdf:type Container", "W_BOX isAt TABLE"], model="PATRICK")


def test_the_robot_itself_is_no_other_agent(kb: KnowledgeBase) -> None:
    revision = kb.add(["ROBOT rdf:type Robot", "myself rdf:type Robot"])

    assert revision.created_models == ()
    assert kb.models() == ["myself"]
    assert kb.check(["myself rdf:type Agent"])


def test_an_agent_known_only_by_what_it_sees_gets_a_model(kb: KnowledgeBase) -> None:
    revision = kb.add(["BOB sees W_BOX"])

    assert revision.created_models == ("BOB",)


def test_a_human_gets_one_model_however_often_mentioned(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human"])
    kb.add(["W_BOX isOn TABLE"], models="PATRICK")
    revision = kb.add(["PATRICK rdf:type Agent", "PATRICK sees W_BOX"])

    assert revision.created_models == ()
    assert kb.models() == ["myself", "PATRICK"]
    assert kb.check(["W_BOX isOn TABLE"], model="PATRICK")


def test_agents_a_human_believes_in_get_no_model(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human"])
    revision = kb.add(["BOB rdf:type Human"], models="PATRICK")

    assert revision.created_models == ()
    assert kb.models() == ["myself", "PATRICK"]


@pytest.mark.parametrize(
    ("statement", "name"),
    [
        ("<http://example.org/people/bob> rdf:type Human", "<http://example.org/people/bob>"),
        ("über rdf:type Human", "über"),
        ("_:someone rdf:type Human", "_:someone"),
        ("W_BOX rdf:type Box", None),  # not an agent: no model needed
    ],
)
def test_a_statement_making_an_agent_whose_id_cannot_name_a_model_is_refused(
    kb: KnowledgeBase, statement: str, name: str | None
) -> None:
    before = kb.revision
    if name is None:
        kb.add([statement])
        return
    with pytest.raises(InvalidModelName) as raised:
        kb.add(["PATRICK rdf:type Human", statement])

    error = raised.value
    assert error.detail["statement"] == statement
    assert error.detail["model"] == name
    assert statement in error.message and "model name" in error.message
    # nothing changed: not even the valid agent of the same change
    assert kb.revision == before
    assert kb.models() == ["myself"]
    assert not kb.check(["PATRICK rdf:type Human"])


def test_an_agent_made_by_a_propertys_domain_names_the_statement_that_made_it(
    kb: KnowledgeBase,
) -> None:
    # looksAt's domain is Agent: the statement whose subject the agent is is named
    with pytest.raises(InvalidModelName) as raised:
        kb.add(["<http://example.org/x> looksAt W_BOX"])
    assert raised.value.detail["statement"] == "<http://example.org/x> looksAt W_BOX"


def test_false_belief_patrick_still_thinks_the_box_is_on_the_table(scene: KnowledgeBase) -> None:
    kb = scene
    # both see the white box put on the table
    kb.add(["W_BOX isOn TABLE"], models=["myself", "PATRICK"])
    assert kb.check(["W_BOX isOn TABLE"])
    assert kb.check(["W_BOX isOn TABLE"], model="PATRICK")

    # PATRICK leaves; the robot sees BOB move the box to the trashbin
    kb.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isIn PINK_TRASHBIN"])

    assert values(kb.find(["W_BOX isAt ?where"]), "where") == {"PINK_TRASHBIN"}
    assert not kb.check(["W_BOX isOn TABLE"])
    assert kb.check(["W_BOX isIn PINK_TRASHBIN"])
    # what the robot believes PATRICK believes did not move
    assert values(kb.find(["W_BOX isAt ?where"], model="PATRICK"), "where") == {"TABLE"}
    assert kb.check(["W_BOX isOn TABLE", "TABLE isUnder W_BOX"], model="PATRICK")
    assert not kb.check(["W_BOX isIn PINK_TRASHBIN"], model="PATRICK")


def test_the_robot_id_is_an_alias_of_myself(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE"], models="ROBOT")

    assert kb.check(["W_BOX isOn TABLE"], model="myself")
    assert kb.check(["W_BOX isAt TABLE"], model="ROBOT")
    assert values(kb.find(["?x isOn TABLE"], model="ROBOT"), "x") == {"W_BOX"}
    assert facts(kb, "ROBOT") == facts(kb, "myself")
    assert kb.has_model("ROBOT")
    assert kb.models() == ["myself"]
    # naming the model twice, once by its alias, changes it once
    revision = kb.add(["B_BOX isOn TABLE"], models=["myself", "ROBOT"])
    assert [c.model for c in revision.changes] == ["myself"]


def test_create_model_starts_empty_and_is_idempotent(kb: KnowledgeBase) -> None:
    revision = kb.create_model("BOB")

    assert revision.created_models == ("BOB",)
    assert kb.models() == ["myself", "BOB"]
    assert facts(kb, "BOB", inferred=False) == {T("myself owl:sameAs BOB")}

    kb.add(["W_BOX isOn TABLE"], models="BOB")
    again = kb.create_model("BOB")
    assert again.created_models == ()
    assert again.number == kb.revise().number
    assert kb.check(["W_BOX isOn TABLE"], model="BOB")


def test_create_model_with_the_robot_id_is_myself(kb: KnowledgeBase) -> None:
    revision = kb.create_model("ROBOT")

    assert revision.created_models == ()
    assert kb.models() == ["myself"]


def test_delete_model_forgets_the_agents_beliefs(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX isOn TABLE"], models="PATRICK")

    kb.delete_model("PATRICK")

    assert kb.models() == ["myself", "BOB"]
    assert not kb.has_model("PATRICK")
    with pytest.raises(UnknownModel):
        kb.find(["?x isOn TABLE"], model="PATRICK")
    # the robot still knows PATRICK is a human
    assert kb.check(["PATRICK rdf:type Human"])

    kb.create_model("PATRICK")
    assert not kb.check(["W_BOX isOn TABLE"], model="PATRICK")
    assert kb.find(["?x isOn TABLE"], model="PATRICK") == []


@pytest.mark.parametrize("name", ["myself", "ROBOT"])
def test_the_robots_own_model_cannot_be_deleted(kb: KnowledgeBase, name: str) -> None:
    kb.add(["W_BOX isOn TABLE"])

    with pytest.raises(InvalidArgument):
        kb.delete_model(name)

    assert kb.models() == ["myself"]
    assert kb.check(["W_BOX isOn TABLE"])


def test_deleting_an_unknown_model_is_refused(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownModel) as raised:
        kb.delete_model("NOBODY")
    assert raised.value.model == "NOBODY"


@pytest.mark.parametrize("models", ["NOBODY", ["myself", "NOBODY"], ["NOBODY", "PATRICK"]])
def test_a_change_to_an_unknown_model_changes_nothing(
    scene: KnowledgeBase, models: str | list[str]
) -> None:
    kb = scene
    before = snapshot(kb)

    with pytest.raises(UnknownModel) as raised:
        kb.add(["W_BOX isOn TABLE"], models=models)

    assert raised.value.detail["model"] == "NOBODY"
    assert snapshot(kb) == before
    assert not kb.check(["W_BOX isOn TABLE"])


def test_queries_on_an_unknown_model_are_refused(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE"])
    queries: list[Callable[[], object]] = [
        lambda: kb.find(["?x isOn TABLE"], model="NOBODY"),
        lambda: kb.check(["W_BOX isOn TABLE"], model="NOBODY"),
        lambda: kb.check(["?x isOn TABLE"], model="NOBODY"),
        lambda: kb.facts(model="NOBODY"),
        lambda: kb.about("W_BOX", model="NOBODY"),
        lambda: kb.inconsistencies(model="NOBODY"),
    ]
    for query in queries:
        with pytest.raises(UnknownModel):
            query()


def test_a_change_needs_at_least_one_model(kb: KnowledgeBase) -> None:
    before = snapshot(kb)
    with pytest.raises(InvalidArgument):
        kb.add(["W_BOX isOn TABLE"], models=[])
    assert snapshot(kb) == before


@pytest.mark.parametrize(
    "name", ["", "all", "a/b", "two words", "x#y", "what?", "<iri>", "a" * 201]
)
def test_invalid_model_names_are_refused(kb: KnowledgeBase, name: str) -> None:
    with pytest.raises(InvalidArgument) as raised:
        kb.create_model(name)

    assert raised.value.detail["field"] == "model"
    assert kb.models() == ["myself"]


# --- several models at once --------------------------------------------------------------------


def test_one_change_to_several_models(scene: KnowledgeBase) -> None:
    kb = scene
    revision = kb.add(["W_BOX isOn TABLE"], models=["myself", "PATRICK"])

    assert {c.model for c in revision.changes} == {"myself", "PATRICK"}
    assert kb.check(["W_BOX isAt TABLE"])
    assert kb.check(["W_BOX isAt TABLE"], model="PATRICK")
    assert not kb.check(["W_BOX isAt TABLE"], model="BOB")


def test_all_reaches_every_model(scene: KnowledgeBase) -> None:
    kb = scene
    revision = kb.add(["B_BOX isOn TABLE"], models="all")

    assert {c.model for c in revision.changes} == {"myself", "PATRICK", "BOB"}
    for model in kb.models():
        assert kb.check(["TABLE isUnder B_BOX"], model=model)

    kb.remove(["B_BOX isOn TABLE"], models=["all"])
    for model in kb.models():
        assert not kb.check(["B_BOX isAt TABLE"], model=model)


def test_a_change_refused_in_one_model_changes_no_model(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["B_BOX hasKnownLocation true"], models="PATRICK")
    before = snapshot(kb)

    with pytest.raises(InconsistentChange) as raised:
        kb.add(
            ["B_BOX hasKnownLocation false", "W_BOX isOn TABLE"],
            models=["myself", "PATRICK"],
            refuse_inconsistent=True,
        )

    assert raised.value.detail["model"] == "PATRICK"
    assert snapshot(kb) == before
    assert not kb.check(["W_BOX isOn TABLE"])
    assert kb.find(["?x hasKnownLocation ?v"]) == []


# --- update -------------------------------------------------------------------------------------


def test_update_replaces_the_value_of_a_functional_property(kb: KnowledgeBase) -> None:
    kb.add(["B_BOX hasKnownLocation false"])

    kb.update(["B_BOX hasKnownLocation true"])

    assert values(kb.find(["B_BOX hasKnownLocation ?v"]), "v") == {True}
    assert kb.inconsistencies() == []


def test_update_of_the_robot_through_its_id_replaces_the_value(kb: KnowledgeBase) -> None:
    kb.add(["myself hasKnownLocation true"])

    kb.update(["ROBOT hasKnownLocation false"])

    assert values(kb.find(["myself hasKnownLocation ?v"]), "v") == {False}
    assert values(kb.find(["ROBOT hasKnownLocation ?v"]), "v") == {False}
    assert kb.inconsistencies() == []


def test_update_of_a_property_that_is_not_functional_adds_a_value(kb: KnowledgeBase) -> None:
    kb.add(['B_BOX hasColor "black"'])

    kb.update(['B_BOX hasColor "dark"'])

    assert values(kb.find(["B_BOX hasColor ?c"]), "c") == {"black", "dark"}


def test_update_of_an_unknown_value_adds_it(kb: KnowledgeBase) -> None:
    kb.update(["B_BOX hasKnownLocation true"])

    assert kb.check(["B_BOX hasKnownLocation true"])


def test_update_with_the_same_value_is_no_change(kb: KnowledgeBase) -> None:
    first = kb.add(["B_BOX hasKnownLocation true"])

    revision = kb.update(["B_BOX hasKnownLocation true"])

    assert revision.changes == ()
    assert revision.number == first.number


def test_update_in_one_model_leaves_the_others(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["B_BOX hasKnownLocation false"], models="all")

    kb.update(["B_BOX hasKnownLocation true"], models="PATRICK")

    assert kb.check(["B_BOX hasKnownLocation true"], model="PATRICK")
    assert not kb.check(["B_BOX hasKnownLocation false"], model="PATRICK")
    assert kb.check(["B_BOX hasKnownLocation false"])
    assert kb.check(["B_BOX hasKnownLocation false"], model="BOB")


# --- remove, with wildcards ---------------------------------------------------------------------


def test_removing_everything_about_a_box(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["B_BOX isOn TABLE", "W_BOX isNextTo B_BOX"])

    kb.remove(["B_BOX ?p ?o"])

    # what was asserted about B_BOX is gone, and so is what followed from it
    assert kb.find(["B_BOX rdf:type ?c"]) == []
    assert not kb.check(["B_BOX hasColor ?c"])
    assert not kb.check(["TABLE isUnder B_BOX"])
    # what was asserted of another subject stays, with its inferences
    assert kb.check(["W_BOX isNextTo B_BOX"])
    assert kb.check(["B_BOX isNextTo W_BOX"])
    assert kb.check(['W_BOX hasColor "white"'])


def test_removing_everything_on_the_table(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE", "GREY_BOX isOn PINK_TRASHBIN"])

    revision = kb.remove(["* isOn TABLE"])

    change = revision.change_for("myself")
    assert change is not None
    assert change.asserted.removed == {T("W_BOX isOn TABLE"), T("B_BOX isOn TABLE")}
    assert kb.find(["?x isAt TABLE"]) == []
    assert kb.find(["TABLE isUnder ?x"]) == []
    assert kb.check(["GREY_BOX isAt PINK_TRASHBIN"])


def test_a_wildcard_removal_in_one_model_only(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX isOn TABLE"], models="all")

    kb.remove(["* isOn TABLE"], models="PATRICK")

    assert not kb.check(["W_BOX isAt TABLE"], model="PATRICK")
    assert kb.check(["W_BOX isAt TABLE"])
    assert kb.check(["W_BOX isAt TABLE"], model="BOB")


def test_a_removal_that_matches_nothing_is_no_revision(scene: KnowledgeBase) -> None:
    kb = scene
    before = snapshot(kb)

    revision = kb.remove(["* isOn TABLE", "NOTHING ?p ?o"])

    assert revision.changes == ()
    assert snapshot(kb) == before


def test_remove_then_add_in_one_revision(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX isOn TABLE"])

    kb.revise(remove=["W_BOX ?p TABLE"], add=["W_BOX isIn PINK_TRASHBIN"])

    assert values(kb.find(["W_BOX isAt ?where"]), "where") == {"PINK_TRASHBIN"}


# --- atomicity and bad input --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "statements", "error", "index"),
    [
        ("add", ["W_BOX isOn TABLE", "B_BOX isOn", "GREY_BOX isOn TABLE"], ParseError, 1),
        ("add", ["W_BOX isOn TABLE", "foo:B_BOX isOn TABLE"], UnknownPrefix, 1),
        ("add", ["W_BOX isOn TABLE", "?x isOn TABLE"], InvalidStatement, 1),
        ("add", ["W_BOX isOn TABLE", "* isOn TABLE"], InvalidStatement, 1),
        ("add", ['"white" isOn TABLE'], InvalidStatement, 0),
        ("remove", ["W_BOX isOn ?x", 'B_BOX isOn "unterminated'], ParseError, 1),
        ("update", ["B_BOX hasKnownLocation ?v"], InvalidStatement, 0),
    ],
)
def test_a_bad_statement_changes_nothing_and_is_named(
    scene: KnowledgeBase,
    field: str,
    statements: list[str],
    error: type[OroError],
    index: int,
) -> None:
    kb = scene
    kb.add(["B_BOX hasKnownLocation true"])
    before = snapshot(kb)
    finds_before = kb.find(["?x ?p TABLE"])
    batch = {"add": ["W_BOX isNextTo B_BOX"], field: statements}

    with pytest.raises(error) as raised:
        kb.revise(batch["add"], batch.get("remove", []), batch.get("update", []))

    detail = raised.value.detail
    assert detail["field"] == field
    assert detail["index"] == index
    assert detail["statement"] == statements[index]
    assert snapshot(kb) == before
    assert kb.find(["?x ?p TABLE"]) == finds_before
    assert not kb.check(["W_BOX isNextTo B_BOX"])
    assert not kb.check(["W_BOX isOn TABLE"])


def test_a_parse_error_points_at_the_column(kb: KnowledgeBase) -> None:
    with pytest.raises(ParseError) as raised:
        kb.add(["W_BOX isOn TABLE extra"])

    assert raised.value.column == 18
    assert "W_BOX isOn TABLE extra" in str(raised.value)


def test_one_string_instead_of_a_list_is_refused(kb: KnowledgeBase) -> None:
    before = snapshot(kb)
    with pytest.raises(InvalidArgument) as raised:
        kb.add("W_BOX isOn TABLE")
    assert raised.value.detail["field"] == "add"
    assert snapshot(kb) == before


def test_a_human_table_is_refused_and_changes_nothing(scene: KnowledgeBase) -> None:
    kb = scene
    before = snapshot(kb)

    with pytest.raises(InconsistentChange) as raised:
        kb.add(["X rdf:type Human", "X rdf:type Table"], refuse_inconsistent=True)

    detail = raised.value.detail
    assert detail["model"] == "myself"
    rules = {problem["rule"] for problem in detail["inconsistencies"]}
    assert rules == {"cax-dw"}
    statements = {s for problem in detail["inconsistencies"] for s in problem["statements"]}
    assert {"X rdf:type Human", "X rdf:type Table"} <= statements
    assert "X" in raised.value.message
    # nothing changed: no facts, no model for the would-be human, no revision
    assert snapshot(kb) == before
    assert not kb.has_model("X")
    assert kb.find(["X ?p ?o"]) == []
    assert not kb.check(["X rdf:type Agent"])
    assert kb.inconsistencies() == []


def test_two_values_of_a_functional_property_are_refused(kb: KnowledgeBase) -> None:
    before = snapshot(kb)

    with pytest.raises(InconsistentChange) as raised:
        kb.add(
            ["B_BOX hasKnownLocation true", "B_BOX hasKnownLocation false"],
            refuse_inconsistent=True,
        )

    assert [p["rule"] for p in raised.value.detail["inconsistencies"]] == ["prp-fp"]
    assert snapshot(kb) == before
    assert kb.find(["B_BOX hasKnownLocation ?v"]) == []


def test_a_value_contradicting_a_known_one_is_refused(kb: KnowledgeBase) -> None:
    kb.add(["B_BOX hasKnownLocation true"])
    before = snapshot(kb)

    with pytest.raises(InconsistentChange):
        kb.add(["B_BOX hasKnownLocation false"], refuse_inconsistent=True)

    assert snapshot(kb) == before
    assert values(kb.find(["B_BOX hasKnownLocation ?v"]), "v") == {True}


def test_an_inconsistent_change_not_refused_is_reported(kb: KnowledgeBase) -> None:
    kb.add(["X rdf:type Human", "X rdf:type Table"])

    problems = kb.inconsistencies()

    assert problems
    assert {p.rule for p in problems} == {"cax-dw"}
    assert any(set(p.triples) == {T("X rdf:type Human"), T("X rdf:type Table")} for p in problems)
    assert kb.check(["X rdf:type Human", "X rdf:type Table"])
    assert kb.inconsistencies(model="X") == []


def test_a_model_already_inconsistent_still_takes_unrelated_changes(kb: KnowledgeBase) -> None:
    kb.add(["B_BOX hasKnownLocation true", "B_BOX hasKnownLocation false"])

    kb.add(["W_BOX isOn TABLE"], refuse_inconsistent=True)

    assert kb.check(["W_BOX isAt TABLE"])
    assert [p.rule for p in kb.inconsistencies()] == ["prp-fp"]


def test_an_update_resolves_a_functional_conflict(kb: KnowledgeBase) -> None:
    kb.add(["B_BOX hasKnownLocation true", "B_BOX hasKnownLocation false"])

    kb.update(["B_BOX hasKnownLocation false"])

    assert kb.inconsistencies() == []
    assert values(kb.find(["B_BOX hasKnownLocation ?v"]), "v") == {False}


# --- find and check -----------------------------------------------------------------------------


@pytest.fixture
def table_scene(any_kb: KnowledgeBase) -> KnowledgeBase:
    any_kb.add(SCENE)
    any_kb.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE", "GREY_BOX isIn PINK_TRASHBIN"])
    return any_kb


def test_find_returns_the_selected_variables(table_scene: KnowledgeBase) -> None:
    kb = table_scene
    rows = kb.find(["?box isOn ?support", "?box hasColor ?color"], vars=["box", "?color"])

    assert {(python_value(r["box"]), python_value(r["color"])) for r in rows} == {
        ("W_BOX", "white"),
        ("B_BOX", "black"),
    }
    assert all(set(r) == {"box", "color"} for r in rows)


def test_find_without_vars_returns_every_named_variable(table_scene: KnowledgeBase) -> None:
    rows = table_scene.find(["?box isOn ?support"])

    assert {(python_value(r["box"]), python_value(r["support"])) for r in rows} == {
        ("W_BOX", "TABLE"),
        ("B_BOX", "TABLE"),
    }


def test_find_never_returns_the_stars(table_scene: KnowledgeBase) -> None:
    kb = table_scene

    rows = kb.find(["?x isAt *", "* isUnder ?x"])
    assert values(rows, "x") == {"W_BOX", "B_BOX"}
    assert all(set(r) == {"x"} for r in rows)

    # only stars: whether something matches, nothing to bind
    assert kb.find(["* isOn TABLE"]) == [{}]
    assert kb.find(["* isOn PINK_TRASHBIN"]) == []


def test_find_selecting_no_variable_tells_whether_it_matches(table_scene: KnowledgeBase) -> None:
    assert table_scene.find(["?x isOn TABLE"], vars=[]) == [{}]
    assert table_scene.find(["?x isOn PINK_TRASHBIN"], vars=[]) == []


def test_find_with_filters(table_scene: KnowledgeBase) -> None:
    kb = table_scene

    rows = kb.find(["?x isOn TABLE"], filters=["?x != :W_BOX"])
    assert values(rows, "x") == {"B_BOX"}

    rows = kb.find(["?x hasColor ?c"], filters=['regex(str(?c), "^bl")'], vars=["x"])
    assert values(rows, "x") == {"B_BOX"}

    rows = kb.find(["?c rdfs:label ?l"], filters=['regex(str(?l), "box")'], vars=["c"])
    assert values(rows, "c") == {"Box"}

    rows = kb.find(["?x isOn TABLE"], filters=["?x != :W_BOX", "?x != oro:B_BOX"])
    assert rows == []


def test_a_bad_filter_is_named(table_scene: KnowledgeBase) -> None:
    kb = table_scene

    with pytest.raises(FilterError) as raised:
        kb.find(["?x isOn TABLE"], filters=["?x != :W_BOX", "?x !!! 3"])

    assert raised.value.detail["filter"] == "?x !!! 3"
    assert raised.value.detail["index"] == 1
    assert "?x !!! 3" in raised.value.message


@pytest.mark.parametrize("bad", ["", "?x = ?y } { ?x ?p ?o", "(?x = ?y", "?x = ?y)"])
def test_a_malformed_filter_is_refused_before_querying(
    table_scene: KnowledgeBase, bad: str
) -> None:
    with pytest.raises(FilterError) as raised:
        table_scene.find(["?x isOn ?y"], filters=[bad])
    assert raised.value.detail["index"] == 0


def test_selecting_a_variable_not_in_the_patterns_is_refused(table_scene: KnowledgeBase) -> None:
    with pytest.raises(InvalidArgument) as raised:
        table_scene.find(["?x isOn TABLE"], vars=["x", "y"])

    assert raised.value.detail["field"] == "vars"
    assert raised.value.detail["variable"] == "y"
    assert raised.value.detail["index"] == 1


def test_find_needs_a_pattern(kb: KnowledgeBase) -> None:
    with pytest.raises(InvalidArgument):
        kb.find([])


def test_a_bad_pattern_in_a_find_is_named(kb: KnowledgeBase) -> None:
    with pytest.raises(ParseError) as raised:
        kb.find(["?x isOn TABLE", "?x isOn"])
    assert raised.value.detail["field"] == "patterns"
    assert raised.value.detail["index"] == 1


def test_check_a_ground_statement(table_scene: KnowledgeBase) -> None:
    kb = table_scene

    assert kb.check(["W_BOX isOn TABLE"])
    assert kb.check(["W_BOX isAt TABLE", "W_BOX rdf:type Container", 'W_BOX hasColor "white"'])
    assert kb.check(["Box rdfs:subClassOf Container"])
    assert not kb.check(["W_BOX isIn TABLE"])
    assert not kb.check(["W_BOX isOn TABLE", "W_BOX isIn TABLE"])


def test_check_with_variables(table_scene: KnowledgeBase) -> None:
    kb = table_scene

    assert kb.check(["?x isOn TABLE"])
    assert kb.check(["?x isOn TABLE", '?x hasColor "black"'])
    assert kb.check(["* isIn PINK_TRASHBIN"])
    assert not kb.check(["?x isOn TABLE", "?x isIn PINK_TRASHBIN"])
    assert not kb.check(["?x isOn ?x"])


def test_check_in_a_humans_model(table_scene: KnowledgeBase) -> None:
    kb = table_scene
    assert not kb.check(["?x isOn TABLE"], model="PATRICK")
    kb.add(["GREY_BOX isOn TABLE"], models="PATRICK")
    assert kb.check(["?x isAt TABLE"], model="PATRICK")
    assert values(kb.find(["?x isAt TABLE"], model="PATRICK"), "x") == {"GREY_BOX"}


# --- about, lookup, label, classes, instances, categorisation -----------------------------------


def test_about_a_box_tells_its_asserted_and_inferred_facts(table_scene: KnowledgeBase) -> None:
    about = set(table_scene.about("W_BOX"))

    assert T("W_BOX isOn TABLE") in about
    assert T("W_BOX isAt TABLE") in about
    assert T("TABLE isUnder W_BOX") in about
    assert T("W_BOX rdf:type Container") in about
    assert all(oro("W_BOX") in t for t in about)


def test_about_an_unknown_term_is_refused(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX isOn TABLE"])
    with pytest.raises(UnknownTerm):
        kb.about("NOTHING_HERE")
    kb.create_model("PATRICK")
    with pytest.raises(UnknownTerm):
        kb.about("W_BOX", model="PATRICK")  # the robot knows it, PATRICK does not


def test_lookup_by_id_and_by_label(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(['W_BOX rdfs:label "white box"@en'])

    assert kb.lookup("W_BOX") == [(oro("W_BOX"), LookupKind.INSTANCE)]
    assert kb.lookup("white box") == [(oro("W_BOX"), LookupKind.INSTANCE)]
    assert kb.lookup("trashbin") == [(oro("Trashbin"), LookupKind.CLASS)]
    assert kb.lookup("isOn") == [(oro("isOn"), LookupKind.OBJECT_PROPERTY)]
    assert kb.lookup("hasColor") == [(oro("hasColor"), LookupKind.DATATYPE_PROPERTY)]


def test_lookup_only_finds_what_the_model_knows(scene: KnowledgeBase) -> None:
    kb = scene
    assert oro("W_BOX") not in [term for term, _ in kb.lookup("W_BOX", model="PATRICK")]
    kb.add(["W_BOX isOn TABLE"], models="PATRICK")
    assert kb.lookup("W_BOX", model="PATRICK") == [(oro("W_BOX"), LookupKind.INSTANCE)]


def test_label_of_classes_and_individuals(scene: KnowledgeBase) -> None:
    kb = scene
    assert kb.label("Box") == "box"
    assert kb.label("W_BOX") == "W_BOX"
    kb.add(['W_BOX rdfs:label "white box"@en', 'W_BOX rdfs:label "boîte blanche"@fr'])
    assert kb.label("W_BOX") == "white box"
    assert kb.label("W_BOX", lang="fr") == "boîte blanche"
    with pytest.raises(UnknownTerm):
        kb.label("NOTHING_HERE")


def test_classes_of_a_box(scene: KnowledgeBase) -> None:
    kb = scene
    assert names(kb.classes_of("W_BOX", direct=True)) == ["Box"]
    assert names(kb.classes_of("W_BOX")) == ["Box", "Container", "PhysicalObject", "SpatialThing"]
    assert names(kb.classes_of("PATRICK", direct=True)) == ["Human"]
    assert names(kb.classes_of("ROBOT", direct=True)) == ["Robot"]


def test_instances_of_a_class(scene: KnowledgeBase) -> None:
    kb = scene
    assert names(kb.instances_of("Box")) == ["B_BOX", "GREY_BOX", "W_BOX"]
    assert names(kb.instances_of("Container")) == ["B_BOX", "GREY_BOX", "PINK_TRASHBIN", "W_BOX"]
    assert names(kb.instances_of("Container", direct=True)) == []
    assert set(names(kb.instances_of("Agent"))) >= {"PATRICK", "BOB", "ROBOT", "myself"}


def test_superclasses_and_subclasses(kb: KnowledgeBase) -> None:
    assert names(kb.superclasses_of("Box", direct=True)) == ["Container"]
    assert names(kb.subclasses_of("Container")) == ["Box", "Trashbin"]
    assert names(kb.subclasses_of("Agent", direct=True)) == ["Human", "Robot"]


def test_what_two_boxes_share_and_how_they_differ(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE"])

    shared = {(short_name(p), python_value(v)) for p, v in kb.similarities("W_BOX", "B_BOX")}
    assert ("rdf:type", "Box") in shared
    assert ("isOn", "TABLE") in shared
    assert ("isAt", "TABLE") in shared
    assert ("rdf:type", "Container") not in shared  # only the most specific shared class

    differences = kb.differences("W_BOX", "B_BOX")
    assert [short_name(d.property) for d in differences] == ["hasColor"]
    assert {python_value(x) for x in differences[0].values[oro("W_BOX")]} == {"white"}
    assert {python_value(x) for x in differences[0].values[oro("B_BOX")]} == {"black"}


def test_a_box_and_a_trashbin_are_both_containers(scene: KnowledgeBase) -> None:
    kb = scene
    shared = {
        (short_name(p), python_value(v)) for p, v in kb.similarities("B_BOX", "PINK_TRASHBIN")
    }
    assert shared == {("rdf:type", "Container")}

    differences = kb.differences("B_BOX", "PINK_TRASHBIN")
    assert [short_name(d.property) for d in differences] == ["rdf:type"]
    assert names(sorted(differences[0].values[oro("PINK_TRASHBIN")], key=str)) == ["Trashbin"]


def test_the_colour_tells_the_two_boxes_apart(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE"])

    which = kb.discriminate(["W_BOX", "B_BOX"])

    assert which.complete == (oro("hasColor"),)
    assert oro("isOn") not in which.complete + which.partial
    assert {python_value(v) for v in which.values[oro("hasColor")][oro("B_BOX")]} == {"black"}


def test_the_grey_box_has_no_colour_to_tell(scene: KnowledgeBase) -> None:
    which = scene.discriminate(["W_BOX", "B_BOX", "GREY_BOX"])

    assert which.complete == ()
    assert which.partial == (oro("hasColor"),)


def test_discriminate_needs_two_candidates_it_knows(scene: KnowledgeBase) -> None:
    with pytest.raises(InvalidArgument):
        scene.discriminate(["W_BOX", "W_BOX"])
    with pytest.raises(UnknownTerm):
        scene.discriminate(["W_BOX", "NOTHING_HERE"])


def test_categorisation_follows_the_humans_beliefs(scene: KnowledgeBase) -> None:
    kb = scene
    kb.add(["W_BOX rdf:type Box", "B_BOX rdf:type Box"], models="PATRICK")
    kb.add(['W_BOX hasColor "white"', 'B_BOX hasColor "white"'], models="PATRICK")

    # PATRICK does not see the black box's colour: for him the colour tells nothing
    which = kb.discriminate(["W_BOX", "B_BOX"], model="PATRICK")
    assert which.complete == ()
    assert which.partial == ()
    assert kb.differences("W_BOX", "B_BOX", model="PATRICK") == []


# --- the whole scenario on both stores -----------------------------------------------------------


def test_the_scenario_on_each_store(any_kb: KnowledgeBase) -> None:
    kb = any_kb
    revision = kb.add(SCENE)
    assert set(revision.created_models) == {"PATRICK", "BOB"}

    kb.add(["W_BOX isOn TABLE", "B_BOX isOn TABLE"], models="all")
    assert values(kb.find(["?x isAt TABLE"], model="PATRICK"), "x") == {"W_BOX", "B_BOX"}
    assert values(kb.find(["?c rdfs:subClassOf Container"], model="BOB"), "c") == {
        "Box",
        "Trashbin",
    }

    kb.revise(remove=["W_BOX isOn TABLE"], add=["W_BOX isIn PINK_TRASHBIN"])
    assert values(kb.find(["?x isAt TABLE"]), "x") == {"B_BOX"}
    assert values(kb.find(["?x isAt TABLE"], model="PATRICK"), "x") == {"W_BOX", "B_BOX"}

    kb.remove(["* isOn TABLE"], models="all")
    for model in kb.models():
        assert kb.find(["?x isAt TABLE"], model=model) == []
    assert kb.check(["?x isIn PINK_TRASHBIN"])

    before = snapshot(kb)
    with pytest.raises(InconsistentChange):
        kb.add(["TABLE rdf:type Human"], refuse_inconsistent=True)
    assert snapshot(kb) == before
    assert kb.find(["TABLE rdf:type ?c"], filters=["?c = :Human"]) == []
    assert kb.discriminate(["W_BOX", "B_BOX"]).complete == (oro("hasColor"),)


# --- extra ontologies ---------------------------------------------------------------------------

ORO_STYLE_OWL = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
    <!ENTITY owl "http://www.w3.org/2002/07/owl#" >
    <!ENTITY rdfs "http://www.w3.org/2000/01/rdf-schema#" >
    <!ENTITY rdf "http://www.w3.org/1999/02/22-rdf-syntax-ns#" >
]>
<rdf:RDF xmlns="http://kb.openrobots.org#"
     xml:base="http://kb.openrobots.org"
     xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
     xmlns:owl="http://www.w3.org/2002/07/owl#"
     xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">
    <owl:Ontology rdf:about=""/>
    <owl:Class rdf:about="#Cup">
        <rdfs:subClassOf rdf:resource="#Container"/>
        <rdfs:label xml:lang="en">cup</rdfs:label>
    </owl:Class>
    <owl:Class rdf:about="#Mug">
        <rdfs:subClassOf rdf:resource="#Cup"/>
    </owl:Class>
    <owl:ObjectProperty rdf:about="#isStackedOn">
        <rdfs:subPropertyOf rdf:resource="#isOn"/>
        <rdfs:label xml:lang="en">is stacked on</rdfs:label>
    </owl:ObjectProperty>
</rdf:RDF>
"""


@pytest.fixture
def extended_kb(tmp_path: Path, clock: FakeClock) -> Iterator[KnowledgeBase]:
    path = tmp_path / "extra.owl"
    path.write_text(ORO_STYLE_OWL, encoding="utf-8")
    with KnowledgeBase(CoreSettings(ontology_files=(path,)), clock=clock) as knowledge:
        yield knowledge


def test_an_extra_oro_style_ontology_adds_classes_to_reason_with(
    extended_kb: KnowledgeBase,
) -> None:
    kb = extended_kb
    kb.add(["PATRICK rdf:type Human", "MY_MUG rdf:type Mug", "MY_MUG isStackedOn TABLE"])

    assert kb.check(["MY_MUG rdf:type Cup", "MY_MUG rdf:type Container"])
    assert kb.check(["MY_MUG isOn TABLE", "MY_MUG isAt TABLE", "TABLE isUnder MY_MUG"])
    assert names(kb.classes_of("MY_MUG", direct=True)) == ["Mug"]
    assert kb.lookup("cup") == [(oro("Cup"), LookupKind.CLASS)]
    # the extra classes are part of every agent's model too
    rows = kb.find(["?c rdfs:subClassOf Container"], model="PATRICK")
    assert values(rows, "c") == {"Box", "Trashbin", "Cup", "Mug"}
    # and the common-sense ontology is still there
    assert kb.check(["Box rdfs:subClassOf Container"])


def test_without_the_extra_ontology_a_mug_is_just_a_mug(kb: KnowledgeBase) -> None:
    kb.add(["MY_MUG rdf:type Mug", "MY_MUG isStackedOn TABLE"])

    assert not kb.check(["MY_MUG rdf:type Container"])
    assert not kb.check(["MY_MUG isAt TABLE"])


# -- one revision, a different edit per model (what the geometry worker pushes) --------------


def test_each_model_gets_its_own_edit_in_one_revision(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human", "W_BOX isOn TABLE"])
    kb.add(["W_BOX isOn TABLE"], models="PATRICK")
    revision = kb.revise_each(
        {
            "myself": Edit(add=["W_BOX isIn PINK_TRASHBIN"], remove=["W_BOX isOn TABLE"]),
            "PATRICK": Edit(add=["B_BOX hasKnownLocation false"]),
        }
    )
    assert {c.model for c in revision.changes} == {"myself", "PATRICK"}
    assert kb.find(["W_BOX isAt ?where"]) == [{"where": oro("PINK_TRASHBIN")}]
    assert kb.find(["W_BOX isAt ?where"], model="PATRICK") == [{"where": oro("TABLE")}]
    assert kb.check(["B_BOX hasKnownLocation false"], model="PATRICK")


def test_one_bad_edit_changes_no_model_and_names_where_it_is(kb: KnowledgeBase) -> None:
    kb.add(["PATRICK rdf:type Human"])
    before = (facts(kb), facts(kb, "PATRICK"), kb.revision)
    with pytest.raises(ParseError) as error:
        kb.revise_each(
            {"myself": Edit(add=["W_BOX isOn TABLE"]), "PATRICK": Edit(add=["W_BOX isOn"])}
        )
    assert error.value.detail["field"] == "PATRICK.add"
    assert (facts(kb), facts(kb, "PATRICK"), kb.revision) == before


def test_an_edit_for_a_model_named_twice_is_refused(kb: KnowledgeBase) -> None:
    with pytest.raises(InvalidArgument):
        kb.revise_each({"myself": Edit(add=["A isOn B"]), "ROBOT": Edit(add=["C isOn D"])})
    assert not kb.check(["A isOn B"])


# --- input no model can hold: refused, named, nothing changed ----------------------------------

LONE = "\ud800"  # a lone surrogate (what JSON's "\ud800" gives): no character

#: a call on the knowledge base with one bad input, the error it must raise, and what the error
#: must name (detail fields and values)
BAD_INPUTS: dict[
    str, tuple[Callable[[KnowledgeBase], object], type[OroError], dict[str, object]]
] = {
    "surrogate in an added name": (
        lambda kb: kb.add(["W_BOX isOn TABLE", f"W_BOX isOn {LONE}"]),
        ParseError,
        {"field": "add", "index": 1, "column": 12, "statement": f"W_BOX isOn {LONE}"},
    ),
    "surrogate in a literal": (
        lambda kb: kb.add([f'W_BOX hasColor "{LONE}"']),
        ParseError,
        {"field": "add", "index": 0, "column": 17},
    ),
    "surrogate in an IRI": (
        lambda kb: kb.update([f"<http://example.org/{LONE}> isOn TABLE"]),
        ParseError,
        {"field": "update", "index": 0},
    ),
    "surrogate in a removal": (
        lambda kb: kb.remove([f"{LONE} ?p ?o"]),
        ParseError,
        {"field": "remove", "column": 1},
    ),
    "surrogate in a find": (
        lambda kb: kb.find([f"?x isOn {LONE}"]),
        ParseError,
        {"field": "patterns", "index": 0},
    ),
    "surrogate in a filter": (
        lambda kb: kb.find(["?x isOn TABLE"], filters=[f'?x != "{LONE}"']),
        FilterError,
        {"index": 0, "column": 8},
    ),
    "surrogate in a check": (
        lambda kb: kb.check([f"W_BOX isOn {LONE}"]),
        ParseError,
        {"field": "statements"},
    ),
    "surrogate in a candidate": (
        lambda kb: kb.discriminate(["W_BOX", LONE]),
        ParseError,
        {"statement": LONE},
    ),
    "surrogate in a revision": (
        lambda kb: kb.revise_each(
            {"myself": Edit(add=["A isOn B"]), "PATRICK": Edit(add=[f"A isOn {LONE}"])}
        ),
        ParseError,
        {"field": "PATRICK.add"},
    ),
    "surrogate in a model name": (
        lambda kb: kb.create_model(f"P{LONE}"),
        InvalidModelName,
        {"model": f"P{LONE}", "field": "model"},
    ),
    "surrogate as a revision's model": (
        lambda kb: kb.revise_each({"myself": Edit(add=["A isOn B"]), LONE: Edit()}),
        InvalidModelName,
        {"model": LONE},
    ),
    "ill-typed boolean": (
        lambda kb: kb.add(["W_BOX isOn TABLE", 'W_BOX hasKnownLocation "maybe"^^xsd:boolean']),
        IllTypedLiteral,
        {"field": "add", "index": 1, "datatype": "xsd:boolean", "value": "maybe"},
    ),
    "ill-typed update": (
        lambda kb: kb.update(['B_BOX hasKnownLocation "0.5"^^xsd:boolean'], models="all"),
        IllTypedLiteral,
        {"field": "update", "datatype": "xsd:boolean"},
    ),
    "ill-typed in a revision": (
        lambda kb: kb.revise_each(
            {"myself": Edit(add=["A isOn B"]), "PATRICK": Edit(add=['A seenAt "x"^^xsd:date'])}
        ),
        IllTypedLiteral,
        {"field": "PATRICK.add", "datatype": "xsd:date"},
    ),
    "model name outside the grammar": (
        lambda kb: kb.create_model("owl:Thing"),
        InvalidModelName,
        {"model": "owl:Thing", "rule": MODEL_NAME_RULE},
    ),
    "agent whose id names no model": (
        lambda kb: kb.add(["CAROL rdf:type Human", "_:h rdf:type Human"]),
        InvalidModelName,
        {"model": "_:h", "statement": "_:h rdf:type Human"},
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_is_refused_naming_it_and_changes_nothing(
    scene: KnowledgeBase, case: str
) -> None:
    kb = scene
    call, expected, named = BAD_INPUTS[case]
    before = (
        kb.revision,
        kb.models(),
        {m: kb.facts(model=m, inferred=True) for m in kb.models()},
    )

    with pytest.raises(expected) as raised:
        call(kb)

    error = raised.value
    assert {k: error.detail.get(k) for k in named} == named
    shown = named.get("statement") or named.get("model")
    if isinstance(shown, str):
        assert repr(shown)[1:-1] in error.message
    assert (kb.revision, kb.models(), {m: kb.facts(model=m) for m in kb.models()}) == before
