"""With a token, every route needs ``Authorization: Bearer <token>``; without one, none does."""

from __future__ import annotations

import re
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from api.settings import ServerSettings
from tests.api.conftest import LiveServer
from tests.api.rest import SCENE

TOKEN = "s3cret"
GOOD = {"Authorization": f"Bearer {TOKEN}"}

#: Every REST route of the contract but SPARQL and graph, with a request that works in the scene.
CALLS: list[tuple[str, str, Any, int]] = [
    ("get", "/health", None, 200),
    ("get", "/models", None, 200),
    ("put", "/models/CAROL", None, 201),
    ("delete", "/models/BOB", None, 200),
    ("post", "/models/myself/statements", {"add": ["W_BOX isOn TABLE"]}, 200),
    ("post", "/models/myself/find", {"patterns": ["?x isAt TABLE"]}, 200),
    ("post", "/models/myself/check", {"statements": ["W_BOX rdf:type Box"]}, 200),
    ("get", "/models/myself/about/W_BOX", None, 200),
    ("get", "/models/myself/lookup?q=box", None, 200),
    ("get", "/models/myself/label/W_BOX?lang=en", None, 200),
    ("get", "/models/myself/classes/W_BOX?direct=false", None, 200),
    ("get", "/models/myself/instances/Box", None, 200),
    ("get", "/models/myself/superclasses/Box", None, 200),
    ("get", "/models/myself/subclasses/Container", None, 200),
    ("get", "/models/myself/similarities?a=W_BOX&b=B_BOX", None, 200),
    ("get", "/models/myself/differences?a=W_BOX&b=B_BOX", None, 200),
    ("post", "/models/myself/discriminate", {"candidates": ["W_BOX", "B_BOX"]}, 200),
    ("get", "/models/myself/consistency", None, 200),
    ("get", "/models/myself/facts?inferred=true", None, 200),
    ("get", "/models/myself/history?about=W_BOX", None, 200),
    ("post", "/models/myself/history/find", {"time": 0, "patterns": ["?x isAt TABLE"]}, 200),
]
_IDS = [f"{method} {path}" for method, path, _, _ in CALLS]


@pytest.fixture
def server_settings() -> ServerSettings:
    return ServerSettings(memory=True, token=TOKEN)


@pytest.fixture
def scene(client: TestClient) -> TestClient:
    response = client.post("/models/myself/statements", json={"add": SCENE}, headers=GOOD)
    assert response.status_code == 200, response.text
    return client


def _unauthorised(response: Any) -> None:
    assert response.status_code == 401, response.text
    body = response.json()
    assert body["error"] == "unauthorized"
    assert set(body) == {"error", "message", "detail"}
    assert response.headers["www-authenticate"] == "Bearer"


@pytest.mark.parametrize(("method", "path", "body", "status"), CALLS, ids=_IDS)
@pytest.mark.parametrize(
    "headers",
    [
        {},
        {"Authorization": "Bearer wrong"},
        {"Authorization": f"Bearer {TOKEN}x"},
        {"Authorization": TOKEN},
        {"Authorization": f"Basic {TOKEN}"},
    ],
    ids=["none", "wrong", "longer", "no-scheme", "basic"],
)
def test_every_route_refuses_a_request_without_the_token(
    scene: TestClient, method: str, path: str, body: Any, status: int, headers: dict[str, str]
) -> None:
    before = scene.post("/models/myself/find", json={"patterns": ["?s ?p ?o"]}, headers=GOOD).json()

    _unauthorised(scene.request(method, path, json=body, headers=headers))

    # nothing was changed by the refused request (rows in any order: the engine that answers
    # a find, in memory or the store's, depends on how long it takes)
    after = scene.post("/models/myself/find", json={"patterns": ["?s ?p ?o"]}, headers=GOOD)
    assert sorted(map(str, after.json()["results"])) == sorted(map(str, before["results"]))
    models = scene.get("/models", headers=GOOD).json()["models"]
    assert "CAROL" not in models
    assert "BOB" in models


@pytest.mark.parametrize(("method", "path", "body", "status"), CALLS, ids=_IDS)
def test_every_route_works_with_the_token(
    scene: TestClient, method: str, path: str, body: Any, status: int
) -> None:
    response = scene.request(method, path, json=body, headers=GOOD)

    assert response.status_code == status, response.text


def test_every_documented_route_needs_the_token(client: TestClient) -> None:
    """Not only the ones listed above: whatever router is mounted, it is behind the token."""
    paths = client.get("/openapi.json", headers=GOOD).json()["paths"]
    operations = [(method, path) for path, item in paths.items() for method in item]
    assert len(operations) >= len(CALLS)
    for method, template in operations:
        path = re.sub(r"\{(\w+)\}", lambda m: "myself" if m[1] == "model" else "W_BOX", template)
        _unauthorised(client.request(method, path, json={}))


def test_spaces_around_the_token_are_ignored(client: TestClient) -> None:
    works = client.get("/health", headers={"Authorization": f"Bearer  {TOKEN} "})

    assert works.status_code == 200


def test_the_api_description_needs_the_token_too(client: TestClient) -> None:
    assert client.get("/openapi.json").status_code == 401
    assert client.get("/docs").status_code == 401
    headers = {"Authorization": "Bearer s3cret"}
    assert client.get("/openapi.json", headers=headers).json()["paths"]
    assert client.get("/docs", headers=headers).status_code == 200


# --- the token is checked first: before routing, before the body is read ----------------------


