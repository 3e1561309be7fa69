"""Planning a change: what to add to and remove from one model's asserted facts.

Pure functions over a model's current facts: ORO's ``update`` (replace the values of functional
properties), ``remove`` with wildcards (retract every asserted statement that matches), and the
agents whose appearance in the robot's model calls for a model of their own.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence, Set
from dataclasses import dataclass, field

from pyoxigraph import Variable

from oro_server.index import TripleIndex
from oro_server.namespaces import V, short_name
from oro_server.tbox import CompiledTBox
from oro_server.types import Pattern, Term, Triple


@dataclass(slots=True)
class Plan:
    """The asserted triples one revision adds to and removes from one model."""

    add: set[Triple] = field(default_factory=set)
    remove: set[Triple] = field(default_factory=set)


def plan_change(
    facts: TripleIndex,
    asserted: Set[Triple],
    tbox: CompiledTBox,
    add: Sequence[Triple],
    remove: Sequence[Pattern],
    update: Sequence[Triple],
) -> Plan:
    """Removals (with wildcards) first, then updates, then additions."""
    plan = Plan()
    for pattern in remove:
        s, p, o = pattern
        if isinstance(s, Variable) or isinstance(p, Variable) or isinstance(o, Variable):
            plan.remove.update(matching_asserted(facts, asserted, pattern))
        elif pattern in asserted:  # a ground pattern matches itself, if asserted
            plan.remove.add((s, p, o))
    for s, p, o in update:
        if p in tbox.functional:
            # the old value may be asserted on an alias of the subject (ROBOT for myself)
            subjects = {s, *facts.objects(s, V.sameAs)}
            plan.remove.update(
                (alias, p, old)
                for old in facts.objects(s, p)
                if old != o
                for alias in subjects
                if (alias, p, old) in asserted
            )
        plan.add.add((s, p, o))
    plan.add.update(add)
    plan.remove.difference_update(plan.add)
    return plan


def matching_asserted(facts: TripleIndex, asserted: Set[Triple], pattern: Pattern) -> list[Triple]:
    """The asserted statements a pattern matches (a repeated variable must bind one term)."""
    s, p, o = (None if isinstance(t, Variable) else t for t in pattern)
    found = []
    for t in facts.match(s, p, o):
        if t in asserted and _consistent(pattern, t):
            found.append(t)
    return found


def _consistent(pattern: Pattern, t: Triple) -> bool:
    bound: dict[str, Term] = {}
    for part, term in zip(pattern, t, strict=True):
        if isinstance(part, Variable):
            previous = bound.setdefault(part.value, term)
            if previous != term:
                return False
    return True


def new_agents(added: Iterable[Triple], robot_id: str, existing: Set[str]) -> list[str]:
    """Models to create: each new instance of ``Agent`` that is not the robot itself, sorted
    (``added`` is usually a set: the models of one revision are made in a stable order)."""
    names = []
    for s, p, o in added:
        if p != V.type or o != V.Agent:
            continue
        name = short_name(s)
        if name in (robot_id, "myself") or name in existing or name in names:
            continue
        if s == V.myself:
            continue
        names.append(name)
    return sorted(names)
