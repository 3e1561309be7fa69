"""RDF collections (``rdf:first`` / ``rdf:rest`` chains ending in ``rdf:nil``) read from triples.

OWL writes the operands of ``owl:intersectionOf``, ``owl:unionOf``, ``owl:oneOf``,
``owl:propertyChainAxiom``, ``owl:hasKey``, ``owl:members`` and ``owl:distinctMembers`` as RDF
lists. :class:`ListReader` reads them from a T-box's triples, whether the ontology was loaded or
its axioms were told to a model one triple at a time: a list is read only once it is whole. A
list that is not well formed (a cell with no ``rdf:first``, two of them, a second ``rdf:rest``,
a cycle, or a chain that never reaches ``rdf:nil``) reads as ``None``, and the axiom that uses
it is ignored, as a list still being told is: the rules it would feed cannot fire on half of it.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

from oro_server.namespaces import V
from oro_server.types import Term, Triple


class ListReader:
    """The list cells of a set of triples, and the lists they make."""

    __slots__ = ("_first", "_rest")

    def __init__(self, triples: Iterable[Triple]) -> None:
        self._first: dict[Term, list[Term]] = defaultdict(list)
        self._rest: dict[Term, list[Term]] = defaultdict(list)
        for s, p, o in triples:
            if p == V.first:
                self._first[s].append(o)
            elif p == V.rest:
                self._rest[s].append(o)

    def read(self, head: Term) -> tuple[Term, ...] | None:
        """The members of the list that starts at ``head``, in order, or ``None`` if there is no
        whole, well-formed list there."""
        members: list[Term] = []
        seen: set[Term] = set()
        cell = head
        while cell != V.nil:
            if cell in seen:
                return None
            seen.add(cell)
            firsts = self._first.get(cell, ())
            rests = self._rest.get(cell, ())
            if len(firsts) != 1 or len(rests) != 1:
                return None
            members.append(firsts[0])
            cell = rests[0]
        return tuple(members)
