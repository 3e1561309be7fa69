"""The "clean the table" domain, and :func:`plan`, which solves it over a belief snapshot.

Tasks and methods (alternatives in this order; objects sorted, agents in the task's order):

- ``clean_the_table()``: done when every object is in the container; otherwise, for each object
  still on the table and each agent, ``remove(agent, obj)`` then ``clean_the_table()``;
- ``remove(agent, obj)``: ``pick`` then ``throw`` if the agent reaches it; otherwise, for a human,
  ``go_to`` it first.

Operators (preconditions; effects):

- ``go_to(agent, obj)``: a human, obj on the table, not already reached; the agent reaches obj and
  only it;
- ``pick(agent, obj)``: the agent reaches obj, on the table, and holds nothing; it holds obj;
- ``throw(agent, obj, container)``: it holds obj; obj is in the container (thrown from where the
  agent stands);
- ``inform(robot, agent, obj)`` / ``contradict(...)``: the agent does not know / believes
  another position; it shares the robot's belief.

Communication, HATP's way: before each action of a non-robot agent, its beliefs on the objects
the action needs are checked (``go_to`` and ``pick`` need obj's position; ``throw`` needs the
container's, which does not move and is not belief-tracked): an unknown position brings an
``inform``, a distinct one a ``contradict``, just before that action and linked to it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from functools import partial

from clients.beliefs import BeliefSnapshot, Knowledge
from clients.errors import NoPlan, UnknownAgent, client_error
from clients.planner.actions import Action, ActionKind
from clients.planner.htn import Domain, Subtask, Task, find_plan
from clients.planner.plan import PlanStep, SharedPlan
from clients.planner.rules import DEFAULT_RULES, SocialRules
from clients.planner.state import PlanningState
from clients.planner.task import CleanTheTable

__all__ = ["CLEAN_THE_TABLE", "REMOVE", "clean_the_table_domain", "plan"]

Alternatives = Sequence[Sequence[Subtask[PlanningState, Action]]]


# -- methods ------------------------------------------------------------------------------------


def _remove_next(state: PlanningState) -> Alternatives:
    """Nothing when the table is clean; else each object and each agent to remove it next."""
    if state.done:
        return [[]]
    return [
        [REMOVE(agent, obj), CLEAN_THE_TABLE()]
        for obj in sorted(state.on_table)
        for agent in state.agents
    ]


def _within_reach(state: PlanningState, agent: str, obj: str) -> Alternatives:
    if not state.reaches(agent, obj):
        return []
    pick = Action(ActionKind.PICK, agent, obj)
    return [[pick, Action(ActionKind.THROW, agent, obj, state.container)]]


def _after_walking(state: PlanningState, agent: str, obj: str) -> Alternatives:
    if state.reaches(agent, obj) or not state.can_walk(agent):
        return []
    return [
        [
            Action(ActionKind.GO_TO, agent, obj),
            Action(ActionKind.PICK, agent, obj),
            Action(ActionKind.THROW, agent, obj, state.container),
        ]
    ]


REMOVE: Task[PlanningState, Action] = Task("remove", (_within_reach, _after_walking))
CLEAN_THE_TABLE: Task[PlanningState, Action] = Task("clean_the_table", (_remove_next,))


# -- operators ----------------------------------------------------------------------------------


def _go_to(state: PlanningState, action: Action) -> PlanningState | None:
    if not state.can_walk(action.agent) or action.object not in state.on_table:
        return None
    if state.reaches(action.agent, action.object):
        return None
    return state.walked(action.agent, action.object)


def _pick(state: PlanningState, action: Action) -> PlanningState | None:
    agent, obj = action.agent, action.object
    if obj not in state.on_table or not state.reaches(agent, obj):
        return None
    if state.held_by(agent) is not None:
        return None
    return state.picked(agent, obj)


def _throw(state: PlanningState, action: Action) -> PlanningState | None:
    if action.target != state.container or state.held_by(action.agent) != action.object:
        return None
    return state.thrown_away(action.agent, action.object)


def _tell(needs: Knowledge, state: PlanningState, action: Action) -> PlanningState | None:
    addressee = action.addressee
    if action.agent != state.robot or addressee is None:
        return None
    if state.knowledge(addressee, action.object) is not needs:
        return None
    return state.told_of(addressee, action.object)


_OPERATORS: Mapping[ActionKind, Callable[[PlanningState, Action], PlanningState | None]] = {
    ActionKind.GO_TO: _go_to,
    ActionKind.PICK: _pick,
    ActionKind.THROW: _throw,
    ActionKind.INFORM: partial(_tell, Knowledge.UNKNOWN),
    ActionKind.CONTRADICT: partial(_tell, Knowledge.DISTINCT),
}

#: the actions that need their agent to know where their object is
_NEED_POSITION = frozenset({ActionKind.GO_TO, ActionKind.PICK})

#: what the robot says, by what the agent believes
_COMMUNICATION = {Knowledge.UNKNOWN: ActionKind.INFORM, Knowledge.DISTINCT: ActionKind.CONTRADICT}


def _communications(state: PlanningState, action: Action) -> Sequence[Action]:
    """What the robot must tell ``action``'s agent first, for it to know where to act."""
    if action.agent == state.robot or action.kind not in _NEED_POSITION:
        return ()
    kind = _COMMUNICATION.get(state.knowledge(action.agent, action.object))
    if kind is None:
        return ()
    return (Action(kind, state.robot, action.object, action.agent),)


