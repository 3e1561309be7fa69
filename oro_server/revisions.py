"""The write path: turning planned changes into one atomic, durable, observable revision.

:class:`RevisionWriter` is where memory (the reasoners, the timelines, the expiry queue) and the
durable store are kept in step. Its callers hold the knowledge base's lock.

Store layout: each model has an asserted, an inferred and a history graph
(:func:`~oro_server.store.asserted_graph` and siblings); the T-box and its entailments have their
own graphs; the meta graph lists the models and the last revision number.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Sequence
from typing import Final

from pyoxigraph import Literal, NamedNode

from contracts.chains import SEPARATOR, Chain
from oro_server.changes import Plan, new_agents
from oro_server.events import Evaluate, EventBus
from oro_server.exceptions import InconsistentChange, InvalidArgument, InvalidModelName
from oro_server.history import (
    Lines,
    Pruned,
    Timeline,
    decode_timeline,
    encode_entries,
    encode_horizon,
    encode_revision,
    encode_timeline,
)
from oro_server.lifespans import ExpiryQueue
from oro_server.models import (
    MODEL_NAME_RULE,
    MYSELF,
    Model,
    ModelRegistry,
    model_name_problem,
    seed_facts,
)
from oro_server.namespaces import XSD, short_name
from oro_server.oxigraph_store import OxigraphStore
from oro_server.queries import Query, run_find
from oro_server.reasoner import IncrementalReasoner, every_inconsistency
from oro_server.settings import CoreSettings
from oro_server.shared_reasoning import SharedReasoning
from oro_server.store import (
    META_GRAPH,
    TBOX_GRAPH,
    TBOX_INFERRED_GRAPH,
    Store,
    Transaction,
    asserted_graph,
    history_graph,
    inferred_graph,
)
from oro_server.tbox import CompiledTBox
from oro_server.types import Delta, ModelChange, Revision, Term, Triple

_log = logging.getLogger(__name__)

_META: Final = "urn:oro:meta#"
_MODEL_NAME: Final = NamedNode(_META + "modelName")
_REVISION: Final = NamedNode(_META + "revision")
_KB: Final = NamedNode("urn:oro:kb")
_INTEGER: Final = NamedNode(XSD + "integer")


def _model_node(name: str) -> NamedNode:
    return NamedNode(asserted_graph(name).value + "#model")


class RevisionWriter:
    def __init__(
        self,
        store: Store,
        registry: ModelRegistry,
        bus: EventBus,
        expiry: ExpiryQueue,
        evaluate: Evaluate,
        settings: CoreSettings,
        *,
        store_history: bool = True,
        sharing: SharedReasoning | None = None,
    ) -> None:
        """``store_history=False`` keeps the timelines in memory only (for a store that is never
        read back): the history graphs are then neither written nor rewritten. ``sharing``: the
        families of models that reason once for all (one of its own if not given)."""
        self._store = store
        self._store_history = store_history
        self._registry = registry
        self._bus = bus
        self._expiry = expiry
        self._evaluate = evaluate
        self._settings = settings
        #: the reasoning shared by models given the same change (one pass per family)
        self._sharing = sharing if sharing is not None else SharedReasoning(registry.robot_id)
        self.revision = 0
        self._last_time = 0.0
        #: called after every committed revision, after the event bus
        self.listeners: list[Callable[[Revision], None]] = []

    # -- start-up --------------------------------------------------------------------------------

    def load(
        self,
        ontology: Iterable[Triple],
        tbox: CompiledTBox,
        now: float,
    ) -> None:
        """Bring back every model from the store (or start one ``myself`` model)."""
        tx = Transaction()
        _replace_graph(self._store, tx, TBOX_GRAPH, set(ontology))
        _replace_graph(self._store, tx, TBOX_INFERRED_GRAPH, tbox.entailed_axioms())
        for _, p, o in self._store.triples(META_GRAPH):
            if p == _REVISION and isinstance(o, Literal):
                self.revision = int(o.value)
        timelines: dict[str, Timeline] = {}
        for _, p, o in self._store.triples(META_GRAPH):
            if p != _MODEL_NAME:
                continue
            graph = history_graph(o.value)
            stored = set(self._store.triples(graph))
            timelines[o.value] = decode_timeline(stored)
            # a history graph written in an older encoding is rewritten in the current one: a
            # prune then changes it from what the timeline reports (nothing is read back)
            _replace_graph(self._store, tx, graph, set(encode_timeline(timelines[o.value])), stored)
        # myself first, then the others in the order they were made (their first revision)
        names = sorted(timelines, key=lambda n: (n != MYSELF, _first_revision(timelines[n]), n))
        for name in names:
            problem = model_name_problem(name)
            if problem is not None:
                _log.warning("model %r kept, though no longer a valid name: %s", name, problem)
            model = self._registry.restore(name)
            asserted = set(self._store.triples(asserted_graph(name)))
            # applied even when empty: a reasoner's first change reports what its T-box alone
            # entails, which the model held before it closed; its changes from here on are exact
            model.reasoner.apply(asserted, [])
            # the closure is re-derived, so a changed ontology or an interrupted write is healed
            stored_inferred = set(self._store.triples(inferred_graph(name)))
            inferred = {t for t in model.reasoner.facts if t not in model.reasoner.asserted}
            if stored_inferred != inferred:
                tx.remove_triples(inferred_graph(name), stored_inferred - inferred)
                tx.add_triples(inferred_graph(name), inferred - stored_inferred)
            model.timeline = timelines[name]
            model.timeline.retention_s = self._settings.history_retention_s
            self.revision = max(self.revision, model.timeline.last_revision or 0)
            last = model.timeline.entries()
            if last:
                self._last_time = max(self._last_time, last[-1].time)
            for triple, deadline in model.timeline.latest_expiries().items():
                self._expiry.schedule(model.name, [triple], deadline)
            self._registry.register(model)
        if tx:
            self._store.commit(tx)
        if MYSELF not in self._registry:
            self.create_models([MYSELF], now)

    # -- changes -------------------------------------------------------------------------------

    def commit(
        self,
        plans: Sequence[tuple[Model, Plan]],
        now: float,
        expires_at: float | None,
        refuse_inconsistent: bool,
        created: Sequence[Model] = (),
    ) -> Revision:
        now = max(now, self._last_time)
        # statements added again while asserted, with another lifespan: the latest addition sets
        # when they expire, so they are recorded (in the history, hence durably) as added again
        # (with no lifespan and nothing scheduled to expire, nothing added again is renewed)
        renewed = (
            {
                model.name: frozenset(
                    t
                    for t in plan.add
                    if t in model.reasoner.asserted
                    and self._expiry.deadline_of(model.name, t) != expires_at
                )
                for model, plan in plans
            }
            if expires_at is not None or len(self._expiry)
            else {}
        )
        applied: list[tuple[Model, Delta, Delta]] = []
        new_models: list[Model] = list(created)
        try:
            self._sharing.apply(plans, applied)
            for model in new_models:
                asserted, inferred = model.reasoner.apply(
                    seed_facts(model.name, self._registry.robot_id), []
                )
                applied.append((model, asserted, inferred))
            self._create_agent_models(applied, new_models)
            changes = [ModelChange(m.name, a, i) for m, a, i in applied if a or i]
            if refuse_inconsistent:
                self._refuse_inconsistencies(applied)
            if not changes and not new_models and not any(renewed.values()):
                return Revision(self.revision, now, ())
            number = self.revision + 1
            lines = Lines()
            self._store.commit(
                self._transaction(applied, renewed, new_models, number, now, expires_at, lines)
            )
        except BaseException:
            self._sharing.rollback()
            for model, asserted, inferred in reversed(applied):
                if model not in new_models:
                    model.reasoner.revert(asserted, inferred)
            raise
        self.revision = number
        self._last_time = now
        for model in new_models:
            self._registry.register(model)
        for model, asserted, _ in applied:
            again = renewed.get(model.name, frozenset())
            if asserted or again:
                model.timeline.record(
                    number,
                    now,
                    asserted.added | again if again else asserted.added,
                    asserted.removed,
                    expires_at,
                    lines=lines,
                )
        self._schedule(plans, expires_at)
        self._prune_history(now)
        revision = Revision(number, now, tuple(changes), tuple(m.name for m in new_models))
        self._bus.notify(revision, self._evaluate)
        for listener in list(self.listeners):
            listener(revision)
        return revision

    def create_models(self, names: Sequence[str], now: float) -> Revision:
        fresh: list[Model] = []
        for name in names:
            if name in self._registry or any(m.name == name for m in fresh):
                continue
            fresh.append(self._registry.make(name))
        if not fresh:
            return Revision(self.revision, now, ())
        return self.commit([], now, None, False, created=fresh)

    def delete_model(self, name: str) -> list[str]:
        """Forget a model, and with an agent's model every chain that names the agent (a
        chain's model needs each of its agents' models: ``PATRICK`` takes ``PATRICK~BOB`` and
        ``BOB~PATRICK`` with it), in one commit. The names forgotten, ``name``'s first."""
        model = self._registry.get(name)
        if model.name == MYSELF:
            raise InvalidArgument("the robot's own model cannot be deleted", model=name)
        doomed = [model.name, *_chains_naming(model.name, self._registry.chains())]
        tx = Transaction()
        for each in doomed:
            for graph in (asserted_graph(each), inferred_graph(each)):
                tx.drop_graph(graph)
            tx.drop_graph(history_graph(each))
            tx.remove_triples(META_GRAPH, [(_model_node(each), _MODEL_NAME, Literal(each))])
        self._record_revision_number(tx)
        self._store.commit(tx)
        for each in doomed:
            self._registry.forget(each)
            self._sharing.forget(each)
            self._expiry.drop_model(each)
            self._bus.model_deleted(each)
        return doomed

    def expire(self, now: float) -> Revision | None:
        due = self._expiry.pop_due(now)
        plans = []
        for name, deadlines in due.items():
            if name in self._registry:
                plans.append((self._registry.get(name), Plan(remove=set(deadlines))))
        if not plans:
            return None
        try:
            return self.commit(plans, now, None, False)
        except BaseException:
            # nothing was retracted: the statements stay due, for the next operation to retry
            for name, deadlines in due.items():
                for triple, deadline in deadlines.items():
                    self._expiry.schedule(name, [triple], deadline)
            raise

    def query_snapshot(
        self,
        model: str,
        asserted: set[Triple],
        tbox_triples: list[Triple],
        tbox: CompiledTBox,
        query: Query,
    ) -> list[dict[str, Term]]:
        """Run a find over a past state, in a throw-away in-memory store."""
        reasoner = IncrementalReasoner(tbox, asserted)
        snapshot = OxigraphStore(None)
        tx = Transaction()
        tx.add_triples(TBOX_GRAPH, tbox_triples)
        tx.add_triples(asserted_graph(model), asserted)
        tx.add_triples(inferred_graph(model), (t for t in reasoner.facts if t not in asserted))
        snapshot.commit(tx)
        try:
            return run_find(snapshot, model, query)
        finally:
            snapshot.close()

    # -- internals -----------------------------------------------------------------------------

    def _prune_history(self, now: float) -> None:
        """Forget history older than the retention, once it is older by the margin (so that a
        prune forgets about a margin's worth of changes: its cost does not grow with the
        history kept). The store's history graph is changed in place: the forgotten revisions'
        triples go, what the timeline keeps of them and its new horizon are written."""
        retention = self._settings.history_retention_s
        if retention is None:
            return
        cut = now - retention
        margin = self._settings.history_prune_margin_s
        tx = Transaction()
        pruned = []
        for model in self._registry:
            oldest = model.timeline.oldest_change_time
            if oldest is None or oldest >= cut - margin:
                continue
            horizon = model.timeline.horizon
            forgotten = model.timeline.prune(cut, retention_s=retention)
            if not forgotten:
                continue
            pruned.append(model.name)
            if self._store_history:
                self._forget_in_store(tx, model, forgotten, horizon)
        if tx:
            self._record_revision_number(tx)
            self._store.commit(tx)
        if pruned:
            _log.debug("history older than %.0f s pruned in %s", retention, ", ".join(pruned))

    def _forget_in_store(
        self, tx: Transaction, model: Model, pruned: Pruned, horizon: float | None
    ) -> None:
        """Change the model's history graph as ``pruned`` changed its timeline (the graph holds
        the encoding of the timeline's changes: nothing is read back)."""
        graph = history_graph(model.name)
        stored = set(encode_entries(pruned.before))
        kept = set(encode_entries(pruned.after))
        if horizon is not None:
            stored.add(encode_horizon(horizon))
        if model.timeline.horizon is not None:
            kept.add(encode_horizon(model.timeline.horizon))
        tx.remove_triples(graph, stored - kept)
        tx.add_triples(graph, kept - stored)

    def _create_agent_models(
        self, applied: list[tuple[Model, Delta, Delta]], new_models: list[Model]
    ) -> None:
        for model, asserted, inferred in list(applied):
            if model.name != MYSELF:
                continue
            existing = set(self._registry.names()) | {m.name for m in new_models}
            for name in new_agents(
                asserted.added | inferred.added, self._registry.robot_id, existing
            ):
                problem = model_name_problem(name)
                if problem is not None:
                    raise _agent_without_a_name(name, problem, asserted.added)
                agent_model = self._registry.make(name)
                a, i = agent_model.reasoner.apply(seed_facts(name, self._registry.robot_id), [])
                new_models.append(agent_model)
                applied.append((agent_model, a, i))

    def _refuse_inconsistencies(self, applied: list[tuple[Model, Delta, Delta]]) -> None:
        for model, asserted, inferred in applied:
            added = asserted.added | inferred.added
            problems = every_inconsistency(model.reasoner, added)
            if problems:
                named = [[" ".join(short_name(x) for x in t) for t in p.triples] for p in problems]
                raise InconsistentChange(
                    f"the change makes model {model.name!r} inconsistent, so nothing changed: "
                    + "; ".join(
                        f"{p.rule}: {p.message} ({', '.join(statements)})"
                        for p, statements in zip(problems, named, strict=True)
                    ),
                    model=model.name,
                    inconsistencies=[
                        {"rule": p.rule, "message": p.message, "statements": statements}
                        for p, statements in zip(problems, named, strict=True)
                    ],
                )

    def _transaction(
        self,
        applied: list[tuple[Model, Delta, Delta]],
        renewed: dict[str, frozenset[Triple]],
        new_models: list[Model],
        number: int,
        now: float,
        expires_at: float | None,
        lines: Lines,
    ) -> Transaction:
        tx = Transaction()
        for model, asserted, inferred in applied:
            tx.remove_triples(asserted_graph(model.name), asserted.removed)
            tx.add_triples(asserted_graph(model.name), asserted.added)
            tx.remove_triples(inferred_graph(model.name), inferred.removed)
            tx.add_triples(inferred_graph(model.name), inferred.added)
            again = renewed.get(model.name, frozenset())
            if (asserted or again) and self._store_history:
                added = asserted.added | again if again else asserted.added
                tx.add_triples(
                    history_graph(model.name),
                    encode_revision(number, now, added, asserted.removed, expires_at, lines=lines),
                )
        for model in new_models:
            tx.add_triples(
                META_GRAPH, [(_model_node(model.name), _MODEL_NAME, Literal(model.name))]
            )
        return tx

    def _record_revision_number(self, tx: Transaction) -> None:
        """Keep the last revision number in the meta graph.

        Revision numbers are otherwise recovered from the timelines at start-up (every revision
        records an asserted change somewhere); only when history goes (a model deleted, old
        changes pruned) must the number be written down, so that it never goes backwards.
        """
        stored = [t for t in self._store.triples(META_GRAPH) if t[1] == _REVISION]
        tx.remove_triples(META_GRAPH, stored)
        tx.add_triples(META_GRAPH, [(_KB, _REVISION, _count(self.revision))])

    def _schedule(self, plans: Sequence[tuple[Model, Plan]], expires_at: float | None) -> None:
        for model, plan in plans:
            self._expiry.cancel(model.name, plan.remove)
            if expires_at is None:
                self._expiry.cancel(model.name, plan.add)
            else:
                self._expiry.schedule(model.name, plan.add, expires_at)


