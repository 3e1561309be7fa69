"""The paired A/B of the geometry worker: both sides run the story, turn by turn."""

from __future__ import annotations

import subprocess

import pytest

from bench.paired_geometry import HERE, CheckoutError, _compiled, checkout, compare, main, render


def test_a_tree_against_itself_times_every_turn_of_both_sides() -> None:
    pair = compare(HERE, "the paper's size", per=1, rounds=3)
    assert len(pair.other) == len(pair.this) == 3
    assert all(t > 0 for t in pair.other + pair.this)
    table = render([pair], HERE, per=1, rounds=3)
    assert "the paper's size" in table
    assert "reference: " in table


def test_a_revision_is_checked_out_with_its_kernels_then_removed() -> None:
    with checkout("HEAD") as tree:
        assert tree != HERE
        assert (tree / "bench" / "paired_geometry.py").exists()
        assert _compiled(tree) == _compiled(HERE)
        assert str(tree) in _worktrees()
    assert not tree.exists()
    assert str(tree) not in _worktrees()


def _worktrees() -> str:
    command = ["git", "-C", str(HERE), "worktree", "list"]
    return subprocess.run(command, capture_output=True, text=True, check=True).stdout


def test_a_name_that_is_neither_a_tree_nor_a_revision_is_refused_by_name() -> None:
    with pytest.raises(CheckoutError, match="no-such-revision"), checkout("no-such-revision"):
        pass


def test_a_story_filter_that_matches_nothing_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main([str(HERE), "--only", "no such story"])
    assert "no story holds it" in capsys.readouterr().err
