"""The OWL 2 RL rules of class expressions, forward and backward, over :mod:`oro_server.owl_axioms`.

cls-int1 (``x`` in every class of an intersection is in the intersection), cls-svf1/svf2
(``someValuesFrom``, ``owl:Thing`` as the filler), cls-avf (``allValuesFrom``), cls-hv1/hv2
(``hasValue``), cls-maxc2, cls-maxqc3/maxqc4 (a max (qualified) cardinality of 1 identifies two
values). cls-int2 and cls-uni are the class table's (scm-int, scm-uni, then cax-sco); cls-oo's
facts are the T-box's seeds (:attr:`~oro_server.tbox.CompiledTBox.seeds`); the inconsistency
rules (cls-com, cls-maxc1, cls-maxqc1/2) are :mod:`oro_server.consistency`'s.

:func:`class_consequences` (a type triple) and :func:`value_consequences` (a property triple)
are called by :mod:`oro_server.rules` with the record of what the triple's class or property
fires (:attr:`~oro_server.owl_axioms.Expressions.by_class`, ``by_property``), and
:func:`class_derivable` only for triples whose class or property a rule here derives; cls-svf2
forward reads no other fact, and :func:`oro_server.rules.consequences` takes its types from the
record itself (:attr:`~oro_server.owl_axioms.PropertyRules.svf_any`). A literal
value never gets a type (its types are not stored: :mod:`oro_server.datatypes`):
``someValuesFrom`` or ``onClass`` a datatype matches a literal whose value is in that datatype's
value space (``"1.0"^^xsd:decimal`` is an ``xsd:integer``), and
a ``hasValue`` literal matches any literal of the same value (dt-eq).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Set

from pyoxigraph import Literal

from oro_server.datatypes import has_type as literal_has_type
from oro_server.datatypes import same_value
from oro_server.index import TripleIndex
from oro_server.namespaces import V
from oro_server.owl_axioms import ClassRules, Expressions, MaxRule, PropertyRules
from oro_server.types import Term, Triple

_TYPE = V.type
_SAME = V.sameAs
_THING = V.Thing
_NONE: frozenset[Term] = frozenset()


def has_type(facts: TripleIndex, y: Term, cls: Term) -> bool:
    """Whether ``y`` is a ``cls`` in the facts (a literal: whether its value is of ``cls``)."""
    if isinstance(y, Literal):
        return literal_has_type(y, cls.value) if not isinstance(cls, Literal) else False
    return cls in facts.objects(y, _TYPE)


def same_term(a: Term, b: Term) -> bool:
    """Whether two terms are one: the same resource, or two literals of one value (dt-eq)."""
    if a == b:
        return True
    return isinstance(a, Literal) and isinstance(b, Literal) and same_value(a, b)


def qualifies(facts: TripleIndex, y: Term, rule: MaxRule) -> bool:
    """Whether ``y`` counts towards a max (qualified) cardinality restriction."""
    on_class = rule[3]
    return on_class is None or on_class == _THING or has_type(facts, y, on_class)


def holders_of_type(facts: TripleIndex, prop: Term, value: Term, cls: Term) -> Iterator[Term]:
    """Every ``x`` with ``x prop value`` that is a ``cls``, read from the smaller side: the
    value's holders, or the class's instances (a table holds many things, few of them boxes)."""
    by_value = facts.subjects(prop, value)
    if not by_value:
        return
    members = facts.subjects(_TYPE, cls)
    if len(by_value) <= len(members):
        for x in by_value:
            if cls in facts.objects(x, _TYPE):
                yield x
    else:
        for x in members:
            if value in facts.objects(x, prop):
                yield x


def _identify(a: Term, b: Term, out: list[Triple]) -> None:
    if a != b and not isinstance(a, Literal) and not isinstance(b, Literal):
        out.append((a, _SAME, b))
        out.append((b, _SAME, a))


def class_consequences(
    t: Triple,
    facts: TripleIndex,
    rules: ClassRules,
    out: list[Triple],
    held: Mapping[Term, Set[Term]],
) -> None:
    """Append to ``out`` what the class-expression rules derive from the type triple ``t`` and
    the facts, its class's :class:`~oro_server.owl_axioms.ClassRules` given, and ``held``, the
    subject's entry of the index (its values by property)."""
    s = t[0]
    if rules.intersections:  # cls-int1
        types = held.get(_TYPE, _NONE)
        for cls, others in rules.intersections:
            for m in others:
                if m not in types:
                    break
            else:
                out.append((s, _TYPE, cls))
    if rules.svf_values:  # cls-svf1, s as the value
        by_value = facts.pos
        for cls, prop in rules.svf_values:
            holders = by_value.get(prop)
            if holders is not None:
                for x in holders.get(s, _NONE):
                    out.append((x, _TYPE, cls))
    if rules.avf:  # cls-avf, s as the restricted one
        for prop, filler in rules.avf:
            for y in held.get(prop, _NONE):
                if not isinstance(y, Literal):
                    out.append((y, _TYPE, filler))
    if rules.hv:  # cls-hv1
        for prop, value in rules.hv:
            out.append((s, prop, value))
    if rules.max_restricted:  # cls-maxc2, cls-maxqc3/4, s restricted
        for rule in rules.max_restricted:
            values_held = held.get(rule[1], _NONE)
            if len(values_held) < 2:
                continue  # one value or none: nothing to identify
            values = [y for y in values_held if qualifies(facts, y, rule)]
            for i, a in enumerate(values):
                for b in values[i + 1 :]:
                    _identify(a, b, out)
    if rules.max_qualified:  # cls-maxqc3, s as a qualified value
        for rule in rules.max_qualified:
            for x in holders_of_type(facts, rule[1], s, rule[0]):
                for y in facts.objects(x, rule[1]):
                    if y != s and qualifies(facts, y, rule):
                        _identify(s, y, out)


