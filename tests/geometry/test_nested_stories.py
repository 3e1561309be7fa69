"""The classic false-belief stories, played through the whole pipeline (scenario -> worker ->
each chain's model in a knowledge base -> queries), every question asked after every step.

Each answer is derived by hand in the table above its story: where the robot's model, an
agent's, or a chain's (``ANNE~SALLY``: what Anne believes Sally believes) puts the object
(``isIn`` or ``isOn``), ``unknown`` (``hasKnownLocation false``: known not to be known) or
``None`` (no placement at all). Scenes: ``tests/geometry/stories``; in them a marble inside an
open container is hidden to everyone (nobody's eyes are high or near enough to see over the rim
to its bottom: ``test_container_stories`` has one who does), and an agent present notices every
move (the paper's assumption, at every depth: two agents present together each notice the other
notice).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path

import pytest

from api.geometry_sink import KnowledgeBaseSink
from geometry.scenario.loader import Scenario, load_scenario
from geometry.settings import GeometrySettings
from geometry.worker import Worker
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.settings import CoreSettings

STORIES = Path(__file__).parent / "stories"

Answers = Mapping[str, str | None]


def where(kb: KnowledgeBase, model: str, obj: str) -> str | None:
    """Where ``model`` puts ``obj``: the container it is in, else what it is on; ``unknown``
    when the model knows it does not know; ``None`` when it says nothing (or is not made)."""
    if not kb.has_model(model):
        return None
    if kb.check([f"{obj} hasKnownLocation false"], model=model):
        return "unknown"
    for predicate in ("isIn", "isOn"):
        rows = kb.find([f"{obj} {predicate} ?x"], model=model)
        if rows:
            assert len(rows) == 1, (model, rows)
            return short_name(rows[0]["x"])
    return None


def play(name: str, depth: int) -> Iterator[tuple[str, KnowledgeBase]]:
    """The story's steps, each played into a fresh in-memory knowledge base's models."""
    scenario: Scenario = load_scenario(STORIES / f"{name}.yaml")
    with KnowledgeBase(CoreSettings(data_dir=None, belief_depth=depth)) as kb:
        worker = Worker(
            scenario.scene, KnowledgeBaseSink(kb), settings=GeometrySettings(belief_depth=depth)
        )
        for step in scenario.steps:
            for frame in step.frames:
                worker.process(frame)
            yield step.name, kb


def check_story(name: str, obj: str, expected: Mapping[str, Answers], depth: int) -> None:
    steps = []
    for step, kb in play(name, depth):
        steps.append(step)
        answers = {model: where(kb, model, obj) for model in expected[step]}
        assert answers == expected[step], step
    assert steps == list(expected)


# Sally-Anne. Present at the start, everyone sees the marble on the table. Sally puts it in the
# basket (everyone present notices). Sally leaves: her beliefs, and what Anne believes she
# believes, are saved as they are (basket). Anne moves it to the box: the robot and Anne know,
# Sally is away. Sally returns: she can see neither inside the box nor inside the basket, so
# she keeps her false belief; Anne, who saw her leave, believes she still thinks basket; Sally
# believes Anne believes basket too (she left before the move), and the robot the same.
SALLY_ANNE: dict[str, Answers] = {
    "start": {
        "myself": "TABLE",
        "SALLY": "TABLE",
        "ANNE": "TABLE",
        "ANNE~SALLY": "TABLE",
        "SALLY~ANNE": "TABLE",
        "SALLY~ROBOT": "TABLE",
    },
    "sally_puts": {
        "myself": "BASKET",
        "SALLY": "BASKET",
        "ANNE": "BASKET",
        "ANNE~SALLY": "BASKET",
        "SALLY~ANNE": "BASKET",
        "SALLY~ROBOT": "BASKET",
    },
    "sally_leaves": {
        "myself": "BASKET",
        "SALLY": "BASKET",
        "ANNE": "BASKET",
        "ANNE~SALLY": "BASKET",
        "SALLY~ANNE": "BASKET",
        "SALLY~ROBOT": "BASKET",
    },
    "anne_moves": {
        "myself": "BOX",
        "SALLY": "BASKET",
        "ANNE": "BOX",
        "ANNE~SALLY": "BASKET",
        "SALLY~ANNE": "BASKET",
        "SALLY~ROBOT": "BASKET",
    },
    "sally_returns": {
        "myself": "BOX",  # where it is
        "SALLY": "BASKET",  # where Sally will look for it
        "ANNE": "BOX",
        "ANNE~SALLY": "BASKET",  # where Anne thinks Sally will look
        "SALLY~ANNE": "BASKET",  # where Sally thinks Anne thinks it is
        "SALLY~ROBOT": "BASKET",
    },
}


@pytest.mark.parametrize("depth", [2, 3])
def test_sally_anne(depth: int) -> None:
    check_story("sally-anne", "MARBLE", SALLY_ANNE, depth)


def test_sally_anne_at_depth_one_makes_no_chain_models() -> None:
    first_order = {
        step: {m: a for m, a in answers.items() if "~" not in m}
        for step, answers in SALLY_ANNE.items()
    }
    check_story("sally-anne", "MARBLE", first_order, 1)
    *_, (_, kb) = play("sally-anne", 1)
    assert sorted(kb.models()) == ["ANNE", "SALLY", "myself"]


# The ice-cream van. Everyone sees the van in the park. Mary leaves: she, and John's belief
# about her, stay at the park. The van moves to the church: John and the robot see it go; Mary
# is away, so what she believes John believes stays at the park. John leaves (believing church;
# and that Mary, who left before, believes park). Mary returns and sees the van at the church;
# John is not there, so she still believes he believes it is in the park: he will go to the
# park. The robot is there with her: she believes the robot saw it at the church.
ICE_CREAM_VAN: dict[str, Answers] = {
    "start": {
        "myself": "PARK",
        "MARY": "PARK",
        "JOHN": "PARK",
        "MARY~JOHN": "PARK",
        "JOHN~MARY": "PARK",
        "MARY~ROBOT": "PARK",
        "JOHN~ROBOT": "PARK",
    },
    "mary_leaves": {
        "myself": "PARK",
        "MARY": "PARK",
        "JOHN": "PARK",
        "MARY~JOHN": "PARK",
        "JOHN~MARY": "PARK",
        "MARY~ROBOT": "PARK",
        "JOHN~ROBOT": "PARK",
    },
    "van_moves": {
        "myself": "CHURCH",
        "MARY": "PARK",
        "JOHN": "CHURCH",
        "MARY~JOHN": "PARK",
        "JOHN~MARY": "PARK",
        "MARY~ROBOT": "PARK",
        "JOHN~ROBOT": "CHURCH",
    },
    "john_leaves": {
        "myself": "CHURCH",
        "MARY": "PARK",
        "JOHN": "CHURCH",
        "MARY~JOHN": "PARK",
        "JOHN~MARY": "PARK",
        "MARY~ROBOT": "PARK",
        "JOHN~ROBOT": "CHURCH",
    },
    "mary_returns": {
        "myself": "CHURCH",
        "MARY": "CHURCH",
        "JOHN": "CHURCH",
        "MARY~JOHN": "PARK",  # where Mary thinks John will go
        "JOHN~MARY": "PARK",  # where John thinks Mary will go
        "MARY~ROBOT": "CHURCH",
        "JOHN~ROBOT": "CHURCH",
    },
}


def test_the_ice_cream_van() -> None:
    check_story("ice-cream-van", "VAN", ICE_CREAM_VAN, 2)


# Three agents. Everyone sees the cup on table 1. Bruno leaves: every chain with Bruno in it is
# saved at table 1. The cup moves to table 2: Alice and Clara see it, and each sees the other
# there. Bruno returns looking away: he sees neither table, so he, what Alice believes he
# believes, and what Alice believes he believes Clara believes stay at table 1 (Clara, in
# Alice's belief about Bruno's world, can see the cup where Bruno believes it: she comes to
# share his belief). Bruno turns to table 2 and sees the cup: now Alice believes he knows, and
# that he believes Clara, who can see it there, knows too. Fourth order (ALICE~BRUNO~CLARA~
# ALICE): saved at table 1 while Bruno is away, then as its parent.
THREE: dict[str, Answers] = {
    "start": {
        "myself": "TABLE_1",
        "BRUNO": "TABLE_1",
        "ALICE~CLARA": "TABLE_1",
        "ALICE~BRUNO": "TABLE_1",
        "BRUNO~CLARA": "TABLE_1",
        "ALICE~BRUNO~CLARA": "TABLE_1",
    },
    "bruno_leaves": {
        "myself": "TABLE_1",
        "BRUNO": "TABLE_1",
        "ALICE~CLARA": "TABLE_1",
        "ALICE~BRUNO": "TABLE_1",
        "BRUNO~CLARA": "TABLE_1",
        "ALICE~BRUNO~CLARA": "TABLE_1",
    },
    "cup_moves": {
        "myself": "TABLE_2",
        "BRUNO": "TABLE_1",
        "ALICE~CLARA": "TABLE_2",
        "ALICE~BRUNO": "TABLE_1",
        "BRUNO~CLARA": "TABLE_1",
        "ALICE~BRUNO~CLARA": "TABLE_1",
    },
    "bruno_returns": {
        "myself": "TABLE_2",
        "BRUNO": "TABLE_1",
        "ALICE~CLARA": "TABLE_2",  # Alice saw Clara see it move
        "ALICE~BRUNO": "TABLE_1",
        "BRUNO~CLARA": "TABLE_1",
        "ALICE~BRUNO~CLARA": "TABLE_1",  # but believes Bruno believes Clara does not know
    },
    "bruno_looks": {
        "myself": "TABLE_2",
        "BRUNO": "TABLE_2",
        "ALICE~CLARA": "TABLE_2",
        "ALICE~BRUNO": "TABLE_2",
        "BRUNO~CLARA": "TABLE_2",
        "ALICE~BRUNO~CLARA": "TABLE_2",
    },
}

FOURTH = "ALICE~BRUNO~CLARA~ALICE"
FOURTH_ORDER = {
    "start": "TABLE_1",
    "bruno_leaves": "TABLE_1",
    "cup_moves": "TABLE_1",
    "bruno_returns": "TABLE_1",
    "bruno_looks": "TABLE_2",
}


def test_a_third_order_belief_among_three_agents() -> None:
    check_story("three-agents", "CUP", THREE, 3)


def test_a_fourth_order_belief_among_three_agents() -> None:
    expected = {step: {**answers, FOURTH: FOURTH_ORDER[step]} for step, answers in THREE.items()}
    check_story("three-agents", "CUP", expected, 4)
