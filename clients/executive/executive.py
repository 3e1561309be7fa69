"""The executive: runs a shared plan's streams side by side, checks each action against the
current models when its turn comes, and replans when the plan no longer fits.

The streams advance independently: an agent's next step is *ready* when the steps of other
agents it is linked to (its ``after``) are done; among the ready steps, the one planned to start
first goes (the plan's times order the interleaving, the causal links synchronise the streams).
A communication linked to the listener's step before it is thus said just when he gets there.

When its turn comes, against the models read then (:func:`clients.beliefs.read_beliefs`, never
cached across steps):

- first, the world: if an object the plan still has to handle is not where the robot believed
  it when the plan was made (someone moved it meanwhile), the rest of the plan is **replanned**;
- a communication (``inform`` / ``contradict``) whose effect already holds (the listener now
  believes the robot's position: he has seen it meanwhile, the paper's Fig. 6(b)) is
  **skipped**; otherwise the robot says it, which the :class:`Effector` turns into the
  listener's new belief (in scenario mode the geometry worker's ``tell``), and the executive
  checks that it now holds;
- a human's action that needs an object's position (``go_to``, ``pick``) whose human's belief
  has diverged since planning gets the communication it needs first (**added**);
- a physical action's preconditions (:func:`~clients.executive.checks.precondition`: what the
  agent holds, the object on the table, within reach for a ``pick``) are checked, then the
  :class:`Effector` performs it; either failing **fails** the step.

After a failure or a change of the world, the steps not done are marked ``replanned`` and a new
plan is made from the current models, with what each agent holds (the executive keeps track of
its picks and throws), by :func:`clients.planner.plan`; it runs the same way. After
``max_replans`` new plans, or when no plan can be made, the executive gives up: the steps left
are ``not_reached``, and the report says why. ``after_step`` is called after each step done or
skipped (the demo plays the scenario's scripted moments there), ``on_replan`` with each new plan.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from clients.beliefs import BeliefSnapshot, Knowledge, read_beliefs
from clients.errors import BadRequest, Conflict, NoPlan
from clients.executive.checks import moved, needed_communication, precondition
from clients.executive.outcomes import ExecutionReport, Replan, StepOutcome, StepStatus
from clients.knowledge import KnowledgeClient
from clients.planner import (
    DEFAULT_RULES,
    Action,
    ActionKind,
    CleanTheTable,
    PlanStep,
    SharedPlan,
    SocialRules,
    plan,
    read_task,
)

__all__ = ["Effector", "Executive"]

#: how many times the executive replans before it gives up
MAX_REPLANS = 3


class Effector(Protocol):
    """What performs the actions: in scenario mode the geometry worker's simulation
    (:class:`clients.worker.WorkerClient`), on a robot its controller. A refused action raises
    :class:`~clients.errors.BadRequest` or :class:`~clients.errors.Conflict`."""

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object: ...

    def tell(self, agent: str, obj: str, /) -> object: ...


@dataclass
class _Run:
    """One execution: what has happened, what each agent holds."""

    record: Callable[[StepOutcome], StepOutcome]
    holding: dict[str, str] = field(default_factory=dict)
    attempt: int = 0


class _Replan(Exception):
    """The current plan cannot go on (``reason``): a failure, or the world changed; ``left``: its
    steps not done."""

    def __init__(self, reason: str, left: list[PlanStep]) -> None:
        super().__init__(reason)
        self.reason = reason
        self.left = left


class Executive:
    def __init__(
        self,
        kb: KnowledgeClient,
        effector: Effector,
        *,
        rules: SocialRules = DEFAULT_RULES,
        max_replans: int = MAX_REPLANS,
        on_outcome: Callable[[StepOutcome], None] | None = None,
        after_step: Callable[[PlanStep, StepOutcome], None] | None = None,
        on_replan: Callable[[Replan], None] | None = None,
    ) -> None:
        if max_replans < 0:
            raise ValueError(f"max_replans must not be negative, got {max_replans}")
        self.kb = kb
        self.effector = effector
        self.rules = rules
        self.max_replans = max_replans
        self.on_outcome = on_outcome
        self.after_step = after_step
        self.on_replan = on_replan

    def run(self, shared: SharedPlan, task: CleanTheTable | None = None) -> ExecutionReport:
        """Execute ``shared``; ``task``: what a new plan is for (default: the plan's agents,
        the table and the trashbin of the robot's model)."""
        outcomes: list[StepOutcome] = []
        replans: list[Replan] = []

        def record(outcome: StepOutcome) -> StepOutcome:
            outcomes.append(outcome)
            if self.on_outcome is not None:
                self.on_outcome(outcome)
            return outcome

        run = _Run(record)
        current = shared
        while True:
            try:
                self._execute(current, run)
                return ExecutionReport(tuple(outcomes), tuple(replans))
            except _Replan as stop:
                reason, left = stop.reason, stop.left
            given_up = None
            if run.attempt >= self.max_replans:
                given_up = f"{reason} (after {run.attempt} new plans)"
            else:
                try:
                    current = self._replan(current, task, run)
                except NoPlan as error:
                    given_up = f"{reason}; no new plan: {error.message}"
            for step in left:
                status, why = StepStatus.NOT_REACHED, ""
                if given_up is None:
                    status, why = StepStatus.REPLANNED, f"replaced by plan {run.attempt + 2}"
                record(StepOutcome(step.index, step.action, status, why, run.attempt))
            if given_up is not None:
                return ExecutionReport(tuple(outcomes), tuple(replans), given_up)
            run.attempt += 1
            replans.append(Replan(reason, current))
            if self.on_replan is not None:
                self.on_replan(replans[-1])

    # -- one plan -----------------------------------------------------------------------------

    def _beliefs(self) -> BeliefSnapshot:
        return read_beliefs(self.kb)

    def _execute(self, shared: SharedPlan, run: _Run) -> None:
        """Run ``shared``'s streams to their end; raises :class:`_Replan`."""
        planned_over = self._beliefs()
        streams = {agent: list(steps) for agent, steps in shared.streams.items()}
        done: set[int] = set()
        handled: set[str] = set()  # the objects this plan has picked: their moves are its own
        while True:
            ready = [
                steps[0]
                for steps in streams.values()
                if steps and all(before in done for before in steps[0].after)
            ]
            if not ready:
                assert not any(streams.values()), "the links point back: a step is ready"
                return
            step = min(ready, key=lambda s: (s.start, s.index))
            now = self._beliefs()
            # what is held moves with its holder: only the objects on the table are watched
            left = {s.action.object for s in shared.steps if s.index not in done}
            left -= handled | set(run.holding.values())
            change = moved(planned_over, now, left)
            if change is not None:
                raise _Replan(change, [s for s in shared.steps if s.index not in done])
            outcome = self._turn(step, now, run, shared)
            if outcome.status is StepStatus.FAILED:
                if outcome.index == step.index:
                    done.add(step.index)
                undone = [s for s in shared.steps if s.index not in done]
                raise _Replan(f"{step.action} failed: {outcome.reason}", undone)
            if step.action.kind is ActionKind.PICK:
                handled.add(step.action.object)
            done.add(step.index)
            streams[step.agent].pop(0)
            if self.after_step is not None:
                self.after_step(step, outcome)

    def _replan(self, shared: SharedPlan, task: CleanTheTable | None, run: _Run) -> SharedPlan:
        beliefs = self._beliefs()
        if task is None:
            agents = list(dict.fromkeys([beliefs.robot, *shared.agents]))
            containers = {
                s.action.target for s in shared.steps if s.action.kind is ActionKind.THROW
            }
            container = containers.pop() if len(containers) == 1 else None
            task = read_task(self.kb, agents, container=container)
        else:
            task = read_task(self.kb, task.agents, container=task.container, table=task.table)
        humans = [a for a in task.agents if a in beliefs.humans]
        return plan(
            read_beliefs(self.kb, humans=humans), task, self.rules, holding=dict(run.holding)
        )

    # -- one step -----------------------------------------------------------------------------

    def _turn(
        self, step: PlanStep, now: BeliefSnapshot, run: _Run, shared: SharedPlan
    ) -> StepOutcome:
        action = step.action
        if action.is_communication:
            return run.record(self._communicate(step, now, run))
        added = needed_communication(now, action)
        if added is not None:
            outcome = run.record(self._tell(None, added, StepStatus.ADDED, run.attempt))
            if outcome.status is StepStatus.FAILED:
                return outcome
        container = next(
            (s.action.target for s in shared.steps if s.action.kind is ActionKind.THROW), None
        )
        why_not = precondition(now, action, run.holding, container)
        if why_not is not None:
            return run.record(
                StepOutcome(step.index, action, StepStatus.FAILED, why_not, run.attempt)
            )
        try:
            self.effector.act(action.agent, str(action.kind), action.object, action.target)
        except (BadRequest, Conflict) as refused:
            return run.record(
                StepOutcome(step.index, action, StepStatus.FAILED, refused.message, run.attempt)
            )
        if action.kind is ActionKind.PICK:
            run.holding[action.agent] = action.object
        elif action.kind is ActionKind.THROW:
            run.holding.pop(action.agent, None)
        return run.record(StepOutcome(step.index, action, StepStatus.EXECUTED, "", run.attempt))

    def _communicate(self, step: PlanStep, now: BeliefSnapshot, run: _Run) -> StepOutcome:
        action = step.action
        addressee = action.addressee
        assert addressee is not None, f"{action}: a communication names its addressee"
        knowledge = now.knowledge(addressee, action.object)
        if knowledge is Knowledge.SHARED:
            reason = f"its effect already holds: {addressee} believes where {action.object} is"
            return StepOutcome(step.index, action, StepStatus.SKIPPED, reason, run.attempt)
        if knowledge is Knowledge.ROBOT_UNKNOWN:
            reason = f"the robot does not know where {action.object} is any more"
            return StepOutcome(step.index, action, StepStatus.FAILED, reason, run.attempt)
        return self._tell(step.index, action, StepStatus.EXECUTED, run.attempt)

    def _tell(
        self, index: int | None, action: Action, status: StepStatus, attempt: int
    ) -> StepOutcome:
        addressee = action.addressee
        assert addressee is not None
        self.effector.tell(addressee, action.object)
        after = read_beliefs(self.kb, humans=[addressee]).knowledge(addressee, action.object)
        if after is not Knowledge.SHARED:
            reason = f"told, but {addressee}'s model still says {after} about {action.object}"
            return StepOutcome(index, action, StepStatus.FAILED, reason, attempt)
        reason = f"{addressee} now believes the robot's position"
        return StepOutcome(index, action, status, reason, attempt)
