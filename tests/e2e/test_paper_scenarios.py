"""The paper's scenarios, replayed over a real knowledge server.

Each scenario of ``geometry/scenario/shipped/`` goes frame by frame through the geometry worker into
a real server on a loopback socket (``ClientSink`` over ``KnowledgeClient``: one acknowledged
revision per frame that changed something). After each step, the robot's model (``myself``)
and Patrick's (``PATRICK``) are queried through the client, inferences included: ``W_BOX isAt
TABLE`` comes from ``isOn`` (a sub-property), ``X isNextTo Y`` from the ``Y isNextTo X`` the
worker wrote (symmetric), ``W_BOX isLookedAtBy PATRICK`` from ``PATRICK looksAt W_BOX``
(``owl:inverseOf``).

Where these checks differ from the paper's extracts (section VI-A), and why:

- the paper writes ``W_BOX notVisibleBy PATRICK``; the ontology has no such property: the worker
  states what is visible, and "not visible" is the absence of ``W_BOX isVisibleBy PATRICK``;
- Fig. 2(c)'s extract has ``B_BOX isVisibleBy PATRICK`` in the robot's model next to ``B_BOX
  hasKnownLocation false`` in Patrick's: the two cannot hold together under Algorithm 2 (an
  agent who sees an object where the robot sees it knows where it is); the scenario follows the
  paper's story (the black box hidden behind the trashbin), so the robot's model has no ``B_BOX
  isVisibleBy PATRICK``;
- the extracts' ``BOX`` (``W_BOX isNextTo BOX``) is the grey box, ``GREY_BOX``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import pytest

from clients import MYSELF, KnowledgeClient
from geometry.beliefs import Algorithm
from geometry.replay import replay
from geometry.scenario.loader import Step, paper_scenario
from geometry.worker import Worker
from tests.e2e.conftest import LiveServer
from tests.geometry.texts import texts
from worker.http_sink import ClientSink

PATRICK = "PATRICK"


def next_to(a: str, b: str) -> tuple[str, str]:
    """Both directions: the worker writes one, the server infers the other."""
    return (f"{a} isNextTo {b}", f"{b} isNextTo {a}")


@dataclass(frozen=True)
class Holds:
    """What one model must answer after a step: ``holds`` are true, ``absent`` are false
    (patterns with variables: no solution)."""

    model: str
    holds: Sequence[str] = ()
    absent: Sequence[str] = ()


Checks = Mapping[str, Sequence[Holds]]


@pytest.fixture
def server(live_server: LiveServer) -> Iterator[KnowledgeClient]:
    with KnowledgeClient(live_server.url) as client:
        yield client


def check_step(server: KnowledgeClient, step: Step, expected: Sequence[Holds]) -> None:
    for want in expected:
        model = server.model(want.model)
        for statement in want.holds:
            assert model.check([statement]), (
                f"after {step.name}, {want.model} should hold {statement!r}; about "
                f"{statement.split()[0]} it has {model.about(statement.split()[0])}"
            )
        for statement in want.absent:
            assert not model.check([statement]), (
                f"after {step.name}, {want.model} should not hold {statement!r}"
            )


def replay_checking(
    server: KnowledgeClient,
    name: str,
    checks: Checks,
    algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS,
    every_step: bool = True,
) -> Worker:
    """Replay the scenario into the server, checking the models after the steps named in
    ``checks`` (with ``every_step``, every step of the scenario must have its checks)."""
    scenario = paper_scenario(name)
    if every_step:
        assert set(checks) == {step.name for step in scenario.steps}
    seen: list[str] = []

    def on_step(step: Step, worker: Worker) -> None:
        if step.name in checks:
            check_step(server, step, checks[step.name])
            seen.append(step.name)

    worker = replay(scenario, ClientSink(server), algorithm=algorithm, on_step=on_step)
    assert sorted(seen) == sorted(checks)
    return worker


# -- Fig. 1: a false belief ----------------------------------------------------------------------

FIG1: Checks = {
    "a_all_present": [
        # everyone saw the white box go behind the grey box
        Holds(
            MYSELF,
            holds=["W_BOX isOn TABLE", "W_BOX isAt TABLE", *next_to("W_BOX", "GREY_BOX")],
            absent=["W_BOX isVisibleBy PATRICK"],
        ),
        Holds(
            PATRICK,
            holds=[
                "W_BOX isOn TABLE",
                *next_to("W_BOX", "GREY_BOX"),
                *next_to("B_BOX", "PINK_TRASHBIN"),
            ],
        ),
    ],
    "b_patrick_away": [
        Holds(
            MYSELF,
            holds=[*next_to("W_BOX", "PINK_TRASHBIN"), *next_to("B_BOX", "GREY_BOX")],
            absent=["W_BOX isNextTo GREY_BOX", "B_BOX isNextTo PINK_TRASHBIN"],
        ),
        # his model is not updated while he is away
        Holds(
            PATRICK,
            holds=[*next_to("W_BOX", "GREY_BOX"), *next_to("B_BOX", "PINK_TRASHBIN")],
            absent=["W_BOX isNextTo PINK_TRASHBIN"],
        ),
    ],
    "c_patrick_back": [
        Holds(
            MYSELF,
            holds=[
                *next_to("W_BOX", "PINK_TRASHBIN"),
                "W_BOX isOn TABLE",
                "W_BOX isAt TABLE",
                *next_to("B_BOX", "GREY_BOX"),
                "B_BOX isOn TABLE",
                "B_BOX isVisibleBy PATRICK",
            ],
            absent=["W_BOX isNextTo GREY_BOX", "W_BOX isVisibleBy PATRICK"],
        ),
        # his false belief: the white box still next to the grey box; the black box updated
        Holds(
            PATRICK,
            holds=[
                *next_to("W_BOX", "GREY_BOX"),
                "W_BOX isOn TABLE",
                "W_BOX isAt TABLE",
                *next_to("B_BOX", "GREY_BOX"),
                "B_BOX isOn TABLE",
                "B_BOX isVisibleBy PATRICK",
            ],
            absent=[
                *next_to("W_BOX", "PINK_TRASHBIN"),
                "B_BOX isNextTo PINK_TRASHBIN",
                "W_BOX hasKnownLocation false",
                "W_BOX isVisibleBy PATRICK",
            ],
        ),
    ],
    "d_patrick_looks_behind_grey_box": [
        Holds(
            MYSELF,
            holds=[
                *next_to("W_BOX", "PINK_TRASHBIN"),
                "W_BOX isOn TABLE",
                "B_BOX isOn TABLE",
                *next_to("B_BOX", "GREY_BOX"),
            ],
            absent=["W_BOX isLookedAtBy PATRICK", "PATRICK looksAt W_BOX"],
        ),
        # he looks where he believes the white box is (and does not see it there)
        Holds(
            PATRICK,
            holds=[
                *next_to("W_BOX", "GREY_BOX"),
                "W_BOX isOn TABLE",
                "W_BOX isLookedAtBy PATRICK",
                "B_BOX isOn TABLE",
                *next_to("B_BOX", "GREY_BOX"),
            ],
            absent=["W_BOX isVisibleBy PATRICK"],
        ),
    ],
}


def test_fig1_patrick_back_keeps_a_false_belief_about_the_white_box(
    server: KnowledgeClient,
) -> None:
    worker = replay_checking(server, "paper-fig1", FIG1)

    # the worker asserted what Patrick looks at; the server inferred what is looked at by him
    assert "PATRICK looksAt W_BOX" in texts(worker.facts[PATRICK])
    assert "W_BOX isLookedAtBy PATRICK" not in texts(worker.facts[PATRICK])
    patrick = server.model(PATRICK)
    assert "W_BOX isLookedAtBy PATRICK" not in patrick.facts(inferred=False)
    # proactive help (section VI-A): what he looks for, and where the robot sees it
    assert patrick.find(["?thing isLookedAtBy PATRICK"]) == [{"thing": "W_BOX"}]
    assert server.find(["W_BOX isNextTo ?where"]) == [{"where": "PINK_TRASHBIN"}]


# -- Fig. 2: a lack of belief --------------------------------------------------------------------

FIG2: Checks = {
    "a_all_present": [
        Holds(
            MYSELF,
            holds=[*next_to("B_BOX", "GREY_BOX"), "B_BOX isVisibleBy PATRICK"],
            absent=["W_BOX isVisibleBy PATRICK"],
        ),
        Holds(PATRICK, holds=[*next_to("B_BOX", "GREY_BOX"), *next_to("W_BOX", "GREY_BOX")]),
    ],
    "b_patrick_away": [
        Holds(
            MYSELF,
            holds=[*next_to("B_BOX", "PINK_TRASHBIN")],
            absent=["B_BOX isNextTo GREY_BOX"],
        ),
        Holds(PATRICK, holds=[*next_to("B_BOX", "GREY_BOX")], absent=["B_BOX hasKnownLocation *"]),
    ],
    "c_patrick_back": [
        # the paper's extract of the robot's model (but B_BOX isVisibleBy PATRICK: see above)
        Holds(
            MYSELF,
            holds=[
                "W_BOX isVisibleBy ROBOT",
                "W_BOX isOn TABLE",
                "B_BOX isVisibleBy ROBOT",
                "B_BOX isOn TABLE",
                *next_to("B_BOX", "PINK_TRASHBIN"),
            ],
            absent=[
                "W_BOX isVisibleBy PATRICK",  # the paper's "W_BOX notVisibleBy PATRICK"
                "B_BOX isVisibleBy PATRICK",
                "B_BOX hasKnownLocation false",
            ],
        ),
        # ... and of Patrick's: he knows he does not know where the black box is
        Holds(
            PATRICK,
            holds=["W_BOX isVisibleBy ROBOT", "W_BOX isOn TABLE", "B_BOX hasKnownLocation false"],
            absent=[
                "W_BOX isVisibleBy PATRICK",
                "B_BOX isAt ?where",
                "B_BOX isOn ?where",
                "B_BOX isNextTo ?what",
                "?what isNextTo B_BOX",
                "B_BOX isVisibleBy ?who",
            ],
        ),
    ],
}


def test_fig2_patrick_back_knows_he_does_not_know_where_the_black_box_is(
    server: KnowledgeClient,
) -> None:
    replay_checking(server, "paper-fig2", FIG2)

    # "Where is the box?": from Patrick's model, the box whose location he does not know...
    patrick = server.model(PATRICK)
    assert patrick.find(["?box rdf:type Box", "?box hasKnownLocation false"]) == [{"box": "B_BOX"}]
    # ... and from the robot's, the answer: "on the table, next to the pink trashbin"
    assert server.find(["B_BOX isOn ?support"]) == [{"support": "TABLE"}]
    assert server.find(["B_BOX isNextTo ?landmark"]) == [{"landmark": "PINK_TRASHBIN"}]


# -- Fig. 5: a belief updated by looking ---------------------------------------------------------

FIG5: Checks = {
    "a_all_present": [
        Holds(
            PATRICK,
            holds=[*next_to("W_BOX", "PINK_TRASHBIN")],
            absent=["W_BOX isVisibleBy PATRICK"],
        )
    ],
    "b_patrick_away": [
        Holds(MYSELF, holds=[*next_to("W_BOX", "GREY_BOX")]),
        Holds(PATRICK, holds=[*next_to("W_BOX", "PINK_TRASHBIN")]),
    ],
    "c_patrick_back": [
        # Fig. 5(a): he thinks the white box is still close to the pink trashbin
        Holds(MYSELF, holds=[*next_to("W_BOX", "GREY_BOX"), "B_BOX isReachableBy PATRICK"]),
        Holds(
            PATRICK,
            holds=[*next_to("W_BOX", "PINK_TRASHBIN"), "B_BOX isOn TABLE"],
            absent=["W_BOX isVisibleBy PATRICK", "W_BOX hasKnownLocation false"],
        ),
    ],
    "d_patrick_sees_w_box": [
        Holds(
            MYSELF,
            holds=[
                *next_to("W_BOX", "GREY_BOX"),
                "W_BOX isVisibleBy PATRICK",
                "W_BOX isLookedAtBy PATRICK",
            ],
        ),
        # Fig. 5(b): he sees it at its new place: his belief is updated in that very frame
        Holds(
            PATRICK,
            holds=[
                *next_to("W_BOX", "GREY_BOX"),
                "W_BOX isOn TABLE",
                "W_BOX isVisibleBy PATRICK",
                "W_BOX isLookedAtBy PATRICK",
            ],
            absent=[*next_to("W_BOX", "PINK_TRASHBIN"), "W_BOX hasKnownLocation false"],
        ),
    ],
}


def test_fig5_patrick_looking_at_the_white_box_updates_his_belief(
    server: KnowledgeClient,
) -> None:
    replay_checking(server, "paper-fig5", FIG5)

    # the planned "inform" is skipped: its effect holds, Patrick places the white box where the
    # robot does
    patrick = server.model(PATRICK)
    for pattern in ("W_BOX isAt ?where", "W_BOX isNextTo ?where"):
        mine = sorted(row["where"] for row in server.find([pattern]))
        his = sorted(row["where"] for row in patrick.find([pattern]))
        assert his == mine, pattern


# -- Algorithm 1 and Algorithm 2, side by side ---------------------------------------------------

DISTINCT, SIMPLE = Algorithm.DISTINCT_BELIEFS, Algorithm.SIMPLE


@pytest.mark.parametrize(
    ("name", "algorithm", "step", "patrick"),
    [
        pytest.param(
            "paper-fig1",
            DISTINCT,
            "c_patrick_back",
            Holds(
                PATRICK,
                holds=[*next_to("W_BOX", "GREY_BOX")],
                absent=[*next_to("W_BOX", "PINK_TRASHBIN")],
            ),
            id="fig1-c-distinct-beliefs-W_BOX-next-to-GREY_BOX",
        ),
        pytest.param(
            "paper-fig1",
            SIMPLE,
            "c_patrick_back",
            Holds(
                PATRICK,
                holds=[*next_to("W_BOX", "PINK_TRASHBIN")],
                absent=[*next_to("W_BOX", "GREY_BOX")],
            ),
            id="fig1-c-simple-W_BOX-next-to-PINK_TRASHBIN",
        ),
        pytest.param(
            "paper-fig1",
            DISTINCT,
            "d_patrick_looks_behind_grey_box",
            Holds(PATRICK, holds=["W_BOX isLookedAtBy PATRICK"]),
            id="fig1-d-distinct-beliefs-he-looks-at-W_BOX",
        ),
        pytest.param(
            "paper-fig1",
            SIMPLE,
            "d_patrick_looks_behind_grey_box",
            Holds(PATRICK, absent=["W_BOX isLookedAtBy PATRICK"]),
            id="fig1-d-simple-he-looks-at-nothing",
        ),
        pytest.param(
            "paper-fig2",
            DISTINCT,
            "c_patrick_back",
            Holds(
                PATRICK,
                holds=["B_BOX hasKnownLocation false"],
                absent=["B_BOX isOn ?where", "B_BOX isNextTo ?what"],
            ),
            id="fig2-c-distinct-beliefs-B_BOX-unknown",
        ),
        pytest.param(
            "paper-fig2",
            SIMPLE,
            "c_patrick_back",
            Holds(
                PATRICK,
                holds=["B_BOX isOn TABLE", *next_to("B_BOX", "PINK_TRASHBIN")],
                absent=["B_BOX hasKnownLocation false"],
            ),
            id="fig2-c-simple-B_BOX-next-to-PINK_TRASHBIN",
        ),
    ],
)
def test_without_distinct_beliefs_patrick_back_is_assumed_to_know_everything(
    server: KnowledgeClient, name: str, algorithm: Algorithm, step: str, patrick: Holds
) -> None:
    # the robot's own model is the same with either algorithm
    robot = {
        "paper-fig1": Holds(MYSELF, holds=[*next_to("W_BOX", "PINK_TRASHBIN")]),
        "paper-fig2": Holds(MYSELF, holds=[*next_to("B_BOX", "PINK_TRASHBIN")]),
    }[name]
    replay_checking(server, name, {step: [robot, patrick]}, algorithm, every_step=False)
