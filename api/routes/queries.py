"""Asking a model: ``find`` (solutions of patterns) and ``check`` (do statements hold)."""

from __future__ import annotations

from fastapi import APIRouter, Response

from api.deps import Core
from api.inline_budget import within_budget
from api.lean import LeanRoute
from api.responses import IN_A_QUERY_PROCESS, errors
from api.results_json import results_json
from api.schemas import CheckRequest, CheckResult, FindRequest, FindResult
from oro_server.exceptions import QueryTimeout
from oro_server.types import Term

router = APIRouter(tags=["queries"])
#: the hot route: its request handled by :class:`~api.lean.LeanRoute`
hot_router = APIRouter(tags=["queries"], route_class=LeanRoute)
#: what a find and a check may answer besides their result
_ANSWERS = errors(
    400,
    (404, "no such model"),
    413,
    422,
    *IN_A_QUERY_PROCESS,
)


@hot_router.post(
    "/models/{model}/find",
    response_model=FindResult,
    responses=_ANSWERS,
    summary="Every solution of the patterns (and filters), inferences included",
    description=(
        "Answered in memory when it is quick; a find with filters, or one that takes longer"
        " than the inline budget, runs in its own process; past the server's query time limit"
        " it is cut and answered 503. Past the size limits (patterns, filters) it is 400."
    ),
)
async def find(model: str, request: FindRequest, core: Core) -> Response:
    kb, settings = core.kb, core.settings
    if not request.filters:
        try:
            budget_s = settings.inline_query_budget_s
            rows = within_budget(
                lambda: kb.find(
                    request.patterns, vars=request.vars, model=model, budget_s=budget_s
                ),
                budget_s,
            )
            return _found(rows)
        except QueryTimeout:
            pass  # too long for the event loop: the store's engine takes it, in a process
    prepared = kb.prepare_find(
        request.patterns, vars=request.vars, filters=request.filters, model=model
    )
    content = await core.processes.run(lambda: bytes(_found(prepared()).body), "find", core.client)
    return Response(content, media_type="application/json")


def _found(rows: list[dict[str, Term]]) -> Response:
    # the response model's shape, sent as is: no second validation on this hot path
    return Response(results_json(rows), media_type="application/json")


def _may_have_variables(statements: list[str]) -> bool:
    """Cheap and conservative: only a text with ``?`` or ``*`` can hold a variable or a
    wildcard (a ground check is a set lookup in the core, not worth a thread hop)."""
    return any("?" in s or "*" in s for s in statements)


@router.post(
    "/models/{model}/check",
    summary="Whether every statement (patterns allowed) holds, inferences included",
    responses=_ANSWERS,
)
async def check(model: str, request: CheckRequest, core: Core) -> CheckResult:
    kb, settings = core.kb, core.settings
    budget = settings.inline_query_budget_s if _may_have_variables(request.statements) else None
    try:
        return CheckResult(holds=kb.check(request.statements, model=model, budget_s=budget))
    except QueryTimeout:
        pass  # too long for the event loop: the store's engine takes it, in a process
    prepared = kb.prepare_check(request.statements, model=model)
    answer = await core.processes.run(lambda: b"1" if prepared() else b"0", "check", core.client)
    return CheckResult(holds=answer == b"1")
