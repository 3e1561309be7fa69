"""What the facts' computation remembers from frame to frame (statement grids, the scene's static
facts, what each agent looks at) answers as computing it again."""

from __future__ import annotations

from geometry import perspective
from geometry.beliefs import AgentView
from geometry.perspective import perspective_facts, static_facts
from geometry.raycast import NumpyRayCaster
from geometry.relations import statement_grid
from geometry.settings import GeometrySettings
from geometry.types import AgentSpec, AgentState, BoxShape, Entity, Pose, Scene, Statement, World
from geometry.visibility import Visibility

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


def facts_of(scene: Scene, placements: dict[str, Pose]) -> frozenset[Statement]:
    agents = {"PATRICK": PATRICK, "ROBOT": ROBOT}
    visibility = Visibility(caster=NumpyRayCaster)
    visibility.prepare(placements, scene, agents)
    world = World(time=0.0, objects=placements, agents=agents)
    view = AgentView("ROBOT", placements, frozenset())
    return perspective_facts(view, world, scene, visibility, frozenset(), None, GeometrySettings())


def test_a_statement_grid_holds_every_triple_and_is_the_same_when_asked_again() -> None:
    grid = statement_grid(("A", "B"), ("isOn", "isIn"), ("T",))
    assert grid.shape == (1, 2, 2)
    assert grid.tolist() == [[["A isOn T", "B isOn T"], ["A isIn T", "B isIn T"]]]
    assert statement_grid(("A", "B"), ("isOn", "isIn"), ("T",)) is grid


def test_static_facts_are_the_scenes_own_when_the_scene_changes() -> None:
    one, other = scene_of("CUP"), scene_of("BOWL")
    assert "CUP rdf:type Box" in static_facts(one)
    assert static_facts(one) is static_facts(one)
    assert "BOWL rdf:type Box" in static_facts(other)
    assert "CUP rdf:type Box" not in static_facts(other)


def test_what_an_agent_looked_at_is_remembered_as_the_facts_say() -> None:
    scene = scene_of("FRONT", "SIDE")
    facts = facts_of(scene, {"FRONT": Pose((2.0, 0.0, 1.6)), "SIDE": Pose((2.0, 1.5, 1.6))})
    assert "PATRICK looksAt FRONT" in facts
    assert id(facts) in perspective._looks
    assert perspective._looked_before(facts) == searched(facts) == {"PATRICK": "FRONT"}


def test_facts_with_odd_ids_are_searched_for_what_was_looked_at() -> None:
    scene = scene_of("looksAt X", "FRONT")  # a statement about it mentions looksAt
    facts = facts_of(scene, {"FRONT": Pose((2.0, 0.0, 1.6)), "looksAt X": Pose((5.0, 5.0, 0.1))})
    assert id(facts) not in perspective._looks
    assert perspective._looked_before(facts) == searched(facts)


def test_a_set_not_returned_is_searched_and_a_freed_one_forgotten() -> None:
    given = frozenset({"PATRICK looksAt CUP", "CUP isOn TABLE"})
    assert perspective._looked_before(given) == {"PATRICK": "CUP"}
    scene = scene_of("FRONT")
    key = id(facts_of(scene, {"FRONT": Pose((2.0, 0.0, 1.6))}))  # freed at once
    assert key not in perspective._looks
