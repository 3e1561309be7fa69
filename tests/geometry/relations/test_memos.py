"""What the facts' computation remembers from frame to frame (fact grids, the scene's static
facts), in the memos of whoever owns the frames, keyed by values; and what each agent looks at,
carried from one frame's facts to the next: each answers as computing it again."""

from __future__ import annotations

import numpy as np
import pytest

from contracts.facts import ModelFact, Predicate, SceneStatement, fact_text
from geometry.beliefs import AgentView
from geometry.relations.memos import GRIDS_KEPT, FactMemos, fact_grid
from geometry.relations.perspective import (
    FrameContext,
    ViewFacts,
    looks_in,
    perspective_facts,
    static_facts,
)
from geometry.settings import GeometrySettings
from geometry.sight.raycast import NumpyRayCaster
from geometry.sight.visibility import Visibility
from geometry.types import AgentSpec, AgentState, BoxShape, Entity, Pose, Scene, World
from tests.geometry.texts import texts

CUBE = BoxShape((0.2, 0.2, 0.2))
PATRICK = AgentState(body=Pose((0.0, 0.0, 0.875)), head=Pose((0.1, 0.0, 1.6)))
ROBOT = AgentState(body=Pose((-5.0, 5.0, 0.65)), head=Pose((-5.0, 5.0, 1.2)))
ON, IN = Predicate.IS_ON, Predicate.IS_IN


def scene_of(*ids: str) -> Scene:
    return Scene(
        entities={i: Entity(i, "Box", CUBE, movable=True) for i in ids},
        agents={"PATRICK": AgentSpec("PATRICK", "Human"), "ROBOT": AgentSpec("ROBOT", "Robot")},
        robot="ROBOT",
    )


def context(scene: Scene, placements: dict[str, Pose]) -> FrameContext:
    agents = {"PATRICK": PATRICK, "ROBOT": ROBOT}
    visibility = Visibility(caster=NumpyRayCaster)
    visibility.prepare(placements, scene, agents)
    world = World(time=0.0, objects=placements, agents=agents)
    return FrameContext.fresh(scene, world, visibility, GeometrySettings())


def facts_of(
    frame: FrameContext, previous: ViewFacts | None = None, *, carry_looks: bool = True
) -> ViewFacts:
    view = AgentView("ROBOT", frame.world.objects, frozenset())
    if previous is None:
        return perspective_facts(view, frame)
    looked = previous.looks if carry_looks else None
    return perspective_facts(view, frame, previous.facts, looked)


def test_a_fact_grid_holds_every_triple_and_is_the_same_when_asked_again() -> None:
    memos = FactMemos()
    grid = memos.fact_grid(("A", "B"), (ON, IN), ("T",))
    assert grid.shape == (1, 2, 2)
    assert [[[fact_text(f) for f in row] for row in plane] for plane in grid.tolist()] == [
        [["A isOn T", "B isOn T"], ["A isIn T", "B isIn T"]]
    ]
    assert memos.fact_grid(("A", "B"), (ON, IN), ("T",)) is grid
    assert memos.fact_grid(tuple(["A", "B"]), (ON, IN), ("T",)) is grid  # by value
    assert FactMemos().fact_grid(("A", "B"), (ON, IN), ("T",)) is not grid
    assert fact_grid(("A", "B"), (ON, IN), ("T",)).tolist() == grid.tolist()


def test_a_shared_grid_is_read_only() -> None:
    grid = FactMemos().fact_grid(("A",), (ON,), ("T",))
    with pytest.raises(ValueError, match="read-only"):
        grid[0, 0, 0] = ("A", IN, "T")
    assert not grid[:, 0].flags.writeable


def test_the_grids_asked_for_least_recently_are_forgotten_first() -> None:
    memos = FactMemos()
    first = memos.fact_grid(("A",), (ON,), ("T0",))
    second = memos.fact_grid(("A",), (ON,), ("T1",))
    for k in range(2, GRIDS_KEPT):
        memos.fact_grid(("A",), (ON,), (f"T{k}",))
    assert memos.fact_grid(("A",), (ON,), ("T0",)) is first  # asked again: kept
    memos.fact_grid(("A",), (ON,), ("NEW",))  # one too many: T1 goes
    assert memos.fact_grid(("A",), (ON,), ("T0",)) is first
    again = memos.fact_grid(("A",), (ON,), ("T1",))
    assert again is not second
    assert np.array_equal(again, second)


def test_cleared_memos_compute_again() -> None:
    memos = FactMemos()
    grid = memos.fact_grid(("A",), (ON,), ("T",))
    memos.clear()
    assert memos.fact_grid(("A",), (ON,), ("T",)) is not grid


def test_static_facts_are_the_scenes_statements_and_change_with_the_scene() -> None:
    one, other = scene_of("CUP"), scene_of("BOWL")
    memos = FactMemos()
    assert SceneStatement("CUP rdf:type Box") in static_facts(one)
    facts = memos.static_facts(one, static_facts)
    assert facts == static_facts(one)
    assert memos.static_facts(scene_of("CUP"), static_facts) is facts  # an equal scene
    assert memos.static_facts(other, static_facts) == static_facts(other)
    assert "CUP rdf:type Box" not in texts(memos.static_facts(other, static_facts))


def test_a_scenes_own_statements_are_passed_on_as_written() -> None:
    cup = Entity("CUP", "Cup", CUBE, movable=True, facts=('CUP hasColor "light grey"',))
    scene = Scene({"CUP": cup}, {"ROBOT": AgentSpec("ROBOT", "Robot")}, "ROBOT")
    assert texts(static_facts(scene)) == {
        'CUP hasColor "light grey"',
        "CUP rdf:type Cup",
        "CUP rdf:type MovableObject",
        "ROBOT rdf:type Robot",
    }


def test_what_an_agent_looks_at_comes_with_the_facts_and_is_what_they_say() -> None:
    scene = scene_of("FRONT", "SIDE")
    placements = {"FRONT": Pose((2.0, 0.0, 1.6)), "SIDE": Pose((2.0, 1.5, 1.6))}
    frame = context(scene, placements)
    first = facts_of(frame)
    assert "PATRICK looksAt FRONT" in texts(first.facts)
    assert first.looks == looks_in(first.facts) == {"PATRICK": "FRONT"}
    # the next frame: the looks carried, or read from the facts, give the same facts
    carried = facts_of(frame, first)
    assert carried == facts_of(frame, first, carry_looks=False)
    # a fresh context: the same facts, computed from nothing
    assert facts_of(context(scene, placements)) == first


def test_a_scene_statement_with_looks_at_in_it_is_no_look() -> None:
    given: frozenset[ModelFact] = frozenset(
        {
            SceneStatement("ROBOT looksAt CUP"),
            ("PATRICK", Predicate.LOOKS_AT, "CUP"),
            ("CUP", ON, "TABLE"),
        }
    )
    assert looks_in(given) == {"PATRICK": "CUP"}
