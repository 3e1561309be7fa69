"""The wire protocol as pure functions, shared by the sync and the async clients.

Each operation is a function returning a :class:`Call`: the HTTP method, path, query parameters
and body, and the function that parses the answer into a typed result. The clients only send
it (``httpx.Client`` or ``httpx.AsyncClient``) and hand the response to :func:`finish`. The
events socket's messages are built and parsed here too.

Nothing here does I/O, so all of it is unit-tested without a server.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar
from urllib.parse import quote

import httpx

from clients.errors import OroClientError, ProtocolError, Timeout, TransportError, error_for
from clients.types import (
    JSON,
    Binding,
    Change,
    ChangeKind,
    Consistency,
    Difference,
    Discrimination,
    Event,
    Health,
    HistoryEntry,
    Inconsistency,
    LookupKind,
    LookupResult,
    Memory,
    Revision,
    Similarity,
    Trigger,
    Value,
)

T = TypeVar("T")

#: The default server address (``oro serve``).
DEFAULT_URL = "http://127.0.0.1:6970"
#: The robot's own model.
MYSELF = "myself"
#: Every model, for writes.
ALL = "all"

#: Statements or patterns: one string, or several.
Statements = str | Iterable[str]
#: A model target: one id, or several (joined by commas on the wire, for writes).
Models = str | Sequence[str]


@dataclass(frozen=True, slots=True)
class Call(Generic[T]):
    """One request, and how to read its answer."""

    method: str
    path: str
    parse: Callable[[httpx.Response], T]
    params: Mapping[str, str] = field(default_factory=dict)
    #: a JSON object body, or ``None`` for none
    json: Mapping[str, Any] | None = None
    #: a raw body (SPARQL), sent instead of ``json``
    content: bytes | None = None
    headers: Mapping[str, str] = field(default_factory=dict)


def finish(call: Call[T], response: httpx.Response) -> T:
    """The typed result of a call, or the client exception for its error answer."""
    if not response.is_success:
        raise error_from_response(response)
    return call.parse(response)


def error_from_response(response: httpx.Response) -> OroClientError:
    """The client exception for a non-2xx answer (the server's kind, message and detail)."""
    return error_from_payload(response.status_code, response.content, response.reason_phrase)


def error_from_payload(status: int, content: bytes, reason: str = "") -> OroClientError:
    """The client exception for an error status and its body (``{"error", "message",
    "detail"}``, or anything else: then its text is the message)."""
    try:
        doc = json.loads(content)
    except ValueError:
        doc = None
    if isinstance(doc, dict) and isinstance(doc.get("error"), str):
        message = doc.get("message")
        return error_for(
            doc["error"],
            message if isinstance(message, str) else f"HTTP {status}",
            doc.get("detail"),
            status,
        )
    text = content.decode("utf-8", "replace").strip()
    message = f"HTTP {status} {reason}".rstrip() + (f": {text[:200]}" if text else "")
    return error_for("http", message, {"body": text[:1000]}, status)


def transport_error(error: Exception, url: str, timeout: float | None) -> OroClientError:
    """The client exception for a request that got no answer (httpx's or the socket's)."""
    if isinstance(error, httpx.TimeoutException | TimeoutError):
        return Timeout(
            "client_timeout",
            f"no answer from {url} within {timeout} s ({type(error).__name__})",
            {"url": url, "timeout_s": timeout},
        )
    return TransportError(
        "transport", f"cannot reach {url}: {error or type(error).__name__}", {"url": url}
    )


# -- arguments ---------------------------------------------------------------------------------


def statements(value: Statements, what: str = "statements") -> list[str]:
    """One statement or several, as a list (a lone string is one statement, not characters)."""
    if isinstance(value, str):
        return [value]
    items = list(value)
    for item in items:
        if not isinstance(item, str):
            raise TypeError(f"{what} must be strings, not {type(item).__name__}: {item!r}")
    return items


def model_id(models: Models) -> str:
    """A model target on the wire: ``"PATRICK"``, or ``"myself,PATRICK"`` for several."""
    names = [models] if isinstance(models, str) else list(models)
    if not names or not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"a model target is one or more non-empty ids, not {models!r}")
    return ",".join(names)


