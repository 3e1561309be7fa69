"""The belief algorithm (the paper's Algorithm 2), step by step, with a fake perception.

The fake: an agent sees whatever lies in front of its head, on the +x side (``x > head.x``).
Patrick standing at the table (``x = 0``) sees the trashbin side (``x = 2``) but not behind the
grey box (``x = -2``); from the back of the room (``x = 3``) he sees neither; from the front
(``x = -5``) everything. Bob and the robot stand at ``x = -10``: they see everything.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry.beliefs import (
    AgentView,
    Algorithm,
    BeliefUpdate,
    agent_view,
    initial_beliefs,
    same_place,
    tell,
    update_beliefs,
)
from geometry.exceptions import GeometryError
from geometry.settings import GeometrySettings
from geometry.types import (
    AgentSpec,
    AgentState,
    BeliefState,
    BoxShape,
    Entity,
    ObjectBelief,
    Pose,
    Scene,
    World,
)

ROBOT, PATRICK, BOB = "ROBOT", "PATRICK", "BOB"
W_BOX, B_BOX = "W_BOX", "B_BOX"


def _entity(eid: str, cls: str, movable: bool) -> Entity:
    return Entity(id=eid, cls=cls, shape=BoxShape((0.2, 0.2, 0.2)), movable=movable)


SCENE = Scene(
    entities={
        "TABLE": _entity("TABLE", "Table", movable=False),
        "GREY_BOX": _entity("GREY_BOX", "Box", movable=False),
        W_BOX: _entity(W_BOX, "Box", movable=True),
        B_BOX: _entity(B_BOX, "Box", movable=True),
    },
    agents={
        ROBOT: AgentSpec(ROBOT, "Robot"),
        PATRICK: AgentSpec(PATRICK, "Human"),
        BOB: AgentSpec(BOB, "Human"),
    },
    robot=ROBOT,
)


def at(x: float, y: float = 0.0) -> Pose:
    return Pose((x, y, 0.8))


TABLE_POSE = at(0.0, 5.0)
GREY_BOX_POSE = at(-1.0, 5.0)
BEHIND_GREY_BOX = at(-2.0)
NEXT_TO_TRASHBIN = at(2.0)
ELSEWHERE_HIDDEN = at(-3.0)

AT_TABLE, AT_BACK, AT_FRONT, FAR = 0.0, 3.0, -5.0, -10.0


def standing(x: float, present: bool = True) -> AgentState:
    return AgentState(body=Pose((x, 0.0, 0.0)), head=Pose((x, 0.0, 1.7)), present=present)


@dataclass
class FrontSight:
    """Sees what is on the +x side of the head; records every question."""

    calls: list[tuple[str, str, Pose, dict[str, Pose]]] = field(default_factory=list)

    def sees_at(
        self,
        agent: str,
        state: AgentState,
        obj: str,
        pose: Pose,
        placements: Mapping[str, Pose],
    ) -> bool:
        self.calls.append((agent, obj, pose, dict(placements)))
        return pose.position[0] > state.head.position[0]

    def sees_all(
        self,
        agent: str,
        state: AgentState,
        objects: Sequence[str],
        placements: Mapping[str, Pose],
    ) -> frozenset[str]:
        return frozenset(
            obj for obj in objects if self.sees_at(agent, state, obj, placements[obj], placements)
        )


class Story:
    """A scenario played frame by frame: the test moves things, then calls ``frame()``."""

    def __init__(self, algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS) -> None:
        self.algorithm = algorithm
        self.sight = FrontSight()
        self.time = 0.0
        self.state: BeliefState = initial_beliefs(SCENE)
        self.objects: dict[str, Pose] = {
            "TABLE": TABLE_POSE,
            "GREY_BOX": GREY_BOX_POSE,
            W_BOX: BEHIND_GREY_BOX,
            B_BOX: NEXT_TO_TRASHBIN,
        }
        self.agents: dict[str, AgentState] = {
            ROBOT: standing(FAR),
            PATRICK: standing(AT_FRONT),
            BOB: standing(FAR),
        }
        self.last: BeliefUpdate | None = None

    def world(self) -> World:
        return World(time=self.time, objects=dict(self.objects), agents=dict(self.agents))

    def frame(self) -> BeliefUpdate:
        self.time += 1.0
        update = update_beliefs(self.state, self.world(), SCENE, self.sight, self.algorithm)
        self.state, self.last = update.state, update
        return update

    def move(self, obj: str, pose: Pose) -> None:
        self.objects[obj] = pose

    def robot_loses(self, obj: str) -> None:
        del self.objects[obj]

    def leave(self, agent: str) -> None:
        self.agents[agent] = standing(FAR, present=False)

    def stand(self, agent: str, x: float) -> None:
        self.agents[agent] = standing(x)

    def tell(self, agent: str, obj: str) -> None:
        self.state = tell(self.state, agent, obj, self.world())

    def belief(self, agent: str, obj: str) -> ObjectBelief:
        return self.state.agents[agent].objects[obj]

    def view(self, agent: str) -> AgentView:
        assert self.last is not None
        return self.last.views[agent]

    def everyone_shares_everything(self) -> None:
        """Fig. 1(a): everyone in front of the table, sees and shares every object."""
        self.frame()
        for agent in (PATRICK, BOB):
            for obj in (W_BOX, B_BOX):
                assert self.belief(agent, obj) == ObjectBelief(True, None)


# -- the paper's table: the four cases, for Patrick and the (white) box -------------------------


def test_patrick_does_not_know_where_a_box_he_never_saw_is() -> None:
    story = Story()
    story.stand(PATRICK, AT_TABLE)  # behind the grey box is out of his sight
    story.frame()

    assert story.belief(ROBOT, W_BOX).position_known
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=False)
    assert W_BOX not in story.view(PATRICK).placements
    assert W_BOX in story.view(PATRICK).unknown


def test_patrick_and_the_robot_believe_the_same_position() -> None:
    story = Story()
    story.frame()

    assert story.belief(ROBOT, W_BOX).position_known
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert not story.belief(PATRICK, W_BOX).has_distinct_position
    assert story.view(PATRICK).placements[W_BOX] == BEHIND_GREY_BOX
    assert story.view(PATRICK).unknown == frozenset()


def test_patrick_believes_another_position_known_to_the_robot() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)  # sees neither place
    story.frame()

    assert story.belief(ROBOT, W_BOX).position_known
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, NEXT_TO_TRASHBIN)
    assert story.view(PATRICK).placements[W_BOX] == NEXT_TO_TRASHBIN
    assert story.view(ROBOT).placements[W_BOX] == BEHIND_GREY_BOX


def test_patrick_believes_a_position_the_robot_does_not_know() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.robot_loses(W_BOX)  # Bob hides it while everyone watches; the robot can't track it
    story.frame()

    assert not story.belief(ROBOT, W_BOX).position_known
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    # the robot doesn't know what Patrick believes: no facts, but not "he doesn't know" either
    assert W_BOX not in story.view(PATRICK).placements
    assert W_BOX not in story.view(PATRICK).unknown
    assert W_BOX in story.view(ROBOT).unknown


def test_patrick_shares_the_position_the_robot_finds_again() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.robot_loses(W_BOX)
    story.frame()
    story.move(W_BOX, ELSEWHERE_HIDDEN)
    story.stand(PATRICK, AT_TABLE)
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert story.view(PATRICK).placements[W_BOX] == ELSEWHERE_HIDDEN


def test_a_box_the_robot_loses_while_patrick_is_away_stays_where_he_left_it() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.robot_loses(W_BOX)
    story.stand(PATRICK, AT_TABLE)
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, BEHIND_GREY_BOX)
    assert story.view(PATRICK).placements[W_BOX] == BEHIND_GREY_BOX


# -- the three return cases ----------------------------------------------------------------------


def test_returning_patrick_who_sees_the_new_position_shares_it() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, NEXT_TO_TRASHBIN)  # Bob moves it
    story.stand(PATRICK, AT_TABLE)  # sees the trashbin side, not behind the grey box
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert story.view(PATRICK).placements[W_BOX] == NEXT_TO_TRASHBIN


def test_returning_patrick_who_sees_the_old_place_empty_knows_he_does_not_know() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_TABLE)  # sees the old place, not the new one
    first = story.frame()

    # the paper's order: this frame's facts are computed before he notices
    assert first.views[PATRICK].placements[W_BOX] == NEXT_TO_TRASHBIN
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=False)
    # ... which shows in the view of the state at once, and in the next frame
    assert W_BOX in agent_view(story.state, PATRICK, story.world(), SCENE).unknown
    story.frame()
    assert W_BOX not in story.view(PATRICK).placements
    assert W_BOX in story.view(PATRICK).unknown


def test_returning_patrick_who_sees_neither_place_keeps_his_false_belief() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)
    for _ in range(3):
        story.frame()
        assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, NEXT_TO_TRASHBIN)
        assert story.view(PATRICK).placements[W_BOX] == NEXT_TO_TRASHBIN


def test_a_false_belief_ends_when_the_new_position_comes_into_sight() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)
    story.frame()
    story.stand(PATRICK, AT_FRONT)  # walks round: now sees behind the grey box
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert story.view(PATRICK).placements[W_BOX] == BEHIND_GREY_BOX


def test_a_false_belief_ends_when_the_old_place_comes_into_sight() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)
    story.frame()
    story.stand(PATRICK, AT_TABLE)
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=False)


def test_a_box_that_did_not_move_while_patrick_was_away_is_still_shared() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, BEHIND_GREY_BOX)  # the snapshot
    story.stand(PATRICK, AT_BACK)  # can't see it, but it is where he left it
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    story.move(W_BOX, ELSEWHERE_HIDDEN)  # moved before his eyes: he follows it
    story.frame()
    assert story.view(PATRICK).placements[W_BOX] == ELSEWHERE_HIDDEN


def test_a_box_perception_sees_jitter_while_patrick_is_away_is_still_shared() -> None:
    """Perception's noise is no move: the box perceived a few millimetres (and a degree) off
    where he left it is where he left it; moved by more than the tolerance, it is not."""
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    x, y, z = BEHIND_GREY_BOX.position
    jittered = Pose(
        (x + 0.004, y - 0.003, z),
        (0.0, 0.0, math.sin(math.radians(0.5)), math.cos(math.radians(0.5))),
    )
    story.move(W_BOX, jittered)
    story.stand(PATRICK, AT_BACK)  # can't see it
    story.frame()
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert story.view(PATRICK).placements[W_BOX] == jittered


@pytest.mark.parametrize(
    "moved",
    [
        Pose((-2.0 + 0.03, 0.0, 0.8)),  # 3 cm: past same_place_m
        Pose((-2.0, 0.0, 0.8), (0.0, 0.0, math.sin(math.radians(5)), math.cos(math.radians(5)))),
    ],
    ids=["moved 3 cm", "turned 10 degrees"],
)
def test_a_box_moved_or_turned_past_the_noise_while_patrick_is_away_is_a_false_belief(
    moved: Pose,
) -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, moved)
    story.stand(PATRICK, AT_BACK)
    story.frame()
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, BEHIND_GREY_BOX)


def test_what_counts_as_the_same_place_is_the_settings() -> None:
    here = Pose((1.0, 2.0, 0.8))
    near = Pose((1.0, 2.015, 0.8))
    assert same_place(here, here, GeometrySettings())
    assert same_place(here, near, GeometrySettings())
    assert not same_place(here, near, GeometrySettings(same_place_m=0.01))
    assert not same_place(here, None, GeometrySettings())  # the robot does not know


def test_a_present_agent_with_a_false_belief_does_not_follow_later_moves() -> None:
    """Algorithm 2 only resolves a distinct belief by sight (or by telling)."""
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)
    story.frame()
    story.move(W_BOX, ELSEWHERE_HIDDEN)
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, NEXT_TO_TRASHBIN)


def test_the_place_check_sees_the_other_objects_where_the_agent_believes_them() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.move(B_BOX, at(2.5))
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.move(B_BOX, ELSEWHERE_HIDDEN)
    story.stand(PATRICK, AT_BACK)
    story.sight.calls.clear()
    story.frame()

    place_checks = [
        placements
        for agent, obj, pose, placements in story.sight.calls
        if agent == PATRICK and obj == W_BOX and pose == NEXT_TO_TRASHBIN
    ]
    assert place_checks == [
        {
            "TABLE": TABLE_POSE,
            "GREY_BOX": GREY_BOX_POSE,
            W_BOX: NEXT_TO_TRASHBIN,
            B_BOX: at(2.5),  # Patrick's belief, not the robot's
        }
    ]


# -- appearance, telling -------------------------------------------------------------------------


def test_a_box_brought_in_while_patrick_was_away_is_unknown_to_him() -> None:
    story = Story()
    story.robot_loses(B_BOX)  # not there yet
    story.frame()
    story.leave(PATRICK)
    story.frame()
    story.move(B_BOX, BEHIND_GREY_BOX)  # Bob brings it in
    story.stand(PATRICK, AT_TABLE)
    story.frame()

    assert story.belief(PATRICK, B_BOX) == ObjectBelief(position_known=False)
    assert B_BOX in story.view(PATRICK).unknown
    assert B_BOX not in story.view(PATRICK).placements


def test_a_box_patrick_saw_before_leaving_is_not_made_unknown_on_his_return() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.stand(PATRICK, AT_BACK)
    story.frame()

    assert story.belief(PATRICK, W_BOX).position_known


def test_telling_ends_a_false_belief() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)
    story.frame()
    story.tell(PATRICK, W_BOX)  # contradict

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert agent_view(story.state, PATRICK, story.world(), SCENE).placements[W_BOX] == (
        BEHIND_GREY_BOX
    )
    story.frame()
    assert story.view(PATRICK).placements[W_BOX] == BEHIND_GREY_BOX


def test_telling_ends_a_lack_of_belief() -> None:
    story = Story()
    story.stand(PATRICK, AT_TABLE)
    story.frame()
    assert not story.belief(PATRICK, W_BOX).position_known
    story.tell(PATRICK, W_BOX)  # inform

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(position_known=True)
    assert W_BOX in story.state.agents[PATRICK].seen
    story.frame()
    assert story.view(PATRICK).placements[W_BOX] == BEHIND_GREY_BOX
    assert story.view(PATRICK).unknown == frozenset()


def test_a_told_box_is_not_made_unknown_when_patrick_comes_back() -> None:
    story = Story()
    story.stand(PATRICK, AT_TABLE)
    story.frame()
    story.tell(PATRICK, W_BOX)
    story.leave(PATRICK)
    story.frame()
    story.stand(PATRICK, AT_TABLE)
    story.frame()

    assert story.belief(PATRICK, W_BOX).position_known


def test_telling_an_absent_agent_gives_him_the_current_position_only() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.frame()
    story.tell(PATRICK, W_BOX)  # on the phone
    story.move(W_BOX, ELSEWHERE_HIDDEN)
    story.frame()

    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, NEXT_TO_TRASHBIN)


def test_telling_what_the_robot_does_not_know_is_refused() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.robot_loses(W_BOX)
    story.frame()
    with pytest.raises(GeometryError, match="does not know"):
        story.tell(PATRICK, W_BOX)
    with pytest.raises(GeometryError, match="CAROL"):
        story.tell("CAROL", B_BOX)
    with pytest.raises(GeometryError, match="TABLE"):
        story.tell(PATRICK, "TABLE")


# -- Algorithm 1, several agents, the robot's own view, purity ----------------------------------


def test_with_the_simple_algorithm_a_returning_agent_knows_everything() -> None:
    story = Story(Algorithm.SIMPLE)
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.frame()
    story.leave(PATRICK)
    story.frame()
    assert story.last is not None and PATRICK not in story.last.views
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_BACK)
    update = story.frame()

    assert update.views[PATRICK].placements == update.views[ROBOT].placements
    assert update.views[PATRICK].placements[W_BOX] == BEHIND_GREY_BOX
    assert update.views[PATRICK].unknown == update.views[ROBOT].unknown
    assert update.state.agents[PATRICK].objects == initial_beliefs(SCENE).agents[PATRICK].objects


def test_bob_present_all_along_follows_the_moves_patrick_misses() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.stand(BOB, AT_BACK)  # Bob can't see the boxes from there, but he was there
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.move(B_BOX, ELSEWHERE_HIDDEN)
    story.frame()
    story.stand(PATRICK, AT_BACK)
    story.frame()

    assert story.belief(BOB, W_BOX) == ObjectBelief(position_known=True)
    assert story.view(BOB).placements[W_BOX] == BEHIND_GREY_BOX
    assert story.view(BOB).placements[B_BOX] == ELSEWHERE_HIDDEN
    assert story.belief(PATRICK, W_BOX) == ObjectBelief(True, NEXT_TO_TRASHBIN)
    assert story.belief(PATRICK, B_BOX) == ObjectBelief(True, NEXT_TO_TRASHBIN)


def test_views_are_given_for_present_agents_and_the_robot() -> None:
    story = Story()
    story.everyone_shares_everything()
    story.leave(BOB)
    update = story.frame()

    assert set(update.views) == {ROBOT, PATRICK}
    assert update.views[ROBOT].placements == story.objects
    assert update.views[PATRICK].placements["TABLE"] == TABLE_POSE


def test_the_robot_knows_it_does_not_know_only_what_it_has_located_before() -> None:
    story = Story()
    story.robot_loses(B_BOX)  # never perceived
    story.frame()
    assert story.view(ROBOT).unknown == frozenset()
    story.robot_loses(W_BOX)
    story.frame()

    assert story.view(ROBOT).unknown == {W_BOX}
    assert W_BOX not in story.view(ROBOT).placements


def test_the_update_leaves_the_previous_state_untouched_and_is_repeatable() -> None:
    story = Story()
    story.move(W_BOX, NEXT_TO_TRASHBIN)
    story.everyone_shares_everything()
    story.leave(PATRICK)
    story.frame()
    story.move(W_BOX, BEHIND_GREY_BOX)
    story.stand(PATRICK, AT_TABLE)
    previous, world = story.state, story.world()
    snapshot = copy.deepcopy(previous)

    first = update_beliefs(previous, world, SCENE, FrontSight())
    second = update_beliefs(previous, world, SCENE, FrontSight())

    assert previous == snapshot
    assert first == second
    assert first.state != previous


def test_telling_leaves_the_previous_state_untouched() -> None:
    story = Story()
    story.stand(PATRICK, AT_TABLE)
    story.frame()
    previous = story.state
    snapshot = copy.deepcopy(previous)
    told = tell(previous, PATRICK, W_BOX, story.world())

    assert previous == snapshot
    assert told != previous


def test_an_agent_missing_from_the_previous_state_starts_from_scratch() -> None:
    story = Story()
    update = update_beliefs(BeliefState(agents={}), story.world(), SCENE, FrontSight())

    assert (
        update.state
        == update_beliefs(initial_beliefs(SCENE), story.world(), SCENE, FrontSight()).state
    )


# -- invariants, with a random visibility oracle -------------------------------------------------

PLACES = (at(-2.0), at(-1.0), at(1.0), at(2.0))
STANCES = (0, 1, 2)
HUMANS = (PATRICK, BOB)
MOVABLE = (W_BOX, B_BOX)
KINDS = ("leave", "stand", "move", "lose", "tell", "stay")


@dataclass
class Oracle:
    """Sees (agent, place, stance) if listed; the stance is the head's x."""

    visible: frozenset[tuple[str, int, int]]

    def sees_at(
        self,
        agent: str,
        state: AgentState,
        obj: str,
        pose: Pose,
        placements: Mapping[str, Pose],
    ) -> bool:
        assert placements.get(obj) == pose  # the object itself is where it is asked about
        return (agent, PLACES.index(pose), int(state.head.position[0])) in self.visible

    def sees_all(
        self,
        agent: str,
        state: AgentState,
        objects: Sequence[str],
        placements: Mapping[str, Pose],
    ) -> frozenset[str]:
        return frozenset(
            obj for obj in objects if self.sees_at(agent, state, obj, placements[obj], placements)
        )


