"""Basic graph patterns evaluated in memory, over a model's closed facts.

A find without FILTERs is answered here, from the reasoner's indexes (and the shared T-box),
without going through SPARQL: it is the hot path of perception-rate clients and of event
subscriptions, and it does not slow down as the store accumulates deleted versions. Finds with
FILTERs, and the SPARQL endpoint, go to the store; a contract test checks both give the same
solutions.

Patterns are joined one at a time, each time picking the pattern with the fewest unbound
positions given what is already bound (ties: the order written; see
:func:`~oro_server.compiled_join.next_pattern`). Over triple indexes (a
:class:`~oro_server.index.TripleIndex`, or a :class:`~oro_server.index.UnionFacts` of them,
what a model's view is) :func:`solutions` and :func:`holds` run the query compiled
(:mod:`oro_server.compiled_join`); over any other :class:`FactView`, or for a query too large to
compile, the streaming join here: both give the same list.

The event bus keeps its subscriptions' solutions up to date incrementally with
:func:`solutions_using` (the solutions that use one of some triples: a change's added or
removed ones) and :func:`holds_with` (is a stored solution still true), through
:class:`ModelMatcher`.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator, Mapping, Sequence

from pyoxigraph import Variable

from oro_server.compiled_join import Budget, compile_join, next_pattern
from oro_server.facts import FactView
from oro_server.grammar import pattern_variables
from oro_server.index import TripleIndex, UnionFacts
from oro_server.types import Binding, Pattern, Term, Triple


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
    views = _indexes(facts)
    if views is not None:
        compiled = compile_join(tuple(patterns), tuple(variables), len(views))
        if compiled is not None:  # the budget is the join's: compiling is bounded, and cached
            return compiled.solutions(views, Budget(budget_s))
    budget = Budget(budget_s)
    seen: set[tuple[Term | None, ...]] = set()
    rows: list[dict[str, Term]] = []
    for binding in _join(facts, list(patterns), {}, budget):
        key = tuple(binding.get(v) for v in variables)
        if key in seen:
            continue
        seen.add(key)
        rows.append({v: binding[v] for v in variables if v in binding})
    return rows


def holds(facts: FactView, patterns: Sequence[Pattern], *, budget_s: float | None = None) -> bool:
    """Whether the patterns have at least one solution (``budget_s`` as for :func:`solutions`)."""
    views = _indexes(facts)
    if views is not None:
        compiled = compile_join(tuple(patterns), (), len(views), exists=True)
        if compiled is not None:
            return compiled.exists(views, Budget(budget_s))
    return next(_join(facts, list(patterns), {}, Budget(budget_s)), None) is not None


def _indexes(facts: FactView) -> tuple[TripleIndex, ...] | None:
    """The triple indexes ``facts`` reads, if that is what it is."""
    if isinstance(facts, TripleIndex):
        return (facts,)
    if isinstance(facts, UnionFacts):
        return facts.views
    return None


def _join(
    facts: FactView, remaining: list[Pattern], binding: dict[str, Term], budget: Budget
) -> Iterator[dict[str, Term]]:
    if not remaining:
        yield binding
        return
    index = next_pattern(_free(p, binding) for p in remaining)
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


def _free(pattern: Pattern, binding: dict[str, Term]) -> int:
    return sum(1 for part in pattern if isinstance(part, Variable) and part.value not in binding)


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


# -- incremental evaluation, for the event bus -------------------------------------------------


def solutions_using(
    facts: FactView,
    patterns: Sequence[Pattern],
    variables: Sequence[str],
    triples: Collection[Triple],
) -> list[dict[str, Term]]:
    """The distinct solutions (projected as by :func:`solutions`) that use at least one of
    ``triples``: each triple that is in ``facts`` unified with each pattern it fits, the other
    patterns joined against ``facts``. Its cost follows ``triples``, not the solutions."""
    by_predicate: dict[Term, list[Triple]] | None = None
    seen: set[tuple[Term | None, ...]] = set()
    rows: list[dict[str, Term]] = []
    budget = Budget(None)
    pattern_list = list(patterns)
    for i, pattern in enumerate(pattern_list):
        predicate = pattern[1]
        candidates: Collection[Triple]
        if isinstance(predicate, Variable):
            candidates = triples
        else:
            if by_predicate is None:
                by_predicate = {}
                for triple in triples:
                    by_predicate.setdefault(triple[1], []).append(triple)
            candidates = by_predicate.get(predicate, ())
        rest = pattern_list[:i] + pattern_list[i + 1 :]
        for triple in candidates:
            seed = _unify(pattern, triple)
            if seed is None or triple not in facts:
                continue
            for binding in _join(facts, rest, seed, budget):
                key = tuple(binding.get(v) for v in variables)
                if key in seen:
                    continue
                seen.add(key)
                rows.append({v: binding[v] for v in variables if v in binding})
    return rows


def holds_with(facts: FactView, patterns: Sequence[Pattern], binding: Mapping[str, Term]) -> bool:
    """Whether the patterns have a solution that agrees with ``binding`` (the variables it does
    not bind are free)."""
    views = _indexes(facts)
    if views is not None:
        compiled = compile_join(tuple(patterns), (), len(views), given=tuple(binding), exists=True)
        if compiled is not None:
            return compiled.exists(views, Budget(None), [binding[name] for name in compiled.given])
    return next(_join(facts, list(patterns), dict(binding), Budget(None)), None) is not None


def _unify(pattern: Pattern, triple: Triple) -> dict[str, Term] | None:
    for part, term in zip(pattern, triple, strict=True):
        if not isinstance(part, Variable) and part != term:
            return None
    return _extend(pattern, triple, {})


class WithTriples:
    """A :class:`FactView`: ``facts`` and some more triples (what held before a removal)."""

    def __init__(self, facts: FactView, extra: Collection[Triple]) -> None:
        self._facts = facts
        self._extra = TripleIndex(t for t in extra if t not in facts)

    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        yield from self._facts.match(s, p, o)
        yield from self._extra.match(s, p, o)

    def __contains__(self, triple: object) -> bool:
        return triple in self._facts or triple in self._extra

    def __len__(self) -> int:
        return len(self._facts) + len(self._extra)


class ModelMatcher:
    """The event bus's :class:`~oro_server.events.Matcher` over each model's facts (``view``
    gives them, as they are now), projecting the ``*`` out as a find does."""

    def __init__(self, view: Callable[[str], FactView]) -> None:
        self._view = view

    def solutions(self, model: str, patterns: Sequence[Pattern]) -> list[Binding]:
        return list(solutions(self._view(model), patterns, pattern_variables(patterns)))

    def new_solutions(
        self, model: str, patterns: Sequence[Pattern], added: Collection[Triple]
    ) -> list[Binding]:
        variables = pattern_variables(patterns)
        return list(solutions_using(self._view(model), patterns, variables, added))

    def lost_candidates(
        self, model: str, patterns: Sequence[Pattern], removed: Collection[Triple]
    ) -> list[Binding]:
        before = WithTriples(self._view(model), removed)
        return list(solutions_using(before, patterns, pattern_variables(patterns), removed))

    def holds(self, model: str, patterns: Sequence[Pattern], binding: Binding) -> bool:
        return holds_with(self._view(model), patterns, binding)
