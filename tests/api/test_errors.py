"""Every error over the wire has one shape, the right status, and never is a 500."""

from __future__ import annotations

import json
import re
from typing import Any

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from api.schemas import MAX_PATTERNS
from tests.api.rest import SCENE, add, error, facts, models, ok


@pytest.mark.parametrize(
    ("method", "path", "body", "status", "kind"),
    [
        ("post", "/models/myself/statements", {"add": ["W_BOX isOn"]}, 400, "parse_error"),
        ("post", "/models/myself/find", {"patterns": ["?x isAt ?"]}, 400, "parse_error"),
        ("post", "/models/myself/find", {"patterns": ["x:A b c"]}, 400, "unknown_prefix"),
        ("post", "/models/NOBODY/find", {"patterns": ["?x isAt TABLE"]}, 404, "unknown_model"),
        ("get", "/models/myself/classes/NOTHING", None, 404, "unknown_term"),
        ("get", "/no/such/path", None, 404, "not_found"),
        ("delete", "/models/myself/find", None, 405, "method_not_allowed"),
        ("post", "/models/myself/find", {"pattern": ["?x isAt TABLE"]}, 422, "schema"),
        ("post", "/models/myself/find", [1, 2], 422, "schema"),
        (
            "post",
            "/models/myself/statements",
            {"add": ["X rdf:type Human", "X rdf:type Table"], "refuse_inconsistent": True},
            409,
            "inconsistent",
        ),
    ],
)
def test_every_error_is_kind_message_and_detail(
    client: TestClient, method: str, path: str, body: Any, status: int, kind: str
) -> None:
    response = client.request(method, path, json=body)

    error(response, status, kind)
    assert response.headers["content-type"].startswith("application/json")


def test_a_body_that_is_not_json_is_422(client: TestClient) -> None:
    response = client.post(
        "/models/myself/statements",
        content=b'{"add": ["W_BOX isOn TABLE"',
        headers={"content-type": "application/json"},
    )

    error(response, 422, "schema")


def test_a_missing_body_is_422(client: TestClient) -> None:
    response = client.post("/models/myself/find")

    assert [p["field"] for p in error(response, 422, "schema")["detail"]] == ["body"]


def test_a_list_over_its_cap_is_422_naming_it(client: TestClient) -> None:
    patterns = [f"?x{i} isAt TABLE" for i in range(MAX_PATTERNS + 1)]

    response = client.post("/models/myself/find", json={"patterns": patterns})

    assert [p["field"] for p in error(response, 422, "schema")["detail"]] == ["body.patterns"]


def test_a_statement_over_the_length_limit_is_400_and_named(client: TestClient) -> None:
    long = "W_BOX hasColor " + '"' + "x" * 20_000 + '"'

    response = client.post("/models/myself/statements", json={"add": ["A b C", long]})

    detail = error(response, 400, "invalid_statement")["detail"]
    assert (detail["field"], detail["index"]) == ("add", 1)
    assert detail["length"] == len(long)


# --- text no encoding can carry --------------------------------------------------------------

#: a lone surrogate, as JSON writes it (the JSON is valid; the text it gives is no Unicode)
LONE = "\\ud800"
SHOWN = "'\\ud800'"  # how a refusal names it: escaped, as repr() writes it

