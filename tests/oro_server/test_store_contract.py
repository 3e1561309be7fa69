"""The store contract: one suite, run against every :class:`~oro_server.store.Store`.

In the manner of rdflib running one graph suite over every store plugin, each test takes the
``store`` fixture, which is parametrized over the implementations. A test that only means
something for one of them says so with ``@only(...)``, which overrides the ``backend``
parameter.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import rdflib
from pyoxigraph import BaseDirection, BlankNode, Literal, NamedNode, Variable

from contracts.errors import BadRequest
from oro_server.exceptions import InvalidArgument, StorageError
from oro_server.namespaces import DEFAULT_PREFIXES, ORO, XSD
from oro_server.oxigraph_store import OxigraphStore
from oro_server.rdflib_store import RdflibStore
from oro_server.store import (
    META_GRAPH,
    TBOX_GRAPH,
    TBOX_INFERRED_GRAPH,
    GraphRole,
    Store,
    Transaction,
    asserted_graph,
    canonical_literal,
    history_graph,
    inferred_graph,
    parse_model_graph,
)
from oro_server.store_journal import JOURNAL_NAME
from oro_server.types import Triple

BACKENDS = ["oxigraph-memory", "oxigraph-disk", "oxigraph-write-behind", "rdflib"]


def only(*backends: str) -> pytest.MarkDecorator:
    """Run a contract test on some backends only."""
    return pytest.mark.parametrize("backend", backends)


@pytest.fixture(params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    name: str = request.param
    return name


def open_store(backend: str, path: Path) -> Store:
    if backend == "oxigraph-memory":
        return OxigraphStore(None)
    if backend == "oxigraph-disk":
        return OxigraphStore(path)
    if backend == "oxigraph-write-behind":
        return OxigraphStore(path, write_behind=True)
    if backend == "rdflib":
        return RdflibStore()
    raise AssertionError(backend)


@pytest.fixture
def store_path(tmp_path: Path) -> Path:
    return tmp_path / "store"


@pytest.fixture
def store(backend: str, store_path: Path) -> Iterator[Store]:
    opened = open_store(backend, store_path)
    yield opened
    opened.close()


# --- vocabulary --------------------------------------------------------------------------------


def ex(local: str) -> NamedNode:
    return NamedNode(ORO + local)


G1 = asserted_graph("robot")
G2 = inferred_graph("robot")
G3 = asserted_graph("human")
TYPE = NamedNode("http://www.w3.org/1999/02/22-rdf-syntax-ns#type")
BOX, TABLE, ON, COLOR = ex("Box"), ex("Table"), ex("isOn"), ex("hasColor")
B1, B2, T1 = ex("b1"), ex("b2"), ex("t1")


def tx_adding(graph: NamedNode, *triples: Triple) -> Transaction:
    tx = Transaction()
    tx.add_triples(graph, triples)
    return tx


def content(store: Store, graph: NamedNode) -> set[Triple]:
    return set(store.triples(graph))


def snapshot(store: Store) -> dict[NamedNode, set[Triple]]:
    return {graph: content(store, graph) for graph in store.graphs()}


# --- commit ------------------------------------------------------------------------------------


def test_a_commit_adds_triples_to_their_graphs(store: Store) -> None:
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX), (B1, ON, T1)])
    tx.add_triples(G3, [(T1, TYPE, TABLE)])
    store.commit(tx)

    assert content(store, G1) == {(B1, TYPE, BOX), (B1, ON, T1)}
    assert content(store, G3) == {(T1, TYPE, TABLE)}
    assert content(store, G2) == set()


def test_a_commit_removes_triples_from_their_graph_only(store: Store) -> None:
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX), (B2, TYPE, BOX)])
    tx.add_triples(G2, [(B1, TYPE, BOX)])
    store.commit(tx)

    removal = Transaction()
    removal.remove_triples(G1, [(B1, TYPE, BOX)])
    store.commit(removal)

    assert content(store, G1) == {(B2, TYPE, BOX)}
    assert content(store, G2) == {(B1, TYPE, BOX)}


def test_one_set_of_triples_given_to_several_graphs_reaches_each(store: Store) -> None:
    # one change in every agent's model: the same statements, blank nodes among them, added to
    # several graphs in one commit and removed from some of them in the next
    node = BlankNode("shared")
    same: set[Triple] = {(B1, TYPE, BOX), (node, ON, T1), (B2, COLOR, Literal("blue"))}
    tx = Transaction()
    for graph in (G1, G2, G3):
        tx.add_triples(graph, same)
    store.commit(tx)
    tx = Transaction()
    for graph in (G1, G3):
        tx.remove_triples(graph, same)
    tx.add_triples(G3, {(B1, TYPE, BOX)})
    store.commit(tx)
    assert content(store, G1) == set()
    assert content(store, G2) == same
    assert content(store, G3) == {(B1, TYPE, BOX)}


def test_removing_then_adding_the_same_triple_in_one_transaction_keeps_it(store: Store) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX)))

    tx = Transaction(add={G1: {(B1, TYPE, BOX), (B2, TYPE, BOX)}}, remove={G1: {(B1, TYPE, BOX)}})
    store.commit(tx)

    assert content(store, G1) == {(B1, TYPE, BOX), (B2, TYPE, BOX)}


def test_adding_a_present_triple_or_removing_an_absent_one_is_harmless(store: Store) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX)))

    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX)])
    tx.remove_triples(G1, [(B2, TYPE, BOX)])
    tx.remove_triples(G3, [(B2, TYPE, BOX)])
    store.commit(tx)

    assert snapshot(store) == {G1: {(B1, TYPE, BOX)}}


def test_dropping_a_graph_deletes_all_its_triples_and_nothing_else(store: Store) -> None:
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX), (B1, ON, T1)])
    tx.add_triples(G2, [(B1, TYPE, BOX)])
    store.commit(tx)

    drop = Transaction()
    drop.drop_graph(G1)
    drop.drop_graph(G3)  # a graph that does not exist
    store.commit(drop)

    assert snapshot(store) == {G2: {(B1, TYPE, BOX)}}
    assert store.count(G1) == 0


def test_a_drop_happens_before_the_additions_of_the_same_transaction(store: Store) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX), (B2, TYPE, BOX)))

    tx = Transaction(add={G1: {(T1, TYPE, TABLE)}}, drop={G1})
    store.commit(tx)

    assert content(store, G1) == {(T1, TYPE, TABLE)}


def test_graphs_lists_only_the_graphs_that_hold_triples(store: Store) -> None:
    assert store.graphs() == set()
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX)])
    tx.add_triples(G2, [(B1, TYPE, BOX)])
    tx.add_triples(TBOX_GRAPH, [(BOX, TYPE, ex("Class"))])
    store.commit(tx)
    assert store.graphs() == {G1, G2, TBOX_GRAPH}

    emptied = Transaction()
    emptied.remove_triples(G2, [(B1, TYPE, BOX)])
    emptied.drop_graph(TBOX_GRAPH)
    store.commit(emptied)
    assert store.graphs() == {G1}


def test_count_is_the_number_of_triples_in_the_graph(store: Store) -> None:
    triples = [(ex(f"box{i}"), TYPE, BOX) for i in range(25)]
    store.commit(tx_adding(G1, *triples))
    store.commit(tx_adding(G2, *triples[:3]))

    assert store.count(G1) == 25
    assert store.count(G2) == 3
    assert store.count(G3) == 0
    assert list(store.triples(G3)) == []


def test_an_empty_transaction_changes_nothing(store: Store) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX)))
    empty = Transaction(add={G2: set()}, remove={G1: set()})
    assert not empty
    store.commit(empty)
    assert snapshot(store) == {G1: {(B1, TYPE, BOX)}}


def test_blank_nodes_keep_their_identity(store: Store) -> None:
    a, b = BlankNode("a1"), BlankNode("a2")
    store.commit(tx_adding(G1, (a, TYPE, BOX), (a, ON, b), (b, TYPE, TABLE), (B1, ON, b)))
    assert content(store, G1) == {(a, TYPE, BOX), (a, ON, b), (b, TYPE, TABLE), (B1, ON, b)}

    removal = Transaction()
    removal.remove_triples(G1, [(a, ON, b), (B1, ON, b)])
    store.commit(removal)
    assert content(store, G1) == {(a, TYPE, BOX), (b, TYPE, TABLE)}

    rows = store.select("SELECT ?x WHERE { ?x a :Box }", [G1], DEFAULT_PREFIXES).rows
    assert rows == [{"x": a}]


def test_a_commit_writes_many_triples_with_and_without_blank_nodes(store: Store) -> None:
    triples: set[Triple] = set()
    for i in range(300):
        node = BlankNode(f"n{i}")
        triples |= {(ex(f"box{i}"), TYPE, BOX), (node, ON, ex(f"box{i}")), (ex("x"), COLOR, node)}
    store.commit(tx_adding(G1, *triples))
    assert content(store, G1) == triples

    removal = Transaction()
    removal.remove_triples(G1, triples)
    store.commit(removal)
    assert store.count(G1) == 0


# --- literals ----------------------------------------------------------------------------------

LITERALS = [
    Literal("plain"),
    Literal(""),
    Literal("bonjour", language="fr"),
    Literal("colour", language="en-gb"),
    Literal("-12", datatype=NamedNode(XSD + "integer")),
    Literal("1.5", datatype=NamedNode(XSD + "decimal")),
    Literal("true", datatype=NamedNode(XSD + "boolean")),
    Literal("2024-05-01T12:30:00Z", datatype=NamedNode(XSD + "dateTime")),
    Literal("not a number", datatype=NamedNode(XSD + "integer")),
    Literal("x", datatype=NamedNode("http://example.org/types#custom")),
    Literal('say "hi"\nthen \\ leave\ttab\r'),
    Literal("ünïcödé 日本語 🤖 \x01"),
    Literal("'single' {braces} <angle> . ; # not a comment"),
]


@pytest.mark.parametrize("literal", LITERALS, ids=repr)
def test_canonical_literals_round_trip_exactly(store: Store, literal: Literal) -> None:
    store.commit(tx_adding(G1, (B1, COLOR, literal)))

    assert content(store, G1) == {(B1, COLOR, literal)}
    rows = store.select(f"SELECT ?o WHERE {{ {B1} {COLOR} ?o }}", [G1]).rows
    assert rows == [{"o": literal}]
    assert store.construct("CONSTRUCT WHERE { ?s ?p ?o }", [G1]) == [(B1, COLOR, literal)]

    removal = Transaction()
    removal.remove_triples(G1, [(B1, COLOR, literal)])
    store.commit(removal)
    assert store.count(G1) == 0


def xsd(lexical: str, datatype: str) -> Literal:
    return Literal(lexical, datatype=NamedNode(XSD + datatype))


NON_CANONICAL = [
    (xsd("01", "integer"), xsd("1", "integer")),
    (xsd("+7", "int"), xsd("7", "integer")),
    (xsd("5", "nonNegativeInteger"), xsd("5", "integer")),
    (xsd("1.50", "decimal"), xsd("1.5", "decimal")),
    (xsd("1.0E0", "double"), xsd("1", "double")),
    (xsd("1", "boolean"), xsd("true", "boolean")),
    (xsd("PT60S", "duration"), xsd("PT1M", "duration")),
    (xsd("2024-05-01T12:30:00.000Z", "dateTime"), xsd("2024-05-01T12:30:00Z", "dateTime")),
]


@pytest.mark.parametrize(("given", "kept"), NON_CANONICAL, ids=repr)
def test_a_literal_is_kept_in_the_canonical_form_of_its_value(
    store: Store, given: Literal, kept: Literal
) -> None:
    assert canonical_literal(given) == kept
    store.commit(tx_adding(G1, (B1, COLOR, given)))
    assert content(store, G1) == {(B1, COLOR, kept)}

    removal = Transaction()
    removal.remove_triples(G1, [(B1, COLOR, given)])  # as given: the same value
    store.commit(removal)
    assert store.count(G1) == 0


@pytest.mark.parametrize("literal", LITERALS, ids=repr)
def test_canonical_literals_are_left_as_they_are(literal: Literal) -> None:
    assert canonical_literal(literal) == literal


RTL = Literal("مرحبا", language="ar", direction=BaseDirection.RTL)


@only("oxigraph-memory", "oxigraph-disk", "oxigraph-write-behind")
def test_oxigraph_keeps_the_base_direction_of_a_literal(store: Store) -> None:
    store.commit(tx_adding(G1, (B1, COLOR, RTL)))
    assert content(store, G1) == {(B1, COLOR, RTL)}


@only("rdflib")
def test_rdflib_refuses_a_literal_with_a_base_direction(store: Store) -> None:
    with pytest.raises(InvalidArgument, match="directional"):
        store.commit(Transaction(add={G1: {(B1, TYPE, BOX)}, G2: {(B1, COLOR, RTL)}}))
    assert store.graphs() == set()


def test_a_literal_in_a_query_matches_the_stored_literal(store: Store) -> None:
    store.commit(
        tx_adding(G1, (B1, COLOR, Literal("red")), (B2, COLOR, Literal("red", language="en")))
    )
    assert store.ask(f'ASK {{ {B1} {COLOR} "red" }}', [G1])
    assert store.ask(f'ASK {{ {B2} {COLOR} "red"@en }}', [G1])
    assert not store.ask(f'ASK {{ {B2} {COLOR} "red" }}', [G1])


# --- queries -----------------------------------------------------------------------------------


@pytest.fixture
def two_graphs(store: Store) -> Store:
    """b1 is a Box on t1 (asserted), t1 is a Table (inferred); b2 is a Box in another model."""
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX), (B1, ON, T1)])
    tx.add_triples(G2, [(T1, TYPE, TABLE)])
    tx.add_triples(G3, [(B2, TYPE, BOX), (B2, ON, T1)])
    store.commit(tx)
    return store


def test_select_joins_across_the_union_of_its_default_graphs(two_graphs: Store) -> None:
    query = "SELECT ?box ?table WHERE { ?box :isOn ?table . ?table a :Table }"
    result = two_graphs.select(query, [G1, G2], DEFAULT_PREFIXES)

    assert result.variables == ["box", "table"]
    assert result.rows == [{"box": B1, "table": T1}]


def test_select_sees_only_the_graphs_it_is_given(two_graphs: Store) -> None:
    query = "SELECT ?box WHERE { ?box a :Box }"
    assert two_graphs.select(query, [G1], DEFAULT_PREFIXES).rows == [{"box": B1}]
    assert two_graphs.select(query, [G3], DEFAULT_PREFIXES).rows == [{"box": B2}]
    assert two_graphs.select(query, [], DEFAULT_PREFIXES).rows == []
    both = two_graphs.select(query, [G1, G3], DEFAULT_PREFIXES).rows
    assert sorted(row["box"].value for row in both) == [B1.value, B2.value]


def test_from_clauses_do_not_widen_what_a_query_sees(two_graphs: Store) -> None:
    query = f"SELECT ?box FROM {G3} FROM NAMED {G3} WHERE {{ ?box a :Box }}"
    assert two_graphs.select(query, [G1], DEFAULT_PREFIXES).rows == [{"box": B1}]
    in_graph = f"ASK {{ GRAPH {G3} {{ ?box a :Box }} }}"
    assert not two_graphs.ask(in_graph, [G1], DEFAULT_PREFIXES)


def test_graph_clauses_see_the_default_graphs_only(two_graphs: Store) -> None:
    query = "SELECT ?g ?box WHERE { GRAPH ?g { ?box a :Box } }"
    assert two_graphs.select(query, [G1, G2], DEFAULT_PREFIXES).rows == [{"g": G1, "box": B1}]


def test_named_graphs_are_what_graph_clauses_see(two_graphs: Store) -> None:
    query = "SELECT ?g ?box WHERE { GRAPH ?g { ?box a :Box } }"
    rows = two_graphs.select(query, [G1], DEFAULT_PREFIXES, named_graphs=[G3]).rows
    assert rows == [{"g": G3, "box": B2}]
    assert two_graphs.select(query, [G1, G3], DEFAULT_PREFIXES, named_graphs=[]).rows == []
    union = "ASK { ?box a :Box . FILTER(?box = <" + B2.value + ">) }"
    assert not two_graphs.ask(union, [G1], DEFAULT_PREFIXES, named_graphs=[G3])
    assert not two_graphs.ask(union, [], DEFAULT_PREFIXES, named_graphs=[G3])


def test_relative_iris_resolve_against_the_base(two_graphs: Store) -> None:
    query = "CONSTRUCT { <s> <p> <o> } WHERE {}"
    base = "http://example.org/models/m/sparql"
    triples = two_graphs.construct(query, [G1], DEFAULT_PREFIXES, base_iri=base)
    at = "http://example.org/models/m/"
    assert triples == [(NamedNode(at + "s"), NamedNode(at + "p"), NamedNode(at + "o"))]
    found = "SELECT ?box WHERE { ?box a <#Box> }"  # ORO is http://kb.openrobots.org#
    assert two_graphs.select(found, [G1], base_iri=ORO.rstrip("#")).rows == [{"box": B1}]


def test_a_graph_listed_twice_is_queried_once(two_graphs: Store) -> None:
    query = "SELECT ?box WHERE { ?box a :Box }"
    assert two_graphs.select(query, [G1, G1], DEFAULT_PREFIXES).rows == [{"box": B1}]


def test_unbound_optional_variables_are_absent_from_rows(two_graphs: Store) -> None:
    query = "SELECT ?box ?color WHERE { ?box a :Box OPTIONAL { ?box :hasColor ?color } }"
    result = two_graphs.select(query, [G1], DEFAULT_PREFIXES)

    assert result.variables == ["box", "color"]
    assert result.rows == [{"box": B1}]


def test_select_without_prefixes_needs_full_iris(two_graphs: Store) -> None:
    query = f"SELECT ?box WHERE {{ ?box {TYPE} {BOX} }}"
    assert two_graphs.select(query, [G1]).rows == [{"box": B1}]
    with pytest.raises(InvalidArgument):
        two_graphs.select("SELECT ?box WHERE { ?box a :Box }", [G1])


def test_select_computes_values(two_graphs: Store) -> None:
    query = "SELECT (COUNT(?box) AS ?n) (STR(:b1) AS ?s) WHERE { ?box a :Box }"
    rows = two_graphs.select(query, [G1, G3], DEFAULT_PREFIXES).rows
    assert rows == [
        {"n": Literal("2", datatype=NamedNode(XSD + "integer")), "s": Literal(ORO + "b1")}
    ]


def test_a_triple_in_two_default_graphs_matches_once_per_graph(store: Store) -> None:
    # The union is a bag, not an RDF merge, on both backends: write DISTINCT when it matters.
    store.commit(Transaction(add={G1: {(B1, TYPE, BOX)}, G2: {(B1, TYPE, BOX)}}))
    query = "SELECT ?box WHERE { ?box a :Box }"
    assert store.select(query, [G1, G2], DEFAULT_PREFIXES).rows == [{"box": B1}] * 2
    distinct = "SELECT DISTINCT ?box WHERE { ?box a :Box }"
    assert store.select(distinct, [G1, G2], DEFAULT_PREFIXES).rows == [{"box": B1}]


def test_ask_tells_whether_the_pattern_holds_in_the_union(two_graphs: Store) -> None:
    query = "ASK { :b1 :isOn ?t . ?t a :Table }"
    assert two_graphs.ask(query, [G1, G2], DEFAULT_PREFIXES) is True
    assert two_graphs.ask(query, [G1], DEFAULT_PREFIXES) is False


def test_construct_builds_triples_from_the_union(two_graphs: Store) -> None:
    query = "CONSTRUCT { ?table :supports ?box } WHERE { ?box :isOn ?table . ?table a :Table }"
    triples = two_graphs.construct(query, [G1, G2], DEFAULT_PREFIXES)
    assert triples == [(T1, ex("supports"), B1)]


def test_describe_returns_triples_about_the_resource(two_graphs: Store) -> None:
    triples = two_graphs.construct("DESCRIBE :b1", [G1, G2], DEFAULT_PREFIXES)
    assert set(triples) == {(B1, TYPE, BOX), (B1, ON, T1)}


BAD_QUERIES = [
    "SELEC ?x WHERE { ?x ?p ?o }",
    "SELECT ?x WHERE { ?x ?p ?o ",
    "SELECT ?x WHERE { ?x a undeclared:Thing }",
    "INSERT DATA { <urn:a> <urn:b> <urn:c> }",
]


@pytest.mark.parametrize("query", BAD_QUERIES)
@pytest.mark.parametrize("method", ["select", "ask", "construct"])
def test_a_bad_query_is_refused_and_changes_nothing(
    two_graphs: Store, method: str, query: str
) -> None:
    before = snapshot(two_graphs)
    run: Callable[..., Any] = getattr(two_graphs, method)

    with pytest.raises(InvalidArgument) as raised:
        run(query, [G1, G2], DEFAULT_PREFIXES)

    assert isinstance(raised.value, BadRequest)
    assert raised.value.message.startswith("invalid SPARQL: ")
    assert raised.value.detail["query"] == query
    assert snapshot(two_graphs) == before


@pytest.mark.parametrize(
    ("method", "query"),
    [
        ("select", "ASK { ?s ?p ?o }"),
        ("select", "CONSTRUCT WHERE { ?s ?p ?o }"),
        ("ask", "SELECT * WHERE { ?s ?p ?o }"),
        ("construct", "SELECT * WHERE { ?s ?p ?o }"),
        ("construct", "ASK { ?s ?p ?o }"),
    ],
)
def test_a_query_of_the_wrong_form_is_refused(two_graphs: Store, method: str, query: str) -> None:
    run: Callable[..., Any] = getattr(two_graphs, method)
    with pytest.raises(InvalidArgument, match="expected a SPARQL"):
        run(query, [G1])


# --- atomicity ---------------------------------------------------------------------------------

INVALID_TRIPLES: list[Any] = [
    (Literal("a literal"), TYPE, BOX),
    (B1, Literal("a literal"), BOX),
    (B1, BlankNode("p"), BOX),
    (B1, TYPE, Variable("x")),
    (B1, TYPE),
    "not a triple",
]


@pytest.mark.parametrize("bad", INVALID_TRIPLES, ids=repr)
def test_a_transaction_with_an_invalid_triple_writes_nothing(store: Store, bad: Any) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX), (B2, TYPE, BOX)))
    before = snapshot(store)

    tx = Transaction()
    tx.drop_graph(G1)
    tx.remove_triples(G1, [(B2, TYPE, BOX)])
    tx.add_triples(G2, [(T1, TYPE, TABLE), (BlankNode("fresh"), TYPE, TABLE)])
    tx.add.setdefault(G3, set()).add(bad)

    with pytest.raises(InvalidArgument):
        store.commit(tx)
    assert snapshot(store) == before


def test_an_invalid_triple_in_the_removals_writes_nothing(store: Store) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX)))
    bad: Any = (Literal("x"), TYPE, BOX)
    tx = Transaction(add={G2: {(T1, TYPE, TABLE)}}, remove={G1: {(B1, TYPE, BOX), bad}})

    with pytest.raises(InvalidArgument):
        store.commit(tx)
    assert snapshot(store) == {G1: {(B1, TYPE, BOX)}}


@pytest.mark.parametrize("graph", [BlankNode("g"), Literal("g"), "urn:g"], ids=repr)
def test_a_graph_not_named_by_an_iri_is_refused(store: Store, graph: Any) -> None:
    with pytest.raises(InvalidArgument):
        store.commit(Transaction(add={G1: {(B1, TYPE, BOX)}, graph: {(B1, TYPE, BOX)}}))
    with pytest.raises(InvalidArgument):
        store.commit(Transaction(add={G1: {(B1, TYPE, BOX)}}, drop={graph}))
    assert store.graphs() == set()


@only("rdflib")
def test_rdflib_store_undoes_a_commit_that_fails_halfway(
    store: Store, monkeypatch: pytest.MonkeyPatch
) -> None:
    store.commit(tx_adding(G1, (B1, TYPE, BOX), (B2, TYPE, BOX)))
    before = snapshot(store)
    real_add = rdflib.Graph.add
    calls = 0

    def failing_add(self: rdflib.Graph, triple: Any) -> rdflib.Graph:
        nonlocal calls
        calls += 1
        if calls == 3:
            raise OSError("disk on fire")
        return real_add(self, triple)

    monkeypatch.setattr(rdflib.Graph, "add", failing_add)
    tx = Transaction()
    tx.remove_triples(G1, [(B1, TYPE, BOX)])
    tx.add_triples(G2, [(ex(f"t{i}"), TYPE, TABLE) for i in range(5)])

    with pytest.raises(OSError, match="disk on fire"):
        store.commit(tx)
    assert snapshot(store) == before


# --- lifecycle and durability -------------------------------------------------------------------


def test_a_closed_store_refuses_to_work(store: Store) -> None:
    store.close()
    with pytest.raises(StorageError):
        store.commit(tx_adding(G1, (B1, TYPE, BOX)))
    with pytest.raises(StorageError):
        store.graphs()
    with pytest.raises(StorageError):
        store.select("SELECT * WHERE { ?s ?p ?o }", [G1])
    store.close()  # closing twice is harmless


DURABLE: set[Triple] = {
    (B1, TYPE, BOX),
    (BlankNode("kept"), ON, T1),
    (B1, COLOR, Literal('a "quoted"\nline', language="en")),
}


@only("oxigraph-disk", "oxigraph-write-behind")
def test_a_reopened_disk_store_keeps_the_committed_data(store: Store, store_path: Path) -> None:
    store.commit(tx_adding(G1, *DURABLE))
    store.commit(tx_adding(G2, (T1, TYPE, TABLE)))
    store.close()

    reopened = OxigraphStore(store_path)
    try:
        assert snapshot(reopened) == {G1: DURABLE, G2: {(T1, TYPE, TABLE)}}
    finally:
        reopened.close()


def test_a_disk_store_flushes_its_write_buffers_to_disk_every_so_many_commits(
    store_path: Path,
) -> None:
    store = OxigraphStore(store_path, flush_every_commits=3)
    tables: list[int] = []
    try:
        for i in range(3):
            store.commit(tx_adding(G1, (NamedNode(f"urn:t:b{i}"), TYPE, BOX)))
            tables.append(len(list(store_path.glob("*.sst"))))
    finally:
        store.close()

    # RocksDB writes a table file per index on each flush: the third commit's flush adds them
    assert tables[0] == tables[1] < tables[2]


def test_a_disk_store_flushes_once_its_commits_have_written_so_many_quads(
    store_path: Path,
) -> None:
    store = OxigraphStore(store_path, flush_every_quads=5)
    tables: list[int] = []
    try:
        # two quads, two more (4: no flush yet), then three (7: the flush)
        for size in (2, 2, 3):
            tx = Transaction()
            tx.add_triples(G1, [(NamedNode(f"urn:t:q{size}_{i}"), TYPE, BOX) for i in range(size)])
            store.commit(tx)
            tables.append(len(list(store_path.glob("*.sst"))))
    finally:
        store.close()

    assert tables[0] == tables[1] < tables[2]


def test_a_flush_interval_below_one_commit_is_refused(store_path: Path) -> None:
    with pytest.raises(InvalidArgument) as refused:
        OxigraphStore(store_path, flush_every_commits=0)
    assert refused.value.detail == {"field": "flush_every_commits"}
    with pytest.raises(InvalidArgument) as refused:
        OxigraphStore(store_path, flush_every_quads=0)
    assert refused.value.detail == {"field": "flush_every_quads"}


CHILD = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from pyoxigraph import BlankNode, Literal, NamedNode
    from oro_server.oxigraph_store import OxigraphStore
    from oro_server.store import Transaction

    g = NamedNode(sys.argv[2])
    behind = sys.argv[3] == "oxigraph-write-behind"
    store = OxigraphStore(Path(sys.argv[1]), write_behind=behind)
    if behind:
        class Never:
            def set(self):
                pass
        store._behind._wake = Never()  # the applier never runs: the journal alone has them
    first = Transaction()
    first.add_triples(g, [
        (NamedNode("urn:t:a"), NamedNode("urn:t:p"), Literal("gone")),
        (NamedNode("urn:t:a"), NamedNode("urn:t:p"), Literal("kept")),
    ])
    store.commit(first)
    second = Transaction()
    second.remove_triples(g, [(NamedNode("urn:t:a"), NamedNode("urn:t:p"), Literal("gone"))])
    second.add_triples(g, [(BlankNode("b"), NamedNode("urn:t:p"), Literal("also kept"))])
    store.commit(second)
    print("committed", flush=True)
    time.sleep(60)
    """
)


