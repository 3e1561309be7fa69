"""Spatial facts from boxes, on the paper's table scene: isOn, isIn, isNextTo, the directions
relative to Patrick, isReachableBy, isMoving, and their hysteresis."""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Iterable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry.relations import (
    Placed,
    _near_in_x,
    agent_relative_facts,
    motion_facts,
    place,
    place_all,
    spatial_facts,
)
from geometry.scene_boxes import PlacedBoxes
from geometry.settings import GeometrySettings
from geometry.types import AgentSpec, AgentState, BoxShape, ContainerState, Entity, Pose, Quat

SETTINGS = GeometrySettings()
TABLE_TOP = 0.75
NOTHING: frozenset[str] = frozenset()


def yaw(degrees: float) -> Quat:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def entity(
    id: str,
    size: tuple[float, float, float],
    *,
    cls: str = "Box",
    movable: bool = True,
    container: ContainerState | None = None,
) -> Entity:
    return Entity(id, cls, BoxShape(size), movable, container)


def at(e: Entity, x: float, y: float, bottom: float, turn_deg: float = 0.0) -> Placed:
    """``e`` with its box's centre at ``(x, y)`` and its bottom at height ``bottom``."""
    assert isinstance(e.shape, BoxShape)
    return place(e, Pose((x, y, bottom + e.shape.size[2] / 2), yaw(turn_deg)))


TABLE = at(entity("TABLE", (1.6, 0.8, 0.75), cls="Table", movable=False), 0.0, 0.0, 0.0)
W_BOX = entity("W_BOX", (0.2, 0.2, 0.15))
B_BOX = entity("B_BOX", (0.2, 0.2, 0.15))
SMALL = entity("SMALL_BOX", (0.1, 0.1, 0.1))
#: open, 30 cm, standing on the table with its centre at x = 0.5
PINK_TRASHBIN = at(
    entity(
        "PINK_TRASHBIN",
        (0.3, 0.3, 0.3),
        cls="Trashbin",
        movable=False,
        container=ContainerState.OPEN,
    ),
    0.5,
    0.0,
    TABLE_TOP,
)


def facts(*placed: Placed, previous: Iterable[str] = ()) -> frozenset[str]:
    return spatial_facts(placed, frozenset(previous), SETTINGS)


# -- isOn ------------------------------------------------------------------------------------------


def test_a_box_resting_on_the_table_is_on_it() -> None:
    assert facts(TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_box_sunk_slightly_into_the_table_is_still_on_it() -> None:
    assert "W_BOX isOn TABLE" in facts(TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP - 0.02))


def test_a_box_sunk_deeper_than_the_allowed_penetration_is_not_on_the_table() -> None:
    assert facts(TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP - 0.05)) == NOTHING


def test_a_box_lifted_5cm_stays_on_the_table_only_if_it_was_on_it_before() -> None:
    lifted = at(W_BOX, 0.0, 0.0, TABLE_TOP + 0.05)
    assert facts(TABLE, lifted, previous={"W_BOX isOn TABLE"}) == {"W_BOX isOn TABLE"}
    assert facts(TABLE, lifted) == NOTHING


def test_a_box_lifted_10cm_is_not_on_the_table_even_if_it_was() -> None:
    lifted = at(W_BOX, 0.0, 0.0, TABLE_TOP + 0.10)
    assert facts(TABLE, lifted, previous={"W_BOX isOn TABLE"}) == NOTHING


