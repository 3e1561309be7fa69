"""The reasoner seam: keeps one model's A-box closed under the OWL 2 RL rules as facts change.

:class:`Reasoner` is the seam. Two implementations run the same contract tests:

- :class:`IncrementalReasoner`, the real one: semi-naive forward chaining on insertion, and
  delete-and-rederive (DRed) on removal, so a change costs in proportion to what it touches, not
  to the model's size;
- :class:`RecomputingReasoner`, the plain one beside it: re-closes everything from the asserted
  facts at each change. Obviously right, and slow.

Asserted and inferred facts stay apart: the closure knows which facts were asserted, so an
inference is withdrawn as soon as nothing supports it any more, and a removed assertion that is
still entailed stays, as an inference.

A model's T-box can change while it runs. Shared across models: the loaded ontology's compiled
T-box and its entailed axioms (kept once, beside the models, not in any of them). Per model: the
schema axioms it asserts (``Cup rdfs:subClassOf Container``, any :func:`is_schema_triple`), a
T-box compiled from the shared axioms plus those, and the schema triples that T-box entails
beyond the shared one (``Cup rdfs:subClassOf Object`` from a chain, a domain inherited from a
super-property...), held as the model's inferences. Asserted axioms so reason exactly as a loaded
ontology's do, in the T-box and in the A-box. Adding or removing one recompiles the model's T-box
and re-closes the model (schema changes are rare): what the last support of an inference was,
axiom or fact, its removal withdraws the inference. Schema axioms include the parts of class
expressions and n-ary axioms (``owl:onProperty``, ``owl:intersectionOf``, ``rdf:first`` /
``rdf:rest`` list cells, ``owl:hasKey``...: :func:`~oro_server.tbox.is_schema_triple`), so a
restriction or a chain told a triple at a time reasons once it is whole, and goes with any of
its triples.

Some A-box facts follow from the T-box alone (cls-oo: the members of a ``oneOf`` are instances of
it): every model holds them and what they entail, from its creation, as inferences no change of
facts withdraws (only a change of the T-box does); the first :meth:`Reasoner.apply` reports them
among the inferences it adds.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection, Iterable, Set
from typing import Protocol

from oro_server.class_rules import asserted_svf
from oro_server.datatypes import datatype_inconsistencies
from oro_server.index import TripleIndex
from oro_server.namespaces import V
from oro_server.rules import consequences, derivable, inconsistencies
from oro_server.tbox import CompiledTBox, is_schema_triple
from oro_server.types import Delta, Inconsistency, Term, Triple

_MASK = (1 << 64) - 1


def digest_of(triples: Iterable[Triple]) -> int:
    """An order-free digest of a set of triples (the sum of their hashes, on 64 bits): what
    :attr:`IncrementalReasoner.asserted_digest` keeps."""
    return sum(map(hash, triples)) & _MASK


def moved_digest(digest: int, added: Iterable[Triple], removed: Iterable[Triple]) -> int:
    """``digest`` (:func:`digest_of` some triples) once ``added`` join them and ``removed``
    leave them."""
    return (digest + sum(map(hash, added)) - sum(map(hash, removed))) & _MASK


_TYPE = V.type


class Reasoner(Protocol):
    """One model's asserted facts and their closure."""

    @property
    def tbox(self) -> CompiledTBox: ...

    @property
    def facts(self) -> TripleIndex:
        """Asserted and inferred facts together (read-only for callers)."""
        ...

    @property
    def asserted(self) -> Set[Triple]: ...

    def is_inferred(self, t: Triple) -> bool: ...

    def apply(self, add: Collection[Triple], remove: Collection[Triple]) -> tuple[Delta, Delta]:
        """Remove, then add; returns what changed (asserted, inferred)."""
        ...

    def revert(self, asserted: Delta, inferred: Delta) -> None:
        """Undo exactly a change that :meth:`apply` returned."""
        ...

    def inconsistencies(self, among: Iterable[Triple] | None = None) -> list[Inconsistency]: ...


def every_inconsistency(
    reasoner: Reasoner, among: Collection[Triple] | None = None
) -> list[Inconsistency]:
    """The reasoner's inconsistencies (all, or those ``among`` takes part in) and the datatype
    rules' (:func:`~oro_server.datatypes.datatype_inconsistencies`) over its facts: what makes
    a model inconsistent, for a check and for a change alike."""
    found = reasoner.inconsistencies(among)
    return found + datatype_inconsistencies(reasoner.facts, reasoner.tbox, among)


