"""The OWL 2 RL datatypes: which they are, the values of their literals, and the dt-* rules.

**Recognised datatypes** (:data:`RL_DATATYPES`): those the OWL 2 RL profile lists (OWL 2
Profiles, section 4.2): ``rdf:PlainLiteral``, ``rdf:XMLLiteral``, ``rdfs:Literal``,
``xsd:decimal``, ``xsd:integer`` and its twelve derived integer types, ``xsd:float``,
``xsd:double``, ``xsd:string``, ``xsd:normalizedString``, ``xsd:token``, ``xsd:language``,
``xsd:Name``, ``xsd:NCName``, ``xsd:NMTOKEN``, ``xsd:boolean``, ``xsd:hexBinary``,
``xsd:base64Binary``, ``xsd:anyURI``, ``xsd:dateTime`` and ``xsd:dateTimeStamp``.

**Values** (:func:`value_of`): a literal of one of them has a value in a value space, and two
literals are the same value (:func:`same_value`) when their values are equal in that space, as
OWL 2's datatype map has it:

- ``xsd:decimal``, ``xsd:integer`` and the integer types share one space (the rationals):
  ``"1"^^xsd:integer``, ``"01"^^xsd:byte`` and ``"1.0"^^xsd:decimal`` are one value;
- ``xsd:float`` and ``xsd:double`` each have their own, disjoint from it and from each other
  (``"1"^^xsd:float`` is not ``"1"^^xsd:integer``); a float is compared as the IEEE single it
  reads as; ``-0`` and ``+0`` are two values, every ``NaN`` is one value;
- ``xsd:string``, its derived types and ``rdf:PlainLiteral`` without a language tag share the
  space of strings; a language-tagged string is its text and its (case-folded) tag;
- ``xsd:dateTime`` and ``xsd:dateTimeStamp`` share one: with a time zone, the instant (so
  ``10:00:00+02:00`` is ``08:00:00Z``); without, the local date and time, another value;
- ``xsd:boolean``, ``xsd:anyURI``, ``xsd:hexBinary``, ``xsd:base64Binary`` and
  ``rdf:XMLLiteral`` each have their own (binary types by their octets).

A literal of another datatype is its own value (equal to itself only); an ill-typed literal (its
text no value of its datatype, :func:`~oro_server.literals.lexical_problem`) has none.

**The dt-* rules, and how their triples are kept.** RDF 1.1 stores refuse a literal as a
subject, and so does this core, so the triples the datatype rules would derive *about* literals
are not materialised:

- dt-type1 (``dt rdf:type rdfs:Datatype`` for each recognised datatype) is the axiomatic
  :func:`datatype_axioms`; the core does not add it to the T-box (``lookup`` of everyday words,
  ``name``, ``language``, ``token``, would otherwise find XSD datatypes);
- dt-type2 (``lt rdf:type dt``), dt-eq (``lt1 owl:sameAs lt2``) and dt-diff (``lt1
  owl:differentFrom lt2``) are not stored, and ``find``, ``check`` and SPARQL do not see them:
  code asks :func:`has_type` and :func:`same_value` instead, which decide them from the
  literals' values (no query rewrite);
- what they are for, the inconsistencies, is checked directly (:func:`datatype_inconsistencies`):
  **dt-not-type**, a literal that is not a value of a datatype it must belong to: an ill-typed
  literal (by dt-type2, of its own datatype), and a literal object of a property whose range
  (closed over super-properties, as prp-rng) is a recognised datatype it is no value of
  (``age rdfs:range xsd:nonNegativeInteger`` with ``bob age -1``). Each names the statement and,
  for a range, the range axiom.

The statement grammar already refuses an ill-typed literal at ``add`` (400
``ill_typed_literal``, naming the statement); the checker reports the ones that reach a model
by other ways (an ontology file, a store written by older code) and every range clash.
"""

from __future__ import annotations

