"""A model's whole state, asserted and inferred facts apart: now, or as it was at a past time.

What a viewer shows beside its scene, and what it compares between two models: one read gives
every fact with whether it was told or derived. ``revision`` is the last revision committed
before the facts were read: every change of a later revision (``WS /revisions``) applies on
top of them.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query
from pydantic import BaseModel, ConfigDict

from api import terms
from api.deps import KB, Runner
from api.responses import errors

router = APIRouter(tags=["history"])


class ModelState(BaseModel):
    model_config = ConfigDict(frozen=True)

    model: str
    #: the time asked for (epoch seconds), ``None`` for now
    time: float | None
    #: the last revision committed when the facts were read (now), or at ``time``
    revision: int
    #: the facts told to the model (sorted statements)
    asserted: list[str]
    #: the facts the reasoner derives from them, not asserted (sorted statements)
    inferred: list[str]


@router.get(
    "/models/{model}/state",
    summary="Every fact of the model, asserted and inferred apart: now, or at `time`",
    description="With `time` the inferences are re-derived from what the model held then "
    "(on a worker thread: past the server's query time limit it is 503); a `time` before what "
    "the history keeps is 400, naming its horizon.",
    responses=errors(
        (400, "a time before the history's horizon, or not a model name"),
        404,
        422,
        (503, "past the server's query time limit"),
    ),
)
async def model_state(
    model: str,
    kb: KB,
    runner: Runner,
    time: Annotated[
        float | None, Query(allow_inf_nan=False, description="epoch seconds (default: now)")
    ] = None,
) -> ModelState:
    if time is None:
        revision = kb.revision
        asserted = kb.facts(model=model, inferred=False)
        every = kb.facts(model=model)
        held = set(asserted)
        inferred = [t for t in every if t not in held]
    else:
        at = time
        past_asserted, past_inferred = await runner.run(
            lambda: kb.facts_at(at, model=model), "state at a time"
        )
        asserted, inferred = list(past_asserted), list(past_inferred)
        entries = kb.history(model=model, until=at)
        revision = entries[-1].revision if entries else 0
    return ModelState(
        model=model,
        time=time,
        revision=revision,
        asserted=terms.statements(asserted),
        inferred=terms.statements(inferred),
    )
