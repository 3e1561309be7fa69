"""Simulated actions (:mod:`geometry.simulation.actions`) on the paper's Fig. 1, at step
``c_patrick_back``: Patrick, back, falsely believes the white box is next to the grey box (it is
behind the pink trashbin). He walks to where he believes it is and cannot pick it; told where it is,
he walks to the trashbin, picks it and throws it in. The frames go through a real worker, so the
facts are what every model would get."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from geometry.exceptions import GeometryError, InvalidAction
from geometry.scenario.loader import paper_scenario
from geometry.scene import boxes
from geometry.simulation.actions import (
    ActionKind,
    ActionRequest,
    ActionSettings,
    Actors,
    Outcome,
    believed_pose,
    hand_pose,
    perform,
    released,
)
from geometry.sinks import MemorySink
from geometry.transforms import gaze_direction, normalised, sub, yaw_of
from geometry.types import AgentState, ContainerState, Frame, Pose, Vec3
from geometry.worker import MYSELF, Worker
from tests.geometry.texts import texts

FIG1 = paper_scenario("paper-fig1")
SCENE = FIG1.scene
#: where the white box is behind the grey box (Fig. 1's W_a), and behind the trashbin (W_b)
W_A: Vec3 = (-0.4, 0.26, 0.81)
W_B: Vec3 = (0.7, 0.31, 0.81)

GO_TO, PICK, THROW, PLACE = ActionKind.GO_TO, ActionKind.PICK, ActionKind.THROW, ActionKind.PLACE


def worker_at(step: str) -> Worker:
    """A worker that took the story's frames up to ``step``."""
    worker = Worker(SCENE, MemorySink())
    for each in FIG1.steps:
        for frame in each.frames:
            worker.process(frame)
        if each.name == step:
            return worker
    raise AssertionError(f"no step {step}")


@pytest.fixture
def worker() -> Worker:
    return worker_at("c_patrick_back")


class Story:
    """A worker and the holdings, acted on: each action's frames go through the worker."""

    def __init__(self, worker: Worker) -> None:
        self.worker = worker
        self.actors = Actors()

    def plan(self, agent: str, kind: ActionKind, obj: str, target: str | None = None) -> Outcome:
        assert self.worker.world is not None
        request = ActionRequest(agent, kind, obj, target)
        return perform(self.worker.world, SCENE, self.worker.beliefs, self.actors, request)

    def act(self, agent: str, kind: ActionKind, obj: str, target: str | None = None) -> Outcome:
        outcome = self.plan(agent, kind, obj, target)
        for frame in outcome.frames:
            self.worker.process(frame)
        self.actors = outcome.actors
        return outcome

    def facts(self, model: str) -> frozenset[str]:
        """The model's facts as texts."""
        return frozenset(texts(self.worker.facts[model]))

    def state(self, agent: str) -> AgentState:
        assert self.worker.world is not None
        return self.worker.world.agents[agent]

    def pose(self, obj: str) -> Pose:
        assert self.worker.world is not None
        return self.worker.world.objects[obj]


@pytest.fixture
def story(worker: Worker) -> Story:
    return Story(worker)


def horizontal(a: Vec3, b: Vec3) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def box_of(ident: str, pose: Pose) -> boxes.Box:
    shape = SCENE.entities[ident].shape if ident in SCENE.entities else SCENE.agents[ident].shape
    return boxes.world_aabb(pose, boxes.local_bounds(shape, ident, {}))


def overlaps(a: boxes.Box, b: boxes.Box) -> bool:
    return all(min(a[1][k], b[1][k]) > max(a[0][k], b[0][k]) for k in range(3))


# -- GO_TO: where he believes it is ------------------------------------------------------------


