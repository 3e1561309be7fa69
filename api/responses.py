"""The knowledge server's error answers in its API description (:mod:`serving.responses`).

A route's decorator says which errors it can give, ``responses=errors(400, 404, 422)``; the
statuses whose meaning is the knowledge server's own (a statement that does not parse, no such
model, a change refused as inconsistent, the query time limit) are described here, the others
as every server of the project describes them (:data:`serving.responses.DESCRIPTIONS`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Final

from serving import responses
from serving.responses import Responses

DESCRIPTIONS: Final[Mapping[int, str]] = {
    **responses.DESCRIPTIONS,
    400: "the request is wrong: a statement, pattern or filter that does not parse or cannot be"
    " stored, a bad argument or model name (`detail` names which and where)",
    404: "no such model, or no such term in it",
    409: "refused with `refuse_inconsistent`: the change makes a model inconsistent",
    413: "the request body is over the server's limit (`ORO_MAX_BODY_BYTES`)",
    503: "past the server's query time limit (`ORO_QUERY_TIMEOUT_S`), or the store failed",
}

#: what a route whose query may run in a query process answers besides its own errors
IN_A_QUERY_PROCESS: Final[tuple[tuple[int, str], ...]] = (
    (500, "the query's process crashed (the server goes on serving)"),
    (
        503,
        "past the server's query time limit (`ORO_QUERY_TIMEOUT_S`), or waited past it for a"
        " query process",
    ),
)


def errors(*statuses: int | tuple[int, str]) -> Responses:
    """The ``responses=`` of a knowledge-server route that can answer ``statuses`` (a status,
    or a status and the route's own description of it)."""
    return responses.errors(*statuses, descriptions=DESCRIPTIONS)


def app_wide(protected: bool) -> Responses:
    """What every route of the knowledge server may answer (:func:`serving.responses.app_wide`)."""
    return responses.app_wide(protected, DESCRIPTIONS)
