"""The server's limits: a body too large is 413 before it is read whole; a body to a JSON route
that is not JSON (by its media type, or none) is 415 naming the type; a JSON body that is not
text in its encoding is 400 naming the byte; a JSON body nested deeper than the depth limit is
400 before it is parsed; a query past its time limit is 503 and leaves the server answering."""

from __future__ import annotations

import json
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from geometry.scenario.loader import SCENARIOS_DIR
from oro_server.kb import KnowledgeBase
from tests.api.rest import error, facts, find, ok

MAX_BODY = 2_000
TIMEOUT_S = 0.2


@pytest.fixture
def server_settings() -> ServerSettings:
    return ServerSettings(memory=True, max_body_bytes=MAX_BODY, query_timeout_s=TIMEOUT_S)


def _statements_of_size(size: int) -> bytes:
    """A valid ``add`` body of exactly ``size`` bytes."""
    skeleton = json.dumps({"add": ['W_BOX hasColor ""']})
    padding = size - len(skeleton.encode())
    assert padding >= 0
    return json.dumps({"add": [f'W_BOX hasColor "{"x" * padding}"']}).encode()


def test_a_body_over_the_limit_is_413_and_changes_nothing(client: TestClient) -> None:
    before = facts(client)
    content = _statements_of_size(MAX_BODY + 1)

    response = client.post(
        "/models/myself/statements",
        content=content,
        headers={"content-type": "application/json"},
    )

    body = error(response, 413, "too_large")
    assert body["detail"] == {"limit_bytes": MAX_BODY, "size_bytes": MAX_BODY + 1}
    assert facts(client) == before


def test_a_body_at_the_limit_is_taken(client: TestClient) -> None:
    content = _statements_of_size(MAX_BODY)
    assert len(content) == MAX_BODY

    response = client.post(
        "/models/myself/statements",
        content=content,
        headers={"content-type": "application/json"},
    )

    ok(response)
    assert find(client, ["W_BOX hasColor ?c"]) != []


def test_a_streamed_body_over_the_limit_is_413_too(client: TestClient) -> None:
    content = _statements_of_size(3 * MAX_BODY)

    def chunks() -> Iterator[bytes]:
        for start in range(0, len(content), 500):
            yield content[start : start + 500]

    response = client.post(
        "/models/myself/find", content=chunks(), headers={"content-type": "application/json"}
    )

    error(response, 413, "too_large")
    assert find(client, ["W_BOX hasColor ?c"]) == []


def test_a_pathological_find_is_cut_and_the_server_keeps_answering(
    client: TestClient, server_kb: KnowledgeBase
) -> None:
    # a few hundred facts (with the ontology, some two thousand visible triples), and a find
    # whose two unconstrained patterns join every triple with every other (millions of rows,
    # each rejected by the filter, so the worker's memory stays flat while it grinds on)
    server_kb.add([f"OBJ_{i} isOn TABLE_{i % 7}" for i in range(300)])
    pathological = {
        "patterns": ["?a ?b ?c", "?d ?e ?f"],
        "filters": ["STRLEN(STR(?c)) + STRLEN(STR(?f)) < 0"],
    }

    response = client.post("/models/myself/find", json=pathological)

    body = error(response, 503, "timeout")
    assert body["detail"] == {"limit_s": TIMEOUT_S}
    # the loop was not blocked: the next requests are answered while the query still runs
    assert ok(client.get("/health"))["status"] == "ok"
    assert find(client, ["OBJ_1 isAt ?where"]) == [{"where": "TABLE_1"}]


def test_a_pathological_history_find_is_cut_too(
    client: TestClient, server_kb: KnowledgeBase
) -> None:
    server_kb.add([f"OBJ_{i} isOn TABLE_{i % 7}" for i in range(300)])
    last = server_kb.history()[-1].time

    response = client.post(
        "/models/myself/history/find",
        json={
            "time": last,
            "patterns": ["?a ?b ?c", "?d ?e ?f"],
            "filters": ["STRLEN(STR(?c)) + STRLEN(STR(?f)) < 0"],
        },
    )

    error(response, 503, "timeout")
    assert ok(client.get("/health"))["status"] == "ok"


