"""Reasoning shared by the models whose beliefs differ only in whose beliefs they are.

Every agent's model sees the same scene: a perception frame usually brings every model the same
changes, and the models hold the same facts but one, their seed ``myself owl:sameAs A`` (``A``
the agent whose beliefs they are, :func:`~oro_server.models.seed_facts`). Such models form a
*family*, and one reasoning pass serves them all.

A family keeps a *base* reasoner holding the members' asserted facts without their seeds. For
a member whose agent is ``A``, its closure is the base's closure with ``myself`` written for
``A`` in every way it can be (each triple mentioning ``A`` at ``k`` places gives ``2**k``
triples, itself included), plus ``myself owl:sameAs A`` and ``A owl:sameAs myself``: the rules
(:mod:`oro_server.rules`) treat ``owl:sameAs`` alike at every place, and no rule makes a
reflexive ``owl:sameAs``. So when a revision gives every member the same change, the base alone
reasons (:meth:`~oro_server.reasoner.IncrementalReasoner.apply`), and each member's deltas are
the base's, with the copies naming ``myself`` of the triples that name its agent: each member
takes them (:meth:`~oro_server.reasoner.IncrementalReasoner.absorb`) without running a rule.
Every model keeps its own reasoner and facts, so reads, the store and events see no family.

That holds while, and a model is a member only while:

- its asserted facts are the base's and its seed (checked in full when it joins, after equal
  :attr:`~oro_server.reasoner.IncrementalReasoner.asserted_digest`);
- the base never mentions ``myself`` (a change that does is not shared), holds no schema axiom
  (a change asserting or retracting one is not shared: its T-box is the ontology's), and holds
  no ``owl:sameAs`` naming the member's agent;
- the T-box says nothing about ``owl:sameAs`` itself (no domain, range, super-property...)
  and does not name ``myself``.

A revision that gives some members another change (or none) splits the family: the largest
group of members given one change (or given none) stays, the others leave and reason on their
own from the state they hold; a family of fewer than two dissolves. Models whose states and
changes are equal again form a family again (or join one) at the revision that gives them their
change.
"""

from __future__ import annotations

from collections.abc import Container, Iterable, Sequence
from dataclasses import dataclass, field
from itertools import product

from oro_server.changes import Plan
from oro_server.models import Model, seed_facts
from oro_server.namespaces import V
from oro_server.reasoner import _Base, moved_digest
from oro_server.tbox import CompiledTBox, is_schema_triple
from oro_server.types import Delta, Term, Triple

_MYSELF = V.myself
_SAME = V.sameAs
_Key = tuple[frozenset[Triple], frozenset[Triple]]
_Applied = tuple[Model, Delta, Delta]
#: a member's deltas for its family's change, and what :meth:`_Base.absorb` takes as ``net``
_Shared = tuple[Delta, Delta, tuple[frozenset[Triple], frozenset[Triple], int]]


@dataclass(slots=True, eq=False)
class _Family:
    #: a number no other family of the knowledge base has had
    number: int
    base: _Base
    #: model name -> its agent (the seed's object), in the order they joined
    members: dict[str, Term] = field(default_factory=dict)


