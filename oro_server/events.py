"""The knowledge core's event bus: subscriptions to patterns, fired after each commit.

A subscription watches one or more models for a set of patterns (a conjunction, as in a find).
When a subscription is made, its current solutions in each model are taken as the baseline, so
matches that already hold do not fire. After each commit the core calls :meth:`EventBus.notify`
with the :class:`~oro_server.types.Revision`; for each subscription watching a changed model the
bus first decides cheaply whether the change can touch the patterns at all (the predicates of the
visible changes against the predicates of the patterns, and the classes for ``rdf:type``
patterns), and only then updates the stored solutions.

That decision is made through an index, not by asking every subscription
(:mod:`oro_server.event_index`, one per watched model and one for the subscriptions on every
model): a revision visits only the subscriptions the index gives for the predicates and classes
it touches (plus, when it creates models, those on every model, and those still catching up with
an outer delivery, below), in subscription order.

The update is incremental (semi-naive, as in incremental view maintenance), so a revision costs
what it changes, not what the subscription already matches:

* a solution that is new must use one of the triples the revision added: the
  :class:`Matcher` gives the solutions that use at least one (each added triple unified with
  each pattern, the other patterns joined against the current facts); those not stored are new;
* a stored solution that is gone must have used one of the removed triples: the matcher gives
  the solutions that use at least one over the current facts *plus* the removed ones (a
  superset of the old state), and each of those that is stored is checked again on the new
  state (:meth:`Matcher.holds`, the stored binding substituted, any variable the binding does
  not hold, such as a ``*``, left free) and dropped if it no longer holds.

A stored solution none of whose supports was removed still holds, and a current solution that
uses no added triple held before: the stored set stays what a full evaluation would give. The
baselines (at subscribe time, when a model is created, and for a model the revision created)
are full evaluations. A plain evaluation function (:data:`EvaluateFn`) is accepted in place of a
matcher: then every revision that may touch the patterns re-evaluates them in full.

A subscription to one pattern keeps no solutions when its matcher is a :class:`DeltaMatcher`
(it says which facts every model's view holds whatever the model's own: the T-box), and, for
``NEW_MATCHES``, when the pattern has no ``*``: its events are read off the revision's changes
alone, which must then be exact (:mod:`oro_server.one_pattern_events`); ``BECOMES_TRUE`` then
lists the solutions in full.

A callback may commit during a delivery: the bus is then called again, before the outer
delivery goes on. The subscriptions the outer delivery has not visited yet catch up with both
revisions at once in the nested one (their added triples still present, their removed ones, all
against the facts as they are then), and fire once, with the nested revision's number, as a
full evaluation would.

Triggers (ORO's):

* ``NEW_MATCHES``: fires with the solutions now present that were not before; solutions that
  disappear are forgotten, so they fire again when they come back.
* ``BECOMES_TRUE``: fires (with the current solutions) when the solution set goes from empty to
  non-empty.
* ``BECOMES_FALSE``: fires (with no bindings) when the solution set goes from non-empty to empty.

The bus is pure, in-memory and single-threaded: the transport (the websocket, the ORO socket)
only passes a callback. A callback that raises is logged and does not stop the other callbacks
nor the commit.
"""

from __future__ import annotations

import logging
import uuid
from collections.abc import Callable, Collection, Iterable, Sequence, Set
from dataclasses import dataclass
from typing import Protocol, cast, runtime_checkable

from contracts.enums import Trigger
from oro_server.event_index import Filter, SubscriptionIndex, Touched
from oro_server.exceptions import InvalidArgument
from oro_server.namespaces import V
from oro_server.one_pattern_events import OnePatternEvents, net
from oro_server.single_pattern import SinglePattern
from oro_server.types import Binding, Pattern, Revision, Term, Triple

_log = logging.getLogger(__name__)

#: ``(model, patterns) -> current solutions``, every variable of the patterns bound.
EvaluateFn = Callable[[str, Sequence[Pattern]], list[Binding]]


