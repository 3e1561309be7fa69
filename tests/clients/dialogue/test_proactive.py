"""Proactive help, end to end over a real server on a loopback socket: the geometry worker
replays the paper's scenes into it (``ClientSink``), the helper listens to the server's events.

To see what was said *by* a step, and so also that nothing was said before, the test adds a
marker fact after the step and waits for its event: the marker's subscription shares the
helper's events socket, and the server sends a socket its events in the order of the revisions,
so once the marker's event has come, every event of the step's revisions has been handled (the
callbacks run one at a time, in order)."""

from __future__ import annotations

import itertools
import queue
from collections.abc import Callable, Iterator

import httpx
import pytest

from clients import KnowledgeClient
from clients.dialogue import ProactiveHelper, Utterance
from clients.errors import UnknownAgent
from clients.types import Event
from geometry.replay import replay
from geometry.scenario.loader import Step, paper_scenario
from geometry.worker import Worker
from tests.e2e.conftest import LiveServer
from worker.http_sink import ClientSink

PATRICK = "PATRICK"
MARKER = "DIALOGUE_TEST_MARKER"
#: the agents of the paper's scenes, known before the story starts (the helper subscribes to
#: each human's model, so the humans must be known to the robot when it starts)
AGENTS = ["ROBOT rdf:type Robot", "PATRICK rdf:type Human", "BOB rdf:type Human"]
#: a failure guard only: the events come within milliseconds
WAIT_S = 10.0


class Heard:
    """What the robot says, in the order the events came, between markers."""

    def __init__(self, kb: KnowledgeClient) -> None:
        self._kb = kb
        self._items: queue.SimpleQueue[Utterance | str] = queue.SimpleQueue()
        self._numbers = itertools.count()
        kb.subscribe([f"{MARKER} hasMark ?mark"], self._on_mark)

    def say(self, utterance: Utterance) -> None:
        self._items.put(utterance)

    def _on_mark(self, event: Event) -> None:
        for binding in event.bindings:
            self._items.put(str(binding["mark"]))

    def since_last(self) -> list[Utterance]:
        """Everything said since the last call, once every change made so far is handled."""
        mark = f"mark-{next(self._numbers)}"
        self._kb.add([f'{MARKER} hasMark "{mark}"'])
        said: list[Utterance] = []
        while (item := self._items.get(timeout=WAIT_S)) != mark:
            assert isinstance(item, Utterance), f"an unexpected mark {item!r}"
            said.append(item)
        return said


@pytest.fixture
def kb(live_server: LiveServer) -> Iterator[KnowledgeClient]:
    with KnowledgeClient(live_server.url) as client:
        yield client


def replay_listening(kb: KnowledgeClient, scenario: str) -> dict[str, list[Utterance]]:
    """Replay ``scenario`` with the helper on Patrick: what it said during each step."""
    kb.add(AGENTS)
    heard = Heard(kb)
    said: dict[str, list[Utterance]] = {}

    def on_step(step: Step, worker: Worker) -> None:
        said[step.name] = heard.since_last()

    with ProactiveHelper(kb, [PATRICK], say=heard.say):
        replay(paper_scenario(scenario), ClientSink(kb), on_step=on_step)
    return said


def test_patrick_looking_where_he_falsely_believes_the_white_box_is_told_where_it_is(
    kb: KnowledgeClient,
) -> None:
    said = replay_listening(kb, "paper-fig1")
    assert said == {
        # he looks at the black box, whose place he knows: nothing to tell
        "a_all_present": [],
        "b_patrick_away": [],
        "c_patrick_back": [],
        "d_patrick_looks_behind_grey_box": [
            Utterance(
                to=PATRICK,
                text="The object you are looking for is next to the pink trashbin.",
                about="W_BOX",
            )
        ],
    }


def test_looking_at_an_object_whose_place_he_knows_says_nothing(kb: KnowledgeClient) -> None:
    # Fig. 5: he looks at the black box at first, and at the end walks round and sees the white
    # box at its new place: his belief is the robot's by the time he looks at it
    said = replay_listening(kb, "paper-fig5")
    assert all(not utterances for utterances in said.values()), said
    assert kb.model(PATRICK).find(["?thing isLookedAtBy PATRICK"]) == [{"thing": "W_BOX"}]


# -- a scene written by hand: once per place, containers, a helper started late -------------------

SCENE = [
    *AGENTS,
    "TABLE rdf:type Table",
    "GREY_BOX rdf:type Box",
    'GREY_BOX hasColor "grey"',
    "PINK_TRASHBIN rdf:type Trashbin",
    'PINK_TRASHBIN hasColor "pink"',
    "W_BOX rdf:type Box",
    "W_BOX rdf:type MovableObject",
    'W_BOX hasColor "white"',
    "W_BOX isOn TABLE",
]
LOOKS = "PATRICK looksAt W_BOX"


