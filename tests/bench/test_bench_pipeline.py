"""The pipeline benchmark in its smallest configuration (the paper's size, a few frames): a real
server on loopback takes the frames over its websocket, the subscribers get their events, and
the table has every row and column (timings unchecked)."""

from __future__ import annotations

import os
import random
from dataclasses import replace
from pathlib import Path

import pytest

from bench import pipeline, process_cpu
from bench._table import Summary
from bench.geometry import MAIN, make_frames, make_scene

#: the CPUs this process may run on (the clients' process is placed on the last of them)
CPUS = frozenset(os.sched_getaffinity(0))
SMALLEST = pipeline.Config.quick_config(
    frames=6, warmup=2, rows=pipeline.ROWS[:1], clients_cpus=frozenset({max(CPUS)})
)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def test_the_smallest_run_prints_every_row_and_column_with_events_for_the_frames() -> None:
    results = pipeline.run(SMALLEST, lambda message: None)
    report = pipeline.render(results, SMALLEST, elapsed=1.0, pinned="not pinned")
    lines = report.splitlines()
    assert lines[0].startswith("oro-shoes pipeline benchmark (quick run")
    assert lines[1].startswith("machine: ") and lines[2].startswith("reference: ")
    header = next(line for line in lines if line.startswith("| row "))
    assert _cells(header) == list(pipeline.COLUMNS)
    rows = [_cells(line) for line in lines if line.startswith("| ") and line != header]
    assert [r[0] for r in rows] == [row.name for row in SMALLEST.rows]
    assert all(len(r) == len(pipeline.COLUMNS) and all(r) for r in rows)
    (result,) = results
    assert isinstance(result, pipeline.Result)
    assert result.frames == SMALLEST.frames
    # every frame that gave a model a fact brought that model's subscriber its event
    assert result.events and result.events_missing == 0
    assert result.changes > 0 and result.server_cpu_per_frame > 0
    assert rows[0][-2] == "e2e p99 ≤ 8 ms" and rows[0][-1] in {"ok", "MISSED: e2e"}
    # every frame is answered: applied, or coalesced into a newer one
    assert 0 <= result.coalesced < result.frames and not result.subscribers_closed
    # the clients' process ran where it was placed; the server's CPU is told per thread
    assert result.clients_cpus == {max(CPUS)}
    assert {"oro-geometry", "oro-bench-server"} <= result.threads_per_frame.keys()
    assert result.server_cpu > 0 and result.server_wall > 0
    threads = next(line for line in lines if line.startswith("server threads, "))
    assert threads.startswith("server threads, the paper's size, durable: CPU / wall ")
    assert "oro-geometry " in threads


def _row_cells(report: str, name: str) -> list[str]:
    return next(_cells(line) for line in report.splitlines() if line.startswith(f"| {name} "))


def test_a_row_whose_run_failed_or_whose_subscriber_closed_is_reported_not_raised() -> None:
    paper, target = pipeline.ROWS[0], pipeline.ROWS[1]
    summary = Summary.of([0.001, 0.002])
    closed = pipeline.Result(
        row=paper,
        frames=2,
        geometry=summary,
        end_to_end=summary,
        kb=summary,
        kb_share=0.5,
        events=[0.001],
        events_missing=1,
        queued=1,
        coalesced=1,
        server_cpu_per_frame=0.002,
        changes=3.0,
        models=3,
        subscribers_closed={"BOB": "connection_closed: keepalive ping timeout"},
    )
    failed = pipeline.Failed(target, "ConnectionClosedError: keepalive ping timeout")
    report = pipeline.render([closed, failed], SMALLEST, elapsed=1.0, pinned="not pinned")
    closed_cells = _row_cells(report, paper.name)
    assert closed_cells[9] == "1 / 1 of 2"
    assert closed_cells[-1] == (
        "ok; subscriber closed (1 of 3; BOB: connection_closed: keepalive ping timeout)"
    )
    failed_cells = _row_cells(report, target.name)
    assert len(failed_cells) == len(pipeline.COLUMNS)
    assert failed_cells[-1] == "FAILED: ConnectionClosedError: keepalive ping timeout"
    assert failed_cells[5:11] == ["—"] * 6


def test_the_bench_scene_written_as_a_scenario_loads_as_the_same_scene(tmp_path: Path) -> None:
    rng = random.Random(1)
    bench = make_scene(MAIN, tmp_path, rng)
    first = make_frames(bench, MAIN, 1, rng)[0]
    scenario = pipeline.scenario_of(bench, first, tmp_path)  # raises when it differs
    assert scenario.scene == bench.scene
    assert len(scenario.scene.entities) == MAIN.objects + MAIN.furniture


def test_rows_chooses_the_rows_by_number_and_refuses_one_that_is_not_there(
    capsys: pytest.CaptureFixture[str],
) -> None:
    cfg = pipeline.parse_args(["--quick", "--rows", "1,3"])

    assert cfg.quick
    assert cfg.rows == (pipeline.ROWS[0], pipeline.ROWS[2])
    assert pipeline.parse_args([]).rows == pipeline.ROWS
    with pytest.raises(SystemExit):
        pipeline.parse_args(["--rows", "9"])
    assert f"no row 9 (rows 1-{len(pipeline.ROWS)})" in capsys.readouterr().err


def test_cpu_options_take_lists_and_ranges_and_refuse_a_cpu_the_machine_lacks(
    capsys: pytest.CaptureFixture[str],
) -> None:
    count = os.cpu_count() or 1
    cfg = pipeline.parse_args(["--server-cpus", f"0-{count - 1}", "--clients-cpus", "0"])

    assert cfg.server_cpus == frozenset(range(count)) and cfg.clients_cpus == frozenset({0})
    default = pipeline.parse_args([])
    assert default.server_cpus is None and default.clients_cpus is None
    with pytest.raises(SystemExit):
        pipeline.parse_args(["--server-cpus", str(count)])
    assert f"'{count}': no CPU {count} here (CPUs 0-{count - 1})" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        pipeline.parse_args(["--clients-cpus", "one"])
    assert "'one': CPU numbers, comma-separated" in capsys.readouterr().err


def test_placement_puts_this_process_on_the_server_cpus_for_the_block_and_says_so() -> None:
    before = os.sched_getaffinity(0)
    server = frozenset({max(CPUS)})
    cfg = replace(SMALLEST, server_cpus=server, clients_cpus=None)

    with pipeline.placement(cfg) as placed:
        assert os.sched_getaffinity(0) == server
        assert placed == f"server process on CPU {max(CPUS)}, clients process on CPU {max(CPUS)}"
    assert os.sched_getaffinity(0) == before
    with pipeline.placement(replace(cfg, server_cpus=None)) as placed:
        assert len(os.sched_getaffinity(0)) == 1
        assert placed.startswith("server process pinned to core ")
        assert placed.endswith(", clients process on the same")
    assert os.sched_getaffinity(0) == before


def test_thread_cpu_between_sums_a_pool_s_threads_and_counts_a_new_thread_from_zero() -> None:
    before = {1: ("oro-query_0", 1.0), 2: ("oro-geometry_0", 2.0)}
    after = {1: ("oro-query_0", 1.5), 2: ("oro-geometry_0", 2.25), 3: ("oro-query_1", 0.75)}

    assert process_cpu.thread_cpu_between(before, after) == {
        "oro-query": 1.25,
        "oro-geometry": 0.25,
    }
