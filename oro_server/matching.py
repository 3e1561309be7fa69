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
:class:`ModelMatcher`; over triple indexes they are compiled too
(:func:`~oro_server.compiled_join.compile_seeded`: the triples are one more loop, outside the
join), with the same answers in the same order as the streaming join here.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from typing import cast

from pyoxigraph import Variable

from oro_server.compiled_join import Budget, compile_join, compile_seeded, next_pattern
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
    views = _indexes(facts)
    if views is not None:
        compiled = _using_compiled(views, tuple(patterns), tuple(variables), triples)
        if compiled is not None:
            return compiled
    seen: set[tuple[Term | None, ...]] = set()
    rows: list[dict[str, Term]] = []
    budget = Budget(None)
    pattern_list = list(patterns)
    for i, candidates in _seeds(pattern_list, triples):
        pattern = pattern_list[i]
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


def _seeds(
    patterns: Sequence[Pattern], triples: Collection[Triple]
) -> Iterator[tuple[int, Collection[Triple]]]:
    """Each pattern's index, and the triples that may fit it: those with its predicate, when it
    is a constant (in ``triples``' order)."""
    by_predicate: dict[Term, list[Triple]] | None = None
    for i, pattern in enumerate(patterns):
        predicate = pattern[1]
        if isinstance(predicate, Variable):
            yield i, triples
            continue
        if by_predicate is None:
            by_predicate = {}
            for triple in triples:
                by_predicate.setdefault(triple[1], []).append(triple)
        yield i, by_predicate.get(predicate, ())


def _using_compiled(
    views: Sequence[TripleIndex],
    patterns: tuple[Pattern, ...],
    variables: tuple[str, ...],
    triples: Collection[Triple],
) -> list[dict[str, Term]] | None:
    """:func:`solutions_using` over triple indexes, each pattern's seeds joined by a compiled
    function; ``None`` when one of them does not compile."""
    rows: list[dict[str, Term]] = []
    seen: set[tuple[Term, ...]] | None = None
    budget = Budget(None)
    for i, candidates in _seeds(patterns, triples):
        if not candidates:
            continue
        compiled = compile_seeded(patterns, variables, len(views), i)
        if compiled is None:
            return None
        found = compiled.seeded(views, budget, candidates)
        if not rows:  # the first pattern's rows are distinct already
            rows = found
            continue
        if seen is None:
            seen = {tuple(row.values()) for row in rows}
        for row in found:
            key = tuple(row.values())
            if key not in seen:
                seen.add(key)
                rows.append(row)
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
    gives them, as they are now), projecting the ``*`` out as a find does.

    :meth:`lost_candidates` reads the removed triples through an index of them, made once for
    the triples and kept while the same ones come again: every subscription of every model a
    revision removed them from (a frame removes the same facts from many models)."""

    def __init__(self, view: Callable[[str], FactView]) -> None:
        self._view = view
        self._removed: tuple[frozenset[Triple], TripleIndex] | None = None

    def _removed_index(self, removed: Collection[Triple]) -> TripleIndex:
        """The removed triples, indexed (the last ones asked for are kept)."""
        kept = self._removed
        if kept is not None and (kept[0] is removed or kept[0] == removed):
            return kept[1]
        triples = removed if isinstance(removed, frozenset) else frozenset(removed)
        index = TripleIndex(triples)
        self._removed = (triples, index)
        return index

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
        facts = self._view(model)
        variables = pattern_variables(patterns)
        views = _indexes(facts)
        if views is not None:
            # after the model's views, a removed triple they still hold is skipped, as
            # :class:`WithTriples` leaves it out
            before = (*views, self._removed_index(removed))
            compiled = _using_compiled(before, tuple(patterns), tuple(variables), removed)
            if compiled is not None:
                return list(compiled)
        return list(solutions_using(WithTriples(facts, removed), patterns, variables, removed))

    def holds(self, model: str, patterns: Sequence[Pattern], binding: Binding) -> bool:
        triple = ground_triple(patterns, binding)
        if triple is not None:
            return triple in self._view(model)  # one look-up: no join to compile or run
        return holds_with(self._view(model), patterns, binding)

    def holds_each(
        self, model: str, patterns: Sequence[Pattern], bindings: Sequence[Binding]
    ) -> list[bool]:
        view = self._view(model)
        triples = ground_triples(patterns, bindings)
        if triples is None:
            return [holds_with(view, patterns, binding) for binding in bindings]
        views = _indexes(view)
        if views is None:
            return [triple in view for triple in triples]
        return [_held(views, triple) for triple in triples]


def ground_triples(patterns: Sequence[Pattern], bindings: Sequence[Binding]) -> list[Triple] | None:
    """The triple one pattern is with each of ``bindings`` written in, when each binds every
    variable of it; ``None`` otherwise (several patterns, a variable left free)."""
    if len(patterns) != 1:
        return None
    pattern = patterns[0]
    slots = [(i, t.value) for i, t in enumerate(pattern) if isinstance(t, Variable)]
    if len(slots) == 3 and len({name for _, name in slots}) == 3:  # ?s ?p ?o: no copying
        s, p, o = (name for _, name in slots)
        try:
            return [(b[s], b[p], b[o]) for b in bindings]
        except KeyError:
            return None
    triples: list[Triple] = []
    for binding in bindings:
        terms = list(pattern)
        for i, name in slots:
            value = binding.get(name)
            if value is None:
                return None
            terms[i] = value
        triples.append(cast(Triple, (terms[0], terms[1], terms[2])))  # every slot is written
    return triples


def _held(views: tuple[TripleIndex, ...], triple: Triple) -> bool:
    s, p, o = triple
    for view in views:
        inner = view.spo.get(s)
        if inner is not None:
            leaf = inner.get(p)
            if leaf is not None and o in leaf:
                return True
    return False


def ground_triple(patterns: Sequence[Pattern], binding: Binding) -> Triple | None:
    """The triple one pattern is with ``binding`` written in, when it binds every variable of
    it; ``None`` otherwise (several patterns, a variable left free)."""
    if len(patterns) != 1:
        return None
    terms: list[Term] = []
    for term in patterns[0]:
        value = binding.get(term.value) if isinstance(term, Variable) else term
        if value is None:
            return None
        terms.append(value)
    return (terms[0], terms[1], terms[2])
