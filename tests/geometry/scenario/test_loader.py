"""Scenario files: the format's every part, every error (file, line, field), the paper's three
situations, and the sight lines those rely on, checked with plain segment-box geometry."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import pytest
import trimesh
from pyoxigraph import Literal

import geometry.scenario.loader as scenario_module
from geometry.exceptions import GeometryError, InvalidScenario
from geometry.scenario.loader import (
    SCENARIOS_DIR,
    Scenario,
    load_scenario,
    paper_scenario,
    shipped_scenario,
)
from geometry.scene.frames import apply_frame
from geometry.settings import GeometrySettings
from geometry.transforms import (
    angle_between,
    gaze_direction,
    norm,
    rotation_matrix,
    sub,
    to_world,
    yaw_of,
)
from geometry.types import (
    IDENTITY,
    AgentSpec,
    BoxShape,
    ContainerState,
    MeshShape,
    Pose,
    Scene,
    Shape,
    Vec3,
    World,
)
from oro_server.grammar import parse_statement

SETTINGS = GeometrySettings()

BASE = """\
entities:
  - id: TABLE
    class: Table
    shape: {box: [1.6, 0.8, 0.75]}
    pose: {position: [0, 0, 0.375]}
  - id: W_BOX
    class: Box
    shape: {box: [0.12, 0.12, 0.12]}
    pose: {on: TABLE, at: [0.1, 0.0]}
    movable: true
agents:
  - id: ROBOT
    class: Robot
    body: {position: [0, 1.2, 0.65], yaw_deg: -90}
  - id: PATRICK
    class: Human
    body: {position: [0, -0.9, 0.875], yaw_deg: 90}
steps:
  - name: start
