"""Statements given as triples of terms (the geometry worker's facts): the same triples, and the
same refusals, as the grammar's statements; in one revision with statements given as text."""

from __future__ import annotations

import pytest

from contracts.errors import OroError
from contracts.facts import Predicate
from oro_server.exceptions import InvalidArgument, InvalidStatement, ParseError
from oro_server.grammar import parse_statement
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from oro_server.triple_edits import TripleEdit, triples_of
from oro_server.types import Edit, Triple

LIMIT = CoreSettings().max_statement_chars


def read(*triples: tuple[str, str, str]) -> list[Triple]:
    return triples_of("add", list(triples), LIMIT)


@pytest.mark.parametrize(
    "triple",
    [
        ("W_BOX", "isOn", "TABLE"),
        ("B_BOX", "hasKnownLocation", "false"),  # a literal: the grammar's boolean
        ("W_BOX", "isMoving", "true"),
        ("W_BOX", "rdf:type", "Box"),  # a prefixed name
        ("W_BOX", "hasColor", '"light grey"'),
        ("3D_MODEL", "isOn", "TABLE"),  # starts like a number, is a name
        ("ÉTAGÈRE-2", "isNextTo", "w.box"),
        ("W_BOX", "a", "Box"),  # a predicate ``a``: rdf:type
        ("W_BOX", "hasSize", "42"),
    ],
)
def test_a_triple_is_the_statement_its_terms_make(triple: tuple[str, str, str]) -> None:
    assert read(triple) == [parse_statement(" ".join(triple))]


def test_a_triple_read_again_is_the_same_and_a_smaller_limit_still_holds() -> None:
    triple = ("W_BOX", "isOn", "TABLE")
    assert read(triple) == read(triple)
    with pytest.raises(InvalidStatement):
        triples_of("add", [triple], 10)  # 16 characters as a statement


def test_a_fact_goes_in_as_it_is() -> None:
    fact = ("W_BOX", Predicate.IS_ON, "TABLE")
    assert read(fact) == [parse_statement("W_BOX isOn TABLE")]


@pytest.mark.parametrize(
    ("triple", "error"),
    [
        (("W BOX", "isOn", "TABLE"), ParseError),  # two terms in one
        (("", "isOn", "TABLE"), ParseError),
        (('"white"', "hasColor", "W_BOX"), InvalidStatement),  # a literal subject
        (("?x", "isOn", "TABLE"), InvalidStatement),  # a variable
        (("W_BOX", "isOn", "*"), InvalidStatement),
        (("W_BOX", "nope:isOn", "TABLE"), ParseError),  # an unknown prefix
        (("W_BOX", "isMoving", '"maybe"^^xsd:boolean'), InvalidStatement),  # ill-typed
        (("W_BOX.", "isOn", "TABLE"), ParseError),
        (("X" * LIMIT, "isOn", "TABLE"), InvalidStatement),  # too long
    ],
)
def test_what_the_grammar_refuses_is_refused_naming_field_and_index(
    triple: tuple[str, str, str], error: type[OroError]
) -> None:
    with pytest.raises(error) as raised:
        triples_of("myself.add", [("A", "isOn", "B"), triple], LIMIT)
    assert raised.value.detail["field"] == "myself.add"
    assert raised.value.detail["index"] == 1


@pytest.mark.parametrize(
    "given",
    [["A", "isOn", "B"], [("A", "isOn")], [("A", "isOn", 3)], [("A", ["isOn"], "B")], "A isOn B"],
)
def test_anything_but_triples_of_strings_is_refused(given: object) -> None:
    with pytest.raises(InvalidArgument):
        triples_of("add", given, LIMIT)  # type: ignore[arg-type]


def test_triples_and_statements_are_one_revision_over_every_model() -> None:
    kb = KnowledgeBase()
    kb.add(["PATRICK rdf:type Human", "W_BOX isOn TABLE"])
    kb.create_model("PATRICK")
    kb.revise_each(
        {
            "myself": TripleEdit(
                add=[("W_BOX", Predicate.HAS_KNOWN_LOCATION, "false")],
                remove=[("W_BOX", Predicate.IS_ON, "TABLE")],
                add_statements=['W_BOX hasColor "white"'],
            ),
            "PATRICK": Edit(add=["W_BOX isOn TABLE"]),
        }
    )
    assert kb.check(["W_BOX hasKnownLocation false", 'W_BOX hasColor "white"'])
    assert not kb.check(["W_BOX isOn TABLE"])
    assert kb.check(["W_BOX isOn TABLE"], model="PATRICK")


def test_a_bad_triple_changes_nothing_in_any_model() -> None:
    kb = KnowledgeBase()
    kb.add(["W_BOX isOn TABLE"])
    before = kb.revision
    with pytest.raises(InvalidStatement) as raised:
        kb.revise_each(
            {
                "myself": TripleEdit(
                    add=[("B_BOX", "isOn", "TABLE"), ('"x"', "isOn", "TABLE")],
                    remove=[("W_BOX", "isOn", "TABLE")],
                )
            }
        )
    assert raised.value.detail["field"] == "myself.add"
    assert raised.value.detail["index"] == 1
    assert kb.revision == before
    assert kb.check(["W_BOX isOn TABLE"]) and not kb.check(["B_BOX isOn TABLE"])