def test_a_find_too_long_for_the_event_loop_is_answered_by_the_store_in_full(
    client: TestClient, server_kb: KnowledgeBase
) -> None:
    server_kb.add([f"OBJ_{i} isOn TABLE_{i % 3}" for i in range(40)])
    patterns = ["?a isOn ?t", "?b isOn ?t"]
    expected = server_kb.find(patterns)  # in memory, no budget: the reference
    assert len(expected) > 256  # more work than one look at the clock: the budget is checked

    server = client.app.state.settings  # type: ignore[attr-defined]
    assert server.inline_query_budget_s < 0.01
    response = client.post("/models/myself/find", json={"patterns": patterns})

    rows = ok(response)["results"]
    assert {frozenset(r.items()) for r in rows} == {
        frozenset((k, v.value.split("#")[1]) for k, v in row.items()) for row in expected
    }


def test_an_unconstrained_find_without_filters_is_cut_too(client: TestClient) -> None:
    client.post(
        "/models/myself/statements",
        json={"add": [f"OBJ_{i} isOn TABLE_{i % 7}" for i in range(40)]},
    )
    response = client.post("/models/myself/find", json={"patterns": ["?a ?b ?c", "?d ?e ?f"]})
    error(response, 503, "timeout")
    assert ok(client.get("/health"))["status"] == "ok"


# --- JSON nesting ------------------------------------------------------------------------------

DEPTH = ServerSettings().max_json_depth


def _arrays(depth: int) -> str:
    return "[" * depth + "]" * depth


def _objects(depth: int) -> str:
    return '{"a":' * (depth - 1) + "{}" + "}" * (depth - 1)


def _json_routes(app_settings: ServerSettings) -> list[str]:
    """Every route whose request body is JSON, as the API description lists them."""
    document = create_app(app_settings).openapi()
    return sorted(
        path.replace("{model}", "myself")
        for path, operations in document["paths"].items()
        for operation in operations.values()
        if "application/json" in operation.get("requestBody", {}).get("content", {})
    )


#: the server with its geometry routes too (a scenario), so that every JSON route is there
GEOMETRY = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")


@pytest.fixture(scope="module")
def geometry_client() -> Iterator[TestClient]:
    with TestClient(create_app(GEOMETRY)) as c:
        yield c


@pytest.mark.parametrize("shape", ["arrays", "objects"])
@pytest.mark.parametrize("depth", [DEPTH + 1, 1_000, 100_000])
@pytest.mark.parametrize("path", _json_routes(GEOMETRY))
def test_a_body_nested_past_the_depth_limit_is_400_naming_it_on_every_json_route(
    geometry_client: TestClient, path: str, depth: int, shape: str
) -> None:
    nested = _arrays(depth) if shape == "arrays" else _objects(depth)
    before = (
        ok(geometry_client.get("/health"))["revision"],
        ok(geometry_client.get("/geometry/state")),
    )

    response = geometry_client.post(
        path, content=f'{{"x": {nested}}}', headers={"content-type": "application/json"}
    )

    body = error(response, 400, "json_too_deep")
    assert body["detail"]["max_json_depth"] == DEPTH
    assert f"more than {DEPTH} levels" in body["message"]
    assert "max_json_depth" in body["message"]
    after = (
        ok(geometry_client.get("/health"))["revision"],
        ok(geometry_client.get("/geometry/state")),
    )
    assert after == before


@pytest.mark.parametrize(
    "headers",
    [
        {"content-type": "application/json; charset=utf-8"},
        {"content-type": "application/ld+json"},
    ],
)
def test_the_depth_is_checked_whatever_the_json_content_type(
    client: TestClient, headers: dict[str, str]
) -> None:
    content = f'{{"add": {_arrays(900)}}}'
    error(
        client.post("/models/myself/statements", content=content, headers=headers),
        400,
        "json_too_deep",
    )


