"""A second, simple :class:`~oro_server.store.Store`: an in-memory rdflib ``Dataset``.

It exists so the store contract is tested against two implementations, and as a reference for
what the contract means. Terms cross the seam through :func:`to_rdflib` and :func:`from_rdflib`.
A pyoxigraph plain literal has the datatype ``xsd:string`` where rdflib's ``Literal("x")`` has
none; the converters map one to the other so that a round trip gives back an equal term.

For one contract with oxigraph, a commit stores literals as
:func:`~oro_server.store.canonical_literal` gives them, ``GRAPH`` clauses see the query's
default graphs and ``FROM`` clauses are ignored.

Atomicity: a commit checks and converts everything first, then applies it while logging each
change, and undoes the logged changes if applying fails.
"""

from __future__ import annotations

from collections.abc import Generator, Iterator, Mapping, Sequence
from typing import Any, Final

import rdflib
from pyoxigraph import BlankNode, Literal, NamedNode
from rdflib.graph import Graph, ReadOnlyGraphAggregate
from rdflib.plugins.sparql.algebra import translateQuery, traverse
from rdflib.plugins.sparql.parser import parseQuery
from rdflib.plugins.sparql.parserutils import CompValue
from rdflib.plugins.sparql.sparql import Query
from rdflib.term import Node

from oro_server.exceptions import InvalidArgument, StorageError
from oro_server.namespaces import XSD
from oro_server.store import (
    QueryResult,
    Transaction,
    canonical_literal,
    check_graph,
    check_transaction,
    invalid_sparql,
    wrong_query_form,
)
from oro_server.types import Term, Triple

RdflibTerm = rdflib.URIRef | rdflib.BNode | rdflib.Literal
RdflibTriple = tuple[RdflibTerm, RdflibTerm, RdflibTerm]

_XSD_STRING: Final = XSD + "string"
_XSD_STRING_NODE: Final = NamedNode(_XSD_STRING)

_QUERY_FORMS: Final = {
    "SelectQuery": "a SELECT",
    "AskQuery": "an ASK",
    "ConstructQuery": "a CONSTRUCT",
    "DescribeQuery": "a DESCRIBE",
}


def to_rdflib(term: Term) -> RdflibTerm:
    """A pyoxigraph term as the rdflib term that :func:`from_rdflib` maps back to it."""
    if isinstance(term, NamedNode):
        return rdflib.URIRef(term.value)
    if isinstance(term, BlankNode):
        return rdflib.BNode(term.value)
    if term.direction is not None:
        raise InvalidArgument(
            f"rdflib cannot store the directional literal {term}", literal=str(term)
        )
    if term.language is not None:
        return rdflib.Literal(term.value, lang=term.language)
    datatype = term.datatype.value
    if datatype == _XSD_STRING:
        return rdflib.Literal(term.value)
    # normalize=False keeps the lexical form as given ("01" stays "01")
    return rdflib.Literal(term.value, datatype=rdflib.URIRef(datatype), normalize=False)


def from_rdflib(node: object) -> Term:
    """An rdflib term as a pyoxigraph term (a plain rdflib literal becomes an ``xsd:string``)."""
    if isinstance(node, rdflib.URIRef):
        return NamedNode(str(node))
    if isinstance(node, rdflib.BNode):
        return BlankNode(str(node))
    if isinstance(node, rdflib.Literal):
        if node.language is not None:
            return Literal(str(node), language=node.language)
        if node.datatype is None:
            return Literal(str(node), datatype=_XSD_STRING_NODE)
        return Literal(str(node), datatype=NamedNode(str(node.datatype)))
    raise InvalidArgument(f"not an RDF term: {node!r}")