def model_list(target: str) -> list[str]:
    """The ids in a model target (``"myself,PATRICK"`` -> ``["myself", "PATRICK"]``)."""
    return target.split(",")


def segment(text: str) -> str:
    """A path segment, percent-encoded (terms may hold ``:``, ``"``, ``<``, ``/``, spaces)."""
    return quote(text, safe="")


def _model_path(model: str, *rest: str) -> str:
    return "/".join(["/models", quote(model, safe=","), *rest])


def _flag(value: bool) -> str:
    return "true" if value else "false"


def _enum_value(value: str | None) -> str | None:
    return None if value is None else str(value)


def auth_headers(token: str | None) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"} if token else {}


# -- parsing helpers ---------------------------------------------------------------------------


def _bad(where: str, problem: str) -> ProtocolError:
    return ProtocolError("protocol", f"unexpected answer ({where}): {problem}", {"where": where})


def _json_body(
    parse: Callable[[dict[str, object], str], T], where: str
) -> Callable[[httpx.Response], T]:
    def read(response: httpx.Response) -> T:
        try:
            doc = response.json()
        except ValueError:
            raise _bad(where, f"not JSON: {response.text[:200]!r}") from None
        return parse(_obj(doc, where), where)

    return read


def _obj(value: object, where: str) -> dict[str, object]:
    if not isinstance(value, dict):
        raise _bad(where, f"expected an object, got {value!r:.200}")
    return value


def _get(doc: Mapping[str, object], key: str, where: str) -> object:
    if key not in doc:
        raise _bad(where, f"no {key!r} in {dict(doc)!r:.200}")
    return doc[key]


def _str(value: object, where: str) -> str:
    if not isinstance(value, str):
        raise _bad(where, f"expected a string, got {value!r:.200}")
    return value


def _opt_str(value: object, where: str) -> str | None:
    return None if value is None else _str(value, where)