def _cheapest_removal(state: PlanningState, obj: str, rules: SocialRules) -> float:
    """The least ``obj``, on the table, can cost to remove: picked and thrown by one agent,
    which walks to it first if it does not reach it, and is told first what it must be."""
    costs = []
    for agent in state.agents:
        cost = 2 * rules.effort(agent, state.robot)
        if not state.reaches(agent, obj):
            if not state.can_walk(agent):
                continue
            cost += rules.walk
        if agent != state.robot and state.knowledge(agent, obj) in _COMMUNICATION:
            cost += rules.speech
        costs.append(cost)
    return min(costs, default=math.inf)


def clean_the_table_domain(rules: SocialRules) -> Domain[PlanningState, Action]:
    """The domain, its actions priced by ``rules``."""

    def cost(state: PlanningState, action: Action) -> float:
        return rules.cost(action, state.robot)

    def estimate(state: PlanningState, agenda: Sequence[object]) -> float:
        # every action is about one object: the sum of each object's cheapest removal, from
        # now on, never overestimates (reach changes only by walking, beliefs only by telling)
        held = sum(rules.effort(agent, state.robot) for agent, _ in state.holding)
        return held + sum(_cheapest_removal(state, obj, rules) for obj in state.on_table)

    return Domain(
        "clean the table",
        operators=_OPERATORS,
        cost=cost,
        supports=_communications,
        estimate=estimate,
    )


# -- the entry point ----------------------------------------------------------------------------


def _check(beliefs: BeliefSnapshot, task: CleanTheTable) -> None:
    for agent in task.agents:
        if agent not in beliefs.agents:
            raise client_error(
                UnknownAgent,
                f"{agent} is not an agent of the belief snapshot "
                f"(agents: {', '.join(beliefs.agents)})",
                agent=agent,
            )
    for obj in sorted(task.objects):
        if obj not in beliefs.objects:
            raise client_error(
                NoPlan,
                f"{obj} is not a movable object of the belief snapshot "
                f"(objects: {', '.join(beliefs.objects) or 'none'})",
                reason="not_movable",
                object=obj,
            )
        if beliefs.knowledge(beliefs.robot, obj) is Knowledge.ROBOT_UNKNOWN:
            raise client_error(
                NoPlan,
                f"the robot does not know where {obj} is: it cannot plan to clean it away",
                reason="robot_unknown",
                object=obj,
            )
    walkers = [a for a in task.agents if a in beliefs.humans]
    for obj in sorted(task.objects):
        if not walkers and not any(beliefs.reaches(a, obj) for a in task.agents):
            raise client_error(
                NoPlan,
                f"nobody can reach {obj}: none of {', '.join(task.agents)} reaches it, "
                "and there is no human to walk to it",
                reason="unreachable",
                object=obj,
            )


def plan(
    beliefs: BeliefSnapshot, task: CleanTheTable, rules: SocialRules = DEFAULT_RULES
) -> SharedPlan:
    """A least-cost shared plan for ``task``, from what ``beliefs`` say, priced by ``rules``.

    Raises :class:`~clients.errors.UnknownAgent` for an agent not in the snapshot,
    :class:`~clients.errors.NoPlan` (``detail``: ``reason``, ``object``) when an object's
    position is unknown to the robot or nobody can get to it. A table with nothing to clean
    gives an empty plan."""
    _check(beliefs, task)
    state = PlanningState.initial(beliefs, task.agents, task.objects, task.container)
    solution = find_plan(clean_the_table_domain(rules), state, [CLEAN_THE_TABLE()])
    if solution is None:
        raise client_error(
            NoPlan,
            f"no plan takes {', '.join(sorted(task.objects))} from {task.table} into "
            f"{task.container} with {', '.join(task.agents)}",
            reason="no_decomposition",
            object=None,
        )
    steps = []
    for index, planned in enumerate(solution.steps):
        agent = planned.action.agent
        after = tuple(i for i in planned.after if solution.steps[i].action.agent != agent)
        steps.append(PlanStep(index, planned.action, after))
    return SharedPlan(tuple(steps), solution.cost)
