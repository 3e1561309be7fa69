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
from clients.planner import ActionKind, CleanTheTable, SharedPlan, plan, read_task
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


def streams(shared: SharedPlan) -> dict[str, list[str]]:
    return {agent: [str(s.action) for s in steps] for agent, steps in shared.streams.items()}


def test_fig4a_the_contradiction_first_then_patrick_takes_the_white_box_the_robot_the_black(
    fig1c: Scene,
) -> None:
    assert fig1c.beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.DISTINCT
    assert fig1c.beliefs.reaches("ROBOT", "B_BOX")
    assert not fig1c.beliefs.reaches("ROBOT", "W_BOX")

    shared = plan(fig1c.beliefs, fig1c.task)

    assert actions(shared) == [
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(ROBOT, B_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(ROBOT, B_BOX, PINK_TRASHBIN)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert streams(shared) == {
        "ROBOT": [
            "contradict(ROBOT, PATRICK, W_BOX)",
            "pick(ROBOT, B_BOX)",
            "throw(ROBOT, B_BOX, PINK_TRASHBIN)",
        ],
        "PATRICK": [
            "go_to(PATRICK, W_BOX)",
            "pick(PATRICK, W_BOX)",
            "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
        ],
    }
    assert link_names(shared) == [("contradict(ROBOT, PATRICK, W_BOX)", "go_to(PATRICK, W_BOX)")]
    # the two streams run side by side: the robot's pick while Patrick walks
    assert [(s.start, s.end) for s in shared.steps[:3]] == [(0, 1), (1, 4), (1, 4)]
    assert shared.makespan == 8


def test_fig4b_the_inform_first_then_patrick_picks_the_black_box(fig2c: Scene) -> None:
    assert fig2c.beliefs.knowledge("PATRICK", "B_BOX") is Knowledge.UNKNOWN
    # the black box is behind the trashbin, hidden from him but within his reach
    assert fig2c.beliefs.reaches("PATRICK", "B_BOX")
    assert not fig2c.beliefs.reaches("ROBOT", "B_BOX")

    shared = plan(fig2c.beliefs, fig2c.task)

    # the paper's Fig. 4(b): the inform, then Patrick picks the black box (no walk between)
    assert [(s.agent, str(s.action), s.after, s.start, s.end) for s in shared.steps] == [
        ("ROBOT", "inform(ROBOT, PATRICK, B_BOX)", (), 0, 1),
        ("PATRICK", "pick(PATRICK, B_BOX)", (0,), 1, 3),
        ("ROBOT", "pick(ROBOT, W_BOX)", (), 1, 4),
        ("PATRICK", "throw(PATRICK, B_BOX, PINK_TRASHBIN)", (), 3, 5),
        ("ROBOT", "throw(ROBOT, W_BOX, PINK_TRASHBIN)", (), 4, 7),
    ]
    assert streams(shared) == {
        "ROBOT": [
            "inform(ROBOT, PATRICK, B_BOX)",
            "pick(ROBOT, W_BOX)",
            "throw(ROBOT, W_BOX, PINK_TRASHBIN)",
        ],
        "PATRICK": ["pick(PATRICK, B_BOX)", "throw(PATRICK, B_BOX, PINK_TRASHBIN)"],
    }
    assert link_names(shared) == [("inform(ROBOT, PATRICK, B_BOX)", "pick(PATRICK, B_BOX)")]
    assert not any(a.kind is ActionKind.GO_TO for a in shared.actions)


def test_fig6a_the_communication_comes_just_before_patrick_s_first_white_box_action(
    fig5a: Scene,
) -> None:
    assert fig5a.beliefs.knowledge("PATRICK", "W_BOX") is Knowledge.DISTINCT
    assert fig5a.beliefs.reaches("PATRICK", "B_BOX")

    shared = plan(fig5a.beliefs, fig5a.task)

    assert actions(shared) == [
        "pick(PATRICK, B_BOX)",
        "throw(PATRICK, B_BOX, PINK_TRASHBIN)",
        "contradict(ROBOT, PATRICK, W_BOX)",
        "go_to(PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        "throw(PATRICK, W_BOX, PINK_TRASHBIN)",
    ]
    assert streams(shared)["ROBOT"] == ["contradict(ROBOT, PATRICK, W_BOX)"]
    # said when Patrick is done with the black box, and his walk waits for it
    assert link_names(shared) == [
        ("throw(PATRICK, B_BOX, PINK_TRASHBIN)", "contradict(ROBOT, PATRICK, W_BOX)"),
        ("contradict(ROBOT, PATRICK, W_BOX)", "go_to(PATRICK, W_BOX)"),
    ]
    assert (shared.steps[2].start, shared.steps[2].end) == (4, 5)