def _int(value: object, where: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise _bad(where, f"expected an integer, got {value!r:.200}")
    return value


def _float(value: object, where: str) -> float:
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise _bad(where, f"expected a number, got {value!r:.200}")
    return float(value)


def _opt_float(value: object, where: str) -> float | None:
    return None if value is None else _float(value, where)


def _bool(value: object, where: str) -> bool:
    if not isinstance(value, bool):
        raise _bad(where, f"expected true or false, got {value!r:.200}")
    return value


def _value(value: object, where: str) -> Value:
    if not isinstance(value, str | int | float | bool):
        raise _bad(where, f"expected a term (string, number or boolean), got {value!r:.200}")
    return value


def _list(value: object, where: str) -> list[object]:
    if not isinstance(value, list):
        raise _bad(where, f"expected a list, got {value!r:.200}")
    return value


def _strs(value: object, where: str) -> tuple[str, ...]:
    return tuple(_str(v, f"{where}[{i}]") for i, v in enumerate(_list(value, where)))


def _values(value: object, where: str) -> tuple[Value, ...]:
    return tuple(_value(v, f"{where}[{i}]") for i, v in enumerate(_list(value, where)))


def _binding(value: object, where: str) -> Binding:
    return {name: _value(v, f"{where}.{name}") for name, v in _obj(value, where).items()}


def _bindings(value: object, where: str) -> list[Binding]:
    return [_binding(v, f"{where}[{i}]") for i, v in enumerate(_list(value, where))]


def _per_resource(value: object, where: str) -> dict[str, tuple[Value, ...]]:
    return {name: _values(v, f"{where}.{name}") for name, v in _obj(value, where).items()}


def _enum(cls: type[T], value: object, where: str) -> T:
    text = _str(value, where)
    try:
        return cls(text)  # type: ignore[call-arg]
    except ValueError:
        raise _bad(where, f"unknown value {text!r}") from None


# -- results -----------------------------------------------------------------------------------


def _parse_revision(doc: dict[str, object], where: str) -> Revision:
    changes: dict[str, Change] = {}
    for model, raw in _obj(doc.get("changes", {}), f"{where}.changes").items():
        here = f"{where}.changes.{model}"
        change = _obj(raw, here)
        changes[model] = Change(
            model=model,
            added=_strs(change.get("added", []), f"{here}.added"),
            removed=_strs(change.get("removed", []), f"{here}.removed"),
            inferred_added=_strs(change.get("inferred_added", []), f"{here}.inferred_added"),
            inferred_removed=_strs(change.get("inferred_removed", []), f"{here}.inferred_removed"),
        )
    return Revision(
        number=_int(_get(doc, "revision", where), f"{where}.revision"),
        changes=changes,
        created_models=_strs(doc.get("created_models", []), f"{where}.created_models"),
    )


def _key(key: str, parse: Callable[[object, str], T]) -> Callable[[dict[str, object], str], T]:
    """A parser for an answer whose result is one key of the object."""

    def read(doc: dict[str, object], where: str) -> T:
        return parse(_get(doc, key, where), f"{where}.{key}")

    return read


def _as_list(parse: Callable[[object, str], tuple[T, ...]]) -> Callable[[object, str], list[T]]:
    def read(value: object, where: str) -> list[T]:
        return list(parse(value, where))

    return read


def _lookup_results(value: object, where: str) -> list[LookupResult]:
    results = []
    for i, raw in enumerate(_list(value, where)):
        here = f"{where}[{i}]"
        item = _obj(raw, here)
        results.append(
            LookupResult(
                id=_value(_get(item, "id", here), f"{here}.id"),
                kind=_enum(LookupKind, _get(item, "kind", here), f"{here}.kind"),
                label=_opt_str(item.get("label"), f"{here}.label"),
            )
        )
    return results


def _similarities(value: object, where: str) -> list[Similarity]:
    results = []
    for i, raw in enumerate(_list(value, where)):
        here = f"{where}[{i}]"
        item = _obj(raw, here)
        results.append(
            Similarity(
                property=_str(_get(item, "property", here), f"{here}.property"),
                value=_value(_get(item, "value", here), f"{here}.value"),
            )
        )
    return results


def _differences(value: object, where: str) -> list[Difference]:
    results = []
    for i, raw in enumerate(_list(value, where)):
        here = f"{where}[{i}]"
        item = _obj(raw, here)
        results.append(
            Difference(
                property=_str(_get(item, "property", here), f"{here}.property"),
                values=_per_resource(_get(item, "values", here), f"{here}.values"),
            )
        )
    return results


def _parse_discrimination(doc: dict[str, object], where: str) -> Discrimination:
    values = {
        prop: _per_resource(raw, f"{where}.values.{prop}")
        for prop, raw in _obj(doc.get("values", {}), f"{where}.values").items()
    }
    return Discrimination(
        complete=_strs(_get(doc, "complete", where), f"{where}.complete"),
        partial=_strs(_get(doc, "partial", where), f"{where}.partial"),
        values=values,
    )


def _parse_consistency(doc: dict[str, object], where: str) -> Consistency:
    found = []
    for i, raw in enumerate(_list(doc.get("inconsistencies", []), f"{where}.inconsistencies")):
        here = f"{where}.inconsistencies[{i}]"
        item = _obj(raw, here)
        found.append(
            Inconsistency(
                rule=_str(_get(item, "rule", here), f"{here}.rule"),
                message=_str(_get(item, "message", here), f"{here}.message"),
                statements=_strs(item.get("statements", []), f"{here}.statements"),
            )
        )
    return Consistency(
        consistent=_bool(_get(doc, "consistent", where), f"{where}.consistent"),
        inconsistencies=tuple(found),
    )


def _history_entries(value: object, where: str) -> list[HistoryEntry]:
    entries = []
    for i, raw in enumerate(_list(value, where)):
        here = f"{where}[{i}]"
        item = _obj(raw, here)
        entries.append(
            HistoryEntry(
                revision=_int(_get(item, "revision", here), f"{here}.revision"),
                time=_float(_get(item, "time", here), f"{here}.time"),
                change=_enum(ChangeKind, _get(item, "change", here), f"{here}.change"),
                statement=_str(_get(item, "statement", here), f"{here}.statement"),
                expires_at=_opt_float(item.get("expires_at"), f"{here}.expires_at"),
            )
        )
    return entries


def _parse_health(doc: dict[str, object], where: str) -> Health:
    return Health(
        status=_str(_get(doc, "status", where), f"{where}.status"),
        models=_int(_get(doc, "models", where), f"{where}.models"),
        revision=_int(_get(doc, "revision", where), f"{where}.revision"),
        version=_str(_get(doc, "version", where), f"{where}.version"),
    )


def _nothing(doc: dict[str, object], where: str) -> None:
    return None


def _call(
    method: str,
    path: str,
    parse: Callable[[dict[str, object], str], T],
    *,
    params: Mapping[str, str | None] | None = None,
    body: Mapping[str, Any] | None = None,
) -> Call[T]:
    where = f"{method} {path}"
    kept = {k: v for k, v in (params or {}).items() if v is not None}
    return Call(method, path, _json_body(parse, where), params=kept, json=body)


# -- the operations ----------------------------------------------------------------------------


def health() -> Call[Health]:
    return _call("GET", "/health", _parse_health)


def models() -> Call[list[str]]:
    return _call("GET", "/models", _key("models", _as_list(_strs)))


def create_model(name: str) -> Call[bool]:
    return _call("PUT", _model_path(name), _key("created", _bool))


def delete_model(name: str) -> Call[None]:
    return _call("DELETE", _model_path(name), _nothing)


def revise(
    model: str,
    *,
    add: Statements = (),
    remove: Statements = (),
    update: Statements = (),
    lifespan: float | None = None,
    memory: Memory | str | None = None,
    refuse_inconsistent: bool = False,
) -> Call[Revision]:
    body: dict[str, Any] = {
        "add": statements(add, "added statements"),
        "remove": statements(remove, "removed statements"),
        "update": statements(update, "updated statements"),
        "refuse_inconsistent": refuse_inconsistent,
    }
    if lifespan is not None:
        body["lifespan"] = float(lifespan)
    if memory is not None:
        body["memory"] = _enum_value(memory)
    return _call("POST", _model_path(model, "statements"), _parse_revision, body=body)


def revise_each(
    edits: Mapping[str, Mapping[str, Statements]], *, refuse_inconsistent: bool = False
) -> Call[Revision]:
    """A different edit (``{"add": ..., "remove": ..., "update": ...}``) for each model, as one
    atomic revision (``POST /revisions``)."""
    changes: dict[str, dict[str, list[str]]] = {}
    for model, edit in edits.items():
        unknown = set(edit) - {"add", "remove", "update"}
        if unknown:
            raise ValueError(f"edit of {model!r}: unknown keys {sorted(unknown)}")
        changes[model] = {
            key: statements(edit.get(key, ()), f"{key} statements of {model}")
            for key in ("add", "remove", "update")
        }
    body = {"changes": changes, "refuse_inconsistent": refuse_inconsistent}
    return _call("POST", "/revisions", _parse_revision, body=body)


def _find_body(
    patterns: Statements, vars: Sequence[str] | None, filters: Statements | None
) -> dict[str, Any]:
    body: dict[str, Any] = {"patterns": statements(patterns, "patterns")}
    if vars is not None:
        body["vars"] = [v.removeprefix("?") for v in statements(vars, "variables")]
    if filters is not None:
        body["filters"] = statements(filters, "filters")
    return body


def find(
    model: str,
    patterns: Statements,
    vars: Sequence[str] | None = None,
    filters: Statements | None = None,
) -> Call[list[Binding]]:
    return _call(
        "POST",
        _model_path(model, "find"),
        _key("results", _bindings),
        body=_find_body(patterns, vars, filters),
    )


def check(model: str, stmts: Statements) -> Call[bool]:
    return _call(
        "POST",
        _model_path(model, "check"),
        _key("holds", _bool),
        body={"statements": statements(stmts)},
    )


def about(model: str, term: str) -> Call[list[str]]:
    return _call(
        "GET", _model_path(model, "about", segment(term)), _key("statements", _as_list(_strs))
    )


def lookup(model: str, query: str) -> Call[list[LookupResult]]:
    return _call(
        "GET", _model_path(model, "lookup"), _key("results", _lookup_results), params={"q": query}
    )


def label(model: str, term: str, lang: str = "en") -> Call[str]:
    return _call(
        "GET",
        _model_path(model, "label", segment(term)),
        _key("label", _str),
        params={"lang": lang},
    )


def classes_of(model: str, term: str, direct: bool = False) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "classes", segment(term)),
        _key("classes", _as_list(_strs)),
        params={"direct": _flag(direct)},
    )


