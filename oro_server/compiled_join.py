"""A basic graph pattern compiled into one Python function of nested loops over triple indexes.

:func:`compile_join` turns a find's patterns into the source of a function that joins them over
:class:`~oro_server.index.TripleIndex` views (a model's facts, then the shared T-box), compiles
it once per query *shape* (the patterns with their constants and variable names abstracted: the
constants and names are the function's arguments, never part of its text) and caches it. Each
pattern is one loop (or one test, when all its positions are known) specialised for its access
shape, reading the index dictionaries directly (a look-up keyed by constants is made once, before
the loops); the solution is written as a dict display. That is what makes a result row cheap: no
generator, no binding dictionary per partial solution, no call per triple. A pattern whose new
variables nothing after it uses, and the rows leave out (a trailing ``* isNextTo ?x``), is a
test too: is there such a triple.

It promises the same answers, in the same order, as :mod:`oro_server.matching`'s streaming join:

- the patterns are joined in the order :func:`next_pattern` picks (the fewest positions holding
  a variable not bound yet, ties: the order written), which depends on which variables are
  bound, not on their values, so it is fixed when compiling;
- each pattern's candidates are those of :meth:`TripleIndex.match` for its known positions,
  view by view, a triple held by an earlier view skipped (as :class:`~oro_server.index.UnionFacts`
  does);
- solutions are projected on the selected variables, distinct, in the order first found. A
  solution comes out once for the triples its loops used (it determines them), so when every
  variable a loop binds is selected the rows are distinct as they come; otherwise (a ``*``
  joined on further) the function keeps a set of the rows given.

The indexes must not change while the function runs (the knowledge base holds its lock).
:class:`Budget` bounds its time. Python allows 20 nested loops in one function: a query that
would need more loops than :data:`MAX_LOOPS` is not compiled (``None``), and the caller uses the
streaming join.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Final, cast

from pyoxigraph import Variable

from oro_server.exceptions import QueryTimeout
from oro_server.index import TripleIndex
from oro_server.types import Pattern, Term, Triple

#: The most loops one compiled join nests (a pattern whose positions are all known is a test,
#: not a loop).
MAX_LOOPS: Final = 16
#: The most blocks (loops and tests) one compiled join nests: Python's parser takes 100.
MAX_BLOCKS: Final = 90
#: Loop iterations of a compiled join between two looks at the clock.
_TICK_MASK: Final = 63
#: Candidate triples the streaming join examines between two looks at the clock.
_STREAM_TICK_MASK: Final = 255

#: A compiled join's body: (views, constants, names, given values or the seed triples, clock
#: check) -> its answer.
_Body = Callable[
    [
        Sequence[TripleIndex],
        Sequence[Term],
        Sequence[str],
        Sequence[Term] | Iterable[Triple],
        Callable[[], None],
    ],
    object,
]


class Budget:
    """How long a join may take (``budget_s``; ``None``: no limit)."""

    __slots__ = ("budget_s", "count", "deadline")

    def __init__(self, budget_s: float | None) -> None:
        self.budget_s = budget_s
        self.deadline = None if budget_s is None else time.perf_counter() + budget_s
        self.count = 0

    def tick(self) -> None:
        """One candidate triple examined by the streaming join (checks the clock every 256)."""
        self.count += 1
        if not self.count & _STREAM_TICK_MASK:
            self.check()

    def check(self) -> None:
        """Raise :class:`~oro_server.exceptions.QueryTimeout` once the time is up."""
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise QueryTimeout(
                f"the in-memory evaluation took more than {self.budget_s:g} s",
                budget_s=self.budget_s,
            )


def next_pattern(free: Iterable[int]) -> int:
    """Which pattern to join next, given how many of each one's positions hold a variable not
    bound yet (a variable written twice counts twice): the first of the fewest."""
    best, best_free = 0, 4
    for i, count in enumerate(free):
        if count < best_free:
            best, best_free = i, count
            if count == 0:
                break
    return best


@dataclass(frozen=True, slots=True)
class CompiledJoin:
    """A query's compiled function and the values it is called with."""

    body: _Body
    constants: tuple[Term, ...]
    #: the selected variables the patterns hold, each once: the solutions' keys
    names: tuple[str, ...]
    #: the variables bound before the join starts (:meth:`exists` takes their values)
    given: tuple[str, ...]
    #: whether the body gives the rows (else whether there is one)
    gives_rows: bool

    def solutions(self, views: Sequence[TripleIndex], budget: Budget) -> list[dict[str, Term]]:
        """The distinct solutions, projected on :attr:`names`: with no name (or compiled with
        ``exists``), ``[{}]`` if there is a solution."""
        result = self.body(views, self.constants, self.names, (), _clock(budget))
        if not self.gives_rows:
            return [{}] if result else []
        assert isinstance(result, list)
        return result

    def seeded(
        self, views: Sequence[TripleIndex], budget: Budget, seeds: Iterable[Triple]
    ) -> list[dict[str, Term]]:
        """The distinct solutions, projected on :attr:`names`, whose seed pattern (see
        :func:`compile_seeded`) is one of ``seeds`` held by ``views``."""
        result = self.body(views, self.constants, self.names, seeds, _clock(budget))
        assert isinstance(result, list)
        return result

    def exists(
        self, views: Sequence[TripleIndex], budget: Budget, given: Sequence[Term] = ()
    ) -> bool:
        """Whether there is a solution, ``given`` the values of :attr:`given` in that order
        (what :func:`compile_join` with ``exists`` compiles)."""
        return bool(self.body(views, self.constants, self.names, given, _clock(budget)))