class SharedReasoning:
    """The families of the models and the revisions they share; one per knowledge base."""

    def __init__(self, robot_id: str) -> None:
        self._robot_id = robot_id
        self._families: list[_Family] = []
        self._family_of: dict[str, _Family] = {}
        #: the bases the revision in progress changed, to revert if it fails
        self._undo: list[tuple[_Base, Delta, Delta]] = []
        self._formed = 0
        #: changes at every :meth:`apply`, :meth:`rollback` and :meth:`forget`: what the
        #: families and their bases are is the same while it is
        self.generation = 0

    def families(self) -> list[list[str]]:
        """The members of each family (for tests and benches)."""
        return [list(f.members) for f in self._families]

    def member(self, name: str) -> tuple[int, _Base, Term] | None:
        """The family of a model that is in one (its number and base) and the model's agent;
        ``None`` for a model on its own. Between revisions, a member holds its base's facts
        with ``myself`` written for its agent (see the module docstring)."""
        family = self._family_of.get(name)
        if family is None:
            return None
        return family.number, family.base, family.members[name]

    def apply(self, plans: Sequence[tuple[Model, Plan]], applied: list[_Applied]) -> None:
        """Apply each plan to its model's reasoner, appending ``(model, asserted, inferred)``
        to ``applied`` in the plans' order, as each reasoner's own ``apply`` would (what a
        caller reverts with each reasoner's ``revert`` if the revision fails, after
        :meth:`rollback`)."""
        self._undo.clear()
        self.generation += 1
        shared: dict[str, _Shared] = {}
        if len(plans) > 1 or self._family_of:  # one plan may still split a family
            self._share(plans, shared)
        for model, plan in plans:
            found = shared.get(model.name)
            if found is None:
                asserted, inferred = model.reasoner.apply(plan.add, plan.remove)
            else:
                asserted, inferred, net = found
                reasoner = model.reasoner
                assert isinstance(reasoner, _Base)
                reasoner.absorb(asserted, inferred, net=net)
            applied.append((model, asserted, inferred))

    def rollback(self) -> None:
        """Undo what the last :meth:`apply` did to the bases (the revision failed)."""
        self.generation += 1
        for base, asserted, inferred in reversed(self._undo):
            base.revert(asserted, inferred)
        self._undo.clear()

    def forget(self, name: str) -> None:
        """A model is deleted: it leaves its family."""
        self.generation += 1
        family = self._family_of.get(name)
        if family is not None:
            self._leave(family, name)

    # -- internals -----------------------------------------------------------------------------

    def _share(self, plans: Sequence[tuple[Model, Plan]], shared: dict[str, _Shared]) -> None:
        keys: dict[str, _Key] = {}
        models: dict[str, Model] = {}
        for model, plan in plans:
            keys[model.name] = (frozenset(plan.add), frozenset(plan.remove))
            models[model.name] = model
        # 1. each family follows its largest group of members given one change; the others leave
        going: list[tuple[_Family, _Key]] = []
        for family in list(self._families):
            key = self._split(family, keys)
            if key is not None:
                going.append((family, key))
        # 2. the others, by change and by what they would hold without their seeds
        solo: dict[tuple[_Key, int], list[Model]] = {}
        for name, key in keys.items():
            if name in self._family_of:
                continue
            model = models[name]
            if not isinstance(model.reasoner, _Base):
                continue
            seed = self._seed(name)
            digest = moved_digest(model.reasoner.asserted_digest, (), (seed,))
            solo.setdefault((key, digest), []).append(model)
        for family, key in going:
            for model in solo.pop((key, family.base.asserted_digest), []):
                if self._fits(model, family.base):
                    self._join(family, model)
        for (key, _), group in solo.items():
            if len(group) < 2 or not _shareable(key):
                continue
            formed = self._form(group)
            if formed is not None:
                going.append((formed, key))
        # 3. each family's base reasons once; each member takes the base's deltas
        for family, key in going:
            self._advance(family, key, shared)

    def _split(self, family: _Family, keys: dict[str, _Key]) -> _Key | None:
        """Keep the largest group of members given one change (or given none); the others
        leave. The change the family is given, or ``None`` when it is given none."""
        groups: dict[_Key | None, list[str]] = {}
        for name in family.members:
            groups.setdefault(keys.get(name), []).append(name)
        key = max(groups, key=lambda k: len(groups[k]))  # ties: the first seen
        staying = set(groups[key])
        for name in list(family.members):
            if name not in staying:
                self._leave(family, name)
        if len(family.members) < 2 or (key is not None and not _shareable(key)):
            self._dissolve(family)
            return None
        return key

    def _seed(self, name: str) -> Triple:
        return seed_facts(name, self._robot_id)[0]

    def _fits(self, model: Model, base: _Base) -> bool:
        """Whether ``model`` holds exactly the base's asserted facts and its seed, over the
        same T-box, and the base names its agent in no ``owl:sameAs``."""
        reasoner = model.reasoner
        seed = self._seed(model.name)
        return (
            isinstance(reasoner, _Base)
            and type(reasoner) is type(base)
            and reasoner.settled
            and reasoner.tbox is base.tbox
            and len(reasoner.asserted) == len(base.asserted) + 1
            and seed in reasoner.asserted
            and base.asserted <= reasoner.asserted
            and not _same_as_touches(base, seed[2])
        )

    def _join(self, family: _Family, model: Model) -> None:
        family.members[model.name] = self._seed(model.name)[2]
        self._family_of[model.name] = family

    def _form(self, group: list[Model]) -> _Family | None:
        """A family of the models of ``group`` that hold the first's facts but their seeds."""
        first = group[0]
        reasoner = first.reasoner
        assert isinstance(reasoner, _Base)
        seed = self._seed(first.name)
        if not _sameas_free(reasoner.tbox) or any(_MYSELF in t for t in reasoner.tbox.axioms):
            return None
        if any(_MYSELF in t for t in reasoner.asserted if t != seed):
            return None
        base = reasoner.without(seed, _MYSELF)
        if base is None or _same_as_touches(base, seed[2]):
            return None
        self._formed += 1
        family = _Family(self._formed, base)
        self._families.append(family)
        for model in group:
            if self._fits(model, base):
                self._join(family, model)
        if len(family.members) < 2:
            self._dissolve(family)
            return None
        return family

    def _advance(self, family: _Family, key: _Key, shared: dict[str, _Shared]) -> None:
        """The base reasons once; each member is given the base's deltas with the copies of
        the facts that name its agent, and what its closure gains and loses by them (worked
        out here once for all, what each member's :meth:`_Base.absorb` would otherwise)."""
        add, remove = key
        base = family.base
        asserted, inferred = base.apply(add, remove)
        self._undo.append((base, asserted, inferred))
        if base.facts.mentions(_MYSELF):  # only a T-box naming it could: nothing is shared then
            self._dissolve(family)
            return
        come = (asserted.added | inferred.added) - (asserted.removed | inferred.removed)
        gone = (asserted.removed | inferred.removed) - (asserted.added | inferred.added)
        step = moved_digest(0, asserted.added, asserted.removed)
        for name, agent in list(family.members.items()):
            if _same_as_touches(base, agent):
                self._leave(family, name)  # it reasons on its own, from the state it holds
                continue
            more, fewer = copies(come, agent), copies(gone, agent)
            if more or fewer:
                # the copies name myself, which nothing the base holds or changes does: they
                # are new to the closure (or leave it) as the triples they copy are
                shared[name] = (
                    asserted,
                    Delta(inferred.added | more, inferred.removed | fewer),
                    (come | more, gone | fewer, step),
                )
            else:
                shared[name] = (asserted, inferred, (come, gone, step))
        if len(family.members) < 2:
            for name in family.members:
                shared.pop(name, None)  # the last one applies the change itself
            self._dissolve(family)

    def _leave(self, family: _Family, name: str) -> None:
        family.members.pop(name, None)
        self._family_of.pop(name, None)
        if not family.members:
            self._dissolve(family)

    def _dissolve(self, family: _Family) -> None:
        for name in family.members:
            self._family_of.pop(name, None)
        family.members.clear()
        if family in self._families:
            self._families.remove(family)


