"""One triple pattern's solutions, read off the triples it matches, without a join.

The solutions of a single pattern in a model are the model's triples that match it (its
constants equal, a variable written twice bound to the same term twice), each written as the
binding of the pattern's variables. When the pattern has no ``*`` (every variable is the
user's, none projected out), a solution and its triple determine each other: a revision's
new solutions are then the bindings of the triples it made visible, and the event bus
(:mod:`oro_server.events`) delivers such a subscription's events from the revision's changes
alone, keeping no solutions (:attr:`SinglePattern.one_to_one`).

:class:`SinglePattern` says which triples match and writes their bindings in the order events
list them (:meth:`SinglePattern.rows`); the bus shares one instance between the
subscriptions to the same pattern, so that a triple every model of a frame gains (the same
scene seen by every agent) has its binding and its place in the order worked out once.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable
from typing import Final

from pyoxigraph import Variable

from oro_server.grammar import is_generated_variable
from oro_server.types import Binding, Pattern, Term, Triple

#: how many triples' bindings a :class:`SinglePattern` remembers before it starts again
ROWS_KEPT: Final = 65_536

_Row = tuple[tuple[str, ...], Binding]


class SinglePattern:
    """One triple pattern as a function of the triples it matches (module docstring).

    The bindings it gives are shared between the events that list them: read-only."""

    __slots__ = ("__weakref__", "_constants", "_order", "_repeats", "_rows", "_slots", "pattern")

    def __init__(self, pattern: Pattern) -> None:
        self.pattern = pattern
        constants: list[tuple[int, Term]] = []
        first: dict[str, int] = {}
        repeats: list[tuple[int, int]] = []
        for i, part in enumerate(pattern):
            if isinstance(part, Variable):
                at = first.setdefault(part.value, i)
                if at != i:
                    repeats.append((at, i))
            else:
                constants.append((i, part))
        self._constants = tuple(constants)
        self._repeats = tuple(repeats)
        #: (name, position) of each variable, in the order they appear; the ``*`` left out
        self._slots = tuple(
            (name, i) for name, i in first.items() if not is_generated_variable(name)
        )
        #: the positions whose terms order the bindings: the variables' names sorted
        self._order = tuple(i for _, i in sorted(self._slots))
        self._rows: dict[Triple, _Row] = {}

    @property
    def one_to_one(self) -> bool:
        """Whether each solution is the binding of exactly one triple (no ``*``)."""
        return len(self._slots) + len(self._constants) + len(self._repeats) == 3

    @property
    def matches_every_triple(self) -> bool:
        """Whether every triple matches (three distinct variables)."""
        return not self._constants and not self._repeats

    def matches(self, triple: Triple) -> bool:
        """Whether ``triple`` matches the pattern."""
        for i, term in self._constants:
            if triple[i] != term:
                return False
        return all(triple[a] == triple[b] for a, b in self._repeats)

    def matching(self, triples: Collection[Triple]) -> Collection[Triple]:
        """The triples of ``triples`` that match (``triples`` itself when they all do)."""
        if self.matches_every_triple:
            return triples
        return [t for t in triples if self.matches(t)]

    def rows(self, triples: Iterable[Triple]) -> tuple[Binding, ...]:
        """The bindings of matching ``triples``, in the order events list bindings (by their
        terms' text, the variables taken by name, as :class:`~oro_server.events.EventBus`
        orders any solutions)."""
        known = self._rows
        found: list[_Row] = []
        for triple in triples:
            row = known.get(triple)
            if row is None:
                if len(known) >= ROWS_KEPT:
                    known.clear()
                row = known[triple] = (
                    tuple(str(triple[i]) for i in self._order),
                    {name: triple[i] for name, i in self._slots},
                )
            found.append(row)
        found.sort(key=_text)
        return tuple(binding for _, binding in found)


def _text(row: _Row) -> tuple[str, ...]:
    return row[0]
