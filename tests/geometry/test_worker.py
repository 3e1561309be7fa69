"""The worker loop over a small scene, into a :class:`MemorySink`: only changes are sent, a bad
frame or a failing sink leaves the worker as it was, and telling ends a false belief.

The scene: one white box on a table with a big grey box and a pink trashbin (the paper's Fig. 1
places, see ``geometry/scenario/shipped/paper-fig1.yaml`` for the sight lines), the robot and
Patrick. The story: Patrick sees the box put behind the grey box, leaves, the robot moves it behind
the trashbin, Patrick comes back and sees neither place: he believes it is still next to the grey
box.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import replace
from pathlib import Path

import pytest

from contracts.facts import GEOMETRY_PREDICATES, Fact, ModelFact, Predicate, SceneStatement, is_fact
from geometry.exceptions import GeometryError, InvalidFrame
from geometry.relations.perspective import static_facts
from geometry.scenario.loader import SCENARIOS_DIR, Scenario, load_scenario
from geometry.scene.frames import apply_frame
from geometry.sinks import MemorySink
from geometry.types import AgentState, FactChanges, Frame, Pose
from geometry.worker import MYSELF, Worker
from tests.geometry.texts import texts

SCENE = """\
entities:
  - id: TABLE
    class: Table
    shape: {box: [1.6, 0.8, 0.75]}
    pose: {position: [0.0, 0.0, 0.375]}
  - id: GREY_BOX
    class: Box
    shape: {box: [0.5, 0.5, 0.5]}
    pose: {on: TABLE, at: [-0.52, -0.12]}
  - id: PINK_TRASHBIN
    class: Trashbin
    shape: {box: [0.3, 0.3, 0.45]}
    pose: {on: TABLE, at: [0.45, 0.12]}
  - id: W_BOX
    class: Box
    shape: {box: [0.12, 0.12, 0.12]}
    pose: {on: TABLE, at: [0.0, -0.28]}          # in plain view
    movable: true
agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    body: {position: [0.2, 1.35, 0.65], yaw_deg: -90}
    head: {position: [0.2, 1.25, 1.2], look_at: [0.15, 0.0, 0.8]}
  - id: PATRICK
    class: Human
    body: {position: [-0.2, -0.85, 0.875], yaw_deg: 90}
    head: {position: [-0.2, -0.75, 1.6], look_at: [0.2, 0.05, 0.8]}
steps:
  - name: start
  - name: hidden_while_patrick_watches
    event:
      event: ROBOT moves W_BOX
      to: {on: TABLE, at: [-0.4, 0.26]}          # behind the grey box, from Patrick
  - name: moved_while_patrick_is_away
    events:
      - PATRICK leaves
      - event: ROBOT moves W_BOX
        to: {on: TABLE, at: [0.7, 0.31]}         # behind the trashbin, from Patrick
  - name: patrick_back
    events:
      - PATRICK returns
      - PATRICK waits
