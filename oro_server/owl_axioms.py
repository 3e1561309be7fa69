"""The T-box's class expressions and n-ary axioms, compiled into look-up tables once.

What :class:`~oro_server.tbox.CompiledTBox` holds beyond the hierarchies: restrictions
(``someValuesFrom``, ``allValuesFrom``, ``hasValue``, ``maxCardinality`` 0/1,
``maxQualifiedCardinality`` 0/1), boolean class expressions (``intersectionOf``, ``unionOf``,
``complementOf``), ``oneOf``, property chains, keys, ``AllDisjointClasses``,
``AllDisjointProperties``, ``AllDifferent``, negative property assertions, and asymmetric and
irreflexive properties. Their operands are RDF lists (:mod:`oro_server.rdf_lists`); an axiom
whose list is not whole (still being told, or malformed) is left out until it is.

Every table is keyed the way the rules look it up (by class for a type triple, by property for
a property triple), and :attr:`Expressions.class_triggers` / :attr:`Expressions.property_triggers`
say in one set look-up whether a triple fires any of these rules at all: a T-box without them
costs the ordinary triple nothing.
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


@dataclass(frozen=True, slots=True)
class Expressions:
    """The compiled class expressions and n-ary axioms of one T-box."""

    #: class -> the member lists of its ``intersectionOf`` definitions (cls-int1)
    intersections: Mapping[Term, tuple[tuple[Term, ...], ...]]
    #: member class -> the intersection classes it is a member of
    intersections_with: Mapping[Term, tuple[Term, ...]]
    #: class -> its complements, both directions (cls-com)
    complements: Mapping[Term, frozenset[Term]]
    #: ``someValuesFrom``: property -> (restriction, filler); filler -> (restriction, property),
    #: ``owl:Thing`` left out (cls-svf2 types the holder of any value); restriction ->
    #: (property, filler)
    svf_by_prop: Mapping[Term, _Pairs]
    svf_by_filler: Mapping[Term, _Pairs]
    svf_of: Mapping[Term, _Pairs]
    #: ``allValuesFrom``: restriction -> (property, filler); property -> (restriction, filler);
    #: filler -> (restriction, property)
    avf_of: Mapping[Term, _Pairs]
    avf_by_prop: Mapping[Term, _Pairs]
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
    #: property -> its chains (prp-spo2); chain member -> (property, chain, position)
    chains_of: Mapping[Term, tuple[tuple[Term, ...], ...]]
    chains_by_member: Mapping[Term, tuple[tuple[Term, tuple[Term, ...], int], ...]]
    #: keys (prp-key): every (class, properties); by class; by property
    keys: tuple[tuple[Term, tuple[Term, ...]], ...]
    keys_by_class: Mapping[Term, tuple[tuple[Term, ...], ...]]
    keys_by_prop: Mapping[Term, tuple[tuple[Term, tuple[Term, ...]], ...]]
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
    #: classes whose type triples fire a rule of this module's tables
    class_triggers: frozenset[Term]
    #: properties whose triples fire a rule of this module's tables
    property_triggers: frozenset[Term]
    #: of those, the ones a class-expression rule (not a chain or a key) fires on
    class_rule_classes: frozenset[Term]
    class_rule_properties: frozenset[Term]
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
    svf_by_prop: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    svf_by_filler: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    svf_of: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    avf_of: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
    avf_by_prop: dict[Term, list[tuple[Term, Term]]] = defaultdict(list)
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
                svf_by_prop[prop].append((s, filler))
                if filler != V.Thing:  # cls-svf2 needs no type of the value: nothing to join
                    svf_by_filler[filler].append((s, prop))
                svf_of[s].append((prop, filler))
            if (filler := one(s, W.allValuesFrom)) is not None:
                avf_of[s].append((prop, filler))
                avf_by_prop[prop].append((s, filler))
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
    chains_by_member: dict[Term, list[tuple[Term, tuple[Term, ...], int]]] = defaultdict(list)
    for prop, chain in chains:
        chains_of[prop].append(chain)
        for k, member in enumerate(chain):
            chains_by_member[member].append((prop, chain, k))
    keys_by_class: dict[Term, list[tuple[Term, ...]]] = defaultdict(list)
    keys_by_prop: dict[Term, list[tuple[Term, tuple[Term, ...]]]] = defaultdict(list)
    for cls, props in keys:
        keys_by_class[cls].append(props)
        for prop in dict.fromkeys(props):
            keys_by_prop[prop].append((cls, props))
    intersections_with: dict[Term, set[Term]] = defaultdict(set)
    for cls, member_lists in intersections.items():
        for members in member_lists:
            for m in members:
                intersections_with[m].add(cls)

    class_rule_classes = (
        set(intersections_with)
        | set(svf_by_filler)
        | set(avf_of)
        | set(hv_of)
        | set(max_by_class)
        | set(max_by_on_class)
    )
    class_rule_properties = set(svf_by_prop) | set(avf_by_prop) | set(hv_by_prop) | set(max_by_prop)
    class_triggers = class_rule_classes | set(keys_by_class)
    property_triggers = class_rule_properties | set(chains_by_member) | set(keys_by_prop)
    return Expressions(
        intersections=_freeze(intersections),
        intersections_with={k: tuple(sorted(v, key=str)) for k, v in intersections_with.items()},
        complements={k: frozenset(v) for k, v in complements.items()},
        svf_by_prop=_freeze(svf_by_prop),
        svf_by_filler=_freeze(svf_by_filler),
        svf_of=_freeze(svf_of),
        avf_of=_freeze(avf_of),
        avf_by_prop=_freeze(avf_by_prop),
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
        chains_by_member=_freeze(chains_by_member),
        keys=tuple(dict.fromkeys(keys)),
        keys_by_class=_freeze(keys_by_class),
        keys_by_prop=_freeze(keys_by_prop),
        all_disjoint_classes={k: frozenset(v) for k, v in all_disjoint_classes.items()},
        all_disjoint_properties={k: frozenset(v) for k, v in all_disjoint_properties.items()},
        different={k: dict(v) for k, v in different.items()},
        negative={k: dict(v) for k, v in negative.items()},
        asymmetric=frozenset(asymmetric),
        irreflexive=frozenset(irreflexive),
        class_triggers=frozenset(class_triggers),
        property_triggers=frozenset(property_triggers),
        class_rule_classes=frozenset(class_rule_classes),
        class_rule_properties=frozenset(class_rule_properties),
        derived_classes=frozenset(
            set(intersections) | set(svf_of) | set(avf_by_filler) | set(hv_of)
        ),
        subclass_edges=frozenset(edges),
    )
