"""The OWL 2 RL/RDF rules, each a single step, over a compiled T-box and a triple index.

Two directions of the same rule set:

- :func:`consequences` — what one triple yields together with the facts already in the index
  (forward; used to insert, and to over-delete in delete-and-rederive);
- :func:`derivable` — whether a triple follows in one step from the facts in the index (backward;
  used to re-derive what over-deletion removed);

and :func:`inconsistencies`, which runs the checkers of :mod:`oro_server.consistency`.

:data:`RULES` names every rule of the profile's tables this project applies, once, with where it
lives: ``abox`` (this module's two directions), ``class`` (:mod:`oro_server.class_rules`),
``chain-key`` (:mod:`oro_server.property_rules`), ``tbox`` (the compiled T-box's closed tables
and entailed axioms, :mod:`oro_server.tbox`), ``seed`` (A-box facts of the T-box alone, held by
every model), ``check`` (an inconsistency, :mod:`oro_server.consistency`), ``trivial`` (reflexive
schema triples of every declared property: listed by
:meth:`~oro_server.tbox.CompiledTBox.trivial_axioms`, not materialised, as scm-cls's reflexive
part is not), ``none`` (eq-ref, below). Each has a contract test of its own
(``tests/oro_server/test_owl_rules.py``, and the reasoner and run-time T-box suites it names).
The datatype rules (``dt-*``) are not here.

Not materialised, on purpose: eq-ref (``x owl:sameAs x`` for every term of every triple) would
add one triple per term and tell nothing; no rule here produces a reflexive ``sameAs``, and
``find`` / ``check`` / SPARQL match ``x owl:sameAs x`` only where it was asserted. No rule
produces a triple whose subject is a literal.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Final

from pyoxigraph import Literal

from oro_server.class_rules import (
    class_consequences,
    class_derivable,
    class_identifies,
    value_consequences,
)
from oro_server.consistency import CHECKERS
from oro_server.index import TripleIndex
from oro_server.namespaces import V
from oro_server.property_rules import (
    chain_consequences,
    chain_derivable,
    key_consequences,
    key_identifies,
    type_key_consequences,
)
from oro_server.tbox import CompiledTBox
from oro_server.types import Inconsistency, Term, Triple

_TYPE = V.type
_SAME = V.sameAs
_NONE: frozenset[Term] = frozenset()
#: the entry of a term the index holds nothing about
_NO_VALUES: Mapping[Term, set[Term]] = {}

#: Every rule of the OWL 2 RL/RDF tables applied here, and where (see the module's docstring).
RULES: Final[Mapping[str, str]] = {
    # equality
    "eq-ref": "none",
    "eq-sym": "abox",
    "eq-trans": "abox",
    "eq-rep-s": "abox",
    "eq-rep-p": "abox",
    "eq-rep-o": "abox",
    "eq-diff1": "check",
    "eq-diff2": "check",
    "eq-diff3": "check",
    # properties
    "prp-ap": "tbox",
    "prp-dom": "abox",
    "prp-rng": "abox",
    "prp-fp": "abox",
    "prp-ifp": "abox",
    "prp-irp": "check",
    "prp-symp": "abox",
    "prp-asyp": "check",
    "prp-trp": "abox",
    "prp-spo1": "abox",
    "prp-spo2": "chain-key",
    "prp-eqp1": "abox",
    "prp-eqp2": "abox",
    "prp-pdw": "check",
    "prp-adp": "check",
    "prp-inv1": "abox",
    "prp-inv2": "abox",
    "prp-key": "chain-key",
    "prp-npa1": "check",
    "prp-npa2": "check",
    # classes
    "cls-thing": "tbox",
    "cls-nothing1": "tbox",
    "cls-nothing2": "check",
    "cls-int1": "class",
    "cls-int2": "tbox",
    "cls-uni": "tbox",
    "cls-com": "check",
    "cls-svf1": "class",
    "cls-svf2": "class",
    "cls-avf": "class",
    "cls-hv1": "class",
    "cls-hv2": "class",
    "cls-maxc1": "check",
    "cls-maxc2": "class",
    "cls-maxqc1": "check",
    "cls-maxqc2": "check",
    "cls-maxqc3": "class",
    "cls-maxqc4": "class",
    "cls-oo": "seed",
    # class axioms
    "cax-sco": "abox",
    "cax-eqc1": "abox",
    "cax-eqc2": "abox",
    "cax-dw": "check",
    "cax-adc": "check",
    # schema
    "scm-cls": "tbox",
    "scm-sco": "tbox",
    "scm-eqc1": "tbox",
    "scm-eqc2": "tbox",
    "scm-op": "trivial",
    "scm-dp": "trivial",
    "scm-spo": "tbox",
    "scm-eqp1": "tbox",
    "scm-eqp2": "tbox",
    "scm-dom1": "tbox",
    "scm-dom2": "tbox",
    "scm-rng1": "tbox",
    "scm-rng2": "tbox",
    "scm-hv": "tbox",
    "scm-svf1": "tbox",
    "scm-svf2": "tbox",
    "scm-avf1": "tbox",
    "scm-avf2": "tbox",
    "scm-int": "tbox",
    "scm-uni": "tbox",
}


def consequences(  # noqa: PLR0915 one block per rule, in one pass
    t: Triple, facts: TripleIndex, tbox: CompiledTBox, *, new_only: bool = False
) -> list[Triple]:
    """Every triple one rule derives with ``t`` as a premise and the facts as the others (which
    may or may not hold ``t``), all read before the caller adds any. cax-sco goes a step of the
    class hierarchy at a time (the types further up follow from the step's: the closure is the
    same, and no type is derived once per path to it). What the T-box's rules fire comes from
    the class's or the property's plan (:mod:`oro_server.forward_plans`).

    With ``new_only`` (an insertion, which adds what is new), the rules that read nothing but
    the T-box (cax-sco, cls-svf2, prp-dom, prp-rng, prp-symp, prp-inv) leave out the triples
    the facts hold already: the subject's types, the value's, the reverse triples. The others
    may still give such triples."""
    s, p, o = t
    out: list[Triple] = []
    emit = out.append
    o_is_resource = not isinstance(o, Literal)
    # the subject's and the object's entries in the index, read once for every rule
    spo = facts.spo
    held_s = spo.get(s, _NO_VALUES)
    held_o = spo.get(o, _NO_VALUES) if o_is_resource else _NO_VALUES
    # the subject's types, which need not be derived again (new_only)
    types = held_s.get(_TYPE, _NONE) if new_only else None
    if p == _TYPE:
        class_plan = tbox.class_plans.get(o)
        if class_plan is not None:
            if types is None:
                for d in class_plan.superclasses:  # cax-sco, one step of the hierarchy
                    emit((s, _TYPE, d))
            else:
                for d in class_plan.superclasses:
                    if d not in types:
                        emit((s, _TYPE, d))
            if class_plan.expressions is not None:
                class_consequences(t, facts, class_plan.expressions, out, held_s)
            if class_plan.keys:
                type_key_consequences(t, facts, class_plan.keys, out, held_s)
    else:
        plan = tbox.property_plans.get(p)
        if plan is not None:
            rules = plan.expressions
            if rules is not None:
                for c in rules.svf_any:  # cls-svf2: the holder of any value is an instance
                    if types is None or c not in types:
                        emit((s, _TYPE, c))
                if rules.fires_expressions:
                    value_consequences(t, facts, rules, out, held_s, held_o)
                for chain, link in rules.chain_next:  # prp-spo2, t the first of two links
                    for right in held_o.get(link, _NONE):
                        emit((s, chain, right))
                if rules.chain_prev:  # prp-spo2, t the second of two links
                    by_value = facts.pos
                    for chain, link in rules.chain_prev:
                        holders = by_value.get(link)
                        if holders is not None:
                            for left in holders.get(s, _NONE):
                                emit((left, chain, o))
                if rules.chains:  # prp-spo2, longer chains
                    chain_consequences(t, facts, rules.chains, out, held_o)
                if rules.keys:
                    key_consequences(t, facts, rules.keys, out, held_s)
            for q in plan.superproperties:
                emit((s, q, o))
            for c in plan.domains:
                if types is None or c not in types:
                    emit((s, _TYPE, c))
            if plan.reverses and o_is_resource:
                if new_only:
                    for q in plan.inverses:
                        if s not in held_o.get(q, _NONE):
                            emit((o, q, s))
                    if plan.symmetric and s not in held_o.get(p, _NONE):
                        emit((o, p, s))
                    o_types = held_o.get(_TYPE, _NONE)
                    for c in plan.ranges:
                        if c not in o_types:
                            emit((o, _TYPE, c))
                else:
                    for q in plan.inverses:
                        emit((o, q, s))
                    if plan.symmetric:
                        emit((o, p, s))
                    for c in plan.ranges:
                        emit((o, _TYPE, c))
            if plan.transitive:
                for z in facts.objects(o, p):
                    emit((s, p, z))
                for x in facts.subjects(p, s):
                    emit((x, p, o))
            if plan.functional:
                for o2 in facts.objects(s, p):
                    if o2 != o and o_is_resource and not isinstance(o2, Literal):
                        emit((o, _SAME, o2))
                        emit((o2, _SAME, o))
            if plan.inverse_functional:
                for s2 in facts.subjects(p, o):
                    if s2 != s:
                        emit((s, _SAME, s2))
                        emit((s2, _SAME, s))
        if p == _SAME:
            if s != o:
                emit((o, _SAME, s))
            for z in facts.objects(o, _SAME):
                if z != s:
                    emit((s, _SAME, z))
            for x in facts.subjects(_SAME, s):
                if x != o:
                    emit((x, _SAME, o))
            # eq-rep-s / eq-rep-o / eq-rep-p with this equality as the premise
            for p2, o2 in facts.with_subject(s):
                if not (p2 == _SAME and o2 == o):
                    emit((o, p2, o2))
            for s2, p2 in facts.with_object(s):
                if not (p2 == _SAME and s2 == o):
                    emit((s2, p2, o))
            for s2, o2 in facts.with_predicate(s):
                emit((s2, o, o2))
    # eq-rep-s / eq-rep-o / eq-rep-p with this triple as the premise that gets rewritten: the
    # terms the same as s, o and p, read from each one's own entry in the index
    if same := held_s.get(_SAME):
        for s2 in same:
            if not (p == _SAME and o == s2):
                emit((s2, p, o))
    if same := held_o.get(_SAME):
        for o2 in same:
            if not (p == _SAME and s == o2):
                emit((s, p, o2))
    held = spo.get(p)
    if held is not None and (same := held.get(_SAME)):
        for p2 in same:
            emit((s, p2, o))
    return out


def derivable(t: Triple, facts: TripleIndex, tbox: CompiledTBox) -> bool:
    """Whether some rule derives ``t`` in one step from the facts (``t`` itself excluded)."""
    s, p, o = t
    if p == _SAME and s == o:
        return False  # no rule produces a reflexive sameAs (see the module's docstring)
    ex = tbox.expressions
    if s not in facts.spo and s not in facts.osp:
        # every rule's premises name its conclusion's subject, as a subject or an object: a
        # term the facts no longer mention (an individual whose facts all went) gets nothing
        return False
    if p != _TYPE and o not in facts.osp and o not in facts.spo and o not in ex.hv_values:
        # and its object, unless a hasValue restriction names it (cls-hv1)
        return False
    objects = facts.objects
    if p == _TYPE:
        types = objects(s, _TYPE)
        below = tbox.subclasses.get(o, _NONE)
        if len(below) < len(types):  # cax-sco, from the smaller side
            if below and any(c != o and c in types for c in below):
                return True
        elif any(c != o and o in tbox.superclasses.get(c, _NONE) for c in types):
            return True
        if o in ex.derived_classes and class_derivable(t, facts, ex):
            return True
        for prop in tbox.domain_of.get(o, _NONE):
            if facts.has_subject_with(s, prop):
                return True
        for prop in tbox.range_of.get(o, _NONE):
            if facts.has_object_with(prop, s):
                return True
    else:
        for sub in tbox.subproperties.get(p, _NONE):
            if sub != p and o in objects(s, sub):
                return True
        if p in ex.hv_by_prop and class_derivable(t, facts, ex):
            return True
        if p in ex.chains_of and chain_derivable(t, facts, ex):
            return True
        if not isinstance(o, Literal):
            for q in tbox.inverses.get(p, _NONE):
                if s in objects(o, q):
                    return True
            if p in tbox.symmetric and s != o and s in objects(o, p):
                return True
        if p in tbox.transitive:
            left = objects(s, p)
            right = facts.subjects(p, o)
            small, large = (left, right) if len(left) <= len(right) else (right, left)
            for z in small:
                if z in large:
                    return True
    if p == _SAME and s != o:
        if s in objects(o, _SAME):
            return True
        for z in objects(s, _SAME):
            if z not in (s, o) and o in objects(z, _SAME):
                return True
        for prop in tbox.functional:
            for x in facts.subjects(prop, s):
                if o in objects(x, prop):
                    return True
        for prop in tbox.inverse_functional:
            for y in objects(s, prop):
                if o in facts.subjects(prop, y):
                    return True
        if ex.max_rules and class_identifies(s, o, facts, ex):
            return True
        if ex.keys and key_identifies(s, o, facts, ex):
            return True
    # eq-rep-s, eq-rep-o, eq-rep-p: the terms the same as s, o or p (by holder of the equality)
    same = facts.pos.get(_SAME)
    if same is None:
        return False  # no equality among the facts
    for s2 in same.get(s, _NONE):
        if s2 != s and o in objects(s2, p):
            return True
    if not isinstance(o, Literal):
        for o2 in same.get(o, _NONE):
            if o2 != o and o2 in objects(s, p):
                return True
    same_p = same.get(p)
    return same_p is not None and any(p2 != p and o in objects(s, p2) for p2 in same_p)


def inconsistencies(
    facts: TripleIndex,
    tbox: CompiledTBox,
    among: Iterable[Triple] | None = None,
) -> list[Inconsistency]:
    """OWL 2 RL inconsistencies, all of them or only those involving the given facts; each names
    its rule and the triples that clash."""
    found: dict[tuple[str, frozenset[Triple]], Inconsistency] = {}

    def report(rule: str, message: str, *triples: Triple) -> None:
        key = (rule, frozenset(triples))
        if key not in found:
            found[key] = Inconsistency(rule, message, tuple(sorted(triples, key=str)))

    candidates = facts if among is None else [t for t in among if t in facts]
    for t in candidates:
        for check in CHECKERS:
            check(t, facts, tbox, report)
    return list(found.values())
