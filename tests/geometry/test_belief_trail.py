"""Each agent's believed pose of each object, as the paper's cases, and the trail of the last
one believed (what a lack of belief is drawn at)."""

from __future__ import annotations

from collections.abc import Mapping

from hypothesis import given, settings
from hypothesis import strategies as st

from contracts.chains import Chain
from geometry.belief_trail import (
    BeliefKind,
    BeliefTrail,
    believed,
    believed_by,
    believers,
    unknown_pairs,
)
from geometry.beliefs import tell
from geometry.nested_beliefs import ChainBeliefs, chains_of, initial_chain_beliefs, update_chains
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
from tests.geometry.test_beliefs import MOVABLE, PLACES, ROBOT, Oracle, standing
from tests.geometry.test_beliefs import SCENE as NESTED_SCENE
from tests.geometry.test_nested_beliefs import _step, stories, visibilities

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
NESTED = NESTED_SCENE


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


def _walked(
    frames: list[tuple[BeliefState, World, dict[Chain, AgentBeliefs]]], scene: Scene
) -> tuple[dict[tuple[Chain, str], Pose], dict[tuple[Chain, str], Pose]]:
    """Every pair walked over every frame from :func:`believed_by` (the definition): the last
    pose believed of each pair, and the unknown pairs of the last frame at theirs."""
    last: dict[tuple[Chain, str], Pose] = {}
    movable = [eid for eid, entity in scene.entities.items() if entity.movable]
    for state, here, deeper in frames:
        for chain, beliefs in believers(state, scene, deeper):
            for obj in movable:
                pose = believed_by(chain, beliefs, here, obj).pose
                if pose is not None:
                    last[chain, obj] = pose
    state, here, deeper = frames[-1]
    unknown = {
        pair: last[pair] for pair in unknown_pairs(state, here, scene, deeper) if pair in last
    }
    return last, unknown


@settings(max_examples=150, deadline=None)
@given(visible=visibilities, steps=stories, depth=st.integers(1, 3))
def test_the_trail_follows_a_story_as_walking_every_pair_does(
    visible: frozenset[tuple[str, int, int]], steps: list[tuple[str, str, str, int]], depth: int
) -> None:
    # objects move and are lost, agents leave and come back, chains diverge (false beliefs,
    # lacks of belief) and reconverge (seen again, told): the trail, folding only what changed
    # frame to frame, answers as walking every (believer, object) pair of every frame does
    oracle = Oracle(visible)
    objects: dict[str, Pose] = {MOVABLE[0]: PLACES[0], MOVABLE[1]: PLACES[3]}
    agents = {ROBOT: standing(0.0), "PATRICK": standing(0.0), "BOB": standing(1.0)}
    chains = initial_chain_beliefs(NESTED)
    trail = BeliefTrail()
    frames: list[tuple[BeliefState, World, dict[Chain, AgentBeliefs]]] = []
    snapshots: list[tuple[Mapping[tuple[Chain, str], Pose], dict[tuple[Chain, str], Pose]]] = []
    for time, (kind, agent, obj, n) in enumerate(steps):
        _step(kind, agent, obj, n, objects, agents)
        here = World(time=float(time), objects=dict(objects), agents=dict(agents))
        if kind == "tell" and obj in here.objects:
            chains = ChainBeliefs(tell(chains.first, agent, obj, here), chains.deeper)
        else:
            chains = update_chains(chains, here, NESTED, oracle, depth=depth).state
        deeper = dict(chains.deeper)
        frames.append((chains.first, here, deeper))
        trail.observe(chains.first, here, NESTED, deeper)
        last, unknown = _walked(frames, NESTED)
        for chain in chains_of(NESTED, depth):
            for thing in MOVABLE:
                assert trail.last(chain, thing) == last.get((chain, thing)), (time, chain, thing)
        now = trail.unknown_last()
        assert dict(now) == unknown, time
        assert len(now) == len(unknown) and all(now[pair] == unknown[pair] for pair in unknown)
        snapshots.append((now, unknown))
    # the timeline's earlier moments are as they were then
    for then, expected in snapshots:
        assert dict(then) == expected


def test_a_shared_belief_the_robot_cannot_place_keeps_the_last_pose_believed() -> None:
    distinct = state(ObjectBelief(position_known=True, distinct_position=THERE))
    shared = state(ObjectBelief(position_known=True))
    unknown = state(ObjectBelief(position_known=False))
    trail = BeliefTrail()
    trail.observe(distinct, world(), SCENE)
    trail.observe(shared, world(located=False), SCENE)  # the robot has lost it meanwhile
    assert trail.last(("PATRICK",), "W_BOX") == THERE  # not where the robot last saw it
    trail.observe(shared, world(), SCENE)  # found again: he shares that
    assert trail.last(("PATRICK",), "W_BOX") == HERE
    trail.observe(shared, world(located=False), SCENE)
    trail.observe(unknown, world(located=False), SCENE)
    assert dict(trail.unknown_last()) == {((), "W_BOX"): HERE, (("PATRICK",), "W_BOX"): HERE}
