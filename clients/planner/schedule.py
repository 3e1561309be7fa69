"""Where actions go on the agents' streams: when each starts and ends, and the shared plan a
solution makes once scheduled.

Each agent does one thing at a time: a physical action starts when its agent is free; a
communication when both the robot and its listener are (it takes both). The plan's steps are
then sorted by their start (a stream keeps its order, since its steps follow one another).
"""

from __future__ import annotations

from dataclasses import dataclass

from clients.planner.actions import Action
from clients.planner.htn import Domain, Solution
from clients.planner.plan import PlanStep, SharedPlan
from clients.planner.rules import Durations
from clients.planner.state import PlanningState

__all__ = ["Timing", "scheduled", "timing"]


@dataclass(frozen=True, slots=True)
class Timing:
    """When an action starts and ends on the streams, whose streams it takes, the physical work
    it is for its agent and how long a human waits for it (seconds)."""

    start: float
    end: float
    busy: tuple[str, ...]
    physical: float
    wait: float


def timing(state: PlanningState, action: Action, durations: Durations) -> Timing:
    """Where ``action`` goes on the streams of ``state``: a communication when both the robot
    and its listener are free, a physical action when its agent is."""
    took = durations.of(action, state.robot)
    if action.is_communication:
        listener = action.addressee
        assert listener is not None
        free = state.free_at(listener)
        start = max(state.free_at(state.robot), free)
        return Timing(start, start + took, (state.robot, listener), 0.0, start - free)
    start = state.free_at(action.agent)
    return Timing(start, start + took, (action.agent,), took, 0.0)


def scheduled(
    solution: Solution[Action],
    state: PlanningState,
    domain: Domain[PlanningState, Action],
    durations: Durations,
) -> SharedPlan:
    """The solution's actions (found by ``domain`` from ``state``) on the streams, in the order
    they start, with their links: each supporting communication's, and one from the listener's
    step before it to each communication (said just in time)."""
    times: list[Timing] = []
    last: dict[str, int] = {}  # per agent, its latest step so far (solution's order)
    links: list[set[int]] = []
    for i, planned in enumerate(solution.steps):
        action = planned.action
        times.append(timing(state, action, durations))
        needs = set(planned.after)
        if action.is_communication and action.addressee in last:
            needs.add(last[action.addressee])
        links.append(needs)
        next_state = domain.apply(state, action)
        assert next_state is not None, f"{action}: the solution replays"
        state = next_state
        last[action.agent] = i
    order = sorted(range(len(times)), key=lambda i: (times[i].start, i))
    position = {old: new for new, old in enumerate(order)}
    steps = []
    for new, old in enumerate(order):
        action = solution.steps[old].action
        after = tuple(
            sorted(
                position[b] for b in links[old] if solution.steps[b].action.agent != action.agent
            )
        )
        steps.append(PlanStep(new, action, after, times[old].start, times[old].end))
    return SharedPlan(tuple(steps), solution.cost, explored=solution.explored)
