"""Literals in the one form every part of the core keeps them: oxigraph's canonical form.

The parser canonicalises what it reads, so the reasoner's in-memory facts equal what the store
gives back (in query results and after a restart).
"""

from __future__ import annotations

import functools
from typing import Final, cast

import pyoxigraph
from pyoxigraph import Literal

from oro_server.namespaces import XSD


def canonical_literal(literal: Literal) -> Literal:
    """The literal as every store keeps it: oxigraph's canonical form of its value.

    oxigraph stores the XSD types it understands by value: ``"01"^^xsd:int`` comes back as
    ``"1"^^xsd:integer`` (every integer type becomes ``xsd:integer``), ``"1.50"^^xsd:decimal`` as
    ``"1.5"``, ``"1"^^xsd:boolean`` as ``"true"``, ``"PT60S"^^xsd:duration`` as ``"PT1M"``. Other
    literals (strings, language strings, other datatypes, ill-typed values) are kept as they are.
    Code that keeps triples of its own next to a store should canonicalize the literals it takes
    in, so that what it holds equals what the store gives back.
    """
    datatype = literal.datatype.value
    if literal.language is not None or not datatype.startswith(XSD) or datatype == _XSD_STRING:
        return literal
    return _canonical_xsd_literal(literal)


@functools.lru_cache(maxsize=4096)
def _canonical_xsd_literal(literal: Literal) -> Literal:
    # oxigraph encodes a VALUES term exactly as it stores it (checked against storage)
    solutions = _CANONICALIZER.query(f"SELECT ?x WHERE {{ VALUES ?x {{ {literal} }} }}")
    (value,) = next(cast(pyoxigraph.QuerySolutions, solutions))
    return value if isinstance(value, Literal) else literal


_XSD_STRING: Final = XSD + "string"
_CANONICALIZER: Final = pyoxigraph.Store()  # in memory, never written
