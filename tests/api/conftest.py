"""Fixtures for the wire: the real app in-process, and the real app on a loopback socket."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import pytest
import uvicorn
from fastapi import FastAPI
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings


@pytest.fixture
def server_settings() -> ServerSettings:
    return ServerSettings(memory=True)


@pytest.fixture
def server_kb() -> Iterator[KnowledgeBase]:
    with KnowledgeBase(CoreSettings()) as kb:
        yield kb


@pytest.fixture
def app(server_settings: ServerSettings, server_kb: KnowledgeBase) -> FastAPI:
    return create_app(server_settings, kb=server_kb)


@pytest.fixture
def client(app: FastAPI) -> Iterator[TestClient]:
    """The real app in-process (lifespan run), over httpx."""
    with TestClient(app) as c:
        yield c


class LiveServer:
    """The app served by uvicorn on a free loopback port, in a background thread."""

    def __init__(self, app: FastAPI) -> None:
        config = uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning", lifespan="on")
        self.server = uvicorn.Server(config)
        self._thread = threading.Thread(target=self.server.run, daemon=True)

    def __enter__(self) -> LiveServer:
        self._thread.start()
        started = threading.Event()
        for _ in range(1000):  # bounded: up to ~10 s
            if self.server.started:
                started.set()
                break
            self._thread.join(0.01)
        if not started.is_set():
            raise RuntimeError("uvicorn did not start within 10 s")
        return self

    @property
    def port(self) -> int:
        sockets = self.server.servers[0].sockets
        port: int = sockets[0].getsockname()[1]
        return port

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def __exit__(self, *exc: object) -> None:
        self.server.should_exit = True
        self._thread.join(10)


@pytest.fixture
def live_server(app: FastAPI) -> Iterator[LiveServer]:
    with LiveServer(app) as server:
        yield server