def test_patrick_walks_to_where_he_falsely_believes_the_white_box_is(story: Story) -> None:
    before = story.state("PATRICK")
    assert story.worker.world is not None
    believed = believed_pose(story.worker.beliefs, "PATRICK", "W_BOX", story.worker.world)
    assert believed is not None and believed.position == pytest.approx(W_A)
    outcome = story.act("PATRICK", GO_TO, "W_BOX")
    patrick = story.state("PATRICK")
    body = patrick.body.position
    # next to the grey box (W_a), far from where the box really is: at the table's west end (the
    # north edge behind W_a is the robot's place), as near as the edge allows
    assert body[0] == pytest.approx(-1.05) and body[1] == pytest.approx(W_A[1])
    assert horizontal(body, W_A) == pytest.approx(0.65)
    assert horizontal(body, W_B) > 1.0
    # standing outside the furniture, facing that place, his head at its height, gazing at it
    table = box_of("TABLE", story.pose("TABLE"))
    grey = box_of("GREY_BOX", story.pose("GREY_BOX"))
    his_body = box_of("PATRICK", patrick.body)
    assert not overlaps(his_body, table) and not overlaps(his_body, grey)
    assert math.degrees(yaw_of(patrick.body.orientation)) == pytest.approx(
        math.degrees(math.atan2(W_A[1] - body[1], W_A[0] - body[0]))
    )
    assert patrick.head.position[2] == before.head.position[2]
    gaze = gaze_direction(patrick.head.orientation)
    assert gaze == pytest.approx(normalised(sub(W_A, patrick.head.position)))
    # the walk, then a frame standing there, each a time step after the last
    assert [f.time for f in outcome.frames] == [7.0, 8.0]
    assert "W_BOX isReachableBy PATRICK" not in story.facts(MYSELF)


def test_a_pick_where_he_looked_in_vain_fails_naming_the_box_and_where_he_looked(
    story: Story,
) -> None:
    story.act("PATRICK", GO_TO, "W_BOX")
    facts, actors = dict(story.worker.facts), story.actors
    with pytest.raises(InvalidAction) as refused:
        story.act("PATRICK", PICK, "W_BOX")
    assert "W_BOX is not within PATRICK's reach" in refused.value.message
    assert "PATRICK looked for it next to GREY_BOX" in refused.value.message
    assert refused.value.detail == {"agent": "PATRICK", "action": "pick", "field": "object"}
    assert story.worker.facts == facts and story.actors is actors
    assert "W_BOX isOn TABLE" in story.facts(MYSELF)


def test_once_told_he_walks_to_the_trashbin_picks_the_box_and_throws_it_in(story: Story) -> None:
    story.worker.tell("PATRICK", "W_BOX")
    story.act("PATRICK", GO_TO, "W_BOX")
    body = story.state("PATRICK").body.position
    assert horizontal(body, W_B) == pytest.approx(ActionSettings().comfortable_reach_m)
    assert "W_BOX isReachableBy PATRICK" in story.facts(MYSELF)
    assert "PINK_TRASHBIN isNextTo W_BOX" in story.facts("PATRICK")

    story.act("PATRICK", PICK, "W_BOX")
    assert story.actors.holding == {"PATRICK": "W_BOX"}
    assert story.pose("W_BOX").position[2] == pytest.approx(ActionSettings().hand_height_m)
    assert "W_BOX isOn TABLE" not in story.facts(MYSELF)

    story.act("PATRICK", THROW, "W_BOX", "PINK_TRASHBIN")
    assert story.actors.holding == {}
    for model in (MYSELF, "PATRICK"):
        assert "W_BOX isIn PINK_TRASHBIN" in story.facts(model)
        assert "W_BOX isOn TABLE" not in story.facts(model)
    # resting on the trashbin's bottom, inside it
    bin_box = box_of("PINK_TRASHBIN", story.pose("PINK_TRASHBIN"))
    w_box = box_of("W_BOX", story.pose("W_BOX"))
    assert w_box[0][2] == pytest.approx(bin_box[0][2])
    assert all(bin_box[0][k] <= w_box[0][k] and w_box[1][k] <= bin_box[1][k] for k in range(3))


