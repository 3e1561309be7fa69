"""Loading ontologies: the bundled common-sense ontology and the user's extra files.

A file's syntax is told by its extension: ``.ttl``/``.turtle`` (Turtle), ``.n3`` (N3, without
formulas), ``.nt`` (N-Triples), ``.owl``/``.rdf``/``.xml`` (RDF/XML), ``.jsonld`` (JSON-LD).
pyoxigraph parses everything but JSON-LD (it is fast and gives line numbers); rdflib parses JSON-LD,
and RDF/XML that pyoxigraph rejects (rdflib is more forgiving with hand-written RDF/XML). Datasets
(TriG, N-Quads, named graphs) are refused: an ontology is one graph.

Every failure is an :class:`~oro_server.exceptions.OntologyError` that names the file and, when the
parser tells it, the line.

:func:`rdflib_to_term` and :func:`term_to_rdflib` convert terms between rdflib and pyoxigraph, both
ways. They are exact but for two RDF 1.1 identities: pyoxigraph lowercases language tags (rdflib
compares them case-insensitively) and a plain rdflib literal is an ``xsd:string`` one (so an
``xsd:string`` pyoxigraph literal becomes a plain rdflib literal).
"""

from __future__ import annotations

import logging
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Final
from xml.sax import SAXParseException

import pyoxigraph as ox
import rdflib
from rdflib.term import Node

from oro_server.exceptions import OntologyError
from oro_server.namespaces import OWL, RDF, RDFS, XSD, V, short_name
from oro_server.types import BlankNode, Literal, NamedNode, Term, Triple

__all__ = [
    "COMMONSENSE_PATH",
    "Ontology",
    "OntologySummary",
    "describe",
    "load_ontology",
    "parse_rdf_file",
    "rdflib_to_term",
    "term_to_rdflib",
]

_log = logging.getLogger(__name__)

#: The bundled common-sense ontology.
COMMONSENSE_PATH: Final = Path(str(files("ontologies").joinpath("commonsense.ttl")))


@dataclass(frozen=True, slots=True)
class Ontology:
    """The triples of one or more ontology files, merged, and the files they came from."""

    triples: frozenset[Triple]
    #: The files read, in order (the bundled common-sense ontology first, when loaded).
    sources: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class OntologySummary:
    """What :func:`describe` counts in an ontology, and what looks wrong in it."""

    sources: tuple[str, ...]
    triples: int
    #: Named classes (``owl:Class`` or ``rdfs:Class``); anonymous class expressions are not counted.
    classes: int
    object_properties: int
    datatype_properties: int
    annotation_properties: int
    #: Named resources typed with a class that is not part of RDF, RDFS or OWL.
    individuals: int
    #: Triples that state something logical: neither a declaration nor an annotation.
    axioms: int
    #: One human sentence per problem, sorted.
    problems: list[str]


# --- loading ---------------------------------------------------------------------------------


def load_ontology(paths: Sequence[Path], *, commonsense: bool = True) -> Ontology:
    """Read the common-sense ontology (unless told not to), then each file in order, and merge."""
    files_to_read = [COMMONSENSE_PATH] if commonsense else []
    files_to_read.extend(Path(p) for p in paths)
    triples: set[Triple] = set()
    for path in files_to_read:
        triples.update(parse_rdf_file(path))
    return Ontology(frozenset(triples), tuple(str(p) for p in files_to_read))


@dataclass(frozen=True, slots=True)
class _Syntax:
    name: str
    #: pyoxigraph's format, or ``None`` when rdflib parses it.
    oxigraph: ox.RdfFormat | None
    #: rdflib's name for the format, when rdflib parses it (or is the fallback).
    rdflib: str | None = None


