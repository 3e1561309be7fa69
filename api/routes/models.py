"""Health and the models themselves: list, create, delete."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response, status

from api.deps import KB
from api.responses import errors
from api.schemas import Health, ModelCreated, ModelDeleted, ModelList

router = APIRouter(tags=["models"])


@router.get("/health", summary="Whether the server answers, with its size and last revision")
async def health(kb: KB, request: Request) -> Health:
    # an empty change is no revision: it answers the number of the last one
    return Health(models=len(kb.models()), revision=kb.revision, version=request.app.version)


@router.get(
    "/models",
    summary="Every model: `myself` first, then the agents' and their chains', each with its chain",
)
async def list_models(kb: KB) -> ModelList:
    chains = kb.chains()
    return ModelList(models=list(chains), chains={m: list(c) for m, c in chains.items()})


@router.put(
    "/models/{model}",
    status_code=status.HTTP_201_CREATED,
    summary="Create an empty model (201); 200 with `created: false` if it exists",
    responses={
        200: {"model": ModelCreated, "description": "The model already existed"},
        **errors((400, "not a model name"), 422, (503, "the store failed underneath")),
    },
)
async def create_model(model: str, kb: KB, response: Response) -> ModelCreated:
    created = bool(kb.create_model(model).created_models)
    if not created:
        response.status_code = status.HTTP_200_OK
    return ModelCreated(model=model, created=created)


@router.delete(
    "/models/{model}",
    summary="Forget an agent's model (not the robot's own), and every chain naming the agent",
    responses=errors(
        (400, "`myself` (the robot's own model), or not a model name"),
        404,
        422,
        (503, "the store failed underneath"),
    ),
)
async def delete_model(model: str, kb: KB) -> ModelDeleted:
    kb.delete_model(model)
    return ModelDeleted(model=model, deleted=True)
