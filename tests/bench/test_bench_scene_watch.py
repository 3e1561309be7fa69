"""The scene watch's bench: both ways of folding a story give the same lacks of belief, and the
table names its rows with the reference line."""

from __future__ import annotations

import pytest

from bench.geometry import Case
from bench.scene_watch import bench_case, main

SMALL = Case("small", 3, 5, 3, comings_and_goings=True, depth=2)


def test_a_row_times_both_ways_over_the_same_frames() -> None:
    row = bench_case(SMALL, frames=12, seed=1)  # (it stops if the two ways differ)

    assert row.chains == 7  # myself, 2 humans, and their 4 chains two deep
    assert len(row.every_pair) == len(row.what_changed) == 11


def test_the_table_has_a_row_per_case_and_the_reference(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("bench.scene_watch.CASES", (SMALL,))

    assert main(["--frames", "4"]) == 0

    out = capsys.readouterr().out
    assert "| small | 7 |" in out
    assert out.strip().splitlines()[-1].startswith("reference: ")
