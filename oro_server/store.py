"""The store seam: what the knowledge core needs from a quad store, and how it names its graphs.

The core keeps every fact in a named graph (one per model and origin, plus the TBox and the
metadata) and writes through :meth:`Store.commit` only: a :class:`Transaction` is built by the
caller and applied all-or-nothing. Reads are by graph (:meth:`Store.triples`) or SPARQL over a
union of graphs. :class:`~oro_server.oxigraph_store.OxigraphStore` is the real store (on disk or in
memory); :class:`~oro_server.rdflib_store.RdflibStore` is a second, simple one that the same
contract tests run against.

Graph names::

    urn:oro:tbox                          the ontology as loaded
    urn:oro:tbox/inferred                 what the reasoner derives from it
    urn:oro:meta                          the server's own bookkeeping
    urn:oro:model/{model}                 a model's asserted facts
    urn:oro:model/{model}/inferred        what the reasoner derives in that model
    urn:oro:model/{model}/history         that model's timeline

``{model}`` is the model name percent-quoted with no safe characters, so a ``/`` in a name cannot
make one model's graph look like another's.
"""

from __future__ import annotations

import enum
import functools
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from typing import Final, Protocol, runtime_checkable
from urllib.parse import quote, unquote

from pyoxigraph import BlankNode, Literal, NamedNode

from oro_server.exceptions import InvalidArgument
from oro_server.literals import canonical_literal
from oro_server.types import Term, Triple

TBOX_GRAPH: Final = NamedNode("urn:oro:tbox")
TBOX_INFERRED_GRAPH: Final = NamedNode("urn:oro:tbox/inferred")
META_GRAPH: Final = NamedNode("urn:oro:meta")

_MODEL_PREFIX: Final = "urn:oro:model/"


class GraphRole(enum.Enum):
    """Which of a model's graphs a graph name is."""

    ASSERTED = "asserted"
    INFERRED = "inferred"
    HISTORY = "history"


#: Graph names are asked for at every revision: each model's are made once (a bounded cache, so
#: that many short-lived models do not grow it without end).
_graph_names = functools.lru_cache(maxsize=4096)


@_graph_names
def asserted_graph(model: str) -> NamedNode:
    """The graph of a model's asserted facts: ``urn:oro:model/{quoted model}``."""
    return NamedNode(_MODEL_PREFIX + quote(model, safe=""))


@_graph_names
def inferred_graph(model: str) -> NamedNode:
    """The graph of what the reasoner derives in a model: ``urn:oro:model/{model}/inferred``."""
    return NamedNode(f"{_MODEL_PREFIX}{quote(model, safe='')}/inferred")


@_graph_names
def history_graph(model: str) -> NamedNode:
    """The graph of a model's timeline: ``urn:oro:model/{model}/history``."""
    return NamedNode(f"{_MODEL_PREFIX}{quote(model, safe='')}/history")


def parse_model_graph(graph: NamedNode) -> tuple[str, GraphRole] | None:
    """The model a graph belongs to and which of its graphs it is; ``None`` for another graph.

    The inverse of :func:`asserted_graph`, :func:`inferred_graph` and :func:`history_graph`, for
    finding the models again in a reopened store.
    """
    iri = graph.value
    if not iri.startswith(_MODEL_PREFIX):
        return None
    rest = iri[len(_MODEL_PREFIX) :]
    quoted, sep, suffix = rest.partition("/")
    if not sep:
        role = GraphRole.ASSERTED
    elif suffix == "inferred":
        role = GraphRole.INFERRED
    elif suffix == "history":
        role = GraphRole.HISTORY
    else:
        return None
    return unquote(quoted), role


@dataclass(slots=True)
class Transaction:
    """A change of several graphs, built by the caller and applied atomically by ``commit``.

    The store applies the three parts in this order: ``drop`` (whole graphs), then ``remove``, then
    ``add``. The builder methods keep that true to the order they are called in: removing a
    triple drops it from the pending additions, and dropping a graph forgets what was pending
    for it, so the transaction does what the calls, made one after the other, say.
    """

    add: dict[NamedNode, set[Triple]] = field(default_factory=dict)
    remove: dict[NamedNode, set[Triple]] = field(default_factory=dict)
    drop: set[NamedNode] = field(default_factory=set)

    def add_triples(self, graph: NamedNode, triples: Iterable[Triple]) -> None:
        self.add.setdefault(graph, set()).update(triples)

    def remove_triples(self, graph: NamedNode, triples: Iterable[Triple]) -> None:
        triples = set(triples)
        pending = self.add.get(graph)
        if pending:
            pending -= triples
        self.remove.setdefault(graph, set()).update(triples)

    def drop_graph(self, graph: NamedNode) -> None:
        self.add.pop(graph, None)
        self.remove.pop(graph, None)
        self.drop.add(graph)

    def copy(self) -> Transaction:
        """A transaction that does what this one does, sharing no set with it."""
        return Transaction(
            {graph: set(triples) for graph, triples in self.add.items()},
            {graph: set(triples) for graph, triples in self.remove.items()},
            set(self.drop),
        )

    def then(self, later: Transaction) -> None:
        """Make this transaction do what it does, then what ``later`` does: one commit of both
        (``later`` is left as it is). A triple ``later`` adds is no longer removed first."""
        for graph in later.drop:
            self.drop_graph(graph)
        for graph, triples in later.remove.items():
            self.remove_triples(graph, triples)
        for graph, triples in later.add.items():
            self.add_triples(graph, triples)
            removed = self.remove.get(graph)
            if removed:
                removed -= triples

    def __bool__(self) -> bool:
        return bool(self.drop) or any(self.add.values()) or any(self.remove.values())


