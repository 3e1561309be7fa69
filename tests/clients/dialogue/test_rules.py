"""The pure rules: which candidates a speaker may mean, and what to tell a human looking for
something."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from clients.beliefs import BeliefSnapshot, Location
from clients.dialogue.proactive import what_to_tell
from clients.dialogue.resolution import narrow

COLORS = {"B_BOX": {"black"}, "W_BOX": {"white"}, "GREY_BOX": {"grey"}}
BOXES = ("B_BOX", "GREY_BOX", "W_BOX")


def test_a_colour_keeps_the_candidates_of_that_colour() -> None:
    assert narrow(BOXES, COLORS, "white") == ("W_BOX",)
    assert narrow(BOXES, COLORS, "WHITE") == ("W_BOX",)
    assert narrow(BOXES, COLORS, "red") == ()


def test_where_means_the_one_whose_location_the_speaker_does_not_know() -> None:
    assert narrow(BOXES, COLORS, unknown_location={"B_BOX"}) == ("B_BOX",)


def test_among_several_the_movable_objects_are_meant() -> None:
    movable = {"B_BOX", "W_BOX"}
    assert narrow(BOXES, COLORS, movable=movable) == ("B_BOX", "W_BOX")
    assert narrow(BOXES, COLORS, "grey", movable=movable) == ("GREY_BOX",)
    assert narrow(BOXES, COLORS, movable=set()) == BOXES
    assert narrow(BOXES, COLORS, movable=movable, unknown_location={"B_BOX"}) == ("B_BOX",)


def test_without_a_where_question_the_unknown_location_does_not_narrow() -> None:
    assert narrow(BOXES, COLORS) == BOXES


def test_when_he_knows_where_each_one_is_all_remain() -> None:
    assert narrow(BOXES, COLORS, unknown_location=set()) == BOXES


def test_when_he_knows_the_place_of_none_all_of_those_remain() -> None:
    assert narrow(BOXES, COLORS, unknown_location={"B_BOX", "W_BOX"}) == ("B_BOX", "W_BOX")


def test_a_colour_wins_over_the_unknown_location() -> None:
    # "where is the white box?": he means the white one, even if he knows where it is
    assert narrow(BOXES, COLORS, "white", unknown_location={"B_BOX"}) == ("W_BOX",)


def loc(*pairs: tuple[str, str]) -> Location:
    return frozenset(pairs)


def snapshot(
    robot: Mapping[str, Location],
    patrick: Mapping[str, Location],
    unknown: frozenset[str] = frozenset(),
) -> BeliefSnapshot:
    return BeliefSnapshot(
        robot="ROBOT",
        humans=("PATRICK",),
        objects=("B_BOX", "W_BOX"),
        locations=MappingProxyType(
            {"ROBOT": MappingProxyType(dict(robot)), "PATRICK": MappingProxyType(dict(patrick))}
        ),
        unknown=MappingProxyType({"ROBOT": frozenset(), "PATRICK": unknown}),
        reachable=MappingProxyType({}),
    )


ROBOTS_W_BOX = loc(("isOn", "TABLE"), ("isNextTo", "PINK_TRASHBIN"))
PATRICKS_W_BOX = loc(("isOn", "TABLE"), ("isNextTo", "GREY_BOX"))


def test_a_false_belief_gets_told_what_he_does_not_already_believe() -> None:
    beliefs = snapshot({"W_BOX": ROBOTS_W_BOX}, {"W_BOX": PATRICKS_W_BOX})
    assert what_to_tell(beliefs, "PATRICK", "W_BOX") == loc(("isNextTo", "PINK_TRASHBIN"))


def test_in_a_container_he_is_told_that_it_is_in_it() -> None:
    robots = loc(("isIn", "PINK_TRASHBIN"), ("isOn", "TABLE"))
    beliefs = snapshot({"W_BOX": robots}, {"W_BOX": PATRICKS_W_BOX})
    assert what_to_tell(beliefs, "PATRICK", "W_BOX") == loc(("isIn", "PINK_TRASHBIN"))


def test_believing_more_than_the_robot_knows_gets_all_the_robot_knows() -> None:
    beliefs = snapshot({"W_BOX": loc(("isOn", "TABLE"))}, {"W_BOX": PATRICKS_W_BOX})
    assert what_to_tell(beliefs, "PATRICK", "W_BOX") == loc(("isOn", "TABLE"))


def test_a_shared_belief_an_unknown_one_or_a_robot_unknown_one_gets_nothing() -> None:
    shared = snapshot({"W_BOX": ROBOTS_W_BOX}, {"W_BOX": ROBOTS_W_BOX})
    assert what_to_tell(shared, "PATRICK", "W_BOX") is None
    unknown = snapshot({"W_BOX": ROBOTS_W_BOX}, {}, unknown=frozenset({"W_BOX"}))
    assert what_to_tell(unknown, "PATRICK", "W_BOX") is None
    robot_unknown = snapshot({}, {"W_BOX": PATRICKS_W_BOX})
    assert what_to_tell(robot_unknown, "PATRICK", "W_BOX") is None
