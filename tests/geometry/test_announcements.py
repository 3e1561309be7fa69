"""Announcements through the whole pipeline (scenario -> worker -> each chain's model ->
queries): the robot tells an agent where the object is, in public or in private, and every
chain's answer is checked after the telling and after the step that follows.

Each answer is derived by hand in the comment above its table (``where``: see
:mod:`tests.geometry.test_nested_stories`). The rule: the listener, the robot and who overheard
(present, within ``hearing_m`` of the robot; nobody when it is private) make the group, and
every chain of the group's agents comes to believe the robot's position; no other chain changes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import pytest

from api.geometry_sink import KnowledgeBaseSink
from geometry.announcements import announce, audience_of
from geometry.exceptions import GeometryError
from geometry.nested_beliefs import chains_of
from geometry.scenario.loader import load_scenario
from geometry.settings import GeometrySettings
from geometry.types import ObjectBelief
from geometry.worker import Worker
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from tests.geometry.test_nested_stories import STORIES, Answers, where


def told_story(
    name: str,
    obj: str,
    tell_after: str,
    listener: str,
    expected: Mapping[str, Answers],
    *,
    depth: int,
    private: bool = False,
    settings: GeometrySettings | None = None,
) -> Worker:
    """Plays the story; after the step ``tell_after`` the robot tells ``listener`` where ``obj``
    is, and the answers are checked (as ``told``); after every later step too (by its name)."""
    scenario = load_scenario(STORIES / f"{name}.yaml")
    settings = replace(settings or GeometrySettings(), belief_depth=depth)
    checked = []
    with KnowledgeBase(CoreSettings(data_dir=None, belief_depth=depth)) as kb:
        worker = Worker(scenario.scene, KnowledgeBaseSink(kb), settings=settings)
        told = False
        for step in scenario.steps:
            for frame in step.frames:
                worker.process(frame)
            if told and step.name in expected:
                checked.append(step.name)
                answers = {model: where(kb, model, obj) for model in expected[step.name]}
                assert answers == expected[step.name], step.name
            if step.name == tell_after:
                worker.tell(listener, obj, private=private)
                told = True
                checked.append("told")
                answers = {model: where(kb, model, obj) for model in expected["told"]}
                assert answers == expected["told"], "told"
    assert checked == list(expected)
    return worker


# Sally-Anne, after Sally returns (she believes the marble is in the basket; Anne, who moved it,
# believes Sally believes basket; Sally believes Anne believes basket). Told in public, Anne
# (1.9 m from the robot) overhears: Sally believes box, Anne believes Sally believes box,
# Sally believes Anne believes box (she knows Anne heard), Sally believes the robot knows.
SALLY_TOLD_IN_PUBLIC: dict[str, Answers] = {
    "told": {
        "myself": "BOX",
        "SALLY": "BOX",
        "ANNE": "BOX",
        "ANNE~SALLY": "BOX",
        "SALLY~ANNE": "BOX",
        "SALLY~ROBOT": "BOX",
        "ANNE~ROBOT": "BOX",
    },
}
# Told in private: Sally believes box and that the robot knows; Anne still believes Sally
# believes basket, and Sally that Anne believes basket (neither knows the other knows).
SALLY_TOLD_IN_PRIVATE: dict[str, Answers] = {
    "told": {
        "myself": "BOX",
        "SALLY": "BOX",
        "ANNE": "BOX",
        "ANNE~SALLY": "BASKET",
        "SALLY~ANNE": "BASKET",
        "SALLY~ROBOT": "BOX",
    },
}


def test_sally_told_in_public_and_everyone_knows_she_knows() -> None:
    told_story("sally-anne", "MARBLE", "sally_returns", "SALLY", SALLY_TOLD_IN_PUBLIC, depth=2)


def test_sally_told_in_private_and_anne_believes_she_does_not_know() -> None:
    told_story(
        "sally-anne",
        "MARBLE",
        "sally_returns",
        "SALLY",
        SALLY_TOLD_IN_PRIVATE,
        depth=2,
        private=True,
    )


# Three agents, after Bruno returns looking away (he, what Alice believes he believes, and what
# he believes Clara believes: table 1; Alice believes Clara saw it go to table 2). Told in
# public, Alice and Clara (2.9 m from the robot) overhear: every chain of the four believes
# table 2, to the third order. Bruno then looks at table 2: nothing changes.
EVERYONE_TABLE_2 = {
    model: "TABLE_2"
    for model in (
        "BRUNO",
        "ALICE~BRUNO",
        "CLARA~BRUNO",
        "BRUNO~CLARA",
        "BRUNO~ALICE",
        "BRUNO~ROBOT",
        "ALICE~CLARA",
        "ALICE~BRUNO~CLARA",
        "CLARA~BRUNO~ALICE",
        "BRUNO~ROBOT~BRUNO",
    )
}
BRUNO_TOLD_IN_PUBLIC = {"told": EVERYONE_TABLE_2, "bruno_looks": EVERYONE_TABLE_2}
# Told in private (or in public, but nobody else within hearing): Bruno believes table 2, and
# that the robot knows (and believes it believes he knows); every chain about Bruno from
# outside, and what he believes the others believe, stay at table 1. Then Bruno looks at table
# 2 in front of them: Alice and Clara believe he knows, and he that they, who can see it there,
# know (the story's last step, as without the telling).
BRUNO_TOLD_ALONE = {
    "told": {
        "BRUNO": "TABLE_2",
        "BRUNO~ROBOT": "TABLE_2",
        "BRUNO~ROBOT~BRUNO": "TABLE_2",
        "ALICE~BRUNO": "TABLE_1",
        "CLARA~BRUNO": "TABLE_1",
        "BRUNO~CLARA": "TABLE_1",
        "BRUNO~ALICE": "TABLE_1",
        "ALICE~CLARA": "TABLE_2",
        "ALICE~BRUNO~CLARA": "TABLE_1",
        "CLARA~BRUNO~ALICE": "TABLE_1",
    },
    "bruno_looks": EVERYONE_TABLE_2,
}


def test_bruno_told_in_public_to_the_third_order() -> None:
    told_story("three-agents", "CUP", "bruno_returns", "BRUNO", BRUNO_TOLD_IN_PUBLIC, depth=3)


def test_bruno_told_in_private_to_the_third_order() -> None:
    told_story(
        "three-agents",
        "CUP",
        "bruno_returns",
        "BRUNO",
        BRUNO_TOLD_ALONE,
        depth=3,
        private=True,
    )


def test_told_in_public_out_of_everyone_elses_hearing_is_private() -> None:
    told_story(
        "three-agents",
        "CUP",
        "bruno_returns",
        "BRUNO",
        BRUNO_TOLD_ALONE,
        depth=3,
        settings=GeometrySettings(hearing_m=2.5),  # Alice and Clara are 2.9 m away
    )


# -- the pure function -----------------------------------------------------------------------


def _van_after(step: str, depth: int = 2) -> Worker:
    scenario = load_scenario(STORIES / "ice-cream-van.yaml")
    with KnowledgeBase(CoreSettings(data_dir=None, belief_depth=depth)) as kb:
        worker = Worker(
            scenario.scene, KnowledgeBaseSink(kb), settings=GeometrySettings(belief_depth=depth)
        )
        for s in scenario.steps:
            for frame in s.frames:
                worker.process(frame)
            if s.name == step:
                return worker
    raise AssertionError(step)


def test_an_absent_listener_holds_the_robots_pose_and_who_overheard_believes_it() -> None:
    # The van has moved to the church; Mary is away; the robot phones her, John beside it.
    worker = _van_after("van_moves")
    assert worker.world is not None
    pose = worker.world.objects["VAN"]
    told = announce(worker.chains, "MARY", "VAN", worker.world, worker.scene, depth=2)
    assert told.audience == {"MARY", "JOHN"}
    at_the_church = ObjectBelief(position_known=True, distinct_position=pose)
    for chain in [("MARY",), ("MARY", "ROBOT"), ("JOHN", "MARY"), ("MARY", "JOHN")]:
        assert told.state.of(chain, worker.scene).objects["VAN"] == at_the_church, chain
    # John, present, shares the robot's position (he follows its next moves)
    john = told.state.of(("JOHN",), worker.scene)
    assert john.objects["VAN"].position_known and john.objects["VAN"].distinct_position is None
    assert ("JOHN", "ROBOT") in told.told
    # pure: the worker's beliefs are as they were (John believes Mary believes park)
    before = worker.chains.of(("JOHN", "MARY"), worker.scene).objects["VAN"]
    assert before.distinct_position != pose

    private = announce(
        worker.chains, "MARY", "VAN", worker.world, worker.scene, depth=2, private=True
    )
    assert private.audience == {"MARY"}
    assert private.told == (("MARY",), ("MARY", "ROBOT"))
    assert private.state.of(("JOHN", "MARY"), worker.scene) == worker.chains.of(
        ("JOHN", "MARY"), worker.scene
    )


def test_the_audience_is_who_is_present_within_hearing() -> None:
    worker = _van_after("van_moves")
    assert worker.world is not None
    near = GeometrySettings(hearing_m=0.5)
    assert audience_of("MARY", worker.world, worker.scene, near, private=False) == {"MARY"}
    assert audience_of("JOHN", worker.world, worker.scene, GeometrySettings(), True) == {"JOHN"}


@pytest.mark.parametrize(
    ("listener", "obj", "message"),
    [
        ("ROBOT", "VAN", "'ROBOT' is the robot"),
        ("NOBODY", "VAN", "'NOBODY'"),
        ("MARY", "PARK", "'PARK' is not a movable object"),
        ("MARY", "NOTHING", "'NOTHING' is not a movable object"),
    ],
)
def test_bad_announcements_are_refused_naming_what(listener: str, obj: str, message: str) -> None:
    worker = _van_after("start")
    assert worker.world is not None
    with pytest.raises(GeometryError, match=message):
        announce(worker.chains, listener, obj, worker.world, worker.scene, depth=2)


def _story_states(name: str, depth: int) -> list[Worker]:
    """A worker after each step of the story (each its own, played afresh)."""
    scenario = load_scenario(STORIES / f"{name}.yaml")
    workers = []
    for n in range(1, len(scenario.steps) + 1):
        with KnowledgeBase(CoreSettings(data_dir=None, belief_depth=depth)) as kb:
            worker = Worker(
                scenario.scene,
                KnowledgeBaseSink(kb),
                settings=GeometrySettings(belief_depth=depth),
            )
            for step in scenario.steps[:n]:
                for frame in step.frames:
                    worker.process(frame)
        workers.append(worker)
    return workers


@pytest.mark.parametrize(("name", "obj"), [("sally-anne", "MARBLE"), ("three-agents", "CUP")])
@pytest.mark.parametrize("private", [False, True])
def test_an_announcement_tells_a_group_and_no_one_else(name: str, obj: str, private: bool) -> None:
    # after every step, to every agent: the chains told are those of the group's agents, each
    # believes the robot's position, its parent chain is told too (or is the robot's), and
    # every other chain's beliefs are as they were
    for worker in _story_states(name, 3):
        world, scene = worker.world, worker.scene
        assert world is not None
        for listener in scene.agents:
            if listener == scene.robot:
                continue
            told = announce(worker.chains, listener, obj, world, scene, depth=3, private=private)
            group = told.audience | {scene.robot}
            assert listener in told.audience and (not private or told.audience == {listener})
            for chain in chains_of_scene(worker):
                after = told.state.of(chain, scene)
                if chain in told.told:
                    assert set(chain) <= group
                    assert chain[:-1] == () or chain[:-1] in told.told
                    belief = after.objects[obj]
                    assert belief.position_known and obj in after.seen
                    assert belief.distinct_position in (None, world.objects[obj])
                    assert (belief.distinct_position is None) == after.present
                else:
                    assert not set(chain) <= group
                    assert after == worker.chains.of(chain, scene), chain


def chains_of_scene(worker: Worker) -> list[tuple[str, ...]]:
    return [chain for chain in chains_of(worker.scene, 3) if chain]
