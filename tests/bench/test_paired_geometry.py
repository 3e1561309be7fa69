"""The paired A/B of the geometry worker: both sides run the story, turn by turn."""

from __future__ import annotations

from bench.paired_geometry import HERE, compare, render


def test_a_tree_against_itself_times_every_turn_of_both_sides() -> None:
    pair = compare(HERE, "the paper's size", per=1, rounds=3)
    assert len(pair.other) == len(pair.this) == 3
    assert all(t > 0 for t in pair.other + pair.this)
    table = render([pair], HERE, per=1, rounds=3)
    assert "the paper's size" in table
    assert "reference: " in table
