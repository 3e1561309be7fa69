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

from collections.abc import Iterator, Sequence

from pyoxigraph import Variable

from oro_server.facts import FactView
from oro_server.types import Pattern, Term


def solutions(
    facts: FactView, patterns: Sequence[Pattern], variables: Sequence[str]
) -> list[dict[str, Term]]:
    """The distinct solutions of the patterns, projected on ``variables`` (in first-seen order)."""
    seen: set[tuple[Term | None, ...]] = set()
    rows: list[dict[str, Term]] = []
    for binding in _join(facts, list(patterns), {}):
        key = tuple(binding.get(v) for v in variables)
        if key in seen:
            continue
        seen.add(key)
        rows.append({v: binding[v] for v in variables if v in binding})
    return rows


def holds(facts: FactView, patterns: Sequence[Pattern]) -> bool:
    """Whether the patterns have at least one solution."""
    return next(_join(facts, list(patterns), {}), None) is not None


def _join(
    facts: FactView, remaining: list[Pattern], binding: dict[str, Term]
) -> Iterator[dict[str, Term]]:
    if not remaining:
        yield binding
        return
    index = _most_bound(remaining, binding)
    pattern = remaining[index]
    rest = remaining[:index] + remaining[index + 1 :]
    bound = [_resolve(t, binding) for t in pattern]
    for triple in facts.match(*bound):
        extended = _extend(pattern, triple, binding)
        if extended is not None:
            yield from _join(facts, rest, extended)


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
