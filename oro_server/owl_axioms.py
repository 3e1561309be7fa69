"""The T-box's class expressions and n-ary axioms, compiled into look-up tables once.

What :class:`~oro_server.tbox.CompiledTBox` holds beyond the hierarchies: restrictions
(``someValuesFrom``, ``allValuesFrom``, ``hasValue``, ``maxCardinality`` 0/1,
``maxQualifiedCardinality`` 0/1), boolean class expressions (``intersectionOf``, ``unionOf``,
``complementOf``), ``oneOf``, property chains, keys, ``AllDisjointClasses``,
``AllDisjointProperties``, ``AllDifferent``, negative property assertions, and asymmetric and
irreflexive properties. Their operands are RDF lists (:mod:`oro_server.rdf_lists`); an axiom
whose list is not whole (still being told, or malformed) is left out until it is.

Every table is keyed the way the rules look it up (by class for a type triple, by property for
a property triple). What one triple fires forward is one record: :attr:`Expressions.by_class`
(a :class:`ClassRules` for ``x rdf:type C``) and :attr:`Expressions.by_property` (a
:class:`PropertyRules` for ``x P y``), each holding only the rules that term fires, already
filtered and sliced for it; one dictionary look-up says whether a triple fires any of these
rules at all, and a T-box without them costs the ordinary triple nothing more.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Final, TypeVar

from pyoxigraph import Literal, NamedNode

from oro_server.namespaces import OWL, V
from oro_server.rdf_lists import ListReader
from oro_server.types import Term, Triple


class W:
    """The OWL 2 vocabulary of class expressions and n-ary axioms."""

    intersectionOf: Final = NamedNode(OWL + "intersectionOf")
    unionOf: Final = NamedNode(OWL + "unionOf")
    complementOf: Final = NamedNode(OWL + "complementOf")
    oneOf: Final = NamedNode(OWL + "oneOf")
    onProperty: Final = NamedNode(OWL + "onProperty")
    onClass: Final = NamedNode(OWL + "onClass")
    someValuesFrom: Final = NamedNode(OWL + "someValuesFrom")
    allValuesFrom: Final = NamedNode(OWL + "allValuesFrom")
    hasValue: Final = NamedNode(OWL + "hasValue")
    maxCardinality: Final = NamedNode(OWL + "maxCardinality")
    maxQualifiedCardinality: Final = NamedNode(OWL + "maxQualifiedCardinality")
    propertyChainAxiom: Final = NamedNode(OWL + "propertyChainAxiom")
    hasKey: Final = NamedNode(OWL + "hasKey")
    members: Final = NamedNode(OWL + "members")
    distinctMembers: Final = NamedNode(OWL + "distinctMembers")
    sourceIndividual: Final = NamedNode(OWL + "sourceIndividual")
    assertionProperty: Final = NamedNode(OWL + "assertionProperty")
    targetIndividual: Final = NamedNode(OWL + "targetIndividual")
    targetValue: Final = NamedNode(OWL + "targetValue")
    Restriction: Final = NamedNode(OWL + "Restriction")
    AllDisjointClasses: Final = NamedNode(OWL + "AllDisjointClasses")
    AllDisjointProperties: Final = NamedNode(OWL + "AllDisjointProperties")
    AllDifferent: Final = NamedNode(OWL + "AllDifferent")
    NegativePropertyAssertion: Final = NamedNode(OWL + "NegativePropertyAssertion")
    AsymmetricProperty: Final = NamedNode(OWL + "AsymmetricProperty")
    IrreflexiveProperty: Final = NamedNode(OWL + "IrreflexiveProperty")


#: Predicates of the structures compiled here (list cells included).
EXPRESSION_PREDICATES: Final = frozenset(
    {
        W.intersectionOf,
        W.unionOf,
        W.complementOf,
        W.oneOf,
        W.onProperty,
        W.onClass,
        W.someValuesFrom,
        W.allValuesFrom,
        W.hasValue,
        W.maxCardinality,
        W.maxQualifiedCardinality,
        W.propertyChainAxiom,
        W.hasKey,
        W.members,
        W.distinctMembers,
        W.sourceIndividual,
        W.assertionProperty,
        W.targetIndividual,
        W.targetValue,
        V.first,
        V.rest,
    }
)
#: ``X rdf:type`` one of these is part of a structure compiled here.
EXPRESSION_TYPES: Final = frozenset(
    {
        W.Restriction,
        W.AllDisjointClasses,
        W.AllDisjointProperties,
        W.AllDifferent,
        W.NegativePropertyAssertion,
        W.AsymmetricProperty,
        W.IrreflexiveProperty,
    }
)

_Pairs = tuple[tuple[Term, Term], ...]
#: (restriction class, property, 0 or 1, the qualifying class or None)
MaxRule = tuple[Term, Term, int, Term | None]


#: (chain property, the links before the term's place, last first, the links after it)
ChainPlace = tuple[Term, tuple[Term, ...], tuple[Term, ...]]


@dataclass(frozen=True, slots=True)
class ClassRules:
    """The rules a type triple ``x rdf:type C`` fires forward, for one class ``C``."""

    #: (intersection, its members but ``C``) of each intersection ``C`` is a member of (cls-int1)
    intersections: tuple[tuple[Term, tuple[Term, ...]], ...]
    #: (restriction, property) of each ``someValuesFrom C`` (cls-svf1, ``x`` as the value)
    svf_values: _Pairs
    #: (property, filler) of ``C``'s ``allValuesFrom`` (cls-avf, ``x`` restricted)
    avf: _Pairs
    #: (property, value) of ``C``'s ``hasValue`` (cls-hv1)
    hv: _Pairs
    #: ``C``'s max (qualified) cardinality 1 (cls-maxc2, cls-maxqc3/4, ``x`` restricted)
    max_restricted: tuple[MaxRule, ...]
    #: the max qualified cardinality 1 restrictions ``onClass C`` (cls-maxqc3, ``x`` a value)
    max_qualified: tuple[MaxRule, ...]
    #: ``C``'s keys (prp-key)
    keys: tuple[tuple[Term, ...], ...]
    #: whether any of the class-expression rules above fires (the keys' rule aside)
    fires_expressions: bool


@dataclass(frozen=True, slots=True)
class PropertyRules:
    """The rules a triple ``x P y`` fires forward, for one property ``P``."""

    #: the restrictions ``someValuesFrom owl:Thing`` on ``P`` (cls-svf2: any value)
    svf_any: tuple[Term, ...]
    #: (restriction, filler) of the other ``someValuesFrom`` on ``P`` (cls-svf1)
    svf: _Pairs
    #: (restriction, filler) of the ``allValuesFrom`` on ``P`` (cls-avf)
    avf: _Pairs
    #: (restriction, value) of the ``hasValue`` on ``P`` (cls-hv2)
    hv: _Pairs
    #: the max (qualified) cardinality 1 restrictions on ``P`` (cls-maxc2, cls-maxqc3/4)
    max_one: tuple[MaxRule, ...]
    #: each place of ``P`` in a chain of three links or more (prp-spo2)
    chains: tuple[ChainPlace, ...]
    #: (chain property, the second link) of each two-link chain ``P`` is the first link of
    chain_next: _Pairs
    #: (chain property, the first link) of each two-link chain ``P`` is the second link of
    chain_prev: _Pairs
    #: (class, properties) of each key ``P`` is one property of (prp-key)
    keys: tuple[tuple[Term, tuple[Term, ...]], ...]
    #: whether a class-expression rule that reads other facts fires (svf, avf, hv, max: not
    #: cls-svf2, a chain or a key)
    fires_expressions: bool


@dataclass(frozen=True, slots=True)
class Expressions:
    """The compiled class expressions and n-ary axioms of one T-box."""

    #: class -> the member lists of its ``intersectionOf`` definitions (cls-int1)
    intersections: Mapping[Term, tuple[tuple[Term, ...], ...]]
    #: class -> its complements, both directions (cls-com)
    complements: Mapping[Term, frozenset[Term]]
    #: ``someValuesFrom``: restriction -> (property, filler)
    svf_of: Mapping[Term, _Pairs]
    #: ``allValuesFrom``: restriction -> (property, filler); filler -> (restriction, property)
    avf_of: Mapping[Term, _Pairs]
    avf_by_filler: Mapping[Term, _Pairs]
    #: ``hasValue``: restriction -> (property, value); property -> (restriction, value)
    hv_of: Mapping[Term, _Pairs]
    hv_by_prop: Mapping[Term, _Pairs]
    #: every ``hasValue`` value (the only objects cls-hv1 takes from the T-box)
    hv_values: frozenset[Term]
    #: max (qualified) cardinality 0 or 1, by restriction, by property, by qualifying class
    max_rules: tuple[MaxRule, ...]
    max_by_class: Mapping[Term, tuple[MaxRule, ...]]
    max_by_prop: Mapping[Term, tuple[MaxRule, ...]]
    max_by_on_class: Mapping[Term, tuple[MaxRule, ...]]
    #: ``y rdf:type C`` for each ``C owl:oneOf (... y ...)`` (cls-oo)
    one_of: frozenset[Triple]
    #: property -> its chains (prp-spo2)
    chains_of: Mapping[Term, tuple[tuple[Term, ...], ...]]
    #: keys (prp-key): every (class, properties)
    keys: tuple[tuple[Term, tuple[Term, ...]], ...]
    #: class -> the classes an ``AllDisjointClasses`` makes it disjoint with (cax-adc)
    all_disjoint_classes: Mapping[Term, frozenset[Term]]
    #: property -> the properties an ``AllDisjointProperties`` makes it disjoint with (prp-adp)
    all_disjoint_properties: Mapping[Term, frozenset[Term]]
    #: individual -> other individual -> rule (eq-diff2 for members, eq-diff3 distinctMembers)
    different: Mapping[Term, Mapping[Term, str]]
    #: (source, property) -> target -> the negative assertion's node (prp-npa1/2)
    negative: Mapping[tuple[Term, Term], Mapping[Term, Term]]
    asymmetric: frozenset[Term]
    irreflexive: frozenset[Term]
    #: class -> what its type triples fire forward; property -> what its triples fire forward
    by_class: Mapping[Term, ClassRules]
    by_property: Mapping[Term, PropertyRules]
    #: classes a class-expression rule types individuals with (cls-int1, svf, avf, hv2)
    derived_classes: frozenset[Term]
    #: subclass edges the expressions state: scm-int (C ⊑ Ci) and scm-uni (Ci ⊑ C)
    subclass_edges: frozenset[tuple[Term, Term]]

    def restriction_subsumptions(
        self,
        is_subclass: Callable[[Term, Term], bool],
        is_subproperty: Callable[[Term, Term], bool],
    ) -> set[tuple[Term, Term]]:
        """Subclass edges between restrictions (scm-svf1/2, scm-avf1/2, scm-hv), given the
        hierarchies so far (reflexive: a class is its own subclass)."""
        out: set[tuple[Term, Term]] = set()
        svf = [(c, p, d) for c, pairs in self.svf_of.items() for p, d in pairs]
        avf = [(c, p, d) for c, pairs in self.avf_of.items() for p, d in pairs]
        hv = [(c, p, v) for c, pairs in self.hv_of.items() for p, v in pairs]
        for c1, p1, y1 in svf:
            for c2, p2, y2 in svf:
                if c1 == c2:
                    continue
                if (p1 == p2 and is_subclass(y1, y2)) or (y1 == y2 and is_subproperty(p1, p2)):
                    out.add((c1, c2))  # scm-svf1 / scm-svf2
        for c1, p1, y1 in avf:
            for c2, p2, y2 in avf:
                if c1 == c2:
                    continue
                if p1 == p2 and is_subclass(y1, y2):
                    out.add((c1, c2))  # scm-avf1
                if y1 == y2 and is_subproperty(p1, p2):
                    out.add((c2, c1))  # scm-avf2
        for c1, p1, v1 in hv:
            for c2, p2, v2 in hv:
                if c1 != c2 and v1 == v2 and is_subproperty(p1, p2):
                    out.add((c1, c2))  # scm-hv
        return out


def _cardinality(term: Term) -> int | None:
    if not isinstance(term, Literal):
        return None
    try:
        return int(term.value)
    except ValueError:
        return None


_V = TypeVar("_V")


def _freeze(table: Mapping[Term, Iterable[_V]]) -> dict[Term, tuple[_V, ...]]:
    """Each entry's values as a tuple, in first-seen order, without repeats."""
    return {k: tuple(dict.fromkeys(v)) for k, v in table.items()}


