"""The OWL 2 RL A-box rules, each a single step, over a compiled T-box and a triple index.

Two directions of the same rule set:

- :func:`consequences` — what one triple yields together with the facts already in the index
  (forward; used to insert, and to over-delete in delete-and-rederive);
- :func:`derivable` — whether a triple follows in one step from the facts in the index (backward;
  used to re-derive what over-deletion removed).

Rules (names from the OWL 2 RL profile): cax-sco, cax-eqc (through the closed class table),
prp-spo1, prp-eqp, prp-inv1/2, prp-symp, prp-dom, prp-rng, prp-trp, prp-fp, prp-ifp, eq-sym,
eq-trans, eq-rep-s, eq-rep-p, eq-rep-o. Inconsistency rules (cax-dw, cls-nothing2, prp-fp on
literals, prp-pdw, eq-diff1) are checked by :func:`inconsistencies`.

No rule produces a triple whose subject is a literal, nor a reflexive ``x owl:sameAs x``.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from pyoxigraph import Literal

from oro_server.datatypes import same_value
from oro_server.index import TripleIndex
from oro_server.namespaces import V, short_name
from oro_server.tbox import CompiledTBox
from oro_server.types import Inconsistency, Term, Triple

_TYPE = V.type
_SAME = V.sameAs
_NONE: frozenset[Term] = frozenset()


def consequences(t: Triple, facts: TripleIndex, tbox: CompiledTBox) -> Iterator[Triple]:
    """Every triple one rule derives from ``t`` and the facts (which may or may not hold ``t``)."""
    s, p, o = t
    o_is_resource = not isinstance(o, Literal)
    if p == _TYPE:
        for d in tbox.superclasses.get(o, _NONE):
            yield (s, _TYPE, d)
    else:
        for q in tbox.superproperties.get(p, _NONE):
            yield (s, q, o)
        for c in tbox.domains.get(p, _NONE):
            yield (s, _TYPE, c)
        if o_is_resource:
            for q in tbox.inverses.get(p, _NONE):
                yield (o, q, s)
            if p in tbox.symmetric:
                yield (o, p, s)
            for c in tbox.ranges.get(p, _NONE):
                yield (o, _TYPE, c)
        if p in tbox.transitive:
            for z in facts.objects(o, p):
                yield (s, p, z)
            for x in facts.subjects(p, s):
                yield (x, p, o)
        if p in tbox.functional:
            for o2 in facts.objects(s, p):
                if o2 != o and o_is_resource and not isinstance(o2, Literal):
                    yield (o, _SAME, o2)
                    yield (o2, _SAME, o)
        if p in tbox.inverse_functional:
            for s2 in facts.subjects(p, o):
                if s2 != s:
                    yield (s, _SAME, s2)
                    yield (s2, _SAME, s)
    if p == _SAME:
        if s != o:
            yield (o, _SAME, s)
        for z in facts.objects(o, _SAME):
            if z != s:
                yield (s, _SAME, z)
        for x in facts.subjects(_SAME, s):
            if x != o:
                yield (x, _SAME, o)
        # eq-rep-s / eq-rep-o / eq-rep-p with this equality as the premise
        for p2, o2 in list(facts.with_subject(s)):
            if not (p2 == _SAME and o2 == o):
                yield (o, p2, o2)
        for s2, p2 in list(facts.with_object(s)):
            if not (p2 == _SAME and s2 == o):
                yield (s2, p2, o)
        for s2, o2 in list(facts.with_predicate(s)):
            yield (s2, o, o2)
    # eq-rep-s / eq-rep-o / eq-rep-p with this triple as the premise that gets rewritten
    for s2 in facts.objects(s, _SAME):
        if not (p == _SAME and o == s2):
            yield (s2, p, o)
    if o_is_resource:
        for o2 in facts.objects(o, _SAME):
            if not (p == _SAME and s == o2):
                yield (s, p, o2)
    for p2 in facts.objects(p, _SAME):
        yield (s, p2, o)


def derivable(t: Triple, facts: TripleIndex, tbox: CompiledTBox) -> bool:
    """Whether some rule derives ``t`` in one step from the facts (``t`` itself excluded)."""
    s, p, o = t
    if p == _SAME and s == o:
        return False  # no rule produces a reflexive sameAs (see the module's docstring)
    objects = facts.objects
    if p == _TYPE:
        for c in objects(s, _TYPE):
            if c != o and o in tbox.superclasses.get(c, _NONE):
                return True
        for prop in tbox.domain_of.get(o, _NONE):
            if facts.has_subject_with(s, prop):
                return True
        for prop in tbox.range_of.get(o, _NONE):
            if facts.has_object_with(prop, s):
                return True
    else:
        for sub in tbox.subproperties.get(p, _NONE):
            if sub != p and o in objects(s, sub):
                return True
        if not isinstance(o, Literal):
            for q in tbox.inverses.get(p, _NONE):
                if s in objects(o, q):
                    return True
            if p in tbox.symmetric and s != o and s in objects(o, p):
                return True
        if p in tbox.transitive:
            left = objects(s, p)
            right = facts.subjects(p, o)
            small, large = (left, right) if len(left) <= len(right) else (right, left)
            for z in small:
                if z in large:
                    return True
    if p == _SAME and s != o:
        if s in objects(o, _SAME):
            return True
        for z in objects(s, _SAME):
            if z not in (s, o) and o in objects(z, _SAME):
                return True
        for prop in tbox.functional:
            for x in facts.subjects(prop, s):
                if o in objects(x, prop):
                    return True
        for prop in tbox.inverse_functional:
            for y in objects(s, prop):
                if o in facts.subjects(prop, y):
                    return True
    # eq-rep-s, eq-rep-o, eq-rep-p
    for s2 in facts.subjects(_SAME, s):
        if s2 != s and o in objects(s2, p):
            return True
    if not isinstance(o, Literal):
        for o2 in facts.subjects(_SAME, o):
            if o2 != o and o2 in objects(s, p):
                return True
    return any(p2 != p and o in objects(s, p2) for p2 in facts.subjects(_SAME, p))


def inconsistencies(
    facts: TripleIndex, tbox: CompiledTBox, among: Iterable[Triple] | None = None
) -> list[Inconsistency]:
    """OWL 2 RL inconsistencies, all of them or only those involving the given facts."""
    found: dict[tuple[str, frozenset[Triple]], Inconsistency] = {}

    def report(rule: str, message: str, *triples: Triple) -> None:
        key = (rule, frozenset(triples))
        if key not in found:
            found[key] = Inconsistency(rule, message, tuple(sorted(triples, key=str)))

    candidates = facts if among is None else [t for t in among if t in facts]
    for t in candidates:
        s, p, o = t
        if p == _TYPE:
            if o == V.Nothing:
                report("cls-nothing2", f"{short_name(s)} is an instance of owl:Nothing", t)
            for other in tbox.disjoint.get(o, _NONE):
                if other in facts.objects(s, _TYPE):
                    report(
                        "cax-dw",
                        f"{short_name(s)} is both a {short_name(o)} and a {short_name(other)},"
                        " which are disjoint",
                        t,
                        (s, _TYPE, other),
                    )
        if p in tbox.functional and isinstance(o, Literal):
            for o2 in facts.objects(s, p):
                if isinstance(o2, Literal) and not same_value(o, o2):  # dt-eq: one value
                    report(
                        "prp-fp",
                        f"{short_name(p)} is functional but {short_name(s)} has two values:"
                        f" {short_name(o)} and {short_name(o2)}",
                        t,
                        (s, p, o2),
                    )
        for q in tbox.disjoint_properties.get(p, _NONE):
            if o in facts.objects(s, q):
                report(
                    "prp-pdw",
                    f"{short_name(p)} and {short_name(q)} are disjoint but both link"
                    f" {short_name(s)} to {short_name(o)}",
                    t,
                    (s, q, o),
                )
        if p in (_SAME, V.differentFrom) and (
            o in facts.objects(s, V.differentFrom if p == _SAME else _SAME)
        ):
            other_p = V.differentFrom if p == _SAME else _SAME
            report(
                "eq-diff1",
                f"{short_name(s)} is said to be both the same as and different from"
                f" {short_name(o)}",
                t,
                (s, other_p, o),
            )
    return list(found.values())