def test_a_utf16_body_is_measured_as_the_json_it_is(client: TestClient) -> None:
    content = f'{{"patterns": {_arrays(DEPTH + 1)}}}'.encode("utf-16")
    headers = {"content-type": "application/json"}
    error(
        client.post("/models/myself/find", content=content, headers=headers), 400, "json_too_deep"
    )


def test_a_body_at_the_depth_limit_goes_on_to_be_read(client: TestClient) -> None:
    # nested to the limit exactly: parsed, and refused for its shape (the lists hold no strings)
    content = f'{{"add": {_arrays(DEPTH - 1)}}}'
    response = client.post(
        "/models/myself/statements", content=content, headers={"content-type": "application/json"}
    )
    error(response, 422, "schema")


def test_brackets_inside_strings_are_not_nesting(client: TestClient) -> None:
    text = "[{" * 400
    response = client.post(
        "/models/myself/statements", json={"add": [f'W_BOX hasColor "{text}\\"\\\\"']}
    )
    ok(response)
    assert find(client, ["W_BOX hasColor ?c"]) == [{"c": text + '"\\'}]


def test_a_sparql_query_is_no_json_and_is_not_measured_so(client: TestClient) -> None:
    query = "ASK { " + "{ " * 100 + "?s ?p ?o " + "} " * 100 + "}"
    response = client.post(
        "/models/myself/sparql", content=query, headers={"content-type": "application/sparql-query"}
    )
    assert response.status_code == 200, response.text


def test_the_depth_limit_is_a_setting() -> None:
    settings = ServerSettings(memory=True, max_json_depth=3)
    with TestClient(create_app(settings)) as client:
        ok(client.post("/models/myself/statements", json={"add": ["W_BOX isOn TABLE"]}))
        deeper = {"changes": {"myself": {"add": ["W_BOX isOn TABLE"]}}}  # 4 levels
        body = error(client.post("/revisions", json=deeper), 400, "json_too_deep")
        assert body["detail"]["max_json_depth"] == 3
        assert "more than 3 levels" in body["message"]


# --- the media type and the encoding -----------------------------------------------------------

#: a body of each route in GEOMETRY's app, as it would be accepted
GOOD_BODIES: dict[str, object] = {
    "/models/myself/statements": {"add": ["W_BOX isOn TABLE"]},
    "/revisions": {"changes": {"myself": {"add": ["W_BOX isOn TABLE"]}}},
    "/models/myself/find": {"patterns": ["?x isOn ?y"]},
    "/finds": {"finds": [{"model": "myself", "patterns": ["?x isOn ?y"]}]},
    "/models/myself/check": {"statements": ["W_BOX isOn TABLE"]},
    "/models/myself/discriminate": {"candidates": ["W_BOX"]},
    "/models/myself/history/find": {"time": 0, "patterns": ["?x isOn ?y"]},
    "/geometry/frames": {"time": 1_000, "objects": {}},
    "/geometry/tell": {"agent": "PATRICK", "object": "W_BOX"},
    "/geometry/actions": {"agent": "PATRICK", "action": "go_to", "object": "W_BOX"},
    "/geometry/play": {"step": "a_all_present"},
    "/geometry/replay": {"until": "a_all_present"},
    "/activity": {"entries": [{"kind": "said", "who": "BOB", "text": "Where is it?"}]},
}


def test_every_json_route_has_a_good_body_here() -> None:
    assert sorted(GOOD_BODIES) == _json_routes(GEOMETRY)


def _state(client: TestClient) -> tuple[object, ...]:
    return ok(client.get("/health"))["revision"], ok(client.get("/geometry/state"))