def _clock(budget: Budget) -> Callable[[], None]:
    return budget.check if budget.deadline is not None else _no_limit


def _no_limit() -> None:
    pass


@functools.lru_cache(maxsize=4096)
def compile_join(
    patterns: tuple[Pattern, ...],
    variables: tuple[str, ...],
    views: int,
    *,
    given: tuple[str, ...] = (),
    exists: bool = False,
) -> CompiledJoin | None:
    """The join of ``patterns`` over ``views`` indexes, as a function.

    It answers the solutions projected on ``variables`` (those the patterns do not hold are left
    out), or with ``exists`` (or no variable to project on) whether there is one, the variables
    in ``given`` bound beforehand. ``None`` for a join that needs more than :data:`MAX_LOOPS`
    loops (or :data:`MAX_BLOCKS` blocks)."""
    shape, constants, numbers = _shape_of(patterns)
    names = tuple(name for name in dict.fromkeys(variables) if name in numbers)
    given_in = tuple(name for name in dict.fromkeys(given) if name in numbers)
    gives_rows = bool(names) and not exists
    body = _compiled(
        shape,
        views,
        tuple(numbers[name] for name in names),
        tuple(numbers[name] for name in given_in),
        len(numbers),
        not gives_rows,
    )
    if body is None:
        return None
    return CompiledJoin(body, constants, names, given_in, gives_rows)


@functools.lru_cache(maxsize=4096)
def compile_seeded(
    patterns: tuple[Pattern, ...], variables: tuple[str, ...], views: int, seed: int
) -> CompiledJoin | None:
    """The solutions that use one of some triples at pattern ``seed``, as a function
    (:meth:`CompiledJoin.seeded`): one more loop, over the triples, outside the join.

    Each triple that fits pattern ``seed`` (its constants, a variable written twice the same)
    and that ``views`` hold binds that pattern's variables; the other patterns are joined after
    it in the order :func:`next_pattern` picks with those bound. The solutions are projected on
    ``variables``, distinct, in the order first found: what the streaming join gives for each
    triple in turn, unified with the pattern (:func:`oro_server.matching.solutions_using`, for
    one pattern). ``None`` past :data:`MAX_LOOPS` (or :data:`MAX_BLOCKS`)."""
    shape, constants, numbers = _shape_of(patterns)
    if not 0 <= seed < len(shape):
        raise ValueError(f"no pattern {seed} among {len(shape)}")
    names = tuple(name for name in dict.fromkeys(variables) if name in numbers)
    selected = tuple(numbers[name] for name in names)
    body = _compiled(shape, views, selected, (), len(numbers), False, seed)
    if body is None:
        return None
    return CompiledJoin(body, constants, names, (), True)


def _shape_of(
    patterns: Sequence[Pattern],
) -> tuple[_Shape, tuple[Term, ...], dict[str, int]]:
    """The patterns' shape, their constants in the order written, the variables' numbers."""
    constants: list[Term] = []
    numbers: dict[str, int] = {}  # variable name -> its number, in the order first written
    shape: list[_PatternShape] = []
    for pattern in patterns:
        positions: list[tuple[bool, int]] = []
        for part in pattern:
            if isinstance(part, Variable):
                positions.append((True, numbers.setdefault(part.value, len(numbers))))
            else:
                positions.append((False, len(constants)))
                constants.append(part)
        shape.append((positions[0], positions[1], positions[2]))
    return tuple(shape), tuple(constants), numbers