import base64
import binascii
import math
import re
import struct
from collections.abc import Callable, Iterable
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from typing import Final

from pyoxigraph import Literal, NamedNode

from oro_server.index import TripleIndex
from oro_server.literals import lexical_problem
from oro_server.namespaces import RDF, RDFS, XSD, V, short_name
from oro_server.tbox import CompiledTBox
from oro_server.types import Inconsistency, Triple

_INTEGER_BOUNDS: Final[dict[str, tuple[int | None, int | None]]] = {
    "integer": (None, None),
    "nonNegativeInteger": (0, None),
    "nonPositiveInteger": (None, 0),
    "positiveInteger": (1, None),
    "negativeInteger": (None, -1),
    "long": (-(2**63), 2**63 - 1),
    "int": (-(2**31), 2**31 - 1),
    "short": (-(2**15), 2**15 - 1),
    "byte": (-(2**7), 2**7 - 1),
    "unsignedLong": (0, 2**64 - 1),
    "unsignedInt": (0, 2**32 - 1),
    "unsignedShort": (0, 2**16 - 1),
    "unsignedByte": (0, 2**8 - 1),
}
_STRING_TYPES: Final = (
    "string",
    "normalizedString",
    "token",
    "language",
    "Name",
    "NCName",
    "NMTOKEN",
)
_OTHER_XSD: Final = (
    "decimal",
    "float",
    "double",
    "boolean",
    "hexBinary",
    "base64Binary",
    "anyURI",
    "dateTime",
    "dateTimeStamp",
)

#: The datatypes of the OWL 2 RL profile (full IRIs).
RL_DATATYPES: Final = frozenset(
    {RDF + "PlainLiteral", RDF + "XMLLiteral", RDFS + "Literal"}
    | {XSD + name for name in (*_INTEGER_BOUNDS, *_STRING_TYPES, *_OTHER_XSD)}
)

#: A literal's value: its space, then what identifies it there (hashable, comparable by ``==``).
Value = tuple[str, object]


def datatype_axioms() -> set[Triple]:
    """dt-type1: ``dt rdf:type rdfs:Datatype`` for every recognised datatype."""
    kind = NamedNode(RDFS + "Datatype")
    return {(NamedNode(iri), V.type, kind) for iri in RL_DATATYPES}


# --- values ------------------------------------------------------------------------------------


def value_of(literal: Literal) -> Value | None:
    """The literal's value (see the module's docstring); ``None`` if it is ill-typed."""
    datatype = literal.datatype.value
    lexical = literal.value
    if literal.language is not None:
        return ("langString", (lexical, literal.language.lower()))
    if datatype == RDF + "PlainLiteral":
        text, at, lang = lexical.rpartition("@")
        if not at:
            return None
        return ("string", text) if not lang else ("langString", (text, lang.lower()))
    if datatype == RDF + "XMLLiteral":
        return ("XMLLiteral", lexical)
    if not datatype.startswith(XSD):
        return ("term", (datatype, lexical))
    local = datatype[len(XSD) :]
    if lexical_problem(lexical, datatype) is not None:
        return None
    reader = _READERS.get(local)
    if reader is None:
        if local in _STRING_TYPES:
            return ("string", lexical) if _string_ok(lexical, local) else None
        return ("term", (datatype, lexical))
    return reader(lexical)


def same_value(a: Literal, b: Literal) -> bool:
    """Whether two literals are one value (dt-eq); two distinct ill-typed literals are not."""
    if a == b:
        return True
    va, vb = value_of(a), value_of(b)
    return va is not None and va == vb


