"""With a token: a browser's websocket carries it as a subprotocol, and the viewer's files are
open (the page asks for the token); nothing else is."""

from __future__ import annotations

import base64
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse

from api.app import create_app
from api.settings import ServerSettings

TOKEN = "s3cret-token"


def bearer(token: str) -> str:
    return "oro.bearer." + base64.urlsafe_b64encode(token.encode()).decode().rstrip("=")


@pytest.fixture
def guarded() -> Iterator[TestClient]:
    with TestClient(create_app(ServerSettings(memory=True, token=TOKEN))) as client:
        yield client


@pytest.mark.parametrize("path", ["/events", "/revisions"])
def test_the_bearer_subprotocol_opens_a_websocket(guarded: TestClient, path: str) -> None:
    with guarded.websocket_connect(path, subprotocols=["other", bearer(TOKEN)]) as socket:
        assert socket.accepted_subprotocol == bearer(TOKEN)


@pytest.mark.parametrize("path", ["/events", "/revisions"])
def test_a_wrong_token_in_the_subprotocol_is_refused(guarded: TestClient, path: str) -> None:
    with (
        pytest.raises(WebSocketDenialResponse) as refused,
        guarded.websocket_connect(path, subprotocols=[bearer("wrong")]),
    ):
        pass  # pragma: no cover - refused before
    assert refused.value.status_code == 401


def test_the_subprotocol_is_no_token_for_http(guarded: TestClient) -> None:
    response = guarded.get("/health", headers={"Sec-WebSocket-Protocol": bearer(TOKEN)})

    assert response.status_code == 401


def test_the_viewer_s_files_are_open_and_nothing_else(guarded: TestClient) -> None:
    assert guarded.get("/viewer/").status_code == 200
    assert guarded.head("/viewer/index.html").status_code == 200
    assert guarded.post("/viewer/index.html").status_code == 401
    assert guarded.get("/viewerx").status_code == 401
    assert guarded.get("/models").status_code == 401
