"""The executive: runs a shared plan step by step, and monitors the humans' beliefs as it goes.

For each step, in the plan's order:

- a communication (``inform`` / ``contradict``): if its effect already holds when its turn comes
  (the addressee now believes the robot's position of the object: he has seen it meanwhile,
  the paper's Fig. 6(b)), it is **skipped**; otherwise the robot says it, which the
  :class:`Effector` turns into the addressee's new belief (in scenario mode the geometry worker's
  ``tell``, so his model changes), and the executive checks that it now holds;
- a human's action that needs an object's position (``go_to``, ``pick``): execution monitoring
  first: if that human's belief about the object has diverged since planning (someone moved it
  while he was not looking) and no communication of the plan comes before, the executive **adds**
  the ``inform`` / ``contradict`` it needs, then the action;
- every physical action goes to the :class:`Effector`; one it refuses (the object is not where
  the agent reaches for it) **fails** the run: the steps after it are not reached.

Beliefs are read from the server (:func:`clients.beliefs.read_beliefs`) when a decision needs
them, never cached across steps: what the executive knows is what the models say now.
``after_step`` is called after each step (the demo plays the scenario's scripted moments there).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from clients.beliefs import Knowledge, read_beliefs
from clients.errors import BadRequest, Conflict
from clients.executive.outcomes import ExecutionReport, StepOutcome, StepStatus
from clients.knowledge import KnowledgeClient
from clients.planner import Action, ActionKind, PlanStep, SharedPlan

__all__ = ["Effector", "Executive"]

#: the physical actions that need the agent to know where their object is
_NEEDS_POSITION = frozenset({ActionKind.GO_TO, ActionKind.PICK})


class Effector(Protocol):
    """What performs the actions: in scenario mode the geometry worker's simulation
    (:class:`clients.worker.WorkerClient`), on a robot its controller. A refused action raises
    :class:`~clients.errors.BadRequest` or :class:`~clients.errors.Conflict`."""

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object: ...

    def tell(self, agent: str, obj: str, /) -> object: ...


class Executive:
    def __init__(
        self,
        kb: KnowledgeClient,
        effector: Effector,
        *,
        on_outcome: Callable[[StepOutcome], None] | None = None,
        after_step: Callable[[PlanStep, StepOutcome], None] | None = None,
    ) -> None:
        self.kb = kb
        self.effector = effector
        self.on_outcome = on_outcome
        self.after_step = after_step

    def run(self, plan: SharedPlan) -> ExecutionReport:
        """Execute ``plan``; the report has one outcome per step (and per added one)."""
        outcomes: list[StepOutcome] = []

        def record(outcome: StepOutcome) -> StepOutcome:
            outcomes.append(outcome)
            if self.on_outcome is not None:
                self.on_outcome(outcome)
            return outcome

        failed = False
        for step in plan.steps:
            if failed:
                record(StepOutcome(step.index, step.action, StepStatus.NOT_REACHED))
                continue
            if step.action.is_communication:
                outcome = record(self._communicate(step))
            else:
                for added in self._monitor(step):
                    record(added)
                outcome = record(self._perform(step))
            failed = outcome.status is StepStatus.FAILED
            if self.after_step is not None and not failed:
                self.after_step(step, outcome)
        return ExecutionReport(tuple(outcomes))

    # -- communication ------------------------------------------------------------------------

    def _knowledge(self, agent: str, obj: str) -> Knowledge:
        return read_beliefs(self.kb, humans=[agent]).knowledge(agent, obj)

    def _communicate(self, step: PlanStep) -> StepOutcome:
        action = step.action
        addressee = action.target
        assert addressee is not None, f"{action}: a communication names its addressee"
        if self._knowledge(addressee, action.object) is Knowledge.SHARED:
            reason = f"its effect already holds: {addressee} believes where {action.object} is"
            return StepOutcome(step.index, action, StepStatus.SKIPPED, reason)
        return self._tell(step.index, action, StepStatus.EXECUTED)

    def _tell(self, index: int | None, action: Action, status: StepStatus) -> StepOutcome:
        addressee = action.target
        assert addressee is not None
        self.effector.tell(addressee, action.object)
        after = self._knowledge(addressee, action.object)
        if after is not Knowledge.SHARED:
            reason = f"told, but {addressee}'s model still says {after} about {action.object}"
            return StepOutcome(index, action, StepStatus.FAILED, reason)
        return StepOutcome(index, action, status, f"{addressee} now believes the robot's position")

    # -- monitoring and physical actions ------------------------------------------------------

    def _monitor(self, step: PlanStep) -> list[StepOutcome]:
        """The communication a human's action needs now that the plan did not foresee."""
        action = step.action
        if action.kind not in _NEEDS_POSITION:
            return []  # nothing to read for a throw
        beliefs = read_beliefs(self.kb)
        if action.agent not in beliefs.humans:
            return []
        knowledge = beliefs.knowledge(action.agent, action.object)
        if knowledge not in (Knowledge.UNKNOWN, Knowledge.DISTINCT):
            return []
        kind = ActionKind.INFORM if knowledge is Knowledge.UNKNOWN else ActionKind.CONTRADICT
        told = Action(kind, beliefs.robot, action.object, action.agent)
        outcome = self._tell(None, told, StepStatus.ADDED)
        return [outcome]

    def _perform(self, step: PlanStep) -> StepOutcome:
        action = step.action
        try:
            self.effector.act(action.agent, str(action.kind), action.object, action.target)
        except (BadRequest, Conflict) as refused:
            return StepOutcome(step.index, action, StepStatus.FAILED, refused.message)
        return StepOutcome(step.index, action, StepStatus.EXECUTED)
