"""Terms and find rows as KnowledgeCore's clients read them.

A resource in the default namespace is its bare name (``myself``), one in a known prefix a CURIE
(``owl:Thing``), another a full ``<iri>``; a literal is its JSON value (strings lose their quotes
and language tag, numbers and booleans are JSON numbers and booleans, a date its ISO text).

A find row is keyed by variable name without the ``?``. Variables starting ``?__`` are
anonymous (pykb writes a ``*`` so): when every selected variable is anonymous the keys are
``var1``, ``var2``, ... in order; otherwise the anonymous ones are left out. A row holding a
blank node is left out, as KnowledgeCore leaves them out.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from oro_server.namespaces import python_value, short_name
from oro_server.types import BlankNode, Term, Triple

JSONValue = str | int | float | bool
Row = dict[str, JSONValue]

#: how an anonymous variable's name starts (without the ``?``)
ANONYMOUS_PREFIX = "__"


@functools.lru_cache(maxsize=1 << 16)
def value(term: Term) -> JSONValue:
    """A term's JSON value (memoised: a find's rows repeat their terms)."""
    return python_value(term)


#: a scalar as JSON, as the replies write it (:mod:`api.oro_socket.framing`)
_JSON = json.JSONEncoder(ensure_ascii=False, allow_nan=False)


@functools.lru_cache(maxsize=1 << 16)
def value_json(term: Term) -> str:
    """A term's JSON value as JSON text (memoised)."""
    return _JSON.encode(value(term))


def name(term: Term) -> str:
    return short_name(term)


def triple(statement: Triple) -> list[JSONValue]:
    s, p, o = statement
    return [name(s), name(p), value(o)]


def triples(statements: Iterable[Triple]) -> list[list[JSONValue]]:
    return [triple(t) for t in statements if not isinstance(t[0], BlankNode)]


@dataclass(frozen=True, slots=True)
class Projection:
    """Which variables a find (or an event) reports, and under which keys."""

    #: (variable name without ``?``, the key it is reported under)
    columns: tuple[tuple[str, str], ...]

    @property
    def variables(self) -> list[str]:
        return [variable for variable, _ in self.columns]

    def row(self, binding: Mapping[str, Term]) -> Row | None:
        """The row for one solution; ``None`` when it binds a blank node (left out)."""
        row: Row = {}
        for variable, key in self.columns:
            term = binding.get(variable)
            if term is None:
                continue
            if isinstance(term, BlankNode):
                return None
            row[key] = value(term)
        return row

    def rows(self, bindings: Iterable[Mapping[str, Term]]) -> list[Row]:
        if len(self.columns) != 1:
            return [row for b in bindings if (row := self.row(b)) is not None]
        # one column (the common find): the same rows as :meth:`row` gives, in one pass
        ((variable, key),) = self.columns
        found: list[Row] = []
        for binding in bindings:
            term = binding.get(variable)
            if term is None:
                found.append({})
            elif not isinstance(term, BlankNode):
                found.append({key: value(term)})
        return found


#: how many one-column rows' texts :func:`rows_json` remembers per key, and how many keys, before
#: it starts again (a key is a variable a client named: any number of them may come)
_ROW_TEXTS_KEPT = 1 << 16
#: the key -> (the term -> the text of the row ``{key: term}``)
_ROW_TEXTS: dict[str, dict[Term, str]] = {}


def rows_json(shape: Projection, bindings: Iterable[Mapping[str, Term]]) -> str | None:
    """The JSON text of ``shape.rows(bindings)``, as a reply writes it, built at once from each
    row's memoised text (a one-column find, the common one: the same terms come back find
    after find, so a row costs a lookup); ``None`` for several columns."""
    if len(shape.columns) != 1:
        return None
    ((variable, key),) = shape.columns
    texts = _ROW_TEXTS.get(key)
    if texts is None or len(texts) >= _ROW_TEXTS_KEPT:
        if texts is None and len(_ROW_TEXTS) >= _ROW_TEXTS_KEPT:
            _ROW_TEXTS.clear()
        texts = _ROW_TEXTS[key] = {}
    known = texts.get
    parts: list[str] = []
    append = parts.append
    for binding in bindings:
        term = binding.get(variable)
        text = known(term)  # type: ignore[arg-type]  # None (unbound) is never a key
        if text is None:
            if term is None:
                text = "{}"
            elif isinstance(term, BlankNode):
                continue  # left out, as KnowledgeCore leaves them out
            else:
                text = texts[term] = "{" + _JSON.encode(key) + ": " + value_json(term) + "}"
        append(text)
    return "[" + ", ".join(parts) + "]"


def projection(selected: Sequence[str]) -> Projection:
    """The projection of the selected variables (names without ``?``), KnowledgeCore's way."""
    anonymous = [v.startswith(ANONYMOUS_PREFIX) for v in selected]
    if selected and all(anonymous):
        return Projection(tuple((v, f"var{i}") for i, v in enumerate(selected, start=1)))
    named = (v for v, anon in zip(selected, anonymous, strict=True) if not anon)
    return Projection(tuple((v, v) for v in named))