@pytest.mark.parametrize(
    "content_type",
    [None, "text/plain", "application/x-www-form-urlencoded", "application/xml", "json"],
)
@pytest.mark.parametrize("path", sorted(GOOD_BODIES))
def test_a_body_not_sent_as_json_is_415_naming_its_type_on_every_json_route(
    geometry_client: TestClient, path: str, content_type: str | None
) -> None:
    before = _state(geometry_client)
    headers = {"content-type": content_type} if content_type else {}

    response = geometry_client.post(
        path, content=json.dumps(GOOD_BODIES[path]).encode(), headers=headers
    )

    refused = error(response, 415, "unsupported_media_type")
    assert refused["detail"] == {
        "content_type": content_type,
        "accepted": ["application/json", "application/*+json"],
    }
    assert "application/json" in refused["message"]
    assert (content_type or "no Content-Type") in refused["message"]
    assert _state(geometry_client) == before


def test_a_route_that_takes_no_json_keeps_its_own_media_types(client: TestClient) -> None:
    form = {"content-type": "application/x-www-form-urlencoded"}
    asked = client.post("/models/myself/sparql", content=b"query=ASK%20%7B%7D", headers=form)
    refused = client.post("/models/myself/sparql", content=b"ASK {}", headers={})

    assert ok(asked)["boolean"] is True
    assert error(refused, 415, "unsupported_media_type")["detail"]["accepted"] == [
        "application/x-www-form-urlencoded",
        "application/sparql-query",
    ]


def test_no_body_needs_no_content_type(client: TestClient) -> None:
    response = client.post("/models/myself/find", content=b"")

    assert error(response, 422, "schema")["detail"][0]["field"] == "body"


#: what comes before the bytes that are not text, in the bodies below
BEFORE_BAD = b'{"add": ["W_BOX hasColor \\"'
#: (name, bytes that are no UTF-8 text)
NOT_UTF8: list[tuple[str, bytes]] = [
    ("byte ff", b"\xff"),
    ("truncated sequence", b"\xe2\x82"),
    ("overlong slash", b"\xc0\xaf"),
    ("encoded surrogate", b"\xed\xa0\x80"),
    ("past u10ffff", b"\xf4\x90\x80\x80"),
]
#: (name, a JSON body that is not text, the encoding named, the offset of the bad byte)
NOT_TEXT: list[tuple[str, bytes, str, int]] = [
    *((name, BEFORE_BAD + bad + b'\\""]}', "UTF-8", len(BEFORE_BAD)) for name, bad in NOT_UTF8),
    ("after a bom", b'\xef\xbb\xbf{"add": ["\xff"]}', "UTF-8", 13),
    ("utf-16 cut short", '{"add": ["x"]}'.encode("utf-16")[:-1], "UTF-16", 28),
]


@pytest.mark.parametrize(
    ("name", "raw", "encoding", "offset"), NOT_TEXT, ids=[n for n, *_ in NOT_TEXT]
)
@pytest.mark.parametrize("path", sorted(GOOD_BODIES))
def test_a_json_body_that_is_not_text_is_400_naming_the_encoding_and_the_byte(
    geometry_client: TestClient, path: str, name: str, raw: bytes, encoding: str, offset: int
) -> None:
    before = _state(geometry_client)

    response = geometry_client.post(path, content=raw, headers={"content-type": "application/json"})

    refused = error(response, 400, "invalid_encoding")
    assert refused["detail"]["encoding"] == encoding
    assert refused["detail"]["byte_offset"] == offset
    assert f"byte offset {offset}" in refused["message"]
    assert encoding in refused["message"]
    assert _state(geometry_client) == before


@pytest.mark.parametrize(
    "raw",
    [
        b'\xef\xbb\xbf{"add": ["W_BOX hasColor \\"\xc3\xa9t\xc3\xa9\\""]}',
        '{"add": ["W_BOX hasColor \\"été\\""]}'.encode("utf-16"),
        '{"add": ["W_BOX hasColor \\"été\\""]}'.encode("utf-32"),
    ],
    ids=["utf-8 with a bom", "utf-16", "utf-32"],
)
def test_a_json_body_in_any_of_jsons_encodings_is_taken(client: TestClient, raw: bytes) -> None:
    response = client.post(
        "/models/myself/statements", content=raw, headers={"content-type": "application/json"}
    )

    assert response.status_code == 200, response.text
    assert 'W_BOX hasColor "été"' in facts(client)
