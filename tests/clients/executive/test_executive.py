"""The executive over the real app in-process (the embedded geometry worker on the paper's
scenes simulates the actions): it executes, skips a communication whose effect holds, adds one a
diverged belief needs, and stops at a refused action."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.beliefs import Knowledge, read_beliefs
from clients.errors import ActionRefused
from clients.executive import Executive, StepOutcome, StepStatus
from clients.planner import Action, ActionKind, PlanStep, SharedPlan, plan, read_task
from clients.worker import WorkerClient
from geometry.scenario.loader import SCENARIOS_DIR
from tests.api.conftest import AppTransport

PATRICK = "PATRICK"
ROBOT = "ROBOT"
TRASH = "PINK_TRASHBIN"


class Scene:
    def __init__(self, http: TestClient) -> None:
        self.http = http
        self.kb = KnowledgeClient(transport=AppTransport(http))
        self.worker = WorkerClient("http://testserver/geometry", transport=AppTransport(http))

    def holds(self, model: str, statement: str) -> bool:
        return self.kb.model(model).check([statement])

    def plan(self) -> SharedPlan:
        task = read_task(self.kb, [ROBOT, PATRICK])
        return plan(read_beliefs(self.kb, humans=[PATRICK]), task)


def scene(name: str, until: str | None = None, beliefs: bool = True) -> Iterator[Scene]:
    settings = ServerSettings(
        memory=True, scenario=SCENARIOS_DIR / f"{name}.yaml", geometry_beliefs=beliefs
    )
    with TestClient(create_app(settings)) as http:
        s = Scene(http)
        if until is not None:
            s.worker.replay(until=until)
        yield s
        s.kb.close()


@pytest.fixture
def fig1() -> Iterator[Scene]:
    yield from scene("paper-fig1", "c_patrick_back")


@pytest.fixture
def fig5() -> Iterator[Scene]:
    yield from scene("paper-fig5", "c_patrick_back")


def statuses(outcomes: tuple[StepOutcome, ...]) -> list[tuple[str, StepStatus]]:
    return [(str(o.action), o.status) for o in outcomes]


def test_the_contradiction_is_said_and_patrick_s_model_changes(fig1: Scene) -> None:
    assert fig1.holds(PATRICK, "W_BOX isNextTo GREY_BOX")
    report = Executive(fig1.kb, fig1.worker).run(fig1.plan())
    assert report.succeeded
    assert statuses(report.outcomes) == [
        ("pick(PATRICK, B_BOX)", StepStatus.EXECUTED),
        ("throw(PATRICK, B_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
        ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("pick(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("throw(PATRICK, W_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
    ]
    for model in ("myself", PATRICK):
        assert fig1.holds(model, f"W_BOX isIn {TRASH}")
        assert fig1.holds(model, f"B_BOX isIn {TRASH}")


def test_a_communication_whose_effect_holds_is_skipped(fig5: Scene) -> None:
    """Fig. 6(b): after his first action Patrick sees the white box (the scenario's step e)."""
    played: list[str] = []

    def after_step(step: PlanStep, outcome: StepOutcome) -> None:
        if str(step.action) == f"throw(PATRICK, B_BOX, {TRASH})":
            fig5.worker.play("e_patrick_looks_at_w_box")
            played.append(str(step.action))

    report = Executive(fig5.kb, fig5.worker, after_step=after_step).run(fig5.plan())
    assert played
    skipped = report.with_status(StepStatus.SKIPPED)
    assert [str(o.action) for o in skipped] == ["contradict(ROBOT, PATRICK, W_BOX)"]
    assert "already holds" in skipped[0].reason
    assert report.succeeded
    assert fig5.holds(PATRICK, f"W_BOX isIn {TRASH}")


def test_a_belief_the_plan_did_not_foresee_gets_its_communication(fig1: Scene) -> None:
    # a plan made as if Patrick knew where the white box is (no contradiction in it)
    steps = (
        PlanStep(0, Action(ActionKind.GO_TO, PATRICK, "W_BOX")),
        PlanStep(1, Action(ActionKind.PICK, PATRICK, "W_BOX")),
        PlanStep(2, Action(ActionKind.THROW, PATRICK, "W_BOX", TRASH)),
    )
    seen: list[StepOutcome] = []
    report = Executive(fig1.kb, fig1.worker, on_outcome=seen.append).run(SharedPlan(steps, 4.0))
    assert statuses(report.outcomes) == [
        ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.ADDED),
        ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("pick(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("throw(PATRICK, W_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
    ]
    assert report.outcomes[0].index is None
    assert seen == list(report.outcomes)
    assert report.succeeded


def test_without_belief_management_patrick_reaches_behind_the_grey_box() -> None:
    for s in scene("paper-fig1", "c_patrick_back", beliefs=False):
        # Algorithm 1: his model is the robot's, the plan has no communication
        assert read_beliefs(s.kb, humans=[PATRICK]).knowledge(PATRICK, "W_BOX") is (
            Knowledge.SHARED
        )
        shared = s.plan()
        assert not any(step.action.is_communication for step in shared.steps)
        report = Executive(s.kb, s.worker).run(shared)
        assert not report.succeeded
        failed = report.with_status(StepStatus.FAILED)
        assert [str(o.action) for o in failed] == ["pick(PATRICK, W_BOX)"]
        assert "GREY_BOX" in failed[0].reason
        assert [str(o.action) for o in report.with_status(StepStatus.NOT_REACHED)] == [
            "throw(PATRICK, W_BOX, PINK_TRASHBIN)"
        ]


class RefusingBody:
    """An effector that refuses every physical action (a robot controller that fails)."""

    def __init__(self) -> None:
        self.told: list[tuple[str, str]] = []

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object:
        raise ActionRefused("invalid_action", f"{agent} cannot {kind} {obj}", {}, 400)

    def tell(self, agent: str, obj: str, /) -> object:
        self.told.append((agent, obj))
        return None


def test_a_refused_action_stops_the_run_and_no_step_after_it_is_tried(fig1: Scene) -> None:
    body = RefusingBody()
    report = Executive(fig1.kb, body).run(fig1.plan())
    assert statuses(report.outcomes)[0] == ("pick(PATRICK, B_BOX)", StepStatus.FAILED)
    assert report.outcomes[0].reason == "PATRICK cannot pick B_BOX"
    assert {o.status for o in report.outcomes[1:]} == {StepStatus.NOT_REACHED}
    assert body.told == []
    assert "[failed]" in report.render()
