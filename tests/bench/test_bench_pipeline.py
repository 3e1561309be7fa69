"""The pipeline benchmark in its smallest configuration (the paper's size, a few frames): a real
server on loopback takes the frames over its websocket, the subscribers get their events, and
the table has every row and column (timings unchecked)."""

from __future__ import annotations

import random
from pathlib import Path

from bench import pipeline
from bench.geometry import MAIN, make_frames, make_scene

SMALLEST = pipeline.Config.quick_config(frames=6, warmup=2, rows=pipeline.ROWS[:1])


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
    assert result.frames == SMALLEST.frames
    # every frame that gave a model a fact brought that model's subscriber its event
    assert result.events and result.events_missing == 0
    assert result.changes > 0 and result.server_cpu_per_frame > 0
    assert rows[0][-2] == "e2e p99 ≤ 8 ms" and rows[0][-1] in {"ok", "MISSED: e2e"}


def test_the_bench_scene_written_as_a_scenario_loads_as_the_same_scene(tmp_path: Path) -> None:
    rng = random.Random(1)
    bench = make_scene(MAIN, tmp_path, rng)
    first = make_frames(bench, MAIN, 1, rng)[0]
    scenario = pipeline.scenario_of(bench, first, tmp_path)  # raises when it differs
    assert scenario.scene == bench.scene
    assert len(scenario.scene.entities) == MAIN.objects + MAIN.furniture
