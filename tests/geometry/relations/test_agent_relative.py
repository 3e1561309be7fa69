"""Facts relative to an agent and over time, on the paper's table scene: the directions
relative to Patrick, isReachableBy, isMoving, and their hysteresis."""

from __future__ import annotations

import math
import random
from collections.abc import Iterable

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contracts.facts import Fact, ModelFact, Predicate
from geometry.relations.agent_relative import agent_relative_facts, motion_facts
from geometry.relations.spatial import Placed
from geometry.types import AgentSpec, AgentState, Pose
from tests.geometry.relations.test_spatial import (
    NOTHING,
    PINK_TRASHBIN,
    SETTINGS,
    SMALL,
    TABLE,
    at,
    band,
    run_held,
    scenes,
    stays,
    yaw,
)
from tests.geometry.texts import facts as parsed
from tests.geometry.texts import texts

# -- directions relative to an agent ---------------------------------------------------------------

PATRICK = AgentSpec("PATRICK", "Human")
ROBOT = AgentSpec("ROBOT", "Robot")
SPECS = {"PATRICK": PATRICK, "ROBOT": ROBOT}


def patrick(turn_deg: float = 0.0, *, present: bool = True) -> AgentState:
    return AgentState(
        body=Pose((0.0, 0.0, 0.875), yaw(turn_deg)), head=Pose((0.0, 0.0, 1.6)), present=present
    )


def box_at_bearing(degrees: float, distance: float = 1.0) -> Placed:
    """A 10 cm box at ``distance`` from the origin, ``degrees`` counter-clockwise from +x."""
    a = math.radians(degrees)
    return at(SMALL, distance * math.cos(a), distance * math.sin(a), 0.825)


def direction_facts(
    *placed: Placed, turn_deg: float = 0.0, previous: frozenset[ModelFact] = NOTHING
) -> frozenset[Fact]:
    out = agent_relative_facts(placed, {"PATRICK": patrick(turn_deg)}, SPECS, previous, SETTINGS)
    return frozenset(f for f in out if f[1] is not Predicate.IS_REACHABLE_BY)


def directions(
    *placed: Placed, turn_deg: float = 0.0, previous: Iterable[str] = ()
) -> frozenset[str]:
    """The direction facts' texts (``previous``: texts too)."""
    out = direction_facts(*placed, turn_deg=turn_deg, previous=parsed(previous))
    return frozenset(texts(out))


@pytest.mark.parametrize(
    ("turn_deg", "fact"),
    [
        (0, "SMALL_BOX isInFrontOf PATRICK"),
        (90, "SMALL_BOX isRightOf PATRICK"),
        (180, "SMALL_BOX isBehind PATRICK"),
        (-90, "SMALL_BOX isLeftOf PATRICK"),
        (30, "SMALL_BOX isInFrontOf PATRICK"),
        (-120, "SMALL_BOX isLeftOf PATRICK"),
    ],
)
def test_a_box_ahead_on_x_is_front_right_behind_left_as_patrick_turns(
    turn_deg: float, fact: str
) -> None:
    assert directions(box_at_bearing(0), turn_deg=turn_deg) == {fact}


def test_left_means_on_patricks_left_hand() -> None:
    # facing +x, +y is on his left
    assert directions(box_at_bearing(90)) == {"SMALL_BOX isLeftOf PATRICK"}
    assert directions(box_at_bearing(-90)) == {"SMALL_BOX isRightOf PATRICK"}


def test_a_box_exactly_on_the_45_degree_edge_is_in_front() -> None:
    box = Placed("SMALL_BOX", "Box", True, None, (0.95, 0.95, 0.8), (1.05, 1.05, 0.9))
    assert directions(box) == {"SMALL_BOX isInFrontOf PATRICK"}


def test_a_box_just_past_the_front_edge_keeps_being_in_front_only_if_it_was() -> None:
    box = box_at_bearing(48)
    assert directions(box) == {"SMALL_BOX isLeftOf PATRICK"}
    assert directions(box, previous={"SMALL_BOX isInFrontOf PATRICK"}) == {
        "SMALL_BOX isInFrontOf PATRICK"
    }


def test_a_box_more_than_5_degrees_past_the_edge_changes_sector() -> None:
    box = box_at_bearing(52)
    assert directions(box, previous={"SMALL_BOX isInFrontOf PATRICK"}) == {
        "SMALL_BOX isLeftOf PATRICK"
    }


