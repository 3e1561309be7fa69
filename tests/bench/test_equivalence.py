"""The facts equivalence script: a quick dump checks equal against a rerun, a file with one fact
taken out of one frame is reported as differing (exit 1, naming the story, the frame and the
fact), and a file of the other mode is refused before anything runs (exit 2)."""

from __future__ import annotations

import gzip
import io
import json
from pathlib import Path
from typing import Any

import pytest

from bench import equivalence


@pytest.fixture(scope="module")
def dumped(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("equivalence") / "facts.json.gz"
    out = io.StringIO()
    assert equivalence.main(["dump", str(path), "--quick"], out=out) == 0
    assert f"wrote {path}: 14 stories" in out.getvalue()
    return path


def _check(path: Path, *flags: str) -> tuple[int, str]:
    out = io.StringIO()
    status = equivalence.main(["check", str(path), *flags], out=out)
    return status, out.getvalue()


def _rows(report: str) -> dict[str, list[str]]:
    """The table's data rows by story: frames, models, facts compared, frames differing."""
    cells = [
        [c.strip() for c in line.strip("|").split("|")]
        for line in report.splitlines()
        if line.startswith("| ") and not line.startswith("| story ")
    ]
    return {row[0]: row[1:] for row in cells}


def _load(path: Path) -> Any:
    with gzip.open(path, "rt", encoding="utf-8") as source:
        return json.load(source)


def test_a_quick_dump_checks_equal_against_a_new_run(dumped: Path) -> None:
    status, report = _check(dumped, "--quick")
    assert status == 0, report
    rows = _rows(report)
    assert len(rows) == 14  # moved-during-execution.yaml, under both algorithms, too
    for story in ("bench: target size", "bench: distinct beliefs", "bench: the paper's size"):
        assert rows[story][:2] == [
            str(equivalence.QUICK_BENCH_FRAMES),
            "3" if "paper" in story else "10",
        ]
    assert "bench: target size, 20 of 200 moving" in rows
    for name in ("paper-fig1", "paper-fig2", "paper-fig5"):
        for algorithm in ("simple", "distinct_beliefs"):
            assert f"scenario: {name}, {algorithm}" in rows
    assert {"actions: paper-fig1, simple", "actions: paper-fig1, distinct_beliefs"} <= rows.keys()
    assert all(row[3] == "0" and int(row[2].replace(",", "")) > 0 for row in rows.values())
    assert "equal: the same facts, frame for frame" in report


def test_one_fact_taken_out_of_one_frame_is_reported_as_differing(
    dumped: Path, tmp_path: Path
) -> None:
    data = _load(dumped)
    story = next(s for s in data["stories"] if s["name"] == "scenario: paper-fig1, simple")
    frame = story["frames"][3]
    model = sorted(frame["changes"])[0]
    fact = frame["changes"][model]["added"].pop(0)
    tampered = tmp_path / "tampered.json.gz"
    with gzip.open(tampered, "wt", encoding="utf-8") as out:
        json.dump(data, out)

    status, report = _check(tampered, "--quick")
    assert status == 1
    rows = _rows(report)
    assert rows["scenario: paper-fig1, simple"][3] == "1"
    assert all(row[3] == "0" for name, row in rows.items() if name != story["name"])
    first = report[report.index(f"{story['name']}: first differing frame #3") :]
    assert f"model {model} ({frame['label']}):" in first
    assert f"added only after (1):\n      {fact}\n" in first
    assert f"held only after (1):\n      {fact}\n" in first
    assert report.rstrip().splitlines()[-2] == "DIFFERENT"


def test_a_file_of_the_other_mode_is_refused_before_anything_runs(dumped: Path) -> None:
    status, report = _check(dumped)
    assert status == 2
    assert "the file holds a --quick run: check it in the same mode" in report


def test_a_file_that_is_not_a_facts_file_is_refused(tmp_path: Path) -> None:
    other = tmp_path / "other.json.gz"
    with gzip.open(other, "wt", encoding="utf-8") as out:
        json.dump({"stories": []}, out)
    status, report = _check(other, "--quick")
    assert status == 2
    assert f"not a {equivalence.FORMAT} file" in report
