"""What one triple fires forward, per class and per property: one record of every table's slice.

:func:`oro_server.rules.consequences` takes a triple ``x rdf:type C`` or ``x P y`` and runs
every rule with it as a premise. The rules' look-up tables are many (the class and property
hierarchies, domains, ranges, inverses, the property characteristics, and the class
expressions', chains' and keys' records of :mod:`oro_server.owl_axioms`), each keyed by the class
or the property. :func:`forward_plans` slices them once per term, when the T-box is compiled,
into a :class:`ClassPlan` per class and a :class:`PropertyPlan` per property, holding only what
that term's triples fire: one dictionary look-up per triple finds all of it, and a term with no
entry fires none of the T-box's rules (the equality rules aside, which read only facts).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from oro_server.owl_axioms import ClassRules, Expressions, PropertyRules
from oro_server.types import Term

_Table = Mapping[Term, frozenset[Term]]


@dataclass(frozen=True, slots=True)
class ClassPlan:
    """What ``x rdf:type C`` fires forward, for one class ``C``."""

    #: cax-sco, a step of the hierarchy at a time (``CompiledTBox.direct_superclasses``)
    superclasses: tuple[Term, ...]
    #: the class-expression rules ``C`` fires (cls-*), ``None`` when it fires none of them
    expressions: ClassRules | None
    #: ``C``'s keys (prp-key), empty when it has none
    keys: tuple[tuple[Term, ...], ...]


@dataclass(frozen=True, slots=True)
class PropertyPlan:
    """What ``x P y`` fires forward, for one property ``P``."""

    #: prp-spo1 (and prp-eqp1/2): the strict superproperties
    superproperties: tuple[Term, ...]
    #: prp-dom: the classes of ``x``
    domains: tuple[Term, ...]
    #: prp-inv1/2: ``y Q x`` for each
    inverses: tuple[Term, ...]
    #: prp-rng: the classes of ``y``
    ranges: tuple[Term, ...]
    symmetric: bool
    transitive: bool
    functional: bool
    inverse_functional: bool
    #: whether any rule above but the domains and superproperties fires with a resource ``y``:
    #: the inverses, the ranges or symmetry (none of them gives a literal a subject)
    reverses: bool
    #: the class-expression, chain and key rules ``P`` fires, ``None`` when it fires none
    expressions: PropertyRules | None


def _ordered(values: frozenset[Term]) -> tuple[Term, ...]:
    """A table's set as a tuple, in a fixed order (the terms' text), so a plan's order of
    derivation is the same from one process to the next."""
    return tuple(sorted(values, key=str))


def forward_plans(
    direct_superclasses: _Table,
    superproperties: _Table,
    domains: _Table,
    ranges: _Table,
    inverses: _Table,
    characteristics: Mapping[str, frozenset[Term]],
    expressions: Expressions,
) -> tuple[dict[Term, ClassPlan], dict[Term, PropertyPlan]]:
    """One plan per class and per property that some forward rule reads, given the compiled
    T-box's tables (``characteristics``: ``transitive``, ``symmetric``, ``functional`` and
    ``inverse_functional``, the properties of each)."""
    empty: frozenset[Term] = frozenset()
    class_plans: dict[Term, ClassPlan] = {}
    for c in {*direct_superclasses, *expressions.by_class}:
        rules = expressions.by_class.get(c)
        plan = ClassPlan(
            superclasses=_ordered(direct_superclasses.get(c, empty)),
            expressions=rules if rules is not None and rules.fires_expressions else None,
            keys=rules.keys if rules is not None else (),
        )
        if plan.superclasses or plan.expressions is not None or plan.keys:
            class_plans[c] = plan
    transitive = characteristics["transitive"]
    symmetric = characteristics["symmetric"]
    functional = characteristics["functional"]
    inverse_functional = characteristics["inverse_functional"]
    properties = {
        *superproperties,
        *domains,
        *ranges,
        *inverses,
        *transitive,
        *symmetric,
        *functional,
        *inverse_functional,
        *expressions.by_property,
    }
    property_plans: dict[Term, PropertyPlan] = {}
    for p in properties:
        inv = _ordered(inverses.get(p, empty))
        rng = _ordered(ranges.get(p, empty))
        property_plans[p] = PropertyPlan(
            superproperties=_ordered(superproperties.get(p, empty)),
            domains=_ordered(domains.get(p, empty)),
            inverses=inv,
            ranges=rng,
            symmetric=p in symmetric,
            transitive=p in transitive,
            functional=p in functional,
            inverse_functional=p in inverse_functional,
            reverses=bool(inv or rng or p in symmetric),
            expressions=expressions.by_property.get(p),
        )
    return class_plans, property_plans
