"""The wire protocol's pure functions: requests built, answers parsed, errors mapped."""

from __future__ import annotations

import json
from typing import Any

import httpx
import pytest

from clients import _protocol as P
from clients.errors import (
    BadRequest,
    Conflict,
    Inconsistent,
    NotFound,
    OroClientError,
    ParseError,
    ProtocolError,
    ServerError,
    Timeout,
    TooLarge,
    TransportError,
    Unauthorized,
    UnknownModel,
    error_for,
)
from clients.types import Change, Event, Find, Found, HistoryEntry, LookupResult, Revision
from contracts.enums import ChangeKind, LookupKind, Memory, Trigger


def answer(call: P.Call[Any], status: int = 200, body: Any = None, **kw: Any) -> httpx.Response:
    request = httpx.Request(call.method, "http://test" + call.path)
    if body is not None:
        kw["json"] = body
    return httpx.Response(status, request=request, **kw)


def test_a_lone_string_is_one_statement_not_characters() -> None:
    assert P.statements("W_BOX isOn TABLE") == ["W_BOX isOn TABLE"]
    assert P.statements(s for s in ["a b c", "d e f"]) == ["a b c", "d e f"]
    with pytest.raises(TypeError, match="must be strings"):
        P.statements(["a b c", 3])  # type: ignore[list-item]


def test_model_targets_join_with_commas() -> None:
    assert P.model_id("PATRICK") == "PATRICK"
    assert P.model_id(["myself", "PATRICK"]) == "myself,PATRICK"
    assert P.model_list("myself,PATRICK") == ["myself", "PATRICK"]
    with pytest.raises(ValueError, match="model target"):
        P.model_id([])


def test_revise_builds_one_body() -> None:
    call = P.revise(
        "myself,PATRICK",
        add="W_BOX isOn TABLE",
        remove=["* isOn SHELF"],
        lifespan=5,
        memory=Memory.SHORTTERM,
    )
    assert (call.method, call.path) == ("POST", "/models/myself,PATRICK/statements")
    assert call.json == {
        "add": ["W_BOX isOn TABLE"],
        "remove": ["* isOn SHELF"],
        "update": [],
        "refuse_inconsistent": False,
        "lifespan": 5.0,
        "memory": "shortterm",
    }
    assert type(call.json["memory"]) is str
    assert type(call.json["lifespan"]) is float
    body = {
        "revision": 7,
        "created_models": ["PATRICK"],
        "changes": {
            "myself": {
                "added": ["W_BOX isOn TABLE"],
                "removed": [],
                "inferred_added": ["TABLE isUnder W_BOX"],
                "inferred_removed": [],
            }
        },
    }
    revision = P.finish(call, answer(call, body=body))
    assert revision == Revision(
        number=7,
        changes={
            "myself": Change(
                "myself", added=("W_BOX isOn TABLE",), inferred_added=("TABLE isUnder W_BOX",)
            )
        },
        created_models=("PATRICK",),
    )


def test_find_strips_question_marks_from_vars_and_keeps_values_typed() -> None:
    call = P.find("myself", "?x hasColor ?c", vars=["?x", "c"], filters=["?x != :W_BOX"])
    assert call.json == {
        "patterns": ["?x hasColor ?c"],
        "vars": ["x", "c"],
        "filters": ["?x != :W_BOX"],
    }
    assert "vars" not in P.find("myself", ["?x isOn TABLE"]).json  # type: ignore[operator]
    body = {"results": [{"x": "B_BOX", "c": "black"}, {"x": "ONE", "c": 1}]}
    assert P.finish(call, answer(call, body=body)) == [
        {"x": "B_BOX", "c": "black"},
        {"x": "ONE", "c": 1},
    ]


def test_find_each_names_each_find_s_model_and_reads_the_answers_in_order() -> None:
    call = P.find_each(
        "PATRICK",
        [Find("?x isOn ?y", vars=["?x"]), Find(["?x a Box"], filters=["?x != :W"], model="myself")],
    )
    assert (call.method, call.path) == ("POST", "/finds")
    assert call.json == {
        "finds": [
            {"model": "PATRICK", "patterns": ["?x isOn ?y"], "vars": ["x"]},
            {"model": "myself", "patterns": ["?x a Box"], "filters": ["?x != :W"]},
        ]
    }
    body = {"revision": 7, "results": [{"results": [{"x": "W"}]}, {"results": []}]}
    assert P.finish(call, answer(call, body=body)) == Found(7, ([{"x": "W"}], []))


def test_find_each_refuses_an_answer_of_another_length() -> None:
    call = P.find_each("myself", [Find("?x isOn ?y"), Find("?x a Box")])
    with pytest.raises(ProtocolError, match="1 answers to 2 finds"):
        P.finish(call, answer(call, body={"revision": 7, "results": [{"results": []}]}))


def test_terms_in_paths_are_percent_encoded() -> None:
    call = P.about("myself", "<http://example.org/a#b>")
    assert call.path == "/models/myself/about/%3Chttp%3A%2F%2Fexample.org%2Fa%23b%3E"
    assert P.label("myself", "rdf:type").path == "/models/myself/label/rdf%3Atype"
    assert P.classes_of("myself", "W_BOX", direct=True).params == {"direct": "true"}


def test_history_params_are_left_out_when_not_given() -> None:
    assert P.history("myself").params == {}
    call = P.history("myself", since=1.5, about="W_BOX")
    assert call.params == {"since": "1.5", "about": "W_BOX"}
    body = {
        "entries": [
            {
                "revision": 3,
                "time": 10,
                "change": "added",
                "statement": "W_BOX isOn TABLE",
                "expires_at": None,
            }
        ]
    }
    assert P.finish(call, answer(call, body=body)) == [
        HistoryEntry(3, 10.0, ChangeKind.ADDED, "W_BOX isOn TABLE", None)
    ]