# -- the code generator -------------------------------------------------------------------------
#
# A shape is the patterns with each position as (is a variable, its number): the number of the
# variable, or of the constant (they are numbered in the order written). In the generated text,
# ``c{i}`` is the i-th constant, ``v{i}`` the i-th variable's value, ``n{j}`` the j-th selected
# name, ``spo{k}``/``pos{k}``/``osp{k}`` the k-th view's indexes. Nothing the user wrote is
# part of the text.

_PatternShape = tuple[tuple[bool, int], tuple[bool, int], tuple[bool, int]]
_Shape = tuple[_PatternShape, ...]
_HELPERS: Final[dict[str, object]] = {}


@functools.lru_cache(maxsize=1024)
def _compiled(
    shape: _Shape,
    views: int,
    selected: tuple[int, ...],
    given: tuple[int, ...],
    variables: int,
    exists: bool,
    seed: int | None = None,
) -> _Body | None:
    source = _source(shape, views, selected, given, variables, exists, seed)
    if source is None:
        return None
    namespace: dict[str, object] = dict(_HELPERS)
    exec(compile(source, "<compiled join>", "exec"), namespace)
    return cast(_Body, namespace["join"])


def _source(
    shape: _Shape,
    views: int,
    selected: tuple[int, ...],
    given: tuple[int, ...],
    variables: int,
    exists: bool,
    seed: int | None = None,
) -> str | None:
    """The text of the join function (``None`` past :data:`MAX_LOOPS` or :data:`MAX_BLOCKS`);
    with ``seed``, over the triples ``given`` at that pattern (:func:`compile_seeded`)."""
    order = _order(shape, given, seed)
    code = _Code(views)
    bound = set(given)
    if seed is not None:
        code.seed_loop(order[0])
        bound.update(i for is_var, i in order[0] if is_var)
    wanted = set() if exists else set(selected)
    # whether a loop binds a variable the rows leave out (or the seed loop is there: two seed
    # triples may give the same row)
    distinct = seed is not None
    for step, pattern in enumerate(order):
        later = {i for p in order[step + 1 :] for is_var, i in p if is_var}
        new = {i for is_var, i in pattern if is_var and i not in bound}
        if code.step(pattern, bound, probe=not new & (wanted | later)):
            distinct = distinct or bool(new - wanted)
        if code.loops > MAX_LOOPS or code.depth > MAX_BLOCKS:
            return None
        bound |= new
    head = []
    constants = [f"c{i}" for pattern in shape for is_var, i in pattern if not is_var]
    if constants:
        head.append(f"({', '.join(constants)},) = constants")
    if not exists and selected:
        head.append(f"({', '.join(f'n{j}' for j in range(len(selected)))},) = names")
    if given:
        head.append(f"({', '.join(f'v{i}' for i in given)},) = given")
    if seed is not None:
        head.append("seeds = given")
    for k in range(views):
        head.append(f"spo{k}, pos{k}, osp{k} = views[{k}].spo, views[{k}].pos, views[{k}].osp")
    head += code.hoisted
    if exists:
        code("return True")
        tail = ["return False"]
    else:
        head += ["out = []", "append = out.append"]
        row = "{" + ", ".join(f"n{j}: v{i}" for j, i in enumerate(selected)) + "}"
        if distinct:
            head += ["seen = set()", "add = seen.add"]
            key = f"v{selected[0]}" if len(selected) == 1 else f"({', '.join(_v(selected))},)"
            key = key if selected else "()"
            code(f"key = {key}")
            code("if key not in seen:")
            code(f"    add(key); append({row})")
        else:
            code(f"append({row})")
        tail = ["return out"]
    head.append("n = 0")
    lines = [f"    {line}" for line in head] + code.lines + [f"    {line}" for line in tail]
    return "def join(views, constants, names, given, check):\n" + "\n".join(lines) + "\n"


def _order(shape: _Shape, given: tuple[int, ...], seed: int | None) -> list[_PatternShape]:
    """The order the patterns are joined in: :func:`next_pattern`'s, ``given`` bound first;
    with a ``seed``, that pattern first, its variables then bound."""
    order: list[_PatternShape] = []
    bound, remaining = set(given), list(shape)
    if seed is not None:
        order.append(remaining.pop(seed))
        bound.update(i for is_var, i in order[0] if is_var)
    while remaining:
        pattern = remaining.pop(
            next_pattern(sum(is_var and i not in bound for is_var, i in p) for p in remaining)
        )
        order.append(pattern)
        bound.update(i for is_var, i in pattern if is_var)
    return order


