"""The belief algorithm's perception through ray casting: asking about many objects at once
answers as asking about each."""

from __future__ import annotations

from geometry.relations.perspective import VisibilityPerception
from geometry.sight.raycast import NumpyRayCaster
from geometry.sight.visibility import Visibility
from geometry.types import AgentSpec, AgentState, BoxShape, Entity, Pose, Scene

CUBE = BoxShape((0.2, 0.2, 0.2))
SCENE = Scene(
    entities={
        "FRONT": Entity("FRONT", "Box", CUBE, movable=True),
        "HIDDEN": Entity("HIDDEN", "Box", CUBE, movable=True),
        "BEHIND": Entity("BEHIND", "Box", CUBE, movable=True),
        "WALL": Entity("WALL", "Wall", BoxShape((0.2, 1.0, 1.0)), movable=False),
    },
    agents={"PATRICK": AgentSpec("PATRICK", "Human"), "ROBOT": AgentSpec("ROBOT", "Robot")},
    robot="ROBOT",
)
PLACEMENTS = {
    "FRONT": Pose((2.0, 1.5, 1.6)),
    "WALL": Pose((3.0, 0.0, 1.6)),
    "HIDDEN": Pose((4.0, 0.0, 1.6)),  # behind the wall
    "BEHIND": Pose((-2.0, 0.0, 1.6)),  # behind Patrick's back
}
PATRICK = AgentState(body=Pose((0.0, 0.0, 0.875)), head=Pose((0.1, 0.0, 1.6)))
ROBOT = AgentState(body=Pose((-5.0, 5.0, 0.65)), head=Pose((-5.0, 5.0, 1.2)))


def perception() -> VisibilityPerception:
    visibility = Visibility(caster=NumpyRayCaster)
    visibility.prepare(PLACEMENTS, SCENE, {"PATRICK": PATRICK, "ROBOT": ROBOT})
    return VisibilityPerception(visibility)


def test_many_objects_asked_at_once_answer_as_each_asked_alone() -> None:
    objects = ["BEHIND", "FRONT", "HIDDEN"]
    together = perception().sees_all("PATRICK", PATRICK, objects, PLACEMENTS)
    alone = perception()
    one_by_one = {
        o for o in objects if alone.sees_at("PATRICK", PATRICK, o, PLACEMENTS[o], PLACEMENTS)
    }
    assert together == one_by_one == {"FRONT"}


def test_objects_elsewhere_are_seen_with_the_placements_asked_about() -> None:
    moved = {**PLACEMENTS, "HIDDEN": Pose((2.0, -1.5, 1.6))}  # where Patrick believes it is
    assert perception().sees_all("PATRICK", PATRICK, ["HIDDEN"], moved) == {"HIDDEN"}


def test_asking_about_nothing_sees_nothing() -> None:
    assert perception().sees_all("PATRICK", PATRICK, [], PLACEMENTS) == frozenset()


def test_an_agent_asked_after_another_sees_what_it_sees_when_asked_first() -> None:
    # the robot's question casts everyone's rays at once: Patrick's answers come from that batch
    objects = ["BEHIND", "FRONT", "HIDDEN"]
    after = perception()
    robot_sees = after.sees_all("ROBOT", ROBOT, objects, PLACEMENTS)
    patrick_after = after.sees_all("PATRICK", PATRICK, objects, PLACEMENTS)
    first = perception()
    patrick_first = first.sees_all("PATRICK", PATRICK, objects, PLACEMENTS)
    assert patrick_after == patrick_first == {"FRONT"}
    assert robot_sees == first.sees_all("ROBOT", ROBOT, objects, PLACEMENTS)


def test_an_agent_asked_in_another_state_is_answered_for_that_state() -> None:
    # Patrick turned round since the batch was cast for everyone: he now faces what was behind
    turned = AgentState(body=PATRICK.body, head=Pose((0.1, 0.0, 1.6), (0.0, 0.0, 1.0, 0.0)))
    objects = ["BEHIND", "FRONT", "HIDDEN"]
    asked = perception()
    asked.sees_all("ROBOT", ROBOT, objects, PLACEMENTS)
    assert asked.sees_all("PATRICK", turned, objects, PLACEMENTS) == {"BEHIND"}