@runtime_checkable
class Matcher(Protocol):
    """How the bus evaluates patterns in a model, in full and incrementally.

    Solutions are bindings as the subscribers get them: the matcher may project some variables
    out (the knowledge base drops the ``*``), as long as it does so the same way in every method.
    The model's facts are the ones right after the revision being delivered.
    """

    def solutions(self, model: str, patterns: Sequence[Pattern]) -> list[Binding]:
        """Every current solution (distinct)."""
        ...

    def new_solutions(
        self, model: str, patterns: Sequence[Pattern], added: Collection[Triple]
    ) -> list[Binding]:
        """The current solutions with at least one of ``added`` in their support: each added
        triple that is present unified with each pattern, the other patterns joined."""
        ...

    def lost_candidates(
        self, model: str, patterns: Sequence[Pattern], removed: Collection[Triple]
    ) -> list[Binding]:
        """The solutions with at least one of ``removed`` in their support, over the current
        facts plus ``removed``: every solution that held before and used a removed triple is
        among them (and maybe some that never held; the bus checks them with :meth:`holds`)."""
        ...

    def holds(self, model: str, patterns: Sequence[Pattern], binding: Binding) -> bool:
        """Whether the patterns have a current solution that agrees with ``binding`` (the
        variables it does not bind are free)."""
        ...

    def holds_each(
        self, model: str, patterns: Sequence[Pattern], bindings: Sequence[Binding]
    ) -> list[bool]:
        """:meth:`holds` for each of ``bindings``, in their order."""
        ...


@runtime_checkable
class DeltaMatcher(Matcher, Protocol):
    """A :class:`Matcher` that also says what a model's view holds whatever its facts: with it,
    a one-pattern subscription is delivered from the changes alone (module docstring)."""

    def fixed(self, model: str) -> Set[Triple]:
        """The triples ``model``'s view holds whatever the model's own facts (what every view
        adds: the T-box); no change to the model makes them visible or takes them away."""
        ...


#: What the bus is given to evaluate patterns with: a :class:`Matcher`, or a plain function
#: (every evaluation is then a full one). The bus expects the same one at every call.
Evaluate = Matcher | EvaluateFn


@dataclass(frozen=True)
class Event:
    """One firing of a subscription, in one model, after one revision. The events of one
    revision that bring the same solutions share their ``bindings`` tuple (read-only)."""

    subscription: str
    model: str
    revision: int
    bindings: tuple[Binding, ...]
    trigger: Trigger


Callback = Callable[[Event], None]


@dataclass(frozen=True)
class SubscriptionInfo:
    """What a subscription watches (for listing; the callback is not exposed)."""

    id: str
    patterns: tuple[Pattern, ...]
    #: The models watched now, in the order they started being watched.
    models: tuple[str, ...]
    trigger: Trigger
    one_shot: bool
    all_models: bool


#: A binding in a comparable, hashable form.
_Key = frozenset[tuple[str, Term]]


def _key(binding: Binding) -> _Key:
    return frozenset(binding.items())


def _by_seq(sub: _Subscription) -> int:
    return sub.seq


_TYPE = V.type

_SortKey = tuple[tuple[str, str], ...]
#: how many bindings' sort keys :class:`_SortKeys` remembers before it starts again
_SORT_KEYS_KEPT = 65_536


class _SortKeys(dict[_Key, _SortKey]):
    """The order events list their bindings in, by binding: a key is a pure function of its
    binding, and one revision gives the same new bindings in many models (every agent's model
    sees the same scene), so each is written once."""

    __slots__ = ()

    def of(self, key: _Key) -> _SortKey:
        found = self.get(key)
        if found is None:
            if len(self) >= _SORT_KEYS_KEPT:
                self.clear()
            found = self[key] = tuple(sorted((name, str(term)) for name, term in key))
        return found