def has_type(literal: Literal, datatype: str) -> bool:
    """Whether the literal's value is in the value space of ``datatype`` (a full IRI): dt-type2
    and its consequences (``"1.0"^^xsd:decimal`` is an ``xsd:integer`` and an
    ``xsd:unsignedByte``; ``"abc"`` is an ``xsd:NCName``; nothing is an ``xsd:integer`` when
    it is ill-typed). For a datatype that is not recognised, only its own literals are."""
    if datatype == RDFS + "Literal":
        return True
    value = value_of(literal)
    if value is None:
        return False
    space, key = value
    if datatype == RDF + "PlainLiteral":
        return space in ("string", "langString")
    if not datatype.startswith(XSD) or datatype not in RL_DATATYPES:
        return literal.datatype.value == datatype
    local = datatype[len(XSD) :]
    if local in _INTEGER_BOUNDS:
        if space != "number" or not isinstance(key, Fraction) or key.denominator != 1:
            return False
        low, high = _INTEGER_BOUNDS[local]
        return (low is None or key >= low) and (high is None or key <= high)
    if local in _STRING_TYPES:
        return space == "string" and isinstance(key, str) and _string_ok(key, local)
    if local == "decimal":
        return space == "number"
    if local == "dateTimeStamp":
        return space == "dateTime" and isinstance(key, tuple) and key[0] == "instant"
    return space == local


def _string_ok(text: str, local: str) -> bool:
    if local in _NAME_PATTERNS:
        return lexical_problem(text, XSD + "string") is None and bool(
            _NAME_PATTERNS[local].fullmatch(text)
        )
    return lexical_problem(text, XSD + local) is None


_NAME_START: Final = (
    "A-Z_a-z\u00c0-\u00d6\u00d8-\u00f6\u00f8-\u02ff\u0370-\u037d\u037f-\u1fff\u200c-\u200d"
    "\u2070-\u218f\u2c00-\u2fef\u3001-\ud7ff\uf900-\ufdcf\ufdf0-\ufffd\U00010000-\U000effff"
)
_NAME_CHAR: Final = _NAME_START + r"\-.0-9\u00b7\u0300-\u036f\u203f-\u2040"
_NAME_PATTERNS: Final = {
    "Name": re.compile(f"[:{_NAME_START}][:{_NAME_CHAR}]*"),
    "NCName": re.compile(f"[{_NAME_START}][{_NAME_CHAR}]*"),
    "NMTOKEN": re.compile(f"[:{_NAME_CHAR}]+"),
}


def _number(lexical: str) -> Value | None:
    try:
        return ("number", Fraction(Decimal(lexical)))
    except (InvalidOperation, ValueError):
        return None


def _floating(fmt: str, space: str) -> Callable[[str], Value | None]:
    def read(lexical: str) -> Value | None:
        number = float(lexical.replace("INF", "inf"))
        if math.isnan(number):
            return (space, "NaN")
        try:
            return (space, struct.pack(fmt, number))
        except OverflowError:  # past the largest single: it reads as an infinity
            return (space, struct.pack(fmt, math.copysign(math.inf, number)))

    return read


def _boolean(lexical: str) -> Value:
    return ("boolean", lexical in ("true", "1"))


def _hex(lexical: str) -> Value | None:
    try:
        return ("hexBinary", bytes.fromhex(lexical))
    except ValueError:
        return None


def _base64(lexical: str) -> Value | None:
    try:
        return ("base64Binary", base64.b64decode(lexical.replace(" ", ""), validate=True))
    except (binascii.Error, ValueError):
        return None


_DATE_TIME: Final = re.compile(
    r"(-?[0-9]{4,})-([0-9]{2})-([0-9]{2})T([0-9]{2}):([0-9]{2}):([0-9]{2}(?:\.[0-9]+)?)"
    r"(Z|[+-][0-9]{2}:[0-9]{2})?"
)


def _days_from_civil(year: int, month: int, day: int) -> int:
    """Days since 1970-01-01 in the proleptic Gregorian calendar (any year)."""
    year -= month <= 2
    era = year // 400
    yoe = year - era * 400
    doy = (153 * (month + (-3 if month > 2 else 9)) + 2) // 5 + day - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468


