"""The real store: pyoxigraph, on disk (RocksDB) or in memory.

A :class:`~oro_server.store.Transaction` that only adds (what most revisions are) is written with
``Store.extend``, which oxigraph applies in one transaction, with the quads as they are (no text
to write and parse back). Any other becomes ONE SPARQL update request, which oxigraph also runs in
one transaction; either way a commit is all or nothing::

    DROP SILENT GRAPH <g> ;
    DELETE DATA { GRAPH <g> { ... } } ;
    DELETE { GRAPH ?g { ?S ?p ?O } } WHERE { VALUES ... } ;   # triples with blank nodes
    INSERT DATA { GRAPH <g> { ... } } ;
    INSERT { GRAPH ?g { ?S ?p ?O } } WHERE { VALUES ... }     # triples with blank nodes

Terms are written with ``str(term)``, their N-Triples form. Blank nodes need the ``WHERE`` form:
SPARQL gives a blank node written in ``INSERT DATA`` a fresh identity and forbids it in
``DELETE DATA``, so a triple that holds one is passed as a ``VALUES`` row carrying the blank
node's id as a string, which a custom function (``<urn:oro:fn:bnode>``) turns back into that very
blank node while the update runs.

oxigraph keeps the XSD literals it understands by value, in canonical form (see
:func:`~oro_server.store.canonical_literal`).

Durability: oxigraph commits each transaction to RocksDB's write-ahead log before returning (with
the default write options: log on, no fsync), so a commit survives the process being killed. It
does not promise to survive a power cut or an OS crash; :meth:`OxigraphStore.close` flushes.
With ``write_behind``, a commit is acknowledged once its record is in the store's journal, with
the same promise, and written into the graphs by a thread of its own
(:mod:`oro_server.store_journal`).
RocksDB keeps every change since its last flush in memory too, in write buffers of each index
that it flushes only when they fill: the store flushes them itself every ``flush_every_commits``
commits or ``flush_every_quads`` quads written, which bounds that memory and keeps writes fast
(RocksDB keeps every version of a key until a flush: a statement that comes and goes at every
frame makes each write slower as they fill).
"""

from __future__ import annotations

import contextlib
import logging
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Final, cast

import pyoxigraph
from pyoxigraph import BlankNode, DefaultGraph, Literal, NamedNode

from oro_server.exceptions import InvalidArgument, StorageError
from oro_server.store import (
    QueryResult,
    Transaction,
    check_graph,
    check_transaction,
    invalid_sparql,
    wrong_query_form,
)
from oro_server.store_journal import JOURNAL_NAME, Journal, Record, WriteBehind, read_records
from oro_server.types import Term, Triple

_log = logging.getLogger(__name__)
_BNODE_FUNCTION: Final = NamedNode("urn:oro:fn:bnode")


def _bnode_from_id(blank_node_id: object) -> BlankNode | None:
    if isinstance(blank_node_id, Literal):
        return BlankNode(blank_node_id.value)
    return None


_CustomFunction = Callable[..., NamedNode | BlankNode | Literal | pyoxigraph.Triple | None]
_CUSTOM_FUNCTIONS: Final[dict[NamedNode, _CustomFunction]] = {_BNODE_FUNCTION: _bnode_from_id}
_COUNT: Final = "SELECT (COUNT(*) AS ?n) WHERE {{ GRAPH {graph} {{ ?s ?p ?o }} }}"