#: every JSON route, with a body whose one bad string holds a lone surrogate, and what the 400
#: must name (its kind, and a detail field and value)
UNICODE_CASES: dict[str, tuple[str, str, str, dict[str, object]]] = {
    "an added statement": (
        "/models/myself/statements",
        f'{{"add": ["W_BOX isOn TABLE", "W_BOX rdf:type {LONE}"]}}',
        "parse_error",
        {"field": "add", "index": 1, "column": 16},
    ),
    "a string literal": (
        "/models/myself/statements",
        f'{{"add": ["W_BOX hasColor \\"{LONE}\\""]}}',
        "parse_error",
        {"field": "add", "index": 0},
    ),
    "an IRI": (
        "/models/myself/statements",
        f'{{"update": ["<http://example.org/{LONE}> isOn TABLE"]}}',
        "parse_error",
        {"field": "update", "index": 0},
    ),
    "a removal": (
        "/models/myself/statements",
        f'{{"remove": ["{LONE} ?p ?o"]}}',
        "parse_error",
        {"field": "remove", "index": 0, "column": 1},
    ),
    "a find pattern": (
        "/models/myself/find",
        f'{{"patterns": ["?x isOn {LONE}"]}}',
        "parse_error",
        {"field": "patterns", "index": 0},
    ),
    "a find filter": (
        "/models/myself/find",
        f'{{"patterns": ["?x isOn TABLE"], "filters": ["?x != \\"{LONE}\\""]}}',
        "filter_error",
        {"index": 0},
    ),
    "a check": (
        "/models/myself/check",
        f'{{"statements": ["W_BOX isOn {LONE}"]}}',
        "parse_error",
        {"field": "statements", "index": 0},
    ),
    "a candidate": (
        "/models/myself/discriminate",
        f'{{"candidates": ["W_BOX", "{LONE}"]}}',
        "parse_error",
        {"column": 1},
    ),
    "a history find": (
        "/models/myself/history/find",
        f'{{"time": 0, "patterns": ["{LONE} isOn TABLE"]}}',
        "parse_error",
        {"field": "patterns"},
    ),
    "a revision's statement": (
        "/revisions",
        f'{{"changes": {{"myself": {{"add": ["W_BOX isOn TABLE", "W_BOX isOn {LONE}"]}}}}}}',
        "parse_error",
        {"field": "myself.add", "index": 1},
    ),
    "a revision's model": (
        "/revisions",
        f'{{"changes": {{"myself": {{"add": ["W_BOX isOn TABLE"]}}, "P{LONE}": {{}}}}}}',
        "invalid_model_name",
        {"field": "model"},
    ),
}


@pytest.mark.parametrize("case", sorted(UNICODE_CASES))
def test_a_lone_surrogate_is_400_naming_where_and_the_answer_can_be_encoded(
    client: TestClient, case: str
) -> None:
    add(client, SCENE)
    before = (ok(client.get("/health"))["revision"], facts(client, inferred=False))
    path, content, kind, named = UNICODE_CASES[case]

    response = client.post(path, content=content, headers={"content-type": "application/json"})

    body = error(response, 400, kind)
    response.content.decode("utf-8")  # the body was sent, as UTF-8
    assert SHOWN in body["message"]
    assert {k: body["detail"].get(k) for k in named} == named
    assert (ok(client.get("/health"))["revision"], facts(client, inferred=False)) == before


# --- never a 500 ------------------------------------------------------------------------------

_TERMS = st.one_of(
    st.sampled_from(
        [
            "W_BOX",
            "B_BOX",
            "TABLE",
            "PATRICK",
            "myself",
            "isOn",
            "isAt",
            "hasColor",
            "hasKnownLocation",
            "rdf:type",
            "a",
            "Box",
            "Human",
            "Table",
            "?x",
            "?y",
            "*",
            "true",
            "42",
            "-1.5e3",
            '"white"',
            '"x"@en',
            '"1"^^xsd:integer',
            "<http://example.org/a>",
            "_:b",
            "x:y",
            "<http://a b>",
            '"unterminated',
            ".",
            "",
            "\ud800",  # a lone surrogate (JSON's "\ud800"): no character
            '"\udc00"',
        ]
    ),
    st.text(max_size=8),
)
#: Mostly statements of three terms (so many parse and reach the core), some anything.
_STATEMENT = st.one_of(
    st.builds(lambda *t: " ".join(t), _TERMS, _TERMS, _TERMS),
    st.builds(lambda *t: " ".join(t), _TERMS, _TERMS, _TERMS, _TERMS),
    st.text(max_size=30),
)
_STATEMENTS = st.lists(_STATEMENT, max_size=4)
#: Patterns with a named subject, so that no random find joins every fact with every other
#: (that one is the time-limit test's, in test_limits.py).
_PATTERN = st.one_of(
    st.builds(
        lambda *t: " ".join(t),
        st.sampled_from(["W_BOX", "TABLE", "PATRICK", "x:y", "<http://a b>", ""]),
        _TERMS,
        _TERMS,
    ),
    st.text(max_size=20),
)
_PATTERNS = st.lists(_PATTERN, max_size=3)
_FILTERS = st.lists(
    st.sampled_from(["?x != :W_BOX", "?x = 3", "STRLEN(?x) > 1", "?x !!= 1", "{", ")", ""])
    | st.text(max_size=12),
    max_size=2,
)
_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | _PATTERN,
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=12,
)
_NUMBER = st.one_of(st.integers(-10, 10**6), st.floats(), st.none())
_SHAPES: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {
    "statements": (
        {},
        {
            "add": _STATEMENTS,
            "remove": _STATEMENTS,
            "update": _STATEMENTS,
            "lifespan": _NUMBER,
            "memory": st.sampled_from(["shortterm", "episodic", "longterm", "forever"]),
            "refuse_inconsistent": st.booleans(),
        },
    ),
    "find": (
        {"patterns": _PATTERNS},
        {"vars": st.lists(st.sampled_from(["x", "?y", "z", ""]), max_size=2), "filters": _FILTERS},
    ),
    "check": ({"statements": _PATTERNS}, {}),
    "history/find": (
        {"time": _NUMBER, "patterns": _PATTERNS},
        {"vars": st.lists(st.sampled_from(["x", "?y"]), max_size=2), "filters": _FILTERS},
    ),
}


