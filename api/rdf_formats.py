"""Content negotiation and the serialisations of the SPARQL endpoint and the graph export.

Every serialisation is pyoxigraph's own. :func:`negotiate` picks a :class:`Format` from an
``Accept`` header (RFC 9110): the most specific media range that matches a format gives its
``q``; the highest ``q`` wins, then the format the client named explicitly (over one that only
``*/*`` or ``type/*`` reaches), then the server's order (the first of each table is the default:
SPARQL JSON for solutions, Turtle for triples). ``q=0`` refuses a format; nothing acceptable is a
406.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Final

import pyoxigraph
from pyoxigraph import BlankNode, Literal, NamedNode, QueryResultsFormat, RdfFormat

from contracts.errors import NotAcceptable
from oro_server.namespaces import DEFAULT_PREFIXES, XSD
from oro_server.sparql import SparqlResult
from oro_server.types import Term, Triple

_XSD_STRING: Final = XSD + "string"

#: the prefixes of Turtle and RDF/XML output (``oro:`` rather than the empty prefix)
PREFIXES: Final[dict[str, str]] = {p: ns for p, ns in DEFAULT_PREFIXES.items() if p}


@dataclass(frozen=True, slots=True)
class Format:
    #: the response's media type
    media_type: str
    #: the media types that ask for it: ``media_type`` first, then aliases clients send
    names: tuple[str, ...]
    results: QueryResultsFormat | None = None
    rdf: RdfFormat | None = None


#: for SELECT and ASK
RESULT_FORMATS: Final = (
    Format(
        "application/sparql-results+json",
        ("application/sparql-results+json", "application/json"),
        results=QueryResultsFormat.JSON,
    ),
    Format(
        "application/sparql-results+xml",
        ("application/sparql-results+xml", "application/xml", "text/xml"),
        results=QueryResultsFormat.XML,
    ),
    Format("text/csv", ("text/csv",), results=QueryResultsFormat.CSV),
    Format(
        "text/tab-separated-values",
        ("text/tab-separated-values",),
        results=QueryResultsFormat.TSV,
    ),
)

#: for CONSTRUCT, DESCRIBE and the graph export
GRAPH_FORMATS: Final = (
    Format(
        "text/turtle",
        ("text/turtle", "application/x-turtle", "application/turtle"),
        rdf=RdfFormat.TURTLE,
    ),
    Format("application/n-triples", ("application/n-triples",), rdf=RdfFormat.N_TRIPLES),
    Format(
        "application/ld+json", ("application/ld+json", "application/json"), rdf=RdfFormat.JSON_LD
    ),
    Format(
        "application/rdf+xml",
        ("application/rdf+xml", "application/xml", "text/xml"),
        rdf=RdfFormat.RDF_XML,
    ),
)


# --- negotiation -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Range:
    type: str
    subtype: str
    q: float

    def specificity(self, media_type: str) -> int | None:
        """How closely the range matches a media type (2 exact, 1 ``type/*``, 0 ``*/*``);
        ``None`` if it does not."""
        type_, _, subtype = media_type.partition("/")
        if self.type == "*":
            return 0 if self.subtype == "*" else None
        if self.type != type_:
            return None
        if self.subtype == "*":
            return 1
        return 2 if self.subtype == subtype else None


def parse_accept(header: str) -> list[_Range]:
    """The media ranges of an ``Accept`` header; malformed ones are skipped."""
    ranges: list[_Range] = []
    for item in header.split(","):
        media, *params = (part.strip() for part in item.split(";"))
        media = media.lower()
        if media == "*":  # some clients send a bare "*"
            media = "*/*"
        type_, slash, subtype = media.partition("/")
        if not slash or not type_ or not subtype or (type_ == "*" and subtype != "*"):
            continue
        q = 1.0
        for param in params:
            name, _, value = param.partition("=")
            if name.strip().lower() == "q":
                try:
                    q = float(value.strip())
                except ValueError:
                    q = -1.0
                break
        if 0.0 <= q <= 1.0:
            ranges.append(_Range(type_, subtype, q))
    return ranges


def negotiate(accept: str | None, formats: Sequence[Format], what: str) -> Format:
    """The format to answer ``what`` in; :class:`~contracts.errors.NotAcceptable` (406) when
    none is acceptable."""
    ranges = parse_accept(accept) if accept else []
    if not ranges:
        return formats[0]
    best: tuple[float, int, int] | None = None
    chosen: Format | None = None
    for index, fmt in enumerate(formats):
        score = _score(ranges, fmt)
        if score is None or score[0] <= 0:
            continue
        ranked = (score[0], score[1], -index)
        if best is None or ranked > best:
            best, chosen = ranked, fmt
    if chosen is None:
        available = [f.media_type for f in formats]
        raise NotAcceptable(
            f"cannot answer {what} as {accept!r}: it can be {', '.join(available)}",
            accept=accept,
            available=available,
        )
    return chosen


def _score(ranges: Sequence[_Range], fmt: Format) -> tuple[float, int] | None:
    """(q, specificity) of the most specific range that matches the format: its media type,
    or one of its aliases named exactly (``text/*`` reaches ``text/csv``, not SPARQL XML by
    its alias ``text/xml``)."""
    best: tuple[int, float] | None = None
    for position, name in enumerate(fmt.names):
        for r in ranges:
            specificity = r.specificity(name)
            if specificity is None or (position > 0 and specificity < 2):
                continue
            if best is None or (specificity, r.q) > best:
                best = (specificity, r.q)
    return None if best is None else (best[1], best[0])


# --- serialisations ----------------------------------------------------------------------------


def serialize_result(result: SparqlResult, fmt: Format) -> bytes:
    """A query's result in the format (negotiated for its form)."""
    if result.form.is_graph:
        return serialize_triples(result.triples, fmt)
    if fmt.results is None:
        raise ValueError(f"{fmt.media_type} is no format for query solutions")
    # pyoxigraph serialises its own result objects only: the materialised result becomes one
    # again through the SPARQL JSON results format
    if result.boolean is not None:
        document: dict[str, Any] = {"head": {}, "boolean": result.boolean}
    else:
        document = {
            "head": {"vars": list(result.variables)},
            "results": {
                "bindings": [
                    {name: _json_term(term) for name, term in row.items()} for row in result.rows
                ]
            },
        }
    parsed = pyoxigraph.parse_query_results(
        json.dumps(document).encode(), format=QueryResultsFormat.JSON
    )
    if isinstance(parsed, pyoxigraph.QueryTriples):  # pragma: no cover - JSON results hold none
        raise TypeError("SPARQL JSON results parsed as triples")
    output = parsed.serialize(format=fmt.results)
    assert output is not None
    return output


def serialize_triples(triples: Iterable[Triple], fmt: Format) -> bytes:
    if fmt.rdf is None:
        raise ValueError(f"{fmt.media_type} is no RDF format")
    output = pyoxigraph.serialize(
        (_triple(t) for t in triples),
        format=fmt.rdf,
        prefixes=PREFIXES if fmt.rdf in (RdfFormat.TURTLE, RdfFormat.RDF_XML) else None,
    )
    assert output is not None
    return output


def _triple(triple: Triple) -> pyoxigraph.Triple:
    s, p, o = triple
    if isinstance(s, Literal) or not isinstance(p, NamedNode):
        raise ValueError(f"not an RDF triple: {triple!r}")
    return pyoxigraph.Triple(s, p, o)


def _json_term(term: Term) -> dict[str, str]:
    if isinstance(term, NamedNode):
        return {"type": "uri", "value": term.value}
    if isinstance(term, BlankNode):
        return {"type": "bnode", "value": term.value}
    out = {"type": "literal", "value": term.value}
    if term.language is not None:
        out["xml:lang"] = term.language
        if term.direction is not None:
            out["its:dir"] = term.direction.value
    elif term.datatype.value != _XSD_STRING:
        out["datatype"] = term.datatype.value
    return out
