"""The worker loop: the only stateful part of the geometry side.

For each perception frame: validate and apply it to the robot's world, run the belief algorithm,
compute each present agent's facts from its own view, and push to the sink only what changed
(an unchanged scene sends nothing). A bad frame is refused whole (:class:`InvalidFrame`) and
leaves the worker exactly as it was.

Models: the robot's facts go to ``myself``; each human's to the model named by its id (the
knowledge server creates it when ``PATRICK rdf:type Human`` reaches the robot's model, which the
worker's first push does); with ``settings.belief_depth`` above 1, each chain's
(:mod:`geometry.nested_beliefs`) to the model its chain names (``PATRICK~BOB``:
:func:`contracts.chains.model_id`).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, replace

from contracts.chains import Chain, model_id
from contracts.facts import GEOMETRY_PREDICATES, Fact, ModelFact, is_fact
from geometry.announcements import announce
from geometry.beliefs import (
    AgentView,
    Algorithm,
    belief_view,
)
from geometry.diff import diff
from geometry.exceptions import GeometryError
from geometry.nested_beliefs import (
    ChainBeliefs,
    chains_of,
    initial_chain_beliefs,
    update_chains,
)
from geometry.relations.memos import FactMemos
from geometry.relations.perspective import (
    FrameContext,
    ViewFacts,
    VisibilityPerception,
    mesh_bounds,
    perspective_facts,
)
from geometry.scene.frames import apply_frame
from geometry.scene.scene_boxes import SceneBoxes
from geometry.settings import GeometrySettings
from geometry.sight.raycast import EmbreeRayCaster, RayCaster
from geometry.sight.visibility import Visibility
from geometry.sinks import FactSink
from geometry.types import (
    BeliefState,
    FactChanges,
    Frame,
    Scene,
    Vec3,
    World,
)

_log = logging.getLogger(__name__)

MYSELF = "myself"


@dataclass(frozen=True, slots=True)
class FrameResult:
    """What one frame changed: per model, the facts gained and lost (empty: nothing sent)."""

    time: float
    changes: Mapping[str, FactChanges]


class Worker:
    """The robot's world, every agent's beliefs and each model's facts, frame after frame.

    It owns every cache of the pipeline, each with its invalidation: the prepared
    :class:`~geometry.sight.visibility.Visibility` (prepared again every frame), the belief
    algorithm's perception batches (reset with it), the scene's boxes (one scene per worker) and
    the :class:`~geometry.relations.memos.FactMemos` (keyed by values); each frame's shared
    inputs reach the facts' computation as one
    :class:`~geometry.relations.perspective.FrameContext`.
    """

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
        self._boxes = SceneBoxes(scene.entities, self._bounds)
        #: what the facts' computation remembers from frame to frame
        self._memos = FactMemos()
        self.world: World | None = None
        if self.settings.belief_depth < 1:
            raise GeometryError(
                f"belief_depth is {self.settings.belief_depth}: chains are 1 agent deep at least"
            )
        #: every chain's beliefs, up to ``settings.belief_depth`` agents
        self.chains: ChainBeliefs = initial_chain_beliefs(scene)
        #: each model's facts as last pushed
        self.facts: dict[str, frozenset[ModelFact]] = {}
        #: per model, what each agent looks at in its facts (their ``looksAt`` hysteresis)
        self._looks: dict[str, Mapping[str, str]] = {}
        #: before the first frame, what the models held of the worker's kind of facts
        #: (:meth:`take_over`): the first frame's changes remove what of it no longer holds
        self._taken_over: dict[str, frozenset[ModelFact]] = {}

    def _prepare(self, world: World, previous_world: World | None) -> FrameContext:
        """The frame's placements into the ray caster (and the perception's batches reset);
        the frame's context."""
        self._visibility.prepare(world.objects, self.scene, world.agents, world.containers)
        self._perception.new_frame()
        return FrameContext(
            self.scene,
            world,
            previous_world,
            self.settings,
            self._visibility,
            self._boxes,
            self._memos,
        )

    def _facts_of(self, view: AgentView, model: str, frame: FrameContext) -> ViewFacts:
        """``view``'s facts in ``frame``, with ``model``'s last facts for hysteresis."""
        previous = self.facts.get(model, frozenset())
        return perspective_facts(view, frame, previous, self._looks.get(model))

    @property
    def beliefs(self) -> BeliefState:
        """The first-order beliefs (Algorithm 2's state: the robot's and each agent's)."""
        return self.chains.first

    @beliefs.setter
    def beliefs(self, state: BeliefState) -> None:
        self.chains = ChainBeliefs(first=state, deeper=self.chains.deeper)

    def model_of(self, agent: str) -> str:
        return MYSELF if agent == self.scene.robot else agent

    @property
    def models(self) -> list[str]:
        """The models the worker writes: the robot's (``myself``), each human's, and each
        deeper chain's (``PATRICK~BOB``) up to ``settings.belief_depth``."""
        return sorted(model_id(chain) for chain in chains_of(self.scene, self.depth))

    @property
    def depth(self) -> int:
        """How many agents deep the chains go (``settings.belief_depth``)."""
        return self.settings.belief_depth

    def take_over(self) -> dict[str, frozenset[ModelFact]]:
        """Start from what the models hold, before the first frame: their facts about the
        scene's entities and agents with a geometric predicate
        (:data:`~contracts.facts.GEOMETRY_PREDICATES`, :meth:`FactSink.held`) are what the first
        frame's changes are taken against, so that it removes those that no longer hold. They
        were left by an earlier worker: a replay run before, a worker restarted while the server
        kept its models (durable, or still running). Statements about other things, and the
        other predicates' (what someone told the server), are left alone. The facts themselves
        are a fresh worker's (what was held is no hysteresis's "held before": the same frames
        give the same facts, whoever ran before). Returns what was taken over, by model.

        :raises GeometryError: the worker has taken frames (its facts are its own then)
        """
        if self.world is not None:
            raise GeometryError("take_over comes before the first frame: this worker has facts")
        subjects = self.scene.entities.keys() | self.scene.agents.keys()
        self._taken_over = {
            model: frozenset(f for f in facts if _geometric(f, subjects))
            for model, facts in self.sink.held(self.models).items()
        }
        return dict(self._taken_over)

    def process(self, frame: Frame, *, perceived: World | None = None) -> FrameResult:
        """One perception frame in, the fact changes out (and pushed).

        ``perceived``: the world the frame leads to, ``apply_frame(self.world, frame, ...)``
        (:func:`~geometry.scene.frames.apply_frame`), when the caller built it already (frames
        folded into one, each checked in turn on the way); it is taken as
        it is, not checked again. ``None``: the frame is checked and applied here."""
        if perceived is None:
            perceived = apply_frame(self.world, frame, self.scene, self.settings)
        world = within_the_robots_area(perceived, self.scene)
        context = self._prepare(world, self.world)
        update = update_chains(
            self.chains,
            world,
            self.scene,
            self._perception,
            self.algorithm,
            self.settings,
            self.depth,
        )
        facts = self._facts_of_views(update.views, context)
        after = {model: done.facts for model, done in facts.items()}
        changes = _diff_shared(self._taken_over if self.world is None else self.facts, after)
        self.sink.push(changes)  # raises if the sink fails: nothing below is committed then
        self._taken_over = {}
        self.world = perceived
        self.chains = update.state
        self.facts.update(after)
        self._looks.update({model: done.looks for model, done in facts.items()})
        return FrameResult(world.time, changes)

    def _facts_of_views(
        self, views: Mapping[Chain, AgentView], context: FrameContext
    ) -> dict[str, ViewFacts]:
        """Each present chain's facts, by model. Chains that believe what the robot believes
        (most of them, most of the time), or what another chain does, get the same facts: each
        distinct view is computed once, the robot's first, then by depth (so a first-order
        model's facts are computed as with no deeper chains). Views are compared whole,
        their placements first by identity (a chain that believes what its parent believes has
        its parent's very placements)."""
        facts: dict[str, ViewFacts] = {}
        computed: list[tuple[AgentView, ViewFacts]] = []
        for chain, view in views.items():
            model = model_id(chain)
            same = next(
                (
                    done
                    for seen, done in computed
                    if (seen.placements is view.placements or seen.placements == view.placements)
                    and seen.unknown == view.unknown
                ),
                None,
            )
            if same is None:
                same = self._facts_of(view, model, context)
                computed.append((view, same))
            facts[model] = same
        return facts

    def tell(self, agent: str, obj: str, *, private: bool = False) -> FrameResult:
        """Inform or contradict: the agent now believes the robot's position of ``obj``, and so
        does every chain of the announcement's group (:func:`~geometry.announcements.announce`:
        who heard it, unless it is ``private``, and what each believes the others believe).
        The facts of the chains told that are present are computed again and pushed; a chain
        told while away (the listener away) gets its facts about ``obj`` computed again from
        its new belief, the rest of its model kept as it was when it left."""
        if self.world is None:
            raise GeometryError("nothing perceived yet: there is no position to tell")
        world = within_the_robots_area(self.world, self.scene)
        told = announce(
            self.chains,
            agent,
            obj,
            world,
            self.scene,
            depth=self.depth,
            private=private,
            settings=self.settings,
        )
        views = {
            chain: belief_view(chain[-1], told.state.of(chain, self.scene), world)
            for chain in told.told
        }
        away = {model_id(c) for c in told.told if not told.state.of(c, self.scene).present}
        changes: dict[str, FactChanges] = {}
        if views:
            facts = self._facts_of_views(views, self._prepare(world, None))
            after = {
                model: (
                    _about(obj, done.facts, self.facts.get(model, frozenset()))
                    if model in away
                    else done.facts
                )
                for model, done in facts.items()
            }
            changes = _diff_shared(self.facts, after)
            self.sink.push(changes)  # raises if the sink fails: nothing below is committed then
            self.facts.update(after)
            self._looks.update(
                {model: done.looks for model, done in facts.items() if model not in away}
            )
        self.chains = told.state
        return FrameResult(world.time, changes)


