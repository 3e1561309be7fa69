"""Planning "clean the table" over hand-made belief snapshots: who does what, and when the robot
speaks."""

from __future__ import annotations

import pytest

from clients.beliefs import Knowledge
from clients.errors import NoPlan, UnknownAgent
from clients.planner import ActionKind, CleanTheTable, Durations, SharedPlan, SocialRules, plan
from tests.clients.planner.beliefs import BIN, BOB, PATRICK, ROBOT, TABLE, snapshot


def clean(*objects: str, agents: tuple[str, ...] = (ROBOT, PATRICK)) -> CleanTheTable:
    return CleanTheTable(agents=agents, table=TABLE, container=BIN, objects=objects)


def lines(shared: SharedPlan) -> list[str]:
    return [str(action) for action in shared.actions]


def test_two_who_reach_share_the_work_and_a_slow_robot_is_spared_when_time_is_all() -> None:
    objects = ("B_BOX", "W_BOX")
    beliefs = snapshot(objects, reaches={ROBOT: set(objects), PATRICK: set(objects)})

    balanced = plan(beliefs, clean(*objects))
    slow_robot = SocialRules(durations=Durations(robot_pace=3.0), balance=0.0)
    alone = plan(beliefs, clean(*objects), slow_robot)

    # in parallel: each takes one box, the plan lasts as long as the robot's two actions
    assert {s.agent for s in balanced.steps} == {ROBOT, PATRICK}
    assert balanced.makespan == 2 * 1.5 + 2 * 1.5
    assert lines(balanced)[:2] == ["pick(PATRICK, B_BOX)", "pick(ROBOT, W_BOX)"]
    # a robot three times as slow as Patrick: he does both boxes sooner than it does one
    assert {s.agent for s in alone.steps} == {PATRICK}
    assert alone.makespan == 8


def test_with_costly_speech_an_allocation_without_communication_is_preferred() -> None:
    # Patrick believes the white box is elsewhere; both reach it, he is the quicker
    beliefs = snapshot(
        ("W_BOX",),
        reaches={ROBOT: {"W_BOX"}, PATRICK: {"W_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.DISTINCT}},
    )
    talkative = SocialRules(speech=0.5)
    quiet = SocialRules(speech=5)

    assert lines(plan(beliefs, clean("W_BOX"), talkative)) == [
        "contradict(ROBOT, PATRICK, W_BOX)",
        "pick(PATRICK, W_BOX)",
        f"throw(PATRICK, W_BOX, {BIN})",
    ]
    assert lines(plan(beliefs, clean("W_BOX"), quiet)) == [
        "pick(ROBOT, W_BOX)",
        f"throw(ROBOT, W_BOX, {BIN})",
    ]


def test_a_costly_walk_has_the_robot_take_what_only_a_walk_would_bring_patrick_to() -> None:
    beliefs = snapshot(("B_BOX", "W_BOX"), reaches={ROBOT: {"B_BOX", "W_BOX"}, PATRICK: {"B_BOX"}})

    cheap = plan(beliefs, clean("B_BOX", "W_BOX"), SocialRules(walk=0.0, balance=0.0))
    costly = plan(beliefs, clean("B_BOX", "W_BOX"), SocialRules(walk=10.0))

    assert "go_to(PATRICK, W_BOX)" not in lines(costly)
    assert [s.agent for s in costly.steps if s.action.object == "W_BOX"] == [ROBOT, ROBOT]
    assert cheap.cost < costly.cost


def test_waiting_for_the_robot_to_speak_is_avoided_by_speaking_first() -> None:
    # the robot has a box of its own; Patrick needs to be told about his: the robot tells him
    # before it starts on its own box, so that he does not stand waiting for it
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        reaches={ROBOT: {"B_BOX"}, PATRICK: {"W_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.UNKNOWN}},
    )

    shared = plan(beliefs, clean("B_BOX", "W_BOX"))

    assert [str(s.action) for s in shared.streams[ROBOT]] == [
        "inform(ROBOT, PATRICK, W_BOX)",
        "pick(ROBOT, B_BOX)",
        f"throw(ROBOT, B_BOX, {BIN})",
    ]
    assert (shared.steps[0].start, shared.steps[0].end) == (0, 1)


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


def test_what_an_agent_holds_already_is_thrown_first_and_not_picked() -> None:
    beliefs = snapshot(("B_BOX", "W_BOX"), reaches={PATRICK: {"B_BOX"}}, knows={})

    shared = plan(beliefs, clean("B_BOX"), holding={PATRICK: "W_BOX"})

    assert lines(shared) == [
        f"throw(PATRICK, W_BOX, {BIN})",
        "pick(PATRICK, B_BOX)",
        f"throw(PATRICK, B_BOX, {BIN})",
    ]


def test_a_shared_belief_adds_no_communication() -> None:
    beliefs = snapshot(("W_BOX",), reaches={PATRICK: {"W_BOX"}})

    shared = plan(beliefs, clean("W_BOX"))

    assert lines(shared) == ["pick(PATRICK, W_BOX)", f"throw(PATRICK, W_BOX, {BIN})"]
    assert shared.causal_links == ()
    # 4 s of makespan, and 4 s of work by the busiest (and only) agent at 0.5
    assert shared.cost == 4 + 0.5 * 4


def test_an_unknown_position_is_informed_just_before_the_first_action_that_needs_it() -> None:
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        reaches={PATRICK: {"W_BOX"}},
        knows={PATRICK: {"W_BOX": Knowledge.UNKNOWN}},
    )

    shared = plan(beliefs, clean("W_BOX", "B_BOX"))

    # W_BOX first: he reaches it where he stands, and walks once, to B_BOX, afterwards; the robot,
    # which reaches neither, only speaks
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


def test_the_robot_does_it_all_rather_than_tell_when_walks_and_speech_cost_more() -> None:
    beliefs = snapshot(
        ("B_BOX", "W_BOX"),
        reaches={ROBOT: {"B_BOX", "W_BOX"}},
        knows={PATRICK: {"B_BOX": Knowledge.UNKNOWN, "W_BOX": Knowledge.DISTINCT}},
    )

    shared = plan(beliefs, clean("B_BOX", "W_BOX"), SocialRules(walk=10.0))
    together = plan(beliefs, clean("B_BOX", "W_BOX"))

    assert not any(action.is_communication for action in shared.actions)
    assert list(shared.streams) == [ROBOT]
    # by default the makespan wins: Patrick is told where one box is and walks to it
    assert together.makespan < shared.makespan
    assert [a.addressee for a in together.actions if a.is_communication] == [PATRICK]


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
    # the contradiction waits for Patrick to be done with the black box (it is said just when he
    # gets to the white one), and his walk waits for it
    links = [
        (str(shared.steps[a].action), str(shared.steps[b].action)) for a, b in shared.causal_links
    ]
    assert links == [
        (f"throw(PATRICK, B_BOX, {BIN})", "contradict(ROBOT, PATRICK, W_BOX)"),
        ("contradict(ROBOT, PATRICK, W_BOX)", "go_to(PATRICK, W_BOX)"),
    ]
    for step in shared.steps:
        for before in step.after:
            assert shared.steps[before].end <= step.start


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
    with pytest.raises(ValueError, match=r"SocialRules\.walk"):
        SocialRules(walk=-1)
    with pytest.raises(ValueError, match=r"Durations\.pick must be positive"):
        Durations(pick=0)
    with pytest.raises(TypeError, match=r"SocialRules\.speech"):
        SocialRules(speech="loud")  # type: ignore[arg-type]
