"""The OWL 2 RL inconsistency rules: each a checker of one triple against the facts.

A :data:`Checker` is called with a triple of the closure, the closure and the T-box, and reports
every clash that triple takes part in, in any of the rule's premises, through ``report(rule,
message, *triples)`` (the triples that clash, the one checked among them). :data:`CHECKERS` is
the tuple :func:`oro_server.rules.inconsistencies` runs. The datatype rules are not checkers:
:func:`oro_server.datatypes.datatype_inconsistencies` checks them.

Rules: cax-dw, cax-adc, cls-nothing2, cls-com, cls-maxc1, cls-maxqc1, cls-maxqc2, prp-fp and
cls-maxc2 / cls-maxqc4 on two literals (generalised RDF would identify them: two distinct
literals cannot be the same), prp-pdw, prp-adp, prp-asyp, prp-irp, prp-npa1, prp-npa2, eq-diff1,
eq-diff2, eq-diff3.
"""

from __future__ import annotations

from collections.abc import Callable

from pyoxigraph import Literal

from oro_server.class_rules import holders_of_type, qualifies
from oro_server.datatypes import same_value
from oro_server.index import TripleIndex
from oro_server.namespaces import V, short_name
from oro_server.owl_axioms import MaxRule, W
from oro_server.tbox import CompiledTBox
from oro_server.types import Term, Triple

Report = Callable[..., None]
#: ``(triple, facts, tbox, report)``: report every clash the triple is part of.
Checker = Callable[[Triple, TripleIndex, CompiledTBox, Report], None]

_TYPE = V.type
_SAME = V.sameAs
_DIFF = V.differentFrom
_NONE: frozenset[Term] = frozenset()


def check_classes(t: Triple, facts: TripleIndex, tbox: CompiledTBox, report: Report) -> None:
    """cls-nothing2, cax-dw, cax-adc, cls-com."""
    s, p, o = t
    if p != _TYPE:
        return
    if o == V.Nothing:
        report("cls-nothing2", f"{short_name(s)} is an instance of owl:Nothing", t)
    types = facts.objects(s, _TYPE)
    for rule, table, why in (
        ("cax-dw", tbox.disjoint, "which are disjoint"),
        ("cax-adc", tbox.expressions.all_disjoint_classes, "which are all disjoint"),
        ("cls-com", tbox.expressions.complements, "each the complement of the other"),
    ):
        for other in table.get(o, _NONE):
            if other in types:
                report(
                    rule,
                    f"{short_name(s)} is both a {short_name(o)} and a {short_name(other)}, {why}",
                    t,
                    (s, _TYPE, other),
                )


def _max_clash(
    x: Term, y: Term, rule: MaxRule, facts: TripleIndex, report: Report, *extra: Triple
) -> None:
    cls, prop, n, on_class = rule
    if n == 0:
        name = (
            "cls-maxc1"
            if on_class is None
            else ("cls-maxqc2" if on_class == V.Thing else "cls-maxqc1")
        )
        qualified = () if on_class in (None, V.Thing) else ((y, _TYPE, on_class),)
        report(
            name,
            f"{short_name(x)} is a {short_name(cls)}, which allows no {short_name(prop)}"
            f" value, but has {short_name(y)}",
            (x, _TYPE, cls),
            (x, prop, y),
            *qualified,
            *extra,
        )


def check_cardinality(t: Triple, facts: TripleIndex, tbox: CompiledTBox, report: Report) -> None:
    """cls-maxc1, cls-maxqc1/2 (a value where none is allowed), and cls-maxc2 / cls-maxqc4 on two
    distinct literals."""
    s, p, o = t
    ex = tbox.expressions
    if not ex.max_rules:
        return
    if p == _TYPE:
        for rule in ex.max_by_class.get(o, ()):
            for y in facts.objects(s, rule[1]):
                _check_values(s, y, rule, facts, report)
        for rule in ex.max_by_on_class.get(o, ()):
            if rule[2] == 0:
                for x in holders_of_type(facts, rule[1], s, rule[0]):
                    _max_clash(x, s, rule, facts, report)
        return
    for rule in ex.max_by_prop.get(p, ()):
        if rule[0] in facts.objects(s, _TYPE):
            _check_values(s, o, rule, facts, report)


def _check_values(x: Term, y: Term, rule: MaxRule, facts: TripleIndex, report: Report) -> None:
    if not qualifies(facts, y, rule):
        return
    if rule[2] == 0:
        _max_clash(x, y, rule, facts, report)
        return
    if not isinstance(y, Literal):
        return
    cls, prop, _, on_class = rule
    for other in facts.objects(x, prop):
        if (
            isinstance(other, Literal)
            and not same_value(y, other)
            and qualifies(facts, other, rule)
        ):
            report(
                "cls-maxc2" if on_class is None else "cls-maxqc4",
                f"{short_name(x)} is a {short_name(cls)}, which allows one {short_name(prop)}"
                f" value, but has two: {short_name(y)} and {short_name(other)}",
                (x, _TYPE, cls),
                (x, prop, y),
                (x, prop, other),
            )


def check_properties(t: Triple, facts: TripleIndex, tbox: CompiledTBox, report: Report) -> None:
    """prp-fp on literals, prp-pdw, prp-adp, prp-asyp, prp-irp, prp-npa1/2."""
    s, p, o = t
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
    ex = tbox.expressions
    for rule, table in (
        ("prp-pdw", tbox.disjoint_properties),
        ("prp-adp", ex.all_disjoint_properties),
    ):
        for q in table.get(p, _NONE):
            if o in facts.objects(s, q):
                report(
                    rule,
                    f"{short_name(p)} and {short_name(q)} are disjoint but both link"
                    f" {short_name(s)} to {short_name(o)}",
                    t,
                    (s, q, o),
                )
    if p in ex.asymmetric and s in facts.objects(o, p):
        report(
            "prp-asyp",
            f"{short_name(p)} is asymmetric but links {short_name(s)} and {short_name(o)}"
            " both ways",
            t,
            (o, p, s),
        )
    if p in ex.irreflexive and s == o:
        report("prp-irp", f"{short_name(p)} is irreflexive but links {short_name(s)} to itself", t)
    node = ex.negative.get((s, p), {}).get(o)
    if node is not None:
        target = W.targetValue if isinstance(o, Literal) else W.targetIndividual
        report(
            "prp-npa2" if isinstance(o, Literal) else "prp-npa1",
            f"{short_name(s)} {short_name(p)} {short_name(o)} is stated not to hold",
            t,
            (node, W.sourceIndividual, s),
            (node, W.assertionProperty, p),
            (node, target, o),
        )


def check_identity(t: Triple, facts: TripleIndex, tbox: CompiledTBox, report: Report) -> None:
    """eq-diff1, eq-diff2, eq-diff3."""
    s, p, o = t
    if p not in (_SAME, _DIFF):
        return
    other_p = _DIFF if p == _SAME else _SAME
    if o in facts.objects(s, other_p):
        report(
            "eq-diff1",
            f"{short_name(s)} is said to be both the same as and different from {short_name(o)}",
            t,
            (s, other_p, o),
        )
    if p == _SAME:
        rule = tbox.expressions.different.get(s, {}).get(o)
        if rule is not None:
            report(
                rule,
                f"{short_name(s)} and {short_name(o)} are all different, yet the same",
                t,
            )


#: The checkers :func:`oro_server.rules.inconsistencies` runs by default.
CHECKERS: tuple[Checker, ...] = (check_classes, check_cardinality, check_properties, check_identity)