def _v(numbers: Iterable[int]) -> list[str]:
    return [f"v{i}" for i in numbers]


#: For the patterns with two positions known: the index to read, and the positions of its two
#: keys. With all three known, the index whose keys are looked up in that order.
_TWO_KNOWN: Final = {
    (True, True, False): ("spo", 0, 1),
    (True, False, True): ("osp", 2, 0),
    (False, True, True): ("pos", 1, 2),
}
_THREE_KNOWN: Final = (("spo", 0, 1, 2), ("pos", 1, 2, 0), ("osp", 2, 0, 1))
#: For the patterns with one position known or none: the helper giving the other positions.
_SCANS: Final = {
    (True, False, False): "_about(views, {0})",
    (False, True, False): "_with_predicate(views, {1})",
    (False, False, True): "_with_object(views, {2})",
    (False, False, False): "_every(views)",
}


class _Code:
    """The join's body, a pattern at a time, and what it looks up once, before the loops."""

    def __init__(self, views: int) -> None:
        self.views = views
        self.lines: list[str] = []
        self.hoisted: list[str] = []
        self.depth = 1
        self.loops = 0
        self._names: set[str] = set()

    def __call__(self, text: str) -> None:
        self.lines.append("    " * self.depth + text)

    def seed_loop(self, pattern: _PatternShape) -> None:
        """Write the loop over the seed triples: each that fits ``pattern`` (its constants, a
        variable written twice the same) binds the pattern's variables."""
        first: dict[int, int] = {}
        self("for u0, u1, u2 in seeds:")
        self.depth += 1
        for q, (is_var, i) in enumerate(pattern):
            if not is_var:
                self(f"if u{q} != c{i}: continue")
            elif i in first:
                self(f"if u{q} != u{first[i]}: continue")
            else:
                first[i] = q
        for i, q in first.items():
            self(f"v{i} = u{q}")
        self("n += 1")
        self(f"if not n & {_TICK_MASK}: check()")
        self.loops += 1

    def step(self, pattern: _PatternShape, bound: set[int], *, probe: bool) -> bool:
        """Write one pattern: a loop binding its new variables, or a test when it has none or
        when nothing after it uses them (``probe``: there is such a triple). Whether it loops."""
        parts = [f"v{i}" if is_var else f"c{i}" for is_var, i in pattern]
        s_known, p_known, o_known = (not is_var or i in bound for is_var, i in pattern)
        known = (s_known, p_known, o_known)
        unknown = [q for q in range(3) if not known[q]]
        first: dict[int, int] = {}  # a new variable -> the first position it is at
        for q in unknown:
            first.setdefault(pattern[q][1], q)
        if all(known):
            index, *keys = max(_THREE_KNOWN, key=lambda c: _constant_prefix(pattern, c[1:]))
            tests = [
                self._contains(index, k, [parts[q] for q in keys], pattern, keys)
                for k in range(self.views)
            ]
            self(f"if {' or '.join(tests)}:")
            self.depth += 1
            return False
        if known in _TWO_KNOWN:
            index, first_key, second_key = _TWO_KNOWN[known]
            leaves = [
                self._leaf(index, k, parts[first_key], parts[second_key], pattern, first_key)
                for k in range(self.views)
            ]
            if probe:
                self(f"if {' or '.join(leaves)}:")
                self.depth += 1
                return False
            self(f"for {parts[unknown[0]]} in {_union_of(leaves)}:")
        else:
            source = _SCANS[known].format(*parts)
            if probe and len(first) == len(unknown):
                self(f"if {source}:")
                self.depth += 1
                return False
            self(f"for {', '.join(f'u{q}' for q in unknown)} in {source}:")
            self.depth += 1
            for q in unknown:
                if first[pattern[q][1]] != q:  # the variable again: the same value, or none
                    self(f"if u{q} != u{first[pattern[q][1]]}: continue")
            for i, q in first.items():
                self(f"v{i} = u{q}")
            self.depth -= 1
        self.depth += 1
        self.loops += 1
        self("n += 1")
        self(f"if not n & {_TICK_MASK}: check()")
        return True

    def _leaf(
        self, index: str, view: int, first: str, second: str, pattern: _PatternShape, at: int
    ) -> str:
        """Write the look-up of ``index[first][second]`` in one view; the local holding the set
        (or ``None``). A constant first key is looked up once, before the loops; in the views
        after the first (the T-box), a predicate they never use is not looked up at all."""
        leaf = f"a{self.depth}_{view}"
        if not pattern[at][0]:
            outer = self._hoist(f"{index}{view}_{first}", f"{index}{view}.get({first})")
            self(f"{leaf} = {outer}.get({second}) if {outer} is not None else None")
            return leaf
        guard = self._guard(view, pattern)
        lookup = f"{index}{view}.get({first})"
        self(f"{leaf} = {lookup} if {guard} else None" if guard else f"{leaf} = {lookup}")
        self(f"if {leaf} is not None: {leaf} = {leaf}.get({second})")
        return leaf

    def _contains(
        self, index: str, view: int, keys: list[str], pattern: _PatternShape, at: list[int]
    ) -> str:
        """The test that ``index`` of one view holds the three keys (in the index's order), its
        leading constant keys looked up before the loops."""
        expression, hoisted, j = f"{index}{view}", False, 0
        while j < 2 and not pattern[at[j]][0]:
            lookup = f"{expression}.get({keys[j]})"
            if hoisted:
                lookup += f" if {expression} is not None else None"
            expression, hoisted, j = self._hoist(f"{expression}_{keys[j]}", lookup), True, j + 1
        tests = [f"{expression} is not None"] if hoisted else []
        if j == 2:
            return f"({' and '.join([*tests, f'{keys[2]} in {expression}'])})"
        tests.append(f"(t := {expression}.get({keys[j]})) is not None")
        if j == 0:
            tests.append(f"(t := t.get({keys[1]})) is not None")
            guard = self._guard(view, pattern)
            tests = [guard, *tests] if guard else tests
        tests.append(f"{keys[2]} in t")
        return f"({' and '.join(tests)})"

    def _guard(self, view: int, pattern: _PatternShape) -> str:
        """For a view after the first, with a constant predicate: the local that says whether
        the view has that predicate at all (``""``: no guard)."""
        is_var, i = pattern[1]
        if view == 0 or is_var:
            return ""
        return self._hoist(f"has{view}_c{i}", f"c{i} in pos{view}")

    def _hoist(self, name: str, expression: str) -> str:
        if name not in self._names:
            self._names.add(name)
            self.hoisted.append(f"{name} = {expression}")
        return name


