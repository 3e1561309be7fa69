"""A lower bound of what cleaning the rest of the table costs, for the search to prune on.

From a planning state, whatever the plan does next, each object still on the table is removed by
one of the agents still working, and the objects held are thrown by who holds them. For each
object and each agent able to remove it (it reaches the object, or it is a human and walks to
it), the bound takes what removing it would cost that agent:

- its physical work: ``pick`` and ``throw`` (at the robot's pace for the robot), plus a
  ``go_to`` if it does not reach the object;
- its stream's time: that work, plus the communication's if it is a human who must be told
  where the object is first (the communication also takes the robot's stream);
- its social price: a walk if it must walk, a communication if it must be told.

Then, each part at its least over the agents: the social prices add up; the streams' time and
the physical work are poured onto the agents' streams from where they stand (the makespan is at
least the level they reach, and at least what the quickest agent to remove any one object would
end at; so for the busiest agent's work). The plan's cost being the makespan, the busiest
agent's work, the walks, the waits and the communications, each weighed
(:class:`~clients.planner.rules.SocialRules`), every part is a lower bound of its own and the
sum never overestimates (but for the floats' rounding: a plan dearer or cheaper than another by
a rounding error only is the same cost to the search).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from clients.beliefs import Knowledge
from clients.planner.rules import SocialRules
from clients.planner.state import PlanningState

__all__ = ["filled", "lower_bound"]

#: what an agent believes that makes the robot speak to it before it acts on the object
_MUST_BE_TOLD = frozenset({Knowledge.UNKNOWN, Knowledge.DISTINCT})


def filled(levels: Sequence[float], amount: float) -> float:
    """The least level ``T`` such that raising every level below it to ``T`` takes ``amount``
    (water filling): what the highest of ``levels`` is at least once ``amount`` is added to them
    in any way."""
    ordered = sorted(levels)
    poured, n = amount, len(ordered)
    for i, level in enumerate(ordered):
        ceiling = ordered[i + 1] if i + 1 < n else math.inf
        room = (ceiling - level) * (i + 1)
        if poured <= room:
            return level + poured / (i + 1)
        poured -= room
    return ordered[-1] if ordered else 0.0


def lower_bound(state: PlanningState, retired: Iterable[str], rules: SocialRules) -> float:
    """At most what doing the rest of the task from ``state`` costs under ``rules``, the agents
    ``retired`` doing no more physical work (``math.inf``: an object nobody left can remove)."""
    durations = rules.durations
    done = frozenset(retired)
    robot = state.robot
    robot_works = robot not in done
    clocks = dict(zip(state.agents, state.clock, strict=True))
    works = dict(zip(state.agents, state.work, strict=True))
    makespan, busiest = state.makespan, state.busiest
    for agent, _ in state.holding:
        throw = durations.throw * (durations.robot_pace if agent == robot else 1.0)
        clocks[agent] += throw
        works[agent] += throw
        makespan, busiest = max(makespan, clocks[agent]), max(busiest, works[agent])
    active = [a for a in state.agents if a not in done]
    handling = durations.pick + durations.throw
    # per agent: its work for an object it reaches, whether it may walk to one
    own = [(a, handling * (durations.robot_pace if a == robot else 1.0)) for a in active]
    walkers = state.walkers
    speaking = durations.speak * (2.0 if robot_works else 1.0)
    streams = physical = social = 0.0
    for obj in state.on_table:
        least_stream = least_work = least_price = least_end = least_busy = math.inf
        for agent, handled in own:
            work, price = handled, 0.0
            if not state.reaches(agent, obj):
                if agent not in walkers:
                    continue
                work += durations.go_to
                price += rules.walk
            stream = took = work
            if agent != robot and state.knowledge(agent, obj) in _MUST_BE_TOLD:
                price += rules.speech
                stream += speaking
                took += durations.speak
            least_stream = min(least_stream, stream)
            least_work = min(least_work, work)
            least_price = min(least_price, price)
            least_end = min(least_end, clocks[agent] + took)
            least_busy = min(least_busy, works[agent] + work)
        if math.isinf(least_work):
            return math.inf
        makespan, busiest = max(makespan, least_end), max(busiest, least_busy)
        streams += least_stream
        physical += least_work
        social += least_price
    makespan = max(makespan, filled([clocks[a] for a in active], streams))
    busiest = max(busiest, filled([works[a] for a in active], physical))
    return (
        social
        + rules.time * (makespan - state.makespan)
        + rules.balance * (busiest - state.busiest)
    )
