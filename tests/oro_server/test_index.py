"""The triple index's bulk changes do what its one-triple changes do, one after the other."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from oro_server.index import TripleIndex
from oro_server.namespaces import oro
from oro_server.types import Triple

TERMS = [oro(name) for name in ("A", "B", "C")]
triple = st.tuples(*(st.sampled_from(TERMS) for _ in range(3)))
step = st.tuples(st.booleans(), st.lists(triple, max_size=6))


def _state(index: TripleIndex) -> tuple[object, ...]:
    return (set(index), len(index), index.spo, index.pos, index.osp)


@settings(max_examples=200, deadline=None)
@given(st.lists(step, max_size=8))
def test_add_all_and_remove_all_are_add_and_remove_in_turn(
    steps: list[tuple[bool, list[Triple]]],
) -> None:
    bulk, one_by_one = TripleIndex(), TripleIndex()
    for adding, triples in steps:
        if adding:
            counted = bulk.add_all(triples)
            expected = sum(one_by_one.add(t) for t in triples)
        else:
            counted = bulk.remove_all(triples)
            expected = sum(one_by_one.remove(t) for t in triples)
        assert counted == expected
        # the same triples, counted, and no empty entry left behind in any of the three maps
        assert _state(bulk) == _state(one_by_one)