def value_consequences(
    t: Triple,
    facts: TripleIndex,
    rules: PropertyRules,
    out: list[Triple],
    held: Mapping[Term, Set[Term]],
    held_o: Mapping[Term, Set[Term]],
) -> None:
    """Append to ``out`` what the class-expression rules derive from the property triple ``t``
    and the facts, its property's :class:`~oro_server.owl_axioms.PropertyRules` given (but
    cls-svf2's types: see the module's docstring), and the subject's and the value's entries
    of the index (``held``, ``held_o``: empty for a literal)."""
    s, p, o = t
    o_is_literal = isinstance(o, Literal)
    if rules.svf:  # cls-svf1
        if o_is_literal:
            for cls, filler in rules.svf:
                if has_type(facts, o, filler):
                    out.append((s, _TYPE, cls))
        else:
            o_types = held_o.get(_TYPE, _NONE)
            for cls, filler in rules.svf:
                if filler in o_types:
                    out.append((s, _TYPE, cls))
    if rules.avf or rules.max_one:
        types = held.get(_TYPE, _NONE)
        if rules.avf and not o_is_literal:  # cls-avf
            for cls, filler in rules.avf:
                if cls in types:
                    out.append((o, _TYPE, filler))
        if rules.max_one:  # cls-maxc2, cls-maxqc3/4, o as a value
            values = held.get(p, _NONE)
            if len(values) > 1 or (values and o not in values):  # a value besides o
                for rule in rules.max_one:
                    if rule[0] in types and qualifies(facts, o, rule):
                        for y in values:
                            if y != o and qualifies(facts, y, rule):
                                _identify(o, y, out)
    for cls, value in rules.hv:  # cls-hv2
        if same_term(value, o):
            out.append((s, _TYPE, cls))


def class_derivable(t: Triple, facts: TripleIndex, ex: Expressions) -> bool:
    """Whether a class-expression rule derives ``t`` in one step from the facts."""
    s, p, o = t
    if p == _TYPE:
        for members in ex.intersections.get(o, ()):  # cls-int1
            types = facts.objects(s, _TYPE)
            if o not in members and all(m in types for m in members):
                return True
        for prop, filler in ex.svf_of.get(o, ()):  # cls-svf1, cls-svf2
            for y in facts.objects(s, prop):
                if filler == _THING or has_type(facts, y, filler):
                    return True
        for cls, prop in ex.avf_by_filler.get(o, ()):  # cls-avf: a cls holds s as a prop value
            if not facts.subjects(prop, s).isdisjoint(facts.subjects(_TYPE, cls)):
                return True
        for prop, value in ex.hv_of.get(o, ()):  # cls-hv2
            values = facts.objects(s, prop)
            if value in values or (
                isinstance(value, Literal) and any(same_term(value, v) for v in values)
            ):
                return True
        return False
    for cls, value in ex.hv_by_prop.get(p, ()):  # cls-hv1
        if value == o and cls in facts.objects(s, _TYPE):
            return True
    return False


def asserted_svf(t: Triple, facts: TripleIndex, asserted: Set[Triple], ex: Expressions) -> bool:
    """Whether ``t`` (a type triple) follows by cls-svf1/svf2 from asserted facts alone: a
    value of the restriction's property asserted, and asserted of the filler (or any value,
    for ``owl:Thing``). Such a type stays whatever inferences go."""
    s, _, o = t
    held = facts.spo.get(s)
    if held is None:
        return False
    for prop, filler in ex.svf_of.get(o, ()):
        for y in held.get(prop, _NONE):
            if (s, prop, y) in asserted and (filler == _THING or (y, _TYPE, filler) in asserted):
                return True
    return False


def class_identifies(a: Term, b: Term, facts: TripleIndex, ex: Expressions) -> bool:
    """cls-maxc2, cls-maxqc3/4: some ``x`` of a restriction with at most one value has both."""
    for rule in ex.max_rules:
        if rule[2] != 1 or not (qualifies(facts, a, rule) and qualifies(facts, b, rule)):
            continue
        for x in holders_of_type(facts, rule[1], a, rule[0]):
            if b in facts.objects(x, rule[1]):
                return True
    return False
