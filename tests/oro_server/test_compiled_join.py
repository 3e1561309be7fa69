"""The compiled join gives exactly the streaming join's answers, in the same order."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oro_server import matching
from oro_server.compiled_join import MAX_BLOCKS, MAX_LOOPS, compile_join
from oro_server.exceptions import QueryTimeout
from oro_server.facts import FactView
from oro_server.index import TripleIndex, UnionFacts
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import RDF, XSD, oro
from oro_server.settings import CoreSettings
from oro_server.types import (
    Binding,
    BlankNode,
    Literal,
    NamedNode,
    Pattern,
    Term,
    Triple,
    Variable,
)

A, B, C = oro("A"), oro("B"), oro("C")
P, Q, TYPE = oro("p"), oro("q"), NamedNode(RDF + "type")
BNODE = BlankNode("b1")
LITERALS = [
    Literal("x"),
    Literal("x", language="en"),
    Literal("1", datatype=NamedNode(XSD + "integer")),
    Literal("1.5", datatype=NamedNode(XSD + "decimal")),
    Literal("true", datatype=NamedNode(XSD + "boolean")),
    Literal('"); import os; ("\n'),  # text that would be code, were it pasted into the source
]
SUBJECTS = [A, B, C, BNODE]
OBJECTS = [A, B, C, BNODE, *LITERALS]
VARIABLES = [Variable(name) for name in ("x", "y", "z", "_star0", "n0", "check")]

triple = st.tuples(
    st.sampled_from(SUBJECTS), st.sampled_from([P, Q, TYPE]), st.sampled_from(OBJECTS)
)
position = st.sampled_from(VARIABLES)
pattern = st.tuples(  # terms no fact holds there too (a literal subject): they match nothing
    st.one_of(position, st.sampled_from(SUBJECTS), st.sampled_from(LITERALS[:1])),
    st.one_of(position, st.sampled_from([P, Q, TYPE]), st.sampled_from([BNODE, A])),
    st.one_of(position, st.sampled_from(OBJECTS)),
)
names = st.lists(st.sampled_from(["x", "y", "z", "n0", "check", "w"]), max_size=4)


class Opaque:
    """The same facts behind a view that is not an index: :mod:`oro_server.matching` takes its
    streaming join."""

    def __init__(self, facts: FactView) -> None:
        self._facts = facts

    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        return self._facts.match(s, p, o)

    def __contains__(self, triple: object) -> bool:
        return triple in self._facts

    def __len__(self) -> int:
        return len(self._facts)


def _views(model: set[Triple], tbox: set[Triple], union: bool) -> FactView:
    if union:
        return UnionFacts(TripleIndex(model), TripleIndex(tbox))
    return TripleIndex(model | tbox)


@settings(max_examples=400, deadline=None)
@given(
    st.sets(triple, max_size=14),
    st.sets(triple, max_size=6),
    st.lists(pattern, min_size=1, max_size=4),
    names,
    st.booleans(),
)
def test_solutions_and_holds_equal_the_streaming_joins(
    model: set[Triple],
    tbox: set[Triple],
    patterns: list[Pattern],
    variables: list[str],
    union: bool,
) -> None:
    facts = _views(model, tbox | set(list(model)[:2]), union)  # the views share some triples
    compiled = matching.solutions(facts, patterns, variables)
    streamed = matching.solutions(Opaque(facts), patterns, variables)
    assert compiled == streamed  # the same rows, in the same order
    assert matching.holds(facts, patterns) is matching.holds(Opaque(facts), patterns)


@settings(max_examples=300, deadline=None)
@given(
    st.sets(triple, max_size=14),
    st.lists(pattern, min_size=1, max_size=3),
    st.dictionaries(st.sampled_from(["x", "y", "w"]), st.sampled_from(OBJECTS), max_size=2),
)
def test_holds_with_a_binding_equals_the_streaming_join(
    model: set[Triple], patterns: list[Pattern], binding: dict[str, Term]
) -> None:
    facts = _views(model, set(), True)
    assert matching.holds_with(facts, patterns, binding) is matching.holds_with(
        Opaque(facts), patterns, binding
    )


@settings(max_examples=400, deadline=None)
@given(
    st.sets(triple, max_size=14),
    st.sets(triple, max_size=6),
    st.lists(pattern, min_size=1, max_size=4),
    names,
    st.lists(triple, max_size=6),
    st.booleans(),
)
def test_the_solutions_using_some_triples_equal_the_streaming_joins(
    model: set[Triple],
    tbox: set[Triple],
    patterns: list[Pattern],
    variables: list[str],
    others: list[Triple],
    union: bool,
) -> None:
    """What the event bus asks after a change: the same rows, in the same order, compiled."""
    facts = _views(model, tbox | set(list(model)[:2]), union)
    # some triples the facts hold, some not, one twice
    triples = list(dict.fromkeys([*list(model)[:4], *others, *list(model)[:1]]))
    compiled = matching.solutions_using(facts, patterns, variables, triples)
    streamed = matching.solutions_using(Opaque(facts), patterns, variables, triples)
    assert compiled == streamed


@settings(max_examples=300, deadline=None)
@given(
    st.sets(triple, max_size=14),
    st.lists(pattern, min_size=1, max_size=3),
    st.sets(triple, min_size=1, max_size=6),
    st.booleans(),
)
def test_the_lost_candidates_equal_the_streaming_joins(
    model: set[Triple], patterns: list[Pattern], removed: set[Triple], union: bool
) -> None:
    """Over the facts plus the removed triples (some of which the facts hold again): the same
    candidates (the bus checks each; their order is not promised), the removed triples' index
    kept for the next model that lost the same."""
    facts = _views(model, set(), union)
    gone = frozenset(removed)
    compiled = matching.ModelMatcher(lambda _: facts)
    streamed = matching.ModelMatcher(lambda _: Opaque(facts))

    def keys(rows: list[Binding]) -> list[frozenset[tuple[str, Term]]]:
        return [frozenset(row.items()) for row in rows]

    expected = keys(streamed.lost_candidates("m", patterns, gone))
    first = keys(compiled.lost_candidates("m", patterns, gone))
    again = keys(compiled.lost_candidates("other", patterns, frozenset(removed)))
    assert sorted(first, key=str) == sorted(expected, key=str) and len(set(first)) == len(first)
    assert again == first


X = Variable("x")
#: (patterns, the seed triples, the rows): a triple that does not fit the pattern binds nothing,
#: even where a triple that would fit is held (``A p A`` for ``?x p ?x`` seeded with ``A p B``)
SEEDED_CASES = [
    ([(X, P, X)], [(A, P, B)], []),
    ([(X, P, X)], [(A, P, B), (A, P, A)], [{"x": A}]),
    ([(X, P, B)], [(A, P, A)], []),
    ([(X, P, B)], [(A, P, B), (C, P, B)], [{"x": A}]),  # C p B is not held
    ([(X, P, X), (X, Q, Variable("y"))], [(A, P, A), (A, Q, C)], [{"x": A, "y": C}]),
]


@pytest.mark.parametrize(("patterns", "seeds", "rows"), SEEDED_CASES)
def test_a_seed_triple_binds_only_where_it_fits_the_pattern(
    patterns: list[Pattern], seeds: list[Triple], rows: list[dict[str, Term]]
) -> None:
    facts = TripleIndex([(A, P, A), (A, P, B), (A, Q, C)])
    variables = ["x", "y"]
    assert matching.solutions_using(facts, patterns, variables, seeds) == rows
    assert matching.solutions_using(Opaque(facts), patterns, variables, seeds) == rows


def _chain(length: int) -> tuple[list[Pattern], set[Triple]]:
    """``?v0 p ?v1 . ?v1 p ?v2 ...`` and facts that make one chain of that length."""
    nodes = [oro(f"N{i}") for i in range(length + 1)]
    patterns: list[Pattern] = [(Variable(f"v{i}"), P, Variable(f"v{i + 1}")) for i in range(length)]
    return patterns, {(nodes[i], P, nodes[i + 1]) for i in range(length)}


def test_a_join_too_deep_to_compile_is_answered_by_the_streaming_join() -> None:
    patterns, facts = _chain(MAX_LOOPS + 1)
    every = tuple(f"v{i}" for i in range(MAX_LOOPS + 2))  # selected: each pattern is a loop
    assert compile_join(tuple(patterns), every, 1) is None
    assert compile_join(tuple(patterns[:MAX_LOOPS]), every, 1) is not None
    answer = matching.solutions(TripleIndex(facts), patterns, every)
    assert answer == [{name: oro(f"N{i}") for i, name in enumerate(every)}]
    assert matching.holds(TripleIndex(facts), patterns)


def test_a_join_of_too_many_tests_is_answered_by_the_streaming_join() -> None:
    facts = {(oro(f"S{i}"), P, A) for i in range(MAX_BLOCKS + 1)}
    ground: list[Pattern] = sorted(facts, key=str)
    assert compile_join(tuple(ground), (), 1, exists=True) is None
    assert compile_join(tuple(ground[: MAX_BLOCKS - 1]), (), 1, exists=True) is not None
    assert matching.holds(TripleIndex(facts), ground)
    assert not matching.holds(TripleIndex(facts), [*ground, (A, P, A)])
    assert matching.solutions(TripleIndex(facts), [*ground, (Variable("x"), P, A)], ["x"]) == [
        {"x": s} for s, _, _ in TripleIndex(facts).match(None, P, A)
    ]


def test_the_budget_stops_a_long_join() -> None:
    facts = TripleIndex((oro(f"S{i}"), P, oro(f"O{i}")) for i in range(200))
    with pytest.raises(QueryTimeout):
        matching.solutions(facts, [(Variable("a"), P, Variable("b"))] * 2, ["a"], budget_s=0)
    with pytest.raises(QueryTimeout):
        chain = [(Variable("a"), P, Variable("b")), (Variable("b"), P, Variable("c"))]
        matching.holds(facts, chain, budget_s=0)  # none: 200 candidates looked at in vain


def test_a_find_over_a_model_answers_with_its_inferred_types_and_each_kind_of_literal() -> None:
    with KnowledgeBase(CoreSettings()) as kb:
        kb.add(
            [
                "CUP rdf:type Box",
                "CUP isOn TABLE",
                'CUP hasColor "red"',
                'CUP rdfs:label "tasse"@fr',
                "CUP hasWeight 250",
                "CUP isVisible true",
                "MUG rdf:type Box",
                "MUG isOn SHELF",
            ]
        )
        assert kb.find(["?x rdf:type Container", "?x isOn TABLE"]) == [{"x": oro("CUP")}]
        found = kb.find(["?x rdf:type Container", "?x isAt ?where"], vars=["where"])
        assert {row["where"] for row in found} == {oro("TABLE"), oro("SHELF")}
        for value in ('"red"', '"tasse"@fr', "250", "true"):
            assert kb.find([f"?x ?p {value}"], vars=["x"]) == [{"x": oro("CUP")}], value
        assert kb.find(["?x hasWeight 251"]) == []
        assert kb.find(["CUP isOn *"]) == [{}]
        assert kb.find(["MUG isOn TABLE", "?x isOn ?y"]) == []
