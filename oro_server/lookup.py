"""Finding and describing resources: ORO's ``lookup``, labels, classes, instances, ``about``.

Every function here is pure and reads one model's facts through a :class:`FactView` that already
holds the closure (asserted and inferred facts together): ``W_BOX rdf:type Container`` is in the
view when ``W_BOX rdf:type Box`` and ``Box rdfs:subClassOf Container`` are, and so is every
transitive ``rdfs:subClassOf``. So nothing here walks a hierarchy; it only reads it.

Results are deterministic: lists of terms are sorted by :func:`term_key` (short name first).
A term that appears nowhere in the view raises :class:`UnknownTerm`.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from typing import Final

from pyoxigraph import BlankNode, Literal, NamedNode

from contracts.enums import LookupKind
from oro_server.exceptions import UnknownTerm
from oro_server.facts import FactView
from oro_server.namespaces import DEFAULT_PREFIXES, ORO, V, short_name
from oro_server.settings import CoreSettings
from oro_server.types import Term, Triple

#: Classes every individual (or class) belongs to, which say nothing about it.
UNINFORMATIVE_CLASSES: Final = frozenset({V.Thing, V.Resource, V.NamedIndividual})
#: The top and bottom of the class hierarchy, left out of super- and subclass listings.
_TOP_CLASSES: Final = frozenset({V.Thing, V.Resource})
_BOTTOM_CLASSES: Final = frozenset({V.Nothing})
_CLASS_TYPES: Final = frozenset({V.OwlClass, V.Class})
_PLAIN_PROPERTY_TYPES: Final = frozenset({V.Property, V.AnnotationProperty})
_TERM_RANK: Final = {NamedNode: 0, BlankNode: 1, Literal: 2}


# --- helpers shared with the other pure operations -------------------------------------------


def term_key(term: Term) -> tuple[int, str, str]:
    """A total, deterministic sort key for terms: named nodes, then blank nodes, then literals,
    each by short name (the full N-Triples form breaks ties)."""
    return (_TERM_RANK[type(term)], short_name(term), str(term))


def triple_key(triple: Triple) -> tuple[tuple[int, str, str], ...]:
    """A deterministic sort key for triples (subject, then predicate, then object)."""
    return tuple(term_key(t) for t in triple)


def is_known(facts: FactView, term: Term) -> bool:
    """Whether ``term`` appears in at least one fact, in any position."""
    return any(
        next(iter(match), None) is not None
        for match in (facts.match(s=term), facts.match(p=term), facts.match(o=term))
    )


def require_known(facts: FactView, term: Term) -> None:
    """Raise :class:`UnknownTerm` unless ``term`` appears in at least one fact."""
    if not is_known(facts, term):
        name = short_name(term)
        raise UnknownTerm(f"unknown term {name}: it appears nowhere in the model", term=name)


def is_strict_subclass(facts: FactView, sub: Term, sup: Term) -> bool:
    """``sub`` is below ``sup`` and not equivalent to it (the view is closed, so one look)."""
    return (
        sub != sup and (sub, V.subClassOf, sup) in facts and (sup, V.subClassOf, sub) not in facts
    )


def most_specific(facts: FactView, classes: Iterable[NamedNode]) -> list[NamedNode]:
    """The classes of ``classes`` that no other one of them is strictly below, sorted.

    Equivalent classes are both kept."""
    pool = set(classes)
    return sorted(
        (c for c in pool if not any(is_strict_subclass(facts, d, c) for d in pool)),
        key=term_key,
    )


def most_general(facts: FactView, classes: Iterable[NamedNode]) -> list[NamedNode]:
    """The classes of ``classes`` that are strictly below no other one of them, sorted."""
    pool = set(classes)
    return sorted(
        (c for c in pool if not any(is_strict_subclass(facts, c, d) for d in pool)),
        key=term_key,
    )


# --- lookup -----------------------------------------------------------------------------------


def lookup(facts: FactView, query: str, settings: CoreSettings) -> list[tuple[Term, LookupKind]]:
    """ORO's ``lookup``: the resources whose id or ``rdfs:label`` matches ``query``, with kinds.

    Exact matches win: first the resource whose id is ``query`` (``W_BOX``, ``rdf:type``,
    ``<http://...>``; case-sensitive), then every resource with a label equal to ``query``
    ignoring case (all of them, not capped). Only when there is no exact match are approximate
    ones returned, best first and at most ``settings.lookup_max_results``: first those whose
    id or a label contains ``query`` ignoring case, then those whose id or a label is at least
    ``settings.lookup_min_similarity`` similar to it (``difflib`` ratio, ignoring case); within
    each group by decreasing similarity, then by short name. Blank nodes and literals are never
    returned. An empty query matches nothing.
    """
    text = query.strip()
    if not text:
        return []
    exact = _exact_matches(facts, text)
    if exact:
        return [(term, lookup_kind(facts, term)) for term in exact]
    approximate = _approximate_matches(facts, text, settings)
    return [(term, lookup_kind(facts, term)) for term in approximate]


def lookup_kind(facts: FactView, term: Term) -> LookupKind:
    """What ``term`` names: a class, an object/datatype property, another property, an
    instance, or a literal."""
    if isinstance(term, Literal):
        return LookupKind.LITERAL
    types = {o for _, _, o in facts.match(s=term, p=V.type)}
    if (
        types & _CLASS_TYPES
        or _exists(facts.match(s=term, p=V.subClassOf))
        or _exists(facts.match(p=V.subClassOf, o=term))
        or _exists(facts.match(p=V.type, o=term))
    ):
        return LookupKind.CLASS
    if V.ObjectProperty in types:
        return LookupKind.OBJECT_PROPERTY
    if V.DatatypeProperty in types:
        return LookupKind.DATATYPE_PROPERTY
    if (
        types & _PLAIN_PROPERTY_TYPES
        or _exists(facts.match(p=term))
        or _exists(facts.match(s=term, p=V.subPropertyOf))
    ):
        return LookupKind.PROPERTY
    return LookupKind.INSTANCE


def _exact_matches(facts: FactView, text: str) -> list[Term]:
    found: list[Term] = []
    by_id = _resolve_id(text)
    if by_id is not None and is_known(facts, by_id):
        found.append(by_id)
    wanted = text.casefold()
    by_label = {
        s
        for s, _, o in facts.match(p=V.label)
        if isinstance(s, NamedNode) and isinstance(o, Literal) and o.value.casefold() == wanted
    }
    found.extend(sorted(by_label - set(found), key=term_key))
    return found


def _resolve_id(text: str) -> NamedNode | None:
    """The resource ``text`` names as an id: ``<iri>``, ``prefix:local`` or a default-namespace
    local name; ``None`` when it cannot be an IRI (it has a space, say)."""
    try:
        if text.startswith("<") and text.endswith(">"):
            return NamedNode(text[1:-1])
        prefix, colon, local = text.partition(":")
        if colon and prefix in DEFAULT_PREFIXES:
            return NamedNode(DEFAULT_PREFIXES[prefix] + local)
        if colon:
            return None
        return NamedNode(ORO + text)
    except ValueError:
        return None


def _approximate_matches(facts: FactView, text: str, settings: CoreSettings) -> list[Term]:
    names: dict[NamedNode, set[str]] = {}
    for s, p, o in facts.match():
        for term in (s, p, o):
            if isinstance(term, NamedNode) and term not in names:
                names[term] = {short_name(term).casefold()}
        if p == V.label and isinstance(s, NamedNode) and isinstance(o, Literal):
            names[s].add(o.value.casefold())

    wanted = text.casefold()
    matcher = difflib.SequenceMatcher(autojunk=False)
    matcher.set_seq2(wanted)
    threshold = settings.lookup_min_similarity
    scored: list[tuple[int, float, tuple[int, str, str], NamedNode]] = []
    for term, strings in names.items():
        contains = any(wanted in s for s in strings)
        best = 0.0
        for candidate in strings:
            matcher.set_seq1(candidate)
            if not contains and (
                matcher.real_quick_ratio() < threshold or matcher.quick_ratio() < threshold
            ):
                continue
            best = max(best, matcher.ratio())
        if contains or best >= threshold:
            scored.append((0 if contains else 1, -best, term_key(term), term))
    scored.sort(key=lambda entry: entry[:3])
    return [term for *_, term in scored[: max(settings.lookup_max_results, 0)]]


def _exists(triples: Iterable[Triple]) -> bool:
    return next(iter(triples), None) is not None


# --- describing a resource --------------------------------------------------------------------


def label(facts: FactView, term: Term, lang: str = "en") -> str:
    """How to call ``term`` in language ``lang``.

    An ``rdfs:label`` tagged ``lang`` (ignoring case), else one tagged with a sub-tag of it
    (``en-GB`` for ``en``), else a label with no language tag, else any label; else the term's
    short name (``W_BOX``). A literal is called by its lexical value. Among several labels of the
    same rank the alphabetically first is taken, so the answer is stable.
    """
    require_known(facts, term)
    if isinstance(term, Literal):
        return term.value
    labels = [o for _, _, o in facts.match(s=term, p=V.label) if isinstance(o, Literal)]
    if not labels:
        return short_name(term)
    wanted = lang.lower()

    def rank(literal: Literal) -> tuple[int, str, str]:
        tag = (literal.language or "").lower()
        if wanted and tag == wanted:
            order = 0
        elif wanted and tag.startswith(wanted + "-"):
            order = 1
        elif not tag:
            order = 2
        else:
            order = 3
        return (order, literal.value, tag)

    return min(labels, key=rank).value


def classes_of(facts: FactView, term: Term, *, direct: bool = False) -> list[NamedNode]:
    """The named classes ``term`` is an instance of, sorted by short name.

    ``owl:Thing``, ``rdfs:Resource`` and ``owl:NamedIndividual`` are left out. With ``direct``,
    only the most specific ones: those no other class of ``term`` is strictly below (equivalent
    classes are both kept).
    """
    require_known(facts, term)
    classes = {
        o
        for _, _, o in facts.match(s=term, p=V.type)
        if isinstance(o, NamedNode) and o not in UNINFORMATIVE_CLASSES
    }
    if direct:
        return most_specific(facts, classes)
    return sorted(classes, key=term_key)


def instances_of(facts: FactView, cls: Term, *, direct: bool = False) -> list[Term]:
    """The instances of ``cls``, sorted. With ``direct``, only those that are instances of no
    class strictly below ``cls``."""
    require_known(facts, cls)
    instances = {s for s, _, _ in facts.match(p=V.type, o=cls)}
    if direct:
        instances = {
            x
            for x in instances
            if not any(is_strict_subclass(facts, c, cls) for _, _, c in facts.match(s=x, p=V.type))
        }
    return sorted(instances, key=term_key)


def superclasses_of(facts: FactView, cls: Term, *, direct: bool = False) -> list[NamedNode]:
    """The named classes above ``cls``, sorted; never ``cls`` itself, ``owl:Thing`` nor
    ``rdfs:Resource``.

    Classes equivalent to ``cls`` are listed (each is a superclass of the other) but are not
    direct superclasses: with ``direct``, only the most specific classes strictly above ``cls``
    (equivalent ones among them both kept).
    """
    require_known(facts, cls)
    supers = {
        o
        for _, _, o in facts.match(s=cls, p=V.subClassOf)
        if isinstance(o, NamedNode) and o != cls and o not in _TOP_CLASSES
    }
    if direct:
        return most_specific(facts, (c for c in supers if (c, V.subClassOf, cls) not in facts))
    return sorted(supers, key=term_key)


def subclasses_of(facts: FactView, cls: Term, *, direct: bool = False) -> list[NamedNode]:
    """The named classes below ``cls``, sorted; never ``cls`` itself nor ``owl:Nothing``.

    Classes equivalent to ``cls`` are listed but are not direct subclasses: with ``direct``,
    only the most general classes strictly below ``cls``.
    """
    require_known(facts, cls)
    subs = {
        s
        for s, _, _ in facts.match(p=V.subClassOf, o=cls)
        if isinstance(s, NamedNode) and s != cls and s not in _BOTTOM_CLASSES
    }
    if direct:
        return most_general(facts, (c for c in subs if (cls, V.subClassOf, c) not in facts))
    return sorted(subs, key=term_key)


def about(facts: FactView, term: Term) -> list[Triple]:
    """Every fact in which ``term`` is the subject, the predicate or the object, sorted."""
    require_known(facts, term)
    found = set(facts.match(s=term)) | set(facts.match(p=term)) | set(facts.match(o=term))
    return sorted(found, key=triple_key)


__all__ = [
    "UNINFORMATIVE_CLASSES",
    "about",
    "classes_of",
    "instances_of",
    "is_known",
    "is_strict_subclass",
    "label",
    "lookup",
    "lookup_kind",
    "most_general",
    "most_specific",
    "require_known",
    "subclasses_of",
    "superclasses_of",
    "term_key",
    "triple_key",
]