@st.composite
def _requests(draw: st.DrawFn) -> tuple[str, Any]:
    """A path and a body: mostly shaped like the route's request, sometimes any JSON at all,
    sometimes shaped with one field swapped for any JSON."""
    target = draw(st.sampled_from(["myself", "all", "PATRICK", "myself,PATRICK", "NOBODY"]))
    route = draw(st.sampled_from(sorted(_SHAPES)))
    if route != "statements":
        target = target.split(",")[0]
    required, optional = _SHAPES[route]
    body: Any = draw(st.fixed_dictionaries(required, optional=optional))
    mangle = draw(st.integers(0, 5))  # the simplest draw (0) keeps the body well shaped
    if mangle == 5:
        body = draw(_JSON)
    elif mangle == 4 and body:
        body[draw(st.sampled_from(sorted(body)))] = draw(_JSON)
    elif mangle == 3:
        body[draw(st.text(max_size=6))] = draw(_JSON)
    return f"/models/{target}/{route}", body


@settings(
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(request=_requests())
def test_random_bodies_never_get_a_server_error(
    client: TestClient, request: tuple[str, Any]
) -> None:
    path, body = request
    if "PATRICK" not in models(client):
        add(client, SCENE)

    response = client.post(
        path, content=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )

    assert response.status_code < 500, response.text
    if response.status_code >= 400:
        assert set(response.json()) == {"error", "message", "detail"}
    assert client.get("/health").status_code == 200


# --- 405: Allow names every method the path takes ----------------------------------------------


def _documented_paths(client: TestClient) -> dict[str, set[str]]:
    """Each documented path (its parameters filled in) and the methods it is documented with."""
    document = client.get("/openapi.json").json()
    return {
        re.sub(r"\{\w+\}", "W_BOX", path).replace("/models/W_BOX", "/models/myself"): {
            method.upper() for method in operations
        }
        for path, operations in document["paths"].items()
    }


def test_a_wrong_method_is_405_with_allow_naming_every_method_of_the_path(
    client: TestClient,
) -> None:
    paths = _documented_paths(client)
    assert {"PUT", "DELETE"} <= paths["/models/myself"]
    assert {"GET", "POST"} <= paths["/models/myself/sparql"]

    for path, methods in paths.items():
        response = client.options(path)

        expected = methods | {"HEAD"} if "GET" in methods else methods
        refused = error(response, 405, "method_not_allowed")
        assert set(response.headers["allow"].split(", ")) == expected, path
        assert set(refused["detail"]["allowed"]) == expected, path
        assert f"the method OPTIONS is not allowed on {path}" in refused["message"], path


def test_head_on_a_path_without_get_is_405_naming_its_methods(client: TestClient) -> None:
    response = client.head("/models/myself")

    assert response.status_code == 405
    assert response.headers["allow"] == "PUT, DELETE"