_TURTLE: Final = _Syntax("Turtle", ox.RdfFormat.TURTLE)
_RDF_XML: Final = _Syntax("RDF/XML", ox.RdfFormat.RDF_XML, "xml")
_SYNTAXES: Final[dict[str, _Syntax]] = {
    ".ttl": _TURTLE,
    ".turtle": _TURTLE,
    ".n3": _Syntax("N3", ox.RdfFormat.N3),
    ".nt": _Syntax("N-Triples", ox.RdfFormat.N_TRIPLES),
    ".owl": _RDF_XML,
    ".rdf": _RDF_XML,
    ".xml": _RDF_XML,
    ".jsonld": _Syntax("JSON-LD", None, "json-ld"),
}
_DATASETS: Final = {".trig": "TriG", ".nq": "N-Quads", ".nquads": "N-Quads"}


def parse_rdf_file(path: Path) -> list[Triple]:
    """The triples of one RDF file, its syntax told by its extension.

    Relative IRIs resolve against the file's ``file:`` URI (unless the file sets its own base);
    blank nodes are renamed, so that two files never share one by accident.
    """
    path = Path(path)
    extension = path.suffix.lower()
    if extension in _DATASETS:
        raise OntologyError(
            f"ontology file {path} is a {_DATASETS[extension]} dataset; an ontology must be a "
            "single graph (save it as Turtle, N-Triples or RDF/XML)",
            path=str(path),
        )
    syntax = _SYNTAXES.get(extension)
    if syntax is None:
        known = ", ".join(sorted(_SYNTAXES))
        raise OntologyError(
            f"ontology file {path} has an unknown extension {path.suffix!r} (known: {known})",
            path=str(path),
        )
    data = _read(path)
    if syntax is _RDF_XML:
        syntax = _sniff_owl_file(path, data)
    base = path.resolve().as_uri()
    if syntax.oxigraph is None:
        return _parse_with_rdflib(path, data, syntax, base)
    try:
        return _parse_with_oxigraph(path, data, syntax, base)
    except _OxigraphSyntaxError as oxigraph_error:
        if syntax.rdflib is None:
            raise oxigraph_error.error from oxigraph_error.__cause__
        try:
            triples = _parse_with_rdflib(path, data, syntax, base)
        except OntologyError as rdflib_error:
            raise _syntax_error(
                path,
                syntax,
                f"{rdflib_error.detail.get('reason')} (pyoxigraph: {oxigraph_error.reason})",
                rdflib_error.detail.get("line"),
                rdflib_error.detail.get("column"),
            ) from rdflib_error
        _log.warning("pyoxigraph rejected %s (%s); rdflib read it", path, oxigraph_error.reason)
        return triples


class _OxigraphSyntaxError(Exception):
    """pyoxigraph could not parse a file: the error to raise, unless rdflib can read it."""

    def __init__(self, error: OntologyError, reason: str) -> None:
        super().__init__(error.message)
        self.error = error
        self.reason = reason


def _read(path: Path) -> bytes:
    if not path.exists():
        raise OntologyError(f"ontology file {path} does not exist", path=str(path))
    if not path.is_file():
        raise OntologyError(f"ontology file {path} is not a file", path=str(path))
    try:
        return path.read_bytes()
    except OSError as error:
        raise OntologyError(
            f"cannot read ontology file {path}: {error.strerror or error}", path=str(path)
        ) from error


def _sniff_owl_file(path: Path, data: bytes) -> _Syntax:
    """RDF/XML, unless an ``.owl``/``.rdf``/``.xml`` file plainly holds another OWL syntax."""
    head = data[:4096].lstrip(b"\xef\xbb\xbf \t\r\n")
    if head.startswith((b"@prefix", b"@base", b"PREFIX", b"BASE")):
        return _TURTLE
    other = None
    if head.startswith((b"Prefix(", b"Ontology(")):
        other = "OWL functional syntax"
    elif head.startswith(b"Prefix:"):
        other = "OWL Manchester syntax"
    elif re.search(rb"<Ontology\b[^>]*xmlns=\"http://www\.w3\.org/2002/07/owl#\"", head):
        other = "OWL/XML"
    if other is not None:
        raise OntologyError(
            f"ontology file {path} is written in {other}, which is not supported; "
            "save it as RDF/XML or Turtle",
            path=str(path),
        )
    return _RDF_XML