def test_a_box_mostly_over_the_edge_is_not_on_the_table() -> None:
    # 20 cm wide: centred 6 cm past the edge, 20 % of it is over the table (30 % needed)
    assert facts(TABLE, at(W_BOX, 0.86, 0.0, TABLE_TOP)) == NOTHING
    assert facts(TABLE, at(W_BOX, 0.80, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_turned_box_is_on_the_table_by_its_enclosing_box() -> None:
    assert facts(TABLE, at(W_BOX, 0.3, 0.1, TABLE_TOP, turn_deg=30)) == {"W_BOX isOn TABLE"}


def test_of_two_stacked_boxes_only_the_upper_is_on_the_lower_and_not_on_the_table() -> None:
    lower = at(B_BOX, 0.0, 0.0, TABLE_TOP)
    upper = at(W_BOX, 0.02, 0.0, TABLE_TOP + 0.15)
    assert facts(TABLE, lower, upper) == {"B_BOX isOn TABLE", "W_BOX isOn B_BOX"}


def test_furniture_is_on_furniture_but_never_next_to_it() -> None:
    # the shelf stands on the table; the stool beside the table is next to it by distance, but
    # isNextTo needs a movable object in the pair
    shelf = at(entity("SHELF", (0.5, 0.3, 0.4), cls="Shelf", movable=False), 0.0, 0.0, TABLE_TOP)
    stool = at(entity("STOOL", (0.4, 0.4, 0.45), cls="Stool", movable=False), 1.0, 0.0, 0.0)
    assert facts(TABLE, shelf, stool) == {"SHELF isOn TABLE"}


def test_furniture_is_on_furniture_by_the_same_thresholds_and_hysteresis() -> None:
    shelf = entity("SHELF", (0.5, 0.3, 0.4), cls="Shelf", movable=False)
    on = {"SHELF isOn TABLE"}
    assert facts(TABLE, at(shelf, 0.0, 0.0, TABLE_TOP - 0.02)) == on
    assert facts(TABLE, at(shelf, 0.0, 0.0, TABLE_TOP - 0.05)) == NOTHING
    lifted = at(shelf, 0.0, 0.0, TABLE_TOP + 0.05)
    assert facts(TABLE, lifted, previous=on) == on
    assert facts(TABLE, lifted) == NOTHING
    assert facts(TABLE, at(shelf, 0.0, 0.0, TABLE_TOP + 0.10), previous=on) == NOTHING


def test_furniture_is_never_on_a_movable_object() -> None:
    # what does not move does not rest on what moves: the same in every agent's view
    crate = at(entity("CRATE", (0.5, 0.5, 0.2)), 0.0, 0.0, TABLE_TOP)
    lamp = at(entity("LAMP", (0.2, 0.2, 0.3), cls="Lamp", movable=False), 0.0, 0.0, TABLE_TOP + 0.2)
    assert facts(TABLE, crate, lamp) == {"CRATE isOn TABLE"}


def test_a_fixed_box_resting_in_the_open_trashbin_is_in_it_and_on_nothing() -> None:
    fixed = at(entity("FIXED_BOX", (0.1, 0.1, 0.1), movable=False), 0.5, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, PINK_TRASHBIN, fixed) == {
        "PINK_TRASHBIN isOn TABLE",
        "FIXED_BOX isIn PINK_TRASHBIN",
    }


# -- isIn ------------------------------------------------------------------------------------------


def test_a_small_box_in_the_open_trashbin_is_in_it_and_on_nothing() -> None:
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, PINK_TRASHBIN, inside) == {
        "PINK_TRASHBIN isOn TABLE",
        "SMALL_BOX isIn PINK_TRASHBIN",
    }


def test_a_box_in_a_closed_container_is_still_in_it() -> None:
    closed = at(
        entity("BIN", (0.3, 0.3, 0.3), cls="Trashbin", container=ContainerState.CLOSED),
        0.5,
        0.0,
        TABLE_TOP,
    )
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, closed, inside) == {"BIN isOn TABLE", "SMALL_BOX isIn BIN"}


def test_a_box_on_a_container_lid_is_on_the_container_not_in_it() -> None:
    on_lid = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.3)
    assert facts(TABLE, PINK_TRASHBIN, on_lid) == {
        "PINK_TRASHBIN isOn TABLE",
        "SMALL_BOX isOn PINK_TRASHBIN",
    }


def test_a_box_larger_than_the_container_rests_on_it() -> None:
    big = at(entity("BIG_BOX", (0.4, 0.4, 0.1)), 0.5, 0.0, TABLE_TOP + 0.3)
    assert facts(TABLE, PINK_TRASHBIN, big) == {
        "PINK_TRASHBIN isOn TABLE",
        "BIG_BOX isOn PINK_TRASHBIN",
    }


def test_a_box_sticking_2cm_out_of_the_container_stays_in_only_if_it_was_in() -> None:
    # the bin spans x 0.35 .. 0.65; the box 0.57 .. 0.67
    sticking_out = at(SMALL, 0.62, 0.0, TABLE_TOP + 0.01)
    held = facts(TABLE, PINK_TRASHBIN, sticking_out, previous={"SMALL_BOX isIn PINK_TRASHBIN"})
    assert "SMALL_BOX isIn PINK_TRASHBIN" in held
    assert "SMALL_BOX isIn PINK_TRASHBIN" not in facts(TABLE, PINK_TRASHBIN, sticking_out)


