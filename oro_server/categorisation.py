"""ORO's categorisation: what two resources share, how they differ, and which properties tell a
set of candidates apart ("which box? the black one or the white one?").

Pure functions over a closed :class:`FactView` (see :mod:`oro_server.lookup`). Only facts in
which a resource is the *subject* describe it. ``rdf:type`` is compared by the most specific
classes, never by the whole hierarchy: two boxes are both ``Box``, not also both ``Container``
and ``PhysicalObject``. ``owl:sameAs``, ``owl:differentFrom``, ``rdfs:label`` and
``rdfs:comment`` are left out everywhere: they are about names and identity, not about what a
thing is like (a dialogue must not offer "the W_BOX one").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Final

from pyoxigraph import NamedNode

from oro_server.exceptions import InvalidArgument
from oro_server.facts import FactView
from oro_server.lookup import UNINFORMATIVE_CLASSES, most_specific, require_known, term_key
from oro_server.namespaces import V, short_name
from oro_server.types import Term

#: Predicates that never make two resources alike or different.
IGNORED_PREDICATES: Final = frozenset({V.sameAs, V.differentFrom, V.label, V.comment})


@dataclass(frozen=True)
class Difference:
    """One property two resources both have, with different values: ``values`` maps each of
    them to its values (for ``rdf:type``, its most specific classes below the classes they
    share)."""

    property: NamedNode
    values: Mapping[Term, frozenset[Term]] = field(hash=False)


@dataclass(frozen=True)
class Discrimination:
    """Which properties tell the candidates apart.

    ``complete``: every candidate has a value and no two share one, so the property alone
    names each candidate (sorted by short name). ``partial``: the property splits the
    candidates into at least two groups, but not completely; best first (see
    :func:`discriminate`). ``values`` maps every listed property to each candidate's values
    (empty when the candidate has none).
    """

    complete: tuple[NamedNode, ...]
    partial: tuple[NamedNode, ...]
    values: Mapping[NamedNode, Mapping[Term, frozenset[Term]]] = field(hash=False)


def similarities(facts: FactView, a: Term, b: Term) -> list[tuple[NamedNode, Term]]:
    """The ``(property, value)`` pairs both ``a`` and ``b`` have, sorted.

    For ``rdf:type`` only the most specific classes they share (two boxes: ``Box``; a box and
    a trashbin: ``Container``). Pairs whose value is ``a`` or ``b`` themselves are left out.
    """
    require_known(facts, a)
    require_known(facts, b)
    shared_classes = _classes(facts, a) & _classes(facts, b)
    found: set[tuple[NamedNode, Term]] = {(V.type, c) for c in most_specific(facts, shared_classes)}
    for _, p, o in facts.match(s=a):
        if (
            isinstance(p, NamedNode)
            and p not in IGNORED_PREDICATES
            and p != V.type
            and o not in (a, b)
            and (b, p, o) in facts
        ):
            found.add((p, o))
    return sorted(found, key=lambda pair: (term_key(pair[0]), term_key(pair[1])))


def differences(facts: FactView, a: Term, b: Term) -> list[Difference]:
    """The properties both ``a`` and ``b`` have, with different values; sorted by short name.

    For ``rdf:type``, each side's most specific classes that are not shared, that is just below
    their most specific common superclass (ORO: ``B_BOX`` is a ``Box``, ``PINK_TRASHBIN`` a
    ``Trashbin``, both ``Container``). A side whose most specific classes are all shared (a
    ``Box`` against a bare ``Container``) shows those.
    """
    require_known(facts, a)
    require_known(facts, b)
    found: list[Difference] = []

    classes_a, classes_b = _classes(facts, a), _classes(facts, b)
    if classes_a and classes_b:
        common = classes_a & classes_b
        direct_a = frozenset(most_specific(facts, classes_a))
        direct_b = frozenset(most_specific(facts, classes_b))
        types_a = (direct_a - common) or direct_a
        types_b = (direct_b - common) or direct_b
        if types_a != types_b:
            found.append(Difference(V.type, _freeze({a: types_a, b: types_b})))

    values_a, values_b = _property_values(facts, a), _property_values(facts, b)
    for p in values_a.keys() & values_b.keys():
        if values_a[p] != values_b[p]:
            found.append(Difference(p, _freeze({a: values_a[p], b: values_b[p]})))
    found.sort(key=lambda d: term_key(d.property))
    return found


def discriminate(facts: FactView, candidates: Sequence[Term]) -> Discrimination:
    """ORO's ``discriminate``: which properties tell ``candidates`` apart.

    Each candidate is described by the facts it is the subject of, ``rdf:type`` by its most
    specific classes. A property any candidate has is considered; the ones without it count as
    having no value. It is *complete* when every candidate has a value and no value is shared
    by two candidates; *partial* when the candidates' value sets are not all the same but it is
    not complete. Partial properties come best first: by how many candidates they single out
    (a value no other candidate has), then by how many groups of equal values they make, then
    by short name.

    Duplicated candidates count once; fewer than two distinct candidates raise
    :class:`InvalidArgument`, a candidate that appears nowhere :class:`UnknownTerm`.
    """
    distinct = list(dict.fromkeys(candidates))
    if len(distinct) < 2:
        raise InvalidArgument(
            f"discriminate needs at least two distinct candidates, got {len(distinct)}",
            candidates=[short_name(c) for c in distinct],
        )
    for candidate in distinct:
        require_known(facts, candidate)

    described: dict[Term, dict[NamedNode, frozenset[Term]]] = {}
    for candidate in distinct:
        properties = _property_values(facts, candidate)
        types = frozenset(most_specific(facts, _classes(facts, candidate)))
        if types:
            properties[V.type] = types
        described[candidate] = properties

    every_property = {p for properties in described.values() for p in properties}
    complete: list[NamedNode] = []
    partial: list[tuple[int, int, tuple[int, str, str], NamedNode]] = []
    values: dict[NamedNode, Mapping[Term, frozenset[Term]]] = {}
    for p in every_property:
        per_candidate = {c: described[c].get(p, frozenset()) for c in distinct}
        groups = set(per_candidate.values())
        if len(groups) < 2:
            continue
        values[p] = _freeze(per_candidate)
        all_values = [v for vs in per_candidate.values() for v in vs]
        if all(per_candidate.values()) and len(all_values) == len(set(all_values)):
            complete.append(p)
            continue
        singled_out = sum(
            1
            for c, vs in per_candidate.items()
            if any(all(v not in other for d, other in per_candidate.items() if d != c) for v in vs)
        )
        partial.append((-singled_out, -len(groups), term_key(p), p))

    complete.sort(key=term_key)
    partial.sort(key=lambda entry: entry[:3])
    return Discrimination(
        complete=tuple(complete),
        partial=tuple(p for *_, p in partial),
        values=MappingProxyType(values),
    )


def _classes(facts: FactView, term: Term) -> set[NamedNode]:
    return {
        o
        for _, _, o in facts.match(s=term, p=V.type)
        if isinstance(o, NamedNode) and o not in UNINFORMATIVE_CLASSES
    }


def _property_values(facts: FactView, term: Term) -> dict[NamedNode, frozenset[Term]]:
    """What ``term`` is the subject of, by predicate, without types and ignored predicates."""
    found: dict[NamedNode, set[Term]] = {}
    for _, p, o in facts.match(s=term):
        if isinstance(p, NamedNode) and p not in IGNORED_PREDICATES and p != V.type:
            found.setdefault(p, set()).add(o)
    return {p: frozenset(vs) for p, vs in found.items()}


def _freeze(values: Mapping[Term, frozenset[Term]]) -> Mapping[Term, frozenset[Term]]:
    return MappingProxyType(dict(values))


__all__ = [
    "IGNORED_PREDICATES",
    "Difference",
    "Discrimination",
    "differences",
    "discriminate",
    "similarities",
]