def test_the_black_box_is_picked_from_where_he_stands(story: Story) -> None:
    assert "B_BOX isReachableBy PATRICK" in story.facts(MYSELF)
    outcome = story.act("PATRICK", PICK, "B_BOX")
    assert len(outcome.frames) == 1 and set(outcome.frames[0].objects) == {"B_BOX"}
    assert outcome.frames[0].agents == {}  # he does not move
    assert story.actors.holding == {"PATRICK": "B_BOX"}
    patrick = story.state("PATRICK").body
    held = story.pose("B_BOX").position
    # in front of him (he faces +y), at hand height, out of his body
    assert held[1] > patrick.position[1] and held[0] == pytest.approx(patrick.position[0])
    assert held[2] == pytest.approx(1.0)
    assert not overlaps(box_of("B_BOX", story.pose("B_BOX")), box_of("PATRICK", patrick))
    assert "B_BOX isOn TABLE" not in story.facts(MYSELF)
    assert "B_BOX isMoving true" in story.facts(MYSELF)


def test_what_he_holds_goes_with_him(story: Story) -> None:
    story.act("PATRICK", PICK, "B_BOX")
    story.worker.tell("PATRICK", "W_BOX")
    story.act("PATRICK", GO_TO, "W_BOX")
    patrick = story.state("PATRICK")
    expected = hand_pose(
        patrick.body, SCENE.agents["PATRICK"], SCENE.entities["B_BOX"], ActionSettings()
    )
    assert story.pose("B_BOX") == expected
    assert story.actors.holding == {"PATRICK": "B_BOX"}
    # he can throw it from there, into the trashbin next to him
    story.act("PATRICK", THROW, "B_BOX", "PINK_TRASHBIN")
    assert "B_BOX isIn PINK_TRASHBIN" in story.facts(MYSELF)


def test_a_standing_spot_taken_by_someone_is_passed_over(story: Story) -> None:
    story.worker.tell("PATRICK", "W_BOX")
    # Bob stands where Patrick would, at the table's edge nearest to the white box
    bob = story.state("BOB")
    moved = AgentState(Pose((0.7, 0.8, 0.875), bob.body.orientation), bob.head, True)
    story.worker.process(Frame(time=7.0, agents={"BOB": moved}))
    story.act("PATRICK", GO_TO, "W_BOX")
    patrick = story.state("PATRICK").body
    assert not overlaps(box_of("PATRICK", patrick), box_of("BOB", moved.body))
    assert patrick.position[0] > 0.8  # at the table's east edge, the next nearest
    assert "W_BOX isReachableBy PATRICK" in story.facts(MYSELF)


def test_on_the_grey_box_he_stands_at_the_table_s_edge_and_can_reach_it(story: Story) -> None:
    # the white box on top of the grey box, in plain view: he shares its place
    story.worker.process(Frame(time=7.0, objects={"W_BOX": Pose((-0.52, -0.12, 1.31))}))
    story.act("PATRICK", GO_TO, "W_BOX")
    patrick = story.state("PATRICK").body
    table = box_of("TABLE", story.pose("TABLE"))
    assert not overlaps(box_of("PATRICK", patrick), table)
    assert patrick.position[1] < table[0][1]  # the south edge, the nearer of two as near
    assert "W_BOX isReachableBy PATRICK" in story.facts(MYSELF)


def test_for_an_object_on_the_floor_he_stands_a_comfortable_reach_from_it(story: Story) -> None:
    on_the_floor = (0.3, -1.2, 0.06)
    story.worker.process(Frame(time=7.0, objects={"B_BOX": Pose(on_the_floor)}))
    story.act("PATRICK", GO_TO, "B_BOX")
    patrick = story.state("PATRICK").body
    assert horizontal(patrick.position, on_the_floor) == pytest.approx(
        ActionSettings().comfortable_reach_m
    )
    assert not overlaps(box_of("PATRICK", patrick), box_of("B_BOX", story.pose("B_BOX")))
    # facing it, on the side he came from
    assert math.degrees(yaw_of(patrick.orientation)) == pytest.approx(
        math.degrees(
            math.atan2(on_the_floor[1] - patrick.position[1], on_the_floor[0] - patrick.position[0])
        )
    )
    assert patrick.position[1] > on_the_floor[1]