def test_a_box_sticking_4cm_out_is_not_in_the_container() -> None:
    sticking_out = at(SMALL, 0.64, 0.0, TABLE_TOP + 0.01)
    held = facts(TABLE, PINK_TRASHBIN, sticking_out, previous={"SMALL_BOX isIn PINK_TRASHBIN"})
    assert "SMALL_BOX isIn PINK_TRASHBIN" not in held


def test_what_is_not_a_container_holds_nothing() -> None:
    crate = at(entity("CRATE", (0.3, 0.3, 0.3), cls="Crate"), 0.5, 0.0, TABLE_TOP)
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    assert not any(" isIn " in f for f in facts(TABLE, crate, inside))


# -- isNextTo --------------------------------------------------------------------------------------


def test_two_boxes_20cm_apart_on_the_table_are_next_to_each_other_once() -> None:
    w = at(W_BOX, -0.3, 0.0, TABLE_TOP)  # x -0.4 .. -0.2
    b = at(B_BOX, 0.1, 0.0, TABLE_TOP)  # x 0.0 .. 0.2
    assert facts(TABLE, w, b) == {"W_BOX isOn TABLE", "B_BOX isOn TABLE", "B_BOX isNextTo W_BOX"}


def test_two_boxes_1m_apart_are_not_next_to_each_other() -> None:
    w = at(W_BOX, -0.6, 0.0, TABLE_TOP)
    b = at(B_BOX, 0.6, 0.0, TABLE_TOP)
    assert not any("isNextTo" in f for f in facts(TABLE, w, b))


def test_the_box_on_the_table_is_next_to_the_pink_trashbin() -> None:
    w = at(W_BOX, 0.1, 0.0, TABLE_TOP)  # 15 cm from the bin
    assert facts(TABLE, PINK_TRASHBIN, w) == {
        "PINK_TRASHBIN isOn TABLE",
        "W_BOX isOn TABLE",
        "PINK_TRASHBIN isNextTo W_BOX",
    }


def test_big_boxes_33cm_apart_stay_next_to_each_other_only_if_they_were() -> None:
    big_a = at(entity("A", (0.3, 0.3, 0.3)), -0.315, 0.0, TABLE_TOP)
    big_b = at(entity("B", (0.3, 0.3, 0.3)), 0.315, 0.0, TABLE_TOP)  # 33 cm apart
    assert "A isNextTo B" not in facts(TABLE, big_a, big_b)
    assert "A isNextTo B" in facts(TABLE, big_a, big_b, previous={"A isNextTo B"})
    # the knowledge base holds the inferred reverse too: either direction counts as held
    assert "A isNextTo B" in facts(TABLE, big_a, big_b, previous={"B isNextTo A"})


def test_big_boxes_40cm_apart_are_not_next_to_each_other_even_if_they_were() -> None:
    big_a = at(entity("A", (0.3, 0.3, 0.3)), -0.35, 0.0, TABLE_TOP)
    big_b = at(entity("B", (0.3, 0.3, 0.3)), 0.35, 0.0, TABLE_TOP)
    assert "A isNextTo B" not in facts(TABLE, big_a, big_b, previous={"A isNextTo B"})


def test_small_objects_are_next_to_each_other_within_twice_their_size() -> None:
    cube = entity("CUBE", (0.05, 0.05, 0.05))
    die = entity("DIE", (0.05, 0.05, 0.05))

    def pair(gap: float, previous: Iterable[str] = ()) -> bool:
        placed = (TABLE, at(cube, 0.0, 0.0, TABLE_TOP), at(die, 0.05 + gap, 0.0, TABLE_TOP))
        return "CUBE isNextTo DIE" in facts(*placed, previous=previous)

    assert pair(0.08)
    assert not pair(0.11)  # beyond 2 x 5 cm
    assert pair(0.11, previous={"CUBE isNextTo DIE"})  # within the loosened 12 cm
    assert not pair(0.13, previous={"CUBE isNextTo DIE"})


