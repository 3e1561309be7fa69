"""The event-matching benchmark in its quick configuration: a row per pattern and question, the
compiled answers checked against the streaming ones on every change (timings unchecked)."""

from __future__ import annotations

import io

from bench import event_matching


def test_the_quick_run_prints_a_row_per_pattern_and_question() -> None:
    out = io.StringIO()

    assert event_matching.main(["--quick"], out=out) == 0  # raises where the answers differ

    lines = out.getvalue().splitlines()
    assert lines[1].startswith("machine: ") and lines[2].startswith("reference: ")
    rows = [
        [cell.strip() for cell in line.strip("|").split("|")]
        for line in lines
        if line.startswith("| ") and not line.startswith("| pattern ")
    ]
    questions = ["new solutions", "lost candidates"]
    assert [(r[0], r[1]) for r in rows] == [
        (pattern, question) for pattern in event_matching.PATTERNS for question in questions
    ]
    assert all(int(r[2]) > 0 and r[5].startswith("×") for r in rows)
