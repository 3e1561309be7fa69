"""The events of a subscription to one pattern, read off a revision's changes alone.

A subscription to one pattern keeps no solutions when its evaluator says which facts every
model's view holds whatever the model's own (:class:`~oro_server.events.DeltaMatcher`: the
T-box), and, for ``NEW_MATCHES``, when the pattern has no ``*`` (:mod:`oro_server.single_pattern`:
a solution is then the binding of one triple). Its solutions are the model's triples that match,
so:

* its new matches are the bindings of the matching triples the changes made visible (a
  change's ``visible_added``, less what the view held anyway through the T-box);
* it holds whether any solution exists: it goes from none to some only through a matching
  triple made visible, and from some to none only when one that matched is gone (then one
  look-up tells whether another is left).

This reads a revision's changes as exact, which :class:`~oro_server.types.ModelChange`
promises (what is visibly added did not hold, what is visibly removed did) and the knowledge
base's reasoners give. Several changes in a row (a nested delivery, :mod:`oro_server.events`)
are taken together (:func:`net`): a triple is added by them when the first that names it adds
it and the last one too, removed when the first and the last remove it.

:class:`OnePatternEvents` is the event bus's part for these subscriptions: one
:class:`~oro_server.single_pattern.SinglePattern` per pattern, shared by every subscription to
it, and the bindings given out within a revision, shared by the events that list them.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence, Set
from typing import Protocol
from weakref import WeakValueDictionary

from contracts.enums import Trigger
from oro_server.single_pattern import SinglePattern
from oro_server.types import Binding, Pattern, Triple


class Change(Protocol):
    """The visible part of one model change."""

    @property
    def added(self) -> Collection[Triple]: ...

    @property
    def removed(self) -> Collection[Triple]: ...


class OnePatternEvents:
    """What subscriptions that keep no solutions are delivered from (module docstring)."""

    __slots__ = ("_rows", "_singles")

    def __init__(self) -> None:
        #: one :class:`SinglePattern` per pattern subscribed to alone (while a subscription
        #: holds it), so that every model's subscription shares what it works out per triple
        self._singles: WeakValueDictionary[Pattern, SinglePattern] = WeakValueDictionary()
        #: the bindings given out during the revision, by pattern and triples: every model of
        #: a frame gains the same facts, and its events share one tuple
        self._rows: dict[tuple[SinglePattern, Collection[Triple]], tuple[Binding, ...]] = {}

    def single(self, pattern: Pattern, trigger: Trigger) -> SinglePattern | None:
        """The subscription's one pattern, if a subscription to it with ``trigger`` is to keep
        no solutions (its evaluator says what every view holds: the caller checks)."""
        single = self._singles.get(pattern) or SinglePattern(pattern)
        if trigger is Trigger.NEW_MATCHES and not single.one_to_one:
            return None  # a solution may have several supports: its solutions are kept
        self._singles[pattern] = single
        return single

    def new_revision(self) -> None:
        """Forget the bindings shared within the last revision."""
        self._rows = {}

    def new_matches(
        self, single: SinglePattern, added: Collection[Triple], fixed: Set[Triple]
    ) -> tuple[Binding, ...]:
        """The solutions the triples ``added`` (exactly, to a view that holds ``fixed``
        whatever its facts) bring, in the events' order: none when nothing new matches."""
        came = visible(single.matching(added), fixed)
        if not came:
            return ()
        held = came if isinstance(came, frozenset) else frozenset(came)
        key = (single, held)
        found = self._rows.get(key)
        if found is None:
            found = self._rows[key] = single.rows(held)
        return found

    @staticmethod
    def holds_after(
        single: SinglePattern,
        held: bool,
        added: Collection[Triple],
        removed: Collection[Triple],
        fixed: Set[Triple],
        holds: Callable[[], bool],
    ) -> bool:
        """Whether the pattern has a solution after the change, given whether it ``held``
        before: still, unless a solution went and ``holds`` (a look-up on the facts now) says
        no other is left; newly, when a matching triple came."""
        if held:
            return not visible(single.matching(removed), fixed) or holds()
        return bool(visible(single.matching(added), fixed))


def net(changes: Sequence[Change]) -> tuple[Collection[Triple], Collection[Triple]]:
    """What changes in a row (each exact) add and remove together: a triple is added when the
    first change that names it adds it and so does the last, removed when both remove it."""
    if len(changes) == 1:
        return changes[0].added, changes[0].removed
    first: dict[Triple, bool] = {}
    last: dict[Triple, bool] = {}
    for change in changes:
        for triple in change.removed:
            first.setdefault(triple, False)
            last[triple] = False
        for triple in change.added:
            first.setdefault(triple, True)
            last[triple] = True
    added = [t for t, came in first.items() if came and last[t]]
    removed = [t for t, came in first.items() if not came and not last[t]]
    return added, removed


def visible(triples: Collection[Triple], fixed: Set[Triple]) -> Collection[Triple]:
    """The triples a change to a model's facts makes visible or takes away: not the fixed
    ones (``triples`` itself when none is)."""
    if not triples or fixed.isdisjoint(triples):  # between sets: no triple hashed again
        return triples
    return [t for t in triples if t not in fixed]