def instances_of(model: str, cls: str, direct: bool = False) -> Call[list[Value]]:
    return _call(
        "GET",
        _model_path(model, "instances", segment(cls)),
        _key("instances", _as_list(_values)),
        params={"direct": _flag(direct)},
    )


def superclasses_of(model: str, cls: str, direct: bool = False) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "superclasses", segment(cls)),
        _key("classes", _as_list(_strs)),
        params={"direct": _flag(direct)},
    )


def subclasses_of(model: str, cls: str, direct: bool = False) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "subclasses", segment(cls)),
        _key("classes", _as_list(_strs)),
        params={"direct": _flag(direct)},
    )


def similarities(model: str, a: str, b: str) -> Call[list[Similarity]]:
    return _call(
        "GET",
        _model_path(model, "similarities"),
        _key("similarities", _similarities),
        params={"a": a, "b": b},
    )


def differences(model: str, a: str, b: str) -> Call[list[Difference]]:
    return _call(
        "GET",
        _model_path(model, "differences"),
        _key("differences", _differences),
        params={"a": a, "b": b},
    )


def discriminate(model: str, candidates: Iterable[str]) -> Call[Discrimination]:
    return _call(
        "POST",
        _model_path(model, "discriminate"),
        _parse_discrimination,
        body={"candidates": statements(candidates, "candidates")},
    )


