"""A route's error answers in the API description: each status described once, in the error
schema, a route's own description kept, a server's own table used where it gives one."""

from __future__ import annotations

from fastapi import FastAPI
from pydantic import BaseModel

from serving.error_schemas import Error, SchemaError
from serving.responses import DESCRIPTIONS, app_wide, describe_json_bodies, errors


def test_each_status_is_described_with_the_error_schema() -> None:
    described = errors(400, (503, "no worker"), 422)

    assert described == {
        400: {"model": Error, "description": DESCRIPTIONS[400]},
        503: {"model": Error, "description": "no worker"},
        422: {"model": SchemaError, "description": DESCRIPTIONS[422]},
    }


def test_a_server_may_describe_a_status_its_own_way() -> None:
    assert errors(404, descriptions={404: "no such model"})[404]["description"] == "no such model"


def test_every_route_may_answer_414_and_401_with_a_token() -> None:
    assert sorted(app_wide(protected=False)) == [414]
    assert sorted(app_wide(protected=True)) == [401, 414]


class Note(BaseModel):
    text: str


def test_a_route_that_takes_json_is_described_with_its_415() -> None:
    app = FastAPI()

    @app.post("/notes")
    async def note(note: Note) -> None: ...

    @app.get("/thing")
    async def thing() -> None: ...

    describe_json_bodies(app.router.routes)
    paths = app.openapi()["paths"]

    assert "415" in paths["/notes"]["post"]["responses"]
    assert "415" not in paths["/thing"]["get"]["responses"]