# -- what is refused ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("agent", "kind", "obj", "target", "field", "says"),
    [
        ("NOBODY", PICK, "B_BOX", None, "agent", "no agent 'NOBODY'"),
        ("PATRICK", PICK, "GHOST", None, "object", "no entity 'GHOST'"),
        ("PATRICK", GO_TO, "GHOST", None, "object", "no entity 'GHOST'"),
        ("ROBOT", GO_TO, "W_BOX", None, "action", "ROBOT cannot walk"),
        ("PATRICK", PICK, "TABLE", None, "object", "TABLE is not movable"),
        ("PATRICK", PICK, "B_BOX", "PINK_TRASHBIN", "target", "only throw and place take a"),
        ("PATRICK", PLACE, "B_BOX", "TABLE", "object", "PATRICK does not hold B_BOX"),
        ("PATRICK", THROW, "B_BOX", "PINK_TRASHBIN", "object", "PATRICK does not hold B_BOX"),
    ],
)
def test_an_invalid_request_is_refused_naming_the_field(
    story: Story, agent: str, kind: ActionKind, obj: str, target: str | None, field: str, says: str
) -> None:
    with pytest.raises(InvalidAction) as refused:
        story.plan(agent, kind, obj, target)
    assert refused.value.field == field and refused.value.agent == agent
    assert refused.value.action == kind.value
    assert says in refused.value.message
    assert isinstance(refused.value, GeometryError)


@pytest.mark.parametrize(
    ("target", "field", "says"),
    [
        (None, "target", "throw needs a target"),
        ("GREY_BOX", "target", "GREY_BOX is not a container"),
        ("GHOST", "target", "no entity 'GHOST'"),
    ],
)
def test_a_throw_needs_an_open_container(
    story: Story, target: str | None, field: str, says: str
) -> None:
    story.act("PATRICK", PICK, "B_BOX")
    with pytest.raises(InvalidAction) as refused:
        story.plan("PATRICK", THROW, "B_BOX", target)
    assert refused.value.field == field and says in refused.value.message


def test_the_robot_picks_the_black_box_and_places_it_at_the_table_s_edge_before_it(
    story: Story,
) -> None:
    assert "B_BOX isReachableBy ROBOT" in story.facts(MYSELF)
    story.act("ROBOT", PICK, "B_BOX")
    assert story.actors.holding == {"ROBOT": "B_BOX"}
    outcome = story.act("ROBOT", PLACE, "B_BOX", "TABLE")
    assert story.actors.holding == {}
    (frame,) = outcome.frames
    # the point of the table's top nearest to the robot's body centre, the box wholly on it
    assert frame.objects["B_BOX"].position == pytest.approx((-0.25, 0.34, 0.81))
    facts = story.facts(MYSELF)
    assert {"B_BOX isOn TABLE", "B_BOX isReachableBy ROBOT"} <= facts
    assert "B_BOX isReachableBy PATRICK" not in facts


@pytest.mark.parametrize(
    ("target", "says"),
    [
        (None, "place needs a target"),
        ("PINK_TRASHBIN", "PINK_TRASHBIN is a container: throw into it"),
        ("B_BOX", "B_BOX cannot be put on itself"),
        ("GREY_BOX", "no place on GREY_BOX within ROBOT's reach (the nearest is 0.90 m"),
    ],
)
def test_a_place_needs_a_support_within_reach(story: Story, target: str | None, says: str) -> None:
    story.act("ROBOT", PICK, "B_BOX")
    with pytest.raises(InvalidAction) as refused:
        story.plan("ROBOT", PLACE, "B_BOX", target)
    assert refused.value.field == "target"
    assert says in refused.value.message


def test_a_place_taken_by_another_box_is_refused(story: Story) -> None:
    story.act("ROBOT", PICK, "B_BOX")
    assert story.worker.world is not None
    # Bob puts the white box right where the robot would put the black one down
    time = story.worker.world.time + 1
    story.worker.process(Frame(time=time, objects={"W_BOX": Pose((-0.25, 0.34, 0.81))}))
    with pytest.raises(InvalidAction) as refused:
        story.plan("ROBOT", PLACE, "B_BOX", "TABLE")
    assert "the place on TABLE within reach is taken by W_BOX" in refused.value.message
    assert story.actors.holding == {"ROBOT": "B_BOX"}