_OXIGRAPH_POSITION: Final = re.compile(r"^Parser error at line \d+ column \d+: ")


def _parse_with_oxigraph(path: Path, data: bytes, syntax: _Syntax, base: str) -> list[Triple]:
    assert syntax.oxigraph is not None
    triples: list[Triple] = []
    try:
        for quad in ox.parse(data, syntax.oxigraph, base_iri=base, rename_blank_nodes=True):
            if not isinstance(quad.graph_name, ox.DefaultGraph):
                raise _named_graph_error(path, quad.graph_name)
            subject, obj = quad.subject, quad.object
            if isinstance(subject, ox.Triple) or isinstance(obj, ox.Triple):
                raise OntologyError(
                    f"ontology file {path} holds a quoted triple (RDF-star), which is not "
                    "supported",
                    path=str(path),
                )
            triples.append((subject, quad.predicate, obj))
    except SyntaxError as error:
        reason = _OXIGRAPH_POSITION.sub("", error.msg or str(error))
        failure = _syntax_error(path, syntax, reason, error.lineno, error.offset)
        raise _OxigraphSyntaxError(failure, reason) from error
    except ValueError as error:
        failure = _syntax_error(path, syntax, str(error))
        raise _OxigraphSyntaxError(failure, str(error)) from error
    return triples


def _parse_with_rdflib(path: Path, data: bytes, syntax: _Syntax, base: str) -> list[Triple]:
    assert syntax.rdflib is not None
    dataset = rdflib.Dataset()
    try:
        dataset.parse(data=data, format=syntax.rdflib, publicID=base)
    # rdflib's parsers raise whatever their underlying libraries raise (SAX, json, KeyError
    # on odd JSON-LD, ...): every one of them means "this file cannot be read".
    except Exception as error:
        line, column = _rdflib_position(error)
        raise _syntax_error(path, syntax, _rdflib_reason(error), line, column) from error
    default_graph = dataset.default_graph.identifier
    fresh: dict[rdflib.BNode, BlankNode] = {}

    def convert(node: Node) -> Term:
        if isinstance(node, rdflib.BNode):
            return fresh.setdefault(node, BlankNode())
        return rdflib_to_term(node)

    triples: list[Triple] = []
    for s, p, o, graph in dataset.quads((None, None, None, None)):
        if graph is not None and graph != default_graph:
            raise _named_graph_error(path, rdflib_to_term(graph))
        try:
            triples.append((convert(s), convert(p), convert(o)))
        except OntologyError as error:
            raise OntologyError(
                f"ontology file {path}: {error.message}", path=str(path), reason=error.message
            ) from error
    return triples


def _syntax_error(
    path: Path, syntax: _Syntax, reason: str, line: int | None = None, column: int | None = None
) -> OntologyError:
    where = ""
    if line is not None:
        where = f", line {line}" + (f", column {column}" if column is not None else "")
    return OntologyError(
        f"cannot parse ontology file {path} ({syntax.name}){where}: {reason}",
        path=str(path),
        format=syntax.name,
        line=line,
        column=column,
        reason=reason,
    )


def _named_graph_error(path: Path, graph: object) -> OntologyError:
    name = short_name(graph) if isinstance(graph, NamedNode | BlankNode | Literal) else str(graph)
    return OntologyError(
        f"ontology file {path} holds statements in the named graph (or N3 formula) {name}; "
        "an ontology must be a single graph",
        path=str(path),
    )


_RDFLIB_POSITION: Final = re.compile(r"^[^\s]*:(\d+):(\d+): ")


