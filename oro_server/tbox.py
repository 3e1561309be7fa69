"""The compiled T-box: an ontology's schema axioms turned into look-up tables, once.

Shared across models: one :class:`CompiledTBox`, compiled from the loaded ontology (building a
model costs no re-parse and no re-closure), and its entailed axioms, kept once beside the
ontology. Per model: a model that asserts schema axioms of its own (:func:`is_schema_triple`)
gets its own compiled copy, built from the shared axioms plus its local ones; the schema triples
that copy entails beyond the shared ones (:meth:`CompiledTBox.entailed_beyond`) are that model's
inferences, and nothing of them reaches another model.

The tables are closed under the OWL 2 RL schema rules (scm-sco, scm-spo, scm-eqc, scm-eqp, scm-dom,
scm-rng), so the A-box rules need a single look-up per triple, and the same closure serves
whether an axiom came with the ontology or was asserted into a model.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from oro_server.namespaces import V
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


def is_schema_triple(t: Triple) -> bool:
    """Whether the triple is a T-box axiom the reasoner compiles."""
    p = t[1]
    return p in SCHEMA_PREDICATES or (p == V.type and t[2] in PROPERTY_CHARACTERISTICS)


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
    #: the schema triples the closed tables entail beyond the axioms (see :meth:`entailed_axioms`)
    entailed: frozenset[Triple]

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
            else:
                characteristics[o].add(s)
        superclasses = _closure(sub_class)
        superproperties = _closure(sub_prop)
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
            entailed=frozenset(),
        )
        return replace(tables, entailed=frozenset(tables._entail()))

    def entailed_axioms(self) -> set[Triple]:
        """The schema triples the closed tables entail beyond the asserted axioms (scm-sco,
        scm-spo, scm-eqc1, scm-eqp1, scm-dom1/2, scm-rng1/2, and ``inverseOf`` both ways)."""
        return set(self.entailed)

    def entailed_beyond(self, shared: CompiledTBox) -> frozenset[Triple]:
        """What this T-box entails that ``shared`` neither states nor entails: for a model's own
        T-box compiled over the shared one, the schema inferences that belong to the model."""
        if self is shared:
            return frozenset()
        return self.entailed - shared.entailed - shared.axioms

    def _entail(self) -> set[Triple]:
        out: set[Triple] = set()
        for c, sups in self.superclasses.items():
            out.update((c, V.subClassOf, d) for d in sups if d != c)
        for p, sups in self.superproperties.items():
            out.update((p, V.subPropertyOf, q) for q in sups if q != p)
        for p, invs in self.inverses.items():
            out.update((p, V.inverseOf, q) for q in invs)
        for p, classes in self.domains.items():
            out.update((p, V.domain, c) for c in classes)
        for p, classes in self.ranges.items():
            out.update((p, V.range, c) for c in classes)
        return out - self.axioms