def test_a_box_just_past_the_back_edge_keeps_its_side() -> None:
    box = box_at_bearing(-137)
    assert directions(box) == {"SMALL_BOX isBehind PATRICK"}
    assert directions(box, previous={"SMALL_BOX isRightOf PATRICK"}) == {
        "SMALL_BOX isRightOf PATRICK"
    }


def test_turning_patrick_changes_the_box_sector_5_degrees_past_each_edge() -> None:
    box = box_at_bearing(0)

    def turn(yaws: Iterable[float], start: frozenset[str]) -> list[tuple[float, str]]:
        previous, changes = start, []
        for y in yaws:
            now = directions(box, turn_deg=y, previous=previous)
            if now != previous:
                changes.append((y, next(iter(now)).split()[1]))
            previous = now
        return changes

    front = frozenset({"SMALL_BOX isInFrontOf PATRICK"})
    counter_clockwise = [k + 0.5 for k in range(360)]
    assert turn(counter_clockwise, front) == [
        (50.5, "isRightOf"),
        (140.5, "isBehind"),
        (230.5, "isLeftOf"),
        (320.5, "isInFrontOf"),
    ]
    clockwise = [-(k + 0.5) for k in range(360)]
    assert turn(clockwise, front) == [
        (-50.5, "isLeftOf"),
        (-140.5, "isBehind"),
        (-230.5, "isRightOf"),
        (-320.5, "isInFrontOf"),
    ]


def test_only_movable_objects_get_directions_and_reachability() -> None:
    out = agent_relative_facts(
        [TABLE, PINK_TRASHBIN, box_at_bearing(0)], {"PATRICK": patrick()}, SPECS, NOTHING, SETTINGS
    )
    assert texts(out) == {"SMALL_BOX isInFrontOf PATRICK"}


def test_an_absent_agent_gets_no_facts() -> None:
    out = agent_relative_facts(
        [box_at_bearing(0, 0.3)], {"PATRICK": patrick(present=False)}, SPECS, NOTHING, SETTINGS
    )
    assert not out


def test_a_box_right_above_the_body_has_no_direction_but_is_reachable() -> None:
    above = at(SMALL, 0.0, 0.0, 1.3)
    out = agent_relative_facts([above], {"PATRICK": patrick()}, SPECS, NOTHING, SETTINGS)
    assert texts(out) == {"SMALL_BOX isReachableBy PATRICK"}


def test_facts_are_computed_for_every_agent() -> None:
    robot = AgentState(Pose((2.0, 0.0, 0.6), yaw(180)), Pose((2.0, 0.0, 1.2)))
    out = agent_relative_facts(
        [box_at_bearing(0)], {"PATRICK": patrick(), "ROBOT": robot}, SPECS, NOTHING, SETTINGS
    )
    assert texts(out) == {"SMALL_BOX isInFrontOf PATRICK", "SMALL_BOX isInFrontOf ROBOT"}


# -- isReachableBy ---------------------------------------------------------------------------------


def reachable(
    distance: float,
    *,
    agent: str = "PATRICK",
    spec: AgentSpec | None = None,
    previous: Iterable[str] = (),
) -> bool:
    """Is a 10 cm box whose closest face is ``distance`` from the body centre reachable?"""
    box = at(SMALL, distance + 0.05, 0.0, 0.875 - 0.05)
    specs = {agent: spec or SPECS[agent]}
    out = agent_relative_facts([box], {agent: patrick()}, specs, parsed(previous), SETTINGS)
    return f"SMALL_BOX isReachableBy {agent}" in texts(out)


def test_a_box_at_60cm_is_reachable_and_one_at_1m20_is_not() -> None:
    assert reachable(0.6)
    assert not reachable(1.2)


def test_a_box_at_80cm_stays_reachable_only_if_it_was() -> None:
    assert not reachable(0.8)
    assert reachable(0.8, previous={"SMALL_BOX isReachableBy PATRICK"})
    assert not reachable(0.9, previous={"SMALL_BOX isReachableBy PATRICK"})


def test_the_robot_reaches_a_little_further_than_a_person() -> None:
    assert reachable(0.78, agent="ROBOT")
    assert not reachable(0.78)


def test_an_agent_with_its_own_reach_keeps_the_default_margin() -> None:
    long_arms = AgentSpec("PATRICK", "Human", reach_m=1.0)
    assert reachable(0.95, spec=long_arms)
    assert not reachable(1.05, spec=long_arms)
    assert reachable(1.05, spec=long_arms, previous={"SMALL_BOX isReachableBy PATRICK"})
    assert not reachable(1.15, spec=long_arms, previous={"SMALL_BOX isReachableBy PATRICK"})


# -- isMoving --------------------------------------------------------------------------------------