def _rdflib_position(error: BaseException) -> tuple[int | None, int | None]:
    if isinstance(error, SAXParseException):  # SAX columns count from 0
        column = error.getColumnNumber()
        return error.getLineNumber(), None if column is None else column + 1
    lines = getattr(error, "lines", None)  # rdflib's notation3 BadSyntax: lines before the error
    if isinstance(lines, int):
        return lines + 1, None
    lineno = getattr(error, "lineno", None)  # json.JSONDecodeError, SyntaxError
    if isinstance(lineno, int):
        column = getattr(error, "colno", None)
        return lineno, column if isinstance(column, int) else None
    match = _RDFLIB_POSITION.match(str(error))  # rdflib's RDF/XML ParserError: "id:line:col: ..."
    if match:
        return int(match.group(1)), int(match.group(2)) + 1
    return None, None


def _rdflib_reason(error: BaseException) -> str:
    if isinstance(error, SAXParseException):
        return str(error.getMessage())
    message = getattr(error, "msg", None)  # json.JSONDecodeError
    if isinstance(message, str) and message:
        return message
    text = _RDFLIB_POSITION.sub("", str(error))
    return text or type(error).__name__


# --- term conversion -------------------------------------------------------------------------

_XSD_STRING: Final = NamedNode(XSD + "string")
_RDF_LANG_STRING: Final = NamedNode(RDF + "langString")


def rdflib_to_term(node: Node) -> Term:
    """An rdflib ``URIRef``, ``BNode`` or ``Literal`` as the same pyoxigraph term."""
    try:
        if isinstance(node, rdflib.URIRef):
            return NamedNode(str(node))
        if isinstance(node, rdflib.BNode):
            return BlankNode(str(node))
        if isinstance(node, rdflib.Literal):
            lexical = str(node)
            if node.language is not None:
                return Literal(lexical, language=node.language)
            if node.datatype is not None:
                return Literal(lexical, datatype=NamedNode(str(node.datatype)))
            return Literal(lexical)
    except ValueError as error:
        shown = f"<{node}>" if isinstance(node, rdflib.URIRef) else repr(node)
        raise OntologyError(f"cannot convert {shown}: {error}", node=str(node)) from error
    raise OntologyError(
        f"cannot convert the rdflib {type(node).__name__} {node!r} to an RDF term "
        "(only IRIs, blank nodes and literals are terms)",
        node=repr(node),
    )


def term_to_rdflib(term: Term) -> rdflib.URIRef | rdflib.BNode | rdflib.Literal:
    """A pyoxigraph term as the same rdflib node (literals are never normalised)."""
    if isinstance(term, NamedNode):
        return rdflib.URIRef(term.value)
    if isinstance(term, BlankNode):
        return rdflib.BNode(term.value)
    if term.direction is not None:
        raise OntologyError(
            f"rdflib cannot represent the directional literal {term}", term=str(term)
        )
    if term.language is not None:
        return rdflib.Literal(term.value, lang=term.language, normalize=False)
    if term.datatype == _XSD_STRING:
        return rdflib.Literal(term.value, normalize=False)
    return rdflib.Literal(term.value, datatype=rdflib.URIRef(term.datatype.value), normalize=False)


# --- description -----------------------------------------------------------------------------

