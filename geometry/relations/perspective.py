"""``agent.computeFacts(objects)``: the symbolic facts of one agent's model, from its view.

The facts an agent's model holds are computed with the objects placed where *that agent*
believes they are (:class:`~geometry.beliefs.AgentView`): spatial relations between things,
directions and reach relative to every present agent (the static entities' ``isOn`` / ``isIn``
too: the same in every view, kept by :meth:`~geometry.scene.scene_boxes.SceneBoxes.static_facts`
until one moves), what each present agent sees and looks at, what moves, and
``X hasKnownLocation false`` for what it knows it does not know. Static facts (what each thing
is, its colour: :class:`~contracts.facts.SceneStatement`) are in every model.

A frame's shared inputs come in one :class:`FrameContext`, built by the owner of the frames
(the :class:`~geometry.worker.Worker`), with the caches it owns: the prepared
:class:`~geometry.sight.visibility.Visibility`, the scene's boxes and the
:class:`~geometry.relations.memos.FactMemos`. What those remember changes no answer.
:func:`perspective_facts` is pure given the context: each view's facts, and what each agent
looks at in them (the next frame's hysteresis of ``looksAt``: :class:`ViewFacts`).
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from contracts.facts import Fact, ModelFact, Predicate, SceneStatement, is_fact
from geometry.beliefs import AgentView
from geometry.relations.agent_relative import agent_relative_statements, motion_facts
from geometry.relations.memos import FactMemos
from geometry.relations.spatial import float_rows, spatial_facts_of, static_spatial_facts
from geometry.scene.boxes import Box
from geometry.scene.meshes import mesh_data
from geometry.scene.scene_boxes import SceneBoxes
from geometry.settings import GeometrySettings
from geometry.sight.gaze import nearest_in_cones
from geometry.sight.visibility import Visibility
from geometry.types import (
    AgentState,
    MeshShape,
    Pose,
    Scene,
    World,
)


@dataclass(frozen=True, slots=True)
class FrameContext:
    """What every view's facts share in one frame: the scene, the robot's world now and at the
    frame before (for motion; ``None``: no motion), the settings, and the caches of the owner of
    the frames (the visibility prepared for ``world``, the scene's local boxes, the memos)."""

    scene: Scene
    world: World
    previous_world: World | None
    settings: GeometrySettings
    visibility: Visibility
    scene_boxes: SceneBoxes
    memos: FactMemos

    @classmethod
    def fresh(
        cls,
        scene: Scene,
        world: World,
        visibility: Visibility,
        settings: GeometrySettings,
        *,
        previous_world: World | None = None,
    ) -> FrameContext:
        """A context with caches of its own (the scene's boxes made here, empty memos): the
        same facts as a worker's, for a caller that owns no frames."""
        boxes = SceneBoxes(scene.entities, mesh_bounds(scene))
        return cls(scene, world, previous_world, settings, visibility, boxes, FactMemos())


class ViewFacts(NamedTuple):
    """One view's facts, and what each present agent looks at in them (agent -> thing)."""

    facts: frozenset[ModelFact]
    looks: Mapping[str, str]


def static_facts(scene: Scene) -> frozenset[ModelFact]:
    """What every model holds whatever happens: the class of each thing and agent (and
    ``MovableObject`` for what is belief-tracked), and the statements the scene gives about
    them, as :class:`~contracts.facts.SceneStatement` (every frame asks again:
    :meth:`~geometry.relations.memos.FactMemos.static_facts` remembers them for the last
    scene)."""
    facts: set[ModelFact] = set()
    for entity in scene.entities.values():
        facts.add(SceneStatement(f"{entity.id} rdf:type {entity.cls}"))
        if entity.movable:
            facts.add(SceneStatement(f"{entity.id} rdf:type MovableObject"))
        facts.update(SceneStatement(statement) for statement in entity.facts)
    for agent in scene.agents.values():
        facts.add(SceneStatement(f"{agent.id} rdf:type {agent.cls}"))
    return frozenset(facts)


def looks_in(facts: frozenset[ModelFact]) -> dict[str, str]:
    """``A -> X`` for each fact ``A looksAt X`` of ``facts`` (the later one in iteration order
    for two of one ``A``)."""
    looks = Predicate.LOOKS_AT
    return {f[0]: f[2] for f in facts if is_fact(f) and f[1] is looks}


def mesh_bounds(scene: Scene) -> dict[str, Box]:
    """The local bounds of every mesh-shaped entity (box shapes need none)."""
    out: dict[str, Box] = {}
    for entity in scene.entities.values():
        if isinstance(entity.shape, MeshShape):
            vertices = mesh_data(entity.shape, entity.id).vertices
            lo, hi = vertices.min(axis=0), vertices.max(axis=0)
            out[entity.id] = (
                (float(lo[0]), float(lo[1]), float(lo[2])),
                (float(hi[0]), float(hi[1]), float(hi[2])),
            )
    return out


_Batch = tuple[Mapping[str, Pose], AgentState, dict[str, float]]


class VisibilityPerception:
    """The belief algorithm's :class:`~geometry.beliefs.Perception`, through ray casting.

    The algorithm asks about one object at a time, each time with the same placements (the
    robot's positions, or one agent's model): the first question about some placements answers
    every object those placements hold, or only the ones placed away from the prepared
    placements (an agent's distinct positions), in one batch of rays; the others are answered
    from it. Batches last until :meth:`new_frame` (the worker calls it after each
    :meth:`Visibility.prepare`).
    """

    def __init__(self, visibility: Visibility) -> None:
        self.visibility = visibility
        #: agent -> this frame's batches: (the placements, the state, object -> share), found
        #: by the placements' value (the very mapping first, as the algorithm passes it again)
        self._batches: dict[str, list[_Batch]] = {}
        #: whether this frame's batch for every present agent at the prepared placements is done
        self._everyone = False
        #: that batch's shares of the agents it was not asked for: agent -> (its state, its
        #: shares), each handed out once, as that agent's batch (what it would get again)
        self._others: dict[str, tuple[AgentState, dict[str, float]]] = {}
        #: the shares are asked up to the enter threshold: whether an object is seen is the
        #: exact share's answer (see :meth:`Visibility.visible_shares`)
        self._up_to = visibility.settings.visible_share.enter

    def new_frame(self) -> None:
        """Forget the batches (the prepared placements changed)."""
        self._batches.clear()
        self._everyone = False
        self._others.clear()

    def sees_at(
        self,
        agent: str,
        state: AgentState,
        obj: str,
        pose: Pose,
        placements: Mapping[str, Pose],
    ) -> bool:
        placed = placements.get(obj)
        if placed is not pose and placed != pose:  # not asked by the algorithm: no batch
            return self.visibility.visible_at(agent, state, obj, pose, placements)
        share = self._shares_at(agent, state, placements, [obj])[obj]
        return share >= self._up_to  # not seen before: the enter threshold

    def sees_all(
        self,
        agent: str,
        state: AgentState,
        objects: Sequence[str],
        placements: Mapping[str, Pose],
    ) -> frozenset[str]:
        shares = self._shares_at(agent, state, placements, objects)
        # not seen before: the enter threshold (share >= enter, each share looked up in C)
        seen = map(self._up_to.__le__, map(shares.__getitem__, objects))
        return frozenset(itertools.compress(objects, seen))

    def _shares_at(
        self,
        agent: str,
        state: AgentState,
        placements: Mapping[str, Pose],
        objects: Sequence[str],
    ) -> dict[str, float]:
        """The batch of shares for the agent at these placements, with ``objects`` in it."""
        batches = self._batches.setdefault(agent, [])
        batch = next((b for b in batches if b[0] is placements), None)
        if batch is None:
            batch = next((b for b in batches if b[0] == placements), None)
        if batch is None or (batch[1] is not state and batch[1] != state):
            if batch is not None:
                batches.remove(batch)
            batch = (placements, state, self._batch(agent, state, placements))
            batches.append(batch)
        shares = batch[2]
        if not shares.keys() >= set(objects):  # most often all are in the batch
            # those outside it (a chain's world: objects at the prepared poses, other
            # occluders), asked at once
            missing = [obj for obj in dict.fromkeys(objects) if obj not in shares]
            shares.update(
                self.visibility.visible_shares(agent, state, missing, placements, up_to=self._up_to)
            )
        return shares

    def _batch(
        self, agent: str, state: AgentState, placements: Mapping[str, Pose]
    ) -> dict[str, float]:
        """For the prepared placements: the shares of everything placed, for every present
        agent at once (the visibility facts of the views that agree with the robot's find them
        remembered). For other placements: the agent's shares of the movable objects placed
        away from the prepared placements."""
        visibility = self.visibility
        prepared = visibility.placements
        if placements is prepared or placements == prepared:
            kept = self._others.pop(agent, None)
            if kept is not None and (kept[0] is state or kept[0] == state):
                return kept[1]  # what visible_shares would give again, from the frame's memo
            targets = sorted(placements)
            present = visibility.present
            if not self._everyone and present.get(agent) == state:
                self._everyone = True  # the others' shares are remembered from now on
                others = [(a, s, targets) for a, s in present.items() if a != agent]
                mine, *rest = visibility.visible_shares_many(
                    [(agent, state, targets), *others], placements, up_to=self._up_to
                )
                self._others = {
                    a: (s, shares) for (a, s, _), shares in zip(others, rest, strict=True)
                }
                return mine
            return visibility.visible_shares(agent, state, targets, placements, up_to=self._up_to)
        entities = visibility.scene.entities
        targets = [i for i, p in placements.items() if entities[i].movable and prepared.get(i) != p]
        return visibility.visible_shares(agent, state, targets, placements, up_to=self._up_to)


def perspective_facts(
    view: AgentView,
    frame: FrameContext,
    previous: frozenset[ModelFact] = frozenset(),
    looked: Mapping[str, str] | None = None,
) -> ViewFacts:
    """Every fact of ``view.agent``'s model in ``frame``: ``previous``, its facts of the frame
    before, for hysteresis; ``looked``, what each agent looks at in them (the ``looks`` of the
    :class:`ViewFacts` that gave them; ``None``: read from ``previous``)."""
    scene, world, settings, memos = frame.scene, frame.world, frame.settings, frame.memos
    present = {a: s for a, s in world.agents.items() if s.present}
    placements = dict(view.placements)
    local = frame.scene_boxes
    placed = local.place(placements)
    # furniture on furniture: the same in every view, computed again only when it moves
    static = local.static_facts(
        placements, lambda boxes: static_spatial_facts(boxes, previous, settings)
    )
    spatial = spatial_facts_of(placed, previous, settings, static=static)
    relative = agent_relative_statements(
        placed, present, scene.agents, previous, settings, memos=memos
    )
    moving: frozenset[Fact] = frozenset()
    previous_world = frame.previous_world
    if previous_world is not None:
        # motion is what perception saw move: only for objects this agent places where the
        # robot perceives them (a believed position elsewhere does not move)
        dt = world.time - previous_world.time
        # (most often the very pose object perception gave: no comparison of the fields)
        shared = [k for k, p in placements.items() if (q := world.objects.get(k)) is p or q == p]
        before = {
            k: previous_world.objects[k].position for k in shared if k in previous_world.objects
        }
        now = {k: placements[k].position for k in shared}
        moving = motion_facts(before, now, dt, previous, settings)
    movable = frozenset(e.id for e in scene.entities.values() if e.movable)
    if looked is None:
        looked = looks_in(previous)
    perception, looks = _perception_facts(
        placements, present, frame.visibility, previous, looked, movable, memos
    )
    unknown = Predicate.HAS_KNOWN_LOCATION
    absent = [(obj, unknown, "false") for obj in view.unknown]
    constant = memos.static_facts(scene, static_facts)
    return ViewFacts(constant.union(spatial, relative, moving, perception, absent), looks)


def _perception_facts(
    placements: Mapping[str, Pose],
    present: Mapping[str, AgentState],
    visibility: Visibility,
    previous: frozenset[ModelFact],
    looked_before: Mapping[str, str],
    movable: frozenset[str],
    memos: FactMemos,
) -> tuple[list[Fact], dict[str, str]]:
    """``X isVisibleBy A`` and ``A looksAt X`` for every present agent (and what each looks
    at, ``A -> X``; ``looked_before``: the same, the frame before).

    What an agent looks at is the nearest thing in the cone along its gaze among what it sees
    and the small movable objects placed in this model, seen or hidden: looking behind the grey
    box where one believes the white box is, is looking at the white box (the paper's
    ``W_BOX isLookedAtBy PATRICK`` in Patrick's model)."""
    targets = sorted(placements)
    agents = sorted(present.items())
    threshold = visibility.settings.visible_share
    # shares up to the enter threshold: every decision below is the exact share's, for fewer rays
    all_shares = visibility.visible_shares_many(
        [(agent, state, targets) for agent, state in agents], placements, up_to=threshold.enter
    )
    centres = float_rows([placements[t].position for t in targets], 3)
    is_movable = np.fromiter(map(movable.__contains__, targets), bool, len(targets))
    every = itertools.chain.from_iterable(map(s.__getitem__, targets) for s in all_shares)
    values = np.fromiter(every, np.float64, len(agents) * len(targets))
    values = values.reshape(len(agents), len(targets))
    # Above.holds, with the previous facts looked up only between the two thresholds
    observers = tuple(agent for agent, _ in agents)
    grid = memos.fact_grid(tuple(targets), (Predicate.IS_VISIBLE_BY,), observers)[:, 0]
    candidates = values >= threshold.enter
    rows, cols = np.nonzero((values >= threshold.leave) & ~candidates)
    candidates[rows, cols] = [s in previous for s in grid[rows, cols].tolist()]
    facts: list[Fact] = grid[candidates].tolist()
    # what each looks at: among what it sees and the movable objects placed here, not itself
    candidates |= is_movable
    for a, (agent, _) in enumerate(agents):
        if agent in placements:
            candidates[a, bisect.bisect_left(targets, agent)] = False
    looked = nearest_in_cones(
        [state for _, state in agents],
        targets,
        centres,
        candidates,
        [looked_before.get(agent) for agent, _ in agents],
        visibility.settings.look_cone_half_deg,
    )
    looks = {agent: x for (agent, _), x in zip(agents, looked, strict=True) if x}
    looks_at = Predicate.LOOKS_AT
    facts.extend((agent, looks_at, x) for agent, x in looks.items())
    return facts, looks
