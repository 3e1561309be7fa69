"""prp-spo2 (property chains, any length) and prp-key (keys), forward and backward.

- prp-spo2: ``p owl:propertyChainAxiom (p1 ... pn)`` and ``x0 p1 x1 ... pn xn`` give
  ``x0 p xn``. A triple of any link extends to the left and to the right through the facts, so
  the chain completes whichever link comes last.
- prp-key: ``C owl:hasKey (p1 ... pn)``, ``x`` and ``y`` both ``C``s and sharing a value of every
  ``pi`` give ``x owl:sameAs y`` (values may be literals; the individuals are resources).

Called by :mod:`oro_server.rules` with the chains and keys of the triple's property or class
(:class:`~oro_server.owl_axioms.PropertyRules`, :class:`~oro_server.owl_axioms.ClassRules`).
A two-link chain, one step to either side of the triple, is joined forward by
:func:`oro_server.rules.consequences` itself, from the record's ``chain_next`` and
``chain_prev``; :func:`chain_consequences` takes the longer ones.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Set

from pyoxigraph import Literal

from oro_server.index import TripleIndex
from oro_server.namespaces import V
from oro_server.owl_axioms import ChainPlace, Expressions
from oro_server.types import Term, Triple

_TYPE = V.type
_SAME = V.sameAs
_EMPTY: frozenset[Term] = frozenset()


def _walk(
    start: set[Term], links: tuple[Term, ...], facts: TripleIndex, *, forward: bool
) -> set[Term] | frozenset[Term]:
    if not links:
        return start
    if len(start) == 1 and len(links) == 1:  # one step from one node: the index's own set
        (node,) = start
        if not forward:
            return facts.subjects(links[0], node)
        return _EMPTY if isinstance(node, Literal) else facts.objects(node, links[0])
    frontier: set[Term] | frozenset[Term] = start
    for link in links:
        step: set[Term] = set()
        for node in frontier:
            if forward:
                if not isinstance(node, Literal):
                    step.update(facts.objects(node, link))
            else:
                step.update(facts.subjects(link, node))
        if not step:
            return step
        frontier = step
    return frontier


def chain_consequences(
    t: Triple,
    facts: TripleIndex,
    places: tuple[ChainPlace, ...],
    out: list[Triple],
    held_o: Mapping[Term, Set[Term]],
) -> None:
    """Append to ``out`` what prp-spo2 derives with ``t`` as one link of a chain, at each of its
    property's ``places``, given ``held_o``, the object's entry of the index (its values by
    property: empty for a literal)."""
    s, _, o = t
    for prop, before, after in places:
        if not before:
            lefts: Collection[Term] = (s,)
        elif len(before) == 1:
            holders = facts.pos.get(before[0])
            if holders is None:
                continue
            lefts = holders.get(s, _EMPTY)
        else:
            lefts = _walk({s}, before, facts, forward=False)
        if not lefts:
            continue
        if not after:
            rights: Collection[Term] = (o,)
        elif len(after) == 1:
            rights = held_o.get(after[0], _EMPTY)
        else:
            rights = _walk({o}, after, facts, forward=True)
        for left in lefts:
            for right in rights:
                out.append((left, prop, right))


def chain_derivable(t: Triple, facts: TripleIndex, ex: Expressions) -> bool:
    """Whether some chain of ``t``'s property links its subject to its object."""
    s, p, o = t
    for chain in ex.chains_of.get(p, ()):
        # walk to the last link's subjects, and look for one of them among o's holders
        if len(chain) == 2:  # the common case: one step, the index's own set
            before_last = facts.objects(s, chain[0])
        else:
            before_last = _walk({s}, chain[:-1], facts, forward=True)
        if before_last and not facts.subjects(chain[-1], o).isdisjoint(before_last):
            return True
    return False


def _shares_values(x: Term, y: Term, props: tuple[Term, ...], facts: TripleIndex) -> bool:
    for prop in props:
        mine = facts.objects(x, prop)
        theirs = facts.objects(y, prop)
        if not mine or not theirs or mine.isdisjoint(theirs):
            return False
    return True


def _same_key(
    x: Term,
    cls: Term,
    props: tuple[Term, ...],
    facts: TripleIndex,
    out: list[Triple],
    through: tuple[Term, Term] | None = None,
) -> None:
    """Append ``x owl:sameAs y`` and back to ``out`` for every ``y`` that is a ``cls`` and
    shares ``x``'s values of the key ``props``; with
    ``through`` (a key property and one value of ``x``'s), only those that share that value.
    The candidates come from the smallest set every such ``y`` is in: the holders of
    ``through``, or of ``x``'s values of the key property it shares with the fewest others."""
    mine = facts.spo.get(x)
    if mine is None:
        return
    values_of: list[set[Term] | frozenset[Term]] = []
    for prop in props:
        held = mine.get(prop)
        if not held:
            return  # x lacks a value of the key
        values_of.append(held)
    best: list[set[Term] | frozenset[Term]] | None = None
    best_size = 0
    if through is not None:
        holders = facts.subjects(*through)
        best, best_size = [holders], len(holders)
    for prop, values in zip(props, values_of, strict=True):
        if best is not None and best_size <= len(values):
            continue  # at least one holder per value: no smaller than the best so far
        found = [facts.subjects(prop, v) for v in values]
        size = sum(len(h) for h in found)
        if best is None or size < best_size:
            best, best_size = found, size
    assert best is not None  # a key has one property at least
    seen: set[Term] = {x}
    for holders in best:
        for y in holders:
            if y in seen:
                continue
            seen.add(y)
            if cls in facts.objects(y, _TYPE) and _shares_values(x, y, props, facts):
                out.append((x, _SAME, y))
                out.append((y, _SAME, x))


def key_consequences(
    t: Triple,
    facts: TripleIndex,
    keys: tuple[tuple[Term, tuple[Term, ...]], ...],
    out: list[Triple],
    mine: Mapping[Term, Set[Term]],
) -> None:
    """Append to ``out`` what prp-key derives with ``t`` as one of its subject's key values,
    for the ``keys`` (class, properties) its property is one property of (then the other
    individual shares that very value: a derivation without ``t`` needs no ``t``), given
    ``mine``, the subject's entry of the index."""
    s, p, o = t
    by_value = facts.pos.get(p)
    holders = _EMPTY if by_value is None else by_value.get(o, _EMPTY)
    if not holders or (len(holders) == 1 and s in holders):
        return  # no one else holds that value
    for cls, props in keys:
        for prop in props:
            if prop not in mine:
                break  # s lacks a value of the key
        else:
            if cls in mine.get(_TYPE, _EMPTY):
                _same_key(s, cls, props, facts, out, (p, o))


def type_key_consequences(
    t: Triple,
    facts: TripleIndex,
    keys: tuple[tuple[Term, ...], ...],
    out: list[Triple],
    mine: Mapping[Term, Set[Term]],
) -> None:
    """Append to ``out`` what prp-key derives with ``t`` as the type of one individual, for its
    class's ``keys``, given ``mine``, the individual's entry of the index."""
    s, _, o = t
    for props in keys:
        for prop in props:
            if prop not in mine:
                break  # s lacks a value of the key: no one shares them all
        else:
            _same_key(s, o, props, facts, out)


def key_identifies(a: Term, b: Term, facts: TripleIndex, ex: Expressions) -> bool:
    """Whether a key makes ``a`` and ``b`` the same."""
    types_a = facts.objects(a, _TYPE)
    types_b = facts.objects(b, _TYPE)
    return any(
        cls in types_a and cls in types_b and _shares_values(a, b, props, facts)
        for cls, props in ex.keys
    )
