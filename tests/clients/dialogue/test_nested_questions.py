"""Questions about what one believes another believes, on the paper's scenes played by the real
app in-process: answered from the chain's model (``PATRICK~BOB``), which the embedded geometry
worker writes, and after the robot tells Patrick, in public or in private.

Answers derived by hand. Fig. 1(c): while Patrick was away the white box was moved from beside
the grey box to beside the pink trashbin; Bob saw it all, and saw Patrick leave and come back,
unable to see it from the door. So Patrick believes it by the grey box, and that Bob and the
robot do (he left before the move); Bob believes Patrick believes it by the grey box. The black
box never moved: everyone knows where it is. Fig. 2(c): the black box was taken away while
Patrick was out; back, he sees it is not where it was, so he knows he does not know, and Bob, who
watches him, believes so too."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from api.app import create_app
from api.settings import ServerSettings
from clients import KnowledgeClient
from clients.dialogue import Dialogue, Reply, ReplyKind
from clients.worker import WorkerClient
from geometry.scenario.loader import SCENARIOS_DIR
from tests.api.conftest import AppTransport

BOB = "BOB"
GREY = "on the table, next to the grey box."
PINK = "on the table, next to the pink trashbin."


def served(scenario: str, step: str) -> Iterator[tuple[TestClient, Dialogue]]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / f"{scenario}.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
    ):
        http.post("/geometry/replay", json={"until": step}).raise_for_status()
        yield http, Dialogue(kb)


@pytest.fixture(scope="module")
def fig1c() -> Iterator[Dialogue]:
    for _, dialogue in served("paper-fig1", "c_patrick_back"):
        yield dialogue


@pytest.fixture(scope="module")
def fig2c() -> Iterator[Dialogue]:
    for _, dialogue in served("paper-fig2", "c_patrick_back"):
        yield dialogue


@pytest.fixture
def fig1c_to_tell() -> Iterator[tuple[TestClient, Dialogue]]:
    yield from served("paper-fig1", "c_patrick_back")


FIG1C = {
    "Where does Patrick think the white box is?": f"Patrick thinks it is {GREY}",
    "Where does Patrick think Bob thinks the white box is?": (
        f"Patrick thinks Bob thinks it is {GREY}"
    ),
    "Where does Bob think Patrick thinks the white box is?": (
        f"Bob thinks Patrick thinks it is {GREY}"
    ),
    "Where does Patrick think you think the white box is?": f"Patrick thinks I think it is {GREY}",
    "Does Patrick know where the white box is?": f"No, Patrick thinks it is {GREY}",
    "Does Bob know where the white box is?": "Yes, Bob knows where it is.",
    "Does Bob think Patrick knows where the white box is?": (
        f"No, Bob thinks Patrick thinks it is {GREY}"
    ),
    "Does Patrick think Bob knows where the white box is?": (
        "Yes, Patrick thinks Bob knows where it is."
    ),
    "Does Patrick know where the black box is?": "Yes, Patrick knows where it is.",
    "Does Bob think Patrick knows where the black box is?": (
        "Yes, Bob thinks Patrick knows where it is."
    ),
}


@pytest.mark.parametrize("question", sorted(FIG1C))
def test_fig1c_a_false_belief_and_what_each_believes_of_it(fig1c: Dialogue, question: str) -> None:
    reply = fig1c.reply(BOB, question)
    assert (reply.text, reply.kind) == (FIG1C[question], ReplyKind.ANSWER)
    assert reply.referent == ("B_BOX" if "black" in question else "W_BOX")


FIG2C = {
    "Does Patrick know where the black box is?": "No, Patrick does not know where it is.",
    "Does Bob think Patrick knows where the black box is?": (
        "No, Bob thinks Patrick does not know where it is."
    ),
    "Where does Bob think Patrick thinks the black box is?": (
        "Bob thinks Patrick does not know where it is."
    ),
    "Where does Patrick think the black box is?": "Patrick does not know where it is.",
    "Does Patrick know where the white box is?": "Yes, Patrick knows where it is.",
}


@pytest.mark.parametrize("question", sorted(FIG2C))
def test_fig2c_a_lack_of_belief_known_at_every_depth(fig2c: Dialogue, question: str) -> None:
    reply = fig2c.reply(BOB, question)
    assert (reply.text, reply.kind) == (FIG2C[question], ReplyKind.ANSWER)


def test_a_chain_deeper_than_the_worker_writes_is_not_known(fig1c: Dialogue) -> None:
    reply = fig1c.reply(BOB, "Where does Patrick think Bob thinks Patrick thinks the white box is?")
    assert reply == Reply(
        "I do not know where Patrick thinks Bob thinks Patrick thinks it is.",
        ReplyKind.DO_NOT_KNOW,
        referent="W_BOX",
        candidates=("W_BOX",),
    )


def test_a_believer_the_robot_does_not_know_of_is_said_so(fig1c: Dialogue) -> None:
    reply = fig1c.reply(BOB, "Does Patrick think Carol knows where the white box is?")
    assert reply == Reply("I do not know of anyone called Carol.", ReplyKind.UNKNOWN_AGENT)


def test_a_believer_named_twice_in_a_row_counts_once(fig1c: Dialogue) -> None:
    reply = fig1c.reply(BOB, "Where does Patrick think Patrick thinks the white box is?")
    assert reply.text == f"Patrick thinks it is {GREY}"


def test_the_reference_is_still_resolved_in_the_speaker_s_model(fig1c: Dialogue) -> None:
    reply = fig1c.reply(BOB, "Does Patrick know where the box is?")
    assert reply.kind is ReplyKind.CLARIFY


def test_told_in_private_patrick_knows_and_bob_does_not_know_he_does(
    fig1c_to_tell: tuple[TestClient, Dialogue],
) -> None:
    http, dialogue = fig1c_to_tell
    told = {"agent": "PATRICK", "object": "W_BOX", "private": True}
    http.post("/geometry/tell", json=told).raise_for_status()
    answers = {
        "Does Patrick know where the white box is?": "Yes, Patrick knows where it is.",
        "Where does Patrick think you think the white box is?": (
            f"Patrick thinks I think it is {PINK}"
        ),
        "Does Bob think Patrick knows where the white box is?": (
            f"No, Bob thinks Patrick thinks it is {GREY}"
        ),
        "Does Patrick think Bob knows where the white box is?": (
            f"No, Patrick thinks Bob thinks it is {GREY}"
        ),
    }
    assert {q: dialogue.reply(BOB, q).text for q in answers} == answers


def test_told_in_public_bob_overhears_and_both_know_the_other_knows(
    fig1c_to_tell: tuple[TestClient, Dialogue],
) -> None:
    http, dialogue = fig1c_to_tell
    http.post("/geometry/tell", json={"agent": "PATRICK", "object": "W_BOX"}).raise_for_status()
    answers = {
        "Does Patrick know where the white box is?": "Yes, Patrick knows where it is.",
        "Does Bob think Patrick knows where the white box is?": (
            "Yes, Bob thinks Patrick knows where it is."
        ),
        "Does Patrick think Bob knows where the white box is?": (
            "Yes, Patrick thinks Bob knows where it is."
        ),
        "Where does Bob think Patrick thinks the white box is?": (
            f"Bob thinks Patrick thinks it is {PINK}"
        ),
    }
    assert {q: dialogue.reply(BOB, q).text for q in answers} == answers


def test_an_answer_tells_the_speaker_and_bob_overhears_it() -> None:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
    with (
        TestClient(create_app(settings)) as http,
        KnowledgeClient(transport=AppTransport(http)) as kb,
        WorkerClient("http://testserver/geometry", transport=AppTransport(http)) as worker,
    ):
        http.post("/geometry/replay", json={"until": "c_patrick_back"}).raise_for_status()
        told: list[tuple[str, str]] = []

        def tell(agent: str, obj: str) -> object:
            told.append((agent, obj))
            return worker.tell(agent, obj)

        dialogue = Dialogue(kb, tell=tell)
        bob_asks = "Does Bob think Patrick knows where the white box is?"
        assert dialogue.reply(BOB, bob_asks).text.startswith("No, ")
        assert told == []  # (a question about beliefs tells nobody anything)
        answer = dialogue.reply("PATRICK", "Where is the white box?")
        assert answer.text == f"It is {PINK}"
        assert told == [("PATRICK", "W_BOX")]
        assert dialogue.reply(BOB, bob_asks).text == "Yes, Bob thinks Patrick knows where it is."
        assert dialogue.reply(BOB, "Does Patrick know where the white box is?").text == (
            "Yes, Patrick knows where it is."
        )
