"""One shared plan carried out with its streams concurrent: a thread per agent, the causal links
as the only synchronisation between them.

An agent's thread takes its steps in order; a step starts once the other agents' steps it is
linked to (its ``after``) are done, whatever the plan's times say, so two agents' steps that are
not linked run at the same time (the effector is called from both threads at once). When its
turn comes a step is checked against the models read then (:func:`clients.beliefs.read_beliefs`,
never cached across steps):

- the world: an object the plan still has to handle that is not where the robot believed it
  when the plan was made (someone moved it meanwhile) stops the plan: it is replanned;
- a communication whose effect already holds is skipped, otherwise said and its effect checked;
- a human's ``go_to`` / ``pick`` whose belief has diverged since planning gets the
  communication it needs first (added);
- a physical action's preconditions (:func:`~clients.executive.checks.precondition`) are
  checked, then the effector performs it; either failing fails the step and stops the plan.

Stopping is cooperative: the first stream that fails or sees the world changed gives the reason;
the other streams start no new step (a step already past its checks, in the effector's hands,
is let finish and recorded as what it was), and every step not done is reported with that
reason. The objects the plan's own picks and throws move (from the moment the action is asked
for) and what its agents hold are not watched: their moves are the plan's own.

Thread safety: the outcomes and the callbacks are shared by the threads behind one lock, what
each agent holds behind another; the callbacks (``on_outcome``, ``after_step``) are never called
at the same time, and ``after_step`` is called before the step counts as done, so the steps
linked to it wait for it. The effector and the knowledge client are called from every thread
without a lock.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from clients.beliefs import BeliefSnapshot, Knowledge, read_beliefs
from clients.errors import BadRequest, Conflict
from clients.executive.checks import moved, needed_communication, precondition
from clients.executive.outcomes import StepOutcome, StepStatus
from clients.knowledge import KnowledgeClient
from clients.planner import Action, ActionKind, PlanStep, SharedPlan

__all__ = ["Effector", "Ledger", "PlanRun", "Stop"]

#: the actions that move their object: from the moment one is asked for, its object's moves
#: are the plan's own
MOVES = frozenset({ActionKind.PICK, ActionKind.THROW})


class Effector(Protocol):
    """What performs the actions: in scenario mode the geometry worker's simulation
    (:class:`clients.worker.WorkerClient`), on a robot its controller. It is called from every
    stream's thread, possibly at the same time. A refused action raises
    :class:`~clients.errors.BadRequest` or :class:`~clients.errors.Conflict`."""

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object: ...

    def tell(self, agent: str, obj: str, /) -> object: ...


@dataclass
class Ledger:
    """What one execution has done, over all its plans: the outcomes in the order they were
    recorded, what each agent holds (agent -> object), which plan is running."""

    on_outcome: Callable[[StepOutcome], None] | None = None
    after_step: Callable[[PlanStep, StepOutcome], None] | None = None
    outcomes: list[StepOutcome] = field(default_factory=list)
    holding: dict[str, str] = field(default_factory=dict)
    attempt: int = 0
    #: guards the outcomes and serialises the callbacks (re-entrant: a callback may record)
    lock: threading.RLock = field(default_factory=threading.RLock)
    #: guards ``holding`` (apart: a stream checks what is held while a callback runs)
    holding_lock: threading.Lock = field(default_factory=threading.Lock)

    def record(self, outcome: StepOutcome) -> StepOutcome:
        with self.lock:
            self.outcomes.append(outcome)
            if self.on_outcome is not None:
                self.on_outcome(outcome)
        return outcome

    def stepped(self, step: PlanStep, outcome: StepOutcome) -> None:
        with self.lock:
            if self.after_step is not None:
                self.after_step(step, outcome)


@dataclass(frozen=True, slots=True)
class Stop:
    """Why a plan stopped before its end, and its steps not done (in the plan's order)."""

    reason: str
    left: tuple[PlanStep, ...]


class PlanRun:
    """``shared`` carried out by one thread per agent stream; :meth:`execute` returns when every
    stream has ended."""

    def __init__(
        self,
        kb: KnowledgeClient,
        effector: Effector,
        shared: SharedPlan,
        ledger: Ledger,
    ) -> None:
        self.kb = kb
        self.effector = effector
        self.shared = shared
        self.ledger = ledger
        self.container = next(
            (s.action.target for s in shared.steps if s.action.kind is ActionKind.THROW), None
        )
        self._planned_over: BeliefSnapshot | None = None
        self._state = threading.Condition()
        self._done: set[int] = set()  # finished: executed, skipped, or failed itself
        self._handled: set[str] = set()  # the objects this plan's picks and throws move
        self._reason: str | None = None
        self._error: BaseException | None = None

    def execute(self) -> Stop | None:
        """Run every stream to its end (``None``) or until one stops the plan (a :class:`Stop`).
        An unexpected error in a stream stops the others and is raised here."""
        self._planned_over = read_beliefs(self.kb)
        threads = [
            threading.Thread(
                target=self._stream, args=(steps,), name=f"oro-executive-{agent}", daemon=True
            )
            for agent, steps in self.shared.streams.items()
        ]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        if self._error is not None:
            raise self._error
        if self._reason is None:
            return None
        left = tuple(s for s in self.shared.steps if s.index not in self._done)
        return Stop(self._reason, left)

    # -- the streams ----------------------------------------------------------------------------

    def _stop(self, reason: str) -> None:
        """The first reason wins; every waiting stream wakes and ends."""
        with self._state:
            if self._reason is None:
                self._reason = reason
            self._state.notify_all()

    def _stream(self, steps: tuple[PlanStep, ...]) -> None:
        try:
            for step in steps:
                if not self._step(step):
                    return
        except BaseException as error:  # noqa: BLE001 -- raised again by execute, in its thread
            with self._state:
                self._error = self._error or error
            self._stop(f"{type(error).__name__}: {error}")

    def _wait_for_links(self, step: PlanStep) -> bool:
        with self._state:
            self._state.wait_for(
                lambda: self._reason is not None or all(b in self._done for b in step.after)
            )
            return self._reason is None

    def _step(self, step: PlanStep) -> bool:
        """One step of a stream; ``False``: the stream ends here (the plan stopped)."""
        if not self._wait_for_links(step):
            return False
        now = read_beliefs(self.kb)
        with self._state:
            if self._reason is not None:
                return False
            with self.ledger.holding_lock:
                held = dict(self.ledger.holding)
            # what is held moves with its holder: only the objects on the table are watched
            left = {s.action.object for s in self.shared.steps if s.index not in self._done}
            assert self._planned_over is not None
            change = moved(self._planned_over, now, left - self._handled - set(held.values()))
            if change is None and step.action.kind in MOVES:
                self._handled.add(step.action.object)
        if change is not None:
            self._stop(change)
            return False
        outcome = self._turn(step, now, held)
        if outcome.status is StepStatus.FAILED:
            with self._state:
                if outcome.index == step.index:
                    self._done.add(step.index)
            self._stop(f"{step.action} failed: {outcome.reason}")
            return False
        self.ledger.stepped(step, outcome)
        with self._state:
            self._done.add(step.index)
            self._state.notify_all()
        return True

    # -- one step -------------------------------------------------------------------------------

    def _turn(self, step: PlanStep, now: BeliefSnapshot, held: Mapping[str, str]) -> StepOutcome:
        ledger, action = self.ledger, step.action
        if action.is_communication:
            return ledger.record(self._communicate(step, now))
        added = needed_communication(now, action)
        if added is not None:
            outcome = ledger.record(self._tell(None, added, StepStatus.ADDED))
            if outcome.status is StepStatus.FAILED:
                return outcome
        why_not = precondition(now, action, held, self.container)
        if why_not is not None:
            return ledger.record(
                StepOutcome(step.index, action, StepStatus.FAILED, why_not, ledger.attempt)
            )
        try:
            self.effector.act(action.agent, str(action.kind), action.object, action.target)
        except (BadRequest, Conflict) as refused:
            return ledger.record(
                StepOutcome(step.index, action, StepStatus.FAILED, refused.message, ledger.attempt)
            )
        with ledger.holding_lock:
            if action.kind is ActionKind.PICK:
                ledger.holding[action.agent] = action.object
            elif action.kind is ActionKind.THROW:
                ledger.holding.pop(action.agent, None)
        done = StepOutcome(step.index, action, StepStatus.EXECUTED, "", ledger.attempt)
        return ledger.record(done)

    def _communicate(self, step: PlanStep, now: BeliefSnapshot) -> StepOutcome:
        action, attempt = step.action, self.ledger.attempt
        addressee = action.addressee
        assert addressee is not None, f"{action}: a communication names its addressee"
        knowledge = now.knowledge(addressee, action.object)
        if knowledge is Knowledge.SHARED:
            reason = f"its effect already holds: {addressee} believes where {action.object} is"
            return StepOutcome(step.index, action, StepStatus.SKIPPED, reason, attempt)
        if knowledge is Knowledge.ROBOT_UNKNOWN:
            reason = f"the robot does not know where {action.object} is any more"
            return StepOutcome(step.index, action, StepStatus.FAILED, reason, attempt)
        return self._tell(step.index, action, StepStatus.EXECUTED)

    def _tell(self, index: int | None, action: Action, status: StepStatus) -> StepOutcome:
        addressee, attempt = action.addressee, self.ledger.attempt
        assert addressee is not None
        self.effector.tell(addressee, action.object)
        after = read_beliefs(self.kb, humans=[addressee]).knowledge(addressee, action.object)
        if after is not Knowledge.SHARED:
            reason = f"told, but {addressee}'s model still says {after} about {action.object}"
            return StepOutcome(index, action, StepStatus.FAILED, reason, attempt)
        reason = f"{addressee} now believes the robot's position"
        return StepOutcome(index, action, status, reason, attempt)