def _shareable(key: _Key) -> bool:
    """Whether a change may be reasoned once for a family: it names no ``myself`` (the base
    must not) and changes no schema axiom (the base's T-box stays the ontology's)."""
    return not any(_MYSELF in t or is_schema_triple(t) for part in key for t in part)


def _same_as_touches(base: _Base, agent: Term) -> bool:
    facts = base.facts
    return bool(facts.objects(agent, _SAME)) or bool(facts.subjects(_SAME, agent))


def _sameas_free(tbox: CompiledTBox) -> bool:
    """Whether the T-box gives ``owl:sameAs`` no rule of its own (every rule then treats it
    only as equality)."""
    tables: Iterable[Container[Term]] = (
        tbox.superproperties,
        tbox.domains,
        tbox.ranges,
        tbox.inverses,
        tbox.symmetric,
        tbox.transitive,
        tbox.functional,
        tbox.inverse_functional,
    )
    return not any(_SAME in table for table in tables)


def copies(triples: Iterable[Triple], agent: Term) -> frozenset[Triple]:
    """The triples that write ``myself`` for ``agent`` in one or more of the places it holds
    in one of ``triples`` (not the triples themselves)."""
    found: set[Triple] = set()
    for t in triples:
        if agent not in t:
            continue
        choices = [(x, _MYSELF) if x == agent else (x,) for x in t]
        for variant in product(*choices):
            if variant != t:
                found.add((variant[0], variant[1], variant[2]))
    return frozenset(found)
