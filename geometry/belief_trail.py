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
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Final

from contracts.chains import Chain
from geometry.types import AgentBeliefs, BeliefState, ObjectBelief, Pose, Scene, World

_NONE: Final[Mapping[Chain, AgentBeliefs]] = MappingProxyType({})
_NO_POSES: Final[Mapping[str, Pose]] = MappingProxyType({})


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
    believed each movable object at, over the states observed, and the pairs a believer does
    not know the position of with that last pose (:meth:`unknown_last`).

    :meth:`observe` after each frame (and each ``tell``); :meth:`last` answers for any pair.
    A trail follows one run of frames: :meth:`clear` it when the frames start again.

    An observation costs what changed since the one before, not every (believer, object) pair:
    the objects whose pose the world changed, and per believer the objects whose belief changed
    (a believer's beliefs that are the very mapping as before are not read). A shared belief
    follows the robot's pose without being written for each believer: the trail keeps the
    observation it started at and reads the robot's own trail for it.
    """

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        """Forget every observation."""
        self._scene: Scene | None = None
        self._movable: tuple[str, ...] = ()
        #: observations folded so far (the current one's index is ``_count - 1``)
        self._count = 0
        self._poses: Mapping[str, Pose] = _NO_POSES
        #: the robot's last pose of each object, and the observation it last lost it at
        self._robot: dict[str, Pose] = {}
        self._lost_at: dict[str, int] = {}
        #: per believer: its beliefs' mapping as last folded (``None``: none, or the robot)
        self._held: dict[Chain, Mapping[str, ObjectBelief] | None] = {}
        #: per believer: the last pose of each object it does not share (now or last)
        self._fixed: dict[Chain, dict[str, Pose]] = {}
        #: per believer: the objects it shares the robot's position of, since which observation
        self._follows: dict[Chain, dict[str, int]] = {}
        #: per believer: the objects it does not know the position of, at their last pose
        #: (each mapping is replaced when it changes, never changed: snapshots share them)
        self._unknown: dict[Chain, Mapping[str, Pose]] = {}

    def observe(
        self,
        state: BeliefState,
        world: World,
        scene: Scene,
        deeper: Mapping[Chain, AgentBeliefs] = _NONE,
    ) -> None:
        """Fold in one state: for each (believer, movable object) with a believed pose (the
        pose :func:`believed_by` gives), that pose is now the last one."""
        if scene is not self._scene:
            self.clear()
            self._scene = scene
            self._movable = movable_objects(scene)
        now = self._count
        self._count += 1
        poses = world.objects
        before = self._poses
        moved = [o for o in self._movable if not _same(poses.get(o), before.get(o))]
        seen = 0
        for chain, beliefs in believers(state, scene, deeper):
            seen += 1
            if not chain:  # (folded last: the others' freezes read the robot's trail before)
                continue
            held = None if beliefs is None else beliefs.objects
            if chain not in self._held:
                changed: Iterable[str] = self._movable
            else:
                was = self._held[chain]
                if held is was:
                    continue
                if held is None or was is None:
                    changed = self._movable
                else:
                    changed = [o for o in self._movable if not _same(held.get(o), was.get(o))]
            self._held[chain] = held
            if changed:
                self._fold(chain, held, changed, poses, now)
        if seen != len(self._held) + (() not in self._held):  # a believer is gone
            self._forget(self._held.keys() - {c for c, _ in believers(state, scene, deeper)}, now)
        self._fold_robot(moved, poses, now)
        self._poses = poses

    def _forget(self, gone: Iterable[Chain], now: int) -> None:
        """Believers no longer listed: no unknown pairs, their last poses frozen."""
        for chain in gone:
            if not chain:
                continue
            del self._held[chain]
            self._unknown.pop(chain, None)
            fixed = self._fixed.setdefault(chain, {})
            for obj, since in self._follows.pop(chain, {}).items():
                last = self._followed(fixed, since, obj, now)
                if last is not None:
                    fixed[obj] = last

    def _fold_robot(self, moved: Iterable[str], poses: Mapping[str, Pose], now: int) -> None:
        """The robot's own belief of each object whose pose changed (it perceives)."""
        self._held[()] = None
        unknown = self._unknown.get((), _NO_POSES)
        changes: dict[str, Pose | None] = {}
        for obj in moved:
            pose = poses.get(obj)
            if pose is not None:
                self._robot[obj] = pose
                if obj in unknown:
                    changes[obj] = None
            else:
                if obj in self._poses:
                    self._lost_at[obj] = now
                last = self._robot.get(obj)
                if last is not None and unknown.get(obj) is not last:
                    changes[obj] = last
        self._publish((), unknown, changes)

    def _fold(
        self,
        chain: Chain,
        held: Mapping[str, ObjectBelief] | None,
        changed: Iterable[str],
        poses: Mapping[str, Pose],
        now: int,
    ) -> None:
        """A believer's beliefs of the objects ``changed`` names (the others are as folded)."""
        fixed = self._fixed.setdefault(chain, {})
        follows = self._follows.setdefault(chain, {})
        unknown = self._unknown.get(chain, _NO_POSES)
        changes: dict[str, Pose | None] = {}
        for obj in changed:
            belief = None if held is None else held.get(obj)
            shared = (
                belief is not None and belief.position_known and belief.distinct_position is None
            )
            if shared:
                if obj not in follows:
                    follows[obj] = now
            else:
                if obj in follows:  # the last pose it shared is frozen
                    last = self._followed(fixed, follows.pop(obj), obj, now)
                    if last is not None:
                        fixed[obj] = last
                if belief is not None and belief.position_known:
                    assert belief.distinct_position is not None
                    fixed[obj] = belief.distinct_position
            is_unknown = belief is None or not belief.position_known
            last = fixed.get(obj) if is_unknown else None
            if unknown.get(obj) is not last:
                changes[obj] = last
        self._publish(chain, unknown, changes)

    def _followed(self, fixed: Mapping[str, Pose], since: int, obj: str, now: int) -> Pose | None:
        """The last pose of ``obj`` a believer sharing it since observation ``since`` had, the
        observations before ``now``: the robot's last, if the robot located it in that time."""
        located = now - 1 if obj in self._poses else self._lost_at.get(obj, 0) - 1
        return self._robot.get(obj) if located >= since else fixed.get(obj)

    def _publish(
        self, chain: Chain, unknown: Mapping[str, Pose], changes: Mapping[str, Pose | None]
    ) -> None:
        if not changes:
            return
        after = dict(unknown)
        for obj, pose in changes.items():
            if pose is None:
                after.pop(obj, None)
            else:
                after[obj] = pose
        if after:
            self._unknown[chain] = after
        else:
            self._unknown.pop(chain, None)

    def last(self, chain: Chain, obj: str) -> Pose | None:
        """Where ``chain`` (``()``: the robot; ``("PATRICK",)``; ``("PATRICK", "BOB")``) last
        believed ``obj`` was."""
        if not chain:
            return self._robot.get(obj)
        since = self._follows.get(chain, {}).get(obj)
        fixed = self._fixed.get(chain, {})
        if since is None:
            return fixed.get(obj)
        return self._followed(fixed, since, obj, self._count)

    def unknown_last(self) -> UnknownLast:
        """Each (believer, movable object) whose belief is :attr:`BeliefKind.UNKNOWN` in the
        last state observed and that the believer believed somewhere before, at that last pose
        (what :func:`unknown_pairs` and :meth:`last` give). A snapshot: later observations do
        not change it."""
        return UnknownLast(dict(self._unknown))


class UnknownLast(Mapping[tuple[Chain, str], Pose]):
    """(believer, object) -> the last pose believed, for the pairs whose position the believer
    does not know (:meth:`BeliefTrail.unknown_last`), grouped by believer."""

    __slots__ = ("_by_chain",)

    def __init__(self, by_chain: Mapping[Chain, Mapping[str, Pose]]) -> None:
        self._by_chain = by_chain

    def __getitem__(self, pair: tuple[Chain, str]) -> Pose:
        chain, obj = pair
        return self._by_chain.get(chain, _NO_POSES)[obj]

    def __iter__(self) -> Iterator[tuple[Chain, str]]:
        for chain, poses in self._by_chain.items():
            for obj in poses:
                yield chain, obj

    def __len__(self) -> int:
        return sum(len(poses) for poses in self._by_chain.values())


def _same(a: object, b: object) -> bool:
    return a is b or a == b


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