def _date_time(lexical: str) -> Value | None:
    m = _DATE_TIME.fullmatch(lexical)
    if m is None:
        return None
    year, month, day, hour, minute = (int(m.group(i)) for i in range(1, 6))
    seconds = Fraction(Decimal(m.group(6)))
    total = (
        Fraction(_days_from_civil(year, month, day) * 86400 + hour * 3600 + minute * 60) + seconds
    )
    zone = m.group(7)
    if zone is None:
        return ("dateTime", ("local", total))
    if zone != "Z":
        sign = -1 if zone[0] == "-" else 1
        total -= sign * (int(zone[1:3]) * 3600 + int(zone[4:6]) * 60)
    return ("dateTime", ("instant", total))


_READERS: Final[dict[str, Callable[[str], Value | None]]] = {
    **{name: _number for name in ("decimal", *_INTEGER_BOUNDS)},
    "float": _floating(">f", "float"),
    "double": _floating(">d", "double"),
    "boolean": _boolean,
    "hexBinary": _hex,
    "base64Binary": _base64,
    "anyURI": lambda lexical: ("anyURI", lexical),
    "dateTime": _date_time,
    "dateTimeStamp": _date_time,
}


# --- dt-not-type -------------------------------------------------------------------------------


def datatype_inconsistencies(
    facts: TripleIndex, tbox: CompiledTBox, among: Iterable[Triple] | None = None
) -> list[Inconsistency]:
    """The dt-not-type inconsistencies among the facts: all of them, or only those involving
    the given triples (a triple with a literal object, or a range axiom whose property's
    statements then clash). Pure: reads the facts and the T-box's closed range table."""
    found: dict[tuple[object, ...], Inconsistency] = {}
    if among is None:
        statements: Iterable[Triple] = (t for t in facts if isinstance(t[2], Literal))
    else:
        statements = _touched(facts, among)
    for t in statements:
        s, p, o = t
        if not isinstance(o, Literal):
            continue
        own = o.datatype.value
        if o.language is None and value_of(o) is None and own in RL_DATATYPES:
            problem = lexical_problem(o.value, own) or "its text is no value of its datatype"
            found.setdefault(
                (t,),
                Inconsistency(
                    "dt-not-type",
                    f"{_statement(t)}: {short_name(o)} is not a valid"
                    f" {short_name(o.datatype)} ({problem})",
                    (t,),
                ),
            )
            continue
        for c in tbox.ranges.get(p, ()):
            if isinstance(c, NamedNode) and c.value in RL_DATATYPES and not has_type(o, c.value):
                # one clash per subject, value and datatype: named by the most specific
                # property (the statement as made, not its prp-spo1 copies)
                key = (s, o, c)
                held = found.get(key)
                if held is not None and held.triples[0][1] not in tbox.superproperties.get(p, ()):
                    continue
                axiom: Triple = (p, V.range, c)
                found[key] = Inconsistency(
                    "dt-not-type",
                    f"{_statement(t)}: {short_name(o)} is not a value of {short_name(c)},"
                    f" the range of {short_name(p)}",
                    (t, axiom),
                )
    return list(found.values())


def _touched(facts: TripleIndex, among: Iterable[Triple]) -> Iterable[Triple]:
    """The statements a change may have made clash: its literal-object triples, and every
    statement of a property whose range it set."""
    for t in among:
        if t not in facts:
            continue
        s, p, o = t
        if isinstance(o, Literal):
            yield t
        elif p == V.range and isinstance(o, NamedNode) and o.value in RL_DATATYPES:
            # a sub-property's statements are the property's too (prp-spo1)
            for s2, o2 in list(facts.with_predicate(s)):
                if isinstance(o2, Literal):
                    yield (s2, s, o2)


def _statement(t: Triple) -> str:
    return " ".join(short_name(x) for x in t)


__all__ = [
    "RL_DATATYPES",
    "Value",
    "datatype_axioms",
    "datatype_inconsistencies",
    "has_type",
    "same_value",
    "value_of",
]
