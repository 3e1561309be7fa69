"""Event matching shared by the models of a family: one pass per change and pattern shape.

The event bus asks its :class:`~oro_server.events.Matcher`, after each revision, for each
subscription and each model it watches, which solutions use the triples the revision added
(``new_solutions``) and which may have used those it removed (``lost_candidates``). A family's
members (:mod:`oro_server.shared_reasoning`) hold their base's facts with ``myself`` written for
their agent ``A`` wherever it can be, and ``myself owl:sameAs A`` both ways; their changes are
the base's so written. So, for patterns that do not name ``myself`` and that cannot join a
``owl:sameAs`` triple (one pattern, or no pattern whose predicate is ``owl:sameAs`` or a
variable), a member's solutions are the base's with ``myself`` written for ``A`` in the values
of any of the variables bound to ``A``, and a binding holds in a member when, ``myself`` read as
``A``, it holds in the base (or, for one pattern, matches ``myself owl:sameAs A`` or its
converse). :class:`SharedMatcher` evaluates the base once per revision, patterns and change (or
binding), and answers each member from it; anything else (full evaluations, models in no
family, a change not so written, a T-box naming the agent) goes to the matcher it wraps. It
also gives the bus the T-box (:meth:`SharedMatcher.fixed`), so that subscriptions to one
pattern are delivered from the changes alone, in every model.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence, Set
from itertools import product

from pyoxigraph import Variable

from oro_server.events import Matcher
from oro_server.facts import FactView
from oro_server.index import TripleIndex, UnionFacts
from oro_server.matching import ModelMatcher, ground_triple
from oro_server.namespaces import V
from oro_server.reasoner import IncrementalReasoner
from oro_server.shared_reasoning import SharedReasoning, copies
from oro_server.tbox import CompiledTBox
from oro_server.types import Binding, Pattern, Term, Triple

_MYSELF = V.myself
_SAME = V.sameAs
_Memo = dict[tuple[str, int, tuple[Pattern, ...], frozenset[Triple]], list[Binding]]


class SharedMatcher:
    """A :class:`~oro_server.events.Matcher` that answers a family's members from their base
    (see the module docstring); ``tbox`` is the facts every model's view adds (the T-box),
    ``schema`` the T-box compiled, as every model's reasoner holds it."""

    def __init__(
        self, inner: Matcher, sharing: SharedReasoning, tbox: TripleIndex, schema: CompiledTBox
    ) -> None:
        self._inner = inner
        self._sharing = sharing
        self._tbox = tbox
        # what every model's view holds, whatever its facts: the T-box, and the facts the
        # T-box alone entails (an owl:oneOf's members' types), held by every model from its
        # creation on (a reasoner holding nothing else holds them); neither changes
        self._fixed = frozenset(tbox) | frozenset(IncrementalReasoner(schema).facts)
        self._bases: dict[int, FactView] = {}
        self._base_matcher = ModelMatcher(self._base_view)
        self._memo: _Memo = {}
        self._held: dict[tuple[int, tuple[Pattern, ...], frozenset[tuple[str, Term]]], bool] = {}
        self._generation = -1
        self._shapes: dict[tuple[Pattern, ...], bool] = {}

    def solutions(self, model: str, patterns: Sequence[Pattern]) -> list[Binding]:
        return self._inner.solutions(model, patterns)

    def fixed(self, model: str) -> Set[Triple]:
        """The T-box and what it alone entails: every model's view holds them whatever the
        model's facts (what makes this a :class:`~oro_server.events.DeltaMatcher`)."""
        return self._fixed

    def holds(self, model: str, patterns: Sequence[Pattern], binding: Binding) -> bool:
        if ground_triple(patterns, binding) is not None:
            # one look-up in the member's own facts (they are its base's, written for it)
            return self._inner.holds(model, patterns, binding)
        found = self._shared_holds(model, patterns, binding)
        if found is None:
            return self._inner.holds(model, patterns, binding)
        return found

    def holds_each(
        self, model: str, patterns: Sequence[Pattern], bindings: Sequence[Binding]
    ) -> list[bool]:
        if len(patterns) == 1:
            # one pattern: one look-up per binding that grounds it, in the member's own facts
            # (its base's, written for it), and one small join per other binding
            return self._inner.holds_each(model, patterns, bindings)
        return [self.holds(model, patterns, binding) for binding in bindings]

    def new_solutions(
        self, model: str, patterns: Sequence[Pattern], added: Collection[Triple]
    ) -> list[Binding]:
        found = self._shared("new", model, patterns, added)
        if found is None:
            return self._inner.new_solutions(model, patterns, added)
        return found

    def lost_candidates(
        self, model: str, patterns: Sequence[Pattern], removed: Collection[Triple]
    ) -> list[Binding]:
        found = self._shared("lost", model, patterns, removed)
        if found is None:
            return self._inner.lost_candidates(model, patterns, removed)
        return found

    # -- internals -----------------------------------------------------------------------------

    def _base_view(self, key: str) -> FactView:
        return self._bases[int(key)]

    def _shared(
        self, kind: str, model: str, patterns: Sequence[Pattern], triples: Collection[Triple]
    ) -> list[Binding] | None:
        """The member's solutions written from its base's, or ``None`` when they cannot be."""
        member = self._sharing.member(model)
        if member is None:
            return None
        number, base, agent = member
        shape = tuple(patterns)
        if not self._fits(shape) or self._names(agent):
            return None
        plain = frozenset(t for t in triples if _MYSELF not in t)
        written = copies(plain, agent)
        if len(plain) + len(written) != len(triples) or not all(t in triples for t in written):
            return None  # not the base's change written for this member
        self._fresh()
        key = (kind, number, shape, plain)
        rows = self._memo.get(key)
        if rows is None:
            self._bases[number] = UnionFacts(base.facts, self._tbox)
            if kind == "new":
                rows = self._base_matcher.new_solutions(str(number), shape, plain)
            else:
                rows = self._base_matcher.lost_candidates(str(number), shape, plain)
            self._memo[key] = rows
        return _written_for(rows, agent)

    def _shared_holds(
        self, model: str, patterns: Sequence[Pattern], binding: Binding
    ) -> bool | None:
        """Whether the patterns hold in a member, from its base, or ``None`` when that cannot
        be told so: with ``myself`` read as its agent, they hold in the base, or (one pattern)
        the member's ``myself owl:sameAs A`` or its converse matches them."""
        member = self._sharing.member(model)
        if member is None:
            return None
        number, base, agent = member
        shape = tuple(patterns)
        if not self._fits(shape) or self._names(agent):
            return None
        if len(shape) == 1 and _matches_same_as(shape[0], binding, agent):
            return True
        plain = {name: agent if value == _MYSELF else value for name, value in binding.items()}
        self._fresh()
        key = (number, shape, frozenset(plain.items()))
        held = self._held.get(key)
        if held is None:
            self._bases[number] = UnionFacts(base.facts, self._tbox)
            held = self._held[key] = self._base_matcher.holds(str(number), shape, plain)
        return held

    def _fresh(self) -> None:
        """Forget what was worked out before the last revision."""
        generation = self._sharing.generation
        if generation != self._generation:
            self._memo.clear()
            self._held.clear()
            self._bases.clear()
            self._generation = generation

    def _fits(self, shape: tuple[Pattern, ...]) -> bool:
        """Whether a member's solutions of these patterns are its base's so written."""
        fits = self._shapes.get(shape)
        if fits is None:
            named = any(term == _MYSELF for pattern in shape for term in pattern)
            joins_same_as = len(shape) > 1 and any(
                isinstance(p, Variable) or p == _SAME for _, p, _ in shape
            )
            fits = self._shapes[shape] = not named and not joins_same_as
        return fits

    def _names(self, agent: Term) -> bool:
        """Whether the T-box (every view's) names the agent, or ``myself``."""
        return self._tbox.mentions(agent) or self._tbox.mentions(_MYSELF)


