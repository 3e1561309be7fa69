"""The belief-aware HTN planner, in the manner of HATP: a shared plan for "clean the table".

The plan is computed over a :class:`~clients.beliefs.BeliefSnapshot`: one stream of actions per
agent (the robot's own picks and throws among them), each action with its duration, the plan's
cost from its makespan and the social rules. Before an action of a human, the planner checks
what that human believes of the objects it needs, and has the robot ``inform`` (an unknown
position) or ``contradict`` (a distinct one) just before, with a causal link from the
communication to the action::

    from clients import KnowledgeClient
    from clients.beliefs import read_beliefs
    from clients.planner import SocialRules, plan, read_task

    with KnowledgeClient() as kb:
        beliefs = read_beliefs(kb)
        task = read_task(kb, ["ROBOT", "PATRICK"])
    shared = plan(beliefs, task, SocialRules(walk=4.0))
    print(shared.render())

The modules: :mod:`~clients.planner.actions` (the actions), :mod:`~clients.planner.plan` (the
shared plan), :mod:`~clients.planner.rules` (the durations and the social rules: the cost),
:mod:`~clients.planner.htn` (the generic engine), :mod:`~clients.planner.state` (the planning
state), :mod:`~clients.planner.task` (the goal, read from the robot's model),
:mod:`~clients.planner.domain` (the "clean the table" domain and :func:`plan`),
:mod:`~clients.planner.schedule` (the actions on the streams: times, links),
:mod:`~clients.planner.bound` (the search's lower bound of the cost left).
"""

from clients.planner.actions import Action, ActionKind
from clients.planner.domain import plan
from clients.planner.plan import CausalLink, PlanStep, SharedPlan
from clients.planner.rules import DEFAULT_RULES, Durations, SocialRules
from clients.planner.task import CleanTheTable, read_task

__all__ = [
    "DEFAULT_RULES",
    "Action",
    "ActionKind",
    "CausalLink",
    "CleanTheTable",
    "Durations",
    "PlanStep",
    "SharedPlan",
    "SocialRules",
    "plan",
    "read_task",
]