def _agent_without_a_name(name: str, problem: str, added: Iterable[Triple]) -> InvalidModelName:
    """The error for a change that makes ``name`` (an id, as :func:`short_name` writes it) an
    agent of the robot's model when no model can be named so: it names the statements added
    about the agent (those of which it is the subject first)."""
    written = sorted([short_name(x) for x in t] for t in added)
    statements = [" ".join(t) for t in written if t[0] == name] + [
        " ".join(t) for t in written if t[0] != name and t[2] == name
    ]
    if name.startswith("<"):
        problem = "only a name of the default namespace, written bare, can name a model"
    shown = f"statement {statements[0]!r}" if statements else "the change"
    return InvalidModelName(
        f"{shown} makes {name!r} an agent, whose beliefs need a model of that name, but "
        f"{name!r} is not a model name ({problem}): a model name is {MODEL_NAME_RULE}",
        statement=statements[0] if statements else None,
        statements=statements,
        model=name,
        rule=MODEL_NAME_RULE,
        reason=problem,
    )


def _first_revision(timeline: Timeline) -> int:
    entries = timeline.entries()
    return entries[0].revision if entries else 0


def _count(n: int) -> Literal:
    return Literal(str(n), datatype=_INTEGER)


def _replace_graph(
    store: Store,
    tx: Transaction,
    graph: NamedNode,
    wanted: set[Triple],
    stored: set[Triple] | None = None,
) -> None:
    """Make ``graph`` hold ``wanted`` (``stored``: what it holds, when already read)."""
    if stored is None:
        stored = set(store.triples(graph))
    if stored != wanted:
        tx.remove_triples(graph, stored - wanted)
        tx.add_triples(graph, wanted - stored)


def _chains_naming(model: str, chains: dict[str, Chain]) -> list[str]:
    """The chains' models (two agents or more) that name the agent whose model is ``model``
    (none when ``model`` is itself a chain's: no other chain needs it)."""
    if SEPARATOR in model:
        return []
    return [name for name, chain in chains.items() if len(chain) > 1 and model in chain]
