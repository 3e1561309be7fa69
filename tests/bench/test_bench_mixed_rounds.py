"""The mixed-rounds benchmark: its smallest run prints a row per path with the rows' check passed
(timings unchecked), and its status says which target a rate misses, against what."""

from __future__ import annotations

import argparse
import importlib.util

import pytest

from bench import mixed_rounds
from bench._table import Summary
from bench.mixed_rounds import Run, cpu_set, render, status
from bench.oro_socket import KNOWLEDGE_CORE, PYKB, RAW, REST, Mixed, Result


def cells(report: str) -> list[list[str]]:
    return [
        [c.strip() for c in line.strip("|").split("|")]
        for line in report.splitlines()
        if line.startswith("| ") and not line.startswith("| run")
    ]


def test_the_smallest_run_prints_a_row_per_path_each_on_its_own_server() -> None:
    report = mixed_rounds.run(rounds=1, runs=1)
    paths = {RAW, REST}
    if importlib.util.find_spec("kb") is not None:
        paths.add(PYKB)
        if importlib.util.find_spec("knowledge_core") is not None:
            paths.add(KNOWLEDGE_CORE)
    rows = cells(report)
    assert {row[1] for row in rows} == paths
    assert all(row[0] == "1" for row in rows)
    # the find's rows were checked: 100 seeded boxes, one more per round of each client
    assert "101 rows at the first round, 110 after the last (checked)" in report
    assert report.splitlines()[0].startswith("machine: ")
    assert report.splitlines()[1].startswith("before the runs, reference: 2M Python additions")
    assert report.splitlines()[2].startswith("after the runs, reference: 2M Python additions")
    ours = [row for row in rows if row[1] != KNOWLEDGE_CORE]
    assert all(row[9] == "met" or row[9].startswith("MISSED: ") for row in ours)


def _run(path: str, rate: float) -> Run:
    return Run(path, Mixed(Result(Summary.of([0.01, 0.02]), rate), 0.3), 30, 0.2)


def test_each_rate_is_compared_with_knowledge_core_in_the_same_run() -> None:
    runs = [
        [_run(RAW, 1_200.0), _run(KNOWLEDGE_CORE, 10.0)],
        [_run(RAW, 600.0), _run(KNOWLEDGE_CORE, 30.0)],
    ]
    rows = cells(render(runs, [], rounds=30))
    assert [(r[0], r[1], r[7]) for r in rows] == [
        ("1", RAW, "120.0×"),
        ("1", KNOWLEDGE_CORE, "1.0×"),
        ("2", RAW, "20.0×"),
        ("2", KNOWLEDGE_CORE, "1.0×"),
    ]
    assert rows[0][9] == "met"
    assert (
        rows[2][9]
        == "MISSED: 600 of 982 rounds/s (10× oro-server's 98.2), 20.0× of 30× KnowledgeCore"
    )
    assert rows[1][9] == "—"  # KnowledgeCore has no target


def test_without_knowledge_core_the_status_says_it_was_not_measured() -> None:
    why = f"{KNOWLEDGE_CORE}: KnowledgeCore is not installed (the bench extra, Python <= 3.11)"
    report = render([[_run(RAW, 2_000.0)]], [why], rounds=30)
    assert f"left out: {why}" in report
    ((row,),) = [cells(report)]
    assert row[7] == "—"
    assert row[9] == "MISSED: KnowledgeCore not measured"


def test_the_oro_server_bar_is_ten_times_its_better_quoted_run() -> None:
    assert status(982.0, 1.0) == "met"
    assert status(981.0, 1.0) == "MISSED: 981 of 982 rounds/s (10× oro-server's 98.2)"
    assert status(982.0, 32.8) == "MISSED: 29.9× of 30× KnowledgeCore"


@pytest.mark.parametrize("text", ["", "a", "0,x", "99"])
def test_server_cpus_must_be_this_machines(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError):
        cpu_set(text)


def test_server_cpus_read_as_a_set() -> None:
    assert cpu_set("0") == frozenset({0})
