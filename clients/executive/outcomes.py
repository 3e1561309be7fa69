"""What the executive did with each step of a shared plan: the outcome records it reports."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from clients.planner import Action

__all__ = ["ExecutionReport", "StepOutcome", "StepStatus"]


class StepStatus(enum.StrEnum):
    """What became of one action."""

    #: done, as planned
    EXECUTED = "executed"
    #: a communication whose effect already held when its turn came (the paper's Fig. 6(b))
    SKIPPED = "skipped"
    #: a communication the plan did not have, added because the human's belief had diverged
    #: since planning (execution monitoring)
    ADDED = "added"
    #: refused by the body that performs it (the object was not where the agent looked...)
    FAILED = "failed"
    #: not tried: an earlier step failed
    NOT_REACHED = "not_reached"


@dataclass(frozen=True, slots=True)
class StepOutcome:
    """One action and what became of it; ``index`` is the plan step's (``None`` for an added
    communication)."""

    index: int | None
    action: Action
    status: StepStatus
    #: why, in English ("PATRICK already believes where W_BOX is")
    reason: str = ""

    def __str__(self) -> str:
        # numbered from 1, as SharedPlan.render numbers the steps; "+" for an added one
        number = "  +" if self.index is None else f"{self.index + 1:3d}"
        why = f": {self.reason}" if self.reason else ""
        return f"{number}. {self.action}  [{self.status}]{why}"


@dataclass(frozen=True, slots=True)
class ExecutionReport:
    """Every outcome, in the order things happened."""

    outcomes: tuple[StepOutcome, ...]

    @property
    def succeeded(self) -> bool:
        """Whether every step was executed or skipped (none failed)."""
        return all(o.status is not StepStatus.FAILED for o in self.outcomes) and not any(
            o.status is StepStatus.NOT_REACHED for o in self.outcomes
        )

    def with_status(self, status: StepStatus) -> tuple[StepOutcome, ...]:
        return tuple(o for o in self.outcomes if o.status is status)

    def render(self) -> str:
        return "\n".join(str(o) for o in self.outcomes)
