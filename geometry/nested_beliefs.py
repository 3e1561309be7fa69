"""Nested beliefs: Algorithm 2 for every chain of agents, up to a depth.

A chain (:mod:`contracts.chains`) is read from the robot outwards: ``("PATRICK",)`` is what the
robot believes Patrick believes (the first-order beliefs of :mod:`geometry.beliefs`),
``("PATRICK", "BOB")`` what it believes Patrick believes Bob believes. Each chain has the
paper's variables (:class:`~geometry.types.AgentBeliefs`: ``positionKnown``,
``distinctPosition``, presence, what was seen), and one definition updates them at every depth:
a chain's beliefs are updated by :func:`geometry.beliefs.believe`, Algorithm 2's step for one
agent, *in the believed world of its parent chain* (:class:`~geometry.beliefs.ParentFrame`),
as the first-order beliefs are in the robot's.

- **Presence.** The last agent of ``(A, B)`` is present in A's believed world when A is present
  in its own parent's (recursively: every agent of the chain is present to the robot) and the
  robot perceives B present. The paper's assumption carries over: an agent present notices
  every action; so while A and B are both there, A believes B noticed what A noticed.
- **The step.** ``(A, B)`` leaving A's world (A or B leaves) saves its shared positions; coming
  back, what B never saw is unknown; present, an object ``(A, B)`` believes elsewhere than A,
  or does not know, that B can see where A believes it (occluders: A's 3D model) becomes A's
  belief (A's distinct position, if A has one: B comes to share A's belief, true or false);
  then an object ``(A, B)`` still believes elsewhere than A that B could see at that place is
  one B knows he does not know (``hasKnownLocation false`` in ``(A, B)``: A believes B knows
  he does not know where it is).
- **Shared beliefs are the robot's position.** A belief with no distinct position and a known
  position means the robot's current position, at every depth: it can only be adopted from a
  parent chain holding it, and a parent loses it only when it leaves, when its children leave
  its world too and save it. So a chain's belief changes only when B, in A's believed world,
  sees the object or the place where the chain believed it was, or leaves or comes back:
  A's own private discoveries (A returns and sees the object moved) do not make A believe B
  knows.

:func:`update_chains` is pure, like :func:`~geometry.beliefs.update_beliefs`: the same inputs
give the same outputs. Its first-order part *is* :func:`~geometry.beliefs.update_beliefs`'s
result (the same objects), so depth 1 is Algorithm 2 as the paper gives it.

Cost: a chain that believes what its parent believes gets the parent's believed placements (the
same mapping: :attr:`ParentFrame.shared`), and its children the parent's 3D model (the same
mapping), so the perception's batches and the worker's facts are shared by identity; only the
chains that differ cost rays and facts.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from contracts.chains import Chain
from geometry.beliefs import (
    SHARED,
    AgentView,
    Algorithm,
    BeliefUpdate,
    ParentFrame,
    Perception,
    believe,
    believed_placements,
    initial_beliefs,
    robot_frame,
    update_beliefs,
)
from geometry.exceptions import GeometryError
from geometry.settings import GeometrySettings
from geometry.types import AgentBeliefs, BeliefState, ObjectBelief, Pose, Scene, World

__all__ = [
    "ChainBeliefs",
    "ChainUpdate",
    "chains_of",
    "initial_chain_beliefs",
    "update_chains",
]

_SHARED = SHARED  # (the very object: the step recognises it by identity)
_UNKNOWN = ObjectBelief(position_known=False, distinct_position=None)


@dataclass(frozen=True, slots=True)
class ChainBeliefs:
    """Every chain's beliefs: ``first``, Algorithm 2's state (the robot's, under its id, and
    each agent's: the chains ``()`` and ``(A,)``), and ``deeper``, the chains of two agents and
    more (a chain missing from it starts from nothing known)."""

    first: BeliefState
    deeper: Mapping[Chain, AgentBeliefs]

    def of(self, chain: Chain, scene: Scene) -> AgentBeliefs:
        """One chain's beliefs (``()``: the robot's)."""
        if len(chain) <= 1:
            agent = chain[0] if chain else scene.robot
            if agent in self.first.agents:
                return self.first.agents[agent]
        elif chain in self.deeper:
            return self.deeper[chain]
        if chain and (chain[0] == scene.robot or any(a not in scene.agents for a in chain)):
            raise GeometryError(f"no beliefs for the chain {chain!r}")
        return _fresh(_movable(scene))


@dataclass(frozen=True, slots=True)
class ChainUpdate:
    """The new beliefs of every chain, and one view per present chain: the robot's first
    (``()``), then by depth, each depth in the order of the scene's agents. ``first``: the
    first-order update (:func:`~geometry.beliefs.update_beliefs`'s)."""

    first: BeliefUpdate
    state: ChainBeliefs
    views: Mapping[Chain, AgentView]


def _movable(scene: Scene) -> tuple[str, ...]:
    return tuple(eid for eid, entity in scene.entities.items() if entity.movable)


def _fresh(movable: tuple[str, ...]) -> AgentBeliefs:
    return AgentBeliefs(present=False, objects=dict.fromkeys(movable, _UNKNOWN))


def chains_of(scene: Scene, depth: int) -> list[Chain]:
    """The scene's chains up to ``depth`` agents: ``()``, then by depth, each depth in the
    order of the scene's agents (the robot among them from depth 2: what Patrick believes the
    robot believes)."""
    chains: list[Chain] = [()]
    level: list[Chain] = [()]
    for _ in range(depth):
        level = [
            (*chain, agent)
            for chain in level
            for agent in scene.agents
            if agent != (chain[-1] if chain else scene.robot)
        ]
        chains.extend(level)
    return chains


def initial_chain_beliefs(scene: Scene) -> ChainBeliefs:
    """Before the first frame: nobody present, nothing known or seen, at any depth."""
    return ChainBeliefs(first=initial_beliefs(scene), deeper={})


def chain_frame(
    beliefs: AgentBeliefs, view: AgentView, parent: ParentFrame, world: World
) -> ParentFrame:
    """A present chain's believed world, for its children: the objects it places (at its
    distinct position, or the robot's), its 3D model (its parent's, with its distinct positions
    in it: the very mapping when it has none), its belief about each object it places, and its
    believed placements (its ``view``'s, the very mapping, when the last check of its step
    changed nothing)."""
    objects = beliefs.objects
    adopt: dict[str, ObjectBelief] = {}
    distinct: dict[str, Pose] = {}
    for obj in parent.movable:
        belief = objects.get(obj)
        if belief is None or not belief.position_known:
            continue
        if belief.distinct_position is not None:
            adopt[obj] = belief
            distinct[obj] = belief.distinct_position
        elif obj in world.objects:
            adopt[obj] = _SHARED
    located = tuple(adopt)
    model = {**parent.model, **distinct} if distinct else parent.model
    unknown = frozenset(obj for obj, belief in objects.items() if not belief.position_known)
    shared = view.placements if unknown == view.unknown else believed_placements(beliefs, world)
    return ParentFrame(world, parent.movable, located, model, adopt, shared, parent.settings)


class _Lazy:
    """A chain's :class:`ParentFrame`, made at its first use (none when no child needs it)."""

    def __init__(self, make: Callable[[], ParentFrame]) -> None:
        self._make = make
        self._frame: ParentFrame | None = None

    def __call__(self) -> ParentFrame:
        if self._frame is None:
            self._frame = self._make()
        return self._frame


def _child_frame(
    beliefs: AgentBeliefs, view: AgentView | None, parent: Callable[[], ParentFrame], world: World
) -> Callable[[], ParentFrame]:
    def make() -> ParentFrame:
        if view is None:  # (an absent chain's children are absent: its frame is never asked)
            raise GeometryError("an absent chain has no believed world to update in")
        return chain_frame(beliefs, view, parent(), world)

    return _Lazy(make)


def update_chains(
    previous: ChainBeliefs,
    world: World,
    scene: Scene,
    perception: Perception,
    algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS,
    settings: GeometrySettings | None = None,
    depth: int = 1,
) -> ChainUpdate:
    """One pass of the belief algorithm over every chain up to ``depth`` agents (see the
    module's docstring): the first-order pass, then each chain's children in its believed
    world, depth after depth. Pure; a chain missing from ``previous`` starts from nothing
    known. With :attr:`Algorithm.SIMPLE`, every present chain's view is the robot's."""
    settings = settings or GeometrySettings()
    first = update_beliefs(previous.first, world, scene, perception, algorithm, settings)
    robot_view = first.views[scene.robot]
    views: dict[Chain, AgentView] = {(): robot_view}
    views.update({(agent,): view for agent, view in first.views.items() if agent != scene.robot})
    deeper: dict[Chain, AgentBeliefs] = {}
    if depth < 2:
        return ChainUpdate(first, ChainBeliefs(first.state, deeper), views)
    movable = _movable(scene)
    root = _Lazy(lambda: robot_frame(world, movable, settings))
    Level = list[tuple[Chain, AgentBeliefs, AgentView | None, Callable[[], ParentFrame]]]
    level: Level = [
        ((agent,), first.state.agents[agent], views.get((agent,)), root)
        for agent in scene.agents
        if agent != scene.robot
    ]
    for d in range(2, depth + 1):
        below: Level = []
        for chain, beliefs, view, parent in level:
            frame = _child_frame(beliefs, view, parent, world)
            for agent in scene.agents:
                if agent == chain[-1]:
                    continue
                child = (*chain, agent)
                before = previous.deeper.get(child) or _fresh(movable)
                state = world.agents.get(agent) if view is not None else None
                after, child_view = believe(
                    agent, state, before, world, frame, perception, algorithm, robot_view
                )
                deeper[child] = after
                if child_view is not None:
                    views[child] = child_view
                if d < depth:
                    below.append((child, after, child_view, frame))
        level = below
    return ChainUpdate(first, ChainBeliefs(first.state, deeper), views)
