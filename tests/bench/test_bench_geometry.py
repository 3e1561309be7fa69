"""The geometry benchmark runs in its quick configuration and prints its table (timings
unchecked): every row, the machine, the caveat, the targets."""

from __future__ import annotations

import io
import random
import subprocess
import sys
from pathlib import Path

import trimesh

from bench import geometry
from geometry.types import MeshShape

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
    assert lines[2].startswith("caveat: ") and "noisy" in lines[2]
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
    assert all(r[-1] == "—" for r in rows if r[0] != geometry.MAIN.name and "moving" not in r[0])
    # the rows where few objects move show the same targets, labelled apart from the main row
    moving = [r for r in rows if "moving" in r[0]]
    assert len(moving) == 2 and all("p50 ≤ 10 ms" in r[-2] for r in moving)
    # 10 agents x 200 objects + 20 pieces of furniture, meshes among them
    assert (int(targeted[0][1]), int(targeted[0][2])) == (10, 200)
    assert targeted[0][3].startswith("20 (")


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
