"""Basic graph patterns evaluated in memory, over a model's closed facts.

A find without FILTERs is answered here, from the reasoner's indexes (and the shared T-box),
without going through SPARQL: it is the hot path of perception-rate clients and of event
subscriptions, and it does not slow down as the store accumulates deleted versions. Finds with
FILTERs, and the SPARQL endpoint, go to the store; a contract test checks both give the same
solutions.

Patterns are joined one at a time, each time picking the pattern with the fewest unbound
positions given what is already bound (ties: the order written).
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence

from pyoxigraph import Variable

from oro_server.exceptions import QueryTimeout
from oro_server.facts import FactView
from oro_server.types import Pattern, Term


def solutions(
    facts: FactView,
    patterns: Sequence[Pattern],
    variables: Sequence[str],
    *,
    budget_s: float | None = None,
) -> list[dict[str, Term]]:
    """The distinct solutions of the patterns, projected on ``variables`` (in first-seen order).

    With ``budget_s``, gives up with :class:`QueryTimeout` once that much time has gone (so a
    caller can hand a pathological query to an engine that runs off the caller's thread)."""
    seen: set[tuple[Term | None, ...]] = set()
    rows: list[dict[str, Term]] = []
    for binding in _join(facts, list(patterns), {}, _Budget(budget_s)):
        key = tuple(binding.get(v) for v in variables)
        if key in seen:
            continue
        seen.add(key)
        rows.append({v: binding[v] for v in variables if v in binding})
    return rows


def holds(facts: FactView, patterns: Sequence[Pattern], *, budget_s: float | None = None) -> bool:
    """Whether the patterns have at least one solution (``budget_s`` as for :func:`solutions`)."""
    return next(_join(facts, list(patterns), {}, _Budget(budget_s)), None) is not None


#: How many candidate triples are examined between two looks at the clock.
_CLOCK_EVERY = 256


class _Budget:
    """Counts the work of a join and stops it once its time is up."""

    __slots__ = ("budget_s", "count", "deadline")

    def __init__(self, budget_s: float | None) -> None:
        self.budget_s = budget_s
        self.deadline = None if budget_s is None else time.perf_counter() + budget_s
        self.count = 0

    def tick(self) -> None:
        self.count += 1
        if (
            self.deadline is not None
            and self.count % _CLOCK_EVERY == 0
            and time.perf_counter() > self.deadline
        ):
            raise QueryTimeout(
                f"the in-memory evaluation took more than {self.budget_s:g} s",
                budget_s=self.budget_s,
            )


def _join(
    facts: FactView, remaining: list[Pattern], binding: dict[str, Term], budget: _Budget
) -> Iterator[dict[str, Term]]:
    if not remaining:
        yield binding
        return
    index = _most_bound(remaining, binding)
    pattern = remaining[index]
    rest = remaining[:index] + remaining[index + 1 :]
    bound = [_resolve(t, binding) for t in pattern]
    for triple in facts.match(*bound):
        budget.tick()
        extended = _extend(pattern, triple, binding)
        if extended is not None:
            yield from _join(facts, rest, extended, budget)


def _resolve(part: Term | Variable, binding: dict[str, Term]) -> Term | None:
    if isinstance(part, Variable):
        return binding.get(part.value)
    return part


def _most_bound(patterns: list[Pattern], binding: dict[str, Term]) -> int:
    best, best_free = 0, 4
    for i, pattern in enumerate(patterns):
        free = sum(
            1 for part in pattern if isinstance(part, Variable) and part.value not in binding
        )
        if free < best_free:
            best, best_free = i, free
            if free == 0:
                break
    return best


def _extend(
    pattern: Pattern, triple: tuple[Term, Term, Term], binding: dict[str, Term]
) -> dict[str, Term] | None:
    extended = binding
    for part, term in zip(pattern, triple, strict=True):
        if not isinstance(part, Variable):
            continue
        name = part.value
        current = extended.get(name)
        if current is None:
            if extended is binding:
                extended = dict(binding)
            extended[name] = term
        elif current != term:
            return None
    return extended
