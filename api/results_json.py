"""A find's answer over REST, ``{"results": [...]}``, as JSON bytes built from memoised rows.

A find's rows come back find after find with the same terms (a client polling a query, a
result growing by a row per write), so each row's text is remembered: a one-variable row by its
term, any other row put together from its terms' remembered texts. The bytes are those
``pydantic_core.to_json`` gives for ``{"results": [terms.binding(row), ...]}`` (compact, UTF-8,
a non-finite float as a string), byte for byte: ``POST /models/{model}/find``'s answer, and each
find's in ``POST /finds``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from operator import itemgetter
from typing import Final, cast

import pydantic_core

from api import terms
from oro_server.types import Term

#: how many texts each memo keeps before it starts again
KEPT: Final = 1 << 16
_VALUES: dict[Term, str] = {}
#: variable -> (term -> the text of the row ``{variable: term}``)
_ONE_COLUMN: dict[str, dict[Term, str]] = {}
_KEYS: dict[str, str] = {}


def _json(value: object) -> str:
    return pydantic_core.to_json(value, inf_nan_mode="strings").decode()


def value_json(term: Term) -> str:
    """The JSON text of ``term``'s wire value (:func:`api.terms.value`), memoised."""
    found = _VALUES.get(term)
    if found is None:
        if len(_VALUES) >= KEPT:
            _VALUES.clear()
        found = _VALUES[term] = _json(terms.value(term))
    return found


def _key(name: str) -> str:
    found = _KEYS.get(name)
    if found is None:
        if len(_KEYS) >= KEPT:
            _KEYS.clear()
        found = _KEYS[name] = _json(name) + ":"
    return found


def _row(row: Mapping[str, Term]) -> str:
    return "{" + ",".join(_key(name) + value_json(term) for name, term in row.items()) + "}"


def _one_column(name: str) -> dict[Term, str]:
    texts = _ONE_COLUMN.get(name)
    if texts is None:
        if len(_ONE_COLUMN) >= KEPT:
            _ONE_COLUMN.clear()
        texts = _ONE_COLUMN[name] = {}
    return texts


def results_json(rows: Sequence[Mapping[str, Term]]) -> bytes:
    """``{"results": [row, ...]}`` as JSON bytes, each row an object variable -> value."""
    texts = _column_texts(rows)
    if texts is None:
        texts = _texts(rows)
    return ('{"results":[' + ",".join(texts) + "]}").encode()


def _column_texts(rows: Sequence[Mapping[str, Term]]) -> list[str] | None:
    """Each row's text when every row binds the one variable the first binds (a find of one
    variable), looked up in that variable's memo in one pass; ``None`` for any other rows."""
    if not rows or len(rows[0]) != 1:
        return None
    (name,) = rows[0]
    try:
        column = list(map(itemgetter(name), rows))
    except KeyError:
        return None
    if max(map(len, rows)) != 1:
        return None
    memo = _one_column(name)
    texts = list(map(memo.get, column))
    if None in texts:
        key = _key(name)
        for i, text in enumerate(texts):
            if text is None:
                term = column[i]
                if len(memo) >= KEPT:
                    memo.clear()
                texts[i] = memo[term] = "{" + key + value_json(term) + "}"
    return cast(list[str], texts)


def _texts(rows: Sequence[Mapping[str, Term]]) -> list[str]:
    parts: list[str] = []
    append = parts.append
    texts: dict[Term, str] = {}
    column: str | None = None
    for row in rows:
        if len(row) != 1:
            append(_row(row))
            continue
        ((name, term),) = row.items()
        if name != column:
            column, texts = name, _one_column(name)
        text = texts.get(term)
        if text is None:
            if len(texts) >= KEPT:
                texts.clear()
            text = texts[term] = "{" + _key(name) + value_json(term) + "}"
        append(text)
    return parts
