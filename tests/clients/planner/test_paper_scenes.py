"""The paper's plans (Fig. 4(a), 4(b), 6(a)) from the beliefs the embedded geometry worker
builds on the paper's scenarios, and the task read from the robot's model."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.beliefs import BeliefSnapshot, Knowledge, read_beliefs
from clients.planner import CleanTheTable, SharedPlan, plan, read_task
from geometry.scenario.loader import SCENARIOS_DIR
from tests.api.conftest import AppTransport

AGENTS = ("ROBOT", "PATRICK")


@dataclass(frozen=True)
class Scene:
    beliefs: BeliefSnapshot
    task: CleanTheTable


def scene(scenario: str, until: str | None = None) -> Iterator[Scene]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / f"{scenario}.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
    ):
        if until is not None:
            http.post("/geometry/replay", json={"until": until}).raise_for_status()
        yield Scene(read_beliefs(kb), read_task(kb, AGENTS))


@pytest.fixture(scope="module")
def fig1c() -> Iterator[Scene]:
    yield from scene("paper-fig1", until="c_patrick_back")


@pytest.fixture(scope="module")
def fig2c() -> Iterator[Scene]:
    yield from scene("paper-fig2")


@pytest.fixture(scope="module")
def fig5a() -> Iterator[Scene]:
    yield from scene("paper-fig5", until="c_patrick_back")


def actions(shared: SharedPlan) -> list[str]:
    return [str(action) for action in shared.actions]


def link_names(shared: SharedPlan) -> list[tuple[str, str]]:
    return [
        (str(shared.steps[a].action), str(shared.steps[b].action)) for a, b in shared.causal_links
    ]


def test_the_task_is_read_from_the_robot_s_model(fig1c: Scene) -> None:
    assert fig1c.task == CleanTheTable(
        agents=AGENTS, table="TABLE", container="PINK_TRASHBIN", objects=("B_BOX", "W_BOX")
    )


def test_fig4a_patrick_takes_the_black_box_then_is_contradicted_about_the_white_one(
    fig1c: Scene,
) -> None:
    assert fig1c.beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.DISTINCT

    shared = plan(fig1c.beliefs, fig1c.task)

    assert actions(shared) == [
        "pick(PATRICK, B_BOX)",
        "throw(PATRICK, B_BOX, PINK_TRASHBIN)",
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert link_names(shared) == [("contradict(ROBOT, PATRICK, W_BOX)", "go_to(PATRICK, W_BOX)")]


def test_fig4b_the_robot_first_informs_patrick_where_the_black_box_is(fig2c: Scene) -> None:
    assert fig2c.beliefs.knowledge("PATRICK", "B_BOX") is Knowledge.UNKNOWN

    shared = plan(fig2c.beliefs, fig2c.task)

    assert actions(shared) == [
        "inform(ROBOT, PATRICK, B_BOX)",
        "go_to(PATRICK, B_BOX)",
        "pick(PATRICK, B_BOX)",
        "throw(PATRICK, B_BOX, PINK_TRASHBIN)",
        "go_to(PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert link_names(shared) == [("inform(ROBOT, PATRICK, B_BOX)", "go_to(PATRICK, B_BOX)")]


def test_fig6a_the_communication_comes_just_before_patrick_s_first_white_box_action(
    fig5a: Scene,
) -> None:
    shared = plan(fig5a.beliefs, fig5a.task)

    steps = actions(shared)
    first_white = next(i for i, s in enumerate(steps) if s.startswith("go_to(PATRICK, W_BOX"))
    assert steps[:first_white] == [
        "pick(PATRICK, B_BOX)",
        "throw(PATRICK, B_BOX, PINK_TRASHBIN)",
        "contradict(ROBOT, PATRICK, W_BOX)",
    ]
    assert [str(s.action) for s in shared.streams["ROBOT"]] == ["contradict(ROBOT, PATRICK, W_BOX)"]
    assert shared.steps[first_white].after == (first_white - 1,)
