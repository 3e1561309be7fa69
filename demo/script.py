"""A demo script: which scenario, how much of its story comes first, what is asked, the task,
and the scenario's scripted moments during the plan's execution.

::

    scenario: paper-fig5              # a shipped scenario's name, or a file (relative to this one)
    story_until: c_patrick_back       # the story's steps replayed (and shown) before the robot acts
    questions:                        # asked once the story is there, in order
      - {speaker: PATRICK, text: "Where is the box?"}
    figure: "Fig. 6(a)"               # the paper's figure the plan reproduces, printed beside it
    task:
      goal: clean_the_table
      agents: [ROBOT, PATRICK]
    moments:                          # scenario steps played during execution
      - after: "throw(PATRICK, B_BOX, PINK_TRASHBIN)"
        play: d_patrick_sees_w_box

Every key but ``scenario`` and ``task`` may be left out (the whole story, no question, no
moment). A malformed script raises :class:`DemoScriptError` naming the file and the field.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from geometry.scenario.loader import shipped_scenario

__all__ = [
    "SCRIPTS_DIR",
    "DemoScript",
    "DemoScriptError",
    "Moment",
    "Question",
    "demo_script",
    "load_script",
    "shipped_scripts",
]

#: the shipped scripts, one per paper scenario (``paper-fig1.yaml``...)
SCRIPTS_DIR = Path(__file__).parent / "scripts"

_GOALS = ("clean_the_table",)


class DemoScriptError(ValueError):
    """A demo script that cannot be run: the message names the file and the field."""

    def __init__(self, message: str, *, file: str, field: str) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.field = field


@dataclass(frozen=True, slots=True)
class Question:
    speaker: str
    text: str


@dataclass(frozen=True, slots=True)
class Moment:
    """A scenario step played right after the plan step whose action reads ``after``."""

    after: str
    play: str


@dataclass(frozen=True, slots=True)
class DemoScript:
    path: Path
    #: the scenario file
    scenario: Path
    #: the last story step replayed before the robot acts (``None``: the whole story)
    story_until: str | None
    questions: tuple[Question, ...]
    goal: str
    #: the agents that share the task (the robot among them)
    agents: tuple[str, ...]
    moments: tuple[Moment, ...]
    #: the paper's figure the plan reproduces (``None``: none)
    figure: str | None = None

    @property
    def name(self) -> str:
        return self.path.stem


class _Fields:
    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, field: str, reason: str) -> DemoScriptError:
        return DemoScriptError(f"{self.path}: {field}: {reason}", file=str(self.path), field=field)

    def mapping(
        self, value: Any, field: str, required: Sequence[str], optional: Sequence[str] = ()
    ) -> Mapping[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(field or "(top)", "expected a mapping")
        for key in value:
            if key not in (*required, *optional):
                expected = ", ".join((*required, *optional))
                raise self.fail(
                    f"{field}.{key}".strip("."), f"unknown field (expected: {expected})"
                )
        for key in required:
            if key not in value:
                raise self.fail(f"{field}.{key}".strip("."), "missing")
        return value

    def text(self, value: Any, field: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(field, "expected a text")
        return value

    def texts(self, value: Any, field: str) -> tuple[str, ...]:
        if not isinstance(value, list) or not value:
            raise self.fail(field, "expected a list of names")
        return tuple(self.text(v, f"{field}[{i}]") for i, v in enumerate(value))

    def items(self, value: Any, field: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(field, "expected a list")
        return value


def _scenario_path(value: str, script: Path) -> Path:
    shipped = shipped_scenario(value)
    return shipped if shipped is not None else (script.parent / value).resolve()


def load_script(path: str | Path) -> DemoScript:
    """Read and check a demo script (the scenario file must exist; its steps are checked when
    the demo loads it)."""
    path = Path(path)
    f = _Fields(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise f.fail("(file)", f"cannot read it: {error.strerror or error}") from None
    except yaml.YAMLError as error:
        raise f.fail("(file)", f"not valid YAML: {error}") from None
    top = f.mapping(
        data, "", ("scenario", "task"), ("story_until", "questions", "moments", "figure")
    )
    scenario = _scenario_path(f.text(top["scenario"], "scenario"), path)
    if not scenario.is_file():
        raise f.fail("scenario", f"no such scenario: {top['scenario']!r}")
    until = None if top.get("story_until") is None else f.text(top["story_until"], "story_until")
    task = f.mapping(top["task"], "task", ("goal", "agents"))
    goal = f.text(task["goal"], "task.goal")
    if goal not in _GOALS:
        raise f.fail("task.goal", f"unknown goal {goal!r} (known: {', '.join(_GOALS)})")
    questions = []
    for i, item in enumerate(f.items(top.get("questions", []), "questions")):
        q = f.mapping(item, f"questions[{i}]", ("speaker", "text"))
        questions.append(
            Question(
                f.text(q["speaker"], f"questions[{i}].speaker"),
                f.text(q["text"], f"questions[{i}].text"),
            )
        )
    moments = []
    for i, item in enumerate(f.items(top.get("moments", []), "moments")):
        m = f.mapping(item, f"moments[{i}]", ("after", "play"))
        moments.append(
            Moment(
                f.text(m["after"], f"moments[{i}].after"), f.text(m["play"], f"moments[{i}].play")
            )
        )
    return DemoScript(
        path=path,
        scenario=scenario,
        story_until=until,
        questions=tuple(questions),
        goal=goal,
        agents=f.texts(task["agents"], "task.agents"),
        moments=tuple(moments),
        figure=None if top.get("figure") is None else f.text(top["figure"], "figure"),
    )


def shipped_scripts() -> tuple[str, ...]:
    """The names of the shipped scripts (``paper-fig1``...)."""
    return tuple(sorted(p.stem for p in SCRIPTS_DIR.glob("*.yaml")))


def demo_script(name_or_path: str) -> DemoScript:
    """A shipped script by its name (``paper-fig1``, or ``fig1``), or a script file."""
    for candidate in (name_or_path, f"paper-{name_or_path}"):
        shipped = SCRIPTS_DIR / f"{candidate}.yaml"
        if shipped.is_file():
            return load_script(shipped)
    path = Path(name_or_path)
    if not path.is_file():
        known = ", ".join(shipped_scripts())
        raise DemoScriptError(
            f"{name_or_path}: no such demo script (shipped: {known})",
            file=name_or_path,
            field="(file)",
        )
    return load_script(path)