class _Base:
    """What both reasoners share: the asserted set, the closure index, the T-box."""

    def __init__(self, shared_tbox: CompiledTBox, asserted: Iterable[Triple] = ()) -> None:
        self._shared_tbox = shared_tbox
        self._tbox = shared_tbox
        self._asserted: set[Triple] = set()
        self._facts = TripleIndex()
        self._local_schema: set[Triple] = set()
        # the schema triples the model's own T-box entails beyond the shared one, and the A-box
        # facts its T-box alone entails: held whatever the facts (see the module's docstring)
        self._protected: frozenset[Triple] = frozenset()
        initial = list(asserted)
        self._asserted.update(initial)
        self._digest = digest_of(self._asserted)
        self._local_schema = {t for t in initial if is_schema_triple(t)}
        self._recompile()
        if initial or self._protected:
            self._reclose()
        # inferences held from the start, not yet reported by a change
        self._unreported = frozenset() if initial else self._protected

    @property
    def tbox(self) -> CompiledTBox:
        return self._tbox

    @property
    def facts(self) -> TripleIndex:
        return self._facts

    @property
    def asserted(self) -> Set[Triple]:
        return self._asserted

    @property
    def settled(self) -> bool:
        """Whether every inference held from the start has been reported by a change (the
        first :meth:`apply` reports them): only then are this reasoner's deltas for a change
        those of another in the same state."""
        return not self._unreported

    @property
    def asserted_digest(self) -> int:
        """:func:`digest_of` the asserted facts, kept up to date as they change: two reasoners
        whose asserted facts are equal have equal digests (equal digests only hint at it)."""
        return self._digest

    def is_inferred(self, t: Triple) -> bool:
        return t in self._facts and t not in self._asserted

    def absorb(
        self,
        asserted: Delta,
        inferred: Delta,
        *,
        net: tuple[Collection[Triple], Collection[Triple], int] | None = None,
    ) -> None:
        """Apply a change worked out elsewhere, as :meth:`apply` would have made and returned
        it (the inverse of :meth:`revert`): the caller vouches that these are this reasoner's
        deltas for that change (:mod:`oro_server.shared_reasoning` derives them from a
        reasoner whose state mirrors this one's). No rule runs. ``net``, when the caller has
        it (one change given to many reasoners): the facts the deltas bring to the closure,
        those they take from it, and ``moved_digest(0, asserted.added, asserted.removed)``,
        as this method would work them out from the deltas."""
        self._asserted.difference_update(asserted.removed)
        self._asserted.update(asserted.added)
        if net is None:
            gone = asserted.removed | inferred.removed
            come = asserted.added | inferred.added
            net = (come - gone, gone - come, moved_digest(0, asserted.added, asserted.removed))
        come_net, gone_net, step = net
        self._digest = (self._digest + step) & _MASK
        self._facts.remove_all(gone_net)
        self._facts.add_all(come_net)

    def without(self, dropped: Triple, term: Term) -> _Base | None:
        """A reasoner of the same kind, over the same T-box, holding these asserted facts but
        ``dropped``, with the closure of those: this one's facts that do not mention ``term``.
        That is that closure when ``dropped`` is ``term owl:sameAs X`` and nothing else here
        mentions ``term`` but what it entails (see :mod:`oro_server.shared_reasoning`, which
        checks that before calling). ``None`` when this reasoner holds schema axioms of its own
        (its T-box is not the shared one)."""
        if self._local_schema or self._unreported or dropped not in self._asserted:
            return None
        other = type(self)(self._shared_tbox)
        other._asserted = {t for t in self._asserted if t != dropped}
        other._digest = moved_digest(self._digest, (), (dropped,))
        other._facts = TripleIndex(t for t in self._facts if term not in t)
        other._unreported = frozenset()  # this one reported them: so would its members
        return other

    def inconsistencies(self, among: Iterable[Triple] | None = None) -> list[Inconsistency]:
        """The model's inconsistencies, or those a change's facts take part in. A schema axiom
        among them takes part in every clash it makes, whichever facts clash: then every fact
        is checked."""
        if among is not None:
            among = list(among)
            if any(is_schema_triple(t) for t in among):
                among = None
        return inconsistencies(self._facts, self._tbox, among)

    # -- helpers ---------------------------------------------------------------------------

    def apply(self, add: Collection[Triple], remove: Collection[Triple]) -> tuple[Delta, Delta]:
        asserted, inferred = self._apply(add, remove)
        if not self._unreported:
            return asserted, inferred
        unreported, self._unreported = self._unreported, frozenset()
        return asserted, Delta(
            inferred.added | {t for t in unreported if self.is_inferred(t)},
            inferred.removed - unreported,
        )

    def _apply(self, add: Collection[Triple], remove: Collection[Triple]) -> tuple[Delta, Delta]:
        raise NotImplementedError

    def _recompile(self) -> None:
        if self._local_schema:
            self._tbox = CompiledTBox.compile(self._shared_tbox.axioms | self._local_schema)
        else:
            self._tbox = self._shared_tbox
        protected = set(self._tbox.entailed_beyond(self._shared_tbox))
        if self._tbox.seeds:
            seeded = TripleIndex()
            queue = [t for t in self._tbox.seeds if seeded.add(t)]
            self._saturate(seeded, queue)
            protected.update(seeded)
        self._protected = frozenset(protected)

    def _reclose(self) -> None:
        """Recompute the closure from the asserted facts and the model's schema inferences."""
        facts = TripleIndex()
        queue: list[Triple] = []
        for t in itertools.chain(self._asserted, self._protected):
            if facts.add(t):
                queue.append(t)
        self._saturate(facts, queue)
        self._facts = facts

    def _saturate(
        self, facts: TripleIndex, queue: list[Triple], added: list[Triple] | None = None
    ) -> None:
        """Add the consequences of the queued triples to ``facts`` until nothing new comes,
        appending to ``added`` each triple it adds."""
        tbox = self._tbox
        spo = facts.spo
        while queue:
            t = queue.pop()
            fresh: list[Triple] = []  # what the closure does not hold yet, read from its entries
            for c in consequences(t, facts, tbox, new_only=True):
                held = spo.get(c[0])
                if held is None or (values := held.get(c[1])) is None or c[2] not in values:
                    fresh.append(c)
            if not fresh:
                continue
            # all of them at once (consequences read the facts before any is added)
            if facts.add_all(fresh) != len(fresh):
                fresh = list(dict.fromkeys(fresh))  # one rule's triple given by another too
            queue.extend(fresh)
            if added is not None:
                added.extend(fresh)

    def _schema_change(self, add: Collection[Triple], remove: Collection[Triple]) -> bool:
        return any(is_schema_triple(t) for t in add) or any(
            is_schema_triple(t) and t in self._asserted for t in remove
        )

    def _full_apply(
        self, add: Collection[Triple], remove: Collection[Triple]
    ) -> tuple[Delta, Delta]:
        before_asserted = set(self._asserted)
        before_inferred = {t for t in self._facts if t not in self._asserted}
        self._asserted.difference_update(remove)
        self._asserted.update(add)
        self._digest = digest_of(self._asserted)
        self._local_schema = {t for t in self._asserted if is_schema_triple(t)}
        self._recompile()
        self._reclose()
        after_inferred = {t for t in self._facts if t not in self._asserted}
        return (
            Delta(
                frozenset(self._asserted - before_asserted),
                frozenset(before_asserted - self._asserted),
            ),
            Delta(
                frozenset(after_inferred - before_inferred),
                frozenset(before_inferred - after_inferred),
            ),
        )

    def revert(self, asserted: Delta, inferred: Delta) -> None:
        schema = any(is_schema_triple(t) for t in asserted.added | asserted.removed)
        self._asserted.difference_update(asserted.added)
        self._asserted.update(asserted.removed)
        self._digest = moved_digest(self._digest, asserted.removed, asserted.added)
        if schema:
            self._local_schema = {t for t in self._asserted if is_schema_triple(t)}
            self._recompile()
            self._reclose()
            return
        now_held = (asserted.added | inferred.added) - (asserted.removed | inferred.removed)
        held_before = (asserted.removed | inferred.removed) - (asserted.added | inferred.added)
        for t in now_held:
            if t not in self._protected:
                self._facts.remove(t)
        for t in held_before:
            self._facts.add(t)


