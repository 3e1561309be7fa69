"""Planning "clean the table" over hand-made belief snapshots: who does what, and when the robot
speaks."""

from __future__ import annotations

import pytest

from clients.beliefs import Knowledge
from clients.errors import NoPlan, UnknownAgent
from clients.planner import ActionKind, CleanTheTable, SharedPlan, SocialRules, plan
from tests.clients.planner.beliefs import BIN, BOB, PATRICK, ROBOT, TABLE, snapshot


def clean(*objects: str, agents: tuple[str, ...] = (ROBOT, PATRICK)) -> CleanTheTable:
    return CleanTheTable(agents=agents, table=TABLE, container=BIN, objects=objects)


def lines(shared: SharedPlan) -> list[str]:
    return [str(action) for action in shared.actions]


def test_the_robot_takes_what_it_reaches_when_human_effort_costs_more() -> None:
    beliefs = snapshot(("W_BOX",), reaches={ROBOT: {"W_BOX"}, PATRICK: {"W_BOX"}})

    spare_the_human = plan(beliefs, clean("W_BOX"), SocialRules(robot_effort=1, human_effort=2))
    spare_the_robot = plan(beliefs, clean("W_BOX"), SocialRules(robot_effort=2, human_effort=1))

    assert lines(spare_the_human) == ["pick(ROBOT, W_BOX)", f"throw(ROBOT, W_BOX, {BIN})"]
    assert lines(spare_the_robot) == ["pick(PATRICK, W_BOX)", f"throw(PATRICK, W_BOX, {BIN})"]