@only("oxigraph-disk", "oxigraph-write-behind")
def test_a_commit_survives_the_process_being_killed(
    store: Store, store_path: Path, backend: str
) -> None:
    store.close()  # the child takes the directory's lock
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(store_path), G1.value, backend],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout is not None
        line = child.stdout.readline()
        assert line == "committed\n", child.stderr.read() if child.stderr else line
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == -signal.SIGKILL
    if backend == "oxigraph-write-behind":  # acknowledged, not yet in the graphs
        assert (store_path / JOURNAL_NAME).stat().st_size > 0

    reopened = OxigraphStore(store_path)
    try:
        p = NamedNode("urn:t:p")
        assert content(reopened, G1) == {
            (NamedNode("urn:t:a"), p, Literal("kept")),
            (BlankNode("b"), p, Literal("also kept")),
        }
    finally:
        reopened.close()


@only("oxigraph-disk", "oxigraph-write-behind")
def test_opening_a_store_that_is_already_open_is_a_storage_error(
    store: Store, store_path: Path
) -> None:
    with pytest.raises(StorageError):
        OxigraphStore(store_path)


def test_a_disk_store_whose_parent_folders_do_not_exist_yet_makes_them(tmp_path: Path) -> None:
    # a fresh machine has no user data directory yet: the embedded default must still open
    path = tmp_path / "share" / "oro-shoes" / "kb"
    store = OxigraphStore(path)
    try:
        assert path.is_dir()
    finally:
        store.close()


