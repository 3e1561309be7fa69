"""Where each agent believes each movable object is, and where it last believed so.

:func:`believed` reads one agent's belief about one object from a belief state and the robot's
world, as one of the paper's cases (:class:`BeliefKind`) with the pose it implies.
:class:`BeliefTrail` folds those over the frames to remember, for an object an agent knows it
does not know the position of, the last pose he believed it at: the paper's views draw that
lack of belief there. The belief state itself forgets it (``deleteDistinctPosition``).
"""

from __future__ import annotations

import enum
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
        for agent in scene.agents:
            for obj, entity in scene.entities.items():
                if not entity.movable:
                    continue
                pose = believed(state, world, scene, agent, obj).pose
                if pose is not None:
                    self._last[agent, obj] = pose

    def last(self, agent: str, obj: str) -> Pose | None:
        return self._last.get((agent, obj))

    def clear(self) -> None:
        self._last.clear()
