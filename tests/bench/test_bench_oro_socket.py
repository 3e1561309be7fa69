"""The ORO socket benchmark's smallest run prints every row over every path (timings unchecked),
and a path that cannot start is left out with its reason."""

from __future__ import annotations

import importlib.util

from bench import oro_socket
from bench._table import Summary
from bench.oro_socket import (
    KNOWLEDGE_CORE,
    MIXED,
    ONE_CLIENT_ROWS,
    PYKB,
    RAW,
    REST,
    Result,
    render,
)


def cells(report: str) -> list[list[str]]:
    return [
        [c.strip() for c in line.strip("|").split("|")]
        for line in report.splitlines()
        if line.startswith("| ") and not line.startswith("| operation")
    ]


def test_the_smallest_run_prints_every_row_over_every_path() -> None:
    report = oro_socket.run(samples=3, warmup=1, rounds=1)
    paths = [RAW, REST]
    if importlib.util.find_spec("kb") is not None:
        paths.append(PYKB)
        if importlib.util.find_spec("knowledge_core") is not None:
            paths.append(KNOWLEDGE_CORE)
    found = {(row[0], row[1]) for row in cells(report)}
    assert found == {(row, path) for row in (*ONE_CLIENT_ROWS, MIXED) for path in paths}
    assert all(row[5] == "1.0×" for row in cells(report) if row[1] == REST)
    assert report.splitlines()[0].startswith("machine: ")
    assert "reference: a 2M-step Python loop takes" in report


def test_a_path_that_could_not_start_is_left_out_saying_why() -> None:
    result = Result(Summary.of([0.001, 0.002]), 500.0)
    results = {(row, path): result for row in (*ONE_CLIENT_ROWS, MIXED) for path in (RAW, REST)}
    why = f"{KNOWLEDGE_CORE}: KnowledgeCore is not installed (the bench extra, Python <= 3.11)"
    report = render(results, [RAW, REST], [why], samples=2, warmup=0, rounds=1)
    assert f"left out: {why}" in report
    assert all(row[6] == "—" for row in cells(report))  # no KnowledgeCore: no ratio to it
