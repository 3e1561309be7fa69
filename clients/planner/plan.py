"""A shared plan: one stream of actions per agent, with causal links between the streams.

The steps are in the plan's order (``steps[i].index == i``); within one agent's stream that
order is the order to act in, and the streams run in parallel. A step's ``after`` names the
steps of *other* agents it must wait for (a causal link: the robot's ``contradict`` before
Patrick's ``go_to``). :meth:`SharedPlan.render` is what a demo prints, numbering steps from 1
(the paper's Fig. 4(a))::

    shared plan, cost 7 (PATRICK: 5 steps, ROBOT: 1 step)
      1. PATRICK  pick(PATRICK, B_BOX)
      2. PATRICK  throw(PATRICK, B_BOX, PINK_TRASHBIN)
      3. ROBOT    contradict(ROBOT, PATRICK, W_BOX)
      4. PATRICK  go_to(PATRICK, W_BOX)  after 3
      5. PATRICK  pick(PATRICK, W_BOX)
      6. PATRICK  throw(PATRICK, W_BOX, PINK_TRASHBIN)

The robot's stream starts with its ``contradict``: it may speak while Patrick handles the black
box; only Patrick's ``go_to`` waits for it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from clients.planner.actions import Action

__all__ = ["CausalLink", "PlanStep", "SharedPlan"]

#: (the step waited for, the step that waits), by index
CausalLink = tuple[int, int]


@dataclass(frozen=True, slots=True)
class PlanStep:
    """One action of the plan, and the other agents' steps it waits for."""

    #: its place in the plan (``plan.steps[index]``)
    index: int
    action: Action
    #: the indices of the other agents' steps that must be done first
    after: tuple[int, ...] = ()

    @property
    def agent(self) -> str:
        return self.action.agent


@dataclass(frozen=True, slots=True)
class SharedPlan:
    """Every agent's actions, in order, with the links between agents; and what it costs."""

    steps: tuple[PlanStep, ...]
    #: the sum of the steps' costs, under the social rules it was planned with
    cost: float

    def __post_init__(self) -> None:
        for position, step in enumerate(self.steps):
            if step.index != position:
                raise ValueError(f"step {step.action} has index {step.index}, not {position}")
            for before in step.after:
                if not 0 <= before < position:
                    raise ValueError(f"step {position} ({step.action}) waits for step {before}")
                if self.steps[before].agent == step.agent:
                    raise ValueError(
                        f"step {position} ({step.action}) waits for a step of its own stream"
                    )

    @property
    def agents(self) -> tuple[str, ...]:
        """The agents that act, in the order of their first step."""
        return tuple(dict.fromkeys(step.agent for step in self.steps))

    @property
    def streams(self) -> Mapping[str, tuple[PlanStep, ...]]:
        """Per agent (in :attr:`agents`' order), its steps in order."""
        per: dict[str, list[PlanStep]] = {agent: [] for agent in self.agents}
        for step in self.steps:
            per[step.agent].append(step)
        return MappingProxyType({agent: tuple(steps) for agent, steps in per.items()})

    @property
    def causal_links(self) -> tuple[CausalLink, ...]:
        """Every (step waited for, step that waits) pair, in the plan's order."""
        return tuple((before, step.index) for step in self.steps for before in step.after)

    @property
    def actions(self) -> tuple[Action, ...]:
        """The actions alone, in the plan's order."""
        return tuple(step.action for step in self.steps)

    def __len__(self) -> int:
        return len(self.steps)

    def render(self) -> str:
        """The plan as text: a summary line, then one numbered line per step (from 1), with
        its agent and the steps it waits for."""
        if not self.steps:
            return "shared plan: nothing to do"
        streams = ", ".join(
            f"{agent}: {len(steps)} step{'s' if len(steps) != 1 else ''}"
            for agent, steps in self.streams.items()
        )
        lines = [f"shared plan, cost {self.cost:g} ({streams})"]
        width = max(len(agent) for agent in self.agents)
        number = len(str(len(self.steps)))
        for step in self.steps:
            line = f"  {step.index + 1:>{number}}. {step.agent:<{width}}  {step.action}"
            if step.after:
                line += "  after " + ", ".join(str(before + 1) for before in step.after)
            lines.append(line)
        return "\n".join(lines)
