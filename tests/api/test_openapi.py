"""The API description (``/openapi.json``) lists every answer a route can give, each error as the
error schema, and the answers match it; ``/docs`` and ``/redoc`` load nothing from another host.

(``scripts/fuzz-openapi.sh`` is the thorough check, with schemathesis against a real server.)
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from pydantic import BaseModel

from api.app import create_app
from api.settings import ServerSettings
from geometry.scenario.loader import SCENARIOS_DIR, paper_scenario
from geometry.sinks import MemorySink
from geometry.worker import Worker
from oro_server.kb import KnowledgeBase
from serving.error_schemas import Error, SchemaError
from tests.api.rest import SCENE
from worker.live import create_live_app

TOKEN = "s3cret"
BODY_LIMIT = 4096
Operation = tuple[str, str, dict[str, Any]]

#: the routes that run under the query time limit (503 past it)
TIMED = {
    ("post", "/finds"),
    ("post", "/models/{model}/find"),
    ("post", "/models/{model}/check"),
    ("post", "/models/{model}/history/find"),
    ("get", "/models/{model}/sparql"),
    ("post", "/models/{model}/sparql"),
    ("get", "/models/{model}/graph"),
    ("get", "/models/{model}/state"),
}
#: the writes, which a store failing underneath answers 503 (and, some, 409)
WRITES = {
    ("put", "/models/{model}"),
    ("delete", "/models/{model}"),
    ("post", "/models/{model}/statements"),
    ("post", "/revisions"),
}
REFUSABLE = {("post", "/models/{model}/statements"), ("post", "/revisions")}

INCONSISTENT = {"add": ["X rdf:type Human", "X rdf:type Table"], "refuse_inconsistent": True}
JSON = {"content-type": "application/json"}
TEXT = {"content-type": "text/plain"}
PNG = {"accept": "image/png"}


@pytest.fixture
def server_settings() -> ServerSettings:
    return ServerSettings(memory=True, max_body_bytes=BODY_LIMIT)


@pytest.fixture
def scene(client: TestClient) -> TestClient:
    response = client.post("/models/myself/statements", json={"add": SCENE})
    assert response.status_code == 200, response.text
    return client


def operations(document: dict[str, Any]) -> Iterator[Operation]:
    for path, item in document["paths"].items():
        for method, operation in item.items():
            yield method, path, operation


def statuses(operation: dict[str, Any]) -> set[int]:
    return {int(status) for status in operation["responses"]}


def has_parameters(operation: dict[str, Any]) -> bool:
    return bool(operation.get("parameters") or operation.get("requestBody"))


@pytest.fixture
def document(app: FastAPI) -> dict[str, Any]:
    return app.openapi()


def _scenario_app(kb: KnowledgeBase, **settings: Any) -> FastAPI:
    """The app of ``oro serve --scenario`` (its description only: no lifespan is run)."""
    return create_app(
        ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml", **settings), kb=kb
    )


# --- the description -------------------------------------------------------------------------


def test_every_error_is_described_with_the_error_schema(document: dict[str, Any]) -> None:
    errors = 0
    for method, path, operation in operations(document):
        for status, response in operation["responses"].items():
            if int(status) < 400:
                continue
            errors += 1
            schema = response["content"]["application/json"]["schema"]
            expected = "SchemaError" if status == "422" else "Error"
            assert schema == {"$ref": f"#/components/schemas/{expected}"}, (method, path, status)
            assert response["description"], (method, path, status)
    assert errors > 50


def test_fastapis_own_validation_error_schema_is_nowhere(document: dict[str, Any]) -> None:
    schemas = document["components"]["schemas"]

    assert "HTTPValidationError" not in schemas
    assert "ValidationError" not in schemas
    assert set(schemas["Error"]["required"]) == {"error", "message", "detail"}
    assert set(schemas["SchemaError"]["required"]) == {"error", "message", "detail"}


def test_every_route_on_a_model_lists_a_bad_name_and_an_unknown_model(
    document: dict[str, Any],
) -> None:
    on_a_model = [(m, p, o) for m, p, o in operations(document) if "{model}" in p]

    assert len(on_a_model) >= 20
    for method, path, operation in on_a_model:
        assert 400 in statuses(operation), (method, path)
        if method != "put":  # creating a model is the one answer that is no 404
            assert 404 in statuses(operation), (method, path)


def test_every_route_with_a_body_lists_413_and_422(document: dict[str, Any]) -> None:
    with_a_body = [(m, p, o) for m, p, o in operations(document) if "requestBody" in o]

    assert len(with_a_body) >= 7
    for method, path, operation in with_a_body:
        assert {413, 422} <= statuses(operation), (method, path)


def test_exactly_the_routes_with_a_body_list_415(document: dict[str, Any]) -> None:
    for method, path, operation in operations(document):
        assert (415 in statuses(operation)) == ("requestBody" in operation), (method, path)


def test_the_geometry_routes_with_a_body_list_415(server_kb: KnowledgeBase) -> None:
    document = _scenario_app(server_kb).openapi()
    geometry = [(m, p, o) for m, p, o in operations(document) if p.startswith("/geometry/")]

    assert len([o for _, _, o in geometry if "requestBody" in o]) >= 5
    for method, path, operation in geometry:
        assert (415 in statuses(operation)) == ("requestBody" in operation), (method, path)


def test_every_route_with_parameters_lists_422(document: dict[str, Any]) -> None:
    for method, path, operation in operations(document):
        assert (422 in statuses(operation)) == has_parameters(operation), (method, path)


def test_every_route_lists_414_and_without_a_token_no_401(document: dict[str, Any]) -> None:
    for method, path, operation in operations(document):
        assert 414 in statuses(operation), (method, path)
        assert 401 not in statuses(operation), (method, path)


def test_with_a_token_every_route_lists_401(server_kb: KnowledgeBase) -> None:
    app = create_app(ServerSettings(memory=True, token=TOKEN), kb=server_kb)

    for method, path, operation in operations(app.openapi()):
        assert 401 in statuses(operation), (method, path)


def test_the_routes_under_the_time_limit_and_the_writes_list_503(
    document: dict[str, Any],
) -> None:
    for method, path, operation in operations(document):
        expected = (method, path) in TIMED | WRITES
        assert (503 in statuses(operation)) == expected, (method, path)


def test_only_the_refusable_writes_list_409(document: dict[str, Any]) -> None:
    for method, path, operation in operations(document):
        assert (409 in statuses(operation)) == ((method, path) in REFUSABLE), (method, path)


def test_the_negotiated_routes_list_406_and_the_sparql_post_415(
    document: dict[str, Any],
) -> None:
    paths = document["paths"]

    for method, path in [("get", "/models/{model}/sparql"), ("post", "/models/{model}/sparql")]:
        assert 406 in statuses(paths[path][method])
    assert 406 in statuses(paths["/models/{model}/graph"]["get"])
    assert 415 in statuses(paths["/models/{model}/sparql"]["post"])


def test_the_geometry_routes_list_their_errors(server_kb: KnowledgeBase) -> None:
    document = _scenario_app(server_kb, token=TOKEN).openapi()
    geometry = [(m, p, o) for m, p, o in operations(document) if p.startswith("/geometry/")]

    assert {p for _, p, _ in geometry} >= {
        "/geometry/frames",
        "/geometry/tell",
        "/geometry/actions",
        "/geometry/state",
        "/geometry/replay",
        "/geometry/play",
    }
    for method, path, operation in geometry:
        # the worker not running is 503; the token, 401; the URL, 414
        assert {401, 414, 503} <= statuses(operation), (method, path)
        if method == "post":
            assert {400, 413, 422} <= statuses(operation), (method, path)


def test_the_stand_alone_workers_routes_list_their_errors() -> None:
    worker = Worker(paper_scenario("paper-fig1").scene, MemorySink())
    document = create_live_app(worker, token=TOKEN).openapi()

    for method, path, operation in operations(document):
        assert {401, 414} <= statuses(operation), (method, path)
        if method == "post":
            assert {400, 413, 415, 422, 502} <= statuses(operation), (method, path)


# --- the answers match it ----------------------------------------------------------------------


#: (the status, the method, the path, the request's keyword arguments): one answer of each kind
ANSWERS: list[tuple[int, str, str, dict[str, Any]]] = [
    (400, "put", "/models/a,b", {}),
    (400, "delete", "/models/myself", {}),
    (404, "delete", "/models/NOBODY", {}),
    (400, "post", "/models/myself/statements", {"json": {"add": ["W_BOX isOn"]}}),
    (404, "post", "/models/NOBODY/statements", {"json": {"add": ["W_BOX isOn TABLE"]}}),
    (409, "post", "/models/myself/statements", {"json": INCONSISTENT}),
    (413, "post", "/models/myself/statements", {"json": {"add": ["W_BOX isOn TABLE"] * 400}}),
    (422, "post", "/models/myself/statements", {"json": {"add": "W_BOX isOn TABLE"}}),
    (400, "post", "/models/myself/statements", {"content": b"\xff\xfe{", "headers": JSON}),
    (400, "post", "/models/myself/find", {"content": b'{"\xff": 1}', "headers": JSON}),
    (415, "post", "/models/myself/statements", {"content": b'{"add": []}', "headers": TEXT}),
    (415, "post", "/models/myself/check", {"content": b'{"statements": []}'}),
    (404, "post", "/revisions", {"json": {"changes": {"NOBODY": {"add": ["W_BOX isOn TABLE"]}}}}),
    (422, "post", "/revisions", {"json": {"changes": {}}}),
    (400, "post", "/models/myself/find", {"json": {"patterns": ["?x isOn"]}}),
    (404, "post", "/models/NOBODY/find", {"json": {"patterns": ["?x isOn ?y"]}}),
    (422, "post", "/models/myself/check", {"json": {"statements": 5}}),
    (404, "get", "/models/myself/about/NOTHING_HERE", {}),
    (422, "get", "/models/myself/classes/W_BOX", {"params": {"direct": "maybe"}}),
    (422, "get", "/models/myself/similarities", {"params": {"a": "W_BOX"}}),
    (404, "get", "/models/NOBODY/lookup", {"params": {"q": "box"}}),
    (404, "get", "/models/NOBODY/consistency", {}),
    (422, "get", "/models/myself/facts", {"params": {"inferred": "2"}}),
    (422, "get", "/models/myself/history", {"params": {"since": "nan"}}),
    (400, "post", "/models/myself/history/find", {"json": {"time": 0, "patterns": ["?x"]}}),
    (422, "post", "/models/myself/discriminate", {"json": {"candidates": [1]}}),
    (400, "get", "/models/myself/sparql", {}),
    (404, "get", "/models/NOBODY/sparql", {"params": {"query": "ASK {}"}}),
    (406, "get", "/models/myself/sparql", {"params": {"query": "ASK {}"}, "headers": PNG}),
    (415, "post", "/models/myself/sparql", {"content": b"ASK {}", "headers": TEXT}),
    (404, "get", "/models/NOBODY/graph", {}),
    (406, "get", "/models/myself/graph", {"headers": PNG}),
]


def _template(document: dict[str, Any], method: str, path: str) -> str:
    """The route ``path`` is a request for (one segment per path parameter)."""
    paths: dict[str, dict[str, Any]] = document["paths"]
    for template, item in paths.items():
        if method in item and re.fullmatch(re.sub(r"\{\w+\}", "[^/]+", template), path):
            return template
    raise AssertionError(f"no route for {method} {path}")


def _schema_of(operation: dict[str, Any], status: int) -> type[BaseModel]:
    ref = operation["responses"][str(status)]["content"]["application/json"]["schema"]["$ref"]
    return {"#/components/schemas/Error": Error, "#/components/schemas/SchemaError": SchemaError}[
        ref
    ]


@pytest.mark.parametrize(
    ("status", "method", "path", "request_args"),
    ANSWERS,
    ids=[f"{status} {method} {path}" for status, method, path, _ in ANSWERS],
)
def test_an_error_answer_is_one_its_route_lists_with_the_body_it_describes(
    scene: TestClient,
    document: dict[str, Any],
    status: int,
    method: str,
    path: str,
    request_args: dict[str, Any],
) -> None:
    response = scene.request(method, path, **request_args)

    assert response.status_code == status, response.text
    operation = document["paths"][_template(document, method, path)][method]
    assert status in statuses(operation)
    assert response.headers["content-type"] == "application/json"
    _schema_of(operation, status).model_validate(response.json())


def test_with_a_token_every_route_answers_a_401_it_describes(server_kb: KnowledgeBase) -> None:
    with TestClient(create_app(ServerSettings(memory=True, token=TOKEN), kb=server_kb)) as c:
        document = c.get("/openapi.json", headers={"Authorization": f"Bearer {TOKEN}"}).json()
        for method, template, operation in operations(document):
            path = re.sub(r"\{\w+\}", "myself", template)
            response = c.request(method, path)
            assert response.status_code == 401, (method, path)
            _schema_of(operation, 401).model_validate(response.json())


# --- the pages --------------------------------------------------------------------------------

#: what a page's HTML loads: its tags' sources, ReDoc's spec-url, Swagger UI's url
_REFERENCE = re.compile(r"""(?:src|href|spec-url)\s*=\s*["']([^"']+)["']|url:\s*'([^']+)'""")
_MEDIA = {
    ".js": "text/javascript",
    ".css": "text/css",
    ".png": "image/png",
    ".json": "application/json",
}