def compile_expressions(axioms: Iterable[Triple]) -> Expressions:  # noqa: PLR0915
    """Read every class expression and n-ary axiom of the T-box's triples."""
    triples = list(axioms)
    lists = ListReader(triples)
    by_subject: dict[Term, dict[Term, list[Term]]] = defaultdict(lambda: defaultdict(list))
    for s, p, o in triples:
        by_subject[s][p].append(o)

    def one(node: Term, p: Term) -> Term | None:
        values = by_subject.get(node, {}).get(p, [])
        return values[0] if len(values) == 1 else None

    intersections: dict[Term, list[tuple[Term, ...]]] = defaultdict(list)
    edges: set[tuple[Term, Term]] = set()
    complements: dict[Term, set[Term]] = defaultdict(set)
    svf_of: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    avf_of: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    avf_by_filler: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    hv_of: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    hv_by_prop: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    max_rules: list[MaxRule] = []
    one_of: set[Triple] = set()
    chains: list[tuple[Term, tuple[Term, ...]]] = []
    keys: list[tuple[Term, tuple[Term, ...]]] = []
    all_disjoint_classes: dict[Term, set[Term]] = defaultdict(set)
    all_disjoint_properties: dict[Term, set[Term]] = defaultdict(set)
    different: dict[Term, dict[Term, str]] = defaultdict(dict)
    negative: dict[tuple[Term, Term], dict[Term, Term]] = defaultdict(dict)
    asymmetric: set[Term] = set()
    irreflexive: set[Term] = set()

    for s, p, o in triples:
        if p == W.intersectionOf:
            members = lists.read(o)
            if members:
                intersections[s].append(members)
                edges.update((s, m) for m in members if m != s)  # scm-int
        elif p == W.unionOf:
            members = lists.read(o)
            if members:
                edges.update((m, s) for m in members if m != s)  # scm-uni
        elif p == W.complementOf:
            complements[s].add(o)
            complements[o].add(s)
        elif p == W.oneOf:
            members = lists.read(o)
            if members:
                one_of.update((m, V.type, s) for m in members if not isinstance(m, Literal))
        elif p == W.onProperty:
            prop = o
            if (filler := one(s, W.someValuesFrom)) is not None:
                svf_of[s].append((prop, filler))
            if (filler := one(s, W.allValuesFrom)) is not None:
                avf_of[s].append((prop, filler))
                avf_by_filler[filler].append((s, prop))
            if (value := one(s, W.hasValue)) is not None:
                hv_of[s].append((prop, value))
                hv_by_prop[prop].append((s, value))
            n = _cardinality(one(s, W.maxCardinality) or V.nil)
            if n in (0, 1):
                max_rules.append((s, prop, n, None))
            n = _cardinality(one(s, W.maxQualifiedCardinality) or V.nil)
            on_class = one(s, W.onClass)
            if n in (0, 1) and on_class is not None:
                max_rules.append((s, prop, n, on_class))
        elif p == W.propertyChainAxiom:
            members = lists.read(o)
            if members:
                chains.append((s, members))
        elif p == W.hasKey:
            members = lists.read(o)
            if members:
                keys.append((s, members))
        elif p == V.type and o == W.AllDisjointClasses:
            for head in by_subject[s].get(W.members, []):
                group = lists.read(head) or ()
                for c in group:
                    all_disjoint_classes[c].update(d for d in group if d != c)
        elif p == V.type and o == W.AllDisjointProperties:
            for head in by_subject[s].get(W.members, []):
                group = lists.read(head) or ()
                for q in group:
                    all_disjoint_properties[q].update(r for r in group if r != q)
        elif p == V.type and o == W.AllDifferent:
            for list_p, rule in ((W.members, "eq-diff2"), (W.distinctMembers, "eq-diff3")):
                for head in by_subject[s].get(list_p, []):
                    group = lists.read(head) or ()
                    for z in group:
                        for z2 in group:
                            if z2 != z:
                                different[z].setdefault(z2, rule)
        elif p == W.sourceIndividual:
            prop_ = one(s, W.assertionProperty)
            target = one(s, W.targetIndividual) or one(s, W.targetValue)
            if prop_ is not None and target is not None:
                negative[(o, prop_)][target] = s
        elif p == V.type and o == W.AsymmetricProperty:
            asymmetric.add(s)
        elif p == V.type and o == W.IrreflexiveProperty:
            irreflexive.add(s)

    max_by_class: dict[Term, list[MaxRule]] = defaultdict(list)
    max_by_prop: dict[Term, list[MaxRule]] = defaultdict(list)
    max_by_on_class: dict[Term, list[MaxRule]] = defaultdict(list)
    for max_rule in max_rules:
        max_by_class[max_rule[0]].append(max_rule)
        max_by_prop[max_rule[1]].append(max_rule)
        if max_rule[3] is not None and max_rule[3] != V.Thing:
            max_by_on_class[max_rule[3]].append(max_rule)
    chains_of: dict[Term, list[tuple[Term, ...]]] = defaultdict(list)
    for prop, chain in chains:
        chains_of[prop].append(chain)
    by_class, by_property = _forward_rules(
        _freeze(intersections),
        _freeze(svf_of),
        _freeze(avf_of),
        _freeze(hv_of),
        tuple(dict.fromkeys(max_rules)),
        tuple(dict.fromkeys(chains)),
        tuple(dict.fromkeys(keys)),
    )
    return Expressions(
        intersections=_freeze(intersections),
        complements={k: frozenset(v) for k, v in complements.items()},
        svf_of=_freeze(svf_of),
        avf_of=_freeze(avf_of),
        avf_by_filler=_freeze(avf_by_filler),
        hv_of=_freeze(hv_of),
        hv_by_prop=_freeze(hv_by_prop),
        hv_values=frozenset(v for pairs in hv_of.values() for _, v in pairs),
        max_rules=tuple(dict.fromkeys(max_rules)),
        max_by_class=_freeze(max_by_class),
        max_by_prop=_freeze(max_by_prop),
        max_by_on_class=_freeze(max_by_on_class),
        one_of=frozenset(one_of),
        chains_of=_freeze(chains_of),
        keys=tuple(dict.fromkeys(keys)),
        all_disjoint_classes={k: frozenset(v) for k, v in all_disjoint_classes.items()},
        all_disjoint_properties={k: frozenset(v) for k, v in all_disjoint_properties.items()},
        different={k: dict(v) for k, v in different.items()},
        negative={k: dict(v) for k, v in negative.items()},
        asymmetric=frozenset(asymmetric),
        irreflexive=frozenset(irreflexive),
        by_class=by_class,
        by_property=by_property,
        derived_classes=frozenset(
            set(intersections) | set(svf_of) | set(avf_by_filler) | set(hv_of)
        ),
        subclass_edges=frozenset(edges),
    )