def test_a_box_on_the_table_is_not_next_to_the_table() -> None:
    assert facts(TABLE, at(W_BOX, 0.7, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_box_on_the_floor_beside_the_table_is_next_to_it() -> None:
    assert facts(TABLE, at(W_BOX, 1.0, 0.0, 0.0)) == {"TABLE isNextTo W_BOX"}


def test_a_box_on_the_table_is_not_next_to_a_lower_stool_beside_it() -> None:
    stool = at(entity("STOOL", (0.4, 0.4, 0.45), cls="Stool", movable=False), 1.05, 0.0, 0.0)
    assert facts(TABLE, stool, at(W_BOX, 0.75, 0.0, TABLE_TOP)) == {"W_BOX isOn TABLE"}


def test_a_box_in_the_trashbin_is_next_to_neither_the_bin_nor_the_table() -> None:
    inside = at(SMALL, 0.5, 0.0, TABLE_TOP + 0.01)
    w = at(W_BOX, 0.1, 0.0, TABLE_TOP)
    assert facts(TABLE, PINK_TRASHBIN, inside, w) == {
        "PINK_TRASHBIN isOn TABLE",
        "SMALL_BOX isIn PINK_TRASHBIN",
        "W_BOX isOn TABLE",
        "PINK_TRASHBIN isNextTo W_BOX",
    }


def test_two_boxes_in_the_same_trashbin_are_next_to_each_other() -> None:
    one = at(entity("ONE", (0.1, 0.1, 0.1)), 0.44, 0.0, TABLE_TOP + 0.01)
    two = at(entity("TWO", (0.1, 0.1, 0.1)), 0.56, 0.0, TABLE_TOP + 0.01)
    assert facts(TABLE, PINK_TRASHBIN, one, two) == {
        "PINK_TRASHBIN isOn TABLE",
        "ONE isIn PINK_TRASHBIN",
        "TWO isIn PINK_TRASHBIN",
        "ONE isNextTo TWO",
    }


def test_an_entity_placed_twice_is_refused() -> None:
    with pytest.raises(ValueError, match="W_BOX placed twice"):
        facts(at(W_BOX, 0.0, 0.0, TABLE_TOP), at(W_BOX, 0.5, 0.0, TABLE_TOP))


def test_an_inverted_box_is_refused() -> None:
    with pytest.raises(ValueError, match="inverted"):
        Placed("X", "Box", True, None, (1.0, 0.0, 0.0), (0.0, 1.0, 1.0))


def test_place_all_places_the_entities_with_a_pose_in_id_order() -> None:
    entities = {"W_BOX": W_BOX, "B_BOX": B_BOX, "SMALL_BOX": SMALL}
    poses = {
        "W_BOX": Pose((0.0, 0.0, 1.0)),
        "B_BOX": Pose((1.0, 0.0, 1.0)),
        "GHOST": Pose((0, 0, 0)),
    }
    assert [p.id for p in place_all(entities, poses)] == ["B_BOX", "W_BOX"]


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


def directions(
    *placed: Placed, turn_deg: float = 0.0, previous: Iterable[str] = ()
) -> frozenset[str]:
    out = agent_relative_facts(
        placed, {"PATRICK": patrick(turn_deg)}, SPECS, frozenset(previous), SETTINGS
    )
    return frozenset(f for f in out if "isReachableBy" not in f)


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
    assert out == {"SMALL_BOX isInFrontOf PATRICK"}


def test_an_absent_agent_gets_no_facts() -> None:
    out = agent_relative_facts(
        [box_at_bearing(0, 0.3)], {"PATRICK": patrick(present=False)}, SPECS, NOTHING, SETTINGS
    )
    assert out == NOTHING


def test_a_box_right_above_the_body_has_no_direction_but_is_reachable() -> None:
    above = at(SMALL, 0.0, 0.0, 1.3)
    out = agent_relative_facts([above], {"PATRICK": patrick()}, SPECS, NOTHING, SETTINGS)
    assert out == {"SMALL_BOX isReachableBy PATRICK"}


def test_facts_are_computed_for_every_agent() -> None:
    robot = AgentState(Pose((2.0, 0.0, 0.6), yaw(180)), Pose((2.0, 0.0, 1.2)))
    out = agent_relative_facts(
        [box_at_bearing(0)], {"PATRICK": patrick(), "ROBOT": robot}, SPECS, NOTHING, SETTINGS
    )
    assert out == {"SMALL_BOX isInFrontOf PATRICK", "SMALL_BOX isInFrontOf ROBOT"}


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
    out = agent_relative_facts([box], {agent: patrick()}, specs, frozenset(previous), SETTINGS)
    return f"SMALL_BOX isReachableBy {agent}" in out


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
    return motion_facts(before, after, dt, frozenset(previous), SETTINGS)


def test_a_box_moving_at_20cm_per_second_is_moving() -> None:
    assert moving(0.2) == {"W_BOX isMoving true"}


def test_a_still_box_has_no_moving_fact_at_all() -> None:
    assert moving(0.0) == NOTHING
    assert moving(0.01, previous={"W_BOX isMoving true"}) == NOTHING


def test_a_slowing_box_keeps_moving_down_to_the_leave_speed() -> None:
    assert moving(0.03) == NOTHING
    assert moving(0.03, previous={"W_BOX isMoving true"}) == {"W_BOX isMoving true"}


def test_without_elapsed_time_the_previous_motion_is_kept() -> None:
    assert moving(0.0, dt=0.0, previous={"W_BOX isMoving true"}) == {"W_BOX isMoving true"}
    assert moving(0.0, dt=0.0) == NOTHING


def test_an_object_seen_for_the_first_time_has_no_speed() -> None:
    out = motion_facts({}, {"W_BOX": (1.0, 0.0, 0.0)}, 0.1, NOTHING, SETTINGS)
    assert out == NOTHING


# -- properties ------------------------------------------------------------------------------------

IDS = ("A", "B", "C", "D", "E", "F", "G")


@st.composite
def scenes(draw: st.DrawFn) -> list[Placed]:
    """The table, and a few boxes and containers on it, beside it or in the air."""
    out = [TABLE]
    for k in range(draw(st.integers(1, len(IDS)))):
        side = st.floats(0.03, 0.4)
        size = (draw(side), draw(side), draw(side))
        container = draw(st.sampled_from([None, ContainerState.OPEN, ContainerState.CLOSED]))
        e = entity(IDS[k], size, movable=draw(st.booleans()), container=container)
        x, y = draw(st.floats(-1.2, 1.2)), draw(st.floats(-0.8, 0.8))
        bottom = draw(st.sampled_from([0.0, TABLE_TOP])) + draw(st.floats(-0.05, 0.4))
        out.append(at(e, x, y, bottom, draw(st.floats(0, 90))))
    return out


@settings(max_examples=80, deadline=None)
@given(scene=scenes(), turn=st.floats(-180, 180), seed=st.integers(0, 1000))
def test_facts_do_not_depend_on_the_input_order_nor_on_the_call(
    scene: list[Placed], turn: float, seed: int
) -> None:
    shuffled = list(scene)
    random.Random(seed).shuffle(shuffled)
    first = spatial_facts(scene, NOTHING, SETTINGS)
    assert spatial_facts(shuffled, NOTHING, SETTINGS) == first
    again = spatial_facts(scene, first, SETTINGS)
    assert spatial_facts(shuffled, first, SETTINGS) == again
    assert spatial_facts(scene, first, SETTINGS) == again
    agents = {"PATRICK": patrick(turn), "ROBOT": patrick(-turn)}
    relative = agent_relative_facts(scene, agents, SPECS, NOTHING, SETTINGS)
    assert agent_relative_facts(shuffled, agents, SPECS, NOTHING, SETTINGS) == relative
    assert agent_relative_facts(shuffled, agents, SPECS, relative, SETTINGS) == (
        agent_relative_facts(scene, agents, SPECS, relative, SETTINGS)
    )
    # next to: once per pair, never with something it is on or in
    pairs = [f.split(" isNextTo ") for f in first if " isNextTo " in f]
    assert all(a < b for a, b in pairs)
    for a, b in pairs:
        for rel in ("isOn", "isIn"):
            assert f"{a} {rel} {b}" not in first
            assert f"{b} {rel} {a}" not in first


def band(enter: float, leave: float) -> st.SearchStrategy[float]:
    """Values strictly between a hysteresis' two thresholds."""
    span = leave - enter
    return st.floats(enter + span * 1e-3, leave - span * 1e-3)


def stays(fact: str, held: bool, outputs: Iterable[frozenset[str]]) -> bool:
    return all((fact in out) == held for out in outputs)


Step = Callable[[float, frozenset[str]], frozenset[str]]


def run_held(step: Step, values: list[float], held: bool, fact: str) -> list[frozenset[str]]:
    """Feed each frame's facts back as the next frame's ``previous``."""
    previous = frozenset({fact}) if held else NOTHING
    outputs: list[frozenset[str]] = []
    for v in values:
        previous = step(v, previous)
        outputs.append(previous)
    return outputs


@settings(max_examples=60, deadline=None)
@given(gaps=st.lists(band(0.04, 0.08), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_on_for_gaps_between_enter_and_leave(
    gaps: list[float], held: bool
) -> None:
    def step(gap: float, previous: frozenset[str]) -> frozenset[str]:
        return spatial_facts([TABLE, at(W_BOX, 0.0, 0.0, TABLE_TOP + gap)], previous, SETTINGS)

    assert stays("W_BOX isOn TABLE", held, run_held(step, gaps, held, "W_BOX isOn TABLE"))


@settings(max_examples=60, deadline=None)
@given(gaps=st.lists(band(0.30, 0.36), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_next_to_for_distances_between_enter_and_leave(
    gaps: list[float], held: bool
) -> None:
    a, b = entity("A", (0.3, 0.3, 0.3)), entity("B", (0.3, 0.3, 0.3))

    def step(gap: float, previous: frozenset[str]) -> frozenset[str]:
        placed = [at(a, 0.0, 0.0, TABLE_TOP), at(b, 0.3 + gap, 0.0, TABLE_TOP)]
        return spatial_facts(placed, previous, SETTINGS)

    assert stays("A isNextTo B", held, run_held(step, gaps, held, "A isNextTo B"))


@settings(max_examples=60, deadline=None)
@given(outs=st.lists(band(0.01, 0.03), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_in_for_protrusions_between_enter_and_leave(
    outs: list[float], held: bool
) -> None:
    def step(out: float, previous: frozenset[str]) -> frozenset[str]:
        box = at(SMALL, 0.65 + out - 0.05, 0.0, TABLE_TOP + 0.01)
        return spatial_facts([PINK_TRASHBIN, box], previous, SETTINGS)

    fact = "SMALL_BOX isIn PINK_TRASHBIN"
    assert stays(fact, held, run_held(step, outs, held, fact))


@settings(max_examples=60, deadline=None)
@given(reaches=st.lists(band(0.75, 0.85), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_reachability_between_enter_and_leave(
    reaches: list[float], held: bool
) -> None:
    def step(distance: float, previous: frozenset[str]) -> frozenset[str]:
        box = at(SMALL, distance + 0.05, 0.0, 0.825)
        return agent_relative_facts([box], {"PATRICK": patrick()}, SPECS, previous, SETTINGS)

    fact = "SMALL_BOX isReachableBy PATRICK"
    assert stays(fact, held, run_held(step, reaches, held, fact))


@settings(max_examples=60, deadline=None)
@given(speeds=st.lists(band(0.02, 0.05), min_size=1, max_size=5), held=st.booleans())
def test_hysteresis_never_flips_moving_for_speeds_between_enter_and_leave(
    speeds: list[float], held: bool
) -> None:
    def step(speed: float, previous: frozenset[str]) -> frozenset[str]:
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

    def step(over: float, previous: frozenset[str]) -> frozenset[str]:
        return directions(box_at_bearing(edge + sign * away * over), previous=previous)

    assert stays(fact, True, run_held(step, past, True, fact))


# -- the broad phase ---------------------------------------------------------------------------


_extent = st.floats(0.0, 2.0, allow_nan=False)
_start = st.floats(-5.0, 5.0, allow_nan=False)


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.tuples(_start, _extent, st.booleans()), min_size=1, max_size=30),
    st.floats(0.0, 1.0, allow_nan=False),
)
def test_the_broad_phase_finds_every_pair_close_enough_along_x(
    spans: list[tuple[float, float, bool]], margin: float
) -> None:
    lo = np.array([[x, 0.0, 0.0] for x, _, _ in spans])
    hi = np.array([[x + size, 1.0, 1.0] for x, size, _ in spans])
    movable = np.array([m for _, _, m in spans], dtype=bool)
    placed = PlacedBoxes(
        ids=[f"E{k:02d}" for k in range(len(spans))],
        lo=lo,
        hi=hi,
        objects=np.flatnonzero(movable).astype(np.intp),
        containers=np.zeros(0, dtype=np.intp),
    )
    rows = placed.objects
    i, j = _near_in_x(placed, rows, margin)
    found = sorted(zip(i.tolist(), j.tolist(), strict=True))
    overlap = np.minimum.outer(hi[rows, 0], hi[:, 0]) - np.maximum.outer(lo[rows, 0], lo[:, 0])
    r, c = np.nonzero(overlap >= -margin)
    assert found == sorted(zip(rows[r].tolist(), c.tolist(), strict=True))
