"""The "clean the table" domain, and :func:`plan`, which solves it over a belief snapshot.

Tasks and methods (alternatives in this order; objects sorted, and of objects alike to every
agent, reached by the same ones and believed the same way, only the first is tried: the others
would give the same plans under other names):

- ``clean_the_table(retired)``: done when every object is in the container; otherwise the agent
  whose stream is free first (of those not ``retired``) acts next: it throws what it holds, or
  ``remove(agent, obj)`` for each object on the table, then ``clean_the_table(retired)``; or it
  retires (``clean_the_table(retired | {agent})``). Deciding the streams in the order they are
  free keeps the search to one interleaving of them (an agent never stands idle to act later:
  it acts when it is free, or not any more);
- ``remove(agent, obj)``: ``pick`` then ``throw`` if the agent reaches it; otherwise, for a human,
  ``go_to`` it first.

Operators (preconditions; effects), each scheduled on its agent's stream
(:mod:`~clients.planner.schedule`; :mod:`~clients.planner.rules` has the durations):

- ``go_to(agent, obj)``: a human, obj on the table, not already reached; the agent reaches obj and
  only it;
- ``pick(agent, obj)``: the agent reaches obj, on the table, and holds nothing; it holds obj;
- ``throw(agent, obj, container)``: it holds obj; obj is in the container (thrown from where the
  agent stands);
- ``inform(robot, agent, obj)`` / ``contradict(...)``: the agent does not know / believes
  another position; it shares the robot's belief. It starts when both the robot and the
  listener are free, and takes both.

Communication, HATP's way: before each action of a non-robot agent, its beliefs on the objects
the action needs are checked (``go_to`` and ``pick`` need obj's position; ``throw`` needs the
container's, which does not move and is not belief-tracked): an unknown position brings an
``inform``, a distinct one a ``contradict``, just before that action and linked to it. The plan's
cost is the social rules' (:class:`~clients.planner.rules.SocialRules`): makespan, walks, waits,
the busiest agent's work, communications; the search prunes on :mod:`~clients.planner.bound`'s
lower bound of what is left.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from functools import partial

from clients.beliefs import BeliefSnapshot, Knowledge
from clients.errors import NoPlan, UnknownAgent, client_error
from clients.planner.actions import Action, ActionKind
from clients.planner.bound import lower_bound
from clients.planner.htn import Domain, Subtask, Task, TaskCall, find_plan
from clients.planner.plan import SharedPlan
from clients.planner.rules import DEFAULT_RULES, SocialRules
from clients.planner.schedule import scheduled, timing
from clients.planner.state import PlanningState
from clients.planner.task import CleanTheTable

__all__ = ["CLEAN_THE_TABLE", "REMOVE", "clean_the_table_domain", "plan"]

Alternatives = Sequence[Sequence[Subtask[PlanningState, Action]]]


# -- methods ------------------------------------------------------------------------------------


def _next_agent(state: PlanningState, retired: frozenset[str]) -> str | None:
    """The agent whose stream is free first, among those not retired (humans before the robot
    on a tie: the robot may have to speak to them first; then the task's order)."""
    active = [a for a in state.agents if a not in retired]
    if not active:
        return None
    return min(
        active,
        key=lambda a: (state.free_at(a), a == state.robot, state.agents.index(a)),
    )


def _distinct(state: PlanningState) -> list[str]:
    """The objects on the table, sorted, but those alike an earlier one: reached by the same
    agents and believed the same way by each (the state with one removed is the state with the
    other removed but for the names, so its plans cost the same)."""
    seen: set[tuple[tuple[bool, Knowledge], ...]] = set()
    distinct = []
    for obj in sorted(state.on_table):
        alike = tuple((state.reaches(a, obj), state.knowledge(a, obj)) for a in state.agents)
        if alike not in seen:
            seen.add(alike)
            distinct.append(obj)
    return distinct


def _remove_next(state: PlanningState, retired: frozenset[str] = frozenset()) -> Alternatives:
    """Nothing when the table is clean; else the agent free first acts next: it throws what it
    holds, or removes an object, or does no more physical work (it retires)."""
    if state.done:
        return [[]]
    agent = _next_agent(state, retired)
    if agent is None:
        return []
    held = state.held_by(agent)
    if held is not None:
        return [[Action(ActionKind.THROW, agent, held, state.container), CLEAN_THE_TABLE(retired)]]
    # what it reaches first, then what it must walk to, each object sorted; of objects alike
    # (the same to every agent) only the first, since removing another gives the same costs
    distinct = _distinct(state)
    reached = [o for o in distinct if state.reaches(agent, o)]
    walked = [o for o in distinct if o not in reached and state.can_walk(agent)]
    able = reached + walked
    return [
        *([REMOVE(agent, obj), CLEAN_THE_TABLE(retired)] for obj in able),
        [CLEAN_THE_TABLE(retired | {agent})],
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
    if action.agent != state.robot or addressee is None or addressee not in state.agents:
        return None
    if state.knowledge(addressee, action.object) is not needs:
        return None
    return state.told_of(addressee, action.object)


_EFFECTS: Mapping[ActionKind, Callable[[PlanningState, Action], PlanningState | None]] = {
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


def _retired(agenda: Sequence[Subtask[PlanningState, Action]]) -> frozenset[str]:
    """The agents the agenda's ``clean_the_table`` has retired (none before it is there)."""
    for item in agenda:
        if isinstance(item, TaskCall) and item.task is CLEAN_THE_TABLE:
            retired = item.args[0]
            assert isinstance(retired, frozenset)
            return retired
    return frozenset()


def clean_the_table_domain(rules: SocialRules) -> Domain[PlanningState, Action]:
    """The domain, its actions scheduled and priced by ``rules``."""
    durations = rules.durations

    def apply(
        effect: Callable[[PlanningState, Action], PlanningState | None],
    ) -> Callable[[PlanningState, Action], PlanningState | None]:
        def operator(state: PlanningState, action: Action) -> PlanningState | None:
            after = effect(state, action)
            if after is None:
                return None
            t = timing(state, action, durations)
            return after.scheduled(t.busy, t.end, t.physical)

        return operator

    def cost(state: PlanningState, action: Action) -> float:
        t = timing(state, action, durations)
        work = state.work[state.agents.index(t.busy[0])] + t.physical
        price = rules.time * max(0.0, t.end - state.makespan)
        price += rules.balance * max(0.0, work - state.busiest) + rules.wait * t.wait
        if action.kind is ActionKind.GO_TO:
            price += rules.walk
        if action.is_communication:
            price += rules.speech
        return price

    bounds: dict[tuple[PlanningState, frozenset[str]], float] = {}

    def estimate(state: PlanningState, agenda: Sequence[Subtask[PlanningState, Action]]) -> float:
        # the same state comes back under several agendas (a task, its method, its first
        # action): its bound is computed once
        key = (state, _retired(agenda))
        bound = bounds.get(key)
        if bound is None:
            bound = bounds[key] = lower_bound(state, key[1], rules)
        return bound

    return Domain(
        "clean the table",
        operators={kind: apply(effect) for kind, effect in _EFFECTS.items()},
        cost=cost,
        supports=_communications,
        estimate=estimate,
    )


# -- the entry point ----------------------------------------------------------------------------


def _check(beliefs: BeliefSnapshot, task: CleanTheTable, held: frozenset[str]) -> None:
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
        if obj not in held and beliefs.knowledge(beliefs.robot, obj) is Knowledge.ROBOT_UNKNOWN:
            raise client_error(
                NoPlan,
                f"the robot does not know where {obj} is: it cannot plan to clean it away",
                reason="robot_unknown",
                object=obj,
            )
    walkers = [a for a in task.agents if a in beliefs.humans]
    for obj in sorted(set(task.objects) - held):
        if not walkers and not any(beliefs.reaches(a, obj) for a in task.agents):
            raise client_error(
                NoPlan,
                f"nobody can reach {obj}: none of {', '.join(task.agents)} reaches it, "
                "and there is no human to walk to it",
                reason="unreachable",
                object=obj,
            )


def plan(
    beliefs: BeliefSnapshot,
    task: CleanTheTable,
    rules: SocialRules = DEFAULT_RULES,
    *,
    holding: Mapping[str, str] | None = None,
) -> SharedPlan:
    """A least-cost shared plan for ``task``, from what ``beliefs`` say, scheduled and priced by
    ``rules``; ``holding``: what an agent holds already (agent -> object: it is to be thrown).

    The steps are in the order they start (a stream's in its order); each waits for the other
    agents' steps it is linked to: a communication's listener's action waits for it, and the
    communication for the listener's step before (it is said just in time, when the listener
    gets there). Raises :class:`~clients.errors.UnknownAgent` for an agent not in the snapshot,
    :class:`~clients.errors.NoPlan` (``detail``: ``reason``, ``object``) when an object's
    position is unknown to the robot or nobody can get to it. A table with nothing to clean
    gives an empty plan."""
    held = dict(holding or {})
    _check(beliefs, task, frozenset(held.values()))
    state = PlanningState.initial(beliefs, task.agents, task.objects, task.container, held)
    domain = clean_the_table_domain(rules)
    solution = find_plan(domain, state, [CLEAN_THE_TABLE(frozenset())])
    if solution is None:
        raise client_error(
            NoPlan,
            f"no plan takes {', '.join(sorted(task.objects))} from {task.table} into "
            f"{task.container} with {', '.join(task.agents)}",
            reason="no_decomposition",
            object=None,
        )
    return scheduled(solution, state, domain, rules.durations)
