"""The worker loop: the only stateful part of the geometry side.

For each perception frame: validate and apply it to the robot's world, run the belief algorithm,
compute each present agent's facts from its own view, and push to the sink only what changed
(an unchanged scene sends nothing). A bad frame is refused whole (:class:`InvalidFrame`) and
leaves the worker exactly as it was.

Models: the robot's facts go to ``myself``; each human's to the model named by its id (the
knowledge server creates it when ``PATRICK rdf:type Human`` reaches the robot's model, which the
worker's first push does).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from geometry.beliefs import Algorithm, agent_view, initial_beliefs, tell, update_beliefs
from geometry.diff import diff
from geometry.exceptions import GeometryError
from geometry.frames import apply_frame
from geometry.perspective import VisibilityPerception, mesh_bounds, perspective_facts
from geometry.raycast import EmbreeRayCaster, RayCaster
from geometry.settings import GeometrySettings
from geometry.sinks import FactSink
from geometry.types import BeliefState, FactChanges, Frame, Pose, Scene, Statement, World
from geometry.visibility import Visibility

_log = logging.getLogger(__name__)

MYSELF = "myself"


@dataclass(frozen=True, slots=True)
class FrameResult:
    """What one frame changed: per model, the facts gained and lost (empty: nothing sent)."""

    time: float
    changes: Mapping[str, FactChanges]


class Worker:
    def __init__(
        self,
        scene: Scene,
        sink: FactSink,
        *,
        settings: GeometrySettings | None = None,
        algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS,
        caster: Callable[[], RayCaster] = EmbreeRayCaster,
    ) -> None:
        self.scene = scene
        self.sink = sink
        self.settings = settings or GeometrySettings()
        self.algorithm = algorithm
        self._visibility = Visibility(self.settings, caster)
        self._perception = VisibilityPerception(self._visibility)
        self._bounds = mesh_bounds(scene)
        self.world: World | None = None
        self.beliefs: BeliefState = initial_beliefs(scene)
        #: each model's facts as last pushed
        self.facts: dict[str, frozenset[Statement]] = {}

    def model_of(self, agent: str) -> str:
        return MYSELF if agent == self.scene.robot else agent

    def process(self, frame: Frame) -> FrameResult:
        """One perception frame in, the fact changes out (and pushed)."""
        world = apply_frame(self.world, frame, self.scene, self.settings)
        self._visibility.prepare(world.objects, self.scene, world.agents)
        update = update_beliefs(self.beliefs, world, self.scene, self._perception, self.algorithm)
        facts: dict[str, frozenset[Statement]] = {}
        # agents that believe what the robot believes (most of them, most of the time) get the
        # same facts: each distinct view is computed once, the robot's first
        computed: dict[
            tuple[frozenset[tuple[str, Pose]], frozenset[str]], frozenset[Statement]
        ] = {}
        robot_first = sorted(update.views.items(), key=lambda kv: kv[0] != self.scene.robot)
        for agent, view in robot_first:
            model = self.model_of(agent)
            key = (frozenset(view.placements.items()), view.unknown)
            if key not in computed:
                computed[key] = perspective_facts(
                    view,
                    world,
                    self.scene,
                    self._visibility,
                    self.facts.get(model, frozenset()),
                    self.world,
                    self.settings,
                    self._bounds,
                )
            facts[model] = computed[key]
        changes = diff(self.facts, facts)
        self.sink.push(changes)  # raises if the sink fails: nothing below is committed then
        self.world = world
        self.beliefs = update.state
        self.facts.update(facts)
        return FrameResult(world.time, changes)

    def tell(self, agent: str, obj: str) -> FrameResult:
        """Inform or contradict: the agent now believes the robot's position of ``obj``."""
        if self.world is None:
            raise GeometryError("nothing perceived yet: there is no position to tell")
        beliefs = tell(self.beliefs, agent, obj, self.world)
        view = agent_view(beliefs, agent, self.world, self.scene)
        model = self.model_of(agent)
        changes: dict[str, FactChanges] = {}
        state = self.world.agents.get(agent)
        if state is not None and state.present:
            self._visibility.prepare(self.world.objects, self.scene, self.world.agents)
            new = perspective_facts(
                view,
                self.world,
                self.scene,
                self._visibility,
                self.facts.get(model, frozenset()),
                None,
                self.settings,
                self._bounds,
            )
            changes = diff(self.facts, {model: new})
            self.sink.push(changes)
            self.facts[model] = new
        self.beliefs = beliefs
        return FrameResult(self.world.time, changes)
