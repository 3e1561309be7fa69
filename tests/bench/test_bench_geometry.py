"""The geometry benchmark runs in its quick configuration and prints its table (timings
unchecked): every row, the machine, the caveat, the targets."""

from __future__ import annotations

import io
import random
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import trimesh

from bench import geometry
from bench._table import Summary
from geometry.types import ContainerState, MeshShape

ROOT = Path(__file__).resolve().parents[2]


def _rows(report: str) -> list[list[str]]:
    """The table's data rows, each as its stripped cells."""
    return [
        [c.strip() for c in line.strip("|").split("|")]
        for line in report.splitlines()
        if line.startswith("| ") and not line.startswith("| row ")
    ]


def test_quick_run_prints_one_table_with_every_row() -> None:
    out = io.StringIO()
    assert geometry.main(["--quick"], out=out) == 0
    report = out.getvalue()
    lines = report.splitlines()
    assert lines[0].startswith("oro-shoes geometry benchmark (quick run")
    assert lines[1].startswith("machine: ") and "embreex" in lines[1]
    assert lines[2].startswith("reference: 2M Python additions ")  # the machine's speed
    assert lines[3].startswith("caveat: ") and "noisy" in lines[3]
    header = next(line for line in lines if line.startswith("| row "))
    for column in ("agents", "objects", "p50", "p99", "mean", "target", "status", "views"):
        assert column in header
    rows = _rows(report)
    assert [(r[0], int(r[1]), int(r[2])) for r in rows] == [
        (c.name, c.agents, c.objects) for c in geometry.CASES
    ]
    targeted = [r for r in rows if r[0] == geometry.MAIN.name]
    assert len(targeted) == 1 and targeted[0][-1] in {"ok", "MISSED"}
    assert "p99 ≤ 33 ms" in targeted[0][-2] and "p50 ≤ 10 ms" in targeted[0][-2]
    plain = [r for r in rows if r[0] != geometry.MAIN.name and "moving" not in r[0]]
    assert all(r[-1] == "—" for r in plain if "nested" not in r[0] and "bin" not in r[0])
    assert all(r[-1] == "—" for r in plain if "nested" in r[0] and r[10] == "1")
    (bins,) = [r for r in rows if "bin" in r[0]]
    assert bins[-2] == "—" and bins[-1].startswith("p50 ") and bins[-1].endswith("× none")
    # the nested rows deeper than 1: their targets against depth 1, their status
    nested = {(r[0], r[10]): (r[-2], r[-1]) for r in rows if "nested" in r[0] and r[10] != "1"}
    assert nested[("nested beliefs, paper's size", "2")][0] == "p50 ≤ 1.2× depth 1"
    assert nested[("nested beliefs, paper's size", "2")][1].split()[0] in {"ok", "MISSED"}
    assert nested[("nested beliefs, paper's size", "3")][1].endswith("× depth 1")
    assert nested[("nested beliefs, paper's size, distinct", "2")][0] == "p99 ≤ 33 ms"
    assert nested[("nested beliefs, 5 x 50", "2")][0] == "p50 ≤ 1.2× depth 1"
    # the rows where few objects move show the same targets, labelled apart from the main row
    moving = [r for r in rows if "moving" in r[0]]
    assert len(moving) == 2 and all("p50 ≤ 10 ms" in r[-2] for r in moving)
    # 10 agents x 200 objects + 20 pieces of furniture, meshes among them
    assert (int(targeted[0][1]), int(targeted[0][2])) == (10, 200)
    assert targeted[0][3].startswith("20 (")


def _row(name: str, depth: int, p50: float, p99: float, distinct: bool = False) -> geometry.Row:
    case = geometry.Case(name, 3, 5, 3, comings_and_goings=distinct, depth=depth)
    return geometry.Row(case, Summary(300, p50, p99, p50), 0, 1, 0.0, 0)


