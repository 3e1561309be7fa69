"""The lean route answers every body as FastAPI's own handling does, and documents it the same."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Annotated, Any

import pytest
from fastapi import APIRouter, Depends, FastAPI, Request, Response
from fastapi.testclient import TestClient

from api.lean import LeanRoute, json_response
from api.schemas import FindRequest, RevisionRequest, StatementsRequest
from api.settings import ServerSettings
from serving import errors

JSON = {"content-type": "application/json"}


async def _greeting(request: Request) -> str:
    return "hello"


Greeting = Annotated[str, Depends(_greeting)]


def _twin_app() -> FastAPI:
    """The same endpoints twice: under ``/fastapi`` as FastAPI handles them, under ``/lean``."""
    app = FastAPI()
    errors.install(app)
    app.state.settings = ServerSettings(memory=True)  # no token (tests/api/test_auth.py has it)
    plain = APIRouter(prefix="/fastapi")
    lean = APIRouter(prefix="/lean", route_class=LeanRoute)
    for router in (plain, lean):

        @router.post("/{model}/statements")
        async def statements(model: str, request: StatementsRequest, hi: Greeting) -> Response:
            return json_response({"model": model, "hi": hi, "body": request})

        @router.post("/{model}/find")
        async def find(model: str, request: FindRequest, hi: Greeting) -> Response:
            return json_response({"model": model, "hi": hi, "body": request})

        @router.post("/{model}/revisions")
        async def revisions(model: str, request: RevisionRequest, hi: Greeting) -> Response:
            return json_response({"model": model, "hi": hi, "body": request})

        app.include_router(router)
    return app


@pytest.fixture(scope="module")
def twins() -> Iterator[TestClient]:
    with TestClient(_twin_app()) as client:
        yield client


BODIES: list[tuple[str, bytes | None, dict[str, str]]] = [
    ("valid", b'{"add": ["A b C"], "lifespan": 10, "memory": "shortterm"}', JSON),
    ("patterns", b'{"patterns": ["?x b C"], "vars": ["x"], "filters": []}', JSON),
    ("no body", None, {}),
    ("empty body", b"", JSON),
    ("not JSON", b'{"add": ["A b C"]', JSON),
    ("a list", b"[1, 2]", JSON),
    ("null", b"null", JSON),
    ("no content type", b'{"add": ["A b C"]}', {}),
    ("text", b'{"add": ["A b C"]}', {"content-type": "text/plain"}),
    ("charset", b'{"add": ["A b C"]}', {"content-type": "application/json; charset=utf-8"}),
    ("+json", b'{"patterns": ["?x b C"]}', {"content-type": "application/vnd.oro+json"}),
    ("misspelled", b'{"ad": ["x"], "pattern": ["?x b C"]}', JSON),
    ("wrong types", b'{"add": "x", "remove": [1], "lifespan": "10", "patterns": "?x"}', JSON),
    ("booleans", b'{"add": ["A b C"], "lifespan": true, "refuse_inconsistent": "yes"}', JSON),
    ("repeated key", b'{"add": ["A b C"], "add": ["D e F"], "ad": 1, "ad": 2}', JSON),
    ("not UTF-8", b'{"add": ["A b \xff"], "patterns": ["?x b \xff"]}', JSON),
    ("a BOM", b'\xef\xbb\xbf{"add": ["A b C"], "patterns": ["?x b C"]}', JSON),
    ("UTF-16", '{"add": ["é b C"], "patterns": ["?x b C"]}'.encode("utf-16"), JSON),
    ("over a cap", json.dumps({"patterns": ["?x b C"] * 257}).encode(), JSON),
    ("edits", b'{"changes": {"myself": {"add": ["A b C"]}, "BOB": {"remove": ["*"]}}}', JSON),
    ("bad edits", b'{"changes": {"myself": {"ad": ["A b C"]}, "BOB": []}}', JSON),
    ("no edit", b'{"changes": {}, "refuse_inconsistent": 1}', JSON),
]


@pytest.mark.parametrize("route", ["statements", "find", "revisions"])
@pytest.mark.parametrize(("name", "body", "headers"), BODIES, ids=[b[0] for b in BODIES])
def test_a_lean_route_answers_every_body_as_fastapi_does(
    twins: TestClient, route: str, name: str, body: bytes | None, headers: dict[str, str]
) -> None:
    answers: list[tuple[int, Any]] = []
    for prefix in ("fastapi", "lean"):
        response = twins.post(f"/{prefix}/W_BOX/{route}", content=body, headers=headers)
        # an error's detail may name the path: the same but for the prefix
        text = response.text.replace(f"/{prefix}/", "/")
        answers.append((response.status_code, json.loads(text)))

    assert answers[1] == answers[0]


def test_a_lean_route_is_documented_as_fastapi_documents_it() -> None:
    document = _twin_app().openapi()

    for route in ("statements", "find", "revisions"):
        plain = document["paths"][f"/fastapi/{{model}}/{route}"]["post"]
        lean = document["paths"][f"/lean/{{model}}/{route}"]["post"]
        assert lean["requestBody"] == plain["requestBody"]
        assert lean["parameters"] == plain["parameters"]


def test_an_endpoint_of_another_shape_is_refused_when_the_app_is_built() -> None:
    router = APIRouter(route_class=LeanRoute)

    async def takes_a_query(model: str, limit: int) -> Response:
        return json_response({})

    with pytest.raises(TypeError, match="'limit'"):
        router.add_api_route("/{model}/odd", takes_a_query, methods=["POST"])


def test_a_route_dependency_is_refused_when_the_app_is_built() -> None:
    router = APIRouter(route_class=LeanRoute)

    async def endpoint(model: str) -> Response:
        return json_response({})

    with pytest.raises(TypeError, match="dependencies"):
        router.add_api_route(
            "/{model}/odd", endpoint, methods=["POST"], dependencies=[Depends(_greeting)]
        )


def test_a_response_is_always_valid_json() -> None:
    response = json_response({"values": [1.5, float("nan"), float("inf")], "name": "é"})

    assert json.loads(bytes(response.body)) == {"values": [1.5, "NaN", "Infinity"], "name": "é"}
    assert response.headers["content-type"] == "application/json"
