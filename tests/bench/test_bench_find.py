"""The find benchmark runs quick, against this tree as its own baseline, and prints its table."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from bench import find


def _cells(report: str) -> list[list[str]]:
    """The table's data rows, each as its stripped cells."""
    rows = [
        [c.strip() for c in line.strip("|").split("|")]
        for line in report.splitlines()
        if line.startswith("| ")
    ]
    return [cells for cells in rows if cells[0] != "rows"]


def test_quick_run_against_this_tree_gives_the_same_answers_on_every_row() -> None:
    out = io.StringIO()
    assert find.main(["--quick", "--baseline", str(find.HERE), "--rounds", "1"], out=out) == 0
    report = out.getvalue()
    lines = report.splitlines()
    assert lines[1].startswith("machine: ") and "pyoxigraph" in lines[1]
    assert lines[2].startswith("reference: ")
    rows = _cells(report)
    assert [(r[0], r[1]) for r in rows] == [
        (f"{size:,}", name) for size in (100, 1_000) for name, _ in find.QUERIES
    ]
    for cells in rows:
        assert cells[3].endswith("µs") and cells[9].endswith("µs")
        assert cells[8] in {"ok", "MISSED"}
        assert cells[11].startswith("×")
        assert cells[12] == "yes"


def test_cli_runs_as_a_module_without_a_baseline() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "bench.find", "--quick", "--rounds", "1"],
        cwd=find.HERE,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = _cells(done.stdout)
    assert len(rows) == 2 * len(find.QUERIES)
    assert all(cells[9] == "—" and cells[12] == "—" for cells in rows)


def test_a_baseline_must_be_a_checkout_of_the_project(tmp_path: Path) -> None:
    with pytest.raises(SystemExit):
        find.parse_args(["--baseline", str(tmp_path)])
    with pytest.raises(SystemExit):
        find.parse_args(["--rounds", "0"])
