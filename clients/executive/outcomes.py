"""What the executive did with each step of a shared plan, and each time it replanned: the
records it reports."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from clients.planner import Action, SharedPlan

__all__ = ["ExecutionReport", "Replan", "StepOutcome", "StepStatus"]


class StepStatus(enum.StrEnum):
    """What became of one action."""

    #: done, as planned
    EXECUTED = "executed"
    #: a communication whose effect already held when its turn came (the paper's Fig. 6(b))
    SKIPPED = "skipped"
    #: a communication the plan did not have, added because the human's belief had diverged
    #: since planning (execution monitoring)
    ADDED = "added"
    #: its preconditions did not hold when its turn came, or the body that performs it refused
    FAILED = "failed"
    #: not tried: the plan was replaced by a new one (after a failure or a change of the world)
    REPLANNED = "replanned"
    #: not tried: an earlier step failed and the executive gave up
    NOT_REACHED = "not_reached"


@dataclass(frozen=True, slots=True)
class StepOutcome:
    """One action and what became of it; ``index`` is the step's in its plan (``None`` for an
    added communication), ``attempt`` which plan (0: the first, 1: the first replanned...)."""

    index: int | None
    action: Action
    status: StepStatus
    #: why, in English ("PATRICK already believes where W_BOX is")
    reason: str = ""
    attempt: int = 0

    def __str__(self) -> str:
        # numbered from 1, as SharedPlan.render numbers the steps; "+" for an added one; a
        # replanned plan's steps get its number first ("2.3": plan 2, step 3)
        number = "+" if self.index is None else str(self.index + 1)
        if self.attempt:
            number = f"{self.attempt + 1}.{number}"
        why = f": {self.reason}" if self.reason else ""
        return f"{number:>5}. {self.action}  [{self.status}]{why}"


@dataclass(frozen=True, slots=True)
class Replan:
    """The executive made a new plan: why, and the plan."""

    reason: str
    plan: SharedPlan


@dataclass(frozen=True, slots=True)
class ExecutionReport:
    """Every outcome in the order things happened, every replanning, and whether the table is
    clean at the end."""

    outcomes: tuple[StepOutcome, ...]
    replans: tuple[Replan, ...] = ()
    #: why the executive gave up (``None``: it did not)
    gave_up: str | None = None

    @property
    def succeeded(self) -> bool:
        """Whether the last plan was carried out to its end (nothing given up)."""
        return self.gave_up is None

    def with_status(self, status: StepStatus) -> tuple[StepOutcome, ...]:
        return tuple(o for o in self.outcomes if o.status is status)

    def render(self) -> str:
        lines = [str(o) for o in self.outcomes]
        if self.gave_up is not None:
            lines.append(f"gave up: {self.gave_up}")
        return "\n".join(lines)
