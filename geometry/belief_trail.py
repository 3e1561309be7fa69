"""Where each agent, and each chain of agents, believes each movable object is, and where it
last believed so.

:func:`believed` reads one agent's belief about one object from a belief state and the robot's
world, as one of the paper's cases (:class:`BeliefKind`) with the pose it implies;
:func:`believed_by` the same for any believer of :func:`believers` (the robot, each agent, each
deeper chain: ``("PATRICK", "BOB")``, what the robot believes Patrick believes Bob believes).
:class:`BeliefTrail` folds those over the frames to remember, for an object a believer knows it
does not know the position of, the last pose it believed it at: the paper's views draw that
lack of belief there. The belief state itself forgets it (``deleteDistinctPosition``).
"""

from __future__ import annotations

import enum
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Final

from contracts.chains import Chain
from geometry.types import AgentBeliefs, BeliefState, Pose, Scene, World

_NONE: Final[Mapping[Chain, AgentBeliefs]] = MappingProxyType({})


class BeliefKind(enum.StrEnum):
    """One agent's belief about one movable object's position."""

    #: the robot's own: it perceives the object where the world has it
    PERCEIVED = "perceived"
    #: the agent believes the robot's position (it shares it)
    SHARED = "shared"
    #: a distinct (false) belief: the agent believes another position than the robot's
    DISTINCT = "distinct"
    #: the agent knows it does not know where the object is (``hasKnownLocation false``)
    UNKNOWN = "unknown"
    #: the agent believes a position the robot does not know (the paper's table, 4th case):
    #: no pose to show
    UNLOCATED = "unlocated"


@dataclass(frozen=True, slots=True)
class Believed:
    """What one agent believes of one object: the case, and the pose it believes (if any)."""

    kind: BeliefKind
    pose: Pose | None


def believed(state: BeliefState, world: World, scene: Scene, agent: str, obj: str) -> Believed:
    """``agent``'s belief about the movable object ``obj`` (the robot's: what it perceives)."""
    if agent == scene.robot:
        return perceived(world, obj)
    return believed_in(state.agents.get(agent), world, obj)


def perceived(world: World, obj: str) -> Believed:
    """The robot's own belief about ``obj``: where it perceives it, if it does."""
    pose = world.objects.get(obj)
    if pose is None:
        return Believed(BeliefKind.UNKNOWN, None)
    return Believed(BeliefKind.PERCEIVED, pose)


def believed_in(beliefs: AgentBeliefs | None, world: World, obj: str) -> Believed:
    """The belief about ``obj`` of an agent or a chain of agents other than the robot, from its
    beliefs (``None``: none yet, nothing known). At every depth a known position with no distinct
    one is the robot's (:mod:`geometry.nested_beliefs`)."""
    belief = None if beliefs is None else beliefs.objects.get(obj)
    if belief is None or not belief.position_known:
        return Believed(BeliefKind.UNKNOWN, None)
    if belief.distinct_position is not None:
        return Believed(BeliefKind.DISTINCT, belief.distinct_position)
    robot_pose = world.objects.get(obj)
    if robot_pose is None:
        return Believed(BeliefKind.UNLOCATED, None)
    return Believed(BeliefKind.SHARED, robot_pose)


def believers(
    state: BeliefState, scene: Scene, deeper: Mapping[Chain, AgentBeliefs] = _NONE
) -> Iterator[tuple[Chain, AgentBeliefs | None]]:
    """Each believer as a chain of agents with its beliefs: the robot (``()``, its beliefs
    ``None``: it perceives), then each other agent (``(A,)``) in the scene's order, then the
    deeper chains of ``deeper`` (``ChainBeliefs.deeper``) in its order."""
    yield (), None
    for agent in scene.agents:
        if agent != scene.robot:
            yield (agent,), state.agents.get(agent)
    yield from deeper.items()


def believed_by(chain: Chain, beliefs: AgentBeliefs | None, world: World, obj: str) -> Believed:
    """The belief about ``obj`` of one of :func:`believers`."""
    return perceived(world, obj) if not chain else believed_in(beliefs, world, obj)


class BeliefTrail:
    """The last pose each believer (the robot, each agent, each deeper chain: :func:`believers`)
    believed each movable object at, over the states observed.

    :meth:`observe` after each frame (and each ``tell``); :meth:`last` answers for any pair.
    A trail follows one run of frames: :meth:`clear` it when the frames start again.
    """

    def __init__(self) -> None:
        self._last: dict[tuple[Chain, str], Pose] = {}

    def observe(
        self,
        state: BeliefState,
        world: World,
        scene: Scene,
        deeper: Mapping[Chain, AgentBeliefs] = _NONE,
    ) -> None:
        """Fold in one state: for each (believer, movable object) with a believed pose (the
        pose :func:`believed_by` gives), that pose is now the last one."""
        poses = world.objects
        last = self._last
        movable = movable_objects(scene)
        for chain, beliefs in believers(state, scene, deeper):
            if not chain:
                for obj in movable:
                    pose = poses.get(obj)
                    if pose is not None:
                        last[chain, obj] = pose
                continue
            if beliefs is None:
                continue
            held = beliefs.objects
            for obj in movable:
                belief = held.get(obj)
                if belief is None or not belief.position_known:
                    continue
                pose = belief.distinct_position
                if pose is None:
                    pose = poses.get(obj)
                if pose is not None:
                    last[chain, obj] = pose

    def last(self, chain: Chain, obj: str) -> Pose | None:
        """Where ``chain`` (``()``: the robot; ``("PATRICK",)``; ``("PATRICK", "BOB")``) last
        believed ``obj`` was."""
        return self._last.get((chain, obj))

    def clear(self) -> None:
        self._last.clear()


def movable_objects(scene: Scene) -> tuple[str, ...]:
    """The scene's movable objects, in its order."""
    return tuple(eid for eid, entity in scene.entities.items() if entity.movable)


def unknown_pairs(
    state: BeliefState,
    world: World,
    scene: Scene,
    deeper: Mapping[Chain, AgentBeliefs] = _NONE,
) -> Iterator[tuple[Chain, str]]:
    """Each (believer, movable object) whose belief is :attr:`BeliefKind.UNKNOWN` (as
    :func:`believed_by` tells it), believer by believer in :func:`believers`' order."""
    poses = world.objects
    movable = movable_objects(scene)
    for chain, beliefs in believers(state, scene, deeper):
        if not chain:
            yield from ((chain, obj) for obj in movable if obj not in poses)
            continue
        held = {} if beliefs is None else beliefs.objects
        for obj in movable:
            belief = held.get(obj)
            if belief is None or not belief.position_known:
                yield chain, obj
