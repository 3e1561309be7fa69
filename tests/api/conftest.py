"""Fixtures for the wire: the real app in-process, and the real app on a loopback socket."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from api.app import create_app
from api.background import BackgroundServer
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


#: the real app on a loopback port (the tests' name for it)
LiveServer = BackgroundServer


@pytest.fixture
def live_server(app: FastAPI) -> Iterator[LiveServer]:
    with LiveServer(app) as server:
        yield server
