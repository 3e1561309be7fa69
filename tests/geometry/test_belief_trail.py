"""Each agent's believed pose of each object, as the paper's cases, and the trail of the last
one believed (what a lack of belief is drawn at)."""

from __future__ import annotations

from contracts.chains import Chain
from geometry.belief_trail import (
    BeliefKind,
    BeliefTrail,
    believed,
    believed_by,
    believers,
    unknown_pairs,
)
from geometry.types import (
    AgentBeliefs,
    AgentSpec,
    BeliefState,
    BoxShape,
    Entity,
    ObjectBelief,
    Pose,
    Scene,
    World,
)

BOX = BoxShape((0.1, 0.1, 0.1))
SCENE = Scene(
    entities={
        "TABLE": Entity("TABLE", "Table", BoxShape((1.0, 1.0, 0.7)), movable=False),
        "W_BOX": Entity("W_BOX", "Box", BOX, movable=True),
    },
    agents={"ROBOT": AgentSpec("ROBOT", "Robot"), "PATRICK": AgentSpec("PATRICK", "Human")},
    robot="ROBOT",
)
HERE = Pose((0.1, 0.2, 0.8))
THERE = Pose((-0.3, 0.1, 0.8))


def world(*, located: bool = True) -> World:
    objects = {"TABLE": Pose((0.0, 0.0, 0.35))}
    if located:
        objects["W_BOX"] = HERE
    return World(time=0.0, objects=objects, agents={})


def state(belief: ObjectBelief) -> BeliefState:
    return BeliefState(agents={"PATRICK": AgentBeliefs(present=True, objects={"W_BOX": belief})})


def test_the_four_cases_and_the_robot_s_own() -> None:
    shared = state(ObjectBelief(position_known=True))
    distinct = state(ObjectBelief(position_known=True, distinct_position=THERE))
    unknown = state(ObjectBelief(position_known=False))

    assert believed(shared, world(), SCENE, "PATRICK", "W_BOX").kind is BeliefKind.SHARED
    assert believed(shared, world(), SCENE, "PATRICK", "W_BOX").pose == HERE
    assert believed(distinct, world(), SCENE, "PATRICK", "W_BOX").pose == THERE
    assert believed(unknown, world(), SCENE, "PATRICK", "W_BOX").pose is None
    lost = believed(shared, world(located=False), SCENE, "PATRICK", "W_BOX")
    assert lost.kind is BeliefKind.UNLOCATED  # he believes a place the robot does not know
    robot = believed(shared, world(), SCENE, "ROBOT", "W_BOX")
    assert (robot.kind, robot.pose) == (BeliefKind.PERCEIVED, HERE)


def test_the_trail_keeps_the_last_pose_believed_once_it_is_unknown() -> None:
    trail = BeliefTrail()
    trail.observe(state(ObjectBelief(position_known=True, distinct_position=THERE)), world(), SCENE)
    trail.observe(state(ObjectBelief(position_known=False)), world(), SCENE)

    assert trail.last(("PATRICK",), "W_BOX") == THERE
    assert trail.last((), "W_BOX") == HERE  # the robot's
    trail.clear()
    assert trail.last(("PATRICK",), "W_BOX") is None


CASES = [
    (ObjectBelief(position_known=True), True),
    (ObjectBelief(position_known=True, distinct_position=THERE), True),
    (ObjectBelief(position_known=False), True),
    (ObjectBelief(position_known=True), False),
    (ObjectBelief(position_known=False), False),
]


def test_the_trail_and_the_unknown_pairs_follow_believed_in_every_case() -> None:
    for belief, located in CASES:
        states = [state(belief), BeliefState(agents={})]  # the second: no beliefs for PATRICK
        for current in states:
            here = world(located=located)
            trail = BeliefTrail()
            trail.observe(current, here, SCENE)
            for agent in SCENE.agents:
                expected = believed(current, here, SCENE, agent, "W_BOX")
                chain = () if agent == SCENE.robot else (agent,)
                assert trail.last(chain, "W_BOX") == expected.pose, (belief, located, agent)
            assert list(unknown_pairs(current, here, SCENE)) == [
                (() if agent == SCENE.robot else (agent,), "W_BOX")
                for agent in SCENE.agents
                if believed(current, here, SCENE, agent, "W_BOX").kind is BeliefKind.UNKNOWN
            ], (belief, located)


def test_a_chain_s_belief_is_read_and_trailed_as_an_agent_s() -> None:
    first = state(ObjectBelief(position_known=True))  # Patrick shares the robot's belief
    chain: Chain = ("PATRICK", "BOB")
    # the robot believes Patrick believes Bob believes the box elsewhere, then does not know
    before = {chain: AgentBeliefs(True, {"W_BOX": ObjectBelief(True, THERE)})}
    after = {chain: AgentBeliefs(True, {"W_BOX": ObjectBelief(False)})}
    trail = BeliefTrail()
    trail.observe(first, world(), SCENE, before)
    trail.observe(first, world(), SCENE, after)

    assert [c for c, _ in believers(first, SCENE, after)] == [(), ("PATRICK",), chain]
    distinct = believed_by(chain, before[chain], world(), "W_BOX")
    assert (distinct.kind, distinct.pose) == (BeliefKind.DISTINCT, THERE)
    assert believed_by(chain, after[chain], world(), "W_BOX").kind is BeliefKind.UNKNOWN
    assert believed_by((), None, world(), "W_BOX").kind is BeliefKind.PERCEIVED
    assert trail.last(chain, "W_BOX") == THERE  # where it was last believed
    assert trail.last(("PATRICK",), "W_BOX") == HERE
    assert list(unknown_pairs(first, world(), SCENE, after)) == [(chain, "W_BOX")]
