"""Changing a model (add, remove, update: one atomic revision), and reading its facts."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, Final

from fastapi import APIRouter, Response

from api import terms
from api.deps import KB
from api.lean import LeanRoute, json_response
from api.responses import errors
from api.schemas import (
    Consistency,
    Facts,
    InconsistencyOut,
    RevisionRequest,
    RevisionResult,
    StatementsRequest,
)
from oro_server.types import Edit, Revision, Triple

router = APIRouter(tags=["statements"])
#: the hot routes (a client's writes; the geometry worker's, at every frame): their requests
#: handled by :class:`~api.lean.LeanRoute`
hot_router = APIRouter(tags=["statements"], route_class=LeanRoute)


def targets(model: str) -> str | list[str]:
    """A write's ``{model}``: one id, ``all``, or several ids joined by commas."""
    names = model.split(",")
    return names[0] if len(names) == 1 else names


#: how many statements' texts :func:`statement_texts` remembers before it starts again
_KEPT: Final = 1 << 16
_TEXTS: dict[Triple, str] = {}


def statement_texts(triples: Iterable[Triple]) -> list[str]:
    """:func:`api.terms.statements`, each triple's text remembered: a revision's answer
    names the same statements as the events and finds around it."""
    texts = []
    for triple in triples:
        text = _TEXTS.get(triple)
        if text is None:
            if len(_TEXTS) >= _KEPT:
                _TEXTS.clear()
            text = _TEXTS[triple] = terms.statement(triple)
        texts.append(text)
    texts.sort()
    return texts


def revision_result(revision: Revision) -> dict[str, Any]:
    """The answer of a revision, as plain data in :class:`RevisionResult`'s shape and key order
    (what the model would serialise, without building it on this hot path)."""
    return {
        "revision": revision.number,
        "created_models": list(revision.created_models),
        "changes": {
            change.model: {
                "added": statement_texts(change.asserted.added),
                "removed": statement_texts(change.asserted.removed),
                "inferred_added": statement_texts(change.inferred.added),
                "inferred_removed": statement_texts(change.inferred.removed),
            }
            for change in revision.changes
        },
    }


@hot_router.post(
    "/models/{model}/statements",
    response_model=RevisionResult,
    responses=errors(
        400, (404, "no such model"), 409, 413, 422, (503, "the store failed underneath")
    ),
    summary="Remove, add and update statements in one atomic revision",
    description="`{model}`: a model id, `all`, or ids joined by commas (`myself,PATRICK`). "
    "A statement that does not parse changes nothing (400 naming it); with "
    "`refuse_inconsistent`, a change making a model inconsistent changes nothing (409).",
)
async def revise(model: str, request: StatementsRequest, kb: KB) -> Response:
    revision = kb.revise(
        add=request.add,
        remove=request.remove,
        update=request.update,
        models=targets(model),
        lifespan_s=request.lifespan,
        memory=request.memory,
        refuse_inconsistent=request.refuse_inconsistent,
    )
    # built as the response model, sent as is: no second validation on this hot path
    return json_response(revision_result(revision))


@hot_router.post(
    "/revisions",
    response_model=RevisionResult,
    responses=errors(
        400, (404, "no such model"), 409, 413, 422, (503, "the store failed underneath")
    ),
    summary="A different edit for each model, in one atomic revision",
    description="What the geometry worker sends after a frame: each agent's model gets its own "
    "fact changes. One bad statement anywhere changes nothing (400 naming the model and field).",
)
async def revise_each(request: RevisionRequest, kb: KB) -> Response:
    revision = kb.revise_each(
        {
            name: Edit(add=edit.add, remove=edit.remove, update=edit.update)
            for name, edit in request.changes.items()
        },
        refuse_inconsistent=request.refuse_inconsistent,
    )
    return json_response(revision_result(revision))


@router.get(
    "/models/{model}/consistency",
    summary="The OWL RL inconsistencies of a model, if any",
    responses=errors((400, "not a model name"), (404, "no such model"), 422),
)
async def consistency(model: str, kb: KB) -> Consistency:
    problems = kb.inconsistencies(model=model)
    return Consistency(
        consistent=not problems,
        inconsistencies=[
            InconsistencyOut(rule=p.rule, message=p.message, statements=terms.statements(p.triples))
            for p in problems
        ],
    )


@router.get(
    "/models/{model}/facts",
    summary="A model's facts: asserted, and inferred ones unless `inferred=false`",
    responses=errors((400, "not a model name"), (404, "no such model"), 422),
)
async def facts(model: str, kb: KB, inferred: bool = True) -> Facts:
    return Facts(statements=terms.statements(kb.facts(model=model, inferred=inferred)))
