"""The error answers in the API description: each route lists every status it can answer.

A route's decorator says which errors it can give, ``responses=errors(400, 404, 422)``, each
described once in a table (:data:`DESCRIPTIONS`, or a server's own, given as ``descriptions``)
and answered with the error schema (:class:`~serving.error_schemas.Error`; a 422 with
:class:`~serving.error_schemas.SchemaError`, whose ``detail`` names each wrong field). A route
with a reason of its own for a status gives it as ``(status, description)``. An app adds what
every route may answer (:func:`app_wide`: 414, and 401 when the server has a token), and 415 on
every route that takes a JSON body (:func:`describe_json_bodies`: the body limit answers it, for
the routes :func:`serving.body_limit.takes_json_body` finds). Which error maps to which status
is :mod:`serving.errors`'s; this module only describes them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any, Final

from fastapi.routing import APIRoute
from fastapi.utils import create_model_field
from starlette.routing import BaseRoute

from contracts.limits import MAX_URL_BYTES
from serving.body_limit import takes_json_body
from serving.error_schemas import Error, SchemaError

Responses = dict[int | str, dict[str, Any]]

#: what each status means, for any server of the project
DESCRIPTIONS: Final[Mapping[int, str]] = {
    400: "the request is wrong (`detail` names what and where)",
    401: "no token, or not the server's (`Authorization: Bearer <token>`)",
    404: "nothing by that name",
    406: "no format the Accept header takes",
    409: "refused by the state the request would change",
    413: "the request body is over the server's limit",
    414: f"the URL is over the server's limit ({MAX_URL_BYTES:,} bytes)",
    415: "a body of a media type the route does not take (`detail` names the one given, or"
    " none, and the ones accepted)",
    422: "the request does not fit its schema: each problem names its field",
    502: "the server behind this one refused (`detail` names its answer)",
    503: "not now: past a time limit, or nothing running to answer (`detail` says which)",
}


def errors(
    *statuses: int | tuple[int, str], descriptions: Mapping[int, str] = DESCRIPTIONS
) -> Responses:
    """The ``responses=`` of a route that can answer ``statuses`` (a status, or a status and
    the route's own description of it; the others described by ``descriptions``)."""
    described: Responses = {}
    for given in statuses:
        status, description = given if isinstance(given, tuple) else (given, descriptions[given])
        model = SchemaError if status == 422 else Error
        described[status] = {"model": model, "description": description}
    return described


def app_wide(protected: bool, descriptions: Mapping[int, str] = DESCRIPTIONS) -> Responses:
    """What every route of a server on :class:`~serving.http_protocol.HttpProtocol` may answer
    (``oro serve``, ``oro worker --listen``), whatever the route: 414 (a URL over the
    HTTP layer's limit, :mod:`serving.http_protocol`), and 401 when the server has a token."""
    statuses = (401, 414) if protected else (414,)
    return errors(*statuses, descriptions=descriptions)


#: the 415 of a route that takes JSON (:class:`~serving.body_limit.BodyLimit` answers it)
JSON_BODY_415: Final = (
    415,
    "a body that is not `application/json` (or `application/*+json`), or one without"
    " Content-Type: `detail` names the one given and the ones accepted",
)


def describe_json_bodies(routes: Iterable[BaseRoute]) -> None:
    """Add the 415 to the description of every route among ``routes`` (a router's own, before
    the app includes it) that takes a JSON body. Idempotent; a route's own 415 is kept."""
    status, description = JSON_BODY_415
    for route in routes:
        if not takes_json_body(route) or not isinstance(route, APIRoute):
            continue
        if status in route.responses:
            continue
        # a new dict: a route's may be shared with others
        route.responses = {**route.responses, status: {"model": Error, "description": description}}
        # FastAPI reads each response's schema from the fields it made of them when the route
        # was made: the new one's is made as it makes them
        route.response_fields = {
            **route.response_fields,
            status: create_model_field(
                name=f"Response_{status}_{route.unique_id}", type_=Error, mode="serialization"
            ),
        }
