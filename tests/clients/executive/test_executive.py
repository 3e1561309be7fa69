"""The executive over the real app in-process (the embedded geometry worker on the paper's
scenes simulates the actions, the robot's too): it runs the streams concurrently, the causal
links holding, executes, skips a communication whose effect holds, adds one a diverged belief
needs, and replans after a failed step or when someone moves a box during the execution,
stopping the other streams.

Which stream gets where first is the threads' business: the tests check each stream's order and
the links, and where they need one interleaving they hold an action in the body's hands
(:class:`Body`) until something else has happened, never by waiting a while."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator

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
#: a failure guard only: what a body waits for comes as soon as the other thread gets there
WAIT_S = 10.0


class Body:
    """The worker's simulation as the effector, recording when each action and each telling
    starts and ends (``("start", "pick(ROBOT, B_BOX)")``, in the order they happened).

    ``together``: actions each held in the body's hands until all of them are (a barrier: they
    are all in flight at once, or the barrier breaks and the run fails); ``holds``: actions held
    until their event is set."""

    def __init__(
        self,
        worker: WorkerClient,
        together: tuple[str, ...] = (),
        holds: dict[str, threading.Event] | None = None,
    ) -> None:
        self.worker = worker
        self.log: list[tuple[str, str]] = []
        self._lock = threading.Lock()
        self._together = set(together)
        self._barrier = threading.Barrier(max(len(together), 1), timeout=WAIT_S)
        self._holds = holds or {}
        self._started: dict[str, threading.Event] = {}

    def hold(self, name: str, until: threading.Event) -> None:
        """Hold the action ``name`` in the body's hands until ``until`` is set."""
        self._holds[name] = until

    def started(self, name: str) -> threading.Event:
        """Set once the action ``name`` is in the body's hands."""
        with self._lock:
            return self._started.setdefault(name, threading.Event())

    def note(self, what: str, name: str) -> None:
        with self._lock:
            self.log.append((what, name))
        if what == "start":
            self.started(name).set()

    def at(self, what: str, name: str) -> int:
        return self.log.index((what, name))

    def _hold(self, name: str) -> None:
        if name in self._together:
            self._barrier.wait()
        if name in self._holds:
            assert self._holds[name].wait(WAIT_S), f"{name} held for ever"

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object:
        name = f"{kind}({agent}, {obj}{f', {target}' if target else ''})"
        self.note("start", name)
        self._hold(name)
        try:
            return self.worker.act(agent, kind, obj, target)
        finally:
            self.note("end", name)

    def tell(self, agent: str, obj: str, /) -> object:
        name = f"tell({agent}, {obj})"
        self.note("start", name)
        try:
            return self.worker.tell(agent, obj)
        finally:
            self.note("end", name)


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


def per_stream(outcomes: tuple[StepOutcome, ...]) -> dict[str, list[tuple[str, StepStatus]]]:
    """Each agent's outcomes, in the order they came (the order between streams is free)."""
    out: dict[str, list[tuple[str, StepStatus]]] = {}
    for o in outcomes:
        out.setdefault(o.action.agent, []).append((str(o.action), o.status))
    return out


def test_fig4a_runs_both_streams_at_once_the_robot_picks_and_throws_the_black_box(
    fig1: Scene,
) -> None:
    assert fig1.holds(PATRICK, "W_BOX isNextTo GREY_BOX")
    shared = fig1.plan()
    # Patrick's walk and the robot's pick are not linked: both are in the body's hands at once
    # (each waits there for the other; run one after the other, the barrier would break)
    body = Body(fig1.worker, together=("go_to(PATRICK, W_BOX)", "pick(ROBOT, B_BOX)"))
    report = Executive(fig1.kb, body).run(shared)
    assert report.succeeded
    assert report.replans == ()
    assert per_stream(report.outcomes) == {
        ROBOT: [
            ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.EXECUTED),
            ("pick(ROBOT, B_BOX)", StepStatus.EXECUTED),
            (f"throw(ROBOT, B_BOX, {TRASH})", StepStatus.EXECUTED),
        ],
        PATRICK: [
            ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
            ("pick(PATRICK, W_BOX)", StepStatus.EXECUTED),
            (f"throw(PATRICK, W_BOX, {TRASH})", StepStatus.EXECUTED),
        ],
    }
    both = ("go_to(PATRICK, W_BOX)", "pick(ROBOT, B_BOX)")
    assert max(body.at("start", a) for a in both) < min(body.at("end", a) for a in both)
    # the link: Patrick starts, and picks the white box, only once the contradiction is said
    said = body.at("end", "tell(PATRICK, W_BOX)")
    assert said < body.at("start", "go_to(PATRICK, W_BOX)")
    assert said < body.at("start", "pick(PATRICK, W_BOX)")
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


