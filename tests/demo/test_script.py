"""Demo scripts: the shipped ones load; a malformed one is refused naming the file and field."""

from __future__ import annotations

from pathlib import Path

import pytest

from demo.run import run_demo
from demo.script import (
    SCRIPTS_DIR,
    DemoScriptError,
    Moment,
    demo_script,
    load_script,
    shipped_scripts,
)
from geometry.scenario.loader import SCENARIOS_DIR, load_scenario


def test_every_paper_scenario_has_a_script_and_so_has_the_moved_box() -> None:
    assert shipped_scripts() == ("moved-box", "paper-fig1", "paper-fig2", "paper-fig5")


SCENARIO_OF = {
    "paper-fig1": "paper-fig1",
    "paper-fig2": "paper-fig2",
    "paper-fig5": "paper-fig5",
    "moved-box": "moved-during-execution",
}


@pytest.mark.parametrize("name", sorted(SCENARIO_OF))
def test_a_shipped_script_names_its_scenario_s_steps(name: str) -> None:
    script = demo_script(name)
    assert script.scenario == SCENARIOS_DIR / f"{SCENARIO_OF[name]}.yaml"
    steps = {step.name for step in load_scenario(script.scenario).steps}
    assert script.story_until is None or script.story_until in steps
    assert all(moment.play in steps for moment in script.moments)
    assert script.goal == "clean_the_table"
    assert script.agents == ("ROBOT", "PATRICK")
    assert script.figure is not None and script.figure.startswith("Fig. ")


def test_a_script_by_its_short_name() -> None:
    script = demo_script("fig5")
    assert script.moments == (
        Moment("throw(PATRICK, B_BOX, PINK_TRASHBIN)", "d_patrick_sees_w_box"),
    )
    assert script.figure == "Fig. 6(a); executed as Fig. 6(b)"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "script.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("task: {goal: clean_the_table, agents: [ROBOT]}\n", "scenario"),
        ("scenario: paper-fig1\n", "task"),
        ("scenario: nowhere\ntask: {goal: clean_the_table, agents: [ROBOT]}\n", "scenario"),
        ("scenario: paper-fig1\ntask: {goal: dance, agents: [ROBOT]}\n", "task.goal"),
        ("scenario: paper-fig1\ntask: {goal: clean_the_table, agents: []}\n", "task.agents"),
        ("scenario: paper-fig1\ntask: {goal: clean_the_table, agents: [ROBOT], x: 1}\n", "task.x"),
        (
            "scenario: paper-fig1\ntask: {goal: clean_the_table, agents: [ROBOT]}\n"
            "questions: [{speaker: PATRICK}]\n",
            "questions[0].text",
        ),
        (
            "scenario: paper-fig1\ntask: {goal: clean_the_table, agents: [ROBOT]}\n"
            "moments: [{after: 'pick(PATRICK, W_BOX)', play: 3}]\n",
            "moments[0].play",
        ),
        (
            "scenario: paper-fig1\ntask: {goal: clean_the_table, agents: [ROBOT]}\nfigure: 4\n",
            "figure",
        ),
        ("scenario: [unclosed\n", "(file)"),
        ("- just\n- a list\n", "(top)"),
    ],
)
def test_a_malformed_script_is_refused_naming_the_field(
    tmp_path: Path, text: str, field: str
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(DemoScriptError) as caught:
        load_script(path)
    assert caught.value.field == field
    assert caught.value.file == str(path)
    assert str(path) in caught.value.message


def test_an_unknown_script_lists_the_shipped_ones() -> None:
    with pytest.raises(DemoScriptError, match="moved-box, paper-fig1, paper-fig2, paper-fig5"):
        demo_script("fig9")


def test_a_script_file_next_to_its_scenario(tmp_path: Path) -> None:
    scenario = tmp_path / "scene.yaml"
    scenario.write_text((SCENARIOS_DIR / "paper-fig2.yaml").read_text(encoding="utf-8"))
    path = write(tmp_path, "scenario: scene.yaml\ntask: {goal: clean_the_table, agents: [ROBOT]}\n")
    script = demo_script(str(path))
    assert script.scenario == scenario.resolve()
    assert script.story_until is None and script.questions == () and script.moments == ()
    assert script.figure is None
    assert SCRIPTS_DIR.is_dir()


def test_a_script_whose_steps_its_scenario_lacks_is_refused_before_anything_starts(
    tmp_path: Path,
) -> None:
    lines: list[str] = []
    task = "task: {goal: clean_the_table, agents: [ROBOT, PATRICK]}\n"
    for extra, field in [
        ("story_until: z_never\n", "story_until"),
        ("moments: [{after: 'pick(PATRICK, B_BOX)', play: z_never}]\n", "moments[0].play"),
    ]:
        script = load_script(write(tmp_path, "scenario: paper-fig1\n" + task + extra))
        with pytest.raises(DemoScriptError, match="z_never") as caught:
            run_demo(script, out=lines.append)
        assert caught.value.field == field
        assert "a_all_present" in caught.value.message  # the steps it has
    assert lines == []  # refused before the demo printed (or started) anything


def test_a_malformed_scenario_is_a_script_error_naming_the_scenario(tmp_path: Path) -> None:
    (tmp_path / "scene.yaml").write_text("entities: [}\n", encoding="utf-8")
    path = write(tmp_path, "scenario: scene.yaml\ntask: {goal: clean_the_table, agents: [ROBOT]}\n")
    with pytest.raises(DemoScriptError, match=r"scene\.yaml") as caught:
        run_demo(load_script(path), out=print)
    assert caught.value.field == "scenario"