def consistency(model: str) -> Call[Consistency]:
    return _call("GET", _model_path(model, "consistency"), _parse_consistency)


def facts(model: str, inferred: bool = True) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "facts"),
        _key("statements", _as_list(_strs)),
        params={"inferred": _flag(inferred)},
    )


def history(
    model: str,
    since: float | None = None,
    until: float | None = None,
    about: str | None = None,
) -> Call[list[HistoryEntry]]:
    return _call(
        "GET",
        _model_path(model, "history"),
        _key("entries", _history_entries),
        params={
            "since": None if since is None else repr(float(since)),
            "until": None if until is None else repr(float(until)),
            "about": about,
        },
    )


def find_at(
    model: str,
    time: float,
    patterns: Statements,
    vars: Sequence[str] | None = None,
    filters: Statements | None = None,
) -> Call[list[Binding]]:
    body = {"time": float(time), **_find_body(patterns, vars, filters)}
    return _call(
        "POST", _model_path(model, "history", "find"), _key("results", _bindings), body=body
    )


def _parse_json_document(response: httpx.Response) -> dict[str, JSON]:
    where = f"{response.request.method} {response.request.url.path}"
    try:
        doc = response.json()
    except ValueError:
        raise _bad(where, f"not JSON: {response.text[:200]!r}") from None
    if not isinstance(doc, dict):
        raise _bad(where, f"expected an object, got {doc!r:.200}")
    return doc


