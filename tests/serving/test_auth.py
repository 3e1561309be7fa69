"""With a token, the guard refuses every request and websocket without it (401, before any
routing), and lets through those that carry it."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse

from serving.auth import UNAUTHORIZED_MESSAGE, token_matches
from tests.serving.conftest import TOKEN

WITH_TOKEN = {"authorization": f"Bearer {TOKEN}"}


@pytest.mark.parametrize(
    ("method", "path"), [("GET", "/thing"), ("GET", "/nowhere"), ("DELETE", "/thing")]
)
def test_without_the_token_any_path_and_method_is_401(
    guarded: TestClient, method: str, path: str
) -> None:
    response = guarded.request(method, path)

    assert response.status_code == 401
    assert response.headers["www-authenticate"] == "Bearer"
    assert response.json() == {
        "error": "unauthorized",
        "message": UNAUTHORIZED_MESSAGE,
        "detail": {},
    }


def test_with_the_token_the_request_is_routed(guarded: TestClient) -> None:
    assert guarded.get("/thing", headers=WITH_TOKEN).json() == {"thing": "here"}
    assert guarded.get("/nowhere", headers=WITH_TOKEN).status_code == 404


def test_a_websocket_without_the_token_is_refused_with_401(guarded: TestClient) -> None:
    with pytest.raises(WebSocketDenialResponse) as denied, guarded.websocket_connect("/socket"):
        pass

    assert denied.value.status_code == 401


def test_a_websocket_with_the_token_is_accepted(guarded: TestClient) -> None:
    with guarded.websocket_connect("/socket", headers=WITH_TOKEN) as socket:
        assert socket.receive_json() == {"hello": True}


@pytest.mark.parametrize(
    ("token", "authorization", "matches"),
    [
        (None, None, True),
        ("", "anything", True),
        ("t", None, False),
        ("t", "Bearer t", True),
        ("t", "bearer   t  ", True),
        ("t", "Basic t", False),
        ("t", "Bearer u", False),
        ("t", "Bearer", False),
    ],
)
def test_the_scheme_is_bearer_in_any_case_and_the_token_exact(
    token: str | None, authorization: str | None, matches: bool
) -> None:
    assert token_matches(token, authorization) is matches