def _constant_prefix(pattern: _PatternShape, keys: Sequence[int]) -> int:
    count = 0
    for q in keys:
        if pattern[q][0]:
            break
        count += 1
    return count


def _union_of(leaves: Sequence[str]) -> str:
    """The expression for the terms in the views' sets (or ``None``s) ``leaves``, each once,
    in view order: the first view's own set when the others have none (the usual case)."""
    first, *others = leaves
    if not others:
        return f"{first} or ()"
    rest = " and ".join(f"{leaf} is None" for leaf in others)
    return f"({first} or ()) if {rest} else _union({', '.join(leaves)})"


# -- candidates over several views, each once, in view order -------------------------------------


def _union(*leaves: set[Term] | None) -> list[Term]:
    out: list[Term] = []
    for leaf in leaves:
        if leaf:
            if out:
                seen = set(out)
                out += [term for term in leaf if term not in seen]
            else:
                out += leaf
    return out


def _pairs(nested: Iterable[dict[Term, set[Term]] | None]) -> list[tuple[Term, Term]]:
    out: list[tuple[Term, Term]] = []
    for inner in nested:
        if inner:
            pairs = [(a, b) for a, leaf in inner.items() for b in leaf]
            if out:
                seen = set(out)
                pairs = [pair for pair in pairs if pair not in seen]
            out += pairs
    return out


def _about(views: Sequence[TripleIndex], s: Term) -> list[tuple[Term, Term]]:
    """(predicate, object) of every triple about ``s``."""
    return _pairs(view.spo.get(s) for view in views)


def _with_predicate(views: Sequence[TripleIndex], p: Term) -> list[tuple[Term, Term]]:
    """(subject, object) of every triple with predicate ``p``, in the index's order."""
    return [(b, a) for a, b in _pairs(view.pos.get(p) for view in views)]


def _with_object(views: Sequence[TripleIndex], o: Term) -> list[tuple[Term, Term]]:
    """(subject, predicate) of every triple whose object is ``o``."""
    return _pairs(view.osp.get(o) for view in views)


def _every(views: Sequence[TripleIndex]) -> list[tuple[Term, Term, Term]]:
    out: list[tuple[Term, Term, Term]] = []
    for view in views:
        triples = list(view)
        if out:
            seen = set(out)
            triples = [triple for triple in triples if triple not in seen]
        out += triples
    return out


_HELPERS.update(
    _union=_union,
    _about=_about,
    _with_predicate=_with_predicate,
    _with_object=_with_object,
    _every=_every,
)