def test_a_store_path_under_a_file_is_a_storage_error(tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("")
    with pytest.raises(StorageError, match="a-file"):
        OxigraphStore(tmp_path / "a-file" / "kb")


# --- the transaction builder (no store) -------------------------------------------------------


def test_removing_a_pending_addition_cancels_it() -> None:
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX), (B2, TYPE, BOX)])
    tx.remove_triples(G1, [(B1, TYPE, BOX)])
    assert tx.add == {G1: {(B2, TYPE, BOX)}}
    assert tx.remove == {G1: {(B1, TYPE, BOX)}}


def test_dropping_a_graph_forgets_what_was_pending_for_it() -> None:
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX)])
    tx.remove_triples(G1, [(B2, TYPE, BOX)])
    tx.add_triples(G2, [(B1, TYPE, BOX)])
    tx.drop_graph(G1)
    tx.add_triples(G1, [(T1, TYPE, TABLE)])
    assert tx == Transaction(add={G1: {(T1, TYPE, TABLE)}, G2: {(B1, TYPE, BOX)}}, drop={G1})


def test_a_transaction_then_another_does_what_both_do_in_turn() -> None:
    first = Transaction()
    first.add_triples(G1, [(B1, TYPE, BOX), (B2, TYPE, BOX)])
    first.remove_triples(G1, [(T1, TYPE, TABLE)])
    first.add_triples(G2, [(B1, TYPE, BOX)])
    later = Transaction()
    later.remove_triples(G1, [(B2, TYPE, BOX)])
    later.add_triples(G1, [(T1, TYPE, TABLE)])
    later.drop_graph(G2)
    first.then(later)
    assert first == Transaction(
        add={G1: {(B1, TYPE, BOX), (T1, TYPE, TABLE)}},
        remove={G1: {(B2, TYPE, BOX)}},
        drop={G2},
    )
    assert later.add == {G1: {(T1, TYPE, TABLE)}}  # left as it was


