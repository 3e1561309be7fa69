"""A shared plan: one stream of actions per agent, with causal links between the streams.

The steps are in the order they start (``steps[i].index == i``), each with its planned start and
end (seconds from the plan's start); within one agent's stream that order is the order to act
in, and the streams run in parallel. A step's ``after`` names the steps of *other* agents it
must wait for (a causal link: Patrick's ``go_to`` waits for the robot's ``contradict``, which
waits for Patrick's step before it, if any). :meth:`SharedPlan.render` is what a demo prints, in
the paper's notation, numbering steps from 1 (Fig. 4(a))::

    shared plan: makespan 8 s, cost 14.5 (ROBOT: 3 steps, PATRICK: 3 steps)
      1. ROBOT    0-1  contradict(ROBOT, PATRICK, W_BOX)
      2. PATRICK  1-4  go_to(PATRICK, W_BOX)  after 1
      3. ROBOT    1-4  pick(ROBOT, B_BOX)
      ...
      streams: ROBOT 1 > 3 > 5 | PATRICK 2 > 4 > 6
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
    #: when it is planned to start and end, seconds from the plan's start
    start: float = 0.0
    end: float = 0.0

    @property
    def agent(self) -> str:
        return self.action.agent


@dataclass(frozen=True, slots=True)
class SharedPlan:
    """Every agent's actions, in order, with the links between agents; and what it costs."""

    steps: tuple[PlanStep, ...]
    #: its cost under the social rules it was planned with
    cost: float
    #: the search nodes the planner visited to find it (0: not planned by a search)
    explored: int = 0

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
    def makespan(self) -> float:
        """When the last step is planned to end, seconds."""
        return max((step.end for step in self.steps), default=0.0)

    @property
    def actions(self) -> tuple[Action, ...]:
        """The actions alone, in the plan's order."""
        return tuple(step.action for step in self.steps)

    def __len__(self) -> int:
        return len(self.steps)

    def render(self) -> str:
        """The plan as text: a summary line, one numbered line per step (from 1) with its agent,
        its planned times and the steps it waits for, then each stream's steps in order."""
        if not self.steps:
            return "shared plan: nothing to do"
        streams = self.streams
        counts = ", ".join(
            f"{agent}: {len(steps)} step{'s' if len(steps) != 1 else ''}"
            for agent, steps in streams.items()
        )
        lines = [f"shared plan: makespan {self.makespan:g} s, cost {self.cost:g} ({counts})"]
        width = max(len(agent) for agent in self.agents)
        number = len(str(len(self.steps)))
        times = [f"{step.start:g}-{step.end:g}" for step in self.steps]
        time_width = max(len(t) for t in times)
        for step, when in zip(self.steps, times, strict=True):
            line = (
                f"  {step.index + 1:>{number}}. {step.agent:<{width}}  {when:<{time_width}}  "
                f"{step.action}"
            )
            if step.after:
                line += "  after " + ", ".join(str(before + 1) for before in step.after)
            lines.append(line)
        order = " | ".join(
            f"{agent} " + " > ".join(str(step.index + 1) for step in steps)
            for agent, steps in streams.items()
        )
        lines.append(f"  streams: {order}")
        return "\n".join(lines)