def _about(
    obj: str, computed: frozenset[ModelFact], held: frozenset[ModelFact]
) -> frozenset[ModelFact]:
    """``held`` with its computed facts naming ``obj`` (as subject or object) replaced by
    those of ``computed``: what an absent chain's model holds once it is told of ``obj``."""

    def names(fact: ModelFact) -> bool:
        return is_fact(fact) and obj in (fact[0], fact[2])

    return frozenset(f for f in held if not names(f)) | {f for f in computed if names(f)}


def _geometric(fact: Fact, subjects: Collection[str]) -> bool:
    """Whether a fact is one the worker computes: a geometric predicate's, about one of the
    scene's things."""
    return fact[1] in GEOMETRY_PREDICATES and fact[0] in subjects


def _diff_shared(
    before: Mapping[str, frozenset[ModelFact]], after: Mapping[str, frozenset[ModelFact]]
) -> dict[str, FactChanges]:
    """:func:`~geometry.diff.diff`, computed once for the models that go from the same facts to
    the same facts (the agents that share the robot's view, most of the time; the pairs are
    compared by value, a set's hash computed once)."""
    changes: dict[str, FactChanges] = {}
    done: dict[tuple[frozenset[ModelFact], frozenset[ModelFact]], FactChanges | None] = {}
    for model, facts in after.items():
        old = before.get(model, frozenset())
        key = (old, facts)
        if key not in done:
            done[key] = diff({model: old}, {model: facts}).get(model)
        change = done[key]
        if change is not None:
            changes[model] = change
    return changes


def area_of(position: Vec3, scene: Scene) -> str | None:
    """The area (room) a point is in, if the scene has areas and one holds it."""
    x, y, z = position
    for area in sorted(scene.areas.values(), key=lambda a: a.id):
        lo, hi = area.min_corner, area.max_corner
        if lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1] and lo[2] <= z <= hi[2]:
            return area.id
    return None


def within_the_robots_area(world: World, scene: Scene) -> World:
    """An agent present in another area than the robot's does not notice what happens in the
    robot's: for the beliefs and the facts it is away (``present`` false)."""
    if not scene.areas or scene.robot not in world.agents:
        return world
    here = area_of(world.agents[scene.robot].body.position, scene)
    agents = {
        agent: (
            replace(state, present=False)
            if state.present
            and agent != scene.robot
            and area_of(state.body.position, scene) != here
            else state
        )
        for agent, state in world.agents.items()
    }
    return replace(world, agents=agents)
