"""Several finds, over several models, answered at one revision: ``POST /finds``.

What a client reading many models at once needs (every agent's beliefs, :mod:`clients.beliefs`):
finds sent one by one may each see another revision, since a frame revises every model between
two of them. Here every answer is the same revision's, the server's last, nothing written in
between (:meth:`~oro_server.kb.KnowledgeBase.find_each`), and the answer says which.

Each find is answered as ``POST /models/{model}/find`` answers it: in memory when it is quick;
a batch with filters, or one whose finds together take longer than the inline budget (one
find's: the event loop is held no longer than by one find; a budget lost to waiting for a CPU
is tried once more, :mod:`api.inline_budget`), is answered whole by a query process, forked
at one revision, cut at the query time limit (503). Nothing is answered unless everything is: a
find that does not fit the schema is a 422, one whose patterns do not parse a 400, one whose
model is not there a 404 (not a model name: a 400), each naming the find's place
(``body.finds.3.model``).
"""

from __future__ import annotations

from fastapi import APIRouter, Response

from api.deps import Core
from api.inline_budget import within_budget
from api.responses import IN_A_QUERY_PROCESS, errors
from api.results_json import results_json
from api.schemas import FindsRequest, FindsResult
from oro_server.exceptions import QueryTimeout
from oro_server.find_batch import Answers, Find

router = APIRouter(tags=["queries"])

#: how the answers name a find: its place in the body, as a 422 names a field
_WHERE = "body.finds"


@router.post(
    "/finds",
    response_model=FindsResult,
    responses=errors(
        (
            400,
            "a find's patterns do not parse, or its model is not a model name (`detail`:"
            " `field`, `body.finds.3.patterns`, and `find`, its index)",
        ),
        (404, "a find's model does not exist (`detail`: `field`, `body.finds.3.model`)"),
        413,
        422,
        *IN_A_QUERY_PROCESS,
    ),
    summary="Several finds, each in its model, all answered at one revision (the server's last)",
    description=(
        "Each find is `{model, patterns, vars?, filters?}`; the answer is `{revision, results}`,"
        " `results[i]` what `POST /models/{model}/find` would answer for the i-th find at that"
        " revision. No write commits between the answers. One bad find answers nothing: its"
        " error names it (`body.finds.3.model`)."
    ),
)
async def finds(request: FindsRequest, core: Core) -> Response:
    kb, settings = core.kb, core.settings
    batch = [Find(f.model, f.patterns, f.vars, f.filters) for f in request.finds]
    if not any(f.filters for f in batch):
        budget_s = settings.inline_query_budget_s
        try:
            answers = within_budget(
                lambda: kb.find_each(batch, budget_s=budget_s, where=_WHERE), budget_s
            )
            return _answered(answers)
        except QueryTimeout:
            pass  # too long for the event loop: the store's engine takes it all, in a process
    prepared = kb.prepare_find_each(batch, where=_WHERE)
    content = await core.processes.run(
        lambda: bytes(_answered(prepared()).body), "finds", core.client
    )
    return Response(content, media_type="application/json")


def _answered(answers: Answers) -> Response:
    # the response model's shape, sent as is: each find's answer the bytes its own route sends
    results = b",".join(results_json(rows) for rows in answers.results)
    content = b'{"revision":%d,"results":[%b]}' % (answers.revision, results)
    return Response(content, media_type="application/json")
