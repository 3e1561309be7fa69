"""Small helpers the REST tests share: one change, one find, a model's facts, over the wire."""

from __future__ import annotations

from typing import Any

from fastapi.testclient import TestClient

#: The scene of "When the robot puts itself in your shoes", as the robot perceives it.
SCENE = [
    "ROBOT rdf:type Robot",
    "PATRICK rdf:type Human",
    "BOB rdf:type Human",
    "TABLE rdf:type Table",
    "W_BOX rdf:type Box",
    'W_BOX hasColor "white"',
    'W_BOX rdfs:label "white box"@en',
    "B_BOX rdf:type Box",
    'B_BOX hasColor "black"',
    "PINK_TRASHBIN rdf:type Trashbin",
]


def ok(response: Any, status: int = 200) -> Any:
    """The JSON body of a response that must have ``status`` (the body is shown otherwise)."""
    assert response.status_code == status, response.text
    return response.json()


def error(response: Any, status: int, kind: str) -> dict[str, Any]:
    """The error body of a response that must be a ``kind`` error with ``status``."""
    assert response.status_code == status, response.text
    body: dict[str, Any] = response.json()
    assert set(body) == {"error", "message", "detail"}, body
    assert body["error"] == kind, body
    assert body["message"]
    return body


def change(client: TestClient, model: str = "myself", **request: Any) -> Any:
    return ok(client.post(f"/models/{model}/statements", json=request))


def add(client: TestClient, statements: list[str], model: str = "myself", **request: Any) -> Any:
    return change(client, model, add=statements, **request)


def find(client: TestClient, patterns: list[str], model: str = "myself", **request: Any) -> Any:
    return ok(client.post(f"/models/{model}/find", json={"patterns": patterns, **request}))[
        "results"
    ]


def values(client: TestClient, pattern: str, var: str, model: str = "myself") -> set[Any]:
    """The values ``?var`` takes in the solutions of one pattern."""
    return {row[var] for row in find(client, [pattern], model)}


def holds(client: TestClient, statements: list[str], model: str = "myself") -> bool:
    result: bool = ok(client.post(f"/models/{model}/check", json={"statements": statements}))[
        "holds"
    ]
    return result


def facts(client: TestClient, model: str = "myself", *, inferred: bool = True) -> set[str]:
    flag = "true" if inferred else "false"
    return set(ok(client.get(f"/models/{model}/facts?inferred={flag}"))["statements"])


def models(client: TestClient) -> list[str]:
    names: list[str] = ok(client.get("/models"))["models"]
    return names


def revision(client: TestClient) -> int:
    number: int = ok(client.get("/health"))["revision"]
    return number
