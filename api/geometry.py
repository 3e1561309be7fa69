"""``oro serve --scenario FILE``: the geometry worker embedded in the server, on its own models.

With a scenario (``--scenario``, or ``ORO_SCENARIO``: a scenario file, or the name of a shipped
one such as ``paper-fig1``), the server's start-up loads it, makes a
:class:`~geometry.worker.Worker` that pushes into the server's knowledge base
(:class:`~api.geometry_sink.KnowledgeBaseSink`) and replays the scenario's story through it (the
static facts of its scene come with the first frame): the models then hold what the story leads
to. The live endpoints of :mod:`worker.live` are mounted under ``/geometry``, behind the
server's token like every route:

    POST /geometry/frames   a perception frame in, each model's fact changes out
    WS   /geometry/frames   the same, one frame per text message
    POST /geometry/tell     inform / contradict an agent
    GET  /geometry/state    the last frame's time, the frames applied, who is present
    POST /geometry/replay   the story again from its start, optionally ``{"until": STEP}`` (the
                            step's name): what the worker pushed so far is retracted first
    POST /geometry/actions  scenario mode: an agent's action (go_to, pick, throw) simulated as
                            perception would report it (:mod:`geometry.simulation.scenario_mode`)
    POST /geometry/play     ``{"step": STEP}``: that step of the story played now, its frames
                            re-timed to follow the worker's last one (the gaps between them
                            kept); answered like a frame (the net changes); an unknown step is
                            400 ``geometry_error`` naming it and listing the steps

Live frames carry on from the story: their times must not go back before its last frame's.
A demo plays the story up to a point (``/replay``), then runs a plan's actions (``/actions``)
and the story's scripted moments between them (``/play``).
Without a scenario none of this exists (the server imports no geometry at all).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict
from starlette.requests import HTTPConnection

from api.auth import websocket_allowed
from api.geometry_sink import KnowledgeBaseSink
from api.responses import errors
from api.routes.scene import scene_router
from api.scene_watch import SceneWatch
from api.settings import ServerSettings
from contracts.errors import OroError, Unavailable
from geometry.beliefs import Algorithm
from geometry.exceptions import GeometryError, InvalidScenario
from geometry.scenario.loader import Scenario, Step, load_scenario, shipped_scenario
from geometry.settings import GeometrySettings
from geometry.sight.kernels import KERNELS
from geometry.simulation.actions import ActionSettings
from geometry.simulation.scenario_mode import PlayIn
from geometry.types import FactChanges
from geometry.worker import FrameResult, Worker
from oro_server.grammar import parse_statement
from oro_server.kb import KnowledgeBase
from worker.live import FrameOut, LiveWorker, frame_out, live_router

__all__ = ["EmbeddedGeometry", "PlayIn", "ReplayIn", "ReplayOut", "router", "scenario_path"]

_log = logging.getLogger(__name__)


def scenario_path(value: Path) -> Path:
    """The scenario file ``value`` names: a path, or the name of a shipped scenario
    (``paper-fig1``, see :data:`geometry.scenario.loader.SCENARIOS_DIR`)."""
    shipped = shipped_scenario(str(value))
    if not value.exists() and shipped is not None:
        return shipped
    return value


def check_scenario(value: Path, max_statement_chars: int) -> str | None:
    """What is wrong with the scenario ``value`` names (``None``: it loads, and each of its
    facts is a statement the knowledge base takes, at most ``max_statement_chars`` long)."""
    try:
        scenario = load_scenario(scenario_path(value))
    except InvalidScenario as error:
        return error.message
    except OSError as error:
        return f"{value}: {error.strerror or error}"
    for index, entity in enumerate(scenario.scene.entities.values()):
        for fact in entity.facts:
            try:
                parse_statement(fact, max_chars=max_statement_chars)
            except OroError as error:
                return f"{scenario.path}: entities[{index}].facts: {error.message}"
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
    """The scenario, its worker (on its thread) and the sink into the server's models.

    ``algorithm``: the worker's (Algorithm 2 by default; with Algorithm 1 the simulated actions
    still follow what each agent really believes, see :mod:`geometry.simulation.scenario_mode`);
    ``actions``: the simulated actions' settings."""

    def __init__(
        self,
        scenario: Scenario,
        kb: KnowledgeBase,
        *,
        algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS,
        actions: ActionSettings | None = None,
    ) -> None:
        self.scenario = scenario
        self.sink = KnowledgeBaseSink(kb)
        self.algorithm = algorithm
        #: the sight-ray kernels the worker casts with (compiled, or their numpy twins)
        self.sight_kernels = KERNELS
        #: the chains go as deep as the server's models may (``--belief-depth``)
        self.settings = GeometrySettings(belief_depth=kb.settings.belief_depth)
        worker = Worker(scenario.scene, self.sink, settings=self.settings, algorithm=algorithm)
        self.live = LiveWorker(worker, actions=actions)
        #: the believed poses over the frames (``GET /geometry/world``)
        self.watch = SceneWatch()
        self.live.observers.append(self.watch.observe)

    @classmethod
    async def start(
        cls,
        settings: ServerSettings,
        kb: KnowledgeBase,
        *,
        algorithm: Algorithm | None = None,
    ) -> EmbeddedGeometry:
        """Load ``settings.scenario`` and replay its story into ``kb``; ``algorithm``: the
        worker's (default: by ``settings.geometry_beliefs``, Algorithm 2 unless false)."""
        assert settings.scenario is not None
        if algorithm is None:
            algorithm = (
                Algorithm.DISTINCT_BELIEFS if settings.geometry_beliefs else Algorithm.SIMPLE
            )
        scenario = load_scenario(scenario_path(settings.scenario))
        if scenario.scene.robot != settings.robot_id:
            _log.warning(
                "the scenario's robot is %s, the server's %s: the robot's facts go to `myself`",
                scenario.scene.robot,
                settings.robot_id,
            )
        geometry = cls(scenario, kb, algorithm=algorithm)
        try:
            await geometry.replay()
        except BaseException:
            geometry.close()
            raise
        return geometry

    def _index(self, name: str, field: str) -> int:
        """The index of the story's step ``name``; a :class:`GeometryError` naming the request's
        ``field`` and listing the steps when there is none."""
        names = [step.name for step in self.scenario.steps]
        if name not in names:
            raise GeometryError(
                f"{self.scenario.name} has no step {name!r} (its steps: {', '.join(names)})",
                field=field,
                step=name,
                steps=names,
            )
        return names.index(name)

    def _steps(self, until: str | None) -> list[Step]:
        steps = list(self.scenario.steps)
        if until is None:
            return steps
        return steps[: self._index(until, "until") + 1]

    async def replay(self, until: str | None = None) -> ReplayOut:
        """Retract what the worker pushed, then replay the story (up to the step ``until``)
        through a new worker, which then takes the live frames; it takes over what the models
        hold (:meth:`~geometry.worker.Worker.take_over`: what a server's earlier run left in a
        durable store, and no longer holds, goes at its first frame)."""
        steps = self._steps(until)

        def run(old: Worker) -> ReplayOut:
            self.sink.push({m: FactChanges(removed=f) for m, f in old.facts.items() if f})
            worker = Worker(
                self.scenario.scene, self.sink, settings=self.settings, algorithm=self.algorithm
            )
            # what an earlier run left (a durable store keeps the last server's): the first
            # frame removes what of it no longer holds
            worker.take_over()
            frames = self.live.restart(worker, (frame for step in steps for frame in step.frames))
            return ReplayOut(
                scenario=self.scenario.name,
                steps=[step.name for step in steps],
                frames=frames,
                time=None if worker.world is None else worker.world.time,
            )

        return await self.live.run(run)

    async def play(self, name: str) -> FrameResult:
        """The story's step ``name`` played now (see :meth:`LiveWorker.play`)."""
        step = self.scenario.steps[self._index(name, "step")]
        return await self.live.play(step.frames)

    def close(self) -> None:
        self.live.close()


