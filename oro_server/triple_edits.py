"""Edits given as triples of terms: statements that arrive as values, not as text.

A :class:`TripleEdit` is one model's change, each statement a ``(subject, predicate, object)``
of term texts in ORO's syntax (``("W_BOX", "isOn", "TABLE")``, ``("W_BOX", "hasKnownLocation",
"false")``): what the geometry worker computes (its :data:`~contracts.facts.Fact` tuples are
such triples), handed to :meth:`~oro_server.kb.KnowledgeBase.revise_each` without being written
as statements and read again. Statements that are text (what a scene tells about its things)
come beside them, read by the grammar.

:func:`triples_of` turns the triples into the store's terms. A term that is a plain bare name
(``W_BOX``, ``isOn``: letters, digits, ``_``, ``-`` and inner ``.``, not starting like a number,
not ``a``, ``true`` or ``false``) is the named node of the default namespace, directly. A triple
with any other term (a literal, a prefixed name, an IRI, anything malformed) is read by the
grammar as the statement the three terms make: what the grammar refuses in a statement is
refused here the same way, its error naming the field and the index. Unknown ids are fine, as
in any statement. The triples read are remembered (a scene's facts come again every frame):
read again, a triple is one dictionary lookup.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

from oro_server.exceptions import InvalidArgument, InvalidStatement, ParseError
from oro_server.grammar import parse_statement
from oro_server.namespaces import DEFAULT_PREFIXES
from oro_server.types import NamedNode, Triple

__all__ = ["TermTriple", "TripleEdit", "triples_of"]

#: a statement as three term texts: subject, predicate, object
TermTriple = tuple[str, str, str]

#: a bare name, as the grammar reads one (its local-name rule, the whole term)
_BARE: Final = re.compile(r"\w(?:[\w.-]*[\w-])?")
#: what the grammar reads as something else than a bare name, or tries to read as a number
_NOT_PLAIN: Final = frozenset({"a", "true", "false"})
_NUMBER_START: Final = frozenset("0123456789+-.")
_DEFAULT_NAMESPACE: Final = DEFAULT_PREFIXES.get("")
#: how many plain triples are remembered, and up to which length as a statement
_TRIPLES_KEPT: Final = 65536
_KEPT_CHARS: Final = 200


@dataclass(frozen=True, slots=True)
class TripleEdit:
    """What to do to one model: triples to add and to remove (ground: no wildcards), and
    statements as text to add and to remove (read by the grammar, as an
    :class:`~oro_server.types.Edit`'s)."""

    add: Sequence[TermTriple] = ()
    remove: Sequence[TermTriple] = ()
    add_statements: Sequence[str] = ()
    remove_statements: Sequence[str] = ()


#: the store's triples of the triples read so far (the facts of a scene come again every
#: frame): only triples at most :data:`_KEPT_CHARS` long as a statement, forgotten all at once
#: past :data:`_TRIPLES_KEPT`
_KEPT: dict[TermTriple, Triple] = {}


def triples_of(field: str, triples: Sequence[TermTriple], max_chars: int) -> list[Triple]:
    """The store's triples of ``triples``, all or none (see the module docstring).

    :raises InvalidArgument: ``triples`` is not a sequence of three strings each
    :raises ParseError: a triple the grammar cannot read (``detail``: ``field``, ``index``)
    :raises InvalidStatement: one it reads but that cannot be stored, or is too long
    """
    if isinstance(triples, str | bytes):
        raise InvalidArgument(f"{field} must be a list of triples, not one string", field=field)
    kept = _KEPT if max_chars >= _KEPT_CHARS else {}
    out: list[Triple] = []
    append = out.append
    for index, triple in enumerate(triples):
        try:
            stored = kept.get(triple)
        except TypeError:  # unhashable: no triple of strings
            stored = None
        append(stored if stored is not None else _triple(field, index, triple, max_chars))
    return out


def _triple(field: str, index: int, triple: object, max_chars: int) -> Triple:
    """One triple, checked and read (and kept, if short)."""
    if not (isinstance(triple, tuple) and len(triple) == 3):
        raise InvalidArgument(
            f"{field}[{index}] must be a (subject, predicate, object) triple",
            field=field,
            index=index,
        )
    s, p, o = triple
    if not (isinstance(s, str) and isinstance(p, str) and isinstance(o, str)):
        raise InvalidArgument(
            f"{field}[{index}]: each term must be a string", field=field, index=index
        )
    length = len(s) + len(p) + len(o) + 2
    subject, predicate, obj = _plain(s), _plain(p), _plain(o)
    if subject is None or predicate is None or obj is None or length > max_chars:
        stored = _read(field, index, f"{s} {p} {o}", max_chars)
    else:
        stored = (subject, predicate, obj)
    if length <= _KEPT_CHARS and max_chars >= _KEPT_CHARS:
        if len(_KEPT) >= _TRIPLES_KEPT:
            _KEPT.clear()
        _KEPT[(s, p, o)] = stored
    return stored


def _plain(text: str) -> NamedNode | None:
    """The named node of a plain bare name; ``None`` for any other term text."""
    if (
        _DEFAULT_NAMESPACE is None
        or not text
        or text[0] in _NUMBER_START
        or text in _NOT_PLAIN
        or _BARE.fullmatch(text) is None
    ):
        return None
    return NamedNode(_DEFAULT_NAMESPACE + text)


def _read(field: str, index: int, text: str, max_chars: int) -> Triple:
    """The statement read by the grammar, its error naming ``field`` and ``index``."""
    try:
        return parse_statement(text, max_chars=max_chars)
    except (ParseError, InvalidStatement, InvalidArgument) as error:
        error.detail = {**error.detail, "index": index, "field": field}
        raise
