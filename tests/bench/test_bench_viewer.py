"""The viewer benchmark's generated scene loads as a scenario, with what its rows name."""

from __future__ import annotations

from pathlib import Path

from bench.viewer import big_scene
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