def _check_invariants(previous: BeliefState, world: World, update: BeliefUpdate) -> None:
    present = {a for a in HUMANS if world.agents[a].present}
    assert set(update.views) == present | {ROBOT}
    assert update.views[ROBOT].placements == world.objects
    for agent in HUMANS:
        before, after = previous.agents[agent], update.state.agents[agent]
        for obj in MOVABLE:
            belief = after.objects[obj]
            if not belief.position_known:
                assert belief.distinct_position is None
            if agent not in present:
                if not before.present:
                    assert after == before  # an absent agent notices nothing
                continue
            view = update.views[agent]
            assert belief.distinct_position is None or belief.distinct_position != (
                world.objects.get(obj)
            )
            if obj in view.unknown:
                assert obj not in view.placements
            if belief.position_known and belief.distinct_position is None:
                assert view.placements.get(obj) == world.objects.get(obj)
                assert obj not in view.unknown


@settings(max_examples=300, deadline=None)
@given(
    visible=st.frozensets(
        st.tuples(st.sampled_from(HUMANS), st.integers(0, 3), st.sampled_from(STANCES))
    ),
    steps=st.lists(
        st.tuples(
            st.sampled_from(KINDS),
            st.sampled_from(HUMANS),
            st.sampled_from(MOVABLE),
            st.integers(0, 3),
        ),
        max_size=25,
    ),
)
def test_invariants_hold_whatever_the_agents_see_and_do(
    visible: frozenset[tuple[str, int, int]], steps: list[tuple[str, str, str, int]]
) -> None:
    oracle = Oracle(visible)
    objects: dict[str, Pose] = {W_BOX: PLACES[0], B_BOX: PLACES[3]}
    agents = {ROBOT: standing(0.0), PATRICK: standing(0.0), BOB: standing(1.0)}
    state = initial_beliefs(SCENE)
    for time, (kind, agent, obj, n) in enumerate(steps):
        world = World(time=float(time), objects=dict(objects), agents=dict(agents))
        if kind == "leave":
            agents[agent] = standing(0.0, present=False)
        elif kind == "stand":
            agents[agent] = standing(float(n % len(STANCES)))
        elif kind == "move":
            objects[obj] = PLACES[n]
        elif kind == "lose":
            objects.pop(obj, None)
        elif kind == "tell":
            if obj in world.objects:
                state = tell(state, agent, obj, world)
            else:
                with pytest.raises(GeometryError):
                    tell(state, agent, obj, world)
        world = World(time=float(time), objects=dict(objects), agents=dict(agents))
        snapshot = copy.deepcopy(state)
        update = update_beliefs(state, world, SCENE, oracle)
        assert state == snapshot
        assert update == update_beliefs(state, world, SCENE, oracle)
        _check_invariants(state, world, update)
        simple = update_beliefs(state, world, SCENE, oracle, Algorithm.SIMPLE)
        for view in simple.views.values():
            assert view.placements == world.objects
        state = update.state
