"""The robot's English: noun phrases and sentences from the facts given to it."""

from __future__ import annotations

import pytest

from clients.dialogue.phrases import (
    ROBOT_SELF,
    Description,
    Placement,
    believed_sentence,
    cannot_tell_apart,
    colored_one,
    do_not_know_of,
    do_not_know_whether,
    join,
    knows_sentence,
    location_sentence,
    looking_for_sentence,
    not_known_sentence,
    noun_phrase,
    placed_one,
    things_sentence,
    thinks,
    which_one,
)

ON_TABLE = Placement("isOn", "the table")
NEXT_TO_TRASHBIN = Placement("isNextTo", "the pink trashbin")


@pytest.mark.parametrize(
    ("thing", "phrase"),
    [
        (Description("PINK_TRASHBIN", color="pink", class_label="trashbin"), "the pink trashbin"),
        (Description("TABLE", class_label="table"), "the table"),
        (Description("GREY_BOX", color="grey", class_label="box"), "the grey box"),
        # a label wins over colour and class
        (
            Description("W_BOX", label="white box", color="white", class_label="box"),
            "the white box",
        ),
        (Description("MUG_1", label="red mug", color="blue", class_label="cup"), "the red mug"),
        # nothing names it: its id
        (Description("THING_42"), "THING_42"),
        (Description("THING_42", color="red"), "THING_42"),
    ],
)
def test_a_thing_is_named_by_its_label_else_its_colour_and_class(
    thing: Description, phrase: str
) -> None:
    assert noun_phrase(thing) == phrase


def test_a_location_says_on_then_next_to() -> None:
    assert location_sentence([NEXT_TO_TRASHBIN, ON_TABLE]) == (
        "It is on the table, next to the pink trashbin."
    )


def test_in_a_container_comes_first() -> None:
    assert location_sentence([Placement("isIn", "the pink trashbin")]) == (
        "It is in the pink trashbin."
    )
    assert location_sentence([ON_TABLE, Placement("isIn", "the pink trashbin")]) == (
        "It is in the pink trashbin, on the table."
    )


def test_several_landmarks_next_to_are_joined_with_and() -> None:
    placements = [
        ON_TABLE,
        NEXT_TO_TRASHBIN,
        Placement("isNextTo", "the grey box"),
        Placement("isNextTo", "the black box"),
    ]
    assert location_sentence(placements) == (
        "It is on the table, next to the pink trashbin, the grey box and the black box."
    )


def test_a_landmark_said_twice_is_said_once() -> None:
    assert location_sentence([ON_TABLE, ON_TABLE]) == "It is on the table."


def test_no_location_is_that_the_robot_does_not_know() -> None:
    assert location_sentence([]) == "I do not know where it is."


def test_a_non_location_predicate_is_refused() -> None:
    with pytest.raises(ValueError, match="isLookedAtBy"):
        location_sentence([Placement("isLookedAtBy", "Patrick")])


def test_the_object_looked_for_is_placed_for_the_human() -> None:
    assert looking_for_sentence([NEXT_TO_TRASHBIN]) == (
        "The object you are looking for is next to the pink trashbin."
    )
    assert looking_for_sentence([Placement("isIn", "the pink trashbin")]) == (
        "The object you are looking for is in the pink trashbin."
    )
    with pytest.raises(ValueError):
        looking_for_sentence([])


def test_what_is_on_a_landmark_lists_the_things_or_says_nothing() -> None:
    assert things_sentence(["the white box", "the black box"], "isOn", "the table") == (
        "The white box and the black box are on the table."
    )
    assert things_sentence(["the white box"], "isNextTo", "the pink trashbin") == (
        "The white box is next to the pink trashbin."
    )
    assert things_sentence([], "isOn", "the table") == "Nothing is on the table."
    assert things_sentence([], "isIn", "the pink trashbin") == "Nothing is in the pink trashbin."


def test_the_question_back_offers_the_candidates() -> None:
    assert which_one([colored_one("black"), colored_one("white")]) == (
        "Which one? The black one or the white one?"
    )
    assert which_one([colored_one("black"), colored_one("grey"), colored_one("white")]) == (
        "Which one? The black one, the grey one or the white one?"
    )
    assert which_one(
        [placed_one([ON_TABLE]), placed_one([Placement("isNextTo", "the grey box")])]
    ) == ("Which one? The one on the table or the one next to the grey box?")


def test_candidates_nothing_tells_apart_are_said_so() -> None:
    assert cannot_tell_apart("box") == "Which box do you mean? I cannot tell them apart."


def test_a_reference_to_nothing_is_said_so() -> None:
    assert do_not_know_of("box") == "I do not know of any box."
    assert do_not_know_of("white box") == "I do not know of any white box."


def test_joining_lists() -> None:
    assert join(["a"]) == "a"
    assert join(["a", "b"]) == "a and b"
    assert join(["a", "b", "c"], "or") == "a, b or c"
    with pytest.raises(ValueError):
        join([])


# -- what one believes another believes ----------------------------------------------------------


def test_believers_are_chained_and_the_robot_speaks_of_itself_as_i() -> None:
    table = [Placement("isOn", "the table")]
    assert thinks(["Patrick", "Bob"]) == "Patrick thinks Bob thinks"
    assert thinks([]) == ""
    assert (
        believed_sentence(["Patrick", ROBOT_SELF], table)
        == "Patrick thinks I think it is on the table."
    )
    assert believed_sentence(["Bob"], table, "No") == "No, Bob thinks it is on the table."
    assert (
        not_known_sentence(["Patrick", ROBOT_SELF], "No")
        == "No, Patrick thinks I do not know where it is."
    )
    assert not_known_sentence(["Patrick"]) == "Patrick does not know where it is."
    assert knows_sentence(["Bob", "Patrick"]) == "Yes, Bob thinks Patrick knows where it is."
    assert do_not_know_whether(["Patrick"]) == "I do not know whether Patrick knows where it is."
    with pytest.raises(ValueError, match="nothing to say"):
        believed_sentence(["Bob"], [])
