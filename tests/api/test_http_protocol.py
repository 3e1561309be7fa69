"""What the HTTP layer of ``oro serve`` refuses before the app sees it is a JSON error too."""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Iterator

import httpx
import pytest
import uvicorn
from fastapi import FastAPI

from api.background import BackgroundServer
from api.cli import uvicorn_config
from api.settings import ServerSettings
from contracts.limits import MAX_URL_BYTES
from serving.error_schemas import Error


class CliServer(BackgroundServer):
    """The app on uvicorn as :func:`api.cli.serve` configures it (its HTTP protocol)."""

    def __init__(self, app: FastAPI, settings: ServerSettings) -> None:
        self.server = uvicorn.Server(uvicorn_config(app, settings.model_copy(update={"port": 0})))
        self._thread = threading.Thread(target=self.server.run, daemon=True)


@pytest.fixture
def served(app: FastAPI, server_settings: ServerSettings) -> Iterator[CliServer]:
    server = CliServer(app, server_settings)
    with server:
        yield server


def _exchange(served: CliServer, request: bytes) -> tuple[bytes, bytes]:
    """The head and the body of the answer to raw ``request`` bytes (clients refuse to send
    some of these requests at all)."""
    with socket.create_connection(("127.0.0.1", served.port), timeout=10) as raw:
        raw.sendall(request)
        answer = b""
        while chunk := raw.recv(65536):
            answer += chunk
    head, _, body = answer.partition(b"\r\n\r\n")
    return head, body


def _get_of_url_length(size: int) -> bytes:
    path = b"/models/myself/lookup?q="
    url = path + b"a" * (size - len(path))
    return b"GET " + url + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"


def test_a_url_over_the_limit_is_a_414_naming_the_limit(served: CliServer) -> None:
    head, payload = _exchange(served, _get_of_url_length(MAX_URL_BYTES + 1))

    assert head.startswith(b"HTTP/1.1 414 ")
    assert b"content-type: application/json" in head.lower()
    body = Error.model_validate(json.loads(payload))
    assert body.error == "uri_too_long"
    assert body.detail == {"limit_bytes": MAX_URL_BYTES, "size_bytes": MAX_URL_BYTES + 1}


def test_a_url_at_the_limit_reaches_the_app(served: CliServer) -> None:
    head, payload = _exchange(served, _get_of_url_length(MAX_URL_BYTES))

    # the app's own answer: the query parameter is over its length
    assert head.startswith(b"HTTP/1.1 422 ")
    assert json.loads(payload)["error"] == "schema"


def test_bytes_that_are_not_http_are_a_400_json_error_and_the_server_goes_on(
    served: CliServer,
) -> None:
    head, payload = _exchange(served, b"\x00\x01 not http at all\r\n\r\n")

    assert head.startswith(b"HTTP/1.1 400 ")
    assert b"content-type: application/json" in head.lower()
    assert Error.model_validate(json.loads(payload)).error == "bad_request"
    assert httpx.get(f"{served.url}/health", timeout=10).status_code == 200
