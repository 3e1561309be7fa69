"""What the facts' computation remembers from frame to frame (statement grids, the scene's static
facts, what each agent looks at), in the memos of whoever owns the frames, answers as computing it
again."""

from __future__ import annotations

import numpy as np
import pytest

from geometry.beliefs import AgentView
from geometry.relations import perspective
from geometry.relations.memos import GRIDS_KEPT, FactMemos, statement_grid
from geometry.relations.perspective import perspective_facts, static_facts
from geometry.settings import GeometrySettings
from geometry.sight.raycast import NumpyRayCaster
from geometry.sight.visibility import Visibility
from geometry.types import AgentSpec, AgentState, BoxShape, Entity, Pose, Scene, Statement, World

CUBE = BoxShape((0.2, 0.2, 0.2))
PATRICK = AgentState(body=Pose((0.0, 0.0, 0.875)), head=Pose((0.1, 0.0, 1.6)))
ROBOT = AgentState(body=Pose((-5.0, 5.0, 0.65)), head=Pose((-5.0, 5.0, 1.2)))


def scene_of(*ids: str) -> Scene:
    return Scene(
        entities={i: Entity(i, "Box", CUBE, movable=True) for i in ids},
        agents={"PATRICK": AgentSpec("PATRICK", "Human"), "ROBOT": AgentSpec("ROBOT", "Robot")},
        robot="ROBOT",
    )


def searched(previous: frozenset[Statement]) -> dict[str, str]:
    """What each agent looked at, as the statements say: ``A looksAt X``."""
    looked: dict[str, str] = {}
    for statement in previous:
        if " looksAt " in statement:
            subject, _, obj = statement.split(" ", 2)
            looked[subject] = obj
    return looked


def facts_of(
    scene: Scene, placements: dict[str, Pose], memos: FactMemos | None = None
) -> frozenset[Statement]:
    agents = {"PATRICK": PATRICK, "ROBOT": ROBOT}
    visibility = Visibility(caster=NumpyRayCaster)
    visibility.prepare(placements, scene, agents)
    world = World(time=0.0, objects=placements, agents=agents)
    view = AgentView("ROBOT", placements, frozenset())
    return perspective_facts(
        view, world, scene, visibility, frozenset(), None, GeometrySettings(), memos=memos
    )


def test_a_statement_grid_holds_every_triple_and_is_the_same_when_asked_again() -> None:
    memos = FactMemos()
    grid = memos.statement_grid(("A", "B"), ("isOn", "isIn"), ("T",))
    assert grid.shape == (1, 2, 2)
    assert grid.tolist() == [[["A isOn T", "B isOn T"], ["A isIn T", "B isIn T"]]]
    assert memos.statement_grid(("A", "B"), ("isOn", "isIn"), ("T",)) is grid
    assert FactMemos().statement_grid(("A", "B"), ("isOn", "isIn"), ("T",)) is not grid
    assert statement_grid(("A", "B"), ("isOn", "isIn"), ("T",)).tolist() == grid.tolist()


def test_a_shared_grid_is_read_only() -> None:
    grid = FactMemos().statement_grid(("A",), ("isOn",), ("T",))
    with pytest.raises(ValueError, match="read-only"):
        grid[0, 0, 0] = "A isIn T"
    assert not grid[:, 0].flags.writeable


def test_the_grids_asked_for_least_recently_are_forgotten_first() -> None:
    memos = FactMemos()
    first = memos.statement_grid(("A",), ("isOn",), ("T0",))
    second = memos.statement_grid(("A",), ("isOn",), ("T1",))
    for k in range(2, GRIDS_KEPT):
        memos.statement_grid(("A",), ("isOn",), (f"T{k}",))
    assert memos.statement_grid(("A",), ("isOn",), ("T0",)) is first  # asked again: kept
    memos.statement_grid(("A",), ("isOn",), ("NEW",))  # one too many: T1 goes
    assert memos.statement_grid(("A",), ("isOn",), ("T0",)) is first
    again = memos.statement_grid(("A",), ("isOn",), ("T1",))
    assert again is not second
    assert np.array_equal(again, second)


def test_static_facts_are_the_scenes_own_when_the_scene_changes() -> None:
    one, other = scene_of("CUP"), scene_of("BOWL")
    memos = FactMemos()
    assert "CUP rdf:type Box" in static_facts(one)
    facts, looks = memos.static_facts(one, static_facts)
    assert facts == static_facts(one)
    assert not looks
    assert memos.static_facts(one, static_facts)[0] is facts
    assert memos.static_facts(other, static_facts)[0] == static_facts(other)
    assert "CUP rdf:type Box" not in memos.static_facts(other, static_facts)[0]


def test_static_facts_that_mention_looks_at_are_told() -> None:
    scene = scene_of("looksAt X")
    assert FactMemos().static_facts(scene, static_facts)[1]


def test_what_an_agent_looked_at_is_remembered_as_the_facts_say() -> None:
    scene = scene_of("FRONT", "SIDE")
    memos = FactMemos()
    placements = {"FRONT": Pose((2.0, 0.0, 1.6)), "SIDE": Pose((2.0, 1.5, 1.6))}
    facts = facts_of(scene, placements, memos)
    assert "PATRICK looksAt FRONT" in facts
    assert memos.looks(facts) == searched(facts) == {"PATRICK": "FRONT"}
    assert perspective._looked_before(facts, memos) == {"PATRICK": "FRONT"}
    assert FactMemos().looks(facts) is None  # the memos of another owner: searched
    assert perspective._looked_before(facts, FactMemos()) == {"PATRICK": "FRONT"}
    assert facts_of(scene, placements) == facts  # a fresh memo per call: the same facts


def test_facts_with_odd_ids_are_searched_for_what_was_looked_at() -> None:
    scene = scene_of("looksAt X", "FRONT")  # a statement about it mentions looksAt
    memos = FactMemos()
    placements = {"FRONT": Pose((2.0, 0.0, 1.6)), "looksAt X": Pose((5.0, 5.0, 0.1))}
    facts = facts_of(scene, placements, memos)
    assert memos.looks(facts) is None
    assert perspective._looked_before(facts, memos) == searched(facts)


def test_a_set_not_returned_is_searched_and_a_freed_one_forgotten() -> None:
    memos = FactMemos()
    given = frozenset({"PATRICK looksAt CUP", "CUP isOn TABLE"})
    assert memos.looks(given) is None
    assert perspective._looked_before(given, memos) == {"PATRICK": "CUP"}
    scene = scene_of("FRONT")
    kept = facts_of(scene, {"FRONT": Pose((2.0, 0.0, 1.6))}, memos)
    facts_of(scene, {"FRONT": Pose((2.0, 0.0, 1.6))}, memos)  # freed at once
    assert list(memos._looks) == [id(kept)]
