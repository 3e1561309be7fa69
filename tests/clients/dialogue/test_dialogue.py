"""Patrick's questions on the paper's scenes (section VI-A): what he means is resolved in his
model, the answer comes from the robot's. The embedded geometry worker plays each scene
in-process; ``POST /geometry/replay {"until": STEP}`` stops the story at a step."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.dialogue import NOT_UNDERSTOOD, Dialogue, Reply, ReplyKind
from clients.errors import UnknownAgent
from geometry.scenario.loader import SCENARIOS_DIR
from tests.api.conftest import AppTransport

PATRICK = "PATRICK"


def dialogue_at(scenario: str, step: str) -> Iterator[Dialogue]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / f"{scenario}.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
    ):
        http.post("/geometry/replay", json={"until": step}).raise_for_status()
        yield Dialogue(kb)


@pytest.fixture(scope="module")
def fig2c() -> Iterator[Dialogue]:
    """Fig. 2(c): Patrick back, knowing he does not know where the black box is."""
    yield from dialogue_at("paper-fig2", "c_patrick_back")


@pytest.fixture(scope="module")
def fig1c() -> Iterator[Dialogue]:
    """Fig. 1(c): Patrick back, believing the white box still next to the grey box."""
    yield from dialogue_at("paper-fig1", "c_patrick_back")


# -- Fig. 2(c): a lack of belief -----------------------------------------------------------------


def test_where_is_the_box_means_the_one_patrick_does_not_know_the_place_of(
    fig2c: Dialogue,
) -> None:
    assert fig2c.reply(PATRICK, "Where is the box?") == Reply(
        "It is on the table, next to the pink trashbin.",
        ReplyKind.ANSWER,
        referent="B_BOX",
        candidates=("B_BOX",),
    )


def test_the_white_box_is_answered_where_the_robot_sees_it(fig2c: Dialogue) -> None:
    reply = fig2c.reply(PATRICK, "where is the white box")
    assert (reply.referent, reply.text) == ("W_BOX", "It is on the table, next to the grey box.")


def test_bob_who_saw_everything_is_asked_which_box(fig2c: Dialogue) -> None:
    # Bob knows where every box is: nothing in his model says which one he means
    reply = fig2c.reply("BOB", "Where is the box?")
    assert reply.kind is ReplyKind.CLARIFY
    assert reply.text == "Which one? The black one or the white one?"


# -- Fig. 1(c): a false belief -------------------------------------------------------------------


def test_where_is_the_box_is_ambiguous_for_patrick_who_believes_he_knows_them_all(
    fig1c: Dialogue,
) -> None:
    reply = fig1c.reply(PATRICK, "Where is the box?")
    assert reply.kind is ReplyKind.CLARIFY
    assert reply.referent is None
    # the grey box is a Box too, but a big, fixed one: one asks where the movable ones are
    assert reply.candidates == ("B_BOX", "W_BOX")
    assert reply.text == "Which one? The black one or the white one?"


def test_the_grey_box_is_still_named_by_its_colour(fig1c: Dialogue) -> None:
    reply = fig1c.reply(PATRICK, "Where is the grey box?")
    assert reply.referent == "GREY_BOX"
    # furniture too stands on something: GREY_BOX isOn TABLE is in the robot's model
    assert reply.text == "It is on the table, next to the black box."


def test_the_white_box_is_where_the_robot_sees_it_not_where_patrick_believes(
    fig1c: Dialogue,
) -> None:
    reply = fig1c.reply(PATRICK, "Where is the white box?")
    assert reply == Reply(
        "It is on the table, next to the pink trashbin.",
        ReplyKind.ANSWER,
        referent="W_BOX",
        candidates=("W_BOX",),
    )


def test_what_is_on_the_table_lists_the_boxes_on_it(fig1c: Dialogue) -> None:
    # the furniture standing on it too: the grey box and the trashbin are on the table
    reply = fig1c.reply(PATRICK, "What is on the table?")
    assert reply.kind is ReplyKind.ANSWER
    assert reply.referent == "TABLE"
    assert reply.text == (
        "The black box, the grey box, the pink trashbin and the white box are on the table."
    )


def test_what_is_next_to_the_trashbin_comes_from_the_robot_s_model(fig1c: Dialogue) -> None:
    assert fig1c.reply(PATRICK, "what is next to the pink trashbin?").text == (
        "The white box is next to the pink trashbin."
    )


def test_nothing_in_the_trashbin(fig1c: Dialogue) -> None:
    assert fig1c.reply(PATRICK, "What is in the pink trashbin?").text == (
        "Nothing is in the pink trashbin."
    )


@pytest.mark.parametrize(
    "utterance", ["Where are the boxes?", "Pick up the box.", "hello", "where is box", ""]
)
def test_a_question_outside_the_grammar_is_not_understood(fig1c: Dialogue, utterance: str) -> None:
    assert fig1c.reply(PATRICK, utterance) == Reply(NOT_UNDERSTOOD, ReplyKind.NOT_UNDERSTOOD)
    assert NOT_UNDERSTOOD == "I did not understand."


def test_a_noun_no_class_is_labelled_with_is_not_understood(fig1c: Dialogue) -> None:
    for noun in ("boxes", "unicorn"):
        reply = fig1c.reply(PATRICK, f"where is the {noun}?")
        assert reply == Reply(f'I did not understand "{noun}".', ReplyKind.NOT_UNDERSTOOD)


def test_a_colour_nothing_has_is_nothing_he_knows_of(fig1c: Dialogue) -> None:
    assert fig1c.reply(PATRICK, "Where is the red box?") == Reply(
        "I do not know of any red box.", ReplyKind.UNKNOWN_REFERENT
    )


def test_a_thing_the_robot_cannot_place_is_said_so(fig1c: Dialogue) -> None:
    # the table stands on nothing and is next to nothing in the robot's model
    reply = fig1c.reply(PATRICK, "where is the table")
    assert (reply.kind, reply.referent, reply.text) == (
        ReplyKind.DO_NOT_KNOW,
        "TABLE",
        "I do not know where it is.",
    )


def test_an_unknown_speaker_is_refused_by_name(fig1c: Dialogue) -> None:
    with pytest.raises(UnknownAgent, match="NOBODY") as raised:
        fig1c.reply("NOBODY", "Where is the box?")
    assert raised.value.detail == {"agent": "NOBODY"}


# -- a scene written by hand: labels, containers, places that tell apart -------------------------

SCENE = [
    "ROBOT rdf:type Robot",
    "PATRICK rdf:type Human",
    "TABLE rdf:type Table",
    "SHELF rdf:type Shelf",
    "CHAIR rdf:type Chair",
    "PINK_TRASHBIN rdf:type Trashbin",
    'PINK_TRASHBIN hasColor "pink"',
    "W_BOX rdf:type Box",
    "W_BOX rdf:type MovableObject",
    'W_BOX hasColor "white"',
    "B_BOX rdf:type Box",
    "B_BOX rdf:type MovableObject",
    "C_BOX rdf:type Box",
    "C_BOX rdf:type MovableObject",
    'C_BOX rdfs:label "crate"@en',
]
#: the robot put the white box in the trashbin while Patrick believes it on the chair
ROBOT_PLACES = ["W_BOX isIn PINK_TRASHBIN", "B_BOX isOn TABLE", "C_BOX isOn SHELF"]
PATRICK_PLACES = ["W_BOX isOn CHAIR", "B_BOX isOn TABLE", "C_BOX isOn SHELF"]


@pytest.fixture(scope="module")
def handmade() -> Iterator[Dialogue]:
    with (
        TestClient(create_app(ServerSettings(memory=True))) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
    ):
        kb.add([*SCENE, *ROBOT_PLACES])
        kb.model(PATRICK).add([*SCENE, *PATRICK_PLACES])
        yield Dialogue(kb)


def test_in_a_container_the_answer_says_in(handmade: Dialogue) -> None:
    assert handmade.reply(PATRICK, "Where is the white box?").text == (
        "It is in the pink trashbin."
    )
    assert handmade.reply(PATRICK, "What is in the pink trashbin?").text == (
        "The white box is in the pink trashbin."
    )


def test_boxes_no_colour_tells_apart_are_told_apart_by_where_he_believes_they_are(
    handmade: Dialogue,
) -> None:
    reply = handmade.reply(PATRICK, "where is the box")
    assert reply.candidates == ("B_BOX", "C_BOX", "W_BOX")
    assert reply.text == (
        "Which one? The one on the table, the one on the shelf or the one on the chair?"
    )


def test_a_multi_word_class_label_is_a_noun(handmade: Dialogue) -> None:
    reply = handmade.reply(PATRICK, "Where is the movable object?")
    assert reply.kind is ReplyKind.CLARIFY
    assert reply.candidates == ("B_BOX", "C_BOX", "W_BOX")


def test_things_are_named_by_their_label_first(handmade: Dialogue) -> None:
    assert handmade.reply(PATRICK, "What is on the shelf?").text == "The crate is on the shelf."
    assert handmade.reply(PATRICK, "What is on the table?").text == "The box is on the table."
