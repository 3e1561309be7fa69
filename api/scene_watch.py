"""What the embedded geometry worker's frames leave for a viewer: the trail of believed poses,
and the moments of the last frames (each frame's world and beliefs, kept for a timeline).

:class:`SceneWatch` is a :attr:`~worker.live.LiveWorker.observers` entry: it runs on the
worker's thread after each frame (and each ``tell``). A new worker (a replay) starts a new
trail; the moments go on (they are the server's past, as the models' history is).
"""

from __future__ import annotations

import bisect
import time
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Final

from contracts.chains import Chain
from geometry.belief_trail import BeliefTrail, unknown_pairs
from geometry.types import AgentBeliefs, BeliefState, Pose, Scene, World
from geometry.worker import Worker

#: how many frames' moments a watch keeps (the oldest go first)
MOMENTS_KEPT: Final = 1000


@dataclass(frozen=True, slots=True)
class Moment:
    """The worker's state after one frame: when it was applied (epoch seconds, the clock the
    models' history uses), the frames applied so far, the world, every agent's beliefs and every
    deeper chain's (``ChainBeliefs.deeper``), and for each (believer, object) whose position the
    believer does not know, where it last believed it (believers as chains:
    :func:`geometry.belief_trail.believers`)."""

    time: float
    frames: int
    scene: Scene
    world: World
    beliefs: BeliefState
    deeper: Mapping[Chain, AgentBeliefs]
    unknown_last: Mapping[tuple[Chain, str], Pose]


class SceneWatch:
    """The trail of the live worker's frames and its last :data:`MOMENTS_KEPT` moments."""

    def __init__(self, clock: Callable[[], float] = time.time, kept: int = MOMENTS_KEPT) -> None:
        self.trail = BeliefTrail()
        self._clock = clock
        self._worker: Worker | None = None
        self._frames = 0
        self._moments: deque[Moment] = deque(maxlen=kept)
        #: the state the trail last observed (what :meth:`now` can take its snapshot for)
        self._observed: tuple[object, ...] = ()

    def observe(self, worker: Worker) -> None:
        if worker is not self._worker:
            self.trail.clear()
            self._worker = worker
            self._observed = ()
        if worker.world is None:
            return
        self.trail.observe(worker.beliefs, worker.world, worker.scene, worker.chains.deeper)
        self._observed = _state_of(worker)
        self._frames += 1
        self._moments.append(self.now(worker))

    def now(self, worker: Worker) -> Moment:
        """The worker's state now (on the worker's thread). The state the trail last observed
        costs what changed in it; another (the worker's beliefs set since) every pair."""
        world = worker.world
        assert world is not None
        scene = worker.scene
        deeper = worker.chains.deeper
        unknown: Mapping[tuple[Chain, str], Pose]
        if worker is self._worker and _same_state(_state_of(worker), self._observed):
            unknown = self.trail.unknown_last()
        else:
            trail = self.trail if worker is self._worker else BeliefTrail()
            walked: dict[tuple[Chain, str], Pose] = {}
            for pair in unknown_pairs(worker.beliefs, world, scene, deeper):
                last = trail.last(*pair)
                if last is not None:
                    walked[pair] = last
            unknown = walked
        return Moment(
            time=self._clock(),
            frames=self._frames,
            scene=scene,
            world=world,
            beliefs=worker.beliefs,
            deeper=deeper,
            unknown_last=unknown,
        )

    def moments(self) -> list[Moment]:
        return list(self._moments)

    def at(self, when: float) -> Moment | None:
        """The moment of the last frame applied at or before ``when`` (``None``: none kept)."""
        moments = list(self._moments)
        index = bisect.bisect_right([m.time for m in moments], when)
        return moments[index - 1] if index else None


def _state_of(worker: Worker) -> tuple[object, ...]:
    """What a moment is made of (the worker replaces them, never changes them)."""
    return (worker.world, worker.beliefs, worker.chains.deeper, worker.scene)


def _same_state(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    return len(a) == len(b) and all(x is y for x, y in zip(a, b, strict=True))
