"""The server's limits: a body too large is 413 before it is read whole; a query past its time
limit is 503 and leaves the server answering."""

from __future__ import annotations

import json
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from api.settings import ServerSettings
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