_BUILTIN_NAMESPACES: Final = (RDF, RDFS, OWL, XSD)
_RDFS_DATATYPE: Final = NamedNode(RDFS + "Datatype")
_CLASS_TYPES: Final = frozenset({V.OwlClass, V.Class})
_PROPERTY_TYPES: Final = frozenset(
    {V.Property, V.ObjectProperty, V.DatatypeProperty, V.AnnotationProperty}
    | {NamedNode(OWL + "OntologyProperty")}
)
_PROPERTY_CHARACTERISTICS: Final = frozenset(
    {
        V.TransitiveProperty,
        V.SymmetricProperty,
        V.FunctionalProperty,
        V.InverseFunctionalProperty,
        NamedNode(OWL + "AsymmetricProperty"),
        NamedNode(OWL + "ReflexiveProperty"),
        NamedNode(OWL + "IrreflexiveProperty"),
    }
)
_DECLARATION_TYPES: Final = (
    _CLASS_TYPES | _PROPERTY_TYPES | {V.Ontology, V.NamedIndividual, NamedNode(RDFS + "Datatype")}
)
_ANNOTATIONS: Final = frozenset(
    {V.label, V.comment}
    | {NamedNode(RDFS + local) for local in ("seeAlso", "isDefinedBy")}
    | {
        NamedNode(OWL + local)
        for local in (
            "versionInfo",
            "versionIRI",
            "priorVersion",
            "backwardCompatibleWith",
            "incompatibleWith",
            "deprecated",
            "imports",
        )
    }
)
#: Predicates between two classes.
_CLASS_PAIR_PREDICATES: Final = (V.subClassOf, V.equivalentClass, V.disjointWith)
_PROPERTY_PAIR_PREDICATES: Final = (
    V.subPropertyOf,
    V.equivalentProperty,
    V.inverseOf,
    V.propertyDisjointWith,
)
_DATATYPES: Final = frozenset({V.Literal, _RDF_LANG_STRING, NamedNode(RDF + "PlainLiteral")})


def describe(ontology: Ontology) -> OntologySummary:
    """Count what an ontology declares and list what looks wrong (for ``oro check-ontology``)."""
    triples = ontology.triples
    found = _Declarations.of(triples)
    annotations = _ANNOTATIONS | found.annotation_properties
    axioms = sum(
        1
        for s, p, o in triples
        if p not in annotations and not (p == V.type and o in _DECLARATION_TYPES)
    )
    problems = _undeclared_problems(triples, found) | _label_problems(found)
    problems |= _range_problems(triples, found)
    return OntologySummary(
        sources=ontology.sources,
        triples=len(triples),
        classes=len(found.classes),
        object_properties=len(found.object_properties),
        datatype_properties=len(found.datatype_properties),
        annotation_properties=len(found.annotation_properties),
        individuals=len(found.individuals),
        axioms=axioms,
        problems=sorted(problems),
    )


@dataclass(frozen=True, slots=True)
class _Declarations:
    """What an ontology declares, by kind (named resources only)."""

    classes: frozenset[Term]
    object_properties: frozenset[Term]
    datatype_properties: frozenset[Term]
    annotation_properties: frozenset[Term]
    #: Every property, whatever its kind (``rdf:Property`` included).
    properties: frozenset[Term]
    datatypes: frozenset[Term]
    individuals: frozenset[Term]
    ontologies: frozenset[Term]
    labels: dict[Term, list[Literal]]

    @classmethod
    def of(cls, triples: Iterable[Triple]) -> _Declarations:
        types: dict[Term, set[Term]] = {}
        labels: dict[Term, list[Literal]] = {}
        for s, p, o in triples:
            if p == V.type:
                types.setdefault(s, set()).add(o)
            elif p == V.label and isinstance(o, Literal):
                labels.setdefault(s, []).append(o)

        def declared_as(kinds: Iterable[Term]) -> frozenset[Term]:
            wanted = frozenset(kinds)
            return frozenset(
                s for s, ts in types.items() if isinstance(s, NamedNode) and ts & wanted
            )

        classes = declared_as(_CLASS_TYPES)
        properties = declared_as(_PROPERTY_TYPES)
        individuals = frozenset(
            s
            for s, ts in types.items()
            if isinstance(s, NamedNode)
            and s not in classes
            and s not in properties
            and any(t in (V.Thing, V.NamedIndividual) or not _is_builtin(t) for t in ts)
        )
        return cls(
            classes=classes,
            object_properties=declared_as({V.ObjectProperty}),
            datatype_properties=declared_as({V.DatatypeProperty}),
            annotation_properties=declared_as({V.AnnotationProperty}),
            properties=properties,
            datatypes=declared_as({_RDFS_DATATYPE}),
            individuals=individuals,
            ontologies=declared_as({V.Ontology}),
            labels=labels,
        )