def test_the_nested_targets_compare_depth_two_with_depth_one_of_the_same_row() -> None:
    rows = [
        _row("a", 1, 0.010, 0.020),
        _row("a", 2, 0.0119, 0.020),  # 1.19x: met
        _row("a", 3, 0.015, 0.020),  # deeper: the ratio alone
        _row("b", 1, 0.010, 0.020),
        _row("b", 2, 0.0125, 0.020),  # 1.25x: missed
        _row("c", 2, 0.010, 0.034, distinct=True),  # one distinct belief: p99 over 33 ms
        _row("d", 2, 0.010, 0.030, distinct=True),
    ]
    assert geometry.nested_targets(rows) == {
        1: ("p50 ≤ 1.2× depth 1", "ok (1.19×)"),
        2: ("—", "1.50× depth 1"),
        4: ("p50 ≤ 1.2× depth 1", "MISSED (1.25×)"),
        5: ("p99 ≤ 33 ms", "MISSED"),
        6: ("p99 ≤ 33 ms", "ok"),
    }


def test_a_row_with_a_twin_is_compared_with_it() -> None:
    deeper = _row("a", 2, 0.013, 0.020)
    deeper.twin = Summary(300, 0.010, 0.020, 0.010)  # 1.3x its depth-1 twin
    toggling = _row("bins", 1, 0.011, 0.060)
    toggling = replace(toggling, case=replace(toggling.case, toggles_every=30))
    toggling.twin = Summary(300, 0.010, 0.020, 0.010)
    rows = [_row("a", 1, 0.0125, 0.020), deeper, toggling]
    assert geometry.nested_targets(rows) == {
        1: ("p50 ≤ 1.2× depth 1", "MISSED (1.30×)"),  # the twin's, not the row above's
        2: ("—", "p50 1.10×, p99 3.00× none"),
    }
    assert geometry.twin_of(toggling.case) == replace(toggling.case, toggles_every=None)
    assert geometry.twin_of(deeper.case) == replace(deeper.case, depth=1)
    assert geometry.twin_of(rows[0].case) is None


def test_the_bin_row_closes_and_opens_a_trashbin_every_second(tmp_path: Path) -> None:
    case = next(c for c in geometry.CASES if c.toggles_every)
    bench = geometry.make_scene(case, tmp_path, random.Random(1))
    frames = geometry.make_frames(bench, case, 4 * 30 + 1, random.Random(1))
    toggles = [(k, dict(f.containers)) for k, f in enumerate(frames) if f.containers]
    closed, opened = ContainerState.CLOSED, ContainerState.OPEN
    assert toggles == [
        (30, {"TRASHBIN_0": closed}),
        (60, {"TRASHBIN_0": opened}),
        (90, {"TRASHBIN_1": closed}),
        (120, {"TRASHBIN_1": opened}),
    ]


def test_the_scene_has_meshes_up_to_10k_triangles(tmp_path: Path) -> None:
    bench = geometry.make_scene(geometry.MAIN, tmp_path, random.Random(1))
    furniture = [e for e in bench.scene.entities.values() if not e.movable]
    assert len(furniture) == 20
    assert all(isinstance(e.shape, MeshShape) for e in furniture)
    assert {e.shape.path.suffix for e in furniture if isinstance(e.shape, MeshShape)} == {
        ".stl",
        ".glb",
    }
    assert sum(e.movable for e in bench.scene.entities.values()) == 200
    assert len(bench.scene.agents) == 10
    triangles = {
        e.shape.path.name: len(trimesh.load_mesh(e.shape.path).faces)
        for e in furniture
        if isinstance(e.shape, MeshShape)
    }
    assert 9_000 < max(triangles.values()) <= 10_000  # the plants: the largest meshes meant
    assert bench.furniture_triangles > 4 * 9_000
    frames = geometry.make_frames(bench, geometry.MAIN, 3, random.Random(1))
    # the first frame places everything, the next ones move every object
    assert set(frames[0].objects) == set(bench.scene.entities)
    assert set(frames[1].objects) == set(bench.objects)
    assert set(frames[1].agents) == set(bench.scene.agents)


def test_cli_runs_as_a_module() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "bench.geometry", "--quick"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert len(_rows(done.stdout)) == len(geometry.CASES)
