"""Typed access to a JSON answer, shared by the clients (:mod:`clients._protocol`,
:mod:`clients.worker`).

Each reader takes the value and ``where`` it is in the answer (``"GET /health.models"``,
``"events socket.bindings[0]"``) and returns it typed, or raises a
:class:`~clients.errors.ProtocolError` naming that place: ``unexpected answer (where): problem``.
The ``key_*`` readers take an object and a key instead, and name the key in the problem
(``'time': expected a number, got 'soon'``).

Nothing here does I/O.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from itertools import chain
from typing import TypeVar, cast

import httpx

from clients.errors import ProtocolError
from clients.types import Binding, Value

T = TypeVar("T")
E = TypeVar("E", bound=enum.Enum)

__all__ = [
    "bad",
    "binding",
    "bindings",
    "boolean",
    "get",
    "integer",
    "items",
    "json_body",
    "json_object",
    "key_number",
    "key_of",
    "key_opt_number",
    "key_strings",
    "member",
    "number",
    "obj",
    "opt_number",
    "opt_string",
    "per_resource",
    "string",
    "strings",
    "term",
    "terms",
]


def bad(where: str, problem: str) -> ProtocolError:
    """The error for an answer that is wrong at ``where``."""
    return ProtocolError("protocol", f"unexpected answer ({where}): {problem}", {"where": where})


# -- the body ----------------------------------------------------------------------------------


def json_object(response: httpx.Response, where: str) -> dict[str, object]:
    """The answer's body, a JSON object."""
    try:
        doc = response.json()
    except ValueError:
        raise bad(where, f"not JSON: {response.text[:200]!r}") from None
    return obj(doc, where)


def json_body(
    parse: Callable[[dict[str, object], str], T], where: str
) -> Callable[[httpx.Response], T]:
    """A reader of an answer whose body is a JSON object, read by ``parse``."""

    def read(response: httpx.Response) -> T:
        return parse(json_object(response, where), where)

    return read


# -- values ------------------------------------------------------------------------------------


def obj(value: object, where: str) -> dict[str, object]:
    if not isinstance(value, dict):
        raise bad(where, f"expected an object, got {value!r:.200}")
    return value


def get(doc: Mapping[str, object], key: str, where: str) -> object:
    """``doc[key]``, which must be there."""
    if key not in doc:
        raise bad(where, f"no {key!r} in {dict(doc)!r:.200}")
    return doc[key]


def string(value: object, where: str) -> str:
    if not isinstance(value, str):
        raise bad(where, f"expected a string, got {value!r:.200}")
    return value


def opt_string(value: object, where: str) -> str | None:
    return None if value is None else string(value, where)


def integer(value: object, where: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise bad(where, f"expected an integer, got {value!r:.200}")
    return value


def number(value: object, where: str) -> float:
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise bad(where, f"expected a number, got {value!r:.200}")
    return float(value)


def opt_number(value: object, where: str) -> float | None:
    return None if value is None else number(value, where)


def boolean(value: object, where: str) -> bool:
    if not isinstance(value, bool):
        raise bad(where, f"expected true or false, got {value!r:.200}")
    return value


def term(value: object, where: str) -> Value:
    """A term: a string, a number or a boolean."""
    if not isinstance(value, str | int | float | bool):
        raise bad(where, f"expected a term (string, number or boolean), got {value!r:.200}")
    return value


def items(value: object, where: str) -> list[object]:
    """A list (of anything)."""
    if not isinstance(value, list):
        raise bad(where, f"expected a list, got {value!r:.200}")
    return value


def strings(value: object, where: str) -> tuple[str, ...]:
    return tuple(string(v, f"{where}[{i}]") for i, v in enumerate(items(value, where)))


def terms(value: object, where: str) -> tuple[Value, ...]:
    return tuple(term(v, f"{where}[{i}]") for i, v in enumerate(items(value, where)))


def binding(value: object, where: str) -> Binding:
    """One result of a query: variable -> term."""
    return {name: term(v, f"{where}.{name}") for name, v in obj(value, where).items()}


#: the types a term's JSON value reads as (``json`` gives these exact types)
_TERM_TYPES = frozenset({str, int, float, bool})


def bindings(value: object, where: str) -> list[Binding]:
    """Results of a query: a list of objects variable -> term. When every one is (the answer
    as the server writes it), the answer's own objects, checked in one pass over the values
    (a find's hundreds of rows); otherwise read one by one, the first wrong one named."""
    rows = items(value, where)
    if set(map(type, rows)) <= {dict}:
        values = chain.from_iterable(map(dict.values, cast(list[dict[str, object]], rows)))
        if set(map(type, values)) <= _TERM_TYPES:
            return cast(list[Binding], rows)
    return [binding(v, f"{where}[{i}]") for i, v in enumerate(rows)]


def per_resource(value: object, where: str) -> dict[str, tuple[Value, ...]]:
    """Resource -> its terms."""
    return {name: terms(v, f"{where}.{name}") for name, v in obj(value, where).items()}


def member(cls: type[E], value: object, where: str) -> E:
    """The member of the string enum ``cls`` whose value ``value`` is."""
    text = string(value, where)
    try:
        return cls(text)
    except ValueError:
        raise bad(where, f"unknown value {text!r}") from None


# -- keys of an object (the problem names the key) ---------------------------------------------


def key_of(doc: Mapping[str, object], key: str, kind: type[T], where: str) -> T:
    """``doc[key]``, an instance of ``kind`` (a boolean is not an ``int`` here)."""
    value = doc.get(key)
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise bad(where, f"{key!r}: expected {kind.__name__}, got {value!r:.200}")
    return value


def key_number(doc: Mapping[str, object], key: str, where: str) -> float:
    value = doc.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise bad(where, f"{key!r}: expected a number, got {value!r:.200}")
    return float(value)


def key_opt_number(doc: Mapping[str, object], key: str, where: str) -> float | None:
    """A number, or ``null`` (the key must be there)."""
    if key in doc and doc[key] is None:
        return None
    return key_number(doc, key, where)


def key_strings(doc: Mapping[str, object], key: str, where: str) -> tuple[str, ...]:
    values = key_of(doc, key, list, where)
    if not all(isinstance(item, str) for item in values):
        raise bad(where, f"{key!r}: expected strings, got {values!r:.200}")
    return tuple(values)
