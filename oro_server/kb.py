"""The knowledge base: every agent's model, kept closed, durable, observable.

:class:`KnowledgeBase` is the core's one entry point. It owns the store, the models, the event bus
and the expiry queue, and runs every change as one atomic revision:

1. parse and validate everything (a bad statement changes nothing);
2. apply the change to each target model's reasoner (and create the models of agents that appear
   in the robot's model);
3. refuse it if asked to and it makes a model inconsistent;
4. write asserted facts, inferred facts and history in one store transaction;
5. only then record it in the timelines and the expiry queue, and tell the subscribers.

If any step before 5 fails, every reasoner is reverted: memory and store never disagree.
Lifespans are honoured without a timer: every operation first retracts what has expired, and
:meth:`KnowledgeBase.next_expiry` tells a server when to call :meth:`KnowledgeBase.expire`.
"""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Final, TypeVar

from contracts.enums import LookupKind, Memory, Trigger
from contracts.errors import OroError
from oro_server import categorisation, find_batch, lookup, matching
from oro_server.changes import Plan, plan_change
from oro_server.clock import Clock, SystemClock
from oro_server.events import Callback, EventBus
from oro_server.exceptions import InvalidArgument
from oro_server.find_batch import Answers, Find
from oro_server.grammar import parse_patterns, parse_statements, parse_term
from oro_server.history import Entry
from oro_server.index import TripleIndex, UnionFacts
from oro_server.lifespans import ExpiryQueue, lifespan_for
from oro_server.models import ALL, MYSELF, Model, ModelRegistry
from oro_server.namespaces import DEFAULT_PREFIXES
from oro_server.ontology import load_ontology
from oro_server.oxigraph_store import OxigraphStore
from oro_server.queries import build_query, model_graphs, run_ask, run_find
from oro_server.reasoner import IncrementalReasoner, Reasoner, every_inconsistency
from oro_server.revisions import RevisionWriter
from oro_server.settings import CoreSettings
from oro_server.shared_matching import SharedMatcher
from oro_server.shared_reasoning import SharedReasoning
from oro_server.sparql import Dataset, QueryForm, SparqlResult, check_query, syntax_error
from oro_server.store import TBOX_GRAPH, TBOX_INFERRED_GRAPH, Store, WorksInBackground
from oro_server.tbox import CompiledTBox
from oro_server.triple_edits import TripleEdit, triples_of
from oro_server.types import (
    Edit,
    Inconsistency,
    NamedNode,
    Pattern,
    Revision,
    Term,
    Triple,
    Variable,
)

ReasonerFactory = Callable[[CompiledTBox], Reasoner]
Target = str | Sequence[str]

_DEFAULT_FACTORY: Final[ReasonerFactory] = IncrementalReasoner