def test_a_box_moved_during_the_execution_stops_both_streams_and_brings_a_new_plan(
    moving: Scene,
) -> None:
    s = moving
    shared = s.plan()
    assert str(shared.steps[1].action) == "go_to(PATRICK, W_BOX)"
    # Bob moves the white box once Patrick has walked to it, while the robot picks the black one
    # (its pick, past its checks, held in the body's hands until then)
    bob_moved = threading.Event()
    body = Body(s.worker, holds={"pick(ROBOT, B_BOX)": bob_moved})

    def after_step(step: PlanStep, outcome: StepOutcome) -> None:
        if str(step.action) == "go_to(PATRICK, W_BOX)":
            assert body.started("pick(ROBOT, B_BOX)").wait(WAIT_S)
            s.worker.play("d_bob_moves_w_box")  # Bob puts it behind the grey box
            bob_moved.set()

    report = Executive(
        s.kb, body, after_step=after_step, on_replan=lambda r: body.note("replan", r.reason)
    ).run(shared)

    (replan,) = report.replans
    reason = "W_BOX moved: it was next to PINK_TRASHBIN, on TABLE, it is next to GREY_BOX, on TABLE"
    assert replan.reason == reason
    assert statuses(report.outcomes)[:6] == [
        ("contradict(ROBOT, PATRICK, W_BOX)", StepStatus.EXECUTED),
        ("go_to(PATRICK, W_BOX)", StepStatus.EXECUTED),
        # in flight when Bob moved the box: let finish; the robot holds the black box
        ("pick(ROBOT, B_BOX)", StepStatus.EXECUTED),
        # both streams stopped, with why
        ("pick(PATRICK, W_BOX)", StepStatus.REPLANNED),
        (f"throw(ROBOT, B_BOX, {TRASH})", StepStatus.REPLANNED),
        (f"throw(PATRICK, W_BOX, {TRASH})", StepStatus.REPLANNED),
    ]
    stopped = f"stopped: {reason}; replaced by plan 2"
    assert {o.reason for o in report.outcomes[3:6]} == {stopped}
    # the robot's stream did not go on to its throw: its first throw is the new plan's
    assert body.at("replan", reason) < body.at("start", f"throw(ROBOT, B_BOX, {TRASH})")
    # the new plan: the robot throws the black box it holds; Patrick, who saw Bob, walks to the
    # white one
    assert {a: [str(x.action) for x in st] for a, st in replan.plan.streams.items()} == {
        PATRICK: [
            "go_to(PATRICK, W_BOX)",
            "pick(PATRICK, W_BOX)",
            f"throw(PATRICK, W_BOX, {TRASH})",
        ],
        ROBOT: [f"throw(ROBOT, B_BOX, {TRASH})"],
    }
    assert [(o.attempt, o.status) for o in report.outcomes[6:]] == [(1, StepStatus.EXECUTED)] * 4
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


def set_on_failure(event: threading.Event) -> Callable[[StepOutcome], None]:
    """An ``on_outcome`` that sets ``event`` at the first failed step."""

    def on_outcome(outcome: StepOutcome) -> None:
        if outcome.status is StepStatus.FAILED:
            event.set()

    return on_outcome


def test_without_belief_management_the_pick_fails_and_the_new_plan_succeeds() -> None:
    for s in scene("paper-fig1", "c_patrick_back", beliefs=False):
        # Algorithm 1: his model is the robot's, the plan has no communication
        assert read_beliefs(s.kb, humans=[PATRICK]).knowledge(PATRICK, "W_BOX") is (
            Knowledge.SHARED
        )
        shared = s.plan()
        assert not any(step.action.is_communication for step in shared.steps)
        # the robot's pick of the black box held in its hands until Patrick's pick has failed,
        # Patrick's walk until the robot's pick is there
        failed_once = threading.Event()
        body = Body(s.worker, holds={"pick(ROBOT, B_BOX)": failed_once})
        body.hold("go_to(PATRICK, W_BOX)", body.started("pick(ROBOT, B_BOX)"))
        report = Executive(s.kb, body, on_outcome=set_on_failure(failed_once)).run(shared)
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


class JammedBody(Body):
    """The worker's simulation, whose arm jams (an error no refusal) at the robot's pick."""

    def act(self, agent: str, kind: str, obj: str, target: str | None = None, /) -> object:
        if (agent, kind) == (ROBOT, "pick"):
            raise RuntimeError("the robot's arm jammed")
        return super().act(agent, kind, obj, target)


def test_an_error_in_one_stream_is_raised_to_the_caller_once_every_stream_ended(
    fig1: Scene,
) -> None:
    body = JammedBody(fig1.worker)
    with pytest.raises(RuntimeError, match="arm jammed"):
        Executive(fig1.kb, body).run(fig1.plan())
    # no stream is left acting behind the caller's back
    assert not [t for t in threading.enumerate() if t.name.startswith("oro-executive-")]
    # and every action it was given has ended
    started = sorted(name for what, name in body.log if what == "start")
    assert started == sorted(name for what, name in body.log if what == "end")
    assert "tell(PATRICK, W_BOX)" in started
