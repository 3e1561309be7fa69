"""Namespaces, the well-known IRIs the core reasons with, and short names for display.

Terms in the core are pyoxigraph terms (``NamedNode``, ``BlankNode``, ``Literal``). Outside the
core, and in every result, a term is written short: ``B_BOX`` for ``oro:B_BOX`` (the default
namespace), ``rdf:type`` for a known prefix, the full ``<iri>`` otherwise.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Final

from pyoxigraph import BlankNode, Literal, NamedNode

from oro_server.types import Term

ORO: Final = "http://kb.openrobots.org#"
RDF: Final = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS: Final = "http://www.w3.org/2000/01/rdf-schema#"
OWL: Final = "http://www.w3.org/2002/07/owl#"
XSD: Final = "http://www.w3.org/2001/XMLSchema#"

#: Prefixes every statement may use without declaring them. ``""`` is the default namespace.
DEFAULT_PREFIXES: Final[Mapping[str, str]] = {
    "": ORO,
    "oro": ORO,
    "rdf": RDF,
    "rdfs": RDFS,
    "owl": OWL,
    "xsd": XSD,
}


def oro(local: str) -> NamedNode:
    return NamedNode(ORO + local)


class V:
    """The vocabulary the reasoner and the operations need by name."""

    type: Final = NamedNode(RDF + "type")
    Property: Final = NamedNode(RDF + "Property")
    first: Final = NamedNode(RDF + "first")
    rest: Final = NamedNode(RDF + "rest")
    nil: Final = NamedNode(RDF + "nil")

    subClassOf: Final = NamedNode(RDFS + "subClassOf")
    subPropertyOf: Final = NamedNode(RDFS + "subPropertyOf")
    domain: Final = NamedNode(RDFS + "domain")
    range: Final = NamedNode(RDFS + "range")
    label: Final = NamedNode(RDFS + "label")
    comment: Final = NamedNode(RDFS + "comment")
    Class: Final = NamedNode(RDFS + "Class")
    Literal: Final = NamedNode(RDFS + "Literal")
    Resource: Final = NamedNode(RDFS + "Resource")

    sameAs: Final = NamedNode(OWL + "sameAs")
    differentFrom: Final = NamedNode(OWL + "differentFrom")
    equivalentClass: Final = NamedNode(OWL + "equivalentClass")
    equivalentProperty: Final = NamedNode(OWL + "equivalentProperty")
    inverseOf: Final = NamedNode(OWL + "inverseOf")
    disjointWith: Final = NamedNode(OWL + "disjointWith")
    propertyDisjointWith: Final = NamedNode(OWL + "propertyDisjointWith")
    OwlClass: Final = NamedNode(OWL + "Class")
    Thing: Final = NamedNode(OWL + "Thing")
    Nothing: Final = NamedNode(OWL + "Nothing")
    ObjectProperty: Final = NamedNode(OWL + "ObjectProperty")
    DatatypeProperty: Final = NamedNode(OWL + "DatatypeProperty")
    AnnotationProperty: Final = NamedNode(OWL + "AnnotationProperty")
    TransitiveProperty: Final = NamedNode(OWL + "TransitiveProperty")
    SymmetricProperty: Final = NamedNode(OWL + "SymmetricProperty")
    FunctionalProperty: Final = NamedNode(OWL + "FunctionalProperty")
    InverseFunctionalProperty: Final = NamedNode(OWL + "InverseFunctionalProperty")
    NamedIndividual: Final = NamedNode(OWL + "NamedIndividual")
    Ontology: Final = NamedNode(OWL + "Ontology")

    Agent: Final = NamedNode(ORO + "Agent")
    myself: Final = NamedNode(ORO + "myself")


def short_name(term: Term, prefixes: Mapping[str, str] = DEFAULT_PREFIXES) -> str:
    """Write a term the way ORO users read it: ``B_BOX``, ``rdf:type``, ``"Bob"@en``."""
    if prefixes is DEFAULT_PREFIXES:
        return _short_name_default(term)
    return _short_name(term, prefixes)


@functools.lru_cache(maxsize=1 << 16)
def _short_name_default(term: Term) -> str:
    return _short_name(term, DEFAULT_PREFIXES)


def _short_name(term: Term, prefixes: Mapping[str, str]) -> str:
    if isinstance(term, NamedNode):
        iri = term.value
        if iri.startswith(ORO):
            local = iri[len(ORO) :]
            if local and _is_local_name(local):
                return local
        for prefix, namespace in prefixes.items():
            if prefix and namespace != ORO and iri.startswith(namespace):
                local = iri[len(namespace) :]
                if _is_local_name(local):
                    return f"{prefix}:{local}"
        return f"<{iri}>"
    if isinstance(term, BlankNode):
        return f"_:{term.value}"
    return _short_literal(term, prefixes)


def _short_literal(term: Literal, prefixes: Mapping[str, str]) -> str:
    """Turtle's short forms where they read back the same: ``true``, ``42``, ``1.5``."""
    datatype = term.datatype.value
    if term.language is None:
        if datatype in (XSD + "boolean", XSD + "integer"):
            return term.value
        if datatype == XSD + "decimal" and "." in term.value:
            return term.value
        if datatype != XSD + "string":
            quoted = str(Literal(term.value))
            return f"{quoted}^^{short_name(term.datatype, prefixes)}"
    return str(term)


def python_value(term: Term) -> str | int | float | bool:
    """A term as a JSON-friendly value: short names for resources, Python values for literals."""
    if isinstance(term, Literal):
        datatype = term.datatype.value
        if datatype == XSD + "boolean":
            return term.value in ("true", "1")
        if datatype in _INTEGER_TYPES:
            try:
                return int(term.value)
            except ValueError:
                return term.value
        if datatype in (XSD + "double", XSD + "float", XSD + "decimal"):
            try:
                number = float(term.value)
            except ValueError:
                return term.value
            # NaN and the infinities have no JSON number: keep their lexical form
            return number if math.isfinite(number) else term.value
        return term.value
    return short_name(term)


_INTEGER_TYPES: Final = frozenset(
    XSD + t
    for t in (
        "integer",
        "int",
        "long",
        "short",
        "byte",
        "nonNegativeInteger",
        "positiveInteger",
        "negativeInteger",
        "nonPositiveInteger",
        "unsignedInt",
        "unsignedLong",
        "unsignedShort",
        "unsignedByte",
    )
)


def _is_local_name(local: str) -> bool:
    return all(c.isalnum() or c in "_-" for c in local) and not local[0].isdigit()