class RdflibStore:
    """A :class:`~oro_server.store.Store` over an in-memory rdflib ``Dataset``."""

    def __init__(self) -> None:
        self._dataset: rdflib.Dataset | None = rdflib.Dataset()

    def __repr__(self) -> str:
        return f"RdflibStore({'closed' if self._dataset is None else 'memory'})"

    # --- writing -----------------------------------------------------------------------------

    def commit(self, tx: Transaction) -> None:
        dataset = self._open()
        check_transaction(tx)
        # convert everything before touching the dataset: a bad term fails here, harmlessly
        drops = [self._graph(graph) for graph in tx.drop]
        removes = [
            (self._graph(graph), [_triple_to_rdflib(t) for t in triples])
            for graph, triples in tx.remove.items()
        ]
        adds = [
            (self._graph(graph), [_triple_to_rdflib(t) for t in triples])
            for graph, triples in tx.add.items()
        ]
        applied: list[
            tuple[Graph, tuple[Node, Node, Node], bool]
        ] = []  # (graph, triple, was added)
        try:
            for graph in drops:
                for triple in list(graph):
                    graph.remove(triple)
                    applied.append((graph, triple, False))
            for graph, triples in removes:
                for triple in triples:
                    if triple in graph:
                        graph.remove(triple)
                        applied.append((graph, triple, False))
            for graph, triples in adds:
                target = dataset.graph(graph.identifier)  # registers the graph
                for triple in triples:
                    if triple not in target:
                        target.add(triple)
                        applied.append((target, triple, True))
        except BaseException:
            for graph, triple, was_added in reversed(applied):
                if was_added:
                    graph.remove(triple)
                else:
                    graph.add(triple)
            raise

    # --- reading -----------------------------------------------------------------------------

    def triples(self, graph: NamedNode) -> Iterator[Triple]:
        self._open()
        check_graph(graph)
        # a snapshot: a commit while the caller iterates does not disturb the iteration
        content = list(self._graph(graph))
        return ((from_rdflib(s), from_rdflib(p), from_rdflib(o)) for s, p, o in content)

    def count(self, graph: NamedNode) -> int:
        self._open()
        check_graph(graph)
        return len(self._graph(graph))

    def graphs(self) -> set[NamedNode]:
        dataset = self._open()
        default = rdflib.graph.DATASET_DEFAULT_GRAPH_ID
        return {
            NamedNode(str(graph.identifier))
            for graph in dataset.graphs()
            if graph.identifier != default
            and isinstance(graph.identifier, rdflib.URIRef)
            and len(graph) > 0
        }

    def select(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> QueryResult:
        result = self._query(
            query, default_graphs, prefixes, "SelectQuery", "SELECT", named_graphs, base_iri
        )
        variables = [str(v) for v in result.vars or ()]
        rows: list[dict[str, Term]] = []
        for solution in result.bindings:
            rows.append(
                {
                    str(variable): from_rdflib(value)
                    for variable, value in solution.items()
                    if value is not None
                }
            )
        return QueryResult(variables, rows)

    def ask(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> bool:
        result = self._query(
            query, default_graphs, prefixes, "AskQuery", "ASK", named_graphs, base_iri
        )
        return bool(result.askAnswer)

    def construct(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> list[Triple]:
        result = self._query(
            query,
            default_graphs,
            prefixes,
            ("ConstructQuery", "DescribeQuery"),
            "CONSTRUCT or DESCRIBE",
            named_graphs,
            base_iri,
        )
        graph = result.graph
        if graph is None:
            return []
        return [(from_rdflib(s), from_rdflib(p), from_rdflib(o)) for s, p, o in graph]

    def _query(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None,
        forms: str | tuple[str, ...],
        expected: str,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> rdflib.query.Result:
        self._open()
        for graph in (*default_graphs, *(named_graphs or ())):
            check_graph(graph)
        prepared = _prepare(query, prefixes, base_iri)
        name = prepared.algebra.name
        if name not in ((forms,) if isinstance(forms, str) else forms):
            raise wrong_query_form(query, expected, _QUERY_FORMS.get(name, name))
        # the graphs are the caller's to choose, as with oxigraph: FROM and FROM NAMED are
        # ignored (rdflib would otherwise fetch them from the web)
        prepared.algebra["datasetClause"] = None
        graphs = [self._graph(graph) for graph in dict.fromkeys(default_graphs)]
        named = (
            graphs
            if named_graphs is None
            else [self._graph(graph) for graph in dict.fromkeys(named_graphs)]
        )
        union: Graph = _Union(graphs, named)
        try:
            return union.query(prepared)
        except OSError as e:
            raise StorageError(f"cannot query: {e}") from e

    # --- lifecycle ---------------------------------------------------------------------------

    def close(self) -> None:
        self._dataset = None

    def _open(self) -> rdflib.Dataset:
        if self._dataset is None:
            raise StorageError("the store is closed")
        return self._dataset

    def _graph(self, graph: NamedNode) -> Graph:
        """A view of one named graph (it does not register the graph in the dataset)."""
        return Graph(store=self._open().store, identifier=rdflib.URIRef(graph.value))


class _Union(ReadOnlyGraphAggregate):
    """The union of some named graphs, and the named graphs ``GRAPH`` clauses see (no other)."""

    def __init__(self, graphs: list[Graph], named: list[Graph]) -> None:
        super().__init__(graphs or [Graph()])
        self.named = named

    def contexts(self, triple: Any = None) -> Generator[Graph, None, None]:
        for graph in self.named:
            if triple is None or triple in graph:
                yield graph

    def get_context(self, identifier: Any, quoted: bool = False, base: str | None = None) -> Graph:
        for graph in self.named:
            if graph.identifier == identifier:
                return graph
        return Graph(identifier=identifier)  # not one of the given graphs: empty


def _triple_to_rdflib(triple: Triple) -> RdflibTriple:
    """A triple to store: its literal canonicalized as oxigraph does, for one contract."""
    s, p, o = triple
    if isinstance(o, Literal):
        o = canonical_literal(o)
    return (to_rdflib(s), to_rdflib(p), to_rdflib(o))


def _prepare(query: str, prefixes: Mapping[str, str] | None, base_iri: str | None) -> Query:
    try:
        parsed = parseQuery(query)
        if prefixes:
            parsed[1] = traverse(parsed[1], visitPost=_PrefixResolver(parsed[0], prefixes))
        return translateQuery(parsed, base=base_iri)
    # rdflib raises pyparsing's ParseException, but a bare Exception for an unknown prefix
    except Exception as e:  # parsing only: any failure is a bad query
        raise invalid_sparql(query, str(e)) from e


class _PrefixResolver:
    """Expands the prefixed names that use the given prefixes (and that the query does not
    declare itself). rdflib's own ``initNs`` keeps one prefix per namespace, so it would lose
    ``:`` or ``oro:`` of ORO's default prefixes, which share one."""

    def __init__(self, prologue: Any, prefixes: Mapping[str, str]) -> None:
        declared = {d.prefix or "" for d in prologue if d.name == "PrefixDecl"}
        self.prefixes = {p: ns for p, ns in prefixes.items() if p not in declared}

    def __call__(self, node: object) -> rdflib.URIRef | None:
        if isinstance(node, CompValue) and node.name == "pname":
            namespace = self.prefixes.get(node.prefix or "")
            if namespace is not None:
                return rdflib.URIRef(namespace + (node.localname or ""))
        return None  # keep the node