def test_a_copy_of_a_transaction_does_the_same_and_shares_no_set() -> None:
    tx = Transaction()
    tx.add_triples(G1, [(B1, TYPE, BOX)])
    tx.remove_triples(G2, [(B2, TYPE, BOX)])
    tx.drop_graph(G3)
    copy = tx.copy()
    assert copy == tx
    copy.add_triples(G1, [(T1, TYPE, TABLE)])
    copy.remove_triples(G2, [(B1, TYPE, BOX)])
    copy.drop_graph(G1)
    assert tx == Transaction(add={G1: {(B1, TYPE, BOX)}}, remove={G2: {(B2, TYPE, BOX)}}, drop={G3})


def test_a_transaction_is_true_when_it_changes_something() -> None:
    assert not Transaction()
    assert not Transaction(add={G1: set()})
    assert Transaction(drop={G1})
    assert tx_adding(G1, (B1, TYPE, BOX))


# --- graph naming ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "model", ["robot", "human/with/slashes", "ünï cödé 🤖", "a%2Fb", "", "x?#"]
)
def test_model_graph_names_are_iris_that_give_the_model_back(model: str) -> None:
    graphs = {
        asserted_graph(model): GraphRole.ASSERTED,
        inferred_graph(model): GraphRole.INFERRED,
        history_graph(model): GraphRole.HISTORY,
    }
    assert len(graphs) == 3
    for graph, role in graphs.items():
        assert graph.value.startswith("urn:oro:model/")
        NamedNode(graph.value)  # a valid IRI
        assert parse_model_graph(graph) == (model, role)


def test_model_graph_names_cannot_collide() -> None:
    assert asserted_graph("x/inferred") != inferred_graph("x")
    assert inferred_graph("a/b") != inferred_graph("a")
    assert asserted_graph("robot").value == "urn:oro:model/robot"
    assert inferred_graph("my model").value == "urn:oro:model/my%20model/inferred"
    assert history_graph("a/b").value == "urn:oro:model/a%2Fb/history"


def test_other_graphs_belong_to_no_model() -> None:
    for graph in [TBOX_GRAPH, TBOX_INFERRED_GRAPH, META_GRAPH, NamedNode("urn:oro:model/x/y")]:
        assert parse_model_graph(graph) is None
