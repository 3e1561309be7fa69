"""Asking a model: ``find`` (solutions of patterns) and ``check`` (do statements hold)."""

from __future__ import annotations

from fastapi import APIRouter

from api import terms
from api.deps import KB, Runner
from api.schemas import CheckRequest, CheckResult, FindRequest, FindResult

router = APIRouter(tags=["queries"])


@router.post(
    "/models/{model}/find",
    summary="Every solution of the patterns (and filters), inferences included",
    description="Runs on a worker thread; past the server's query time limit it is 503.",
)
async def find(model: str, request: FindRequest, kb: KB, runner: Runner) -> FindResult:
    rows = await runner.run(
        lambda: kb.find(request.patterns, vars=request.vars, filters=request.filters, model=model),
        "find",
    )
    return FindResult(results=[terms.binding(row) for row in rows])


def _may_have_variables(statements: list[str]) -> bool:
    """Cheap and conservative: only a text with ``?`` or ``*`` can hold a variable or a
    wildcard (a ground check is a set lookup in the core, not worth a thread hop)."""
    return any("?" in s or "*" in s for s in statements)


@router.post(
    "/models/{model}/check",
    summary="Whether every statement (patterns allowed) holds, inferences included",
)
async def check(model: str, request: CheckRequest, kb: KB, runner: Runner) -> CheckResult:
    if _may_have_variables(request.statements):
        holds = await runner.run(lambda: kb.check(request.statements, model=model), "check")
    else:
        holds = kb.check(request.statements, model=model)
    return CheckResult(holds=holds)