def _forward_rules(
    intersections: Mapping[Term, tuple[tuple[Term, ...], ...]],
    svf_of: Mapping[Term, _Pairs],
    avf_of: Mapping[Term, _Pairs],
    hv_of: Mapping[Term, _Pairs],
    max_rules: tuple[MaxRule, ...],
    chains: tuple[tuple[Term, tuple[Term, ...]], ...],
    keys: tuple[tuple[Term, tuple[Term, ...]], ...],
) -> tuple[dict[Term, ClassRules], dict[Term, PropertyRules]]:
    """One record per class and per property of what its triples fire forward."""
    c_int: dict[Term, list[tuple[Term, tuple[Term, ...]]]] = defaultdict(list)
    c_svf: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    c_avf: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    c_hv: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    c_max: dict[Term, list[MaxRule]] = defaultdict(list)
    c_maxq: dict[Term, list[MaxRule]] = defaultdict(list)
    c_keys: dict[Term, list[tuple[Term, ...]]] = defaultdict(list)
    p_any: dict[Term, list[Term]] = defaultdict(list)
    p_svf: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    p_avf: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    p_hv: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    p_max: dict[Term, list[MaxRule]] = defaultdict(list)
    p_chains: dict[Term, list[ChainPlace]] = defaultdict(list)
    p_keys: dict[Term, list[tuple[Term, tuple[Term, ...]]]] = defaultdict(list)
    for cls, member_lists in intersections.items():
        for members in member_lists:
            unique = tuple(dict.fromkeys(members))
            for m in unique:
                c_int[m].append((cls, tuple(x for x in unique if x != m)))
    for cls, pairs in svf_of.items():
        for prop, filler in pairs:
            if filler == V.Thing:  # cls-svf2 needs no type of the value: nothing to join
                p_any[prop].append(cls)
            else:
                p_svf[prop].append((cls, filler))
                c_svf[filler].append((cls, prop))
    for cls, pairs in avf_of.items():
        for prop, filler in pairs:
            c_avf[cls].append((prop, filler))
            p_avf[prop].append((cls, filler))
    for cls, pairs in hv_of.items():
        for prop, value in pairs:
            c_hv[cls].append((prop, value))
            p_hv[prop].append((cls, value))
    for rule in max_rules:
        if rule[2] != 1:
            continue  # a max of 0 fires no rule forward: a check (cls-maxc1, cls-maxqc1/2)
        p_max[rule[1]].append(rule)
        c_max[rule[0]].append(rule)
        if rule[3] is not None and rule[3] != V.Thing:
            c_maxq[rule[3]].append(rule)
    p_next: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    p_prev: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    for prop, chain in chains:
        if len(chain) == 2:
            p_next[chain[0]].append((prop, chain[1]))
            p_prev[chain[1]].append((prop, chain[0]))
            continue
        for k, member in enumerate(chain):
            p_chains[member].append((prop, chain[:k][::-1], chain[k + 1 :]))
    for cls, props in keys:
        c_keys[cls].append(props)
        for prop in dict.fromkeys(props):
            p_keys[prop].append((cls, props))

    def get(table: Mapping[Term, list[_V]], key: Term) -> tuple[_V, ...]:
        return tuple(dict.fromkeys(table.get(key, ())))

    classes: dict[Term, ClassRules] = {}
    for c in {*c_int, *c_svf, *c_avf, *c_hv, *c_max, *c_maxq, *c_keys}:
        intersects, svf_values, avf, hv = get(c_int, c), get(c_svf, c), get(c_avf, c), get(c_hv, c)
        max_restricted, max_qualified = get(c_max, c), get(c_maxq, c)
        classes[c] = ClassRules(
            intersections=intersects,
            svf_values=svf_values,
            avf=avf,
            hv=hv,
            max_restricted=max_restricted,
            max_qualified=max_qualified,
            keys=get(c_keys, c),
            fires_expressions=any((intersects, svf_values, avf, hv, max_restricted, max_qualified)),
        )
    properties: dict[Term, PropertyRules] = {}
    for p in {*p_any, *p_svf, *p_avf, *p_hv, *p_max, *p_chains, *p_next, *p_prev, *p_keys}:
        svf, avf, hv, max_one = get(p_svf, p), get(p_avf, p), get(p_hv, p), get(p_max, p)
        properties[p] = PropertyRules(
            svf_any=get(p_any, p),
            svf=svf,
            avf=avf,
            hv=hv,
            max_one=max_one,
            chains=get(p_chains, p),
            chain_next=get(p_next, p),
            chain_prev=get(p_prev, p),
            keys=get(p_keys, p),
            fires_expressions=any((svf, avf, hv, max_one)),
        )
    return classes, properties