class OxigraphStore:
    """A :class:`~oro_server.store.Store` over pyoxigraph; ``path=None`` keeps it in memory."""

    def __init__(
        self,
        path: Path | None = None,
        *,
        flush_every_commits: int | None = None,
        flush_every_quads: int | None = None,
        flush_in_background: bool = False,
        write_behind: bool = False,
        max_pending_commits: int = 256,
    ) -> None:
        """The store at ``path`` (in memory for ``None``); on disk, its write buffers are flushed
        after every ``flush_every_commits`` commits, or as soon as the commits since the last
        flush have written ``flush_every_quads`` quads (added and removed), whichever comes
        first (``None`` for both: when RocksDB decides). With ``flush_in_background`` that
        flush runs on a thread of its own, so the commit that makes it due returns without
        waiting for it (the commit is already in the write-ahead log); :meth:`idle` waits for
        it and holds the next back. With ``write_behind`` (on disk only) a commit returns once
        its record is in the store's journal, and a thread of its own writes it into the
        graphs (:mod:`oro_server.store_journal`; every read first applies what is pending; at
        ``max_pending_commits`` waiting, the committing thread applies them). A journal left by
        a process that did not close the store is applied when it is opened, with or without
        ``write_behind``."""
        for name, value in (
            ("flush_every_commits", flush_every_commits),
            ("flush_every_quads", flush_every_quads),
        ):
            if value is not None and value < 1:
                raise InvalidArgument(f"{name} must be at least 1, not {value}", field=name)
        self.path = path
        self._flush_every = flush_every_commits if path is not None else None
        self._flush_every_quads = flush_every_quads if path is not None else None
        self._commits_since_flush = 0
        self._quads_since_flush = 0
        self._flush_in_background = flush_in_background
        #: held while a background flush runs, and by :meth:`idle`
        self._flushing = threading.Lock()
        self._flusher: threading.Thread | None = None
        try:
            if path is not None:
                # the embedded default lives under the user's data directory, which a fresh
                # machine may not have yet: the store makes its own folder, not its parents
                path.parent.mkdir(parents=True, exist_ok=True)
            store = pyoxigraph.Store(str(path)) if path is not None else pyoxigraph.Store()
        except OSError as e:
            raise StorageError(f"cannot open the store at {path}: {e}", path=str(path)) from e
        self._store: pyoxigraph.Store | None = store
        self._behind: WriteBehind | None = None
        if path is not None:
            journal = path / JOURNAL_NAME
            self._replay(store, journal)
            if write_behind:
                self._behind = WriteBehind(
                    Journal(journal), self._write, max_pending=max_pending_commits
                )

    def _replay(self, store: pyoxigraph.Store, journal: Path) -> None:
        """Apply the records of a journal left behind, in order, then empty it."""
        records = read_records(journal)
        for record in records:
            self._run_update(store, record.request, record.needs_functions)
        if records:
            _log.info("%d commits applied from the journal %s", len(records), journal)
            journal.write_bytes(b"")

    def __repr__(self) -> str:
        where = str(self.path) if self.path is not None else "memory"
        return f"OxigraphStore({where}{', closed' if self._store is None else ''})"

    # --- writing -----------------------------------------------------------------------------

    def commit(self, tx: Transaction) -> None:
        self._open()
        check_transaction(tx)
        behind = self._behind
        if behind is None:
            self._write(tx, None)
            return
        request, needs_functions = update_request(tx)
        if request:
            behind.submit(tx, Record(0, request, needs_functions))

    def _write(self, tx: Transaction, record: Record | None) -> None:
        """Write ``tx`` into the store, all or nothing (``record``: its update, if written)."""
        store = self._open()
        if not tx.drop and not any(tx.remove.values()):
            self._extend(store, tx)
            return
        if record is None:
            request, needs_functions = update_request(tx)
        else:
            request, needs_functions = record.request, record.needs_functions
        if not request:
            return
        self._run_update(store, request, needs_functions)
        self._committed(store, tx)

    def _run_update(self, store: pyoxigraph.Store, request: str, needs_functions: bool) -> None:
        try:
            store.update(request, custom_functions=_CUSTOM_FUNCTIONS if needs_functions else None)
        except SyntaxError as e:  # the triples were checked: a term oxigraph cannot write back
            raise InvalidArgument(f"cannot write the transaction: {e}") from e
        except OSError as e:
            raise self._storage_error("cannot commit", e) from e

    def _committed(self, store: pyoxigraph.Store, tx: Transaction) -> None:
        """Count a commit and its quads; flush the write buffers to disk every
        ``flush_every_commits`` commits or ``flush_every_quads`` quads.

        RocksDB keeps every version of a key in its write buffers until they are flushed: a
        store whose statements come and go at each frame (``isMoving``, seen or not) makes
        each later write slower as they fill, which a flush resets. The commit is already in
        the write-ahead log: a failed flush is logged, not raised (it is retried at the next
        count), so that the caller does not undo a committed change."""
        if self._flush_every is None and self._flush_every_quads is None:
            return
        self._commits_since_flush += 1
        self._quads_since_flush += sum(map(len, tx.add.values())) + sum(
            map(len, tx.remove.values())
        )
        commits_due = (
            self._flush_every is not None and self._commits_since_flush >= self._flush_every
        )
        quads_due = (
            self._flush_every_quads is not None
            and self._quads_since_flush >= self._flush_every_quads
        )
        if not (commits_due or quads_due):
            return
        if self._flush_in_background:
            if self._flusher is not None and self._flusher.is_alive():
                return  # the one running covers these; the next commit asks again
            self._flusher = threading.Thread(
                target=self._flush, args=(store,), name="oro-store-flush", daemon=True
            )
            self._commits_since_flush = 0
            self._quads_since_flush = 0
            self._flusher.start()
            return
        self._commits_since_flush = 0
        self._quads_since_flush = 0
        self._flush(store)

    def _flush(self, store: pyoxigraph.Store) -> None:
        with self._flushing:
            try:
                store.flush()
            except OSError as e:
                _log.warning("cannot flush the store at %s: %s", self.path, e)

    @contextlib.contextmanager
    def idle(self) -> Iterator[None]:
        """While held, no background flush runs (one running is waited for) and every commit
        is written into the graphs (none is being written): the store does nothing its caller
        did not ask for (what forking a process that reads it needs)."""
        behind = self._behind
        held = behind.held() if behind is not None else contextlib.nullcontext()
        with held, self._flushing:
            yield

    def _extend(self, store: pyoxigraph.Store, tx: Transaction) -> None:
        """Commit a transaction that only adds: one ``extend``, all or nothing (its triples were
        checked: resource or blank node subjects, IRI predicates)."""
        quads = [
            pyoxigraph.Quad(cast(NamedNode | BlankNode, s), cast(NamedNode, p), o, graph)
            for graph, triples in tx.add.items()
            for s, p, o in triples
        ]
        if not quads:
            return
        try:
            store.extend(quads)
        except OSError as e:
            raise self._storage_error("cannot commit", e) from e
        self._committed(store, tx)

    # --- reading -----------------------------------------------------------------------------

    def triples(self, graph: NamedNode) -> Iterator[Triple]:
        store = self._settled()
        check_graph(graph)
        try:
            quads = store.quads_for_pattern(None, None, None, graph)
        except OSError as e:
            raise self._storage_error("cannot read", e) from e
        return self._iter_triples(quads)

    def _iter_triples(self, quads: Iterator[pyoxigraph.Quad]) -> Iterator[Triple]:
        try:
            for quad in quads:
                yield cast(Triple, (quad.subject, quad.predicate, quad.object))
        except OSError as e:
            raise self._storage_error("cannot read", e) from e

    def count(self, graph: NamedNode) -> int:
        store = self._settled()
        check_graph(graph)
        try:
            solutions = store.query(_COUNT.format(graph=graph))
            (n,) = next(cast(pyoxigraph.QuerySolutions, solutions))
            return int(cast(Literal, n).value)
        except OSError as e:
            raise self._storage_error("cannot count", e) from e

    def graphs(self) -> set[NamedNode]:
        store = self._settled()
        try:
            # oxigraph keeps a graph emptied by DELETE as an empty named graph: skip those
            return {
                graph
                for graph in store.named_graphs()
                if isinstance(graph, NamedNode)
                and next(store.quads_for_pattern(None, None, None, graph), None) is not None
            }
        except OSError as e:
            raise self._storage_error("cannot list graphs", e) from e

    def select(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> QueryResult:
        results = self._query(query, default_graphs, prefixes, named_graphs, base_iri)
        if not isinstance(results, pyoxigraph.QuerySolutions):
            raise wrong_query_form(query, "SELECT", _form(results))
        variables = [variable.value for variable in results.variables]
        rows: list[dict[str, Term]] = []
        try:
            for solution in results:
                row: dict[str, Term] = {}
                for name, value in zip(variables, solution, strict=True):
                    if value is not None:
                        row[name] = _term(value, query)
                rows.append(row)
        except OSError as e:
            raise self._storage_error("cannot query", e) from e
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
        results = self._query(query, default_graphs, prefixes, named_graphs, base_iri)
        if not isinstance(results, pyoxigraph.QueryBoolean):
            raise wrong_query_form(query, "ASK", _form(results))
        return bool(results)

    def construct(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None = None,
        *,
        named_graphs: Sequence[NamedNode] | None = None,
        base_iri: str | None = None,
    ) -> list[Triple]:
        results = self._query(query, default_graphs, prefixes, named_graphs, base_iri)
        if not isinstance(results, pyoxigraph.QueryTriples):
            raise wrong_query_form(query, "CONSTRUCT or DESCRIBE", _form(results))
        try:
            return [(_term(t.subject, query), t.predicate, _term(t.object, query)) for t in results]
        except OSError as e:
            raise self._storage_error("cannot query", e) from e

    def _query(
        self,
        query: str,
        default_graphs: Sequence[NamedNode],
        prefixes: Mapping[str, str] | None,
        named_graphs: Sequence[NamedNode] | None,
        base_iri: str | None,
    ) -> pyoxigraph.QuerySolutions | pyoxigraph.QueryBoolean | pyoxigraph.QueryTriples:
        store = self._settled()
        for graph in (*default_graphs, *(named_graphs or ())):
            check_graph(graph)
        # the query sees the given graphs only, also through GRAPH clauses, and whatever its
        # FROM clauses say. A graph listed twice would be matched twice: list each once.
        unique = list(dict.fromkeys(default_graphs))
        graphs: list[NamedNode | BlankNode | DefaultGraph] = list(unique)
        named: list[NamedNode | BlankNode] = list(
            unique if named_graphs is None else dict.fromkeys(named_graphs)
        )
        try:
            return store.query(
                query,
                base_iri=base_iri,
                prefixes=dict(prefixes) if prefixes else None,
                default_graph=graphs,
                named_graphs=named,
            )
        except SyntaxError as e:
            raise invalid_sparql(query, str(e)) from e
        except OSError as e:
            raise self._storage_error("cannot query", e) from e

    # --- lifecycle ---------------------------------------------------------------------------

    def close(self) -> None:
        behind = self._behind
        if behind is not None:
            behind.close()  # a failure leaves it open: reads still see what is pending
            self._behind = None
        flusher = self._flusher
        if flusher is not None:
            flusher.join()
        store, self._store = self._store, None
        if store is not None and self.path is not None:
            try:
                store.flush()
            except OSError as e:
                raise self._storage_error("cannot flush", e) from e
        # dropping the last reference closes RocksDB and releases the directory's lock

    def _open(self) -> pyoxigraph.Store:
        if self._store is None:
            raise StorageError("the store is closed", path=str(self.path))
        return self._store

    def _settled(self) -> pyoxigraph.Store:
        """The store, once every acknowledged commit is written into it (for a read)."""
        store = self._open()
        if self._behind is not None:
            self._behind.settle()
        return store

    def _storage_error(self, what: str, error: OSError) -> StorageError:
        where = f" at {self.path}" if self.path is not None else ""
        return StorageError(f"{what}{where}: {error}", path=str(self.path))


def update_request(tx: Transaction) -> tuple[str, bool]:
    """The one SPARQL update that applies ``tx``, and whether it needs the blank node function.

    ``""`` for an empty transaction.
    """
    operations = [f"DROP SILENT GRAPH {graph}" for graph in tx.drop]
    # the same statements often go to many graphs (one change in every agent's model): each
    # statement is written once, and so is each set of statements given to several graphs
    written = _Written()
    delete_data, delete_rows = _split(tx.remove, written)
    insert_data, insert_rows = _split(tx.add, written)
    if delete_data:
        operations.append(f"DELETE DATA {{ {delete_data} }}")
    if delete_rows:
        operations.append(f"DELETE {_BNODE_TEMPLATE} WHERE {{ {_bnode_where(delete_rows)} }}")
    if insert_data:
        operations.append(f"INSERT DATA {{ {insert_data} }}")
    if insert_rows:
        operations.append(f"INSERT {_BNODE_TEMPLATE} WHERE {{ {_bnode_where(insert_rows)} }}")
    return " ;\n".join(operations), bool(delete_rows or insert_rows)


_BNODE_TEMPLATE: Final = "{ GRAPH ?g { ?S ?p ?O } }"


class _Written:
    """The text of the statements written so far, and of the sets of them, each once."""

    __slots__ = ("lines", "sets")

    def __init__(self) -> None:
        #: a ground statement -> ``<s> <p> <o> .``
        self.lines: dict[Triple, str] = {}
        #: a set of statements -> the lines of its ground ones, and its others
        self.sets: dict[frozenset[Triple], tuple[str, list[Triple]]] = {}

    def of(self, triples: Iterable[Triple]) -> tuple[str, list[Triple]]:
        """The lines of the ground statements of ``triples``, joined, and the statements that
        hold a blank node."""
        key = frozenset(triples)
        found = self.sets.get(key)
        if found is not None:
            return found
        lines = self.lines
        ground: list[str] = []
        blank: list[Triple] = []
        for triple in key:
            text = lines.get(triple)
            if text is None:
                s, p, o = triple
                if isinstance(s, BlankNode) or isinstance(o, BlankNode):
                    blank.append(triple)
                    continue
                text = lines[triple] = f"{s} {p} {o} ."
            ground.append(text)
        found = self.sets[key] = (" ".join(ground), blank)
        return found


def _split(part: Mapping[NamedNode, set[Triple]], written: _Written) -> tuple[str, list[str]]:
    """The ``GRAPH <g> { ... }`` blocks of the ground triples and the VALUES rows of the others
    (``written``: the text written so far)."""
    blocks: list[str] = []
    rows: list[str] = []
    for graph, triples in part.items():
        if not triples:
            continue
        ground, blank = written.of(triples)
        for s, p, o in blank:
            rows.append(f"({graph} {_cells(s)} {p} {_cells(o)})")
        if ground:
            blocks.append(f"GRAPH {graph} {{ {ground} }}")
    return " ".join(blocks), rows


def _cells(term: Term) -> str:
    """A term as two VALUES cells: itself, or UNDEF and a blank node's id."""
    if isinstance(term, BlankNode):
        return f"UNDEF {Literal(term.value)}"
    return f"{term} UNDEF"


def _bnode_where(rows: list[str]) -> str:
    f = _BNODE_FUNCTION
    return (
        f"VALUES (?g ?s ?sb ?p ?o ?ob) {{ {' '.join(rows)} }} "
        f"BIND(COALESCE(?s, {f}(?sb)) AS ?S) BIND(COALESCE(?o, {f}(?ob)) AS ?O)"
    )


def _term(value: object, query: str) -> Term:
    if isinstance(value, NamedNode | BlankNode | Literal):
        return value
    raise InvalidArgument(
        f"the query returned {value!r}: RDF 1.2 triple terms are not supported", query=query
    )


def _form(results: object) -> str:
    if isinstance(results, pyoxigraph.QuerySolutions):
        return "a SELECT"
    if isinstance(results, pyoxigraph.QueryBoolean):
        return "an ASK"
    return "a CONSTRUCT or DESCRIBE"
