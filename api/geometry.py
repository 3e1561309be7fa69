"""``oro serve --scenario FILE``: the geometry worker embedded in the server, on its own models.

With a scenario (``--scenario``, or ``ORO_SCENARIO``: a scenario file, or the name of a shipped
one such as ``paper-fig1``), the server's start-up loads it, makes a
:class:`~geometry.worker.Worker` that pushes into the server's knowledge base
(:class:`~geometry.sinks.KnowledgeBaseSink`) and replays the scenario's story through it (the
static facts of its scene come with the first frame): the models then hold what the story leads
to. The live endpoints of :mod:`geometry.live` are mounted under ``/geometry``, behind the
server's token like every route:

    POST /geometry/frames   a perception frame in, each model's fact changes out
    WS   /geometry/frames   the same, one frame per text message
    POST /geometry/tell     inform / contradict an agent
    GET  /geometry/state    the last frame's time, the frames applied, who is present
    POST /geometry/replay   the story again from its start, optionally ``{"until": STEP}`` (the
                            step's name): what the worker pushed so far is retracted first

Live frames carry on from the story: their times must not go back before its last frame's.
Without a scenario none of this exists (the server imports no geometry at all).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Request
from pydantic import BaseModel, ConfigDict
from starlette.requests import HTTPConnection

from api.auth import websocket_allowed
from api.errors import ApiError
from api.settings import ServerSettings
from geometry.exceptions import GeometryError, InvalidScenario
from geometry.live import LiveWorker, live_router
from geometry.scenario import SCENARIOS_DIR, Scenario, Step, load_scenario
from geometry.sinks import KnowledgeBaseSink
from geometry.types import FactChanges
from geometry.worker import Worker
from oro_server.kb import KnowledgeBase

__all__ = ["EmbeddedGeometry", "ReplayIn", "ReplayOut", "router", "scenario_path"]

_log = logging.getLogger(__name__)


def scenario_path(value: Path) -> Path:
    """The scenario file ``value`` names: a path, or the name of a shipped scenario
    (``paper-fig1``, see :data:`geometry.scenario.SCENARIOS_DIR`)."""
    shipped = SCENARIOS_DIR / f"{value}.yaml"
    if not value.exists() and value.parent == Path() and shipped.is_file():
        return shipped
    return value


def check_scenario(value: Path) -> str | None:
    """What is wrong with the scenario ``value`` names (``None``: it loads)."""
    try:
        load_scenario(scenario_path(value))
    except InvalidScenario as error:
        return error.message
    except OSError as error:
        return f"{value}: {error.strerror or error}"
    return None


class ReplayIn(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    #: the last step to replay (default: the whole story)
    until: str | None = None


class ReplayOut(BaseModel):
    scenario: str
    #: the steps replayed, in order
    steps: list[str]
    frames: int
    #: the last frame's time
    time: float | None


class EmbeddedGeometry:
    """The scenario, its worker (on its thread) and the sink into the server's models."""

    def __init__(self, scenario: Scenario, kb: KnowledgeBase) -> None:
        self.scenario = scenario
        self.sink = KnowledgeBaseSink(kb)
        self.live = LiveWorker(Worker(scenario.scene, self.sink))

    @classmethod
    async def start(cls, settings: ServerSettings, kb: KnowledgeBase) -> EmbeddedGeometry:
        """Load ``settings.scenario`` and replay its story into ``kb``."""
        assert settings.scenario is not None
        scenario = load_scenario(scenario_path(settings.scenario))
        if scenario.scene.robot != settings.robot_id:
            _log.warning(
                "the scenario's robot is %s, the server's %s: the robot's facts go to `myself`",
                scenario.scene.robot,
                settings.robot_id,
            )
        geometry = cls(scenario, kb)
        try:
            await geometry.replay()
        except BaseException:
            geometry.close()
            raise
        return geometry

    def _steps(self, until: str | None) -> list[Step]:
        steps = list(self.scenario.steps)
        if until is None:
            return steps
        names = [step.name for step in steps]
        if until not in names:
            raise GeometryError(
                f"{self.scenario.name} has no step {until!r} (its steps: {', '.join(names)})",
                field="until",
                steps=names,
            )
        return steps[: names.index(until) + 1]

    async def replay(self, until: str | None = None) -> ReplayOut:
        """Retract what the worker pushed, then replay the story (up to the step ``until``)
        through a new worker, which then takes the live frames."""
        steps = self._steps(until)

        def run(old: Worker) -> ReplayOut:
            self.sink.push({m: FactChanges(removed=f) for m, f in old.facts.items() if f})
            worker = Worker(self.scenario.scene, self.sink)
            frames = 0
            for step in steps:
                for frame in step.frames:
                    worker.process(frame)
                    frames += 1
            self.live.replace(worker, frames)
            return ReplayOut(
                scenario=self.scenario.name,
                steps=[step.name for step in steps],
                frames=frames,
                time=None if worker.world is None else worker.world.time,
            )

        return await self.live.run(run)

    def close(self) -> None:
        self.live.close()


def _embedded(connection: HTTPConnection) -> EmbeddedGeometry:
    geometry: EmbeddedGeometry | None = getattr(connection.app.state, "geometry", None)
    if geometry is None:
        raise ApiError(503, "unavailable", "the geometry worker is not running")
    return geometry


def router(settings: ServerSettings, dependencies: Sequence[Any] = ()) -> APIRouter:
    """The ``/geometry`` routes (the app mounts them with its prefix); ``dependencies``: of the
    HTTP routes (the token check; the websocket checks the token itself)."""
    routes = live_router(
        lambda connection: _embedded(connection).live,
        dependencies=dependencies,
        authorize=websocket_allowed,
        max_message_bytes=settings.max_ws_message_bytes,
    )

    @routes.post(
        "/replay",
        dependencies=list(dependencies),
        summary="Replay the scenario's story from its start (up to a step), afresh",
    )
    async def replay(request: Request, given: ReplayIn | None = None) -> ReplayOut:
        return await _embedded(request).replay(None if given is None else given.until)

    return routes