def _references(html: str) -> list[str]:
    return [a or b for a, b in _REFERENCE.findall(html)]


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_a_docs_page_loads_only_what_the_server_serves(client: TestClient, page: str) -> None:
    response = client.get(page)

    assert response.status_code == 200
    html = response.text
    assert "http://" not in html
    assert "https://" not in html
    references = _references(html)
    assert "/openapi.json" in references
    assert len(references) >= 3  # the description, the script, the icon (and Swagger's styles)
    for reference in references:
        assert reference.startswith("/") and not reference.startswith("//"), reference
        served = client.get(reference)
        assert served.status_code == 200, reference
        media = served.headers["content-type"].split(";")[0]
        assert media == _MEDIA[Path(reference).suffix], reference
        assert len(served.content) > 1000, reference


def test_swagger_ui_asks_no_public_validator_for_a_badge(client: TestClient) -> None:
    assert '"validatorUrl": null' in client.get("/docs").text


def test_an_unknown_docs_asset_is_a_404_naming_the_ones_there_are(client: TestClient) -> None:
    response = client.get("/docs/assets/../../../etc/passwd")
    assert response.status_code == 404

    body = client.get("/docs/assets/secrets.txt").json()

    assert body["error"] == "not_found"
    assert "swagger-ui-bundle.js" in body["message"]


def test_with_a_token_the_pages_and_their_assets_need_it(server_kb: KnowledgeBase) -> None:
    with TestClient(create_app(ServerSettings(memory=True, token=TOKEN), kb=server_kb)) as c:
        good = {"Authorization": f"Bearer {TOKEN}"}
        for path in ("/openapi.json", "/docs", "/redoc", "/docs/assets/swagger-ui-bundle.js"):
            assert c.get(path).status_code == 401, path
            assert c.get(path, headers=good).status_code == 200, path