class IncrementalReasoner(_Base):
    """Semi-naive insertion and delete-and-rederive removal over a compiled T-box."""

    def _apply(self, add: Collection[Triple], remove: Collection[Triple]) -> tuple[Delta, Delta]:
        if self._schema_change(add, remove):
            return self._full_apply(add, remove)
        facts = self._facts
        asserted = self._asserted
        tbox = self._tbox
        schema = self._protected  # held by the T-box: no A-box change withdraws them
        add_set = set(add)
        gone = [t for t in remove if t in asserted and t not in add_set]
        added_asserted = {t for t in add_set if t not in asserted}
        removed_asserted = set(gone)
        # what went from the closure, and what came into it (back, or new) in either step
        doomed: set[Triple] = set()
        came: list[Triple] = []

        if gone:
            asserted.difference_update(gone)
            # 1. over-delete: everything derivable from what goes, using the old closure;
            # what the T-box alone entails stays (it is taken out of the doomed at the end:
            # what it supports, over-deleted with it when the over-deletion reaches it, is
            # re-derived from it in step 2)
            doomed = removed_asserted - schema if schema else set(removed_asserted)
            queue = list(doomed)
            # a someValuesFrom type that asserted facts alone give stays: not over-deleted, so
            # neither are its consequences (a neighbour's type, when a new neighbour goes)
            svf = tbox.expressions.svf_of
            kept: set[Triple] = set()  # such types found so far (asserted facts stay meanwhile)
            spo = facts.spo  # whether the closure holds a triple, read from its entries
            while queue:
                t = queue.pop()
                for c in consequences(t, facts, tbox):
                    if c in doomed or c in asserted:
                        continue
                    held = spo.get(c[0])
                    if held is None or (values := held.get(c[1])) is None or c[2] not in values:
                        continue  # not in the closure
                    if svf and c[1] == _TYPE and c[2] in svf:
                        if c in kept:
                            continue
                        if asserted_svf(c, facts, asserted, tbox.expressions):
                            kept.add(c)
                            continue
                    doomed.add(c)
                    queue.append(c)
            if schema:
                doomed -= schema
            facts.remove_all(doomed)
            # 2. re-derive what still has a one-step derivation from what is left, then propagate
            # (a term no fact mentions any more gets nothing: see rules.derivable)
            osp = facts.osp
            survivors = [
                t for t in doomed if (t[0] in spo or t[0] in osp) and derivable(t, facts, tbox)
            ]
            facts.add_all(survivors)
            came.extend(survivors)
            self._saturate(facts, survivors, came)

        if added_asserted:
            asserted.update(added_asserted)
            queue = [t for t in added_asserted if facts.add(t)]
            came.extend(queue)
            self._saturate(facts, queue, came)

        self._digest = moved_digest(self._digest, added_asserted, removed_asserted)
        return self._deltas(doomed, set(came), added_asserted, removed_asserted)

    def _deltas(
        self,
        doomed: set[Triple],
        came: set[Triple],
        added_asserted: set[Triple],
        removed_asserted: set[Triple],
    ) -> tuple[Delta, Delta]:
        """The change's deltas, from what went from the closure (``doomed``: the asserted
        triples that went, and inferences, none of them asserted then), what came into it
        (``came``: back or new) and what the assertions gained and lost."""
        inferred_gone = doomed - removed_asserted  # inferences, every one of them
        came_inferred = came - added_asserted  # held now, and not asserted
        # inferences that went and did not come back as inferences
        inferred_removed = inferred_gone - came_inferred
        # asserted now, held (as an inference) before and since: not over-deleted, not new
        inferred_removed |= added_asserted - doomed - came
        # inferences now that were not before: new, or asserted before
        inferred_added = came_inferred - inferred_gone
        # asserted before, still held: by the T-box alone (never over-deleted), now inferred
        inferred_added |= removed_asserted - doomed
        return (
            Delta(frozenset(added_asserted), frozenset(removed_asserted)),
            Delta(frozenset(inferred_added), frozenset(inferred_removed)),
        )


class RecomputingReasoner(_Base):
    """Re-closes the whole model from its asserted facts at every change."""

    def _apply(self, add: Collection[Triple], remove: Collection[Triple]) -> tuple[Delta, Delta]:
        return self._full_apply(add, remove)