def moving(speed: float, *, dt: float = 0.1, previous: Iterable[str] = ()) -> frozenset[str]:
    before = {"W_BOX": (0.0, 0.0, 0.8)}
    after = {"W_BOX": (speed * dt * 0.6, speed * dt * 0.8, 0.8)}
    return frozenset(texts(motion_facts(before, after, dt, parsed(previous), SETTINGS)))


def test_a_box_moving_at_20cm_per_second_is_moving() -> None:
    assert moving(0.2) == {"W_BOX isMoving true"}


def test_a_still_box_has_no_moving_fact_at_all() -> None:
    assert moving(0.0) == set()
    assert moving(0.01, previous={"W_BOX isMoving true"}) == set()


def test_a_slowing_box_keeps_moving_down_to_the_leave_speed() -> None:
    assert moving(0.03) == set()
    assert moving(0.03, previous={"W_BOX isMoving true"}) == {"W_BOX isMoving true"}


def test_without_elapsed_time_the_previous_motion_is_kept() -> None:
    assert moving(0.0, dt=0.0, previous={"W_BOX isMoving true"}) == {"W_BOX isMoving true"}
    assert moving(0.0, dt=0.0) == set()


def test_an_object_seen_for_the_first_time_has_no_speed() -> None:
    out = motion_facts({}, {"W_BOX": (1.0, 0.0, 0.0)}, 0.1, NOTHING, SETTINGS)
    assert not out


# -- properties ------------------------------------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(scene=scenes(), turn=st.floats(-180, 180), seed=st.integers(0, 1000))
def test_facts_do_not_depend_on_the_input_order_nor_on_the_call(
    scene: list[Placed], turn: float, seed: int
) -> None:
    shuffled = list(scene)
    random.Random(seed).shuffle(shuffled)
    agents = {"PATRICK": patrick(turn), "ROBOT": patrick(-turn)}
    relative = agent_relative_facts(scene, agents, SPECS, NOTHING, SETTINGS)
    assert agent_relative_facts(shuffled, agents, SPECS, NOTHING, SETTINGS) == relative
    assert agent_relative_facts(shuffled, agents, SPECS, relative, SETTINGS) == (
        agent_relative_facts(scene, agents, SPECS, relative, SETTINGS)
    )


@settings(max_examples=60, deadline=None)
@given(reaches=st.lists(band(0.75, 0.85), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_reachability_between_enter_and_leave(
    reaches: list[float], held: bool
) -> None:
    def step(distance: float, previous: frozenset[ModelFact]) -> frozenset[ModelFact]:
        box = at(SMALL, distance + 0.05, 0.0, 0.825)
        return agent_relative_facts([box], {"PATRICK": patrick()}, SPECS, previous, SETTINGS)

    fact = "SMALL_BOX isReachableBy PATRICK"
    assert stays(fact, held, run_held(step, reaches, held, fact))


@settings(max_examples=60, deadline=None)
@given(speeds=st.lists(band(0.02, 0.05), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_moving_for_speeds_between_enter_and_leave(
    speeds: list[float], held: bool
) -> None:
    def step(speed: float, previous: frozenset[ModelFact]) -> frozenset[ModelFact]:
        return motion_facts({"W_BOX": (0, 0, 0)}, {"W_BOX": (speed, 0, 0)}, 1.0, previous, SETTINGS)

    assert stays("W_BOX isMoving true", held, run_held(step, speeds, held, "W_BOX isMoving true"))


@settings(max_examples=60, deadline=None)
@given(
    past=st.lists(band(0.0, 5.0), min_size=1, max_size=5),
    edge=st.sampled_from([45.0, 135.0, -45.0, -135.0]),
    inward=st.booleans(),
)
def test_hysteresis_never_flips_a_direction_within_5_degrees_past_an_edge(
    past: list[float], edge: float, inward: bool
) -> None:
    """Start in the sector on one side of an edge; bearings up to 5° into the next sector keep
    it. (The sector on the other side: ``inward`` picks which one.)"""
    sign = 1.0 if edge > 0 else -1.0
    away = -1.0 if inward else 1.0  # crossing the edge away from the front, or towards it

    def sector(bearing: float) -> str:
        return next(iter(directions(box_at_bearing(bearing)))).split()[1]

    start = sector(edge - sign * away * 10.0)
    fact = f"SMALL_BOX {start} PATRICK"

    def step(over: float, previous: frozenset[ModelFact]) -> frozenset[ModelFact]:
        return direction_facts(box_at_bearing(edge + sign * away * over), previous=previous)

    assert stays(fact, True, run_held(step, past, True, fact))
