"""Helpers for the OWL 2 RL rule tests: T-boxes written in Turtle, reasoners built four ways."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import pyoxigraph as ox

from oro_server.reasoner import IncrementalReasoner, Reasoner, RecomputingReasoner
from oro_server.tbox import CompiledTBox
from oro_server.types import Inconsistency, Triple

PREFIXES = """
@prefix : <http://kb.openrobots.org#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
"""


def ttl(text: str) -> list[Triple]:
    """The triples of a Turtle snippet (the prefixes above declared)."""
    quads = ox.parse(input=(PREFIXES + text).encode(), format=ox.RdfFormat.TURTLE)
    return [(q.subject, q.predicate, q.object) for q in quads]


Build = Callable[[str], Reasoner]

#: (reasoner, where the T-box comes from): loaded as the shared ontology, or told to the model
WAYS = [
    ("incremental", "loaded"),
    ("incremental", "told"),
    ("recomputing", "loaded"),
    ("recomputing", "told"),
]


def builder(reasoner: str, way: str) -> Build:
    factory = IncrementalReasoner if reasoner == "incremental" else RecomputingReasoner

    def build(tbox: str) -> Reasoner:
        axioms = ttl(tbox)
        if way == "loaded":
            return factory(CompiledTBox.compile(axioms))
        r = factory(CompiledTBox.compile([]))
        r.apply(axioms, [])
        return r

    return build


def clashes(r: Reasoner, rule: str, added: Iterable[Triple] = ()) -> list[Inconsistency]:
    """The inconsistencies of a rule in the model, checked the two ways the server asks: over
    every fact, and among the facts a change added (they must agree)."""
    every = [i for i in r.inconsistencies() if i.rule == rule]
    among = list(added)
    if among:
        some = [i for i in r.inconsistencies(among) if i.rule == rule]
        assert {frozenset(i.triples) for i in some} == {frozenset(i.triples) for i in every}
    return every
