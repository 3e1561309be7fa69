"""The executive over the real app in-process (the embedded geometry worker on the paper's
scenes simulates the actions, the robot's too): it runs the streams side by side, executes,
skips a communication whose effect holds, adds one a diverged belief needs, and replans after a
failed step or when someone moves a box during the execution."""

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


def test_fig4a_runs_both_streams_the_robot_picks_and_throws_the_black_box(fig1: Scene) -> None:
    assert fig1.holds(PATRICK, "W_BOX isNextTo GREY_BOX")
    shared = fig1.plan()
    report = Executive(fig1.kb, fig1.worker).run(shared)
    assert report.succeeded
    assert report.replans == ()
    # the streams interleave by their planned times: the robot picks while Patrick walks
    assert statuses(report.outcomes) == [
        ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("pick(ROBOT, B_BOX)", StepStatus.EXECUTED),
        ("pick(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("throw(ROBOT, B_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
        ("throw(PATRICK, W_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
    ]
    # the robot's own actions went through the simulation, and came back as facts
    for model in ("myself", PATRICK):
        assert fig1.holds(model, f"W_BOX isIn {TRASH}")
        assert fig1.holds(model, f"B_BOX isIn {TRASH}")


def test_a_step_is_never_done_before_the_steps_it_is_linked_to(fig5: Scene) -> None:
    shared = fig5.plan()
    order: list[int] = []

    def after_step(step: PlanStep, outcome: StepOutcome) -> None:
        order.append(step.index)

    Executive(fig5.kb, fig5.worker, after_step=after_step).run(shared)
    assert sorted(order) == list(range(len(shared)))
    for step in shared.steps:
        assert all(order.index(before) < order.index(step.index) for before in step.after)
    # Fig. 6(a)'s contradiction is said after Patrick's throw, not at the start
    said = next(s.index for s in shared.steps if s.action.is_communication)
    assert order.index(said) == 2


def test_a_communication_whose_effect_holds_is_skipped(fig5: Scene) -> None:
    """Fig. 6(b): after his first action Patrick sees the white box (the scenario's step d)."""
    played: list[str] = []

    def after_step(step: PlanStep, outcome: StepOutcome) -> None:
        if str(step.action) == f"throw(PATRICK, B_BOX, {TRASH})":
            fig5.worker.play("d_patrick_sees_w_box")
            played.append(str(step.action))

    report = Executive(fig5.kb, fig5.worker, after_step=after_step).run(fig5.plan())
    assert played
    assert statuses(report.outcomes) == [
        ("pick(PATRICK, B_BOX)", StepStatus.EXECUTED),
        ("throw(PATRICK, B_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
        ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.SKIPPED),
        ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("pick(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("throw(PATRICK, W_BOX, PINK_TRASHBIN)", StepStatus.EXECUTED),
    ]
    assert "already holds" in report.outcomes[2].reason
    assert report.succeeded
    assert fig5.holds(PATRICK, f"W_BOX isIn {TRASH}")


@pytest.fixture
def moving() -> Iterator[Scene]:
    yield from scene("moved-during-execution", "c_patrick_back")


def test_a_box_moved_during_the_execution_brings_a_new_plan_and_says_why(moving: Scene) -> None:
    s = moving
    shared = s.plan()
    assert str(shared.steps[1].action) == "go_to(PATRICK, W_BOX)"

    def after_step(step: PlanStep, outcome: StepOutcome) -> None:
        if str(step.action) == "go_to(PATRICK, W_BOX)":
            s.worker.play("d_bob_moves_w_box")  # Bob puts it behind the grey box

    report = Executive(s.kb, s.worker, after_step=after_step).run(shared)

    (replan,) = report.replans
    assert replan.reason == (
        "W_BOX moved: it was next to PINK_TRASHBIN, on TABLE, it is next to GREY_BOX, on TABLE"
    )
    assert statuses(report.outcomes)[:3] == [
        ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("pick(ROBOT, B_BOX)", StepStatus.REPLANNED),
    ]
    assert [o.status for o in report.outcomes[2:6]] == [StepStatus.REPLANNED] * 4
    # the new plan: the robot now reaches the white box; Patrick walks to the black one
    assert {a: [str(x.action) for x in st] for a, st in replan.plan.streams.items()} == {
        PATRICK: [
            "go_to(PATRICK, B_BOX)",
            "pick(PATRICK, B_BOX)",
            f"throw(PATRICK, B_BOX, {TRASH})",
        ],
        ROBOT: ["pick(ROBOT, W_BOX)", f"throw(ROBOT, W_BOX, {TRASH})"],
    }
    assert [(o.attempt, o.status) for o in report.outcomes[6:]] == [(1, StepStatus.EXECUTED)] * 5
    assert report.succeeded
    assert s.holds("myself", f"W_BOX isIn {TRASH}")
    assert s.holds("myself", f"B_BOX isIn {TRASH}")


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


def test_without_belief_management_the_pick_fails_and_the_new_plan_succeeds() -> None:
    for s in scene("paper-fig1", "c_patrick_back", beliefs=False):
        # Algorithm 1: his model is the robot's, the plan has no communication
        assert read_beliefs(s.kb, humans=[PATRICK]).knowledge(PATRICK, "W_BOX") is (
            Knowledge.SHARED
        )
        shared = s.plan()
        assert not any(step.action.is_communication for step in shared.steps)
        report = Executive(s.kb, s.worker).run(shared)
        # he walked to where he (really) believed it, behind the grey box: not within his reach
        failed = report.with_status(StepStatus.FAILED)
        assert [str(o.action) for o in failed] == ["pick(PATRICK, W_BOX)"]
        assert "not within PATRICK's reach" in failed[0].reason
        (replan,) = report.replans
        assert replan.reason.startswith("pick(PATRICK, W_BOX) failed")
        # from there he saw it next to the trashbin: the second walk is the right one; the
        # robot throws the black box it already holds
        assert [str(a) for a in replan.plan.actions][:2] == [
            "go_to(PATRICK, W_BOX)",
            f"throw(ROBOT, B_BOX, {TRASH})",
        ]
        assert report.succeeded


class RefusingBody:
    """An effector that refuses every physical action (a robot controller that fails)."""

    def __init__(self) -> None:
        self.told: list[tuple[str, str]] = []

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object:
        raise ActionRefused("invalid_action", f"{agent} cannot {kind} {obj}", {}, 400)

    def tell(self, agent: str, obj: str, /) -> object:
        self.told.append((agent, obj))
        return None


def test_a_body_that_refuses_everything_is_given_up_on_after_the_new_plans(fig1: Scene) -> None:
    body = RefusingBody()
    report = Executive(fig1.kb, body, max_replans=2).run(fig1.plan())
    assert not report.succeeded
    assert len(report.replans) == 2
    failed = report.with_status(StepStatus.FAILED)
    assert [o.attempt for o in failed] == [0, 1, 2]
    # its tell changes no model: the contradiction fails each time, and the plan with it
    assert {str(o.action) for o in failed} == {"contradict(ROBOT, PATRICK, W_BOX)"}
    assert all("still says distinct" in o.reason for o in failed)
    assert body.told == [(PATRICK, "W_BOX")] * 3
    assert report.gave_up is not None and report.gave_up.endswith("(after 2 new plans)")
    last = [o for o in report.outcomes if o.attempt == 2]
    assert {o.status for o in last} >= {StepStatus.FAILED, StepStatus.NOT_REACHED}
    assert "gave up:" in report.render()
