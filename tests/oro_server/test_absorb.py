"""A reasoner that absorbs another's deltas for a change ends where reasoning would take it.

:meth:`~oro_server.reasoner.IncrementalReasoner.absorb` is how a family's members take the
base's change (:mod:`oro_server.shared_reasoning`): with the net sets and digest step worked out
by the caller, or without them, it must leave the same facts, asserted set and digest as the
reasoner that ran the rules.
"""

from __future__ import annotations

import pytest

from oro_server.namespaces import V
from oro_server.reasoner import IncrementalReasoner, digest_of, moved_digest
from oro_server.tbox import CompiledTBox
from oro_server.types import Triple
from tests.oro_server.reasoning_fixtures import (
    BOX,
    INDIVIDUALS,
    IS_ON,
    NEXT_TO,
    TABLE_C,
    TBOX,
)

A, B, C, D, _ = INDIVIDUALS
SHARED = CompiledTBox.compile(TBOX)
TYPE = V.type
START: list[Triple] = [(A, TYPE, BOX), (A, IS_ON, B), (B, TYPE, TABLE_C), (C, NEXT_TO, A)]
#: (add, remove): an addition with inferences, a removal that withdraws some, both at once
CHANGES: list[tuple[list[Triple], list[Triple]]] = [
    ([(D, IS_ON, C), (C, TYPE, TABLE_C)], []),
    ([], [(A, IS_ON, B), (C, NEXT_TO, A)]),
    ([(A, IS_ON, C), (B, NEXT_TO, D)], [(A, TYPE, BOX), (B, TYPE, TABLE_C)]),
]


@pytest.mark.parametrize("worked_out", [False, True], ids=["deltas only", "net given"])
@pytest.mark.parametrize("change", range(len(CHANGES)))
def test_absorbing_the_deltas_of_a_change_is_reasoning_it(change: int, worked_out: bool) -> None:
    reasoning, absorbing = IncrementalReasoner(SHARED), IncrementalReasoner(SHARED)
    for r in (reasoning, absorbing):
        r.apply(START, [])
    add, remove = CHANGES[change]
    asserted, inferred = reasoning.apply(add, remove)
    assert asserted and inferred  # the change moves both sides
    if worked_out:
        come = (asserted.added | inferred.added) - (asserted.removed | inferred.removed)
        gone = (asserted.removed | inferred.removed) - (asserted.added | inferred.added)
        step = moved_digest(0, asserted.added, asserted.removed)
        absorbing.absorb(asserted, inferred, net=(come, gone, step))
    else:
        absorbing.absorb(asserted, inferred)
    assert set(absorbing.facts) == set(reasoning.facts)
    assert set(absorbing.asserted) == set(reasoning.asserted)
    assert absorbing.asserted_digest == reasoning.asserted_digest == digest_of(reasoning.asserted)
