"""``oro demo`` on the command line: exit codes and what it prints."""

from __future__ import annotations

from pathlib import Path

import pytest

from oro_server.cli import main


def test_the_demo_prints_the_plan_and_what_was_skipped(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "fig5"]) == 0
    out = capsys.readouterr().out
    assert (
        "== plan: clean_the_table (ROBOT, PATRICK), the paper's Fig. 6(a); executed as Fig. 6(b) =="
        in out
    )
    assert "contradict(ROBOT, PATRICK, W_BOX)  [skipped]" in out
    assert out.rstrip().endswith("PATRICK  same as myself")


def test_without_beliefs_fig2_does_not_succeed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "paper-fig2", "--no-beliefs"]) == 3
    out = capsys.readouterr().out
    assert "Algorithm 1" in out
    assert "pick(PATRICK, B_BOX)  [failed]" in out


def test_a_bad_script_is_exit_2_with_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("scenario: paper-fig1\ntask: {goal: dance, agents: [ROBOT]}\n")
    assert main(["demo", str(path)]) == 2
    assert "task.goal" in capsys.readouterr().err
