"""Find and check as SPARQL: validating a find, the text it becomes, and running it on a store."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from oro_server.exceptions import FilterError, InvalidArgument
from oro_server.grammar import parse_patterns, parse_statement
from oro_server.namespaces import python_value
from oro_server.oxigraph_store import OxigraphStore
from oro_server.queries import Query, build_query, model_graphs, run_ask, run_find
from oro_server.rdflib_store import RdflibStore
from oro_server.store import (
    TBOX_GRAPH,
    TBOX_INFERRED_GRAPH,
    Store,
    Transaction,
    asserted_graph,
    inferred_graph,
)


def query(
    patterns: list[str], variables: list[str] | None = None, filters: tuple[str, ...] = ()
) -> Query:
    return build_query(parse_patterns(patterns), variables, filters)


# --- build_query: validation --------------------------------------------------------------------


def test_a_find_needs_a_pattern() -> None:
    with pytest.raises(InvalidArgument) as raised:
        build_query([], None, ())
    assert raised.value.detail["field"] == "patterns"


def test_the_default_selection_is_every_named_variable_in_order() -> None:
    q = query(["?box isOn ?support", "?box hasColor ?color", "* isAt ?support"])

    assert q.variables == ("box", "support", "color")


def test_selected_variables_may_be_written_with_or_without_the_question_mark() -> None:
    assert query(["?x isOn ?y"], ["?y", "x"]).variables == ("y", "x")


def test_selecting_an_unknown_variable_is_refused() -> None:
    with pytest.raises(InvalidArgument) as raised:
        query(["?x isOn ?y"], ["x", "z"])

    assert raised.value.detail == {"field": "vars", "index": 1, "variable": "z"}
    assert "?x, ?y" in raised.value.message


def test_a_star_cannot_be_selected() -> None:
    with pytest.raises(InvalidArgument) as raised:
        query(["* isOn ?y"], ["_star0"])
    assert raised.value.detail["variable"] == "_star0"


def test_selecting_from_ground_patterns_says_there_are_none() -> None:
    with pytest.raises(InvalidArgument) as raised:
        query(["W_BOX isOn TABLE"], ["x"])
    assert "no variables" in raised.value.message


# --- build_query: the structure of filters ------------------------------------------------------


@pytest.mark.parametrize("empty", ["", "   "])
def test_an_empty_filter_is_refused(empty: str) -> None:
    with pytest.raises(FilterError) as raised:
        query(["?x isOn ?y"], filters=("?x != ?y", empty))
    assert raised.value.detail["index"] == 1


@pytest.mark.parametrize(
    ("text", "column"), [("?x = ?y } { ?s ?p ?o", 9), ("{ ?x ?p ?o }", 1), ("EXISTS {?x}", 8)]
)
def test_a_filter_may_not_hold_a_graph_pattern(text: str, column: int) -> None:
    with pytest.raises(FilterError) as raised:
        query(["?x isOn ?y"], filters=(text,))
    assert raised.value.detail["column"] == column
    assert raised.value.detail["filter"] == text


def test_a_filter_may_not_leave_a_parenthesis_open() -> None:
    with pytest.raises(FilterError) as raised:
        query(["?x isOn ?y"], filters=("(?x = ?y && (?y != ?x)",))
    assert "1 parenthesis open" in raised.value.message


def test_a_filter_may_not_close_a_parenthesis_it_never_opened() -> None:
    with pytest.raises(FilterError) as raised:
        query(["?x isOn ?y"], filters=("?x = ?y) || (?x != ?y",))
    assert raised.value.detail["column"] == 8


@pytest.mark.parametrize(
    "text",
    [
        'regex(str(?x), "{")',
        "regex(str(?x), ')(')",
        'str(?x) = "a \\" } ("',
        "?x != <http://example.org/a(b>",
        "?x < ?y && ?y > ?x",
    ],
)
def test_braces_and_parentheses_inside_strings_and_iris_are_fine(text: str) -> None:
    assert query(["?x isOn ?y"], filters=(text,)).filters == (text,)


# --- the SPARQL text ----------------------------------------------------------------------------


def test_the_sparql_text_of_a_find() -> None:
    q = query(["?x isOn TABLE", '?x hasColor "white"'], filters=("?x != :B_BOX",))

    sparql = q.sparql
    assert sparql.startswith("SELECT DISTINCT ?x WHERE {")
    assert "?x <http://kb.openrobots.org#isOn> <http://kb.openrobots.org#TABLE>" in sparql
    assert '"white"' in sparql
    assert "FILTER (?x != :B_BOX)" in sparql
    assert q.ask.startswith("ASK {")
    assert "FILTER (?x != :B_BOX)" in q.ask


def test_a_model_is_queried_over_the_tbox_and_its_own_facts() -> None:
    assert model_graphs("PATRICK") == [
        TBOX_GRAPH,
        TBOX_INFERRED_GRAPH,
        asserted_graph("PATRICK"),
        inferred_graph("PATRICK"),
    ]


# --- running queries on a store ------------------------------------------------------------------


@pytest.fixture(params=["oxigraph", "rdflib"])
def store(request: pytest.FixtureRequest) -> Iterator[Store]:
    opened: Store = RdflibStore() if request.param == "rdflib" else OxigraphStore(None)
    tx = Transaction()
    tx.add_triples(TBOX_GRAPH, [parse_statement("Box rdfs:subClassOf Container")])
    tx.add_triples(
        asserted_graph("myself"),
        [
            parse_statement("W_BOX isOn TABLE"),
            parse_statement("B_BOX isOn TABLE"),
            parse_statement('W_BOX hasColor "white"'),
            parse_statement('B_BOX hasColor "black"'),
        ],
    )
    tx.add_triples(inferred_graph("myself"), [parse_statement("W_BOX isAt TABLE")])
    tx.add_triples(asserted_graph("PATRICK"), [parse_statement("GREY_BOX isOn TABLE")])
    opened.commit(tx)
    yield opened
    opened.close()


def test_a_find_runs_over_asserted_inferred_and_tbox(store: Store) -> None:
    rows = run_find(store, "myself", query(["?x isOn TABLE", "?x isAt TABLE"]))
    assert [python_value(r["x"]) for r in rows] == ["W_BOX"]

    rows = run_find(store, "myself", query(["?c rdfs:subClassOf Container"]))
    assert [python_value(r["c"]) for r in rows] == ["Box"]


def test_a_find_sees_only_its_models_facts(store: Store) -> None:
    rows = run_find(store, "PATRICK", query(["?x isOn TABLE"]))
    assert [python_value(r["x"]) for r in rows] == ["GREY_BOX"]
    assert run_find(store, "BOB", query(["?x isOn TABLE"])) == []


def test_a_find_with_filters_runs(store: Store) -> None:
    rows = run_find(
        store,
        "myself",
        query(["?x hasColor ?c"], ["x"], ('regex(str(?c), "^bl")', "?x != :W_BOX")),
    )
    assert rows == [{"x": parse_statement("B_BOX a Box")[0]}]


def test_a_find_with_only_stars_binds_nothing(store: Store) -> None:
    assert run_find(store, "myself", query(["* isOn TABLE"])) == [{}]
    assert run_find(store, "myself", query(["* isIn TABLE"])) == []


def test_ask_runs(store: Store) -> None:
    assert run_ask(store, "myself", query(["?x isOn TABLE", '?x hasColor "black"']))
    assert not run_ask(store, "myself", query(["?x isIn TABLE"]))
    assert run_ask(store, "myself", query(["?x isOn TABLE"], filters=("?x = :B_BOX",)))
    assert not run_ask(store, "myself", query(["?x isOn TABLE"], filters=("?x = :GREY_BOX",)))


def test_a_filter_the_store_refuses_is_named(store: Store) -> None:
    q = query(["?x isOn ?y"], filters=("?x != ?y", "nosuchfunction(?x)", "?y = :TABLE"))

    with pytest.raises(FilterError) as raised:
        run_find(store, "myself", q)
    assert raised.value.detail["index"] == 1
    assert raised.value.detail["filter"] == "nosuchfunction(?x)"

    with pytest.raises(FilterError) as raised:
        run_ask(store, "myself", q)
    assert raised.value.detail["index"] == 1


def test_a_bare_name_in_a_filter_is_not_sparql(store: Store) -> None:
    with pytest.raises(FilterError) as raised:
        run_find(store, "myself", query(["?x isOn ?y"], filters=("?y = TABLE",)))
    assert raised.value.detail["filter"] == "?y = TABLE"
