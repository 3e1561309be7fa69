"""Properties of every plan, whatever the scene and the social rules' weights: the robot never
says what the listener already believes, no human acts on a belief the robot knows to be false,
the streams never overlap, the links hold in time, every object is thrown once; and the search's
shortcuts (its lower bound, one of alike objects) never miss a cheaper plan."""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from unittest import mock

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from clients.beliefs import BeliefSnapshot, Knowledge
from clients.planner import (
    Action,
    ActionKind,
    CleanTheTable,
    Durations,
    SharedPlan,
    SocialRules,
    domain,
    plan,
)
from clients.planner.bound import lower_bound
from clients.planner.htn import Domain
from clients.planner.state import PlanningState
from tests.clients.planner.beliefs import BIN, BOB, PATRICK, ROBOT, TABLE, snapshot

OBJECTS = ("A_BOX", "B_BOX", "W_BOX", "Z_BOX")
CASES = (Knowledge.SHARED, Knowledge.UNKNOWN, Knowledge.DISTINCT)
weights = st.floats(min_value=0.0, max_value=8.0, allow_nan=False)
seconds = st.floats(min_value=0.25, max_value=6.0, allow_nan=False)


@st.composite
def scenes(draw: st.DrawFn) -> tuple[BeliefSnapshot, CleanTheTable]:
    objects = tuple(sorted(draw(st.sets(st.sampled_from(OBJECTS), min_size=1, max_size=4))))
    humans = tuple(draw(st.sampled_from([(PATRICK,), (BOB, PATRICK)])))
    agents = (ROBOT, *humans)
    reaches = {a: draw(st.sets(st.sampled_from(objects))) for a in agents}
    knows: Mapping[str, Mapping[str, Knowledge]] = {
        h: {o: draw(st.sampled_from(CASES)) for o in objects} for h in humans
    }
    beliefs = snapshot(objects, humans=humans, reaches=reaches, knows=knows)
    return beliefs, CleanTheTable(agents=agents, table=TABLE, container=BIN, objects=objects)


rules = st.builds(
    SocialRules,
    durations=st.builds(
        Durations, go_to=seconds, pick=seconds, throw=seconds, speak=seconds, robot_pace=seconds
    ),
    time=weights,
    walk=weights,
    wait=weights,
    balance=weights,
    speech=weights,
)


def check(beliefs: BeliefSnapshot, shared: SharedPlan) -> None:
    believes = {(h, o): beliefs.knowledge(h, o) for h in beliefs.humans for o in beliefs.objects}
    told_by: dict[tuple[str, str], float] = {}  # when the robot finished telling
    for step in shared.steps:
        action = step.action
        if action.is_communication:
            listener = action.addressee
            assert listener is not None
            # never told what he already believes
            assert believes[(listener, action.object)] is not Knowledge.SHARED, step
            believes[(listener, action.object)] = Knowledge.SHARED
            told_by[(listener, action.object)] = step.end
        elif action.agent != ROBOT and action.kind in (ActionKind.GO_TO, ActionKind.PICK):
            # never acts on a position the robot knows to be wrong (or that he does not know)
            key = (action.agent, action.object)
            assert believes[key] is Knowledge.SHARED, step
            if beliefs.knowledge(*key) is not Knowledge.SHARED:
                assert told_by[key] <= step.start, step
    for step in shared.steps:
        for before in step.after:
            assert shared.steps[before].end <= step.start
    busy: dict[str, list[tuple[float, float]]] = {}
    for step in shared.steps:
        for agent in {step.agent, step.action.addressee} - {None}:
            assert agent is not None
            busy.setdefault(agent, []).append((step.start, step.end))
    for spans in busy.values():
        spans.sort()
        assert all(a[1] <= b[0] + 1e-9 for a, b in itertools.pairwise(spans))
    thrown = sorted(a.object for a in shared.actions if a.kind is ActionKind.THROW)
    assert thrown == sorted(beliefs.objects)


@settings(max_examples=80, deadline=None)
@given(scene=scenes(), social=rules)
def test_no_needless_word_and_no_human_acting_on_a_false_belief(
    scene: tuple[BeliefSnapshot, CleanTheTable], social: SocialRules
) -> None:
    beliefs, task = scene

    check(beliefs, plan(beliefs, task, social))


@settings(max_examples=40, deadline=None)
@given(scene=scenes(), social=rules)
def test_a_dearer_speech_never_makes_the_plan_talk_more(
    scene: tuple[BeliefSnapshot, CleanTheTable], social: SocialRules
) -> None:
    beliefs, task = scene
    dearer = SocialRules(
        durations=social.durations,
        time=social.time,
        walk=social.walk,
        wait=social.wait,
        balance=social.balance,
        speech=social.speech + 50.0,
    )

    cheap, dear = plan(beliefs, task, social), plan(beliefs, task, dearer)

    def said(shared: SharedPlan) -> int:
        return sum(a.is_communication for a in shared.actions)

    assert said(dear) <= said(cheap)


CLEAN_THE_TABLE_DOMAIN = domain.clean_the_table_domain


def exhaustive(social: SocialRules) -> Domain[PlanningState, Action]:
    """The domain without its lower bound (the search prunes on the best plan's cost only)."""
    full = CLEAN_THE_TABLE_DOMAIN(social)
    return Domain(full.name, full.operators, full.cost, full.supports)


@settings(max_examples=60, deadline=None)
@given(scene=scenes(), social=rules, holder=st.sampled_from([None, ROBOT, PATRICK]))
def test_the_bound_and_the_alike_objects_cut_no_plan_cheaper_than_the_one_found(
    scene: tuple[BeliefSnapshot, CleanTheTable], social: SocialRules, holder: str | None
) -> None:
    beliefs, task = scene
    # someone may hold the first object already (it is to be thrown)
    holding = {holder: task.objects[0]} if holder is not None and len(task.objects) > 1 else {}
    found = plan(beliefs, task, social, holding=holding)
    start = PlanningState.initial(beliefs, task.agents, task.objects, task.container, holding)

    with (
        mock.patch.object(domain, "clean_the_table_domain", exhaustive),
        mock.patch.object(domain, "_distinct", lambda state: sorted(state.on_table)),
    ):
        every = plan(beliefs, task, social, holding=holding)

    assert found.cost == pytest.approx(every.cost, rel=1e-9)
    assert lower_bound(start, (), social) <= every.cost * (1 + 1e-9)