@pytest.mark.parametrize(
    ("method", "path"),
    [
        ("get", "/no/such/route"),
        ("post", "/openapi.json/x"),
        ("delete", "/health"),  # a route, not that method
        ("put", "/models/myself/find"),
        ("patch", "/models"),
        ("options", "/models"),
        ("head", "/nowhere"),
    ],
)
def test_without_the_token_no_path_or_method_tells_whether_a_route_exists(
    client: TestClient, method: str, path: str
) -> None:
    response = client.request(method, path)

    assert response.status_code == 401
    assert response.headers["www-authenticate"] == "Bearer"
    assert "allow" not in response.headers
    if method != "head":
        assert response.json()["error"] == "unauthorized"


@pytest.mark.parametrize(
    ("method", "path", "status"),
    [
        ("get", "/no/such/route", 404),
        ("delete", "/health", 405),
        ("put", "/models/myself/find", 405),
    ],
)
def test_with_the_token_unknown_paths_and_methods_are_404_and_405(
    client: TestClient, method: str, path: str, status: int
) -> None:
    assert client.request(method, path, headers=GOOD).status_code == status


def test_a_body_without_the_token_is_refused_before_it_is_read(client: TestClient) -> None:
    too_large = b"x" * (ServerSettings().max_body_bytes + 1)

    response = client.post("/models/myself/statements", content=too_large)

    assert response.status_code == 401  # not the body limit's 413


def test_a_websocket_to_any_path_without_the_token_is_refused_with_401(
    client: TestClient,
) -> None:
    for path in ("/events", "/no/such/socket"):
        with (
            pytest.raises(WebSocketDenialResponse) as refused,
            client.websocket_connect(path),
        ):
            pass  # pragma: no cover - refused before
        assert refused.value.status_code == 401
        assert refused.value.json()["error"] == "unauthorized"


@pytest.mark.parametrize("scheme", ["bearer", "BEARER", "bEaReR"])
def test_the_scheme_is_case_insensitive(client: TestClient, scheme: str) -> None:
    response = client.get("/health", headers={"Authorization": f"{scheme} {TOKEN}"})

    assert response.status_code == 200


@pytest.mark.parametrize("authorization", [f"Bearer{TOKEN}", "Bearer", "Bearer ", f"Token {TOKEN}"])
def test_a_malformed_authorization_is_refused(client: TestClient, authorization: str) -> None:
    _unauthorised(client.get("/health", headers={"Authorization": authorization}))


def test_over_a_real_server_the_token_is_checked_before_routing(
    live_server: LiveServer,
) -> None:
    assert httpx.get(f"{live_server.url}/no/such/route", timeout=5).status_code == 401
    assert httpx.delete(f"{live_server.url}/health", timeout=5).status_code == 401
    assert httpx.get(f"{live_server.url}/no/such/route", headers=GOOD, timeout=5).status_code == 404
    with pytest.raises(InvalidStatus) as refused:
        connect(f"ws://127.0.0.1:{live_server.port}/no/such/socket", open_timeout=5)
    assert refused.value.response.status_code == 401


# --- HEAD wherever GET -------------------------------------------------------------------------


def _get_paths(client: TestClient) -> list[str]:
    """Every GET route of the API description, its parameters filled in from the scene."""
    fill = {"model": "myself", "term": "W_BOX", "cls": "Box", "name": "myself"}
    paths = client.get("/openapi.json", headers=GOOD).json()["paths"]
    found = []
    for template, item in paths.items():
        if "get" not in item:
            continue
        path = re.sub(r"\{(\w+)\}", lambda m: fill.get(m[1], "W_BOX"), template)
        found.append(path)
    return found


def test_head_answers_like_get_without_the_body_on_every_get_route(scene: TestClient) -> None:
    calls = [path for method, path, _, _ in CALLS if method == "get"]
    paths = sorted({*calls, *_get_paths(scene), "/openapi.json", "/docs"})
    assert len(paths) >= len(calls)
    for path in paths:
        got = scene.get(path, headers=GOOD)
        head = scene.head(path, headers=GOOD)

        assert head.status_code == got.status_code, path
        assert head.content == b"", path
        assert head.headers["content-type"] == got.headers["content-type"], path
        assert head.headers["content-length"] == str(len(got.content)), path


def test_head_without_the_token_is_refused(client: TestClient) -> None:
    response = client.head("/health")

    assert response.status_code == 401
    assert response.content == b""


def test_head_on_a_route_without_get_is_405_as_get_is(client: TestClient) -> None:
    response = client.head("/models/myself/find", headers=GOOD)

    assert response.status_code == 405
    assert response.headers["allow"] == "POST"


def test_over_a_real_server_head_answers_without_a_body(live_server: LiveServer) -> None:
    got = httpx.get(f"{live_server.url}/health", headers=GOOD, timeout=5)
    head = httpx.head(f"{live_server.url}/health", headers=GOOD, timeout=5)

    assert (head.status_code, head.content) == (200, b"")
    assert head.headers["content-length"] == str(len(got.content))


class TestWithoutAToken:
    @pytest.fixture
    def server_settings(self) -> ServerSettings:
        return ServerSettings(memory=True)

    def test_head_works_where_get_does(self, client: TestClient) -> None:
        response = client.head("/models")

        assert (response.status_code, response.content) == (200, b"")

    def test_unknown_paths_are_404(self, client: TestClient) -> None:
        assert client.get("/no/such/route").status_code == 404