def _matches_same_as(pattern: Pattern, binding: Binding, agent: Term) -> bool:
    """Whether ``myself owl:sameAs agent`` or its converse matches the pattern, given the
    binding (its other variables free)."""
    predicate = pattern[1]
    if isinstance(predicate, Variable):
        if binding.get(predicate.value, _SAME) != _SAME:
            return False
    elif predicate != _SAME:
        return False
    for triple in ((_MYSELF, _SAME, agent), (agent, _SAME, _MYSELF)):
        bound = dict(binding)
        for part, term in zip(pattern, triple, strict=True):
            if isinstance(part, Variable):
                if bound.setdefault(part.value, term) != term:
                    break
            elif part != term:
                break
        else:
            return True
    return False


def _written_for(rows: list[Binding], agent: Term) -> list[Binding]:
    """Each row, and the rows with ``myself`` for ``agent`` in any of the variables bound to it."""
    out: list[Binding] = []
    for row in rows:
        bound = [name for name, value in row.items() if value == agent]
        out.append(row)
        if not bound:
            continue
        for choice in product((False, True), repeat=len(bound)):
            if any(choice):
                variant = dict(row)
                for name, mine in zip(bound, choice, strict=True):
                    if mine:
                        variant[name] = _MYSELF
                out.append(variant)
    return out