class _Subscription(Filter):
    __slots__ = (
        "all_models",
        "callback",
        "one_shot",
        "patterns",
        "pending",
        "seq",
        "single",
        "solutions",
        "trigger",
    )

    def __init__(
        self,
        sub_id: str,
        seq: int,
        patterns: tuple[Pattern, ...],
        *,
        callback: Callback,
        trigger: Trigger,
        one_shot: bool,
        all_models: bool,
        single: SinglePattern | None = None,
    ) -> None:
        super().__init__(sub_id, patterns)
        #: the subscription's rank in subscription order (the order events are delivered in)
        self.seq = seq
        self.patterns = patterns
        self.callback = callback
        self.trigger = trigger
        self.one_shot = one_shot
        self.all_models = all_models
        #: its one pattern, when it keeps no solutions (delivered from the changes alone)
        self.single = single
        #: model -> the current solutions, kept up to date (insertion order = watch order); for
        #: a subscription that keeps none (``single``), whether any solution holds, or, with
        #: ``NEW_MATCHES``, nothing (``None``): see :meth:`kept`
        self.solutions: dict[str, set[_Key] | bool | None] = {}
        #: model -> the changes of the revisions being delivered not yet applied to its
        #: solutions (more than one when a callback commits during a delivery); ``None``: the
        #: model was created by the revision, its solutions are to be evaluated in full
        self.pending: dict[str, list[Touched] | None] = {}

    def kept(self, current: set[_Key]) -> set[_Key] | bool | None:
        """What the subscription keeps of its ``current`` solutions: them; with one pattern,
        whether there are any (``BECOMES_TRUE``, ``BECOMES_FALSE``) or nothing
        (``NEW_MATCHES``: its events come from the changes alone)."""
        if self.single is None:
            return current
        return None if self.trigger is Trigger.NEW_MATCHES else bool(current)

    def info(self) -> SubscriptionInfo:
        return SubscriptionInfo(
            id=self.id,
            patterns=self.patterns,
            models=tuple(self.solutions),
            trigger=self.trigger,
            one_shot=self.one_shot,
            all_models=self.all_models,
        )


#: Whether a type is a :class:`Matcher`, by type: a runtime protocol check inspects the
#: attributes each time (tens of microseconds), and the bus is given the same evaluator always.
_MATCHER_TYPES: dict[type, tuple[bool, bool]] = {}


def _kinds(evaluate: Evaluate) -> tuple[bool, bool]:
    """Whether ``evaluate`` is a :class:`Matcher`, and a :class:`DeltaMatcher`."""
    kind = type(evaluate)
    known = _MATCHER_TYPES.get(kind)
    if known is None:
        known = _MATCHER_TYPES[kind] = (
            isinstance(evaluate, Matcher),
            isinstance(evaluate, DeltaMatcher),
        )
    return known


def _matcher(evaluate: Evaluate) -> Matcher | None:
    return cast(Matcher, evaluate) if _kinds(evaluate)[0] else None


def _delta_matcher(evaluate: Evaluate) -> DeltaMatcher | None:
    return cast(DeltaMatcher, evaluate) if _kinds(evaluate)[1] else None


#: what a view holds whatever a model's facts, when the evaluator does not say: nothing
_NOTHING_FIXED: frozenset[Triple] = frozenset()


