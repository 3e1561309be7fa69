"""Open and closed containers, through the whole pipeline (scenario -> worker -> each chain's
model in a knowledge base -> queries), every question asked after every step.

The story (``tests/geometry/stories/open-bin.yaml``): a 0.4 m bin, open, with the white box on
its bottom; Patrick, 0.8 m from it, sees over its rim; Bob, 4 m away, and the robot, its eyes
1.2 m high, 1.6 m away, do not (their lines of sight meet its near wall). Every answer is
derived by hand in the table above it, as in :mod:`tests.geometry.test_nested_stories`.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from geometry.scenario.loader import load_scenario
from geometry.sinks import MemorySink
from geometry.types import ContainerState
from geometry.worker import Worker
from oro_server.namespaces import short_name
from tests.geometry.test_nested_stories import Answers, check_story, play

STORIES = Path(__file__).parent / "stories"

# start: Patrick sees the box in the open bin; Bob and the robot see only the bin's walls, so
#   Bob (like every chain whose last agent cannot see it) knows he does not know where it is.
#   The robot knows from perception. What Patrick believes Bob believes: Bob cannot see it, in
#   Patrick's world either; what Bob believes Patrick believes: Bob places it nowhere, so
#   nobody can see it there in his world.
# patrick_closes_bin: nothing moved: every belief is kept (Patrick still believes it is in the
#   bin, where he last saw it).
# bob_comes_closer: 0.8 m from the closed bin, Bob sees its lid, not what is in it.
# patrick_leaves: Patrick's beliefs, and those of every chain with him in it, are saved.
# bob_opens_bin: Bob, 0.8 m from it, sees over the rim: he knows.
# bob_moves_box: Bob opens the chest, puts the box in it, closes both; present, he notices the
#   move (the paper's assumption). Patrick, away, still believes the bin.
# patrick_returns: both are closed: he sees neither where the box is nor where he believes it
#   is, so he keeps his false belief.
# patrick_opens_bin: he sees the bin's bottom, where he believes the box is: it is not there,
#   he knows he does not know.
# patrick_opens_chest: 1.7 m from the open chest, he looks at it, at too grazing an angle to see
#   its bottom: he still does not know.
# patrick_goes_to_chest: 0.6 m from it, he sees the box in it. In Bob's world Patrick, who can
#   see into the chest, knows; in Patrick's, Bob (1.7 m from it) does not.
U = "unknown"
OPEN_BIN: dict[str, Answers] = {
    "start": {
        "myself": "BIN",
        "PATRICK": "BIN",
        "BOB": U,
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "patrick_closes_bin": {
        "myself": "BIN",
        "PATRICK": "BIN",
        "BOB": U,
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "bob_comes_closer": {
        "myself": "BIN",
        "PATRICK": "BIN",
        "BOB": U,
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "patrick_leaves": {
        "myself": "BIN",
        "PATRICK": "BIN",
        "BOB": U,
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "bob_opens_bin": {
        "myself": "BIN",
        "PATRICK": "BIN",
        "BOB": "BIN",
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "bob_moves_box": {
        "myself": "CHEST",
        "PATRICK": "BIN",
        "BOB": "CHEST",
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "patrick_returns": {
        "myself": "CHEST",
        "PATRICK": "BIN",  # a false belief: the box moved while the bin was closed
        "BOB": "CHEST",
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "patrick_opens_bin": {
        "myself": "CHEST",
        "PATRICK": U,
        "BOB": "CHEST",
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "patrick_opens_chest": {
        "myself": "CHEST",
        "PATRICK": U,
        "BOB": "CHEST",
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": U,
        "BOB~ROBOT": U,
    },
    "patrick_goes_to_chest": {
        "myself": "CHEST",
        "PATRICK": "CHEST",
        "BOB": "CHEST",
        "PATRICK~BOB": U,
        "PATRICK~ROBOT": U,
        "BOB~PATRICK": "CHEST",
        "BOB~ROBOT": U,
    },
}


def test_an_open_bin_shows_what_is_in_it_and_a_closed_one_hides_it() -> None:
    check_story("open-bin", "W_BOX", OPEN_BIN, 2)


def test_the_first_order_models_are_the_same_at_depth_one() -> None:
    first_order = {
        step: {m: a for m, a in answers.items() if "~" not in m}
        for step, answers in OPEN_BIN.items()
    }
    check_story("open-bin", "W_BOX", first_order, 1)


# who sees the box (``W_BOX isVisibleBy ...`` in the robot's model) after each step
SEEN_BY = {
    "start": {"PATRICK"},
    "patrick_closes_bin": set(),
    "bob_comes_closer": set(),
    "patrick_leaves": set(),
    "bob_opens_bin": {"BOB"},
    "bob_moves_box": set(),
    "patrick_returns": set(),
    "patrick_opens_bin": set(),
    "patrick_opens_chest": set(),
    "patrick_goes_to_chest": {"PATRICK"},
}


def test_who_sees_into_the_containers() -> None:
    seen: dict[str, set[str]] = {}
    for step, kb in play("open-bin", 1):
        rows = kb.find(["W_BOX isVisibleBy ?a"], model="myself")
        seen[step] = {short_name(row["a"]) for row in rows}
    assert seen == SEEN_BY


@pytest.mark.parametrize("state", [ContainerState.OPEN, ContainerState.CLOSED])
def test_a_container_declared_in_a_state_starts_in_it(state: ContainerState) -> None:
    """The bin declared closed from the start: nobody ever sees the box in it, Patrick included;
    declared open, Patrick sees it at once."""
    scenario = load_scenario(STORIES / "open-bin.yaml")
    entities = dict(scenario.scene.entities)
    bin_ = entities["BIN"]
    entities["BIN"] = type(bin_)(bin_.id, bin_.cls, bin_.shape, bin_.movable, state, bin_.facts)
    scene = type(scenario.scene)(entities, scenario.scene.agents, scenario.scene.robot)
    sink = MemorySink()
    worker = Worker(scene, sink)
    worker.process(scenario.steps[0].frames[0])
    patrick = worker.facts["PATRICK"]
    known = ("W_BOX", "isIn", "BIN") in {tuple(f) for f in patrick}
    assert known is (state is ContainerState.OPEN)
