"""A bare app on the shared plumbing, none of the knowledge server's: the errors answered as
:mod:`serving.errors` maps them, behind the body limit, the token guard and HEAD-as-GET."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi import FastAPI, WebSocket
from fastapi.testclient import TestClient
from pydantic import BaseModel

from contracts.errors import Conflict, OroError, Unavailable
from serving import errors
from serving.auth import TokenGuard
from serving.body_limit import BodyLimit
from serving.head import HeadAsGet

TOKEN = "s3cret"
MAX_BYTES = 200
MAX_DEPTH = 4


class Note(BaseModel):
    text: str


def bare_app(token: str | None = None) -> FastAPI:
    app = FastAPI()
    errors.install(app)
    app.add_middleware(BodyLimit, max_bytes=MAX_BYTES, max_json_depth=MAX_DEPTH)
    if token:
        app.add_middleware(TokenGuard, token=token)
    app.add_middleware(HeadAsGet)

    @app.get("/thing")
    async def thing() -> dict[str, str]:
        return {"thing": "here"}

    @app.post("/notes")
    async def note(note: Note) -> dict[str, str]:
        return {"got": note.text}

    @app.put("/raw")
    async def raw() -> dict[str, str]:
        return {"raw": "taken"}

    @app.get("/refused/{which}")
    async def refused(which: str) -> None:
        raise {
            "conflict": Conflict("the thing is taken", thing="T"),
            "later": Unavailable("not now"),
            "plain": OroError("something broke"),
        }[which]

    @app.websocket("/socket")
    async def socket(websocket: WebSocket) -> None:
        await websocket.accept()
        await websocket.send_json({"hello": True})
        await websocket.close()

    return app


@pytest.fixture
def client() -> Iterator[TestClient]:
    with TestClient(bare_app(), raise_server_exceptions=False) as test_client:
        yield test_client


@pytest.fixture
def guarded() -> Iterator[TestClient]:
    with TestClient(bare_app(TOKEN), raise_server_exceptions=False) as test_client:
        yield test_client
