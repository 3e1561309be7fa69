"""The dependencies routes declare with ``Annotated``: the knowledge base, the query runner."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from api.runner import QueryRunner
from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase


def _kb(request: Request) -> KnowledgeBase:
    kb: KnowledgeBase = request.app.state.kb
    return kb


def _runner(request: Request) -> QueryRunner:
    runner: QueryRunner = request.app.state.runner
    return runner


def _settings(request: Request) -> ServerSettings:
    settings: ServerSettings = request.app.state.settings
    return settings


KB = Annotated[KnowledgeBase, Depends(_kb)]
Runner = Annotated[QueryRunner, Depends(_runner)]
Settings = Annotated[ServerSettings, Depends(_settings)]