def _embedded(connection: HTTPConnection) -> EmbeddedGeometry:
    geometry: EmbeddedGeometry | None = getattr(connection.app.state, "geometry", None)
    if geometry is None:
        raise Unavailable("the geometry worker is not running")
    return geometry


_STEP_ERRORS = errors(
    (400, "the scenario has no such step (`detail`: `field`, `steps`)"),
    413,
    422,
    (503, "the geometry worker is not running"),
)


def router(settings: ServerSettings, dependencies: Sequence[Any] = ()) -> APIRouter:
    """The ``/geometry`` routes (the app mounts them with its prefix); ``dependencies``: of the
    HTTP routes (the token check; the websocket checks the token itself)."""
    routes = live_router(
        lambda connection: _embedded(connection).live,
        dependencies=dependencies,
        authorize=websocket_allowed,
        max_message_bytes=settings.max_ws_message_bytes,
        max_json_depth=settings.max_json_depth,
        max_waiting_frames=settings.max_ws_waiting_frames,
    )

    @routes.post(
        "/replay",
        dependencies=list(dependencies),
        summary="Replay the scenario's story from its start (up to a step), afresh",
        responses=_STEP_ERRORS,
    )
    async def replay(request: Request, given: ReplayIn | None = None) -> ReplayOut:
        return await _embedded(request).replay(None if given is None else given.until)

    @routes.post(
        "/play",
        response_model=FrameOut,
        dependencies=list(dependencies),
        summary="Play one step of the scenario's story now (re-timed to follow the last frame)",
        responses=_STEP_ERRORS,
    )
    async def play(given: PlayIn, request: Request) -> JSONResponse:
        return JSONResponse(frame_out(await _embedded(request).play(given.step)))

    routes.include_router(
        scene_router(
            lambda connection: (
                _embedded(connection).live,
                _embedded(connection).watch,
                _embedded(connection).scenario.name,
            ),
            dependencies,
        )
    )
    return routes