def _undeclared_problems(triples: Iterable[Triple], found: _Declarations) -> set[str]:
    """Classes and properties used in axioms or statements but never declared."""
    classes: dict[Term, str] = {}
    properties: dict[Term, str] = {}

    def use_class(term: Term, usage: str) -> None:
        if isinstance(term, NamedNode) and not _is_builtin(term) and term not in found.classes:
            classes.setdefault(term, usage)

    def use_property(term: Term, usage: str) -> None:
        if isinstance(term, NamedNode) and not _is_builtin(term) and term not in found.properties:
            properties.setdefault(term, usage)

    for s, p, o in sorted(triples, key=_triple_key):
        as_subject = f"as the subject of {short_name(p)} {short_name(o)}"
        as_object = f"{short_name(p)} of {short_name(s)}"
        if p == V.domain:
            use_property(s, as_subject)
            use_class(o, as_object)
        elif p == V.range:
            use_property(s, as_subject)
            if s in found.object_properties:
                use_class(o, as_object)
        elif p in _CLASS_PAIR_PREDICATES:
            use_class(s, as_subject)
            use_class(o, as_object)
        elif p in _PROPERTY_PAIR_PREDICATES:
            use_property(s, as_subject)
            use_property(o, as_object)
        elif p == V.type:
            if o in _PROPERTY_CHARACTERISTICS:
                use_property(s, f"as an {short_name(o)}")
            elif s in found.individuals:
                use_class(o, f"as the type of {short_name(s)}")
        elif p not in _ANNOTATIONS and s not in found.ontologies:
            use_property(p, f"in {short_name(s)} {short_name(p)} {short_name(o)}")
    return {
        f"class {short_name(term)} is used ({usage}) but never declared"
        for term, usage in classes.items()
    } | {
        f"property {short_name(term)} is used ({usage}) but never declared"
        for term, usage in properties.items()
    }


def _label_problems(found: _Declarations) -> set[str]:
    """Declared classes and properties without an (English) label: lookup cannot find them."""
    problems: set[str] = set()
    for kind, terms in (
        ("class", found.classes),
        ("object property", found.object_properties),
        ("datatype property", found.datatype_properties),
        ("property", found.properties - found.object_properties - found.datatype_properties),
    ):
        for term in terms:
            if _is_builtin(term):
                continue
            labels = found.labels.get(term, [])
            if not labels:
                problems.add(f"{kind} {short_name(term)} has no rdfs:label")
            elif not any(_is_english(label) for label in labels):
                problems.add(f"{kind} {short_name(term)} has no English rdfs:label")
    return problems


def _range_problems(triples: Iterable[Triple], found: _Declarations) -> set[str]:
    """Properties of both kinds, and ranges that do not fit the kind of their property."""
    problems = {
        f"property {short_name(term)} is declared both an object and a datatype property"
        for term in found.object_properties & found.datatype_properties
    }
    for s, p, o in triples:
        if p != V.range or not isinstance(o, NamedNode):
            continue
        is_datatype = o.value.startswith(XSD) or o in _DATATYPES or o in found.datatypes
        if s in found.datatype_properties and not is_datatype:
            problems.add(
                f"datatype property {short_name(s)} has the range {short_name(o)}, "
                "which is not a datatype"
            )
        elif s in found.object_properties and is_datatype:
            problems.add(f"object property {short_name(s)} has the datatype range {short_name(o)}")
    return problems


def _is_builtin(term: Term) -> bool:
    return isinstance(term, NamedNode) and term.value.startswith(_BUILTIN_NAMESPACES)


def _is_english(label: Literal) -> bool:
    language = label.language
    return language is None or language == "en" or language.startswith("en-")


def _triple_key(triple: Triple) -> tuple[str, str, str]:
    return (str(triple[0]), str(triple[1]), str(triple[2]))
