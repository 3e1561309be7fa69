"""Scenario mode beside the live worker: simulated actions, scripted steps played now, and the
beliefs the simulated humans act on.

::

    POST /actions  {"agent": "PATRICK", "action": "pick", "object": "W_BOX", "target": null}
                   (``action``: ``go_to``, ``pick``, ``throw`` or ``place``; ``target``: throw's
                   container, place's support)
                   -> answered like a frame: {"time": t, "changes": {model: {"added": [...],
                   "removed": [...]}}}, the net changes of the action's frames
    POST /play     (embedded, :mod:`api.geometry`) {"step": "c_patrick_back"}: that step of the
                   loaded scenario, now

An action is simulated by :func:`geometry.simulation.actions.perform`, and its frames go through the
worker like perception's: every model changes through the normal path. A refused action is 400
``invalid_action`` whose ``detail`` names the ``agent``, the ``action`` and the request's
``field`` at fault (``agent``, ``action``, ``object``, ``target``); a request of the wrong shape
422 ``schema``. Either way nothing changes. A step played is re-timed to follow the worker's last
frame (its frames shifted so that the first comes one ``time_step_s`` after it, the gaps between
them kept).

What the simulated humans believe is always Algorithm 2's (:class:`Simulation`): when the worker
that reports runs Algorithm 1 (``oro worker --no-beliefs``: everyone present shares the robot's
beliefs), a *shadow* worker on Algorithm 2 takes the same frames (perception's, the simulated
ones, the steps played) and the same tells, pushing nowhere, and the actions read its beliefs.
So without belief management Patrick's model says the white box is next to the trashbin, yet
Patrick, who did not see it move, still walks to the grey box for it.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from contracts.facts import Fact
from geometry.beliefs import Algorithm
from geometry.diff import diff
from geometry.exceptions import InvalidAction
from geometry.scene.boxes import Box
from geometry.simulation.actions import (
    ActionKind,
    ActionRequest,
    ActionSettings,
    Actors,
    Outcome,
    perform,
    released,
    shape_bounds,
)
from geometry.types import BeliefState, FactChanges, Frame
from geometry.worker import FrameResult, Worker

__all__ = ["ActionIn", "PlayIn", "Simulation", "retimed"]


class ActionIn(BaseModel):
    """One action: ``agent`` does ``action`` (``go_to``, ``pick``, ``throw``, ``place``) with
    ``object``; ``target``: the container of a throw, the support of a place."""

    model_config = ConfigDict(extra="forbid", strict=True)

    agent: str
    # the enum's values are strings on the wire: not strict for them
    action: Annotated[ActionKind, Field(strict=False)]
    object: str
    target: str | None = None

    def request(self) -> ActionRequest:
        return ActionRequest(self.agent, self.action, self.object, self.target)


class PlayIn(BaseModel):
    """The name of a step of the loaded scenario, to play now."""

    model_config = ConfigDict(extra="forbid", strict=True)

    step: str


class _Discard:
    """The shadow's sink: its facts go nowhere (only its beliefs are read)."""

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        return None

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        return {}


def retimed(frames: Sequence[Frame], after: float | None, time_step_s: float) -> list[Frame]:
    """``frames`` shifted in time so that the first comes ``time_step_s`` after ``after`` (the
    worker's last frame; ``None``: nothing yet, the times are kept), the gaps between them
    kept."""
    if not frames or after is None:
        return list(frames)
    shift = after + time_step_s - frames[0].time
    return [replace(frame, time=frame.time + shift) for frame in frames]


@dataclass
class Simulation:
    """The state that scenario mode keeps beside a worker: the Algorithm 2 shadow (``None``
    when the worker itself runs Algorithm 2), who holds what, the scene's mesh bounds. Not
    thread-safe: called on the worker's thread, like the worker."""

    settings: ActionSettings
    shadow: Worker | None
    actors: Actors
    bounds: Mapping[str, Box]

    @classmethod
    def of(cls, worker: Worker, settings: ActionSettings | None = None) -> Simulation:
        """The simulation beside ``worker``. A worker on Algorithm 1 gets a shadow; if it has
        already taken frames, the shadow takes its last world as its first frame (what happened
        before is lost: as in any first frame, each agent present knows what it sees then)."""
        shadow: Worker | None = None
        if worker.algorithm is not Algorithm.DISTINCT_BELIEFS:
            shadow = Worker(
                worker.scene,
                _Discard(),
                settings=worker.settings,
                algorithm=Algorithm.DISTINCT_BELIEFS,
            )
            world = worker.world
            if world is not None:
                shadow.process(
                    Frame(
                        time=world.time,
                        objects=world.objects,
                        agents=world.agents,
                        containers=world.containers,
                    )
                )
        return cls(settings or ActionSettings(), shadow, Actors(), shape_bounds(worker.scene))

    def beliefs(self, worker: Worker) -> BeliefState:
        """What every agent really believes (Algorithm 2's state)."""
        return (self.shadow or worker).beliefs

    def observe(self, worker: Worker, frame: Frame) -> None:
        """After ``worker`` took ``frame``: the shadow takes it too, and the holds the new world
        contradicts end."""
        if self.shadow is not None:
            self.shadow.process(frame)
        if self.actors.holding and worker.world is not None:
            self.actors = released(
                self.actors, worker.world, worker.scene, self.settings, self.bounds
            )

    def told(self, agent: str, obj: str, *, private: bool = False) -> None:
        """After ``worker.tell(agent, obj, private=private)``: the shadow is told too."""
        if self.shadow is not None:
            self.shadow.tell(agent, obj, private=private)

    def plan(self, worker: Worker, request: ActionRequest) -> Outcome:
        """The frames of ``request`` after the worker's last one (raises
        :class:`~geometry.exceptions.InvalidAction`; nothing changes here)."""
        world = worker.world
        if world is None:
            raise InvalidAction(
                f"{request.agent} {request.kind.value} {request.object}: nothing perceived yet,"
                " there is no world to act in",
                agent=request.agent,
                action=request.kind.value,
                field="action",
            )
        return perform(
            world,
            worker.scene,
            self.beliefs(worker),
            self.actors,
            request,
            self.settings,
            self.bounds,
        )

    def run(
        self,
        worker: Worker,
        frames: Iterable[Frame],
        apply: Callable[[Frame], FrameResult],
        actors: Actors | None = None,
    ) -> FrameResult:
        """``apply`` each frame in turn (the worker's, then :meth:`observe`), then the holds
        become ``actors`` (when given). Answered like one frame: the time of the last, and the
        net changes of them all (per model, what it holds after them and did not before, and
        the reverse)."""
        before = dict(worker.facts)
        time = None if worker.world is None else worker.world.time
        touched: set[str] = set()
        for frame in frames:
            result = apply(frame)
            touched.update(result.changes)
            time = result.time
        if actors is not None:
            self.actors = actors
        if time is None:
            raise ValueError("no frame to run, and nothing perceived before")
        return FrameResult(time, diff(before, {m: worker.facts[m] for m in touched}))
