"""With a token, every route needs ``Authorization: Bearer <token>``; without one, none does."""

from __future__ import annotations

import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from api.settings import ServerSettings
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

    # nothing was changed by the refused request
    after = scene.post("/models/myself/find", json={"patterns": ["?s ?p ?o"]}, headers=GOOD)
    assert after.json() == before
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