def test_a_closed_container_takes_nothing(story: Story) -> None:
    story.act("PATRICK", PICK, "B_BOX")
    closed = replace(SCENE.entities["PINK_TRASHBIN"], container=ContainerState.CLOSED)
    scene = replace(SCENE, entities={**SCENE.entities, "PINK_TRASHBIN": closed})
    assert story.worker.world is not None
    request = ActionRequest("PATRICK", THROW, "B_BOX", "PINK_TRASHBIN")
    with pytest.raises(InvalidAction, match="PINK_TRASHBIN is closed"):
        perform(story.worker.world, scene, story.worker.beliefs, story.actors, request)


def test_one_object_at_a_time_and_not_one_in_someone_elses_hand(story: Story) -> None:
    story.act("PATRICK", PICK, "B_BOX")
    with pytest.raises(InvalidAction, match="PATRICK already holds B_BOX") as refused:
        story.plan("PATRICK", PICK, "W_BOX")
    assert refused.value.field == "agent"
    story.actors = replace(story.actors, holding={"BOB": "B_BOX"})
    with pytest.raises(InvalidAction, match="B_BOX is in BOB's hand"):
        story.plan("PATRICK", PICK, "B_BOX")


def test_an_agent_away_cannot_act() -> None:
    story = Story(worker_at("b_patrick_away"))
    with pytest.raises(InvalidAction, match="PATRICK is not here") as refused:
        story.plan("PATRICK", GO_TO, "B_BOX")
    assert refused.value.field == "agent"


def test_he_does_not_walk_to_what_he_knows_he_does_not_know_the_place_of() -> None:
    # Fig. 2: back, Patrick sees the black box is gone from where he left it
    fig2 = paper_scenario("paper-fig2")
    worker = Worker(fig2.scene, MemorySink())
    for frame in fig2.frames():
        worker.process(frame)
    assert "B_BOX hasKnownLocation false" in texts(worker.facts["PATRICK"])
    assert worker.world is not None
    request = ActionRequest("PATRICK", GO_TO, "B_BOX")
    with pytest.raises(InvalidAction, match="PATRICK does not know where B_BOX is") as refused:
        perform(worker.world, fig2.scene, worker.beliefs, Actors(), request)
    assert refused.value.field == "object"


def test_he_does_not_pick_what_he_does_not_know_the_place_of_though_he_reaches_it() -> None:
    # Fig. 2: the black box is within his reach, hidden from him behind the trashbin
    fig2 = paper_scenario("paper-fig2")
    worker = Worker(fig2.scene, MemorySink())
    for frame in fig2.frames():
        worker.process(frame)
    assert "B_BOX isReachableBy PATRICK" in texts(worker.facts[MYSELF])
    assert worker.world is not None
    request = ActionRequest("PATRICK", PICK, "B_BOX")
    with pytest.raises(InvalidAction, match="PATRICK does not know where B_BOX is") as refused:
        perform(worker.world, fig2.scene, worker.beliefs, Actors(), request)
    assert refused.value.field == "object"


# -- holding and perception --------------------------------------------------------------------


def test_a_frame_that_puts_a_held_object_elsewhere_ends_the_hold(story: Story) -> None:
    story.act("PATRICK", PICK, "B_BOX")
    assert story.worker.world is not None
    kept = released(story.actors, story.worker.world, SCENE, ActionSettings())
    assert kept is story.actors  # the object is where his hand is
    story.worker.process(Frame(time=8.0, objects={"B_BOX": Pose((0.22, -0.16, 0.81))}))
    assert story.worker.world is not None
    assert released(story.actors, story.worker.world, SCENE, ActionSettings()).holding == {}


def test_frames_follow_the_worlds_last_one_by_the_time_step(story: Story) -> None:
    assert story.worker.world is not None
    settings = ActionSettings(time_step_s=0.5, settle_frames=2)
    request = ActionRequest("PATRICK", GO_TO, "B_BOX")
    outcome = perform(story.worker.world, SCENE, story.worker.beliefs, Actors(), request, settings)
    assert [f.time for f in outcome.frames] == [6.5, 7.0, 7.5]
    with pytest.raises(ValueError, match="time_step_s"):
        ActionSettings(time_step_s=0.0)