"""


def write(tmp_path: Path, text: str, name: str = "story.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def with_steps(steps: str) -> str:
    return BASE + textwrap.indent(textwrap.dedent(steps), "  ")


def load_text(tmp_path: Path, text: str) -> Scenario:
    return load_scenario(write(tmp_path, text))


def approx(values: Iterable[float], tol: float = 1e-9) -> list[object]:
    return [pytest.approx(v, abs=tol) for v in values]


# -- the paper's three files --------------------------------------------------------------------

PAPER = ("paper-fig1", "paper-fig2", "paper-fig5")


@pytest.mark.parametrize("name", PAPER)
def test_the_paper_files_load(name: str) -> None:
    scenario = paper_scenario(name)
    assert scenario.name == name
    assert scenario.path == SCENARIOS_DIR / f"{name}.yaml"
    scene = scenario.scene
    assert scene.robot == "ROBOT"
    assert set(scene.agents) == {"ROBOT", "PATRICK", "BOB"}
    assert scene.agents["ROBOT"].cls == "Robot"
    assert scene.agents["PATRICK"].cls == scene.agents["BOB"].cls == "Human"
    assert set(scene.entities) == {"TABLE", "GREY_BOX", "PINK_TRASHBIN", "W_BOX", "B_BOX"}
    classes = {i: e.cls for i, e in scene.entities.items()}
    assert classes == {
        "TABLE": "Table",
        "GREY_BOX": "Box",
        "PINK_TRASHBIN": "Trashbin",
        "W_BOX": "Box",
        "B_BOX": "Box",
    }
    movable = {i for i, e in scene.entities.items() if e.movable}
    assert movable == {"W_BOX", "B_BOX"}
    assert 'W_BOX hasColor "white"' in scene.entities["W_BOX"].facts
    assert 'B_BOX hasColor "black"' in scene.entities["B_BOX"].facts
    assert scene.entities["PINK_TRASHBIN"].container is ContainerState.OPEN
    sizes = {i: e.shape.size for i, e in scene.entities.items() if isinstance(e.shape, BoxShape)}
    assert sizes["TABLE"] == (1.6, 0.8, 0.75)
    assert sizes["GREY_BOX"] == (0.5, 0.5, 0.5)
    assert sizes["PINK_TRASHBIN"] == (0.3, 0.3, 0.45)
    assert sizes["W_BOX"] == sizes["B_BOX"] == (0.12, 0.12, 0.12)
    # eyes at 1.6 m for the humans, 1.2 m for the robot
    start = scenario.steps[0].frames[0]
    assert start.time == 0.0
    assert {a: s.head.position[2] for a, s in start.agents.items()} == {
        "ROBOT": 1.2,
        "PATRICK": 1.6,
        "BOB": 1.6,
    }
    # everything rests on the table's top
    for ident in ("GREY_BOX", "PINK_TRASHBIN", "W_BOX", "B_BOX"):
        bottom = start.objects[ident].position[2] - sizes[ident][2] / 2
        assert bottom == pytest.approx(0.75)
    # every frame is one the worker accepts, in order
    world: World | None = None
    for frame in scenario.frames():
        world = apply_frame(world, frame, scene, SETTINGS)


def test_the_paper_stories() -> None:
    fig1 = paper_scenario("paper-fig1")
    assert [s.name for s in fig1.steps] == [
        "a_all_present",
        "b_patrick_away",
        "c_patrick_back",
        "d_patrick_looks_behind_grey_box",
    ]
    presence = {s.name: fig1.worlds[s.name].agents["PATRICK"].present for s in fig1.steps}
    assert presence == {
        "a_all_present": True,
        "b_patrick_away": False,
        "c_patrick_back": True,
        "d_patrick_looks_behind_grey_box": True,
    }
    w_a = fig1.worlds["a_all_present"].objects["W_BOX"].position
    w_b = fig1.worlds["b_patrick_away"].objects["W_BOX"].position
    assert w_a != w_b
    assert fig1.worlds["c_patrick_back"].objects["W_BOX"].position == w_b
    fig2 = paper_scenario("paper-fig2")
    assert [s.name for s in fig2.steps] == ["a_all_present", "b_patrick_away", "c_patrick_back"]
    assert (
        fig2.worlds["a_all_present"].objects["W_BOX"]
        == fig2.worlds["c_patrick_back"].objects["W_BOX"]
    )
    fig5 = paper_scenario("paper-fig5")
    assert [s.name for s in fig5.steps] == [
        "a_all_present",
        "b_patrick_away",
        "c_patrick_back",
        "d_patrick_sees_w_box",
    ]
    # the white box moved away from the trashbin while Patrick was away
    w_a = fig5.worlds["a_all_present"].objects["W_BOX"].position
    assert fig5.worlds["b_patrick_away"].objects["W_BOX"].position != w_a


def test_the_documented_example_loads(tmp_path: Path) -> None:
    doc = scenario_module.__doc__
    assert doc is not None
    start = doc.index("A complete small example::") + len("A complete small example::")
    example = textwrap.dedent(doc[start : doc.index("The parts:")])
    scenario = load_text(tmp_path, example)
    assert scenario.name == "lost-box"
    assert [s.name for s in scenario.steps] == [
        "start",
        "patrick_away",
        "back",
        "raw",
        "gone",
        "lid",
        "raw_lid",
    ]
    assert "W_BOX" not in scenario.worlds["gone"].objects
    assert scenario.worlds["lid"].containers == {"BIN": ContainerState.CLOSED}
    assert scenario.worlds["raw_lid"].containers == {"BIN": ContainerState.OPEN}
    assert set(scenario.scene.areas) == {"KITCHEN"}


# -- the scene ----------------------------------------------------------------------------------


def test_scene_parts(tmp_path: Path) -> None:
    text = """\
    entities:
      - id: TABLE
        class: Table
        shape: {box: [2, 1, 0.7]}
        pose: [0, 0, 0.35]
      - id: TURNED
        class: Shelf
        shape: {box: [0.4, 0.2, 0.1]}
        pose: {on: TABLE, yaw_deg: 90}
      - id: ON_TURNED
        class: Box
        shape: {box: [0.1, 0.2, 0.3]}
        pose:
          on: TURNED
          at: [0.0, 0.1]
          orientation: [0.7071067811865476, 0, 0, 0.7071067811865476]
        movable: true
        container: closed
        facts: {hasColor: 'say "hi"', hasWeight: 0.5, hasCount: 3, isFragile: true, hasTag: [a, b]}
      - id: UNSEEN
        class: Box
        shape: {box: [0.1, 0.1, 0.1]}
        movable: true
    agents:
      - id: R2
        class: Robot
        shape: {box: [0.6, 0.6, 1.2]}
        fov_deg: 70
        range_m: 5
        reach_m: 0.9
        body: {position: [0, 2, 0.6]}
      - id: ANNE
        class: Human
        eye_height: 1.5
        body: {position: [1, -1, 0.85], yaw_deg: 180}
        present: false
      - id: LATER
        class: Human
    areas:
      - {id: ROOM, min: [-3, -3, 0], max: [3, 3, 2.5]}
    steps:
      - name: start
    """
    scenario = load_text(tmp_path, textwrap.dedent(text))
    scene = scenario.scene
    assert scene.robot == "R2"
    start = scenario.steps[0].frames[0]
    # a support turned a quarter: its top is still 0.1 above its bottom
    assert start.objects["TURNED"].position == tuple(approx((0.0, 0.0, 0.75)))
    # an object turned a quarter about x: its 0.2 side is now vertical
    assert start.objects["ON_TURNED"].position == tuple(approx((0.0, 0.1, 0.9)))
    assert "UNSEEN" not in start.objects
    entity = scene.entities["ON_TURNED"]
    assert entity.container is ContainerState.CLOSED
    assert entity.facts == (
        'ON_TURNED hasColor "say \\"hi\\""',
        "ON_TURNED hasWeight 0.5",
        "ON_TURNED hasCount 3",
        "ON_TURNED isFragile true",
        'ON_TURNED hasTag "a"',
        'ON_TURNED hasTag "b"',
    )
    assert scene.entities["TABLE"].movable is False
    assert scene.agents["R2"] == AgentSpec(
        "R2", "Robot", BoxShape((0.6, 0.6, 1.2)), fov_deg=70.0, range_m=5.0, reach_m=0.9
    )
    assert scene.agents["ANNE"].shape == AgentSpec("X", "Human").shape
    # no head given: above the body at eye height, looking where the body faces
    robot = start.agents["R2"]
    assert robot.head == Pose((0.0, 2.0, 1.2), IDENTITY)
    anne = start.agents["ANNE"]
    assert anne.present is False
    assert anne.head.position == (1.0, -1.0, 1.5)
    assert math.degrees(yaw_of(anne.head.orientation)) == pytest.approx(180.0)
    assert "LATER" not in start.agents
    assert scene.areas["ROOM"].min_corner == (-3.0, -3.0, 0.0)


def test_mesh_shapes_and_resting_on_them(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    box = trimesh.creation.box(extents=(0.4, 0.4, 0.1))
    box.export(tmp_path / "meshes" / "plate.stl")
    text = """\
    entities:
      - id: PLATE
        class: Plate
        shape: {mesh: meshes/plate.stl, scale: 2}
        pose: {position: [0, 0, 0.1]}
      - id: CUP
        class: Cup
        shape: {box: [0.1, 0.1, 0.1]}
        pose: {on: PLATE, at: [0.3, 0.3]}
        movable: true
    agents:
      - {id: ROBOT, class: Robot, body: {position: [0, 2, 0.6]}}
    steps:
      - name: start
    """
    scenario = load_text(tmp_path, textwrap.dedent(text))
    shape = scenario.scene.entities["PLATE"].shape
    assert shape == MeshShape((tmp_path / "meshes" / "plate.stl").resolve(), 2.0)
    # the plate is 0.2 high once scaled: its top at 0.2, the cup's centre 0.05 above
    cup = scenario.steps[0].frames[0].objects["CUP"]
    assert cup.position == tuple(approx((0.3, 0.3, 0.25), 1e-6))  # STL: float32


# -- the story ----------------------------------------------------------------------------------


def test_events_make_one_frame_each(tmp_path: Path) -> None:
    text = with_steps(
        """\
          - name: away
            events:
              - PATRICK leaves
              - ROBOT moves W_BOX to [0.5, 0.2, 0.81]
              - event: ROBOT moves W_BOX
                to: {on: TABLE, at: [-0.5, 0.1], yaw_deg: 90}
          - name: back
            events:
              - PATRICK returns
              - PATRICK looks at W_BOX
              - PATRICK waits
          - name: lost
            event: ROBOT loses W_BOX
        """
    ).replace("steps:", "time_step: 0.5\nsteps:")
    scenario = load_text(tmp_path, text)
    start, away, back, lost = scenario.steps
    assert [f.time for f in start.frames] == [0.0]
    assert [f.time for f in away.frames] == [0.5, 1.0, 1.5]
    assert [f.time for f in back.frames] == [2.0, 2.5, 3.0]
    assert [f.time for f in lost.frames] == [3.5]
    leave, move, place = away.frames
    assert leave.agents["PATRICK"].present is False
    assert leave.agents["PATRICK"].body == start.frames[0].agents["PATRICK"].body
    assert move.objects == {"W_BOX": Pose((0.5, 0.2, 0.81))}
    placed = place.objects["W_BOX"]
    assert placed.position == tuple(approx((-0.5, 0.1, 0.81)))
    assert math.degrees(yaw_of(placed.orientation)) == pytest.approx(90.0)
    returns, looks, waits = back.frames
    assert returns.agents["PATRICK"].present is True
    head = looks.agents["PATRICK"].head
    assert head.position == (0.0, -0.9, 1.6)
    to_box = sub((-0.5, 0.1, 0.81), head.position)
    assert angle_between(gaze_direction(head.orientation), to_box) == pytest.approx(0.0, abs=1e-9)
    assert waits.objects == {} and waits.agents == {} and waits.removed == frozenset()
    assert lost.frames[0].removed == frozenset({"W_BOX"})
    assert "W_BOX" not in scenario.worlds["lost"].objects
    assert scenario.worlds["back"].objects["W_BOX"] == placed
    assert scenario.step("away") is away
    assert list(scenario.frames()) == [f for s in scenario.steps for f in s.frames]
    with pytest.raises(KeyError):
        scenario.step("nope")


def test_moving_keeps_the_orientation(tmp_path: Path) -> None:
    text = with_steps(
        """\
          - name: turn
            event:
              event: PATRICK moves W_BOX
              to: {position: [0.2, 0.0, 0.81], yaw_deg: 45}
          - name: slide
            event: PATRICK moves W_BOX to [0.3, 0.0, 0.81]
        """
    )
    scenario = load_text(tmp_path, text)
    turned = scenario.worlds["turn"].objects["W_BOX"].orientation
    assert scenario.worlds["slide"].objects["W_BOX"] == Pose((0.3, 0.0, 0.81), turned)


def test_returning_somewhere_else(tmp_path: Path) -> None:
    text = with_steps(
        """\
          - name: away
            event: PATRICK leaves
          - name: back
            event:
              event: PATRICK returns
              body: {position: [1.2, 0, 0.875], yaw_deg: 180}
              head: {look_at: [0, 0, 0.8]}
        """
    )
    state = load_text(tmp_path, text).worlds["back"].agents["PATRICK"]
    assert state.present is True
    assert state.body.position == (1.2, 0.0, 0.875)
    assert state.head.position == (1.2, 0.0, 1.6)
    direction = sub((0.0, 0.0, 0.8), state.head.position)
    assert angle_between(gaze_direction(state.head.orientation), direction) == pytest.approx(
        0.0, abs=1e-9
    )


def test_raw_frames(tmp_path: Path) -> None:
    text = with_steps(
        """\
          - name: raw
            frames:
              - time: 7
                objects: {W_BOX: {on: TABLE, at: [0.3, 0.1]}}
                agents:
                  PATRICK: {head: {position: [0, -0.8, 1.6], look_at: W_BOX}}
              - objects: {W_BOX: {position: [0.3, 0.1, 0.81], orientation: [0, 0, 1, 0]}}
                agents: {ROBOT: {present: false}}
              - removed: [W_BOX]
              - {}
        """
    )
    scenario = load_text(tmp_path, text)
    first, second, third, fourth = scenario.step("raw").frames
    assert [first.time, second.time, third.time, fourth.time] == [7.0, 8.0, 9.0, 10.0]
    assert first.objects["W_BOX"].position == tuple(approx((0.3, 0.1, 0.81)))
    patrick = first.agents["PATRICK"]
    assert patrick.body == scenario.steps[0].frames[0].agents["PATRICK"].body  # carried over
    assert patrick.head.position == (0.0, -0.8, 1.6)
    assert angle_between(
        gaze_direction(patrick.head.orientation), sub((0.3, 0.1, 0.81), (0.0, -0.8, 1.6))
    ) == pytest.approx(0.0, abs=1e-9)
    assert second.objects["W_BOX"].orientation == (0.0, 0.0, 1.0, 0.0)
    robot = second.agents["ROBOT"]
    assert robot.present is False
    assert robot.head == scenario.steps[0].frames[0].agents["ROBOT"].head
    assert third.removed == frozenset({"W_BOX"})
    assert fourth.objects == {} and fourth.agents == {}


def test_a_first_step_with_events_starts_with_the_initial_frame(tmp_path: Path) -> None:
    text = BASE.replace("  - name: start\n", "  - name: start\n    event: PATRICK leaves\n")
    first = load_text(tmp_path, text).steps[0]
    assert [f.time for f in first.frames] == [0.0, 1.0]
    assert first.frames[0].objects["W_BOX"].position == tuple(approx((0.1, 0.0, 0.81)))


def test_the_settings_tolerance_applies(tmp_path: Path) -> None:
    text = BASE.replace(
        "pose: {position: [0, 0, 0.375]}",
        "pose: {position: [0, 0, 0.375], orientation: [0, 0, 0, 1.01]}",
    )
    path = write(tmp_path, text)
    with pytest.raises(InvalidScenario):
        load_scenario(path)
    loaded = load_scenario(path, GeometrySettings(quaternion_tolerance=0.05))
    assert loaded.scene.entities["TABLE"].id == "TABLE"


# -- errors: file, line, field ------------------------------------------------------------------


def line_of(text: str, marker: str) -> int:
    for number, line in enumerate(text.splitlines(), start=1):
        if marker in line:
            return number
    raise AssertionError(f"{marker!r} not in the text")


def fails(tmp_path: Path, text: str, marker: str, field: str, reason: str) -> InvalidScenario:
    path = write(tmp_path, text)
    with pytest.raises(InvalidScenario) as caught:
        load_scenario(path)
    error = caught.value
    assert isinstance(error, GeometryError)
    assert error.kind == "invalid_scenario"
    line = line_of(text, marker)
    assert error.message.startswith(f"{path}:{line}: {field}: "), error.message
    assert reason in error.message
    assert error.detail == {"file": str(path), "line": line, "field": field}
    return error


def steps(text: str) -> str:
    return with_steps(text)


CASES: list[tuple[str, str, str, str, str]] = [
    # (name, text, marker on the line, field, reason)
    (
        "unknown verb",
        steps("  - name: go\n    event: PATRICK teleports\n"),
        "teleports",
        "steps[1].event",
        "unknown verb 'teleports'",
    ),
    (
        "unknown verb in a list",
        steps("  - name: go\n    events:\n      - PATRICK leaves\n      - PATRICK flies\n"),
        "flies",
        "steps[1].events[1]",
        "unknown verb 'flies'",
    ),
    (
        "unknown agent",
        steps("  - name: go\n    events:\n      - event: BOB moves W_BOX\n        to: [0, 0, 1]\n"),
        "BOB",
        "steps[1].events[0].event",
        "unknown agent 'BOB'",
    ),
    (
        "a field the verb does not take",
        steps("  - name: go\n    events:\n      - {event: PATRICK leaves, to: [1, 2, 3]}\n"),
        "PATRICK leaves",
        "steps[1].events[0].to",
        "not a field of 'leaves'",
    ),
    (
        "unknown entity field",
        BASE.replace("    movable: true\n", "    movable: true\n    colour: white\n"),
        "colour",
        "entities[1].colour",
        "unknown field 'colour'",
    ),
    (
        "missing class",
        BASE.replace("    class: Table\n", ""),
        "- id: TABLE",
        "entities[0]",
        "missing field 'class'",
    ),
    (
        "non-positive size",
        BASE.replace("[1.6, 0.8, 0.75]", "[1.6, -0.8, 0.75]"),
        "-0.8",
        "entities[0].shape.box[1]",
        "must be positive",
    ),
    (
        "missing mesh",
        BASE.replace("shape: {box: [0.12, 0.12, 0.12]}", "shape: {mesh: nowhere.obj}"),
        "nowhere.obj",
        "entities[1].shape.mesh",
        "no such file",
    ),
    (
        "box and mesh",
        BASE.replace("shape: {box: [0.12, 0.12, 0.12]}", "shape: {box: [1, 1, 1], mesh: a.obj}"),
        "a.obj",
        "entities[1].shape",
        "exactly one of 'box' or 'mesh'",
    ),
    (
        "non-unit orientation",
        BASE.replace(
            "{position: [0, 0, 0.375]}", "{position: [0, 0, 0.375], orientation: [0, 0, 0, 2]}"
        ),
        "orientation",
        "entities[0].pose.orientation",
        "not a unit quaternion",
    ),
    (
        "unknown support",
        BASE.replace("{on: TABLE, at: [0.1, 0.0]}", "{on: SHELF}"),
        "SHELF",
        "entities[1].pose.on",
        "unknown entity 'SHELF'",
    ),
    (
        "not over the support",
        BASE.replace("at: [0.1, 0.0]", "at: [2.0, 0.0]"),
        "at: [2.0",
        "entities[1].pose.at",
        "is not over TABLE's top",
    ),
    (
        "position and on",
        BASE.replace("{on: TABLE, at: [0.1, 0.0]}", "{on: TABLE, position: [0, 0, 1]}"),
        "position: [0, 0, 1]",
        "entities[1].pose",
        "give 'position' or 'on'",
    ),
    (
        "number as text",
        BASE.replace("[0, 0, 0.375]", "[0, zero, 0.375]"),
        "zero",
        "entities[0].pose.position[1]",
        "expected a number",
    ),
    (
        "quoted number",
        BASE.replace("[0, 0, 0.375]", "[0, '0', 0.375]"),
        "'0'",
        "entities[0].pose.position[1]",
        "expected a number",
    ),
    (
        "infinite number",
        BASE.replace("[0, 0, 0.375]", "[0, .inf, 0.375]"),
        ".inf",
        "entities[0].pose.position[1]",
        "not a finite number",
    ),
    (
        "bad container",
        BASE.replace("    movable: true\n", "    movable: true\n    container: ajar\n"),
        "ajar",
        "entities[1].container",
        "expected open or closed",
    ),
    (
        "bad predicate",
        BASE.replace("    movable: true\n", "    movable: true\n    facts: {'has color': white}\n"),
        "has color",
        "entities[1].facts.has color",
        "not a valid predicate",
    ),
    (
        "movable not a boolean",
        BASE.replace("movable: true", "movable: maybe"),
        "maybe",
        "entities[1].movable",
        "expected true or false",
    ),
    (
        "bad id",
        BASE.replace("id: W_BOX", "id: W BOX"),
        "W BOX",
        "entities[1].id",
        "not a valid id",
    ),
    (
        "duplicated id",
        BASE.replace("id: PATRICK", "id: W_BOX  # again"),
        "# again",
        "agents[1].id",
        "already used",
    ),
    (
        "no robot",
        BASE.replace("class: Robot", "class: Human"),
        "  - id: ROBOT",
        "agents",
        "exactly one Robot",
    ),
    (
        "bad agent class",
        BASE.replace("class: Human", "class: Dog"),
        "Dog",
        "agents[1].class",
        "expected Human or Robot",
    ),
    (
        "a head without a body",
        BASE.replace(
            "    body: {position: [0, -0.9, 0.875], yaw_deg: 90}\n", "    head: {yaw_deg: 90}\n"
        ),
        "head: {yaw_deg",
        "agents[1].head",
        "an initial state needs a body",
    ),
    (
        "look_at and orientation",
        BASE.replace(
            "yaw_deg: 90}\n",
            "yaw_deg: 90}\n    head: {look_at: TABLE, yaw_deg: 3}\n",
        ),
        "look_at: TABLE",
        "agents[1].head",
        "only one",
    ),
    (
        "moving furniture",
        steps("  - name: go\n    event: PATRICK moves TABLE to [0, 0, 1]\n"),
        "moves TABLE",
        "steps[1].event",
        "TABLE is not movable",
    ),
    (
        "moving while away",
        steps(
            "  - name: go\n    events:\n      - PATRICK leaves\n"
            "      - PATRICK moves W_BOX to [0, 0, 1]\n"
        ),
        "moves W_BOX",
        "steps[1].events[1]",
        "PATRICK is away",
    ),
    (
        "moving to a bad place",
        steps("  - name: go\n    event: PATRICK moves W_BOX to [1, 2]\n"),
        "moves W_BOX",
        "steps[1].event",
        "expected [x, y, z]",
    ),
    (
        "moving to an id",
        steps("  - name: go\n    event: PATRICK moves W_BOX to TABLE\n"),
        "moves W_BOX",
        "steps[1].event",
        "'to' takes [x, y, z]",
    ),
    (
        "two targets",
        steps(
            "  - name: go\n    events:\n"
            "      - event: PATRICK moves W_BOX to [0, 0, 1]\n        to: [0, 0, 2]\n"
        ),
        "to: [0, 0, 2]",
        "steps[1].events[0].event",
        "given twice",
    ),
    (
        "leaving twice",
        steps(
            "  - name: go\n    events:\n      - PATRICK leaves\n      - PATRICK leaves  # twice\n"
        ),
        "# twice",
        "steps[1].events[1]",
        "already away",
    ),
    (
        "returning while there",
        steps("  - name: go\n    event: PATRICK returns\n"),
        "returns",
        "steps[1].event",
        "PATRICK is not away",
    ),
    (
        "a human loses",
        steps("  - name: go\n    event: PATRICK loses W_BOX\n"),
        "loses",
        "steps[1].event",
        "only the robot (ROBOT)",
    ),
    (
        "losing twice",
        steps(
            "  - name: go\n    events:\n      - ROBOT loses W_BOX\n"
            "      - ROBOT loses W_BOX  # twice\n"
        ),
        "# twice",
        "steps[1].events[1]",
        "does not know where W_BOX is",
    ),
    (
        "looking at a lost object",
        steps(
            "  - name: go\n    events:\n      - ROBOT loses W_BOX\n      - ROBOT looks at W_BOX\n"
        ),
        "looks at W_BOX",
        "steps[1].events[1]",
        "does not know where W_BOX is",
    ),
    (
        "looking at nothing",
        steps("  - name: go\n    event: PATRICK looks at NOTHING\n"),
        "NOTHING",
        "steps[1].event",
        "unknown entity or agent 'NOTHING'",
    ),
    (
        "looking without at",
        steps("  - name: go\n    event: PATRICK looks W_BOX\n"),
        "looks W_BOX",
        "steps[1].event",
        "expected 'AGENT looks at TARGET'",
    ),
    (
        "a raw frame going back",
        steps("  - name: go\n    frame: {time: -1}\n"),
        "time: -1",
        "steps[1].frame.time",
        "goes back",
    ),
    (
        "a raw frame's unknown agent",
        steps("  - name: go\n    frame:\n      agents:\n        BOB: {present: false}\n"),
        "BOB",
        "steps[1].frame.agents.BOB",
        "unknown agent 'BOB'",
    ),
    (
        "a raw frame removing an agent",
        steps("  - name: go\n    frame:\n      removed: [PATRICK]\n"),
        "removed",
        "steps[1].frame.removed[0]",
        "PATRICK is an agent",
    ),
    (
        "a raw frame's unknown object",
        steps("  - name: go\n    frame:\n      objects:\n        G_BOX: [0, 0, 1]\n"),
        "G_BOX",
        "steps[1].frame.objects.G_BOX",
        "unknown entity 'G_BOX'",
    ),
    (
        "a raw frame's unknown field",
        steps("  - name: go\n    frame: {tiem: 3}\n"),
        "tiem",
        "steps[1].frame.tiem",
        "unknown field 'tiem'",
    ),
    (
        "a step without a name",
        steps("  - event: PATRICK leaves\n"),
        "- event: PATRICK leaves",
        "steps[1]",
        "missing field 'name'",
    ),
    (
        "two steps with one name",
        steps("  - name: start  # again\n    event: PATRICK leaves\n"),
        "# again",
        "steps[1].name",
        "another step is named 'start'",
    ),
    (
        "an empty step",
        steps("  - name: nothing\n"),
        "name: nothing",
        "steps[1]",
        "needs a frame, frames, an event or events",
    ),
    (
        "an empty list of events",
        steps("  - name: nothing\n    events: []\n"),
        "events: []",
        "steps[1].events",
        "an empty list",
    ),
    (
        "event and events",
        steps("  - name: go\n    event: PATRICK leaves\n    events: [PATRICK returns]\n"),
        "events: [PATRICK returns]",
        "steps[1]",
        "not several",
    ),
    (
        "a negative time step",
        "time_step: -1\n" + BASE,
        "time_step",
        "time_step",
        "must be positive",
    ),
    (
        "an unknown top-level field",
        "robots: [ROBOT]\n" + BASE,
        "robots",
        "robots",
        "unknown field 'robots'",
    ),
    (
        "no steps",
        BASE.replace("steps:\n  - name: start\n", "steps: []\n"),
        "steps: []",
        "steps",
        "at least one step",
    ),
    (
        "a list where a mapping goes",
        BASE.replace("shape: {box: [1.6, 0.8, 0.75]}", "shape: [1.6, 0.8, 0.75]"),
        "shape: [1.6",
        "entities[0].shape",
        "expected a mapping",
    ),
]


@pytest.mark.parametrize(
    ("text", "marker", "field", "reason"),
    [case[1:] for case in CASES],
    ids=[case[0] for case in CASES],
)
def test_errors_name_the_file_line_and_field(
    tmp_path: Path, text: str, marker: str, field: str, reason: str
) -> None:
    fails(tmp_path, text, marker, field, reason)


def test_yaml_syntax_errors_give_the_line(tmp_path: Path) -> None:
    text = BASE + "  - name: [unclosed\n"
    path = write(tmp_path, text)
    with pytest.raises(InvalidScenario) as caught:
        load_scenario(path)
    assert caught.value.message.startswith(f"{path}:")
    assert "not valid YAML" in caught.value.message
    line = caught.value.detail["line"]
    assert isinstance(line, int) and line >= line_of(text, "unclosed")


def test_empty_and_missing_files(tmp_path: Path) -> None:
    with pytest.raises(InvalidScenario, match="the file is empty"):
        load_scenario(write(tmp_path, "# nothing\n"))
    with pytest.raises(InvalidScenario, match="cannot read the file") as caught:
        load_scenario(tmp_path / "absent.yaml")
    assert caught.value.detail["file"] == str(tmp_path / "absent.yaml")


def test_an_unreadable_mesh(tmp_path: Path) -> None:
    (tmp_path / "broken.stl").write_text("not a mesh at all", encoding="utf-8")
    text = """\
    entities:
      - {id: PLATE, class: Plate, shape: {mesh: broken.stl}, pose: [0, 0, 0.1]}
      - {id: CUP, class: Cup, shape: {box: [0.1, 0.1, 0.1]}, pose: {on: PLATE}}
    agents:
      - {id: ROBOT, class: Robot}
    steps:
      - name: start
    """
    text = textwrap.dedent(text)
    fails(tmp_path, text, "on: PLATE", "entities[1].pose.on", "cannot read the mesh")


# -- hostile files: every one refused as InvalidScenario, naming the file, the line, the field --

HUGE_INT = "1" + "0" * 400
#: more digits than Python converts an integer's text to
HUGER_INT = "1" + "0" * 5_000
FACTS = "    movable: true\n"


def with_fact(fact: str) -> str:
    return BASE.replace(FACTS, FACTS + f"    facts: {{{fact}}}\n")


HOSTILE: list[tuple[str, str, str, str, str]] = [
    # (name, text, marker on the line, field, reason)
    (
        "an integer too large for a double",
        BASE.replace("position: [0, 0, 0.375]", f"position: [{HUGE_INT}, 0, 0.375]"),
        HUGE_INT,
        "entities[0].pose.position[0]",
        "too large",
    ),
    (
        "an integer with more digits than Python converts",
        f"time_step: {HUGER_INT}\n" + BASE,
        "time_step",
        "time_step",
        "not a finite number",
    ),
    (
        "a fact's integer too large for a double",
        with_fact(f"hasCount: {HUGE_INT}"),
        "hasCount",
        "entities[1].facts.hasCount",
        "not a finite number",
    ),
    (
        "NaN in an event's target",
        steps("  - name: go\n    event: PATRICK moves W_BOX to [.nan, 0, 1]\n"),
        "moves W_BOX",
        "steps[1].event",
        "three finite numbers",
    ),
    (
        "an integer too large in an event's target",
        steps(f"  - name: go\n    event: PATRICK moves W_BOX to [{HUGE_INT}, 0, 1]\n"),
        "moves W_BOX",
        "steps[1].event",
        "three finite numbers",
    ),
    (
        "an event's target nested 3000 deep",
        steps(
            "  - name: go\n    event: PATRICK moves W_BOX to " + "[" * 3_000 + "]" * 3_000 + "\n"
        ),
        "moves W_BOX",
        "steps[1].event",
        "expected [x, y, z]",
    ),
    (
        "a lone surrogate in a fact",
        with_fact('hasColor: "wh\\ud800ite"'),
        "hasColor",
        "entities[1].facts.hasColor",
        "lone surrogate (U+D800)",
    ),
    (
        "a lone surrogate in a fact's name",
        with_fact('"has\\udfffColor": white'),
        "Color",
        "entities[1].facts",
        "a key 'has\\udfffColor' holds a lone surrogate",
    ),
    (
        "a lone surrogate in the name",
        'name: "story\\ud800"\n' + BASE,
        "name: ",
        "name",
        "lone surrogate",
    ),
    (
        "a lone surrogate in a step's name",
        BASE.replace("  - name: start", '  - name: "st\\udbffart"'),
        "st\\udbffart",
        "steps[0].name",
        "lone surrogate (U+DBFF)",
    ),
    (
        "a NUL written as an escape in a fact",
        with_fact('hasColor: "wh\\0ite"'),
        "hasColor",
        "entities[1].facts.hasColor",
        "U+0000",
    ),
    (
        "an explicit int tag on a text",
        "time_step: !!int soon\n" + BASE,
        "time_step",
        "time_step",
        "expected a number, got 'soon'",
    ),
    (
        "an explicit bool tag on a text",
        BASE.replace("movable: true", "movable: !!bool maybe"),
        "maybe",
        "entities[1].movable",
        "expected true or false, got 'maybe'",
    ),
    (
        "a local tag that ends like an int",
        "time_step: !mine:int 5\n" + BASE,
        "time_step",
        "time_step",
        "tagged '!mine:int'",
    ),
    (
        "flow lists nested 2000 deep",
        "description: " + "[" * 2_000 + "]" * 2_000 + "\n" + BASE,
        "description",
        "description[0][0]...",
        "nested too deep",
    ),
    (
        "flow mappings nested 2000 deep",
        "description: " + "{a: " * 2_000 + "1" + "}" * 2_000 + "\n" + BASE,
        "description",
        "description.a.a...",
        "nested too deep",
    ),
]


@pytest.mark.parametrize(
    ("text", "marker", "field", "reason"),
    [case[1:] for case in HOSTILE],
    ids=[case[0] for case in HOSTILE],
)
def test_hostile_files_are_refused_naming_the_line_and_field(
    tmp_path: Path, text: str, marker: str, field: str, reason: str
) -> None:
    fails(tmp_path, text, marker, field, reason)


def test_block_lists_nested_3000_deep_are_refused_where_the_limit_is_passed(
    tmp_path: Path,
) -> None:
    deep = "".join("  " * i + "-\n" for i in range(1, 3_000)) + "  " * 3_000 + "- x\n"
    path = write(tmp_path, "description:\n" + deep + BASE)
    with pytest.raises(InvalidScenario, match="nested too deep") as caught:
        load_scenario(path)
    limit = SETTINGS.scenario_max_depth
    # the description is level 1, its first list level 2: the list past the limit
    assert caught.value.detail == {
        "file": str(path),
        "line": limit + 2,
        "field": "description[0][0]...",
    }


@pytest.mark.parametrize(("levels", "refused"), [(4, False), (5, True)])
def test_the_nesting_limit_is_the_settings(tmp_path: Path, levels: int, refused: bool) -> None:
    """Root is level 0, the description level 1: ``levels`` lists inside it put the text at
    ``levels + 1``."""
    path = write(tmp_path, "description: " + "[" * levels + "x" + "]" * levels + "\n" + BASE)
    with pytest.raises(InvalidScenario) as caught:
        load_scenario(path, GeometrySettings(scenario_max_depth=5))
    expected = "nested too deep" if refused else "description: expected a text, got a list"
    assert expected in caught.value.message


def test_a_file_that_is_not_utf8_is_refused_with_its_line(tmp_path: Path) -> None:
    for bad in (b"\xff", b"\xed\xa0\x80"):  # not UTF-8; a surrogate encoded as UTF-8
        path = tmp_path / "story.yaml"
        path.write_bytes(b"description: A t" + bad + b"ble\n" + BASE.encode())
        with pytest.raises(InvalidScenario) as caught:
            load_scenario(path)
        assert caught.value.message.startswith(f"{path}:1: not UTF-8 text: the byte 0x")
        assert "at column 17" in caught.value.message
        assert caught.value.detail == {"file": str(path), "line": 1, "field": ""}


def test_a_file_past_the_size_limit_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, BASE)
    with pytest.raises(InvalidScenario, match=r"too large: more than 100 bytes \(the limit\)"):
        load_scenario(path, GeometrySettings(scenario_max_bytes=100))
    assert load_scenario(path, GeometrySettings(scenario_max_bytes=len(BASE))).steps


def test_an_error_quotes_a_long_text_shortly(tmp_path: Path) -> None:
    long_id = "W_" + "é" * 100_000
    error = fails(
        tmp_path,
        BASE.replace("  - id: W_BOX", f"  - id: {long_id}"),
        "é",
        "entities[1].id",
        "not a valid id: 'W_ééé",
    )
    assert "(100002 characters)" in error.message
    assert len(error.message) < 400


def test_an_error_cuts_a_long_key_short_in_the_fields_path(tmp_path: Path) -> None:
    key = "k" * 1_000  # YAML allows a plain key up to 1024 characters
    path = write(tmp_path, BASE.replace(FACTS, FACTS + f"    {key}: 1\n"))
    with pytest.raises(InvalidScenario, match="unknown field 'kkk") as caught:
        load_scenario(path)
    assert caught.value.detail["field"] == "entities[1]." + "k" * 60 + "..."
    assert len(caught.value.message) < 400


def test_a_facts_tabs_and_line_breaks_are_escaped_as_a_statement_reads_them(
    tmp_path: Path,
) -> None:
    scenario = load_text(tmp_path, with_fact('hasNote: "a\\tb\\rc\\nd \\"e\\" \\\\f"'))
    (fact,) = scenario.scene.entities["W_BOX"].facts
    assert fact == 'W_BOX hasNote "a\\tb\\rc\\nd \\"e\\" \\\\f"'
    assert parse_statement(fact)[2] == Literal('a\tb\rc\nd "e" \\f')


def test_a_facts_large_integer_stays_exact(tmp_path: Path) -> None:
    scenario = load_text(tmp_path, with_fact("hasSerial: 12345678901234567890"))
    assert scenario.scene.entities["W_BOX"].facts == ("W_BOX hasSerial 12345678901234567890",)


# -- sight lines in the paper's scenarios ----------------------------------------------------------
#
# What the YAML files' comments claim, checked with plain geometry: a segment from the viewer's
# eyes to each of nine points of the object (its box's corners, 1 cm inside, and its centre)
# against the world boxes of the other entities and of the present agents' bodies. "Hidden by X":
# every segment crosses X even when X is 2 cm smaller. "Seen": no segment crosses anything grown
# by 2 cm (the object's support excepted: it is not grown), and every point is at least 5 degrees
# inside the viewer's field of view (a cone of half the horizontal field of view, narrower than
# the horizontal and the vertical limits both) and in range.

MARGIN = 0.02

Box = tuple[Vec3, Vec3]


def world_box(shape: Shape, pose: Pose, grow: float = 0.0) -> Box:
    assert isinstance(shape, BoxShape), "the paper's scenarios use boxes"
    r = rotation_matrix(pose.orientation).tolist()
    half = [s / 2.0 for s in shape.size]
    extent = [sum(abs(r[i][j]) * half[j] for j in range(3)) + grow for i in range(3)]
    low = tuple(pose.position[i] - extent[i] for i in range(3))
    high = tuple(pose.position[i] + extent[i] for i in range(3))
    return (low[0], low[1], low[2]), (high[0], high[1], high[2])


def samples(shape: Shape, pose: Pose, inset: float = 0.01) -> list[Vec3]:
    assert isinstance(shape, BoxShape)
    hx, hy, hz = (s / 2.0 - inset for s in shape.size)
    corners = [(sx * hx, sy * hy, sz * hz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    return [to_world(pose, c) for c in corners] + [pose.position]


def crosses(start: Vec3, end: Vec3, box: Box) -> bool:
    """Whether the segment from ``start`` to ``end`` meets the box (slab method)."""
    low, high = box
    t0, t1 = 0.0, 1.0
    for i in range(3):
        d = end[i] - start[i]
        if abs(d) < 1e-12:
            if not low[i] <= start[i] <= high[i]:
                return False
            continue
        a, b = (low[i] - start[i]) / d, (high[i] - start[i]) / d
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return False
    return True


def test_the_segment_test_itself() -> None:
    unit: Box = ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert crosses((-1.0, 0.5, 0.5), (2.0, 0.5, 0.5), unit)
    assert crosses((0.5, 0.5, 0.5), (0.6, 0.6, 0.6), unit)  # inside
    assert not crosses((-1.0, 0.5, 0.5), (-0.1, 0.5, 0.5), unit)  # stops short
    assert not crosses((-1.0, 2.0, 0.5), (2.0, 2.0, 0.5), unit)  # passes beside
    assert not crosses((-1.0, -1.0, 0.5), (0.9, -0.1, 0.5), unit)  # passes the corner by
    assert crosses((-1.0, -1.0, 0.5), (1.0, 1.1, 0.5), unit)  # cuts the corner


@dataclass(frozen=True)
class Sight:
    file: str
    #: the state after this step; "step#0": after its first frame
    step: str
    viewer: str
    target: str
    seen: bool
    #: for a hidden target: what hides it along every sight line
    hidden_by: str | None = None
    #: the target where it was after this step (a place an agent believes), else where it is
    placed_as_after: str | None = None
    #: for a hidden target: whether it must still be inside the field of view (hidden, not out
    #: of sight)
    in_view: bool = True

    def __str__(self) -> str:
        where = f" at its place after {self.placed_as_after}" if self.placed_as_after else ""
        verb = "sees" if self.seen else f"does not see (behind {self.hidden_by})"
        return f"{self.file} {self.step}: {self.viewer} {verb} {self.target}{where}"


def everyone_sees(
    file: str, step: str, viewers: Iterable[str], targets: Iterable[str]
) -> list[Sight]:
    return [Sight(file, step, v, t, True) for v in viewers for t in targets]


F1, F2, F5 = "paper-fig1", "paper-fig2", "paper-fig5"
ALL = ("PATRICK", "BOB", "ROBOT")
BOXES = ("W_BOX", "B_BOX")
SIGHTS: list[Sight] = [
    # Fig. 1 (a): everyone sees both boxes; then W_BOX goes behind the grey box
    *everyone_sees(F1, "a_all_present#0", ALL, BOXES),
    Sight(F1, "a_all_present", "PATRICK", "W_BOX", False, "GREY_BOX"),
    *everyone_sees(F1, "a_all_present", ("PATRICK", "BOB", "ROBOT"), ("B_BOX",)),
    Sight(F1, "a_all_present", "ROBOT", "W_BOX", True),
    # (b): the robot and Bob see both boxes' new places
    *everyone_sees(F1, "b_patrick_away", ("BOB", "ROBOT"), BOXES),
    # (c): Patrick sees B_BOX, neither W_BOX's new place nor its former one
    Sight(F1, "c_patrick_back", "PATRICK", "B_BOX", True),
    Sight(F1, "c_patrick_back", "PATRICK", "W_BOX", False, "PINK_TRASHBIN"),
    Sight(F1, "c_patrick_back", "PATRICK", "W_BOX", False, "GREY_BOX", "a_all_present"),
    *everyone_sees(F1, "c_patrick_back", ("BOB", "ROBOT"), BOXES),
    # (d): looking behind the grey box does not make either place visible
    Sight(
        F1,
        "d_patrick_looks_behind_grey_box",
        "PATRICK",
        "W_BOX",
        False,
        "PINK_TRASHBIN",
        in_view=False,
    ),
    Sight(
        F1,
        "d_patrick_looks_behind_grey_box",
        "PATRICK",
        "W_BOX",
        False,
        "GREY_BOX",
        "a_all_present",
    ),
    # Fig. 2 (a): everyone sees both boxes; then W_BOX goes behind the grey box
    *everyone_sees(F2, "a_all_present#0", ALL, BOXES),
    Sight(F2, "a_all_present", "PATRICK", "W_BOX", False, "GREY_BOX"),
    Sight(F2, "a_all_present", "PATRICK", "B_BOX", True),
    *everyone_sees(F2, "a_all_present", ("ROBOT",), BOXES),
    # (b): B_BOX goes behind the trashbin
    *everyone_sees(F2, "b_patrick_away", ("ROBOT",), BOXES),
    Sight(F2, "b_patrick_away", "BOB", "B_BOX", True),
    # (c): Patrick sees neither box, but sees B_BOX's former place (empty)
    Sight(F2, "c_patrick_back", "PATRICK", "B_BOX", False, "PINK_TRASHBIN"),
    Sight(F2, "c_patrick_back", "PATRICK", "W_BOX", False, "GREY_BOX"),
    Sight(F2, "c_patrick_back", "PATRICK", "B_BOX", True, placed_as_after="a_all_present"),
    *everyone_sees(F2, "c_patrick_back", ("ROBOT",), BOXES),
    # Fig. 5 (a): W_BOX goes next to the trashbin, which hides it from Patrick
    *everyone_sees(F5, "a_all_present#0", ALL, BOXES),
    Sight(F5, "a_all_present", "PATRICK", "W_BOX", False, "PINK_TRASHBIN"),
    Sight(F5, "a_all_present", "PATRICK", "B_BOX", True),
    # (c): back, Patrick sees neither W_BOX's new place nor its former one
    Sight(F5, "c_patrick_back", "PATRICK", "W_BOX", False, "GREY_BOX"),
    Sight(F5, "c_patrick_back", "PATRICK", "W_BOX", False, "PINK_TRASHBIN", "a_all_present"),
    Sight(F5, "c_patrick_back", "PATRICK", "B_BOX", True),
    *everyone_sees(F5, "c_patrick_back", ("ROBOT",), BOXES),
    # (d): from the table's west end he sees W_BOX's new place
    Sight(F5, "d_patrick_sees_w_box", "PATRICK", "W_BOX", True),
    *everyone_sees(F5, "d_patrick_sees_w_box", ("ROBOT",), BOXES),
]


def world_after(scenario: Scenario, step: str) -> World:
    """The world after a step, or after one of its frames (``"step#0"``: its first)."""
    name, _, index = step.partition("#")
    if not index:
        return scenario.worlds[name]
    world: World | None = None
    for before in scenario.steps:
        frames = before.frames if before.name != name else before.frames[: int(index) + 1]
        for frame in frames:
            world = apply_frame(world, frame, scenario.scene, SETTINGS)
        if before.name == name:
            break
    assert world is not None
    return world


def half_view_deg(scene: Scene, viewer: str) -> float:
    spec = scene.agents[viewer]
    fov = spec.fov_deg
    if fov is None:
        fov = SETTINGS.robot_fov_deg if viewer == scene.robot else SETTINGS.human_fov_deg
    return min(fov, SETTINGS.vertical_fov_deg) / 2.0


@pytest.mark.parametrize("sight", SIGHTS, ids=str)
def test_sight_lines(sight: Sight) -> None:
    scenario = paper_scenario(sight.file)
    scene = scenario.scene
    world = world_after(scenario, sight.step)
    state = world.agents[sight.viewer]
    assert state.present
    eye = state.head.position
    gaze = gaze_direction(state.head.orientation)
    placements = dict(world.objects)
    if sight.placed_as_after is not None:
        placements[sight.target] = scenario.worlds[sight.placed_as_after].objects[sight.target]
    target_pose = placements[sight.target]
    target_shape = scene.entities[sight.target].shape
    points = samples(target_shape, target_pose)
    bottom = world_box(target_shape, target_pose)[0][2]

    if not sight.seen:
        assert sight.hidden_by is not None
        hider = world_box(
            scene.entities[sight.hidden_by].shape, placements[sight.hidden_by], -MARGIN
        )
        for point in points:
            assert crosses(eye, point, hider), f"{sight}: the line to {point} misses it"
        if sight.in_view:
            for point in points:
                off = math.degrees(angle_between(gaze, sub(point, eye)))
                assert off <= half_view_deg(scene, sight.viewer) - 5.0, f"{sight}: out of view"
        return

    boxes: dict[str, Box] = {}
    for ident, pose in placements.items():
        if ident == sight.target:
            continue
        box = world_box(scene.entities[ident].shape, pose)
        resting_on = abs(box[1][2] - bottom) < 1e-6
        boxes[ident] = box if resting_on else world_box(scene.entities[ident].shape, pose, MARGIN)
    for agent, other in world.agents.items():
        if agent != sight.viewer and other.present:
            boxes[agent] = world_box(scene.agents[agent].shape, other.body, MARGIN)
    view_range = scene.agents[sight.viewer].range_m or SETTINGS.view_range_m
    for point in points:
        blocking = [i for i, box in boxes.items() if crosses(eye, point, box)]
        assert not blocking, f"{sight}: the line to {point} crosses {blocking}"
        off = math.degrees(angle_between(gaze, sub(point, eye)))
        assert off <= half_view_deg(scene, sight.viewer) - 5.0, f"{sight}: {off:.0f} deg off"
        assert norm(sub(point, eye)) <= view_range


def test_where_patrick_looks() -> None:
    fig1 = paper_scenario(F1)
    looking = fig1.worlds["d_patrick_looks_behind_grey_box"].agents["PATRICK"].head
    gaze = gaze_direction(looking.orientation)
    former = fig1.worlds["a_all_present"].objects["W_BOX"].position
    actual = fig1.worlds["d_patrick_looks_behind_grey_box"].objects["W_BOX"].position
    # at the place he believes the white box is, far from where it is
    assert math.degrees(angle_between(gaze, sub(former, looking.position))) < 1.0
    assert math.degrees(angle_between(gaze, sub(actual, looking.position))) > 20.0
    fig5 = paper_scenario(F5)
    final = fig5.worlds["d_patrick_sees_w_box"]
    head = final.agents["PATRICK"].head
    w_box = final.objects["W_BOX"].position
    assert (
        math.degrees(angle_between(gaze_direction(head.orientation), sub(w_box, head.position)))
        < 1.0
    )


def test_the_paper_relations_hold_by_plain_distances() -> None:
    """The gaps that make the paper's isNextTo facts (footprints' closest points)."""

    def gap(scenario: Scenario, step: str, a: str, b: str) -> float:
        world = scenario.worlds[step]
        (al, ah) = world_box(scenario.scene.entities[a].shape, world.objects[a])
        (bl, bh) = world_box(scenario.scene.entities[b].shape, world.objects[b])
        dx = max(0.0, bl[0] - ah[0], al[0] - bh[0])
        dy = max(0.0, bl[1] - ah[1], al[1] - bh[1])
        return math.hypot(dx, dy)

    fig1 = paper_scenario(F1)
    near, far = 0.1, 0.38  # well inside isNextTo's 0.30 m cap, and outside its 0.36 m leave one
    assert gap(fig1, "a_all_present", "W_BOX", "GREY_BOX") <= near
    assert gap(fig1, "a_all_present", "B_BOX", "PINK_TRASHBIN") <= near
    assert gap(fig1, "a_all_present", "B_BOX", "GREY_BOX") >= far
    assert gap(fig1, "a_all_present", "W_BOX", "PINK_TRASHBIN") >= far
    assert gap(fig1, "c_patrick_back", "W_BOX", "PINK_TRASHBIN") <= near
    assert gap(fig1, "c_patrick_back", "W_BOX", "GREY_BOX") >= far
    assert gap(fig1, "c_patrick_back", "B_BOX", "GREY_BOX") <= near
    assert gap(fig1, "c_patrick_back", "B_BOX", "PINK_TRASHBIN") >= far
    fig2 = paper_scenario(F2)
    assert gap(fig2, "a_all_present", "B_BOX", "GREY_BOX") <= near
    assert gap(fig2, "c_patrick_back", "B_BOX", "PINK_TRASHBIN") <= near
    assert gap(fig2, "c_patrick_back", "B_BOX", "GREY_BOX") >= far


def test_a_shipped_scenario_is_named_by_its_bare_name_only() -> None:
    assert shipped_scenario("paper-fig1") == SCENARIOS_DIR / "paper-fig1.yaml"
    assert shipped_scenario("paper-fig1.yaml") is None  # a file name, not a shipped name
    assert shipped_scenario("scenarios/paper-fig1") is None  # a path
    assert shipped_scenario("paper-fig9") is None