class KnowledgeBase:
    """Every agent's model, with inference, history, lifespans and events."""

    def __init__(
        self,
        settings: CoreSettings | None = None,
        *,
        store: Store | None = None,
        clock: Clock | None = None,
        reasoner: ReasonerFactory = _DEFAULT_FACTORY,
    ) -> None:
        self.settings = settings or CoreSettings()
        self._clock = clock or SystemClock()
        self._store = (
            store
            if store is not None
            else OxigraphStore(
                self.settings.data_dir,
                flush_every_commits=self.settings.store_flush_every_commits,
                flush_every_quads=self.settings.store_flush_every_quads,
                flush_in_background=self.settings.store_flush_in_background,
                write_behind=self.settings.store_write_behind,
            )
        )
        ontology = load_ontology(
            list(self.settings.ontology_files), commonsense=self.settings.load_commonsense
        )
        self.tbox = CompiledTBox.compile(ontology.triples)
        self._tbox_facts = TripleIndex(ontology.triples | self.tbox.entailed_axioms())
        self._lock = threading.RLock()
        self._bus = EventBus()
        sharing = SharedReasoning(self.settings.robot_id)
        self._matcher = SharedMatcher(
            matching.ModelMatcher(self._model_facts), sharing, self._tbox_facts, self.tbox
        )
        self._expiry = ExpiryQueue()
        self._registry = ModelRegistry(
            self.settings.robot_id,
            lambda name: Model(name, reasoner(self.tbox)),
            self.settings.belief_depth,
        )
        self._writer = RevisionWriter(
            self._store,
            self._registry,
            self._bus,
            self._expiry,
            self._matcher,
            self.settings,
            # an in-memory store of its own is never read back: the timelines stay in memory only
            store_history=store is not None or self.settings.data_dir is not None,
            sharing=sharing,
        )
        self._writer.load(ontology.triples, self.tbox, self._clock.now())

    # -- models --------------------------------------------------------------------------------

    def models(self) -> list[str]:
        with self._lock:
            return self._registry.names()

    def chains(self) -> dict[str, tuple[str, ...]]:
        """Each model's chain of agents (:mod:`contracts.chains`), in the order of
        :meth:`models`."""
        with self._lock:
            return self._registry.chains()

    def create_model(self, name: str) -> Revision:
        """A new, empty model (the T-box and ``myself owl:sameAs NAME``); idempotent."""
        with self._lock:
            self._expire_due()
            return self._writer.create_models([name], self._clock.now())

    def delete_model(self, name: str) -> list[str]:
        """Forget a model (not ``myself``); an agent's takes every chain naming the agent with
        it (``PATRICK~BOB``, ``BOB~PATRICK``). The models forgotten, ``name``'s first."""
        with self._lock:
            self._expire_due()
            return self._writer.delete_model(name)

    @property
    def revision(self) -> int:
        """The number of the last committed revision."""
        with self._lock:
            return self._writer.revision

    def has_model(self, name: str) -> bool:
        with self._lock:
            return name in self._registry

    def model_name(self, name: str) -> str:
        """The name of the model ``name`` names (``myself`` for the robot's id); if there is
        none, the error a read of it raises: :class:`UnknownModel`, or
        :class:`InvalidModelName` for no model name or a chain the settings do not allow."""
        with self._lock:
            return self._registry.get(name).name

    # -- changes -------------------------------------------------------------------------------

    def revise(
        self,
        add: Sequence[str] = (),
        remove: Sequence[str] = (),
        update: Sequence[str] = (),
        *,
        models: Target = MYSELF,
        lifespan_s: float | None = None,
        memory: Memory | None = None,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        """Apply additions, removals (with wildcards) and updates to each model, atomically."""
        added = _parsed("add", add, parse_statements, self.settings)
        removed = _parsed("remove", remove, parse_patterns, self.settings)
        updated = _parsed("update", update, parse_statements, self.settings)
        lifespan = lifespan_for(memory, lifespan_s, self.settings)
        with self._lock:
            self._expire_due()
            now = self._clock.now()
            plans: list[tuple[Model, Plan]] = []
            for model in self._registry.resolve(models):
                plans.append((model, _plan(model, added, removed, updated)))
            expires_at = None if lifespan is None else now + lifespan
            return self._writer.commit(plans, now, expires_at, refuse_inconsistent)

    def revise_each(
        self, edits: Mapping[str, Edit | TripleEdit], *, refuse_inconsistent: bool = False
    ) -> Revision:
        """Apply a different edit to each model, all in one atomic revision (what the geometry
        worker pushes after a frame: each agent's own fact changes). A :class:`TripleEdit`
        gives its statements as triples of terms (:func:`~oro_server.triple_edits.triples_of`:
        the same refusals as the grammar's), beside statements as text."""
        parsed = {name: self._edit_terms(name, edit) for name, edit in edits.items()}
        with self._lock:
            self._expire_due()
            now = self._clock.now()
            plans: list[tuple[Model, Plan]] = []
            seen: set[str] = set()
            for name, (added, removed, updated) in parsed.items():
                model = self._registry.get(name)
                if model.name in seen:
                    raise InvalidArgument(
                        f"model {model.name!r} is named twice (as {name!r})", model=name
                    )
                seen.add(model.name)
                plans.append((model, _plan(model, added, removed, updated)))
            return self._writer.commit(plans, now, None, refuse_inconsistent)

    def _edit_terms(
        self, name: str, edit: Edit | TripleEdit
    ) -> tuple[list[Triple], list[Pattern], list[Triple]]:
        """One model's edit as the store's terms: what to add, to remove, to update."""
        settings = self.settings
        if isinstance(edit, TripleEdit):
            limit = settings.max_statement_chars
            added = triples_of(f"{name}.add", edit.add, limit)
            added += _parsed(
                f"{name}.add_statements", edit.add_statements, parse_statements, settings
            )
            removed: list[Pattern] = list(triples_of(f"{name}.remove", edit.remove, limit))
            removed += _parsed(
                f"{name}.remove_statements", edit.remove_statements, parse_patterns, settings
            )
            return added, removed, []
        return (
            _parsed(f"{name}.add", edit.add, parse_statements, settings),
            _parsed(f"{name}.remove", edit.remove, parse_patterns, settings),
            _parsed(f"{name}.update", edit.update, parse_statements, settings),
        )

    def add(
        self,
        statements: Sequence[str],
        *,
        models: Target = MYSELF,
        lifespan_s: float | None = None,
        memory: Memory | None = None,
        refuse_inconsistent: bool = False,
    ) -> Revision:
        return self.revise(
            add=statements,
            models=models,
            lifespan_s=lifespan_s,
            memory=memory,
            refuse_inconsistent=refuse_inconsistent,
        )

    def remove(self, statements: Sequence[str], *, models: Target = MYSELF) -> Revision:
        return self.revise(remove=statements, models=models)

    def update(self, statements: Sequence[str], *, models: Target = MYSELF) -> Revision:
        return self.revise(update=statements, models=models)

    def expire(self) -> Revision | None:
        """Retract every statement whose lifespan is over; ``None`` if none was due."""
        with self._lock:
            return self._writer.expire(self._clock.now())

    def next_expiry(self) -> float | None:
        """When the next statement expires (epoch seconds), for a server to schedule a call."""
        with self._lock:
            return self._expiry.next_deadline()

    def _expire_due(self) -> None:
        deadline = self._expiry.next_deadline()
        if deadline is not None and deadline <= self._clock.now():
            self._writer.expire(self._clock.now())

    # -- queries -------------------------------------------------------------------------------

    def find(
        self,
        patterns: Sequence[str],
        *,
        vars: Sequence[str] | None = None,
        filters: Sequence[str] = (),
        model: str = MYSELF,
        budget_s: float | None = None,
        use_store: bool = False,
    ) -> list[dict[str, Term]]:
        """Every solution of the patterns (and filters) in one model.

        Without filters it is answered in memory from the model's closed facts, under the lock;
        ``budget_s`` bounds that evaluation (:class:`QueryTimeout` past it). With filters, or
        ``use_store``, the store's SPARQL engine answers, outside the lock (it releases the GIL):
        what a caller uses for a query that may run long."""
        parsed = _parsed("patterns", patterns, parse_patterns, self.settings)
        query = build_query(parsed, vars, filters, self.settings.query_limits)
        with self._lock:
            self._expire_due()
            m = self._registry.get(model)
            if not query.filters and not use_store:
                view = self._view(m)
                return matching.solutions(view, query.patterns, query.variables, budget_s=budget_s)
            name = m.name
        return run_find(self._store, name, query)

    def check(
        self,
        statements: Sequence[str],
        *,
        model: str = MYSELF,
        budget_s: float | None = None,
        use_store: bool = False,
    ) -> bool:
        """Whether the statements (patterns allowed) hold in the model, inferences included
        (``budget_s`` and ``use_store`` as for :meth:`find`)."""
        parsed = _parsed("statements", statements, parse_patterns, self.settings)
        with self._lock:
            self._expire_due()
            m = self._registry.get(model)
            view = self._view(m)
            if _ground(parsed):
                return all(p in view for p in parsed)
            if not use_store:
                return matching.holds(view, parsed, budget_s=budget_s)
            name = m.name
        return run_ask(self._store, name, build_query(parsed, [], (), self.settings.query_limits))

    def prepare_find(
        self,
        patterns: Sequence[str],
        *,
        vars: Sequence[str] | None = None,
        filters: Sequence[str] = (),
        model: str = MYSELF,
    ) -> Callable[[], list[dict[str, Term]]]:
        """A find for the store's engine (as :meth:`find` with ``use_store``), validated and with
        its model resolved now; the call returned only reads the store (no lock, no write): what
        a forked process may run (see :meth:`quiescent`)."""
        parsed = _parsed("patterns", patterns, parse_patterns, self.settings)
        query = build_query(parsed, vars, filters, self.settings.query_limits)
        with self._lock:
            self._expire_due()
            name = self._registry.get(model).name
        return functools.partial(run_find, self._store, name, query)

    def prepare_check(
        self, statements: Sequence[str], *, model: str = MYSELF
    ) -> Callable[[], bool]:
        """A check for the store's engine, as :meth:`prepare_find` is a find (a ground one is
        answered now, in memory)."""
        parsed = _parsed("statements", statements, parse_patterns, self.settings)
        query = build_query(parsed, [], (), self.settings.query_limits)
        with self._lock:
            self._expire_due()
            m = self._registry.get(model)
            if _ground(parsed):
                view = self._view(m)
                answer = all(p in view for p in parsed)
                return lambda: answer
            name = m.name
        return functools.partial(run_ask, self._store, name, query)

    def find_each(
        self, finds: Sequence[Find], *, budget_s: float | None = None, where: str = "finds"
    ) -> Answers:
        """Every find's solutions, each in its own model, all at one revision: the last
        committed, read with them under the lock every write commits under, so none commits
        between them (:mod:`oro_server.find_batch`). A find without filters is answered in
        memory (``budget_s``: the whole batch's, :class:`QueryTimeout` past it, as for
        :meth:`find`); one with filters by the store's engine, under the lock too. Nothing is
        answered unless everything is: the first bad find raises its error named at its place
        (``finds.3.model``; ``where``: the prefix)."""
        queries = find_batch.queries(finds, self.settings, where)
        with self._lock:
            self._expire_due()
            models = self._batch_models(finds, where)
            budget = find_batch.Deadline(budget_s)
            results: list[list[dict[str, Term]]] = []
            for m, query in zip(models, queries, strict=True):
                if query.filters:
                    results.append(run_find(self._store, m.name, query))
                else:
                    view = self._view(m)
                    left = budget.left()
                    results.append(
                        matching.solutions(view, query.patterns, query.variables, budget_s=left)
                    )
            return Answers(self._writer.revision, tuple(results))

    def prepare_find_each(
        self, finds: Sequence[Find], *, where: str = "finds"
    ) -> Callable[[], Answers]:
        """A batch for the store's engine, as :meth:`prepare_find` is a find: validated, its
        models resolved now. The call returned takes the lock and reads the revision and the
        store: run in a process forked while :meth:`quiescent` (the forking thread's lock is
        its own there), everything is the fork's revision; a model gone since is 404 then."""
        queries = find_batch.queries(finds, self.settings, where)
        with self._lock:
            self._expire_due()
            self._batch_models(finds, where)

        def answer() -> Answers:
            with self._lock:
                models = self._batch_models(finds, where)
                results = tuple(
                    run_find(self._store, m.name, q) for m, q in zip(models, queries, strict=True)
                )
                return Answers(self._writer.revision, results)

        return answer

    def _batch_models(self, finds: Sequence[Find], where: str) -> list[Model]:
        models: list[Model] = []
        for index, find in enumerate(finds):
            try:
                models.append(self._registry.get(find.model))
            except OroError as error:
                raise find_batch.named(error, where, index, "model") from None
        return models

    @contextlib.contextmanager
    def quiescent(self) -> Iterator[None]:
        """While held, no other thread is inside a call of this knowledge base, so none is in
        the middle of a write or a read of the store: what forking a process that reads the
        store needs (the calls :meth:`prepare_sparql`, :meth:`prepare_find` and
        :meth:`prepare_check` return are such reads); nor is the store working in the
        background (a flush of its write buffers)."""
        with self._lock:
            if isinstance(self._store, WorksInBackground):
                with self._store.idle():
                    yield
            else:
                yield

    def about(self, term: str, *, model: str = MYSELF) -> list[Triple]:
        with self._lock:
            return lookup.about(self._view_of(model), parse_term(term))

    def lookup(self, query: str, *, model: str = MYSELF) -> list[tuple[Term, LookupKind]]:
        with self._lock:
            return lookup.lookup(self._view_of(model), query, self.settings)

    def label(self, term: str, *, model: str = MYSELF, lang: str = "en") -> str:
        with self._lock:
            return lookup.label(self._view_of(model), parse_term(term), lang)

    def classes_of(
        self, term: str, *, model: str = MYSELF, direct: bool = False
    ) -> list[NamedNode]:
        with self._lock:
            return lookup.classes_of(self._view_of(model), parse_term(term), direct=direct)

    def instances_of(self, cls: str, *, model: str = MYSELF, direct: bool = False) -> list[Term]:
        with self._lock:
            return lookup.instances_of(self._view_of(model), parse_term(cls), direct=direct)

    def superclasses_of(
        self, cls: str, *, model: str = MYSELF, direct: bool = False
    ) -> list[NamedNode]:
        with self._lock:
            return lookup.superclasses_of(self._view_of(model), parse_term(cls), direct=direct)

    def subclasses_of(
        self, cls: str, *, model: str = MYSELF, direct: bool = False
    ) -> list[NamedNode]:
        with self._lock:
            return lookup.subclasses_of(self._view_of(model), parse_term(cls), direct=direct)

    def similarities(self, a: str, b: str, *, model: str = MYSELF) -> list[tuple[NamedNode, Term]]:
        with self._lock:
            return categorisation.similarities(self._view_of(model), parse_term(a), parse_term(b))

    def differences(
        self, a: str, b: str, *, model: str = MYSELF
    ) -> list[categorisation.Difference]:
        with self._lock:
            return categorisation.differences(self._view_of(model), parse_term(a), parse_term(b))

    def discriminate(
        self, candidates: Sequence[str], *, model: str = MYSELF
    ) -> categorisation.Discrimination:
        with self._lock:
            terms = [parse_term(c) for c in candidates]
            return categorisation.discriminate(self._view_of(model), terms)

    def inconsistencies(self, *, model: str = MYSELF) -> list[Inconsistency]:
        """The OWL RL inconsistencies in a model (empty when it is consistent), the datatype
        rules' (:mod:`oro_server.datatypes`) included."""
        with self._lock:
            self._expire_due()
            return every_inconsistency(self._registry.get(model).reasoner)

    def facts(self, *, model: str = MYSELF, inferred: bool = True) -> list[Triple]:
        """The model's A-box: asserted facts, and the inferred ones unless told otherwise."""
        with self._lock:
            self._expire_due()
            r = self._registry.get(model).reasoner
            return list(r.facts) if inferred else list(r.asserted)

    # -- history -------------------------------------------------------------------------------

    def history(
        self,
        *,
        model: str = MYSELF,
        since: float | None = None,
        until: float | None = None,
        about: str | None = None,
    ) -> list[Entry]:
        """The model's asserted changes, oldest first (``about``: only those involving a term)."""
        term = parse_term(about) if about is not None else None
        with self._lock:
            self._expire_due()
            timeline = self._registry.get(model).timeline
            entries = timeline.entries(since=since, until=until)
        if term is None:
            return entries
        return [e for e in entries if term in e.triple]

    def find_at(
        self,
        time: float,
        patterns: Sequence[str],
        *,
        vars: Sequence[str] | None = None,
        filters: Sequence[str] = (),
        model: str = MYSELF,
    ) -> list[dict[str, Term]]:
        """A find over what the model held at a past time (its inferences re-derived)."""
        parsed = _parsed("patterns", patterns, parse_patterns, self.settings)
        query = build_query(parsed, vars, filters, self.settings.query_limits)
        with self._lock:
            self._expire_due()
            m = self._registry.get(model)
            asserted = m.timeline.asserted_at(time)
            tbox_triples = list(self._tbox_facts)
        return self._writer.query_snapshot(m.name, asserted, tbox_triples, self.tbox, query)

    def facts_at(self, time: float, *, model: str = MYSELF) -> tuple[set[Triple], set[Triple]]:
        """The model's A-box as it was at a past time: its asserted facts then, and what the
        reasoner derives from them (the inferred ones, without the asserted)."""
        with self._lock:
            self._expire_due()
            asserted = self._registry.get(model).timeline.asserted_at(time)
        derived = IncrementalReasoner(self.tbox, asserted).facts
        return asserted, {t for t in derived if t not in asserted}

    # -- events --------------------------------------------------------------------------------

    def subscribe(
        self,
        patterns: Sequence[str],
        callback: Callback,
        *,
        models: Target = MYSELF,
        trigger: Trigger = Trigger.NEW_MATCHES,
        one_shot: bool = False,
    ) -> str:
        """Call ``callback`` right after each change that gives the patterns new matches."""
        parsed = _parsed("patterns", patterns, parse_patterns, self.settings)
        build_query(parsed, None, (), self.settings.query_limits)
        with self._lock:
            self._expire_due()
            names = [models] if isinstance(models, str) else list(models)
            every = ALL in names
            chosen = [m.name for m in self._registry.resolve(names)]
            return self._bus.subscribe(
                parsed,
                chosen,
                callback,
                self._matcher,
                trigger=trigger,
                one_shot=one_shot,
                all_models=every,
            )

    def add_revision_listener(self, listener: Callable[[Revision], None]) -> None:
        """Call ``listener`` after every committed revision (the API uses it to push events
        and to re-arm its expiry timer). Listeners run on the committing thread, under the lock:
        they must be quick and must not raise."""
        with self._lock:
            self._writer.listeners.append(listener)

    def remove_revision_listener(self, listener: Callable[[Revision], None]) -> None:
        with self._lock:
            if listener in self._writer.listeners:
                self._writer.listeners.remove(listener)

    def unsubscribe(self, subscription: str) -> bool:
        with self._lock:
            return self._bus.unsubscribe(subscription)

    def close(self) -> None:
        with self._lock:
            self._store.close()

    def __enter__(self) -> KnowledgeBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- SPARQL and RDF export (what the wire's SPARQL endpoint and graph route run) -----------

    def sparql(
        self,
        query: str,
        *,
        model: str = MYSELF,
        dataset: Dataset | None = None,
        base_iri: str | None = None,
    ) -> SparqlResult:
        """Run a user's SPARQL query (SELECT, ASK, CONSTRUCT, DESCRIBE) over one model.

        The query's default graph is the model's graphs (the T-box and its entailments, the
        model's asserted and inferred facts), or those ``dataset`` chooses among them:
        ``FROM`` clauses cannot widen it and ``GRAPH`` clauses see those graphs only. Relative
        IRIs resolve against ``base_iri``. The default prefixes (``oro:``, ``:``, ``rdf:``, ...) are
        declared. Refused: updates (:class:`~oro_server.sparql.ReadOnlyEndpoint`) and ``SERVICE``
        (:class:`~oro_server.sparql.ServiceRefused`); a query that does not parse raises
        :class:`~oro_server.sparql.SparqlSyntaxError` with the line and column.

        The query runs without the knowledge base's lock (the store answers from a consistent
        snapshot), so a slow one holds back no other call; it may run long: call it off any
        event loop, with a time limit.
        """
        return self.prepare_sparql(query, model=model, dataset=dataset, base_iri=base_iri)()

    def prepare_sparql(
        self,
        query: str,
        *,
        model: str = MYSELF,
        dataset: Dataset | None = None,
        base_iri: str | None = None,
    ) -> Callable[[], SparqlResult]:
        """:meth:`sparql` in two steps: the query is checked (its form, its size against
        :class:`~oro_server.settings.QueryLimits`, ``SERVICE``) and its model resolved now, and
        the call returned runs it, reading the store only (no lock, no write): what a forked
        process may run (see :meth:`quiescent`).

        ``dataset`` chooses among the model's graphs (:class:`~oro_server.sparql.Dataset`; by
        default all of them, as one default graph); relative IRIs resolve against ``base_iri``.
        """
        if not isinstance(query, str) or not query.strip():
            raise InvalidArgument("the SPARQL query is empty", field="query")
        form = check_query(query, self.settings.query_limits)
        with self._lock:
            self._expire_due()
            graphs = model_graphs(self._registry.get(model).name)
        default, named = (dataset or Dataset()).select(graphs)
        return functools.partial(self._run_sparql, query, form, default, named, base_iri)

    def _run_sparql(
        self,
        query: str,
        form: QueryForm | None,
        graphs: list[NamedNode],
        named: list[NamedNode],
        base_iri: str | None,
    ) -> SparqlResult:
        store, prefixes = self._store, DEFAULT_PREFIXES
        try:
            if form is QueryForm.ASK:
                answer = store.ask(query, graphs, prefixes, named_graphs=named, base_iri=base_iri)
                return SparqlResult(form, boolean=answer)
            if form is QueryForm.CONSTRUCT or form is QueryForm.DESCRIBE:
                triples = store.construct(
                    query, graphs, prefixes, named_graphs=named, base_iri=base_iri
                )
                return SparqlResult(form, triples=triples)
            # a SELECT, or no form recognised: the parser says what is wrong
            result = store.select(query, graphs, prefixes, named_graphs=named, base_iri=base_iri)
        except InvalidArgument as error:
            located = syntax_error(query, error.message)
            if located is None:
                raise
            raise located from error
        return SparqlResult(QueryForm.SELECT, variables=tuple(result.variables), rows=result.rows)

    def graph(
        self, *, model: str = MYSELF, inferred: bool = False, tbox: bool = False
    ) -> list[Triple]:
        """A model's triples, as one RDF graph, sorted (N-Triples order).

        Its asserted facts; with ``inferred``, also what the reasoner derives. The shared T-box
        is left out unless ``tbox`` (then the ontology as loaded, and with ``inferred`` its
        entailments too).
        """
        with self._lock:
            self._expire_due()
            r = self._registry.get(model).reasoner
            triples = set(r.facts) if inferred else set(r.asserted)
            if tbox:
                triples.update(self._store.triples(TBOX_GRAPH))
                if inferred:
                    triples.update(self._store.triples(TBOX_INFERRED_GRAPH))
        return sorted(triples, key=lambda t: (str(t[0]), str(t[1]), str(t[2])))

    # -- internals -----------------------------------------------------------------------------

    def _model_facts(self, model: str) -> UnionFacts:
        """A model's facts as they are, for the event bus's matcher (called under the lock,
        right after a commit: no expiry here)."""
        return self._view(self._registry.get(model))

    def _view(self, model: Model) -> UnionFacts:
        return UnionFacts(model.reasoner.facts, self._tbox_facts)

    def _view_of(self, model: str) -> UnionFacts:
        self._expire_due()
        return self._view(self._registry.get(model))


def _plan(
    model: Model, add: Sequence[Triple], remove: Sequence[Pattern], update: Sequence[Triple]
) -> Plan:
    r = model.reasoner
    return plan_change(r.facts, r.asserted, r.tbox, add, remove, update)


def _ground(patterns: Sequence[Pattern]) -> bool:
    return not any(isinstance(t, Variable) for p in patterns for t in p)


_T = TypeVar("_T")


def _parsed(
    field: str, texts: Sequence[str], parse: Callable[..., list[_T]], settings: CoreSettings
) -> list[_T]:
    """Parse a list of statements, naming the request field in the error."""
    if isinstance(texts, str):
        raise InvalidArgument(f"{field} must be a list of statements, not one string", field=field)
    try:
        return parse(texts, max_chars=settings.max_statement_chars)
    except OroError as error:
        error.detail = {**error.detail, "field": field}
        raise
