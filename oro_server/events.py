"""The knowledge core's event bus: subscriptions to patterns, fired after each commit.

A subscription watches one or more models for a set of patterns (a conjunction, as in a find).
When a subscription is made, its current solutions in each model are taken as the baseline, so
matches that already hold do not fire. After each commit the core calls :meth:`EventBus.notify`
with the :class:`~oro_server.types.Revision`; for each subscription watching a changed model the
bus first decides cheaply whether the change can touch the patterns at all (the predicates of the
visible changes against the predicates of the patterns, and the classes for ``rdf:type``
patterns), and only then re-evaluates the patterns and compares with the stored solutions.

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
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

from oro_server.exceptions import InvalidArgument
from oro_server.namespaces import V
from oro_server.types import Binding, ModelChange, NamedNode, Pattern, Revision, Term, Trigger

_log = logging.getLogger(__name__)

#: ``(model, patterns) -> current solutions``, every variable of the patterns bound.
Evaluate = Callable[[str, Sequence[Pattern]], list[Binding]]


@dataclass(frozen=True)
class Event:
    """One firing of a subscription, in one model, after one revision."""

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


def _sort_key(binding: Binding) -> tuple[tuple[str, str], ...]:
    return tuple(sorted((name, str(term)) for name, term in binding.items()))


class _Subscription:
    __slots__ = (
        "all_models",
        "any_predicate",
        "any_type",
        "callback",
        "id",
        "one_shot",
        "patterns",
        "predicates",
        "solutions",
        "trigger",
        "type_objects",
    )

    def __init__(
        self,
        sub_id: str,
        patterns: tuple[Pattern, ...],
        *,
        callback: Callback,
        trigger: Trigger,
        one_shot: bool,
        all_models: bool,
    ) -> None:
        self.id = sub_id
        self.patterns = patterns
        self.callback = callback
        self.trigger = trigger
        self.one_shot = one_shot
        self.all_models = all_models
        #: model -> the solutions at the last evaluation (insertion order = watch order)
        self.solutions: dict[str, frozenset[_Key]] = {}
        # The cheap filter. A pattern whose predicate is not a constant IRI may match anything.
        self.any_predicate = False
        # An rdf:type pattern whose class is not a constant: any rdf:type change may matter.
        self.any_type = False
        predicates: set[Term] = set()
        type_objects: set[Term] = set()
        for _, p, o in patterns:
            if not isinstance(p, NamedNode):
                self.any_predicate = True
            elif p == V.type:
                if isinstance(o, NamedNode):
                    type_objects.add(o)
                else:
                    self.any_type = True
            else:
                predicates.add(p)
        self.predicates = frozenset(predicates)
        self.type_objects = frozenset(type_objects)

    def may_be_affected(self, touched: _Touched) -> bool:
        if self.any_predicate:
            return bool(touched.predicates)
        if self.any_type and touched.has_type:
            return True
        return not (
            self.predicates.isdisjoint(touched.predicates)
            and self.type_objects.isdisjoint(touched.type_objects)
        )

    def info(self) -> SubscriptionInfo:
        return SubscriptionInfo(
            id=self.id,
            patterns=self.patterns,
            models=tuple(self.solutions),
            trigger=self.trigger,
            one_shot=self.one_shot,
            all_models=self.all_models,
        )


class _Touched:
    """What the visible part of one model change touches, computed once per change."""

    __slots__ = ("has_type", "predicates", "type_objects")

    def __init__(self, change: ModelChange) -> None:
        predicates: set[Term] = set()
        type_objects: set[Term] = set()
        for triples in (change.visible_added, change.visible_removed):
            for _, p, o in triples:
                predicates.add(p)
                if p == V.type:
                    type_objects.add(o)
        self.predicates = frozenset(predicates)
        self.type_objects = frozenset(type_objects)
        self.has_type = bool(type_objects)


class EventBus:
    """Subscriptions and their delivery. See the module docstring for the semantics."""

    def __init__(self) -> None:
        # Insertion order is subscription order: it fixes the order events are delivered in.
        self._subscriptions: dict[str, _Subscription] = {}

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
        sub = _Subscription(
            uuid.uuid4().hex,
            pattern_tuple,
            callback=callback,
            trigger=trigger,
            one_shot=one_shot,
            all_models=all_models,
        )
        for model in model_list:
            sub.solutions[model] = self._evaluate(evaluate, model, sub)
        self._subscriptions[sub.id] = sub
        return sub.id

    def unsubscribe(self, subscription_id: str) -> bool:
        """Stop a subscription; ``False`` if there is none by that id."""
        return self._subscriptions.pop(subscription_id, None) is not None

    def subscriptions(self) -> list[SubscriptionInfo]:
        """Every live subscription, in subscription order."""
        return [sub.info() for sub in self._subscriptions.values()]

    def model_created(self, model: str, evaluate: Evaluate) -> None:
        """Subscriptions made with ``all_models`` start watching ``model`` (baseline evaluated
        now). Watching a model already watched changes nothing."""
        for sub in list(self._subscriptions.values()):
            if sub.all_models and model not in sub.solutions:
                sub.solutions[model] = self._evaluate(evaluate, model, sub)

    def model_deleted(self, model: str) -> None:
        """Stop watching ``model``. A subscription left watching nothing, that would not pick up
        new models either, can never fire again and is dropped."""
        for sub_id, sub in list(self._subscriptions.items()):
            if sub.solutions.pop(model, None) is not None and not (sub.solutions or sub.all_models):
                del self._subscriptions[sub_id]

    def notify(self, revision: Revision, evaluate: Evaluate) -> list[Event]:
        """Deliver the events one revision causes; returns them, in delivery order.

        Called right after each commit. Subscriptions are visited in subscription order and,
        for each, the changed models in the revision's order. A model in
        ``revision.created_models`` that an ``all_models`` subscription does not watch yet is
        watched from an empty baseline, so what the creating revision put in it fires.
        Subscriptions made or dropped by a callback during delivery take effect at once; a
        subscription made during delivery does not see this revision.
        """
        touched = [(change.model, _Touched(change)) for change in revision.changes if change]
        delivered: list[Event] = []
        for sub in list(self._subscriptions.values()):
            fresh: set[str] = set()
            if sub.all_models:
                for model in revision.created_models:
                    if model not in sub.solutions:
                        sub.solutions[model] = frozenset()
                        fresh.add(model)
            for model, touch in touched:
                if sub.id not in self._subscriptions:
                    break  # dropped by a callback, or a one-shot that has fired
                if model not in sub.solutions:
                    continue
                if model not in fresh and not sub.may_be_affected(touch):
                    continue
                event = self._compare(sub, model, revision.number, evaluate)
                if event is not None:
                    self._deliver(sub, event)
                    delivered.append(event)
        return delivered

    def _evaluate(self, evaluate: Evaluate, model: str, sub: _Subscription) -> frozenset[_Key]:
        return frozenset(_key(binding) for binding in evaluate(model, sub.patterns))

    def _compare(
        self, sub: _Subscription, model: str, revision: int, evaluate: Evaluate
    ) -> Event | None:
        current = evaluate(model, sub.patterns)
        current_keys = frozenset(_key(binding) for binding in current)
        before = sub.solutions[model]
        sub.solutions[model] = current_keys
        bindings: Iterable[Binding]
        if sub.trigger is Trigger.NEW_MATCHES:
            new_keys = current_keys - before
            if not new_keys:
                return None
            bindings = [dict(key) for key in new_keys]
        elif sub.trigger is Trigger.BECOMES_TRUE:
            if before or not current_keys:
                return None
            bindings = [dict(key) for key in current_keys]
        else:
            if not before or current_keys:
                return None
            bindings = []
        return Event(
            subscription=sub.id,
            model=model,
            revision=revision,
            bindings=tuple(sorted(bindings, key=_sort_key)),
            trigger=sub.trigger,
        )

    def _deliver(self, sub: _Subscription, event: Event) -> None:
        if sub.one_shot:
            self._subscriptions.pop(sub.id, None)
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
