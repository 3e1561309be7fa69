"""The viewer benchmark's generated scene loads as a scenario, with what its rows name."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bench.viewer import big_scene, parse_args
from geometry.scenario.loader import load_scenario


def test_the_big_scene_has_200_movable_objects_and_10_agents(tmp_path: Path) -> None:
    path = tmp_path / "bench-viewer.yaml"
    path.write_text(big_scene(200, 9))

    scenario = load_scenario(path)

    movable = [e for e in scenario.scene.entities.values() if e.movable]
    assert len(movable) == 200
    assert len(scenario.scene.agents) == 10
    assert scenario.scene.robot == "ROBOT"
    assert "PATRICK" in scenario.scene.agents


def test_another_page_to_measure_against_must_be_a_page(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr("sys.argv", ["bench.viewer", "--against", str(tmp_path)])

    with pytest.raises(SystemExit, match=f"--against {tmp_path}: no index.html there"):
        parse_args()


def test_the_core_apart_must_be_one_of_the_machine_s(monkeypatch: pytest.MonkeyPatch) -> None:
    cores = os.cpu_count() or 1
    monkeypatch.setattr("sys.argv", ["bench.viewer", "--server-core", str(cores)])

    with pytest.raises(SystemExit, match=f"--server-core {cores}: this machine has cores 0-"):
        parse_args()
