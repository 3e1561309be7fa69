"""Hot routes answered ahead of FastAPI's routing answer as FastAPI answers them."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi import APIRouter, FastAPI, Response
from fastapi.testclient import TestClient

from api.hot_paths import HotApp, HotPaths
from api.lean import LeanRoute, json_response
from api.schemas import FindRequest
from api.settings import ServerSettings
from oro_server.exceptions import UnknownModel
from serving import errors
from serving.body_limit import BodyLimit
from tests.api.test_lean import BODIES

CALLS: list[str] = []
#: the body limit of the app whose hot routes are answered first
MAX_BYTES = 1000


async def find(model: str, request: FindRequest) -> Response:
    CALLS.append(model)
    if model == "NOBODY":
        raise UnknownModel(model)
    if model == "BROKEN":
        raise RuntimeError("a bug")
    return json_response({"model": model, "patterns": request.patterns})


def _app(first: bool = False) -> FastAPI:
    """``find`` as FastAPI routes it (``/fastapi``) and as a hot path (``/hot``): through the
    :class:`HotPaths` middleware, or (``first``) answered by :class:`HotApp` ahead of FastAPI's
    own layers, through the app's middleware; with a body limit either way."""
    app = HotApp() if first else FastAPI()
    errors.install(app)
    app.state.settings = ServerSettings(memory=True)
    plain = APIRouter(prefix="/fastapi")
    plain.add_api_route("/{model}/find", find, methods=["POST"])
    hot = APIRouter(route_class=LeanRoute)
    hot.add_api_route("/hot/{model}/find", find, methods=["POST"])
    app.include_router(plain)
    app.include_router(hot)
    routes = [r for r in hot.routes if isinstance(r, LeanRoute)]
    if isinstance(app, HotApp):
        app.answer_first(routes)
    else:
        app.add_middleware(HotPaths, routes=routes, exception_handlers=app.exception_handlers)
    app.add_middleware(BodyLimit, max_bytes=MAX_BYTES)  # outside the hot paths, as in the app
    return app


@pytest.fixture(scope="module", params=["middleware", "first"])
def client(request: pytest.FixtureRequest) -> Iterator[TestClient]:
    with TestClient(_app(request.param == "first"), raise_server_exceptions=False) as c:
        yield c


def test_ahead_of_fastapi_the_apps_middleware_still_holds(client: TestClient) -> None:
    CALLS.clear()
    big = json.dumps({"patterns": ["?x isOn TABLE" * 100]}).encode()
    headers = {"content-type": "application/json"}

    answers = [
        client.post(f"/{prefix}/W_BOX/find", content=big, headers=headers)
        for prefix in ("fastapi", "hot")
    ]

    assert [a.status_code for a in answers] == [413, 413]
    assert answers[0].json() == answers[1].json()
    assert CALLS == []


def _answers(
    client: TestClient, model: str, body: bytes | None, headers: dict[str, str]
) -> list[tuple[int, Any]]:
    answers = []
    for prefix in ("fastapi", "hot"):
        response = client.post(f"/{prefix}/{model}/find", content=body, headers=headers)
        # an error's detail may name the path: the same but for the prefix
        answers.append(
            (response.status_code, json.loads(response.text.replace(f"/{prefix}/", "/")))
        )
    return answers


@pytest.mark.parametrize(("name", "body", "headers"), BODIES, ids=[b[0] for b in BODIES])
def test_a_hot_path_answers_every_body_as_fastapi_does(
    client: TestClient, name: str, body: bytes | None, headers: dict[str, str]
) -> None:
    fastapi, hot = _answers(client, "W_BOX", body, headers)

    assert hot == fastapi


def test_a_core_error_is_mapped_by_the_apps_handlers(client: TestClient) -> None:
    body = json.dumps({"patterns": ["?x isOn TABLE"]}).encode()

    fastapi, hot = _answers(client, "NOBODY", body, {"content-type": "application/json"})

    assert hot == fastapi
    assert hot[0] == 404
    assert hot[1]["error"] == "unknown_model"


def test_a_bug_is_a_500_as_from_any_route(client: TestClient) -> None:
    response = client.post("/hot/BROKEN/find", json={"patterns": ["?x isOn TABLE"]})

    assert response.status_code == 500


def test_another_method_or_path_is_left_to_fastapi(client: TestClient) -> None:
    CALLS.clear()

    wrong_method = client.get("/hot/W_BOX/find")
    trailing_slash = client.post(
        "/hot/W_BOX/find/", json={"patterns": ["?x isOn TABLE"]}, follow_redirects=False
    )

    assert wrong_method.status_code == 405
    assert trailing_slash.status_code == 307  # FastAPI's redirect, not an answer
    assert CALLS == []
