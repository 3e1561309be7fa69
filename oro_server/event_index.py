"""Which subscriptions a model change may concern, found without asking every subscription.

Each subscription has a cheap :class:`Filter`: the constant predicates of its patterns, the
constant classes of its ``rdf:type`` patterns, and whether a pattern has a variable predicate
(any change may concern it) or an ``rdf:type`` pattern a variable class (any ``rdf:type``
change may). A change's visible part (:class:`Touched`) gives the predicates and classes it
touches, worked out only when asked. A :class:`SubscriptionIndex` holds subscriptions by those
terms, so that a change finds its candidates (a superset of those whose filter accepts it)
without visiting the others: what a write costs does not grow with the subscriptions it cannot
touch. The event bus (:mod:`oro_server.events`) keeps one per watched model and one for the
subscriptions on every model.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Generic, TypeVar

from oro_server.namespaces import V
from oro_server.types import ModelChange, NamedNode, Pattern, Term

_TYPE = V.type


class Filter:
    """What a change must touch to concern a subscription to ``patterns`` (module docstring)."""

    __slots__ = ("any_predicate", "any_type", "id", "predicates", "type_objects")

    def __init__(self, sub_id: str, patterns: Sequence[Pattern]) -> None:
        self.id = sub_id
        # A pattern whose predicate is not a constant IRI may match anything.
        self.any_predicate = False
        # An rdf:type pattern whose class is not a constant: any rdf:type change may matter.
        self.any_type = False
        predicates: set[Term] = set()
        type_objects: set[Term] = set()
        for _, p, o in patterns:
            if not isinstance(p, NamedNode):
                self.any_predicate = True
            elif p == _TYPE:
                if isinstance(o, NamedNode):
                    type_objects.add(o)
                else:
                    self.any_type = True
            else:
                predicates.add(p)
        self.predicates = frozenset(predicates)
        self.type_objects = frozenset(type_objects)

    def may_be_affected(self, touched: Touched) -> bool:
        """Whether the change ``touched`` may change the subscription's solutions."""
        if self.any_predicate:
            return touched.any
        if self.any_type and touched.has_type:
            return True
        return not (
            self.predicates.isdisjoint(touched.predicates)
            and self.type_objects.isdisjoint(touched.type_objects)
        )


_S = TypeVar("_S", bound=Filter)


class Touched:
    """What the visible part of one model change touches, worked out once per change, and
    only when asked: a subscription whose predicate is a variable needs only to know that the
    change touches something (``any``)."""

    __slots__ = ("_predicates", "_type_objects", "added", "any", "removed")

    def __init__(self, change: ModelChange) -> None:
        self.added = change.visible_added
        self.removed = change.visible_removed
        self.any = bool(self.added or self.removed)
        self._predicates: frozenset[Term] | None = None
        self._type_objects: frozenset[Term] | None = None

    @property
    def predicates(self) -> frozenset[Term]:
        """The predicates of the triples added and removed."""
        if self._predicates is None:
            predicates = {p for _, p, _ in self.added}
            predicates.update(p for _, p, _ in self.removed)
            self._predicates = frozenset(predicates)
        return self._predicates

    @property
    def type_objects(self) -> frozenset[Term]:
        """The classes of the ``rdf:type`` triples added and removed."""
        if self._type_objects is None:
            if _TYPE in self.predicates:
                self._type_objects = frozenset(
                    [o for _, p, o in self.added if p == _TYPE]
                    + [o for _, p, o in self.removed if p == _TYPE]
                )
            else:
                self._type_objects = frozenset()
        return self._type_objects

    @property
    def has_type(self) -> bool:
        """Whether an ``rdf:type`` triple is added or removed."""
        return bool(self.type_objects)


class SubscriptionIndex(Generic[_S]):
    """Subscriptions by what a change must touch for them to be affected (the cheap filter's
    terms), so that a change finds its candidates without visiting the others."""

    __slots__ = ("any_predicate", "any_type", "by_predicate", "by_type")

    def __init__(self) -> None:
        self.by_predicate: dict[Term, dict[str, _S]] = {}
        self.by_type: dict[Term, dict[str, _S]] = {}
        self.any_type: dict[str, _S] = {}
        self.any_predicate: dict[str, _S] = {}

    def add(self, sub: _S) -> None:
        if sub.any_predicate:
            self.any_predicate[sub.id] = sub
            return  # every change may touch it: the other entries would add nothing
        if sub.any_type:
            self.any_type[sub.id] = sub
        for predicate in sub.predicates:
            self.by_predicate.setdefault(predicate, {})[sub.id] = sub
        for cls in sub.type_objects:
            self.by_type.setdefault(cls, {})[sub.id] = sub

    def remove(self, sub: _S) -> None:
        self.any_predicate.pop(sub.id, None)
        self.any_type.pop(sub.id, None)
        for table, terms in ((self.by_predicate, sub.predicates), (self.by_type, sub.type_objects)):
            for term in terms:
                entry = table.get(term)
                if entry is not None:
                    entry.pop(sub.id, None)
                    if not entry:
                        del table[term]

    def __bool__(self) -> bool:
        return bool(self.by_predicate or self.by_type or self.any_type or self.any_predicate)

    def candidates(self, touched: Touched, into: dict[str, _S]) -> None:
        """Add to ``into`` every subscription here that ``touched`` may affect (a superset of
        those :meth:`Filter.may_be_affected` accepts)."""
        if not touched.any:
            return
        into.update(self.any_predicate)
        if not (self.by_predicate or self.by_type or self.any_type):
            return  # what the change touches can add nobody else
        if touched.has_type:
            into.update(self.any_type)
            for cls in touched.type_objects:
                if (found := self.by_type.get(cls)) is not None:
                    into.update(found)
        for predicate in touched.predicates:
            if (found := self.by_predicate.get(predicate)) is not None:
                into.update(found)
