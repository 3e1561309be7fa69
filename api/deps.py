"""The dependencies routes declare with ``Annotated``: the knowledge base, the query runner.

They are ``async`` so FastAPI runs them on the loop: a plain ``def`` dependency costs a
thread hop per request."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request

from api.runner import QueryRunner
from api.settings import ServerSettings
from oro_server.kb import KnowledgeBase


async def _kb(request: Request) -> KnowledgeBase:
    kb: KnowledgeBase = request.app.state.kb
    return kb


async def _runner(request: Request) -> QueryRunner:
    runner: QueryRunner = request.app.state.runner
    return runner


async def _settings(request: Request) -> ServerSettings:
    settings: ServerSettings = request.app.state.settings
    return settings


@dataclass(frozen=True, slots=True)
class Services:
    """Everything a query route needs, as one dependency (one to solve per request, not three:
    on the hot path each dependency costs tens of microseconds)."""

    kb: KnowledgeBase
    runner: QueryRunner
    settings: ServerSettings


async def _services(request: Request) -> Services:
    state = request.app.state
    return Services(state.kb, state.runner, state.settings)


KB = Annotated[KnowledgeBase, Depends(_kb)]
Core = Annotated[Services, Depends(_services)]
Runner = Annotated[QueryRunner, Depends(_runner)]
Settings = Annotated[ServerSettings, Depends(_settings)]
