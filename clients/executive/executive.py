"""The executive: runs a shared plan's streams concurrently, a thread per agent, the causal
links as their synchronisation (:mod:`clients.executive.streams`), checks each action against
the current models when its turn comes, and replans when the plan no longer fits.

A step starts when its own stream reaches it and the other agents' steps it is linked to (its
``after``) are done: the plan's times do not order the streams, so a communication linked to
the listener's step before it is said just when he gets there, and two agents' steps that are
not linked are in the effector's hands at the same time. Against the models read when its turn
comes (:func:`clients.beliefs.read_beliefs`, never cached across steps):

- first, the world: if an object the plan still has to handle is not where the robot believed
  it when the plan was made (someone moved it meanwhile), the plan is **replanned**;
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

After a failure or a change of the world, the other streams are stopped (they start no new
step; one already in the effector's hands finishes), the steps not done are marked
``replanned`` with why (``stopped: W_BOX moved: ...; replaced by plan 2``), and a new plan is
made from the current models, with what each agent holds (the executive keeps track of its picks
and throws), by :func:`clients.planner.plan`; it runs the same way. After ``max_replans`` new
plans, or when no plan can be made, the executive gives up: the steps left are ``not_reached``,
and the report says why.

Callbacks: ``on_outcome`` with each outcome as it is recorded, ``after_step`` after each step
done or skipped, in its stream's thread and before the steps linked to it may start (the demo
plays the scenario's scripted moments there), ``on_replan`` with each new plan. They are never
called at the same time, and must not wait for another stream's progress.
"""

from __future__ import annotations

from collections.abc import Callable

from clients.beliefs import read_beliefs
from clients.errors import NoPlan
from clients.executive.outcomes import ExecutionReport, Replan, StepOutcome, StepStatus
from clients.executive.streams import Effector, Ledger, PlanRun
from clients.knowledge import KnowledgeClient
from clients.planner import (
    DEFAULT_RULES,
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
        replans: list[Replan] = []
        ledger = Ledger(on_outcome=self.on_outcome, after_step=self.after_step)
        current = shared
        while True:
            stop = PlanRun(self.kb, self.effector, current, ledger).execute()
            if stop is None:
                return ExecutionReport(tuple(ledger.outcomes), tuple(replans))
            given_up = None
            if ledger.attempt >= self.max_replans:
                given_up = f"{stop.reason} (after {ledger.attempt} new plans)"
            else:
                try:
                    current = self._replan(current, task, ledger)
                except NoPlan as error:
                    given_up = f"{stop.reason}; no new plan: {error.message}"
            for step in stop.left:
                status, why = StepStatus.NOT_REACHED, f"stopped: {stop.reason}"
                if given_up is None:
                    status = StepStatus.REPLANNED
                    why = f"{why}; replaced by plan {ledger.attempt + 2}"
                ledger.record(StepOutcome(step.index, step.action, status, why, ledger.attempt))
            if given_up is not None:
                return ExecutionReport(tuple(ledger.outcomes), tuple(replans), given_up)
            ledger.attempt += 1
            replans.append(Replan(stop.reason, current))
            if self.on_replan is not None:
                with ledger.lock:
                    self.on_replan(replans[-1])

    def _replan(self, shared: SharedPlan, task: CleanTheTable | None, ledger: Ledger) -> SharedPlan:
        beliefs = read_beliefs(self.kb)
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
            read_beliefs(self.kb, humans=humans), task, self.rules, holding=dict(ledger.holding)
        )