def false_belief(kb: KnowledgeClient) -> None:
    """The robot has the white box next to the trashbin; Patrick, next to the grey box."""
    kb.add([*SCENE, "W_BOX isNextTo PINK_TRASHBIN"])
    kb.model(PATRICK).add([*SCENE, "W_BOX isNextTo GREY_BOX"])


def test_the_same_help_is_given_once_and_again_when_the_object_has_moved(
    kb: KnowledgeClient,
) -> None:
    false_belief(kb)
    heard = Heard(kb)
    patrick = kb.model(PATRICK)
    with ProactiveHelper(kb, [PATRICK], say=heard.say):
        patrick.add([LOOKS])
        assert [u.text for u in heard.since_last()] == [
            "The object you are looking for is next to the pink trashbin."
        ]
        # he looks away and back: he has been told already
        patrick.remove([LOOKS])
        patrick.add([LOOKS])
        assert heard.since_last() == []
        # the robot puts it in the trashbin; he looks again, still believing it by the grey box
        kb.revise(add=["W_BOX isIn PINK_TRASHBIN"], remove=["W_BOX isNextTo PINK_TRASHBIN"])
        patrick.remove([LOOKS])
        patrick.add([LOOKS])
        assert heard.since_last() == [
            Utterance(PATRICK, "The object you are looking for is in the pink trashbin.", "W_BOX")
        ]


def test_a_helper_started_while_he_looks_helps_at_once(kb: KnowledgeClient) -> None:
    false_belief(kb)
    kb.model(PATRICK).add([LOOKS])
    heard = Heard(kb)
    with ProactiveHelper(kb, [PATRICK], say=heard.say):
        assert [u.about for u in heard.since_last()] == ["W_BOX"]


def test_nothing_is_said_once_stopped(kb: KnowledgeClient) -> None:
    false_belief(kb)
    heard = Heard(kb)
    helper = ProactiveHelper(kb, [PATRICK], say=heard.say).start()
    assert helper.active
    helper.stop()
    assert not helper.active
    kb.model(PATRICK).add([LOOKS])
    assert heard.since_last() == []


def test_a_human_the_robot_does_not_know_is_refused_at_start(kb: KnowledgeClient) -> None:
    false_belief(kb)
    helper = ProactiveHelper(kb, [PATRICK, "NOBODY"], say=lambda u: None)
    with pytest.raises(UnknownAgent, match="NOBODY"):
        helper.start()
    assert not helper.active


# -- a move in the middle of the helper's read ---------------------------------------------------


class MovesDuringARead(httpx.BaseTransport):
    """HTTP into the live server; once :attr:`armed`, the helper's next read (``POST /finds``,
    the robot's model and Patrick's at once) has ``move`` happen just before it."""

    def __init__(self, move: Callable[[], None]) -> None:
        self._inner = httpx.HTTPTransport()
        self._move = move
        self.armed = False
        self.moved = False

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        if self.armed and request.url.path == "/finds" and PATRICK.encode() in request.read():
            self.armed = False
            self._move()
            self.moved = True
        return self._inner.handle_request(request)

    def close(self) -> None:
        self._inner.close()


def test_a_move_during_the_read_never_has_him_told_the_place_before_it(
    live_server: LiveServer, kb: KnowledgeClient
) -> None:
    """Bob moves the white box just as Patrick, who knows where it was, looks at it: the move
    is one revision of both models (a frame), and the helper reading the robot's model before
    it and Patrick's after it would see a false belief and tell him the place before the move."""
    kb.add([*SCENE, "W_BOX isNextTo PINK_TRASHBIN"])
    kb.model(PATRICK).add([*SCENE, "W_BOX isNextTo PINK_TRASHBIN"])
    place = {"add": ["W_BOX isNextTo GREY_BOX"], "remove": ["W_BOX isNextTo PINK_TRASHBIN"]}

    def bob_moves_it() -> None:
        kb.revise_each({"myself": place, PATRICK: place})  # everyone watched him do it

    transport = MovesDuringARead(bob_moves_it)
    with KnowledgeClient(live_server.url, transport=transport) as helpers_kb:
        heard = Heard(helpers_kb)
        with ProactiveHelper(helpers_kb, [PATRICK], say=heard.say):
            transport.armed = True
            kb.model(PATRICK).add([LOOKS])
            assert heard.since_last() == []
    assert transport.moved
    assert kb.model(PATRICK).check(["W_BOX isNextTo GREY_BOX"])
