"""Where each agent believes each movable object is, and where it last believed so.

:func:`believed` reads one agent's belief about one object from a belief state and the robot's
world, as one of the paper's cases (:class:`BeliefKind`) with the pose it implies.
:class:`BeliefTrail` folds those over the frames to remember, for an object an agent knows it
does not know the position of, the last pose he believed it at: the paper's views draw that
lack of belief there. The belief state itself forgets it (``deleteDistinctPosition``).
"""

from __future__ import annotations

import enum
from collections.abc import Iterator
from dataclasses import dataclass

from geometry.types import BeliefState, Pose, Scene, World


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
    robot_pose = world.objects.get(obj)
    if agent == scene.robot:
        if robot_pose is None:
            return Believed(BeliefKind.UNKNOWN, None)
        return Believed(BeliefKind.PERCEIVED, robot_pose)
    beliefs = state.agents.get(agent)
    belief = None if beliefs is None else beliefs.objects.get(obj)
    if belief is None or not belief.position_known:
        return Believed(BeliefKind.UNKNOWN, None)
    if belief.distinct_position is not None:
        return Believed(BeliefKind.DISTINCT, belief.distinct_position)
    if robot_pose is None:
        return Believed(BeliefKind.UNLOCATED, None)
    return Believed(BeliefKind.SHARED, robot_pose)


class BeliefTrail:
    """The last pose each agent believed each movable object at, over the states observed.

    :meth:`observe` after each frame (and each ``tell``); :meth:`last` answers for any pair.
    A trail follows one run of frames: :meth:`clear` it when the frames start again.
    """

    def __init__(self) -> None:
        self._last: dict[tuple[str, str], Pose] = {}

    def observe(self, state: BeliefState, world: World, scene: Scene) -> None:
        """Fold in one state: for each (agent, movable object) with a believed pose (the pose
        :func:`believed` gives), that pose is now the last one."""
        poses = world.objects
        last = self._last
        movable = movable_objects(scene)
        for agent in scene.agents:
            if agent == scene.robot:
                for obj in movable:
                    pose = poses.get(obj)
                    if pose is not None:
                        last[agent, obj] = pose
                continue
            beliefs = state.agents.get(agent)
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
                    last[agent, obj] = pose

    def last(self, agent: str, obj: str) -> Pose | None:
        return self._last.get((agent, obj))

    def clear(self) -> None:
        self._last.clear()


def movable_objects(scene: Scene) -> tuple[str, ...]:
    """The scene's movable objects, in its order."""
    return tuple(eid for eid, entity in scene.entities.items() if entity.movable)


def unknown_pairs(state: BeliefState, world: World, scene: Scene) -> Iterator[tuple[str, str]]:
    """Each (agent, movable object) whose belief is :attr:`BeliefKind.UNKNOWN` (as
    :func:`believed` tells it), agent by agent in the scene's order."""
    poses = world.objects
    movable = movable_objects(scene)
    for agent in scene.agents:
        if agent == scene.robot:
            yield from ((agent, obj) for obj in movable if obj not in poses)
            continue
        beliefs = state.agents.get(agent)
        held = {} if beliefs is None else beliefs.objects
        for obj in movable:
            belief = held.get(obj)
            if belief is None or not belief.position_known:
                yield agent, obj