"""


@pytest.fixture(scope="module")
def story(tmp_path_factory: pytest.TempPathFactory) -> Scenario:
    path = tmp_path_factory.mktemp("scene") / "small.yaml"
    path.write_text(SCENE, encoding="utf-8")
    return load_scenario(path)


def run(worker: Worker, story: Scenario, *steps: str) -> None:
    for name in steps:
        for frame in story.step(name).frames:
            worker.process(frame)


def next_to(facts: frozenset[ModelFact] | set[ModelFact], a: str, b: str) -> bool:
    """``a isNextTo b`` in either direction (the worker writes one; the ontology makes it
    symmetric)."""
    return f"{a} isNextTo {b}" in texts(facts) or f"{b} isNextTo {a}" in texts(facts)


class FailingOnce:
    """A sink whose next push raises, once; the pushes after it go to a :class:`MemorySink`."""

    def __init__(self) -> None:
        self.memory = MemorySink()
        self.armed = False

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        if self.armed:
            self.armed = False
            raise ConnectionError("the knowledge server went away")
        self.memory.push(changes)

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        return self.memory.held(models)


def snapshot(worker: Worker) -> tuple[object, object, dict[str, frozenset[ModelFact]]]:
    return worker.world, worker.beliefs, dict(worker.facts)


# -- only changes are sent ---------------------------------------------------------------------


def test_the_first_frame_sends_every_present_agents_model(story: Scenario) -> None:
    sink = MemorySink()
    worker = Worker(story.scene, sink)
    run(worker, story, "start")
    assert len(sink.pushes) == 1
    # and Patrick's chains (what he believes the robot believes: belief_depth 2)
    assert set(sink.pushes[0]) == {MYSELF, "PATRICK", "PATRICK~ROBOT"}
    assert "W_BOX isOn TABLE" in texts(sink.models[MYSELF])
    assert "PATRICK rdf:type Human" in texts(sink.models[MYSELF])
    assert sink.models["PATRICK"] == set(worker.facts["PATRICK"])


def test_an_unchanged_scene_sends_nothing(story: Scenario) -> None:
    sink = MemorySink()
    worker = Worker(story.scene, sink)
    first = story.step("start").frames[0]
    worker.process(first)
    facts = dict(worker.facts)

    again = worker.process(replace(first, time=first.time + 1.0))  # the same report, later
    quiet = worker.process(Frame(time=first.time + 2.0))  # nothing perceived anew

    assert again.changes == {} and quiet.changes == {}
    assert len(sink.pushes) == 1
    assert worker.facts == facts


def test_a_move_sends_only_what_changed(story: Scenario) -> None:
    sink = MemorySink()
    worker = Worker(story.scene, sink)
    run(worker, story, "start", "hidden_while_patrick_watches")
    assert len(sink.pushes) == 2
    robot = sink.pushes[1][MYSELF]
    assert texts(robot.added) == {"W_BOX isMoving true"}
    assert "W_BOX isVisibleBy PATRICK" in texts(robot.removed)  # behind the grey box, from Patrick
    assert "W_BOX isOn TABLE" not in texts(robot.removed)  # still on the table: not sent again
    assert sink.models[MYSELF] == set(worker.facts[MYSELF])


def test_a_frame_given_with_the_world_it_leads_to_is_processed_as_it_alone_would_be(
    story: Scenario,
) -> None:
    frames = [
        f for name in ("start", "hidden_while_patrick_watches") for f in story.step(name).frames
    ]
    alone, given = Worker(story.scene, MemorySink()), Worker(story.scene, MemorySink())
    for frame in frames:
        world = apply_frame(given.world, frame, story.scene, given.settings)
        assert given.process(frame, perceived=world) == alone.process(frame)
        assert given.world is world and world == alone.world  # taken as given, not built again
    assert snapshot(given) == snapshot(alone)


# -- furniture stands on furniture --------------------------------------------------------------

FURNITURE_ON_THE_TABLE = {"GREY_BOX isOn TABLE", "PINK_TRASHBIN isOn TABLE"}


def test_in_fig1_every_model_says_what_the_furniture_stands_on() -> None:
    fig1 = load_scenario(SCENARIOS_DIR / "paper-fig1.yaml")
    worker = Worker(fig1.scene, MemorySink())
    for step in fig1.steps:
        run(worker, fig1, step.name)
        assert texts(worker.facts[MYSELF]) >= FURNITURE_ON_THE_TABLE, step.name
        if "PATRICK" in worker.facts:  # the same in his model, away or with a false belief
            assert texts(worker.facts["PATRICK"]) >= FURNITURE_ON_THE_TABLE, step.name
    assert set(worker.facts) >= {MYSELF, "PATRICK"}
    # furniture-furniture pairs are never next to each other; a fixed box is in no trashbin
    for facts in worker.facts.values():
        assert not next_to(facts, "GREY_BOX", "PINK_TRASHBIN")
        assert not next_to(facts, "GREY_BOX", "TABLE")
        assert not any(f.startswith(("TABLE isOn", "TABLE isIn")) for f in texts(facts))


def test_moving_a_piece_of_furniture_off_the_table_withdraws_its_fact(story: Scenario) -> None:
    sink = MemorySink()
    worker = Worker(story.scene, sink)
    run(worker, story, "start")
    assert texts(worker.facts[MYSELF]) >= FURNITURE_ON_THE_TABLE and worker.world is not None
    before = worker.world.objects["PINK_TRASHBIN"]
    # onto the floor, beside the table (0.3 m wide, 0.45 high: centre 0.225 above the floor)
    floor = Pose((1.2, 0.12, 0.225), before.orientation)
    moved = worker.process(Frame(time=worker.world.time + 1.0, objects={"PINK_TRASHBIN": floor}))
    for model in (MYSELF, "PATRICK"):
        assert "PINK_TRASHBIN isOn TABLE" in texts(moved.changes[model].removed)
        assert "PINK_TRASHBIN isOn TABLE" not in texts(worker.facts[model])
        assert "GREY_BOX isOn TABLE" in texts(worker.facts[model])  # the other one has not moved
    # and back on the table: the fact is written again
    back = worker.process(Frame(time=worker.world.time + 1.0, objects={"PINK_TRASHBIN": before}))
    for model in (MYSELF, "PATRICK"):
        assert "PINK_TRASHBIN isOn TABLE" in texts(back.changes[model].added)
        assert texts(worker.facts[model]) >= FURNITURE_ON_THE_TABLE


def test_a_box_resting_in_the_open_trashbin_is_still_in_it(tmp_path: Path) -> None:
    scene = SCENE.replace(
        "    pose: {on: TABLE, at: [0.45, 0.12]}\n",
        "    pose: {on: TABLE, at: [0.45, 0.12]}\n    container: open\n",
    ).replace("at: [0.0, -0.28]}          # in plain view", "at: [0.45, 0.12]}")
    assert "container: open" in scene
    path = tmp_path / "bin.yaml"
    path.write_text(scene, encoding="utf-8")
    binned = load_scenario(path)
    worker = Worker(binned.scene, MemorySink())
    run(worker, binned, "start")
    robot = texts(worker.facts[MYSELF])
    assert {"W_BOX isIn PINK_TRASHBIN", "PINK_TRASHBIN isOn TABLE"} <= robot
    assert "W_BOX isOn TABLE" not in robot  # in a container: on nothing
    assert "W_BOX isOn PINK_TRASHBIN" not in robot


# -- a bad frame is refused whole ----------------------------------------------------------------

ROBOT_SEEN = Pose((0.0, -0.28, 0.81))


def bad_frames(time: float) -> list[tuple[str, Frame, str, str]]:
    """(what is wrong, the frame, the entity named, the field named)."""
    patrick = AgentState(Pose((-0.2, -0.85, 0.875)), Pose((-0.2, -0.75, 1.6)))
    return [
        (
            "an unknown id",
            Frame(time=time, objects={"W_BOX": ROBOT_SEEN, "MUG": ROBOT_SEEN}),
            "MUG",
            "objects['MUG']",
        ),
        (
            "a NaN coordinate",
            Frame(time=time, objects={"W_BOX": Pose((0.1, math.nan, 0.81))}),
            "W_BOX",
            "objects['W_BOX'].position[1]",
        ),
        (
            "a non-unit quaternion",
            Frame(time=time, objects={"W_BOX": Pose((0.1, -0.28, 0.81), (0.0, 0.0, 0.5, 0.5))}),
            "W_BOX",
            "objects['W_BOX'].orientation",
        ),
        (
            "an agent's NaN head",
            Frame(
                time=time,
                agents={"PATRICK": replace(patrick, head=Pose((math.nan, -0.75, 1.6)))},
            ),
            "PATRICK",
            "agents['PATRICK'].head.position[0]",
        ),
        (
            "time going back",
            Frame(time=time - 5.0, objects={"W_BOX": Pose((0.1, -0.28, 0.81))}),
            "frame",
            "time",
        ),
    ]


@pytest.mark.parametrize("case", range(len(bad_frames(0.0))))
def test_a_bad_frame_is_refused_and_changes_nothing(story: Scenario, case: int) -> None:
    sink = MemorySink()
    worker = Worker(story.scene, sink)
    run(worker, story, "start", "hidden_while_patrick_watches")
    before = snapshot(worker)
    pushes = len(sink.pushes)
    assert worker.world is not None
    _, frame, entity, field = bad_frames(worker.world.time + 1.0)[case]

    with pytest.raises(InvalidFrame) as refused:
        worker.process(frame)

    assert refused.value.detail["entity"] == entity
    assert refused.value.detail["field"] == field
    assert entity in refused.value.message and field in refused.value.message
    after = snapshot(worker)
    assert after[0] is before[0] and after[1] is before[1]  # world and beliefs: the same objects
    assert after[2] == before[2]
    assert len(sink.pushes) == pushes

    # the next good frame works as if the bad one had never come
    run(worker, story, "moved_while_patrick_is_away")
    assert next_to(worker.facts[MYSELF], "W_BOX", "PINK_TRASHBIN")
    assert len(sink.pushes) > pushes


# -- telling ---------------------------------------------------------------------------------


def test_the_story_gives_patrick_a_false_belief(story: Scenario) -> None:
    worker = Worker(story.scene, MemorySink())
    run(worker, story, *(step.name for step in story.steps))
    assert next_to(worker.facts[MYSELF], "W_BOX", "PINK_TRASHBIN")
    assert next_to(worker.facts["PATRICK"], "W_BOX", "GREY_BOX")
    assert not next_to(worker.facts["PATRICK"], "W_BOX", "PINK_TRASHBIN")


def test_telling_patrick_resolves_his_false_belief_in_his_model(story: Scenario) -> None:
    sink = MemorySink()
    worker = Worker(story.scene, sink)
    run(worker, story, *(step.name for step in story.steps))
    robot_before = worker.facts[MYSELF]

    told = worker.tell("PATRICK", "W_BOX")

    # his model changes, and what he believes the robot believes: it told him, so it knows
    assert set(told.changes) == {"PATRICK", "PATRICK~ROBOT"}
    assert next_to(told.changes["PATRICK~ROBOT"].added, "W_BOX", "PINK_TRASHBIN")
    change = told.changes["PATRICK"]
    assert next_to(change.added, "W_BOX", "PINK_TRASHBIN")
    assert next_to(change.removed, "W_BOX", "GREY_BOX")
    assert sink.pushes[-1] == told.changes
    patrick = sink.models["PATRICK"]
    assert next_to(patrick, "W_BOX", "PINK_TRASHBIN")
    assert not next_to(patrick, "W_BOX", "GREY_BOX")
    # his model now says what the robot's says: he shares the robot's beliefs again
    assert worker.facts["PATRICK"] == worker.facts[MYSELF] == robot_before

    # and keeps sharing them: the next frame changes nothing of any model
    assert worker.process(Frame(time=told.time + 1.0)).changes == {}


def test_telling_before_anything_was_perceived_is_refused(story: Scenario) -> None:
    worker = Worker(story.scene, MemorySink())
    with pytest.raises(GeometryError, match="nothing perceived yet"):
        worker.tell("PATRICK", "W_BOX")


# -- a failing sink ------------------------------------------------------------------------------


def test_a_sink_failure_leaves_the_worker_as_it_was(story: Scenario) -> None:
    sink = FailingOnce()
    worker = Worker(story.scene, sink)
    run(worker, story, "start")
    before = snapshot(worker)
    frame = story.step("hidden_while_patrick_watches").frames[0]

    sink.armed = True
    with pytest.raises(ConnectionError):
        worker.process(frame)

    after = snapshot(worker)
    assert after[0] is before[0] and after[1] is before[1]
    assert after[2] == before[2]
    assert len(sink.memory.pushes) == 1

    # the same frame again goes through, with the whole change (nothing was lost)
    result = worker.process(frame)
    reference = Worker(story.scene, MemorySink())
    run(reference, story, "start")
    assert result.changes == reference.process(frame).changes
    assert "W_BOX isVisibleBy PATRICK" in texts(result.changes[MYSELF].removed)
    assert sink.memory.models[MYSELF] == set(worker.facts[MYSELF])


def test_a_sink_failure_while_telling_keeps_the_false_belief(story: Scenario) -> None:
    sink = FailingOnce()
    worker = Worker(story.scene, sink)
    run(worker, story, *(step.name for step in story.steps))
    before = snapshot(worker)

    sink.armed = True
    with pytest.raises(ConnectionError):
        worker.tell("PATRICK", "W_BOX")

    after = snapshot(worker)
    assert after[1] is before[1] and after[2] == before[2]
    assert next_to(worker.facts["PATRICK"], "W_BOX", "GREY_BOX")
    worker.tell("PATRICK", "W_BOX")  # told again, it works
    assert next_to(sink.memory.models["PATRICK"], "W_BOX", "PINK_TRASHBIN")


# -- taking over from an earlier worker --------------------------------------------------------


def test_a_worker_taking_over_removes_at_its_first_frame_what_an_earlier_run_left(
    story: Scenario,
) -> None:
    sink = MemorySink()
    earlier = Worker(story.scene, sink)
    run(earlier, story, "start", "hidden_while_patrick_watches", "moved_while_patrick_is_away")
    # what others told the server, and facts about things outside the scene, are not the
    # worker's: they stay
    others: set[ModelFact] = {
        SceneStatement("PATRICK likes W_BOX"),
        ("CUP", Predicate.IS_ON, "TABLE"),
    }
    sink.push({MYSELF: FactChanges(added=frozenset(others))})
    fresh_sink = MemorySink()
    run(Worker(story.scene, fresh_sink), story, "start")
    stale = sink.models[MYSELF] - fresh_sink.models[MYSELF] - others
    # the earlier run ended with W_BOX moving, next to the trashbin
    assert {"W_BOX isMoving true", "PINK_TRASHBIN isNextTo W_BOX"} <= texts(stale)

    worker = Worker(story.scene, sink)
    taken = worker.take_over()
    assert stale <= taken[MYSELF] and not others & taken[MYSELF]
    first = worker.process(story.step("start").frames[0])
    assert stale <= first.changes[MYSELF].removed
    run(worker, story, "start")
    for model in (MYSELF, "PATRICK"):
        expected = fresh_sink.models[model] | (others if model == MYSELF else set())
        assert sink.models[model] == expected, model


def test_taking_over_after_a_frame_is_refused(story: Scenario) -> None:
    worker = Worker(story.scene, MemorySink())
    run(worker, story, "start")
    with pytest.raises(GeometryError, match="before the first frame"):
        worker.take_over()


def test_a_worker_taking_over_from_nothing_starts_as_a_fresh_one(story: Scenario) -> None:
    sink, fresh = MemorySink(), MemorySink()
    worker = Worker(story.scene, sink)
    assert worker.take_over() == {}
    run(worker, story, "start")
    run(Worker(story.scene, fresh), story, "start")
    assert sink.pushes == fresh.pushes


def test_every_fact_the_worker_computes_has_a_predicate_it_takes_over() -> None:
    """:data:`~contracts.facts.GEOMETRY_PREDICATES` names them all (the paper's three scenes
    use most of them): besides them the worker writes only the scene's statements (what each
    thing is, and what the scene says; a new worker writes them again)."""
    predicates: set[Predicate] = set()
    for name in ("paper-fig1", "paper-fig2", "paper-fig5"):
        scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
        sink = MemorySink()
        worker = Worker(scenario.scene, sink)
        for step in scenario.steps:
            for frame in step.frames:
                worker.process(frame)
        written = {
            fact for push in sink.pushes for change in push.values() for fact in change.added
        }
        computed = written - static_facts(scenario.scene)
        assert all(is_fact(fact) for fact in computed)
        predicates |= {fact[1] for fact in computed if is_fact(fact)}
    assert predicates <= GEOMETRY_PREDICATES
    assert {"isOn", "isNextTo", "isVisibleBy", "looksAt", "hasKnownLocation"} <= predicates
