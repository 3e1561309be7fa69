"""The compiled T-box: an ontology's schema axioms turned into look-up tables, once.

Shared across models: one :class:`CompiledTBox`, compiled from the loaded ontology (building a
model costs no re-parse and no re-closure), and its entailed axioms, kept once beside the
ontology. Per model: a model that asserts schema axioms of its own (:func:`is_schema_triple`)
gets its own compiled copy, built from the shared axioms plus its local ones; the schema triples
that copy entails beyond the shared ones (:meth:`CompiledTBox.entailed_beyond`) are that model's
inferences, and nothing of them reaches another model.

The tables are closed under the OWL 2 RL schema rules (scm-sco, scm-spo, scm-eqc1, scm-eqp1,
scm-dom1/2, scm-rng1/2, scm-int, scm-uni, scm-svf1/2, scm-avf1/2, scm-hv, and scm-cls's
``c rdfs:subClassOf owl:Thing``), so the A-box rules need a single look-up per triple, and the
same closure serves whether an axiom came with the ontology or was asserted into a model. The
class expressions and n-ary axioms (restrictions, lists, chains, keys...) are compiled by
:mod:`oro_server.owl_axioms` into :attr:`CompiledTBox.expressions`.

The entailed axioms (:attr:`CompiledTBox.entailed`) add what the tables do not hold: scm-eqc2
and scm-eqp2 (mutual subclasses and subproperties are equivalent), the axiomatic ``owl:Thing`` /
``owl:Nothing rdf:type owl:Class`` (cls-thing, cls-nothing1), and ``rdf:type
owl:AnnotationProperty`` for the profile's nine annotation properties (prp-ap).

Not materialised, on purpose, like eq-ref: what holds of every declared class and property
alike, scm-cls's ``c rdfs:subClassOf c``, ``c owl:equivalentClass c`` and ``owl:Nothing
rdfs:subClassOf c``, and scm-op / scm-dp's ``p rdfs:subPropertyOf p`` and ``p
owl:equivalentProperty p``. They tell nothing about one class, and would answer ``?c
rdfs:subClassOf Container`` with ``Container`` and ``owl:Nothing`` beside its subclasses;
:meth:`CompiledTBox.trivial_axioms` lists them, and a query matches them only where they were
asserted.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

from pyoxigraph import NamedNode

from oro_server.forward_plans import ClassPlan, PropertyPlan, forward_plans
from oro_server.namespaces import OWL, RDFS, V
from oro_server.owl_axioms import (
    EXPRESSION_PREDICATES,
    EXPRESSION_TYPES,
    Expressions,
    compile_expressions,
)
from oro_server.types import Term, Triple

#: Predicates whose triples are schema axioms: adding one recompiles the T-box.
SCHEMA_PREDICATES = frozenset(
    {
        V.subClassOf,
        V.subPropertyOf,
        V.equivalentClass,
        V.equivalentProperty,
        V.inverseOf,
        V.domain,
        V.range,
        V.disjointWith,
        V.propertyDisjointWith,
    }
    | EXPRESSION_PREDICATES
)
#: ``P rdf:type X`` with one of these classes changes how P is reasoned with.
PROPERTY_CHARACTERISTICS = frozenset(
    {
        V.TransitiveProperty,
        V.SymmetricProperty,
        V.FunctionalProperty,
        V.InverseFunctionalProperty,
    }
)
#: ``X rdf:type`` one of these declares a class or a property (scm-cls, scm-op, scm-dp).
DECLARATIONS = frozenset({V.OwlClass, V.ObjectProperty, V.DatatypeProperty})
_SCHEMA_TYPES = PROPERTY_CHARACTERISTICS | EXPRESSION_TYPES | DECLARATIONS


#: The profile's annotation properties (prp-ap: each ``rdf:type owl:AnnotationProperty``).
ANNOTATION_PROPERTIES = frozenset(
    NamedNode(ns + name)
    for ns, name in (
        (RDFS, "label"),
        (RDFS, "comment"),
        (RDFS, "seeAlso"),
        (RDFS, "isDefinedBy"),
        (OWL, "deprecated"),
        (OWL, "versionInfo"),
        (OWL, "priorVersion"),
        (OWL, "backwardCompatibleWith"),
        (OWL, "incompatibleWith"),
    )
)


def is_schema_triple(t: Triple) -> bool:
    """Whether the triple is a T-box axiom the reasoner compiles."""
    p = t[1]
    return p in SCHEMA_PREDICATES or (p == V.type and t[2] in _SCHEMA_TYPES)


_Table = Mapping[Term, frozenset[Term]]


def _closure(direct: Mapping[Term, set[Term]]) -> dict[Term, frozenset[Term]]:
    """Strict transitive closure of a relation (a term may reach itself through a cycle)."""
    closed: dict[Term, frozenset[Term]] = {}
    for start in direct:
        reached: set[Term] = set()
        stack = list(direct[start])
        while stack:
            node = stack.pop()
            if node in reached:
                continue
            reached.add(node)
            stack.extend(direct.get(node, ()))
        closed[start] = frozenset(reached)
    return closed


def _reduce(closed: Mapping[Term, frozenset[Term]]) -> dict[Term, frozenset[Term]]:
    """The steps of a closed relation that no path through a term strictly between implies:
    ``d`` stays above ``c`` unless some ``e`` is strictly above ``c`` and strictly below ``d``.
    Following these steps from ``c`` reaches every term above it. Terms equivalent to each
    other step through one of them (the first by name): the others' only step is to it, and it
    steps to them and to the terms above them all, so no term above them is a step of each."""
    reduced: dict[Term, frozenset[Term]] = {}
    for c, above in closed.items():
        implied: set[Term] = {c}  # not a step above itself, even through a cycle
        equivalents: list[Term] = []
        for e in above:
            over_e = closed.get(e, frozenset())
            if c in over_e:
                equivalents.append(e)  # not strictly above c
                continue
            for d in over_e:
                if d != e and e not in closed.get(d, ()):
                    implied.add(d)
        first = min(equivalents, key=str) if equivalents else c
        reduced[c] = frozenset({first}) if str(first) < str(c) else above - implied
    return reduced


def _invert(table: Mapping[Term, frozenset[Term]]) -> dict[Term, frozenset[Term]]:
    inverse: dict[Term, set[Term]] = defaultdict(set)
    for key, values in table.items():
        for v in values:
            inverse[v].add(key)
    return {k: frozenset(v) for k, v in inverse.items()}


@dataclass(frozen=True, slots=True)
class CompiledTBox:
    axioms: frozenset[Triple]
    #: class -> its strict superclasses (equivalent classes included)
    superclasses: _Table
    #: class -> its strict subclasses
    subclasses: _Table
    #: class -> the superclasses no other superclass of it is below (cax-sco a step at a time:
    #: the same closure as :attr:`superclasses`, without deriving a type once per path to it)
    direct_superclasses: _Table
    #: property -> its strict superproperties (equivalent properties included)
    superproperties: _Table
    subproperties: _Table
    #: property -> the properties it is an inverse of (both directions)
    inverses: _Table
    #: property -> the classes its subjects belong to (closed over superproperties and superclasses)
    domains: _Table
    #: property -> the classes its objects belong to
    ranges: _Table
    #: class -> the properties whose domain includes it
    domain_of: _Table
    #: class -> the properties whose range includes it
    range_of: _Table
    transitive: frozenset[Term]
    symmetric: frozenset[Term]
    functional: frozenset[Term]
    inverse_functional: frozenset[Term]
    #: class -> the classes it is disjoint with (closed over subclasses, both directions)
    disjoint: _Table
    #: property -> the properties it is disjoint with
    disjoint_properties: _Table
    #: class expressions, chains, keys and n-ary axioms (:mod:`oro_server.owl_axioms`)
    expressions: Expressions
    #: the schema triples the closed tables entail beyond the axioms (see :meth:`entailed_axioms`)
    entailed: frozenset[Triple]
    #: the classes declared ``owl:Class``, and the object and datatype properties declared
    declared_classes: frozenset[Term] = frozenset()
    declared_properties: frozenset[Term] = frozenset()
    #: class -> what ``x rdf:type`` it fires forward; property -> what its triples fire forward
    #: (:mod:`oro_server.forward_plans`: the tables above, sliced per term)
    class_plans: Mapping[Term, ClassPlan] = field(default_factory=dict)
    property_plans: Mapping[Term, PropertyPlan] = field(default_factory=dict)

    @property
    def seeds(self) -> frozenset[Triple]:
        """A-box facts the T-box alone entails, held by every model (cls-oo's ``y rdf:type C``
        for each ``C owl:oneOf (... y ...)``)."""
        return self.expressions.one_of

    @classmethod
    def compile(cls, axioms: Iterable[Triple]) -> CompiledTBox:  # noqa: PLR0915 one table each
        kept = frozenset(t for t in axioms if is_schema_triple(t))
        sub_class: dict[Term, set[Term]] = defaultdict(set)
        sub_prop: dict[Term, set[Term]] = defaultdict(set)
        inverses: dict[Term, set[Term]] = defaultdict(set)
        domain: dict[Term, set[Term]] = defaultdict(set)
        range_: dict[Term, set[Term]] = defaultdict(set)
        disjoint: dict[Term, set[Term]] = defaultdict(set)
        disjoint_props: dict[Term, set[Term]] = defaultdict(set)
        characteristics: dict[Term, set[Term]] = defaultdict(set)
        expressions = compile_expressions(kept)
        for a, b in expressions.subclass_edges:  # scm-int, scm-uni
            sub_class[a].add(b)
        for s, p, o in kept:
            if p == V.subClassOf:
                sub_class[s].add(o)
            elif p == V.equivalentClass:
                sub_class[s].add(o)
                sub_class[o].add(s)
            elif p == V.subPropertyOf:
                sub_prop[s].add(o)
            elif p == V.equivalentProperty:
                sub_prop[s].add(o)
                sub_prop[o].add(s)
            elif p == V.inverseOf:
                inverses[s].add(o)
                inverses[o].add(s)
            elif p == V.domain:
                domain[s].add(o)
            elif p == V.range:
                range_[s].add(o)
            elif p == V.disjointWith:
                disjoint[s].add(o)
                disjoint[o].add(s)
            elif p == V.propertyDisjointWith:
                disjoint_props[s].add(o)
                disjoint_props[o].add(s)
            elif p == V.type:
                characteristics[o].add(s)
                if o == V.OwlClass and s != V.Thing:
                    sub_class[s].add(V.Thing)  # scm-cls
        superproperties = _closure(sub_prop)
        superclasses = _closure(sub_class)

        def is_subclass(x: Term, y: Term) -> bool:  # over the hierarchy closed so far
            return x == y or y in superclasses.get(x, ())

        def is_subproperty(x: Term, y: Term) -> bool:
            return x == y or y in superproperties.get(x, ())

        while True:  # scm-svf1/2, scm-avf1/2, scm-hv, until no new subsumption
            new = {
                (a, b)
                for a, b in expressions.restriction_subsumptions(is_subclass, is_subproperty)
                if b not in sub_class.get(a, ())
            }
            if not new:
                break
            for a, b in new:
                sub_class[a].add(b)
            superclasses = _closure(sub_class)
        subclasses = _invert(superclasses)

        def expand_classes(classes: Iterable[Term]) -> set[Term]:
            out: set[Term] = set()
            for c in classes:
                out.add(c)
                out |= superclasses.get(c, frozenset())
            return out

        # scm-dom2 / scm-rng2: a property inherits the domain and range of its superproperties;
        # scm-dom1 / scm-rng1: and their superclasses.
        def closed_over_props(table: Mapping[Term, set[Term]]) -> dict[Term, frozenset[Term]]:
            props = set(table) | set(superproperties)
            out: dict[Term, frozenset[Term]] = {}
            for prop in props:
                classes = set(table.get(prop, ()))
                for sup in superproperties.get(prop, ()):
                    classes |= table.get(sup, set())
                if classes:
                    out[prop] = frozenset(expand_classes(classes))
            return out

        domains = closed_over_props(domain)
        ranges = closed_over_props(range_)
        disjoint_closed: dict[Term, set[Term]] = defaultdict(set)
        for a, others in disjoint.items():
            for b in others:
                for a2 in {a} | subclasses.get(a, frozenset()):
                    for b2 in {b} | subclasses.get(b, frozenset()):
                        disjoint_closed[a2].add(b2)
                        disjoint_closed[b2].add(a2)
        tables = cls(
            axioms=kept,
            superclasses=superclasses,
            subclasses=subclasses,
            direct_superclasses=_reduce(superclasses),
            superproperties=superproperties,
            subproperties=_invert(superproperties),
            inverses={k: frozenset(v) for k, v in inverses.items()},
            domains=domains,
            ranges=ranges,
            domain_of=_invert(domains),
            range_of=_invert(ranges),
            transitive=frozenset(characteristics.get(V.TransitiveProperty, ())),
            symmetric=frozenset(characteristics.get(V.SymmetricProperty, ())),
            functional=frozenset(characteristics.get(V.FunctionalProperty, ())),
            inverse_functional=frozenset(characteristics.get(V.InverseFunctionalProperty, ())),
            disjoint={k: frozenset(v) for k, v in disjoint_closed.items()},
            disjoint_properties={k: frozenset(v) for k, v in disjoint_props.items()},
            expressions=expressions,
            entailed=frozenset(),
        )
        class_plans, property_plans = forward_plans(
            tables.direct_superclasses,
            tables.superproperties,
            tables.domains,
            tables.ranges,
            tables.inverses,
            {
                "transitive": tables.transitive,
                "symmetric": tables.symmetric,
                "functional": tables.functional,
                "inverse_functional": tables.inverse_functional,
            },
            expressions,
        )
        return replace(
            tables,
            entailed=frozenset(tables._entail()),
            class_plans=class_plans,
            property_plans=property_plans,
            declared_classes=frozenset(characteristics.get(V.OwlClass, ())),
            declared_properties=frozenset(
                characteristics.get(V.ObjectProperty, set())
                | characteristics.get(V.DatatypeProperty, set())
            ),
        )

    def entailed_axioms(self) -> set[Triple]:
        """The schema triples the T-box entails beyond the asserted axioms (scm-sco, scm-spo,
        scm-eqc1/2, scm-eqp1/2, scm-dom1/2, scm-rng1/2, scm-int, scm-uni, scm-svf1/2,
        scm-avf1/2, scm-hv, scm-cls's ``c rdfs:subClassOf owl:Thing``, cls-thing,
        cls-nothing1, prp-ap, and ``inverseOf`` both ways)."""
        return set(self.entailed)

    def entailed_beyond(self, shared: CompiledTBox) -> frozenset[Triple]:
        """What this T-box entails that ``shared`` neither states nor entails: for a model's own
        T-box compiled over the shared one, the schema inferences that belong to the model."""
        if self is shared:
            return frozenset()
        return self.entailed - shared.entailed - shared.axioms

    def trivial_axioms(self) -> set[Triple]:
        """The reflexive triples of scm-cls, scm-op and scm-dp, and ``owl:Nothing
        rdfs:subClassOf c``: entailed, not materialised (see the module's docstring)."""
        out: set[Triple] = set()
        for c in self.declared_classes:
            out.update(
                ((c, V.subClassOf, c), (c, V.equivalentClass, c), (V.Nothing, V.subClassOf, c))
            )
        for p in self.declared_properties:
            out.update(((p, V.subPropertyOf, p), (p, V.equivalentProperty, p)))
        return out

    def _entail(self) -> set[Triple]:
        out: set[Triple] = {
            (V.Thing, V.type, V.OwlClass),  # cls-thing
            (V.Nothing, V.type, V.OwlClass),  # cls-nothing1
        }
        out.update((p, V.type, V.AnnotationProperty) for p in ANNOTATION_PROPERTIES)  # prp-ap
        for c, sups in self.superclasses.items():
            for d in sups:
                if d != c:
                    out.add((c, V.subClassOf, d))
                    if c in self.superclasses.get(d, ()):
                        out.add((c, V.equivalentClass, d))  # scm-eqc2
        for p, sups in self.superproperties.items():
            for q in sups:
                if q != p:
                    out.add((p, V.subPropertyOf, q))
                    if p in self.superproperties.get(q, ()):
                        out.add((p, V.equivalentProperty, q))  # scm-eqp2
        for p, invs in self.inverses.items():
            out.update((p, V.inverseOf, q) for q in invs)
        for p, classes in self.domains.items():
            out.update((p, V.domain, c) for c in classes)
        for p, classes in self.ranges.items():
            out.update((p, V.range, c) for c in classes)
        return out - self.axioms
