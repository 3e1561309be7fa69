"""A generic HTN engine: total-order decomposition, least-cost by depth-first branch and bound.

The domain is plain Python, in the manner of GTPyhop, but with functions registered instead of
names:

- an *operator* is a function ``(state, action) -> new state | None`` (``None``: its
  preconditions do not hold), registered under its actions' ``kind``;
- a *compound task* is a :class:`Task`: a name (for people) and its *methods*, functions
  ``(state, *args) -> alternatives``, each alternative a sequence of subtasks (a primitive
  action, or ``task(*args)``: a :class:`TaskCall`); a method that does not apply returns no
  alternative;
- ``cost(state, action)`` prices each action (non-negative);
- ``supports(state, action)``, optional: the actions to insert just before ``action`` for it to
  be possible, each then a causal link to it (HATP's communication actions);
- ``estimate(state, agenda)``, optional: a lower bound of what the rest will cost (it prunes;
  it must never overestimate).

:func:`find_plan` explores every decomposition, depth first: methods in the order the task
gives them, alternatives in the order the method returns them. A branch is cut as soon as its
cost plus the estimate reaches the best plan's cost, or when it reaches a (state, agenda) pair
already reached at no greater cost. Among plans of equal cost the first found is kept, so the
result is deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeAlias, TypeVar

__all__ = [
    "Domain",
    "Planned",
    "Primitive",
    "Solution",
    "Task",
    "TaskCall",
    "find_plan",
]


class Primitive(Hashable, Protocol):
    """What the engine needs of an action: a hashable value with a kind, its operator's key."""

    @property
    def kind(self) -> Hashable: ...


S = TypeVar("S", bound=Hashable)
P = TypeVar("P", bound=Primitive)


@dataclass(frozen=True, slots=True, eq=False)
class Task(Generic[S, P]):
    """A compound task and its methods, tried in this order. Call it to make a subtask."""

    name: str
    methods: tuple[Callable[..., Sequence[Sequence[Subtask[S, P]]]], ...]

    def __call__(self, *args: Hashable) -> TaskCall[S, P]:
        return TaskCall(self, args)

    def __repr__(self) -> str:
        return f"Task({self.name!r})"


@dataclass(frozen=True, slots=True)
class TaskCall(Generic[S, P]):
    """A compound task to decompose, with its arguments."""

    task: Task[S, P]
    args: tuple[Hashable, ...] = ()

    def __str__(self) -> str:
        return f"{self.task.name}({', '.join(str(a) for a in self.args)})"


Subtask: TypeAlias = TaskCall[S, P] | P


def _no_support(state: Any, action: Any) -> Sequence[Any]:
    return ()


def _no_estimate(state: Any, agenda: Sequence[Any]) -> float:
    return 0.0


@dataclass(frozen=True, slots=True)
class Domain(Generic[S, P]):
    """The operators, the action costs, and the optional supports and estimate."""

    name: str
    #: per action kind (any hashable key, as the actions' ``kind``), its operator:
    #: ``(state, action) -> new state | None``
    operators: Mapping[Any, Callable[[S, P], S | None]]
    #: what an action costs in a state (non-negative)
    cost: Callable[[S, P], float]
    #: the actions to insert just before an action (each then linked to it)
    supports: Callable[[S, P], Sequence[P]] = field(default=_no_support)
    #: a lower bound of the cost of doing an agenda from a state
    estimate: Callable[[S, Sequence[Subtask[S, P]]], float] = field(default=_no_estimate)

    def apply(self, state: S, action: P) -> S | None:
        """``action``'s operator on ``state`` (``None``: not applicable)."""
        operator = self.operators.get(action.kind)
        if operator is None:
            raise KeyError(f"the {self.name} domain has no operator for {action.kind!r} actions")
        return operator(state, action)


@dataclass(frozen=True, slots=True)
class Planned(Generic[P]):
    """One action of a solution, and the earlier actions it was inserted to support it."""

    action: P
    #: indices (in the solution) of the supporting actions it must wait for
    after: tuple[int, ...] = ()


@dataclass(frozen=True, slots=True)
class Solution(Generic[P]):
    """A least-cost plan: its actions in order, its cost, and how much the search explored."""

    steps: tuple[Planned[P], ...]
    cost: float
    #: the search nodes visited (decompositions and actions tried)
    explored: int


class _Search(Generic[S, P]):
    def __init__(self, domain: Domain[S, P]) -> None:
        self.domain = domain
        self.best: tuple[Planned[P], ...] | None = None
        self.best_cost = math.inf
        self.reached: dict[tuple[S, tuple[Subtask[S, P], ...]], float] = {}
        self.explored = 0

    def run(
        self, state: S, agenda: tuple[Subtask[S, P], ...], cost: float, done: list[Planned[P]]
    ) -> None:
        self.explored += 1
        if cost + self.domain.estimate(state, agenda) >= self.best_cost:
            return
        key = (state, agenda)
        if self.reached.get(key, math.inf) <= cost:
            return
        self.reached[key] = cost
        if not agenda:
            self.best, self.best_cost = tuple(done), cost
            return
        head, rest = agenda[0], agenda[1:]
        if isinstance(head, TaskCall):
            for method in head.task.methods:
                for alternative in method(state, *head.args):
                    self.run(state, (*alternative, *rest), cost, done)
            return
        self._act(state, head, rest, cost, done)

    def _act(
        self,
        state: S,
        action: P,
        rest: tuple[Subtask[S, P], ...],
        cost: float,
        done: list[Planned[P]],
    ) -> None:
        depth = len(done)
        try:
            links: list[int] = []
            current = state
            for support in self.domain.supports(state, action):
                after = self.domain.apply(current, support)
                if after is None:
                    return
                cost += self.domain.cost(current, support)
                links.append(len(done))
                done.append(Planned(support))
                current = after
            after = self.domain.apply(current, action)
            if after is None:
                return
            cost += self.domain.cost(current, action)
            done.append(Planned(action, tuple(links)))
            self.run(after, rest, cost, done)
        finally:
            del done[depth:]


def find_plan(
    domain: Domain[S, P], state: S, agenda: Sequence[Subtask[S, P]]
) -> Solution[P] | None:
    """A least-cost decomposition of ``agenda`` from ``state`` into actions (``None``: none)."""
    search = _Search(domain)
    search.run(state, tuple(agenda), 0.0, [])
    if search.best is None:
        return None
    return Solution(search.best, search.best_cost, search.explored)