def sparql(model: str, query: str) -> Call[dict[str, JSON]]:
    """A SPARQL SELECT or ASK query; the answer is the SPARQL 1.1 JSON results document (full
    IRIs). CONSTRUCT and DESCRIBE answer RDF, not JSON: the server refuses them here (406)."""
    return Call(
        "POST",
        _model_path(model, "sparql"),
        _parse_json_document,
        content=query.encode(),
        headers={
            "Content-Type": "application/sparql-query",
            "Accept": "application/sparql-results+json",
        },
    )


def _text(response: httpx.Response) -> str:
    return response.text


def graph(
    model: str, inferred: bool = False, media_type: str = "text/turtle", tbox: bool = False
) -> Call[str]:
    """The model as RDF text (``text/turtle``, ``application/n-triples``,
    ``application/ld+json``, ``application/rdf+xml``); ``tbox``: with the shared ontology."""
    return Call(
        "GET",
        _model_path(model, "graph"),
        _text,
        params={"inferred": _flag(inferred), "tbox": _flag(tbox)},
        headers={"Accept": media_type},
    )


# -- the events socket -------------------------------------------------------------------------


def events_url(base_url: str) -> str:
    """``ws://host:port/events`` for ``http://host:port`` (``wss`` for ``https``)."""
    url = httpx.URL(base_url.rstrip("/") + "/events")
    scheme = {"http": "ws", "https": "wss", "ws": "ws", "wss": "wss"}.get(url.scheme)
    if scheme is None:
        raise ValueError(f"cannot open the events socket of {base_url!r}: not http(s)")
    return str(url.copy_with(scheme=scheme))


def subscribe_message(
    patterns: Statements, models: Sequence[str], trigger: Trigger | str, one_shot: bool
) -> str:
    return json.dumps(
        {
            "subscribe": {
                "patterns": statements(patterns, "patterns"),
                "models": list(models),
                "trigger": str(trigger),
                "one_shot": one_shot,
            }
        }
    )


def unsubscribe_message(subscription: str) -> str:
    return json.dumps({"unsubscribe": subscription})


@dataclass(frozen=True, slots=True)
class Subscribed:
    """The server's acknowledgement of a subscribe request."""

    id: str
    models: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Unsubscribed:
    """The server's acknowledgement of an unsubscribe request."""

    id: str


#: What the events socket can send: an event, a reply to the oldest pending request (an
#: acknowledgement or an error).
Incoming = Event | Subscribed | Unsubscribed | OroClientError


def parse_incoming(text: str | bytes) -> Incoming:
    """One message of the events socket. A message that does not follow the protocol is
    returned as a :class:`~clients.errors.ProtocolError` (raising would stop the reader)."""
    where = "events socket"
    try:
        doc = _obj(json.loads(text), where)
        if "event" in doc:
            return Event(
                subscription=_str(doc["event"], f"{where}.event"),
                model=_str(_get(doc, "model", where), f"{where}.model"),
                revision=_int(_get(doc, "revision", where), f"{where}.revision"),
                trigger=_enum(
                    Trigger, doc.get("trigger", Trigger.NEW_MATCHES.value), f"{where}.trigger"
                ),
                bindings=tuple(_bindings(doc.get("bindings", []), f"{where}.bindings")),
            )
        if "subscribed" in doc:
            return Subscribed(
                id=_str(doc["subscribed"], f"{where}.subscribed"),
                models=_strs(doc.get("models", []), f"{where}.models"),
            )
        if "unsubscribed" in doc:
            return Unsubscribed(id=_str(doc["unsubscribed"], f"{where}.unsubscribed"))
        if "error" in doc:
            message = doc.get("message")
            return error_for(
                _str(doc["error"], f"{where}.error"),
                message if isinstance(message, str) else "error on the events socket",
                doc.get("detail"),
            )
        raise _bad(where, f"unknown message {text!r:.200}")
    except ValueError as error:
        return _bad(where, f"not JSON: {error}")
    except ProtocolError as error:
        return error