class EventBus:
    """Subscriptions and their delivery. See the module docstring for the semantics."""

    def __init__(self) -> None:
        # Insertion order is subscription order: it fixes the order events are delivered in.
        self._subscriptions: dict[str, _Subscription] = {}
        self._seq = 0
        #: model -> the index of the subscriptions watching it (not those on every model)
        self._indexes: dict[str, SubscriptionIndex[_Subscription]] = {}
        #: the subscriptions on every model (``all_models``), indexed once for all models
        self._every_model = SubscriptionIndex[_Subscription]()
        self._all_models: dict[str, _Subscription] = {}
        #: the subscriptions with changes still pending (a delivery in progress)
        self._pending: dict[str, _Subscription] = {}
        self._sort_keys = _SortKeys()
        #: the bindings tuples given out during the last revision, by what they hold: every
        #: model of a frame gains the same facts, and its events share one tuple (a binding is
        #: a read-only mapping)
        self._shared: dict[frozenset[_Key], tuple[Binding, ...]] = {}
        #: the subscriptions that keep no solutions: their patterns, and the same sharing
        self._one = OnePatternEvents()

    def subscribe(
        self,
        patterns: Sequence[Pattern],
        models: Sequence[str],
        callback: Callback,
        evaluate: Evaluate,
        *,
        trigger: Trigger = Trigger.NEW_MATCHES,
        one_shot: bool = False,
        all_models: bool = False,
    ) -> str:
        """Watch ``models`` for ``patterns``; returns the subscription id (a uuid4 hex).

        The current solutions in each model are evaluated now as the baseline, so matches that
        already hold do not fire. With ``all_models``, models created later are watched too (pass
        the existing models in ``models``: the bus does not know them). An error from
        ``evaluate`` (an unknown model) propagates and nothing is subscribed.
        """
        pattern_tuple = tuple(patterns)
        if not pattern_tuple:
            raise InvalidArgument("a subscription needs at least one pattern", field="patterns")
        model_list = list(dict.fromkeys(models))
        if not model_list and not all_models:
            raise InvalidArgument("a subscription needs at least one model", field="models")
        self._seq += 1
        sub = _Subscription(
            uuid.uuid4().hex,
            self._seq,
            pattern_tuple,
            callback=callback,
            trigger=trigger,
            one_shot=one_shot,
            all_models=all_models,
            single=self._single(pattern_tuple, trigger, evaluate),
        )
        for model in model_list:
            sub.solutions[model] = self._baseline(evaluate, model, sub)
        self._subscriptions[sub.id] = sub
        if all_models:
            self._all_models[sub.id] = sub
            self._every_model.add(sub)
        else:
            for model in sub.solutions:
                self._indexes.setdefault(model, SubscriptionIndex[_Subscription]()).add(sub)
        return sub.id

    def unsubscribe(self, subscription_id: str) -> bool:
        """Stop a subscription; ``False`` if there is none by that id."""
        return self._drop(subscription_id)

    def __len__(self) -> int:
        """How many subscriptions are live."""
        return len(self._subscriptions)

    def _drop(self, subscription_id: str) -> bool:
        sub = self._subscriptions.pop(subscription_id, None)
        if sub is None:
            return False
        self._pending.pop(sub.id, None)
        if sub.all_models:
            del self._all_models[sub.id]
            self._every_model.remove(sub)
        else:
            for model in sub.solutions:
                if (index := self._indexes.get(model)) is not None:
                    index.remove(sub)
                    if not index:
                        del self._indexes[model]
        return True

    def subscriptions(self) -> list[SubscriptionInfo]:
        """Every live subscription, in subscription order."""
        return [sub.info() for sub in self._subscriptions.values()]

    def model_created(self, model: str, evaluate: Evaluate) -> None:
        """Subscriptions made with ``all_models`` start watching ``model`` (baseline evaluated
        now). Watching a model already watched changes nothing."""
        for sub in list(self._all_models.values()):
            if model not in sub.solutions:
                sub.solutions[model] = self._baseline(evaluate, model, sub)

    def model_deleted(self, model: str) -> None:
        """Stop watching ``model``. A subscription left watching nothing, that would not pick up
        new models either, can never fire again and is dropped."""
        self._indexes.pop(model, None)
        for sub_id, sub in list(self._subscriptions.items()):
            sub.pending.pop(model, None)
            if not sub.pending:
                self._pending.pop(sub_id, None)
            if model in sub.solutions:
                del sub.solutions[model]
                if not (sub.solutions or sub.all_models):
                    self._drop(sub_id)

    def notify(self, revision: Revision, evaluate: Evaluate) -> list[Event]:
        """Deliver the events one revision causes; returns them, in delivery order.

        Called right after each commit. Subscriptions are visited in subscription order and,
        for each, the changed models in the revision's order. A model in
        ``revision.created_models`` that an ``all_models`` subscription does not watch yet is
        watched from an empty baseline, so what the creating revision put in it fires.
        Subscriptions made or dropped by a callback during delivery take effect at once; a
        subscription made during delivery does not see this revision.
        """
        if not self._subscriptions:
            return []  # nobody to tell: nothing to compute
        self._shared = {}
        self._one.new_revision()
        touched = [(change.model, Touched(change)) for change in revision.changes if change]
        matcher = _matcher(evaluate)
        subscriptions = self._candidates(revision, touched)
        # First, every subscription is told what it has to catch up with. A callback that
        # commits while this revision is being delivered makes a nested call: the subscriptions
        # not visited yet here then catch up with both revisions there, in one event (the facts
        # they are evaluated against are already past both).
        for sub in subscriptions:
            created: Collection[str] = ()
            if sub.all_models:
                created = [m for m in revision.created_models if m not in sub.solutions]
                for model in created:
                    sub.solutions[model] = sub.kept(set())
            for model, touch in touched:
                if model not in sub.solutions:
                    continue
                if model in created:
                    sub.pending[model] = None
                    self._pending[sub.id] = sub
                elif sub.may_be_affected(touch):
                    self._pending[sub.id] = sub
                    if model not in sub.pending:
                        sub.pending[model] = [touch]
                    elif (waiting := sub.pending[model]) is not None:
                        waiting.append(touch)
        delivered: list[Event] = []
        for sub in subscriptions:
            for model, _ in touched:
                if sub.id not in self._subscriptions:
                    break  # dropped by a callback, or a one-shot that has fired
                if model not in sub.pending:
                    continue
                waiting = sub.pending.pop(model)
                if not sub.pending:
                    self._pending.pop(sub.id, None)
                if model not in sub.solutions:
                    continue
                if waiting is None:
                    event = self._compare(sub, model, revision.number, evaluate)
                elif sub.single is not None:
                    event = self._shift(sub, sub.single, model, revision.number, waiting, evaluate)
                elif matcher is None:
                    event = self._compare(sub, model, revision.number, evaluate)
                else:
                    event = self._update(sub, model, revision.number, waiting, matcher)
                if event is not None:
                    self._deliver(sub, event)
                    delivered.append(event)
        return delivered

    def _candidates(
        self, revision: Revision, touched: Sequence[tuple[str, Touched]]
    ) -> list[_Subscription]:
        """The subscriptions ``revision`` may concern, in subscription order: those the indexes
        give for what it touches, those on every model when it creates models, and those still
        catching up with an outer delivery. Any other has nothing to do for this revision."""
        found: dict[str, _Subscription] = dict(self._pending)
        if revision.created_models:
            found.update(self._all_models)
        for model, touch in touched:
            if (index := self._indexes.get(model)) is not None:
                index.candidates(touch, found)
            self._every_model.candidates(touch, found)
        return sorted(found.values(), key=_by_seq)

    def _single(
        self, patterns: tuple[Pattern, ...], trigger: Trigger, evaluate: Evaluate
    ) -> SinglePattern | None:
        """The subscription's one pattern, if it is to keep no solutions (module docstring)."""
        if len(patterns) != 1 or _delta_matcher(evaluate) is None:
            return None
        return self._one.single(patterns[0], trigger)

    def _baseline(
        self, evaluate: Evaluate, model: str, sub: _Subscription
    ) -> set[_Key] | bool | None:
        """What a subscription starts with in a model (:meth:`_Subscription.kept`); with one
        pattern, one look-up (an unknown model raises either way)."""
        if sub.single is None:
            return self._evaluate(evaluate, model, sub)
        holds = self._holds(evaluate, model, sub.patterns)
        return None if sub.trigger is Trigger.NEW_MATCHES else holds

    def _evaluate(self, evaluate: Evaluate, model: str, sub: _Subscription) -> set[_Key]:
        matcher = _matcher(evaluate)
        full = matcher.solutions if matcher is not None else cast(EvaluateFn, evaluate)
        return {_key(binding) for binding in full(model, sub.patterns)}

    @staticmethod
    def _holds(evaluate: Evaluate, model: str, patterns: Sequence[Pattern]) -> bool:
        """Whether the patterns have a solution in the model."""
        matcher = _matcher(evaluate)
        if matcher is None:
            return bool(cast(EvaluateFn, evaluate)(model, patterns))
        return matcher.holds(model, patterns, {})

    def _compare(
        self, sub: _Subscription, model: str, revision: int, evaluate: Evaluate
    ) -> Event | None:
        """A full evaluation, diffed with the stored solutions (with none, when the
        subscription keeps none: the model is new to it)."""
        stored = sub.solutions[model]
        before = stored if isinstance(stored, set) else set()
        current = self._evaluate(evaluate, model, sub)
        sub.solutions[model] = sub.kept(current)
        return self._event(sub, model, revision, bool(before), current - before, current)

    def _shift(
        self,
        sub: _Subscription,
        single: SinglePattern,
        model: str,
        revision: int,
        touches: list[Touched],
        evaluate: Evaluate,
    ) -> Event | None:
        """The event of a subscription that keeps no solutions, from the changes alone
        (module docstring)."""
        delta = _delta_matcher(evaluate)
        fixed = delta.fixed(model) if delta is not None else _NOTHING_FIXED
        added, removed = net(touches)
        trigger = sub.trigger
        if trigger is Trigger.NEW_MATCHES:
            rows = self._one.new_matches(single, added, fixed)
            return Event(sub.id, model, revision, rows, trigger) if rows else None
        was_true = bool(sub.solutions[model])
        now_true = self._one.holds_after(
            single,
            was_true,
            added,
            removed,
            fixed,
            lambda: self._holds(evaluate, model, sub.patterns),
        )
        sub.solutions[model] = now_true
        if trigger is Trigger.BECOMES_TRUE:
            if was_true or not now_true:
                return None
            bindings = self._bindings(self._evaluate(evaluate, model, sub))
        else:
            if not was_true or now_true:
                return None
            bindings = ()
        return Event(sub.id, model, revision, bindings, trigger)

    def _update(
        self,
        sub: _Subscription,
        model: str,
        revision: int,
        touches: list[Touched],
        matcher: Matcher,
    ) -> Event | None:
        """The stored solutions brought up to date from the changes alone (module docstring).

        Several changes are applied as one: their added triples that are present and their
        removed ones (the matcher evaluates against the facts as they are now)."""
        if len(touches) == 1:
            added, removed = touches[0].added, touches[0].removed
        else:
            added = frozenset[Triple]().union(*(touch.added for touch in touches))
            removed = frozenset[Triple]().union(*(touch.removed for touch in touches))
        stored = sub.solutions[model]
        assert isinstance(stored, set)  # a subscription that keeps solutions
        was_true = bool(stored)
        if removed and stored:
            checked: dict[_Key, Binding] = {}
            for binding in matcher.lost_candidates(model, sub.patterns, removed):
                key = _key(binding)
                if key not in checked and key in stored:
                    checked[key] = binding
            if checked:
                held = matcher.holds_each(model, sub.patterns, list(checked.values()))
                for key, still in zip(checked, held, strict=True):
                    if not still:
                        stored.discard(key)
        new: set[_Key] = set()
        if added:
            for binding in matcher.new_solutions(model, sub.patterns, added):
                key = _key(binding)
                if key not in stored:
                    stored.add(key)
                    new.add(key)
        return self._event(sub, model, revision, was_true, new, stored)

    def _event(
        self,
        sub: _Subscription,
        model: str,
        revision: int,
        was_true: bool,
        new: set[_Key],
        current: set[_Key],
    ) -> Event | None:
        """What the trigger makes of the solutions now (``current``), given what they were."""
        keys: Iterable[_Key]
        if sub.trigger is Trigger.NEW_MATCHES:
            if not new:
                return None
            keys = new
        elif sub.trigger is Trigger.BECOMES_TRUE:
            if was_true or not current:
                return None
            keys = current
        else:
            if not was_true or current:
                return None
            keys = ()
        return Event(
            subscription=sub.id,
            model=model,
            revision=revision,
            bindings=self._bindings(keys),
            trigger=sub.trigger,
        )

    def _bindings(self, keys: Iterable[_Key]) -> tuple[Binding, ...]:
        """The bindings of ``keys`` in the events' order (the same tuple for the same keys
        within a revision)."""
        held = frozenset(keys)
        found = self._shared.get(held)
        if found is None:
            ordered = sorted(held, key=self._sort_keys.of)
            found = self._shared[held] = tuple(dict(key) for key in ordered)
        return found

    def _deliver(self, sub: _Subscription, event: Event) -> None:
        if sub.one_shot:
            self._drop(sub.id)
        try:
            sub.callback(event)
        # The one boundary where foreign code runs inside a commit: a subscriber's failure must
        # neither stop the other subscribers nor undo the commit, so it is logged and dropped.
        except Exception:  # noqa: BLE001 -- isolate subscriber callbacks from the commit
            _log.exception(
                "event callback of subscription %s raised (model %s, revision %d)",
                sub.id,
                event.model,
                event.revision,
            )
