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
from typing import Any, Generic, TypeVar, cast
from urllib.parse import quote

import httpx

from clients._parsing import (
    bad,
    bindings,
    boolean,
    get,
    integer,
    items,
    json_body,
    json_object,
    member,
    obj,
    string,
    strings,
    terms,
)
from clients._results import (
    as_list,
    one_key,
    parse_consistency,
    parse_differences,
    parse_discrimination,
    parse_health,
    parse_history,
    parse_lookup_results,
    parse_nothing,
    parse_revision,
    parse_similarities,
)
from clients.errors import OroClientError, ProtocolError, Timeout, TransportError, error_for
from clients.types import (
    JSON,
    Binding,
    Consistency,
    Difference,
    Discrimination,
    Event,
    Find,
    Found,
    Health,
    HistoryEntry,
    LookupResult,
    Revision,
    Similarity,
    Value,
)
from contracts.enums import Memory, Trigger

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
    return Call(method, path, json_body(parse, where), params=kept, json=body)


# -- the operations ----------------------------------------------------------------------------


def health() -> Call[Health]:
    return _call("GET", "/health", parse_health)


def models() -> Call[list[str]]:
    return _call("GET", "/models", one_key("models", as_list(strings)))


def create_model(name: str) -> Call[bool]:
    return _call("PUT", _model_path(name), one_key("created", boolean))


def delete_model(name: str) -> Call[None]:
    return _call("DELETE", _model_path(name), parse_nothing)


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
    return _call("POST", _model_path(model, "statements"), parse_revision, body=body)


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
    return _call("POST", "/revisions", parse_revision, body=body)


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
        one_key("results", bindings),
        body=_find_body(patterns, vars, filters),
    )


def find_each(model: str, finds: Iterable[Find]) -> Call[Found]:
    """Several finds, each in its model (``model``: that of a find that names none), answered
    at one revision (``POST /finds``)."""
    body = [
        {"model": f.model or model, **_find_body(f.patterns, f.vars, f.filters or None)}
        for f in finds
    ]

    def parse(doc: dict[str, object], where: str) -> Found:
        return _parse_found(doc, where, len(body))

    return _call("POST", "/finds", parse, body={"finds": body})


def _parse_found(doc: dict[str, object], where: str, asked: int) -> Found:
    answers = items(get(doc, "results", where), f"{where}.results")
    if len(answers) != asked:
        raise bad(where, f"{len(answers)} answers to {asked} finds")
    results = []
    for i, answer in enumerate(answers):
        at = f"{where}.results[{i}]"
        results.append(bindings(get(obj(answer, at), "results", at), f"{at}.results"))
    return Found(integer(get(doc, "revision", where), f"{where}.revision"), tuple(results))


def check(model: str, stmts: Statements) -> Call[bool]:
    return _call(
        "POST",
        _model_path(model, "check"),
        one_key("holds", boolean),
        body={"statements": statements(stmts)},
    )


def about(model: str, term: str) -> Call[list[str]]:
    return _call(
        "GET", _model_path(model, "about", segment(term)), one_key("statements", as_list(strings))
    )


def lookup(model: str, query: str) -> Call[list[LookupResult]]:
    return _call(
        "GET",
        _model_path(model, "lookup"),
        one_key("results", parse_lookup_results),
        params={"q": query},
    )


def label(model: str, term: str, lang: str = "en") -> Call[str]:
    return _call(
        "GET",
        _model_path(model, "label", segment(term)),
        one_key("label", string),
        params={"lang": lang},
    )


def classes_of(model: str, term: str, direct: bool = False) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "classes", segment(term)),
        one_key("classes", as_list(strings)),
        params={"direct": _flag(direct)},
    )


def instances_of(model: str, cls: str, direct: bool = False) -> Call[list[Value]]:
    return _call(
        "GET",
        _model_path(model, "instances", segment(cls)),
        one_key("instances", as_list(terms)),
        params={"direct": _flag(direct)},
    )


def superclasses_of(model: str, cls: str, direct: bool = False) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "superclasses", segment(cls)),
        one_key("classes", as_list(strings)),
        params={"direct": _flag(direct)},
    )


def subclasses_of(model: str, cls: str, direct: bool = False) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "subclasses", segment(cls)),
        one_key("classes", as_list(strings)),
        params={"direct": _flag(direct)},
    )


def similarities(model: str, a: str, b: str) -> Call[list[Similarity]]:
    return _call(
        "GET",
        _model_path(model, "similarities"),
        one_key("similarities", parse_similarities),
        params={"a": a, "b": b},
    )


def differences(model: str, a: str, b: str) -> Call[list[Difference]]:
    return _call(
        "GET",
        _model_path(model, "differences"),
        one_key("differences", parse_differences),
        params={"a": a, "b": b},
    )


def discriminate(model: str, candidates: Iterable[str]) -> Call[Discrimination]:
    return _call(
        "POST",
        _model_path(model, "discriminate"),
        parse_discrimination,
        body={"candidates": statements(candidates, "candidates")},
    )


def consistency(model: str) -> Call[Consistency]:
    return _call("GET", _model_path(model, "consistency"), parse_consistency)


def facts(model: str, inferred: bool = True) -> Call[list[str]]:
    return _call(
        "GET",
        _model_path(model, "facts"),
        one_key("statements", as_list(strings)),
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
        one_key("entries", parse_history),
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
        "POST", _model_path(model, "history", "find"), one_key("results", bindings), body=body
    )


def _parse_json_document(response: httpx.Response) -> dict[str, JSON]:
    where = f"{response.request.method} {response.request.url.path}"
    return cast("dict[str, JSON]", json_object(response, where))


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
        doc = obj(json.loads(text), where)
        if "event" in doc:
            return Event(
                subscription=string(doc["event"], f"{where}.event"),
                model=string(get(doc, "model", where), f"{where}.model"),
                revision=integer(get(doc, "revision", where), f"{where}.revision"),
                trigger=member(
                    Trigger, doc.get("trigger", Trigger.NEW_MATCHES.value), f"{where}.trigger"
                ),
                bindings=tuple(bindings(doc.get("bindings", []), f"{where}.bindings")),
            )
        if "subscribed" in doc:
            return Subscribed(
                id=string(doc["subscribed"], f"{where}.subscribed"),
                models=strings(doc.get("models", []), f"{where}.models"),
            )
        if "unsubscribed" in doc:
            return Unsubscribed(id=string(doc["unsubscribed"], f"{where}.unsubscribed"))
        if "error" in doc:
            message = doc.get("message")
            return error_for(
                string(doc["error"], f"{where}.error"),
                message if isinstance(message, str) else "error on the events socket",
                doc.get("detail"),
            )
        raise bad(where, f"unknown message {text!r:.200}")
    except ValueError as error:
        return bad(where, f"not JSON: {error}")
    except ProtocolError as error:
        return error
