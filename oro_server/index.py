"""An in-memory triple index: the reasoner's working set, and a fast :class:`FactView`.

Three nested-dict indexes (``spo``, ``pos``, ``osp``) answer every pattern shape with one or two
dictionary look-ups, which is what the rule joins and the operations need.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from oro_server.types import Term, Triple

_Nested = dict[Term, dict[Term, set[Term]]]


def _put(index: _Nested, a: Term, b: Term, c: Term) -> None:
    inner = index.get(a)
    if inner is None:
        index[a] = {b: {c}}
        return
    leaf = inner.get(b)
    if leaf is None:
        inner[b] = {c}
    else:
        leaf.add(c)


def _drop(index: _Nested, a: Term, b: Term, c: Term) -> None:
    inner = index[a]
    leaf = inner[b]
    leaf.discard(c)
    if not leaf:
        del inner[b]
        if not inner:
            del index[a]


_EMPTY: frozenset[Term] = frozenset()


class TripleIndex:
    """A set of triples indexed by subject, predicate and object."""

    __slots__ = ("_count", "osp", "pos", "spo")

    def __init__(self, triples: Iterable[Triple] = ()) -> None:
        self.spo: _Nested = {}
        self.pos: _Nested = {}
        self.osp: _Nested = {}
        self._count = 0
        for t in triples:
            self.add(t)

    def add(self, t: Triple) -> bool:
        """Insert; ``False`` if it was already there."""
        s, p, o = t
        inner = self.spo.get(s)
        if inner is not None:
            leaf = inner.get(p)
            if leaf is not None and o in leaf:
                return False
        _put(self.spo, s, p, o)
        _put(self.pos, p, o, s)
        _put(self.osp, o, s, p)
        self._count += 1
        return True

    def remove(self, t: Triple) -> bool:
        """Delete; ``False`` if it was not there."""
        if t not in self:
            return False
        s, p, o = t
        _drop(self.spo, s, p, o)
        _drop(self.pos, p, o, s)
        _drop(self.osp, o, s, p)
        self._count -= 1
        return True

    def add_all(self, triples: Iterable[Triple]) -> int:
        """Insert each (what :meth:`add` does, one triple after the other, in one loop); how
        many were not there yet."""
        spo, pos, osp = self.spo, self.pos, self.osp
        added = 0
        for s, p, o in triples:
            inner = spo.get(s)
            if inner is None:
                spo[s] = {p: {o}}
            else:
                leaf = inner.get(p)
                if leaf is None:
                    inner[p] = {o}
                elif o in leaf:
                    continue
                else:
                    leaf.add(o)
            # _put into pos and osp, written out (the loop's cost is its calls)
            inner = pos.get(p)
            if inner is None:
                pos[p] = {o: {s}}
            elif (leaf := inner.get(o)) is None:
                inner[o] = {s}
            else:
                leaf.add(s)
            inner = osp.get(o)
            if inner is None:
                osp[o] = {s: {p}}
            elif (leaf := inner.get(s)) is None:
                inner[s] = {p}
            else:
                leaf.add(p)
            added += 1
        self._count += added
        return added

    def remove_all(self, triples: Iterable[Triple]) -> int:
        """Delete each (what :meth:`remove` does, in one loop); how many were there."""
        spo, pos, osp = self.spo, self.pos, self.osp
        removed = 0
        for s, p, o in triples:
            inner = spo.get(s)
            if inner is None:
                continue
            leaf = inner.get(p)
            if leaf is None or o not in leaf:
                continue
            leaf.discard(o)
            if not leaf:
                del inner[p]
                if not inner:
                    del spo[s]
            # _drop from pos and osp, written out
            inner = pos[p]
            leaf = inner[o]
            leaf.discard(s)
            if not leaf:
                del inner[o]
                if not inner:
                    del pos[p]
            inner = osp[o]
            leaf = inner[s]
            leaf.discard(p)
            if not leaf:
                del inner[s]
                if not inner:
                    del osp[o]
            removed += 1
        self._count -= removed
        return removed

    def __contains__(self, t: object) -> bool:
        if not isinstance(t, tuple) or len(t) != 3:
            return False
        inner = self.spo.get(t[0])
        if inner is None:
            return False
        leaf = inner.get(t[1])
        return leaf is not None and t[2] in leaf

    def __len__(self) -> int:
        return self._count

    def __iter__(self) -> Iterator[Triple]:
        for s, inner in self.spo.items():
            for p, leaf in inner.items():
                for o in leaf:
                    yield (s, p, o)

    # -- look-ups the rules use ----------------------------------------------------------------

    def objects(self, s: Term, p: Term) -> frozenset[Term] | set[Term]:
        inner = self.spo.get(s)
        if inner is None:
            return _EMPTY
        return inner.get(p, _EMPTY)

    def subjects(self, p: Term, o: Term) -> frozenset[Term] | set[Term]:
        inner = self.pos.get(p)
        if inner is None:
            return _EMPTY
        return inner.get(o, _EMPTY)

    def mentions(self, term: Term) -> bool:
        """Whether some triple holds ``term``, at any place."""
        return term in self.spo or term in self.pos or term in self.osp

    def has_subject_with(self, s: Term, p: Term) -> bool:
        inner = self.spo.get(s)
        return inner is not None and p in inner

    def has_object_with(self, p: Term, o: Term) -> bool:
        inner = self.pos.get(p)
        return inner is not None and o in inner

    def with_subject(self, s: Term) -> Iterator[tuple[Term, Term]]:
        """(predicate, object) pairs of every triple about ``s``."""
        for p, leaf in self.spo.get(s, {}).items():
            for o in leaf:
                yield p, o

    def with_object(self, o: Term) -> Iterator[tuple[Term, Term]]:
        """(subject, predicate) pairs of every triple whose object is ``o``."""
        for s, leaf in self.osp.get(o, {}).items():
            for p in leaf:
                yield s, p

    def with_predicate(self, p: Term) -> Iterator[tuple[Term, Term]]:
        """(subject, object) pairs of every triple with predicate ``p``."""
        for o, leaf in self.pos.get(p, {}).items():
            for s in leaf:
                yield s, o

    # -- FactView ------------------------------------------------------------------------------

    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        if s is not None:
            if p is not None:
                if o is not None:
                    if (s, p, o) in self:
                        yield (s, p, o)
                    return
                for obj in tuple(self.objects(s, p)):
                    yield (s, p, obj)
                return
            if o is not None:
                for pred in tuple(self.osp.get(o, {}).get(s, ())):
                    yield (s, pred, o)
                return
            for pred, obj in list(self.with_subject(s)):
                yield (s, pred, obj)
            return
        if p is not None:
            if o is not None:
                for subj in tuple(self.subjects(p, o)):
                    yield (subj, p, o)
                return
            for subj, obj in list(self.with_predicate(p)):
                yield (subj, p, obj)
            return
        if o is not None:
            for subj, pred in list(self.with_object(o)):
                yield (subj, pred, o)
            return
        yield from list(self)


class UnionFacts:
    """A read-only :class:`FactView` over several views (a model's facts and the shared T-box)."""

    def __init__(self, *views: TripleIndex) -> None:
        self._views = views

    @property
    def views(self) -> tuple[TripleIndex, ...]:
        """The indexes this is the union of, in the order they are read."""
        return self._views

    def match(
        self, s: Term | None = None, p: Term | None = None, o: Term | None = None
    ) -> Iterator[Triple]:
        seen: set[Triple] = set()
        for view in self._views:
            for t in view.match(s, p, o):
                if t not in seen:
                    seen.add(t)
                    yield t

    def __contains__(self, t: object) -> bool:
        return any(t in view for view in self._views)

    def __len__(self) -> int:
        return len({t for view in self._views for t in view})