def test_with_costly_speech_an_allocation_without_communication_is_preferred() -> None:
    # Patrick believes the white box is elsewhere; both reach it, his effort is the cheaper
    beliefs = snapshot(
        ("W_BOX",),
        reaches={ROBOT: {"W_BOX"}, PATRICK: {"W_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.DISTINCT}},
    )
    talkative = SocialRules(robot_effort=1.5, human_effort=1, speech=0.5)
    quiet = SocialRules(robot_effort=1.5, human_effort=1, speech=5)

    assert lines(plan(beliefs, clean("W_BOX"), talkative)) == [
        "contradict(ROBOT, PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        f"throw(PATRICK, W_BOX, {BIN})",
    ]
    assert lines(plan(beliefs, clean("W_BOX"), quiet)) == [
        "pick(ROBOT, W_BOX)",
        f"throw(ROBOT, W_BOX, {BIN})",
    ]


def test_the_human_who_shares_the_robot_s_belief_is_chosen_over_one_who_would_need_telling() -> (
    None
):
    beliefs = snapshot(
        ("W_BOX",),
        humans=(BOB, PATRICK),
        reaches={PATRICK: {"W_BOX"}, BOB: {"W_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.DISTINCT}},
    )

    shared = plan(beliefs, clean("W_BOX", agents=(ROBOT, PATRICK, BOB)))

    assert lines(shared) == ["pick(BOB, W_BOX)", f"throw(BOB, W_BOX, {BIN})"]


def test_a_shared_belief_adds_no_communication() -> None:
    beliefs = snapshot(("W_BOX",), reaches={PATRICK: {"W_BOX"}})

    shared = plan(beliefs, clean("W_BOX"))

    assert lines(shared) == ["pick(PATRICK, W_BOX)", f"throw(PATRICK, W_BOX, {BIN})"]
    assert shared.causal_links == ()
    assert shared.cost == SocialRules().human_effort * 2


def test_an_unknown_position_is_informed_just_before_the_first_action_that_needs_it() -> None:
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        reaches={PATRICK: {"W_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.UNKNOWN}},
    )

    shared = plan(beliefs, clean("W_BOX", "B_BOX"))

    # W_BOX first: he reaches it where he stands, and walks once, to B_BOX, afterwards
    assert lines(shared) == [
        "inform(ROBOT, PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        f"throw(PATRICK, W_BOX, {BIN})",
        "go_to(PATRICK, B_BOX)",
        "pick(PATRICK, B_BOX)",
        f"throw(PATRICK, B_BOX, {BIN})",
    ]
    assert shared.causal_links == ((0, 1),)
    assert shared.steps[1].after == (0,)


def test_the_robot_is_never_told_what_it_knows() -> None:
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        reaches={ROBOT: {"B_BOX", "W_BOX"}},
        knows={PATRICK: {"B_BOX": Knowledge.UNKNOWN, "W_BOX": Knowledge.DISTINCT}},
    )

    shared = plan(beliefs, clean("B_BOX", "W_BOX"))

    assert not any(action.is_communication for action in shared.actions)
    assert list(shared.streams) == [ROBOT]


def test_each_agent_s_stream_keeps_the_plan_s_order() -> None:
    beliefs = snapshot(
        ("A_BOX", "B_BOX", "W_BOX"),
        reaches={ROBOT: {"A_BOX"}, PATRICK: {"B_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.DISTINCT}},
    )

    shared = plan(beliefs, clean("A_BOX", "B_BOX", "W_BOX"))

    robot = [str(step.action) for step in shared.streams[ROBOT]]
    patrick = [str(step.action) for step in shared.streams[PATRICK]]
    assert robot == [
        "pick(ROBOT, A_BOX)",
        f"throw(ROBOT, A_BOX, {BIN})",
        "contradict(ROBOT, PATRICK, W_BOX)",
    ]
    assert patrick == [
        "pick(PATRICK, B_BOX)",
        f"throw(PATRICK, B_BOX, {BIN})",
        "go_to(PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        f"throw(PATRICK, W_BOX, {BIN})",
    ]
    (link,) = shared.causal_links
    assert str(shared.steps[link[0]].action) == "contradict(ROBOT, PATRICK, W_BOX)"
    assert str(shared.steps[link[1]].action) == "go_to(PATRICK, W_BOX)"


def test_an_empty_table_gives_an_empty_plan() -> None:
    shared = plan(snapshot(()), clean())

    assert shared.steps == ()
    assert shared.cost == 0
    assert shared.render() == "shared plan: nothing to do"


def test_an_agent_the_snapshot_does_not_know_is_refused_by_name() -> None:
    with pytest.raises(UnknownAgent, match="NOBODY") as raised:
        plan(snapshot(), clean("W_BOX", agents=(ROBOT, "NOBODY")))
    assert raised.value.detail["agent"] == "NOBODY"


def test_an_object_nobody_reaches_with_no_human_to_walk_has_no_plan() -> None:
    beliefs = snapshot(("B_BOX", "W_BOX"), reaches={ROBOT: {"B_BOX"}})

    with pytest.raises(NoPlan, match="W_BOX") as raised:
        plan(beliefs, clean("B_BOX", "W_BOX", agents=(ROBOT,)))
    assert raised.value.detail == {"reason": "unreachable", "object": "W_BOX"}


def test_an_object_the_robot_cannot_locate_has_no_plan_unless_left_out() -> None:
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        reaches={PATRICK: {"B_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.ROBOT_UNKNOWN}},
    )

    with pytest.raises(NoPlan, match="W_BOX") as raised:
        plan(beliefs, clean("B_BOX", "W_BOX"))
    assert raised.value.detail == {"reason": "robot_unknown", "object": "W_BOX"}
    assert lines(plan(beliefs, clean("B_BOX"))) == [
        "pick(PATRICK, B_BOX)",
        f"throw(PATRICK, B_BOX, {BIN})",
    ]


def test_an_object_the_snapshot_does_not_track_has_no_plan() -> None:
    with pytest.raises(NoPlan, match="GREY_BOX is not a movable object") as raised:
        plan(snapshot(("W_BOX",), reaches={PATRICK: {"W_BOX"}}), clean("W_BOX", "GREY_BOX"))
    assert raised.value.detail == {"reason": "not_movable", "object": "GREY_BOX"}


def test_a_crowded_table_is_cleared_each_object_thrown_once() -> None:
    objects = tuple(f"BOX_{i}" for i in range(10))
    beliefs = snapshot(
        objects,
        humans=(BOB, PATRICK),
        reaches={ROBOT: set(objects[::3]), PATRICK: set(objects[1::3]), BOB: {objects[2]}},
        knows={
            PATRICK: {o: Knowledge.DISTINCT for o in objects[::2]},
            BOB: {o: Knowledge.UNKNOWN for o in objects[1::2]},
        },
    )

    shared = plan(beliefs, clean(*objects, agents=(ROBOT, PATRICK, BOB)))

    thrown = [a.object for a in shared.actions if a.kind is ActionKind.THROW]
    assert sorted(thrown) == list(objects)
    for step in shared.steps:
        if step.action.is_communication:
            # every communication is waited for by the action it was inserted for
            (needing,) = [s for s in shared.steps if step.index in s.after]
            assert needing.action.agent == step.action.addressee
            assert needing.action.object == step.action.object


def test_social_rules_refuse_a_negative_cost_by_name() -> None:
    with pytest.raises(ValueError, match="walk"):
        SocialRules(walk=-1)
