"""bench.event_delivery: the event bus's bench runs and reports what it delivered."""

from __future__ import annotations

import io

from bench.event_delivery import main


def test_a_short_run_prints_its_row_with_the_events_delivered() -> None:
    out = io.StringIO()
    assert main(["--case", "the paper's size", "--frames", "2"], out) == 0
    text = out.getvalue()
    assert "reference: " in text
    (row,) = [line for line in text.splitlines() if line.startswith("| the paper's size")]
    cells = [cell.strip() for cell in row.strip("|").split("|")]
    assert cells[0] == "the paper's size, depth 1, ?s ?p ?o"
    assert cells[1] == "2"  # frames timed
    assert int(cells[3]) > 0  # bindings per frame: the story moves things every frame