@dataclass(slots=True)
class QueryResult:
    """The solutions of a SPARQL SELECT. An unbound variable is absent from its row."""

    variables: list[str]
    rows: list[dict[str, Term]]


class Store(Protocol):
    """A quad store as the knowledge core uses it. Graphs are named by ``NamedNode``s.

    What ``tests/oro_server/test_store_contract.py`` holds every implementation to, beyond the
    method docs:

    - a literal is kept as :func:`canonical_literal` gives it (``"01"^^xsd:int`` comes back as
      ``"1"^^xsd:integer``); a canonical literal comes back exactly;
    - blank nodes keep their identity across commits;
    - a query sees its ``default_graphs`` only: its default graph is their union, its ``GRAPH``
      clauses see them and no other graph, its ``FROM`` clauses are ignored. The union is a bag:
      a triple held by two of the graphs matches twice (write ``DISTINCT`` when it matters);
    - a query that does not parse raises :class:`InvalidArgument` ("invalid SPARQL: ...", with
      the query in ``detail``), as does a query of another form than the method runs.
    """

    def commit(self, tx: Transaction) -> None:
        """Apply ``tx`` all or nothing; durable once it returns when the store is on disk.

        Raises :class:`InvalidArgument` (before writing anything) for a malformed triple or
        graph name, :class:`~oro_server.exceptions.StorageError` when the backend fails.
        """
        ...

    def triples(self, graph: NamedNode) -> Iterator[Triple]:
        """Every triple of ``graph`` (none for a graph that does not exist)."""
        ...

    def count(self, graph: NamedNode) -> int:
        """How many triples ``graph`` holds."""
        ...

    def graphs(self) -> set[NamedNode]:
        """The graphs that hold at least one triple."""
        ...

    def select(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> QueryResult:
        """Run a SPARQL SELECT whose default graph is the union of ``default_graphs``.

        ``GRAPH`` clauses see ``named_graphs`` (by default the ``default_graphs``), and no other;
        relative IRIs in the query resolve against ``base_iri`` (where the query has no
        ``BASE`` of its own; without either, a relative IRI does not parse).

        Raises :class:`InvalidArgument` for a query that does not parse or is not a SELECT.
        """
        ...

    def ask(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> bool:
        """Run a SPARQL ASK over the union of ``default_graphs`` (the rest as :meth:`select`)."""
        ...

    def construct(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> list[Triple]:
        """Run a SPARQL CONSTRUCT or DESCRIBE over the union of ``default_graphs`` (the rest as
        :meth:`select`)."""
        ...

    def close(self) -> None:
        """Release the store (and its directory lock); it cannot be used afterwards."""
        ...


@runtime_checkable
class WorksInBackground(Protocol):
    """A store that does work of its own between commits (a flush of its write buffers)."""

    def idle(self) -> AbstractContextManager[None]:
        """While held, the store does no work in the background (a flush running is waited
        for first): what forking a process that reads the store needs."""
        ...


# --- helpers shared by the implementations -------------------------------------------------


def check_transaction(tx: Transaction) -> None:
    """Raise :class:`InvalidArgument` unless every graph name and triple of ``tx`` can be stored.

    Stores call it before writing anything, so a bad item leaves the store unchanged.
    """
    for graph in tx.drop:
        check_graph(graph)
    # one change often goes to many graphs (every agent's model): each triple is checked once
    checked: set[Triple] = set()
    for part in (tx.remove, tx.add):
        for graph, triples in part.items():
            check_graph(graph)
            unchecked = triples - checked if isinstance(triples, set | frozenset) else triples
            for triple in unchecked:
                check_triple(triple, graph)
            checked.update(unchecked)


def check_graph(graph: object) -> None:
    if not isinstance(graph, NamedNode):
        raise InvalidArgument(f"a graph is named by an IRI, not {graph!r}", graph=repr(graph))


def check_triple(triple: object, graph: NamedNode) -> None:
    if not isinstance(triple, tuple) or len(triple) != 3:
        raise InvalidArgument(
            f"not a triple: {triple!r} (in {graph})", graph=graph.value, triple=repr(triple)
        )
    s, p, o = triple
    reason = None
    if not isinstance(s, NamedNode | BlankNode):
        reason = f"the subject must be an IRI or a blank node, not {s!r}"
    elif not isinstance(p, NamedNode):
        reason = f"the predicate must be an IRI, not {p!r}"
    elif not isinstance(o, NamedNode | BlankNode | Literal):
        reason = f"the object must be an IRI, a blank node or a literal, not {o!r}"
    if reason is not None:
        raise InvalidArgument(
            f"cannot store {triple!r} in {graph}: {reason}",
            graph=graph.value,
            triple=repr(triple),
        )


def invalid_sparql(query: str, message: str) -> InvalidArgument:
    """The error for a query the backend refuses to parse."""
    return InvalidArgument(f"invalid SPARQL: {message}", query=query)


def wrong_query_form(query: str, expected: str, got: str) -> InvalidArgument:
    return InvalidArgument(f"expected a SPARQL {expected} query, got {got}", query=query)


__all__ = [
    "META_GRAPH",
    "TBOX_GRAPH",
    "TBOX_INFERRED_GRAPH",
    "GraphRole",
    "QueryResult",
    "Store",
    "Transaction",
    "WorksInBackground",
    "asserted_graph",
    "canonical_literal",
    "check_transaction",
    "history_graph",
    "inferred_graph",
    "parse_model_graph",
]