def test_lookup_kinds_are_enums() -> None:
    call = P.lookup("myself", "box")
    body = {"results": [{"id": "W_BOX", "kind": "instance", "label": "white box"}]}
    [found] = P.finish(call, answer(call, body=body))
    assert found == LookupResult("W_BOX", LookupKind.INSTANCE, "white box")
    assert found.kind is LookupKind.INSTANCE


@pytest.mark.parametrize(
    ("body", "where"),
    [
        ({"result": []}, "no 'results'"),
        ({"results": {}}, "expected a list"),
        ({"results": [{"x": None}]}, r"results\[0\]\.x"),
        ({"results": [{"x": [1]}]}, "expected a term"),
        ({"results": [{"x": "A"}, {"x": "B"}, {"x": "C", "y": {}}]}, r"results\[2\]\.y"),
        ({"results": [{"x": "A"}, 5]}, r"results\[1\]\): expected an object"),
    ],
)
def test_an_answer_off_the_protocol_is_a_protocol_error(body: Any, where: str) -> None:
    call = P.find("myself", "?x isOn TABLE")
    with pytest.raises(ProtocolError, match=where):
        P.finish(call, answer(call, body=body))


def test_a_non_json_answer_is_a_protocol_error() -> None:
    call = P.health()
    with pytest.raises(ProtocolError, match="not JSON"):
        P.finish(call, answer(call, content=b"<html>hello</html>"))


@pytest.mark.parametrize(
    ("status", "kind", "cls"),
    [
        (400, "parse_error", ParseError),
        (400, "unknown_prefix", ParseError),
        (400, "invalid_argument", BadRequest),
        (401, "unauthorized", Unauthorized),
        (404, "unknown_model", UnknownModel),
        (404, "not_found", NotFound),
        (409, "inconsistent", Inconsistent),
        (409, "something_new", Conflict),
        (413, "too_large", TooLarge),
        (422, "schema", BadRequest),
        (503, "timeout", Timeout),
        (503, "storage_error", ServerError),
        (500, "boom", ServerError),
        (418, "teapot", BadRequest),
    ],
)
def test_error_answers_map_to_the_client_hierarchy(
    status: int, kind: str, cls: type[OroClientError]
) -> None:
    call = P.models()
    body = {"error": kind, "message": "it went wrong", "detail": {"model": "NOBODY"}}
    with pytest.raises(cls) as caught:
        P.finish(call, answer(call, status, body))
    error = caught.value
    assert type(error) is cls
    assert (error.kind, error.message, error.detail, error.status) == (
        kind,
        "it went wrong",
        {"model": "NOBODY"},
        status,
    )


def test_an_error_without_the_error_body_keeps_the_status_and_text() -> None:
    call = P.models()
    with pytest.raises(ServerError) as caught:
        P.finish(call, answer(call, 502, content=b"Bad gateway"))
    assert caught.value.status == 502
    assert caught.value.kind == "http"
    assert "Bad gateway" in caught.value.message


def test_error_for_without_status_goes_by_kind() -> None:
    assert type(error_for("parse_error", "m")) is ParseError
    assert type(error_for("mystery", "m")) is OroClientError


def test_transport_errors() -> None:
    request = httpx.Request("GET", "http://test/")
    timeout = P.transport_error(httpx.ReadTimeout("slow", request=request), "http://test/", 2.0)
    assert isinstance(timeout, Timeout)
    assert timeout.status is None
    assert timeout.kind == "client_timeout"
    refused = P.transport_error(httpx.ConnectError("refused"), "http://test/", 2.0)
    assert isinstance(refused, TransportError)
    assert "http://test/" in refused.message


def test_events_url() -> None:
    assert P.events_url("http://127.0.0.1:6970") == "ws://127.0.0.1:6970/events"
    assert P.events_url("https://robot.local/oro/") == "wss://robot.local/oro/events"
    with pytest.raises(ValueError, match="not http"):
        P.events_url("ftp://robot.local")


def test_events_socket_messages() -> None:
    sent = json.loads(P.subscribe_message("?x isOn TABLE", ["myself"], Trigger.BECOMES_TRUE, True))
    assert sent == {
        "subscribe": {
            "patterns": ["?x isOn TABLE"],
            "models": ["myself"],
            "trigger": "becomes_true",
            "one_shot": True,
        }
    }
    assert json.loads(P.unsubscribe_message("s1")) == {"unsubscribe": "s1"}
    assert P.parse_incoming('{"subscribed": "s1", "models": ["ROBOT"]}') == P.Subscribed(
        "s1", ("ROBOT",)
    )
    assert P.parse_incoming('{"unsubscribed": "s1"}') == P.Unsubscribed("s1")
    event = P.parse_incoming(
        json.dumps(
            {
                "event": "s1",
                "model": "PATRICK",
                "revision": 12,
                "trigger": "new_matches",
                "bindings": [{"x": "W_BOX"}],
            }
        )
    )
    assert event == Event("s1", "PATRICK", 12, Trigger.NEW_MATCHES, ({"x": "W_BOX"},))
    error = P.parse_incoming('{"error": "parse_error", "message": "bad", "detail": {}}')
    assert isinstance(error, ParseError)
    assert error.status is None
    assert isinstance(P.parse_incoming("not json"), ProtocolError)
    assert isinstance(P.parse_incoming('{"hello": 1}'), ProtocolError)
    assert isinstance(P.parse_incoming('{"event": "s1"}'), ProtocolError)
