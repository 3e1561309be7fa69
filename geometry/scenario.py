"""Scenario files: a scene and a story, in YAML, turned into the perception frames the worker eats.

:func:`load_scenario` reads one file and returns a :class:`Scenario`: the
:class:`~geometry.types.Scene` and a list of :class:`Step`, each a named point in the story
(where a test checks the facts) holding one or more :class:`~geometry.types.Frame`. Every
problem raises :class:`~geometry.exceptions.InvalidScenario` naming the file, the line and the
field, e.g. ``fig1.yaml:42: steps[3].event: unknown verb 'teleports'``.

Units and axes are :mod:`geometry.types`'s: metres, right-handed, z up, quaternions
``[x, y, z, w]``, an agent's gaze along the +x axis of its head.

A complete small example::

    name: lost-box                    # optional, default: the file's name
    description: Bob hides the box.   # optional
    time_step: 1.0                    # seconds between generated frames (default 1)

    entities:
      - id: TABLE
        class: Table
        shape: {box: [1.6, 0.8, 0.75]}       # size x, y, z; or {mesh: table.glb, scale: 1}
        pose: {position: [0, 0, 0.375]}      # the centre of its bounding box
        movable: false                       # the default
      - id: BIN
        class: Trashbin
        shape: {box: [0.3, 0.3, 0.45]}
        pose: {on: TABLE, at: [0.5, 0.1]}    # resting on TABLE's top, centred on x, y
        container: open                      # open | closed; omitted: not a container
      - id: W_BOX
        class: Box
        shape: {box: [0.12, 0.12, 0.12]}
        pose: {on: TABLE, at: [-0.3, 0.0], yaw_deg: 30}
        movable: true
        facts: {hasColor: white}             # the statement  W_BOX hasColor "white"

    agents:
      - id: ROBOT
        class: Robot                         # exactly one agent is the Robot
        shape: {box: [0.6, 0.6, 1.3]}        # optional: the default is a 0.4 x 0.5 x 1.75 box
        fov_deg: 90                          # optional: fov_deg, range_m, reach_m
        body: {position: [0, 1.2, 0.65], yaw_deg: -90}
        head: {position: [0, 1.1, 1.2], look_at: [0, 0, 0.8]}
      - id: PATRICK
        class: Human
        body: {position: [0, -0.9, 0.875], yaw_deg: 90}
        head: {look_at: TABLE}               # position omitted: above the body at eye_height
        eye_height: 1.6                      # optional: 1.6 for a Human, 1.2 for a Robot

    areas:                                   # optional
      - {id: KITCHEN, min: [-3, -3, 0], max: [3, 3, 2.5]}

    steps:
      - name: start                          # the first step starts with the scene's poses
      - name: patrick_away
        events:
          - PATRICK leaves
          - ROBOT moves W_BOX to [0.55, -0.2, 0.81]
          - event: ROBOT moves W_BOX         # the long form, to use a placement
            to: {on: TABLE, at: [0.6, -0.25]}
      - name: back
        event: PATRICK returns
      - name: raw
        frame:                               # a raw perception frame
          time: 10                           # optional: default, the last time + time_step
          objects: {W_BOX: {position: [0.6, -0.25, 0.81], orientation: [0, 0, 0, 1]}}
          agents:
            PATRICK: {head: {position: [0, -0.8, 1.6], look_at: W_BOX}, present: true}
          removed: []
      - name: gone
        events:
          - PATRICK looks at [0, 0, 0.8]     # a block list: [ ] inside [ ] is not YAML
          - ROBOT loses W_BOX

The parts:

- **entities**: ``id``, ``class`` (its ontology class), ``shape``, ``pose`` (optional: an entity
  without one is not known to the robot at the start), ``movable`` (default false),
  ``container``, ``facts`` (predicate: value; a string becomes a quoted literal, a number or a
  boolean a typed one, a list several statements).
- **a pose**: ``[x, y, z]``; or ``{position: [x, y, z]}`` with, optionally, ``orientation:
  [x, y, z, w]`` or ``yaw_deg`` (a turn about z, counter-clockwise seen from above); or
  ``{on: SUPPORT, at: [x, y]}`` (``at`` defaults to the support's centre, and must be over its
  top), with the same optional ``orientation`` / ``yaw_deg``: the object rests on the support's
  top (an entity defined, or placed, earlier).
- **agents**: ``id``, ``class`` (``Human`` or ``Robot``), optional ``shape``, ``fov_deg``,
  ``range_m``, ``reach_m``, ``eye_height``, and an optional initial state: ``body`` (a pose,
  its centre), ``head`` and ``present`` (default true).
- **a head**: ``position`` (default: above the body's centre at ``eye_height``, or where it
  was when the body did not move) and the gaze: ``look_at`` (an entity's or agent's id, or
  ``[x, y, z]``), ``orientation`` or ``yaw_deg`` (default: the body's orientation, or the gaze it
  had when the body did not move).
- **steps**: each a ``name`` (unique), an optional ``description``, and one of ``frame``,
  ``frames`` (a list), ``event`` or ``events`` (a list). Only the first step may have none: it
  then holds just the scene's initial frame (time 0), which always comes first.
- **events** (each one frame, ``time_step`` after the last):
  ``AGENT leaves`` / ``AGENT returns`` (its presence; the long form of ``returns`` may give a new
  ``body`` and ``head``); ``AGENT moves ENTITY to [x, y, z]`` (or, long form, ``to:`` any pose:
  the orientation is kept unless given); ``AGENT looks at ENTITY`` / ``AGENT looks at [x, y,
  z]`` (turns the head's gaze to the target, the head does not move); ``ROBOT loses ENTITY``
  (perception reports it gone: the robot no longer knows where it is); ``AGENT waits`` (a frame
  where nothing changes: time passes). Who moves must be present, what is moved must be
  movable.
- **a raw frame**: ``time`` (optional), ``objects`` (id: pose), ``agents`` (id: ``body``,
  ``head``, ``present``, each optional: what is omitted is carried over), ``removed`` (ids).

Every frame is checked as the worker would check it (:func:`geometry.frames.validate_frame`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

import trimesh
import yaml

from geometry.exceptions import InvalidFrame, InvalidScenario
from geometry.frames import apply_frame
from geometry.settings import GeometrySettings
from geometry.transforms import look_at, quaternion_norm, rotation_matrix, yaw_quaternion
from geometry.types import (
    IDENTITY,
    AgentSpec,
    AgentState,
    Area,
    BoxShape,
    ContainerState,
    Entity,
    Frame,
    MeshShape,
    Pose,
    Quat,
    Scene,
    Shape,
    Vec3,
    World,
)

__all__ = ["SCENARIOS_DIR", "Scenario", "Step", "load_scenario", "paper_scenario"]

#: the scenarios shipped with the package (the paper's figures)
SCENARIOS_DIR = Path(__file__).resolve().parent / "scenarios"

_ID = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*")
_PREDICATE = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*(:[A-Za-z_][A-Za-z0-9_\-]*)?")
_EYE_HEIGHT = {"Human": 1.6, "Robot": 1.2}
_VERBS = "leaves, returns, moves, looks at, loses, waits"


@dataclass(frozen=True, slots=True)
class Step:
    """A named point in the story: the frames that lead to it, in order."""

    name: str
    frames: tuple[Frame, ...]
    description: str = ""
    #: the step's line in the file (1-based)
    line: int | None = None


@dataclass(frozen=True, slots=True)
class Scenario:
    path: Path
    name: str
    scene: Scene
    steps: tuple[Step, ...]
    description: str = ""
    #: the robot's world after each step, by step name (what the frames lead to)
    worlds: Mapping[str, World] = field(default_factory=dict)

    def step(self, name: str) -> Step:
        for step in self.steps:
            if step.name == name:
                return step
        raise KeyError(f"{self.path.name}: no step named {name!r}")

    def frames(self) -> Iterator[Frame]:
        """Every frame of the story, in order."""
        for step in self.steps:
            yield from step.frames


def paper_scenario(name: str, settings: GeometrySettings | None = None) -> Scenario:
    """One of the shipped scenarios by its name: ``"paper-fig1"``, ``"paper-fig2"``..."""
    return load_scenario(SCENARIOS_DIR / f"{name}.yaml", settings)


# -- reading YAML nodes, with their lines ------------------------------------------------------


class _Reader:
    """Typed access to a composed YAML tree; every error names the file, line and field."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._constructor = yaml.SafeLoader("")

    def fail(self, node: yaml.Node | None, field_name: str, reason: str) -> NoReturn:
        line = None if node is None else node.start_mark.line + 1
        where = f"{self.path}:{line}" if line is not None else f"{self.path}"
        raise InvalidScenario(
            f"{where}: {field_name}: {reason}" if field_name else f"{where}: {reason}",
            file=str(self.path),
            line=line,
            field=field_name,
        )

    def mapping(
        self,
        node: yaml.Node,
        field_name: str,
        required: tuple[str, ...] = (),
        optional: tuple[str, ...] = (),
    ) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """key -> (key node, value node); refuses unknown, duplicated and missing keys."""
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, field_name, f"expected a mapping, got {self.kind(node)}")
        out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        allowed = set(required) | set(optional)
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                self.fail(key_node, field_name, "a key must be a plain name")
            key = str(key_node.value)
            sub = f"{field_name}.{key}" if field_name else key
            if key in out:
                self.fail(key_node, sub, "given twice")
            if allowed and key not in allowed:
                expected = ", ".join(sorted(allowed))
                self.fail(key_node, sub, f"unknown field {key!r} (expected one of: {expected})")
            out[key] = (key_node, value_node)
        for key in required:
            if key not in out:
                self.fail(node, field_name, f"missing field {key!r}")
        return out

    def sequence(self, node: yaml.Node, field_name: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, field_name, f"expected a list, got {self.kind(node)}")
        return list(node.value)

    @staticmethod
    def kind(node: yaml.Node) -> str:
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        if node.tag.endswith(":null"):
            return "nothing"
        return repr(node.value)

    def scalar(self, node: yaml.Node) -> Any:
        return self._constructor.construct_object(node, deep=True)

    def string(self, node: yaml.Node, field_name: str) -> str:
        if not isinstance(node, yaml.ScalarNode) or node.tag.endswith(":null"):
            self.fail(node, field_name, f"expected a text, got {self.kind(node)}")
        return str(node.value)

    def identifier(self, node: yaml.Node, field_name: str) -> str:
        text = self.string(node, field_name)
        if not _ID.fullmatch(text):
            self.fail(node, field_name, f"not a valid id: {text!r} (letters, digits, _ and -)")
        return text

    def number(self, node: yaml.Node, field_name: str, positive: bool = False) -> float:
        value: Any = None
        if isinstance(node, yaml.ScalarNode) and node.style is None:
            if node.tag.endswith((":int", ":float")):
                value = self.scalar(node)
            elif node.tag.endswith(":str"):
                try:
                    value = float(node.value)
                except ValueError:
                    value = None
        if value is None or isinstance(value, bool):
            self.fail(node, field_name, f"expected a number, got {self.kind(node)}")
        number = float(value)
        if not math.isfinite(number):
            self.fail(node, field_name, f"not a finite number: {node.value}")
        if positive and number <= 0.0:
            self.fail(node, field_name, f"must be positive, got {node.value}")
        return number

    def boolean(self, node: yaml.Node, field_name: str) -> bool:
        if isinstance(node, yaml.ScalarNode) and node.tag.endswith(":bool"):
            return bool(self.scalar(node))
        self.fail(node, field_name, f"expected true or false, got {self.kind(node)}")

    def numbers(self, node: yaml.Node, field_name: str, count: int) -> tuple[float, ...]:
        items = self.sequence(node, field_name)
        if len(items) != count:
            self.fail(node, field_name, f"expected {count} numbers, got {len(items)}")
        return tuple(self.number(item, f"{field_name}[{i}]") for i, item in enumerate(items))

    def vec3(self, node: yaml.Node, field_name: str) -> Vec3:
        x, y, z = self.numbers(node, field_name, 3)
        return (x, y, z)


# -- the loader --------------------------------------------------------------------------------


def load_scenario(path: str | Path, settings: GeometrySettings | None = None) -> Scenario:
    """Read a scenario file (see the module's documentation for the format)."""
    return _Loader(Path(path), settings or GeometrySettings()).load()


def _literal(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    text = str(value).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{text}"'


def _half_extents_in_world(half: Vec3, orientation: Quat) -> Vec3:
    """The half extents of the world-axis-aligned box around a rotated local box."""
    if orientation == IDENTITY:
        return half
    r = rotation_matrix(orientation).tolist()
    hx, hy, hz = half
    return (
        abs(r[0][0]) * hx + abs(r[0][1]) * hy + abs(r[0][2]) * hz,
        abs(r[1][0]) * hx + abs(r[1][1]) * hy + abs(r[1][2]) * hz,
        abs(r[2][0]) * hx + abs(r[2][1]) * hy + abs(r[2][2]) * hz,
    )


@dataclass(frozen=True, slots=True)
class _Event:
    """One story event, parsed: ``AGENT verb rest``."""

    agent: str
    verb: str
    rest: str
    state: AgentState
    extras: Mapping[str, tuple[yaml.Node, yaml.Node]]
    #: the event's text node and its field (``steps[2].events[0]`` or ``...events[0].event``)
    node: yaml.Node
    field: str
    #: the field of the whole event (``steps[2].events[0]``)
    item_field: str
    time: float


class _Loader:
    def __init__(self, path: Path, settings: GeometrySettings) -> None:
        self.path = path
        self.settings = settings
        self.r = _Reader(path)
        self.entities: dict[str, Entity] = {}
        self.agent_specs: dict[str, AgentSpec] = {}
        self.eye_heights: dict[str, float] = {}
        self.areas: dict[str, Area] = {}
        self._extents_cache: dict[str, Vec3] = {}
        self.scene: Scene | None = None
        self.world: World | None = None
        self.time = 0.0
        self.time_step = 1.0

    # -- top level

    def load(self) -> Scenario:
        try:
            text = self.path.read_text(encoding="utf-8")
        except OSError as error:
            self.r.fail(None, "", f"cannot read the file: {error.strerror or error}")
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            line = None if mark is None else mark.line + 1
            problem = getattr(error, "problem", None) or str(error)
            raise InvalidScenario(
                f"{self.path}:{line}: not valid YAML: {problem}",
                file=str(self.path),
                line=line,
                field="",
            ) from None
        if root is None:
            self.r.fail(None, "", "the file is empty")
        top = self.r.mapping(
            root,
            "",
            required=("entities", "agents", "steps"),
            optional=("name", "description", "time_step", "areas"),
        )
        name = self.r.string(top["name"][1], "name") if "name" in top else self.path.stem
        description = (
            self.r.string(top["description"][1], "description") if "description" in top else ""
        )
        if "time_step" in top:
            self.time_step = self.r.number(top["time_step"][1], "time_step", positive=True)

        initial_objects: dict[str, Pose] = {}
        for i, node in enumerate(self.r.sequence(top["entities"][1], "entities")):
            self._entity(node, f"entities[{i}]", initial_objects)
        initial_agents: dict[str, AgentState] = {}
        agents_node = top["agents"][1]
        for i, node in enumerate(self.r.sequence(agents_node, "agents")):
            self._agent(node, f"agents[{i}]", initial_objects, initial_agents)
        if "areas" in top:
            for i, node in enumerate(self.r.sequence(top["areas"][1], "areas")):
                self._area(node, f"areas[{i}]")

        robots = [a.id for a in self.agent_specs.values() if a.cls == "Robot"]
        if len(robots) != 1:
            self.r.fail(
                agents_node, "agents", f"expected exactly one Robot agent, found {len(robots)}"
            )
        self.scene = Scene(
            entities=dict(self.entities),
            agents=dict(self.agent_specs),
            robot=robots[0],
            areas=dict(self.areas),
        )

        initial = Frame(time=0.0, objects=initial_objects, agents=initial_agents)
        steps_node = top["steps"][1]
        step_nodes = self.r.sequence(steps_node, "steps")
        if not step_nodes:
            self.r.fail(steps_node, "steps", "a scenario needs at least one step")
        self._apply(initial, steps_node, "steps")
        steps: list[Step] = []
        worlds: dict[str, World] = {}
        for i, node in enumerate(step_nodes):
            step = self._step(node, f"steps[{i}]", initial if i == 0 else None, steps)
            steps.append(step)
            assert self.world is not None
            worlds[step.name] = self.world
        return Scenario(
            path=self.path,
            name=name,
            scene=self.scene,
            steps=tuple(steps),
            description=description,
            worlds=worlds,
        )

    def _new_id(self, node: yaml.Node, field_name: str) -> str:
        ident = self.r.identifier(node, field_name)
        if ident in self.entities or ident in self.agent_specs or ident in self.areas:
            self.r.fail(node, field_name, f"the id {ident!r} is already used")
        return ident

    # -- the scene

    def _shape(self, node: yaml.Node, field_name: str) -> Shape:
        fields = self.r.mapping(node, field_name, optional=("box", "mesh", "scale"))
        if ("box" in fields) == ("mesh" in fields):
            self.r.fail(node, field_name, "give exactly one of 'box' or 'mesh'")
        if "box" in fields:
            if "scale" in fields:
                self.r.fail(fields["scale"][0], f"{field_name}.scale", "only for a mesh")
            box_node = fields["box"][1]
            size = self.r.vec3(box_node, f"{field_name}.box")
            for i, value in enumerate(size):
                if value <= 0.0:
                    self.r.fail(box_node, f"{field_name}.box[{i}]", f"must be positive: {value}")
            return BoxShape(size)
        mesh_node = fields["mesh"][1]
        relative = self.r.string(mesh_node, f"{field_name}.mesh")
        mesh_path = (self.path.parent / relative).resolve()
        if not mesh_path.is_file():
            self.r.fail(mesh_node, f"{field_name}.mesh", f"no such file: {mesh_path}")
        scale = 1.0
        if "scale" in fields:
            scale = self.r.number(fields["scale"][1], f"{field_name}.scale", positive=True)
        return MeshShape(mesh_path, scale)

    def _half_extents(self, ident: str, shape: Shape, node: yaml.Node, field_name: str) -> Vec3:
        cached = self._extents_cache.get(ident)
        if cached is not None:
            return cached
        if isinstance(shape, BoxShape):
            sx, sy, sz = shape.size
        else:
            try:
                mesh = trimesh.load(str(shape.path), force="mesh")
                sx, sy, sz = (float(v) * shape.scale for v in mesh.extents)
            except Exception as error:  # noqa: BLE001 - trimesh raises many kinds
                self.r.fail(node, field_name, f"cannot read the mesh {shape.path}: {error}")
        half = (sx / 2.0, sy / 2.0, sz / 2.0)
        self._extents_cache[ident] = half
        return half

    def _orientation(
        self,
        fields: Mapping[str, tuple[yaml.Node, yaml.Node]],
        field_name: str,
        default: Quat,
    ) -> Quat:
        if "orientation" in fields and "yaw_deg" in fields:
            self.r.fail(fields["yaw_deg"][0], field_name, "give orientation or yaw_deg, not both")
        if "orientation" in fields:
            node = fields["orientation"][1]
            x, y, z, w = self.r.numbers(node, f"{field_name}.orientation", 4)
            n = quaternion_norm((x, y, z, w))
            if abs(n - 1.0) > self.settings.quaternion_tolerance:
                self.r.fail(
                    node, f"{field_name}.orientation", f"not a unit quaternion (norm {n:.6g})"
                )
            return (x, y, z, w)
        if "yaw_deg" in fields:
            yaw = self.r.number(fields["yaw_deg"][1], f"{field_name}.yaw_deg")
            return yaw_quaternion(math.radians(yaw))
        return default

    def _pose(
        self,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        what: str | None,
        default_orientation: Quat = IDENTITY,
    ) -> Pose:
        """A pose spec; ``what``: the entity placed (for ``on``), None for an agent's body."""
        if isinstance(node, yaml.SequenceNode):
            return Pose(self.r.vec3(node, field_name), default_orientation)
        allowed = ("position", "orientation", "yaw_deg") + (("on", "at") if what else ())
        fields = self.r.mapping(node, field_name, optional=allowed)
        orientation = self._orientation(fields, field_name, default_orientation)
        if ("position" in fields) == ("on" in fields):
            reason = "give 'position' or 'on', one of them" if what else "missing 'position'"
            self.r.fail(node, field_name, reason)
        if "position" in fields:
            if "at" in fields:
                self.r.fail(fields["at"][0], f"{field_name}.at", "only with 'on'")
            return Pose(self.r.vec3(fields["position"][1], f"{field_name}.position"), orientation)
        assert what is not None
        return self._resting_on(fields, field_name, objects, what, orientation)

    def _resting_on(
        self,
        fields: Mapping[str, tuple[yaml.Node, yaml.Node]],
        field_name: str,
        objects: Mapping[str, Pose],
        what: str,
        orientation: Quat,
    ) -> Pose:
        on_node = fields["on"][1]
        support_id = self.r.identifier(on_node, f"{field_name}.on")
        if support_id == what:
            self.r.fail(on_node, f"{field_name}.on", f"{what} cannot rest on itself")
        support = self.entities.get(support_id)
        if support is None:
            self.r.fail(
                on_node,
                f"{field_name}.on",
                f"unknown entity {support_id!r}"
                + (" (define it before what rests on it)" if support_id not in objects else ""),
            )
        support_pose = objects.get(support_id)
        if support_pose is None:
            self.r.fail(on_node, f"{field_name}.on", f"{support_id} has no known pose to rest on")
        support_half = _half_extents_in_world(
            self._half_extents(support_id, support.shape, on_node, f"{field_name}.on"),
            support_pose.orientation,
        )
        entity = self.entities[what]
        own_half = _half_extents_in_world(
            self._half_extents(what, entity.shape, on_node, f"{field_name}.on"), orientation
        )
        sx, sy, sz = support_pose.position
        if "at" in fields:
            at_node = fields["at"][1]
            x, y = self.r.numbers(at_node, f"{field_name}.at", 2)
            if abs(x - sx) > support_half[0] + 1e-9 or abs(y - sy) > support_half[1] + 1e-9:
                self.r.fail(
                    at_node,
                    f"{field_name}.at",
                    f"[{x}, {y}] is not over {support_id}'s top "
                    f"(x {sx - support_half[0]:.3f} to {sx + support_half[0]:.3f}, "
                    f"y {sy - support_half[1]:.3f} to {sy + support_half[1]:.3f})",
                )
        else:
            x, y = sx, sy
        return Pose((x, y, sz + support_half[2] + own_half[2]), orientation)

    def _facts(self, ident: str, node: yaml.Node, field_name: str) -> tuple[str, ...]:
        facts: list[str] = []
        for key, (key_node, value_node) in self.r.mapping(node, field_name).items():
            sub = f"{field_name}.{key}"
            if not _PREDICATE.fullmatch(key):
                self.r.fail(key_node, sub, f"not a valid predicate: {key!r}")
            values = (
                self.r.sequence(value_node, sub)
                if isinstance(value_node, yaml.SequenceNode)
                else [value_node]
            )
            for i, item in enumerate(values):
                item_field = f"{sub}[{i}]" if len(values) > 1 else sub
                if not isinstance(item, yaml.ScalarNode) or item.tag.endswith(":null"):
                    self.r.fail(item, item_field, f"expected a value, got {self.r.kind(item)}")
                value: Any = item.value
                if item.style is None and item.tag.endswith((":int", ":float")):
                    value = self.r.number(item, item_field)
                    if item.tag.endswith(":int"):
                        value = int(value)
                elif item.style is None and item.value in ("true", "false"):
                    value = item.value == "true"
                facts.append(f"{ident} {key} {_literal(value)}")
        return tuple(facts)

    def _entity(self, node: yaml.Node, field_name: str, objects: dict[str, Pose]) -> None:
        fields = self.r.mapping(
            node,
            field_name,
            required=("id", "class", "shape"),
            optional=("pose", "movable", "container", "facts"),
        )
        ident = self._new_id(fields["id"][1], f"{field_name}.id")
        cls = self.r.identifier(fields["class"][1], f"{field_name}.class")
        shape = self._shape(fields["shape"][1], f"{field_name}.shape")
        movable = (
            self.r.boolean(fields["movable"][1], f"{field_name}.movable")
            if "movable" in fields
            else False
        )
        container: ContainerState | None = None
        if "container" in fields:
            container_node = fields["container"][1]
            text = self.r.string(container_node, f"{field_name}.container")
            try:
                container = ContainerState(text)
            except ValueError:
                self.r.fail(
                    container_node,
                    f"{field_name}.container",
                    f"expected open or closed, got {text!r}",
                )
        facts = (
            self._facts(ident, fields["facts"][1], f"{field_name}.facts")
            if "facts" in fields
            else ()
        )
        self.entities[ident] = Entity(ident, cls, shape, movable, container, facts)
        if "pose" in fields:
            objects[ident] = self._pose(fields["pose"][1], f"{field_name}.pose", objects, ident)

    def _agent(
        self,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        agents: dict[str, AgentState],
    ) -> None:
        fields = self.r.mapping(
            node,
            field_name,
            required=("id", "class"),
            optional=(
                "shape",
                "fov_deg",
                "range_m",
                "reach_m",
                "eye_height",
                "body",
                "head",
                "present",
            ),
        )
        ident = self._new_id(fields["id"][1], f"{field_name}.id")
        class_node = fields["class"][1]
        cls = self.r.string(class_node, f"{field_name}.class")
        if cls not in _EYE_HEIGHT:
            self.r.fail(class_node, f"{field_name}.class", f"expected Human or Robot, got {cls!r}")
        shape = (
            self._shape(fields["shape"][1], f"{field_name}.shape")
            if "shape" in fields
            else AgentSpec(ident, cls).shape
        )
        options: dict[str, float | None] = {"fov_deg": None, "range_m": None, "reach_m": None}
        for key in options:
            if key in fields:
                options[key] = self.r.number(fields[key][1], f"{field_name}.{key}", positive=True)
        fov = options["fov_deg"]
        if fov is not None and fov > 360.0:
            self.r.fail(fields["fov_deg"][1], f"{field_name}.fov_deg", f"more than 360: {fov}")
        self.agent_specs[ident] = AgentSpec(
            ident,
            cls,
            shape=shape,
            fov_deg=fov,
            range_m=options["range_m"],
            reach_m=options["reach_m"],
        )
        self.eye_heights[ident] = (
            self.r.number(fields["eye_height"][1], f"{field_name}.eye_height", positive=True)
            if "eye_height" in fields
            else _EYE_HEIGHT[cls]
        )
        if "body" in fields:
            agents[ident] = self._agent_state(
                ident, fields, field_name, None, objects, agents, node
            )
        else:
            for key in ("head", "present"):
                if key in fields:
                    self.r.fail(
                        fields[key][0], f"{field_name}.{key}", "an initial state needs a body"
                    )

    def _area(self, node: yaml.Node, field_name: str) -> None:
        fields = self.r.mapping(node, field_name, required=("id", "min", "max"))
        ident = self._new_id(fields["id"][1], f"{field_name}.id")
        low = self.r.vec3(fields["min"][1], f"{field_name}.min")
        high = self.r.vec3(fields["max"][1], f"{field_name}.max")
        for axis, (a, b) in zip("xyz", zip(low, high, strict=True), strict=True):
            if a >= b:
                self.r.fail(fields["max"][1], f"{field_name}.max", f"{axis} {b} is not above {a}")
        self.areas[ident] = Area(ident, low, high)

    # -- agents' states

    def _target_point(
        self,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        agents: Mapping[str, AgentState],
    ) -> Vec3:
        """``[x, y, z]`` or the id of an entity (its centre) or an agent (its eyes)."""
        if isinstance(node, yaml.SequenceNode):
            return self.r.vec3(node, field_name)
        ident = self.r.identifier(node, field_name)
        if ident in objects:
            return objects[ident].position
        if ident in agents:
            return agents[ident].head.position
        if ident in self.entities or ident in self.agent_specs:
            self.r.fail(node, field_name, f"the robot does not know where {ident} is")
        self.r.fail(node, field_name, f"unknown entity or agent {ident!r}")

    def _agent_state(
        self,
        ident: str,
        fields: Mapping[str, tuple[yaml.Node, yaml.Node]],
        field_name: str,
        previous: AgentState | None,
        objects: Mapping[str, Pose],
        agents: Mapping[str, AgentState],
        node: yaml.Node,
    ) -> AgentState:
        """An agent's state from ``body``, ``head``, ``present`` (each optional when there is a
        previous state to carry over)."""
        if "body" in fields:
            default = IDENTITY if previous is None else previous.body.orientation
            body = self._pose(fields["body"][1], f"{field_name}.body", objects, None, default)
        elif previous is not None:
            body = previous.body
        else:
            self.r.fail(node, field_name, f"{ident} has no state yet: give its body")
        moved = previous is None or "body" in fields
        if moved:
            x, y, _ = body.position
            head_position: Vec3 = (x, y, self.eye_heights[ident])
            head_orientation = body.orientation
        else:
            assert previous is not None
            head_position, head_orientation = previous.head.position, previous.head.orientation
        if "head" in fields:
            head_node = fields["head"][1]
            head_field = f"{field_name}.head"
            head = self.r.mapping(
                head_node, head_field, optional=("position", "look_at", "orientation", "yaw_deg")
            )
            if "position" in head:
                head_position = self.r.vec3(head["position"][1], f"{head_field}.position")
            if "look_at" in head:
                if "orientation" in head or "yaw_deg" in head:
                    self.r.fail(
                        head["look_at"][0],
                        head_field,
                        "give look_at, orientation or yaw_deg, only one",
                    )
                target_node = head["look_at"][1]
                target = self._target_point(target_node, f"{head_field}.look_at", objects, agents)
                try:
                    head_orientation = look_at(head_position, target)
                except ValueError:
                    self.r.fail(target_node, f"{head_field}.look_at", "the eyes are on the target")
            else:
                head_orientation = self._orientation(head, head_field, head_orientation)
        present = True if previous is None else previous.present
        if "present" in fields:
            present = self.r.boolean(fields["present"][1], f"{field_name}.present")
        return AgentState(body, Pose(head_position, head_orientation), present)

    # -- the story

    def _apply(self, frame: Frame, node: yaml.Node, field_name: str) -> None:
        assert self.scene is not None
        try:
            self.world = apply_frame(self.world, frame, self.scene, self.settings)
        except InvalidFrame as error:
            self.r.fail(node, field_name, f"the frame is refused: {error.message}")
        self.time = frame.time

    def _step(
        self, node: yaml.Node, field_name: str, initial: Frame | None, done: list[Step]
    ) -> Step:
        fields = self.r.mapping(
            node,
            field_name,
            required=("name",),
            optional=("description", "frame", "frames", "event", "events"),
        )
        name_node = fields["name"][1]
        name = self.r.string(name_node, f"{field_name}.name")
        if not name.strip():
            self.r.fail(name_node, f"{field_name}.name", "empty")
        if any(step.name == name for step in done):
            self.r.fail(name_node, f"{field_name}.name", f"another step is named {name!r}")
        description = (
            self.r.string(fields["description"][1], f"{field_name}.description")
            if "description" in fields
            else ""
        )
        given = [key for key in ("frame", "frames", "event", "events") if key in fields]
        if len(given) > 1:
            self.r.fail(
                fields[given[1]][0], field_name, f"give one of {', '.join(given)}, not several"
            )
        frames: list[Frame] = [] if initial is None else [initial]
        if given:
            key = given[0]
            value = fields[key][1]
            sub = f"{field_name}.{key}"
            if key == "frame":
                frames.append(self._raw_frame(value, sub))
            elif key == "event":
                frames.append(self._event(value, sub))
            else:
                items = self.r.sequence(value, sub)
                if not items:
                    self.r.fail(value, sub, "an empty list")
                for i, item in enumerate(items):
                    item_field = f"{sub}[{i}]"
                    if key == "frames":
                        frames.append(self._raw_frame(item, item_field))
                    else:
                        frames.append(self._event(item, item_field))
        elif initial is None:
            self.r.fail(node, field_name, "a step needs a frame, frames, an event or events")
        return Step(name, tuple(frames), description, node.start_mark.line + 1)

    def _next_time(self) -> float:
        return self.time + self.time_step

    def _raw_frame(self, node: yaml.Node, field_name: str) -> Frame:
        assert self.world is not None
        fields = self.r.mapping(node, field_name, optional=("time", "objects", "agents", "removed"))
        time = self._next_time()
        if "time" in fields:
            time_node = fields["time"][1]
            time = self.r.number(time_node, f"{field_name}.time")
            if time < self.time:
                self.r.fail(
                    time_node, f"{field_name}.time", f"goes back: {time} is before {self.time}"
                )
        objects: dict[str, Pose] = {}
        known = dict(self.world.objects)
        if "objects" in fields:
            sub = f"{field_name}.objects"
            for ident, (key_node, value_node) in self.r.mapping(fields["objects"][1], sub).items():
                item = f"{sub}.{ident}"
                self._known_entity(ident, key_node, item)
                previous = known.get(ident)
                default = IDENTITY if previous is None else previous.orientation
                pose = self._pose(value_node, item, known, ident, default)
                objects[ident] = pose
                known[ident] = pose
        agents: dict[str, AgentState] = {}
        if "agents" in fields:
            sub = f"{field_name}.agents"
            for ident, (key_node, value_node) in self.r.mapping(fields["agents"][1], sub).items():
                item = f"{sub}.{ident}"
                if ident not in self.agent_specs:
                    self.r.fail(key_node, item, self._unknown(ident, agent=True))
                state_fields = self.r.mapping(
                    value_node, item, optional=("body", "head", "present")
                )
                agents[ident] = self._agent_state(
                    ident,
                    state_fields,
                    item,
                    self.world.agents.get(ident),
                    known,
                    {**self.world.agents, **agents},
                    value_node,
                )
        removed: set[str] = set()
        if "removed" in fields:
            sub = f"{field_name}.removed"
            for i, item_node in enumerate(self.r.sequence(fields["removed"][1], sub)):
                ident = self.r.identifier(item_node, f"{sub}[{i}]")
                self._known_entity(ident, item_node, f"{sub}[{i}]")
                if ident in objects:
                    self.r.fail(item_node, f"{sub}[{i}]", f"{ident} is also in objects")
                removed.add(ident)
        frame = Frame(time=time, objects=objects, agents=agents, removed=frozenset(removed))
        self._apply(frame, node, field_name)
        return frame

    def _unknown(self, ident: str, agent: bool) -> str:
        if agent:
            if ident in self.entities:
                return f"{ident} is an entity, not an agent"
            return f"unknown agent {ident!r}"
        if ident in self.agent_specs:
            return f"{ident} is an agent, not an entity"
        return f"unknown entity {ident!r}"

    def _known_entity(self, ident: str, node: yaml.Node, field_name: str) -> Entity:
        entity = self.entities.get(ident)
        if entity is None:
            self.r.fail(node, field_name, self._unknown(ident, agent=False))
        return entity

    # -- events

    def _event(self, node: yaml.Node, field_name: str) -> Frame:
        assert self.world is not None
        extras: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        text_node = node
        text_field = field_name
        if isinstance(node, yaml.MappingNode):
            extras = self.r.mapping(
                node, field_name, required=("event",), optional=("to", "body", "head")
            )
            text_node = extras.pop("event")[1]
            text_field = f"{field_name}.event"
        text = self.r.string(text_node, text_field).strip()
        words = text.split(None, 2)
        if len(words) < 2:
            self.r.fail(text_node, text_field, f"expected 'AGENT verb ...', got {text!r}")
        agent_id, verb = words[0], words[1]
        if verb not in ("leaves", "returns", "moves", "looks", "loses", "waits"):
            self.r.fail(text_node, text_field, f"unknown verb {verb!r} (expected: {_VERBS})")
        if agent_id not in self.agent_specs:
            self.r.fail(text_node, text_field, self._unknown(agent_id, agent=True))
        allowed = {"returns": ("body", "head"), "moves": ("to",)}.get(verb, ())
        for key, (key_node, _) in extras.items():
            if key not in allowed:
                self.r.fail(key_node, f"{field_name}.{key}", f"not a field of '{verb}'")
        state = self.world.agents.get(agent_id)
        if state is None:
            self.r.fail(text_node, text_field, f"{agent_id} has no state yet (give its body)")
        event = _Event(
            agent_id,
            verb,
            words[2] if len(words) > 2 else "",
            state,
            extras,
            text_node,
            text_field,
            field_name,
            self._next_time(),
        )
        if verb in ("leaves", "returns"):
            frame = self._presence(event, node)
        elif verb == "moves":
            frame = self._move(event)
        elif verb == "looks":
            frame = self._look(event)
        elif verb == "waits":
            if event.rest:
                self.r.fail(event.node, event.field, "'waits' takes nothing after it")
            frame = Frame(time=event.time)
        else:
            frame = self._lose(event)
        self._apply(frame, node, field_name)
        return frame

    def _presence(self, event: _Event, node: yaml.Node) -> Frame:
        assert self.world is not None
        state = event.state
        if event.rest:
            self.r.fail(event.node, event.field, f"'{event.verb}' takes nothing after it")
        if event.verb == "leaves":
            if not state.present:
                self.r.fail(event.node, event.field, f"{event.agent} is already away")
            new_state = AgentState(state.body, state.head, False)
        else:
            if state.present:
                self.r.fail(event.node, event.field, f"{event.agent} is not away")
            new_state = self._agent_state(
                event.agent,
                event.extras,
                event.item_field,
                state,
                self.world.objects,
                self.world.agents,
                node,
            )
            new_state = AgentState(new_state.body, new_state.head, True)
        return Frame(time=event.time, agents={event.agent: new_state})

    def _look(self, event: _Event) -> Frame:
        if not event.rest.startswith("at ") or not event.rest[3:].strip():
            self.r.fail(event.node, event.field, "expected 'AGENT looks at TARGET'")
        target = self._inline_target(event.rest[3:].strip(), event.node, event.field)
        state = event.state
        try:
            orientation = look_at(state.head.position, target)
        except ValueError:
            self.r.fail(event.node, event.field, f"{event.agent}'s eyes are on the target")
        head = Pose(state.head.position, orientation)
        return Frame(
            time=event.time, agents={event.agent: AgentState(state.body, head, state.present)}
        )

    def _lose(self, event: _Event) -> Frame:
        assert self.world is not None and self.scene is not None
        if event.agent != self.scene.robot:
            self.r.fail(
                event.node,
                event.field,
                f"only the robot ({self.scene.robot}) loses track of objects",
            )
        lost = event.rest.strip()
        if not _ID.fullmatch(lost):
            self.r.fail(event.node, event.field, "expected 'ROBOT loses ENTITY'")
        self._known_entity(lost, event.node, event.field)
        if lost not in self.world.objects:
            self.r.fail(event.node, event.field, f"the robot does not know where {lost} is")
        return Frame(time=event.time, removed=frozenset({lost}))

    def _inline_target(self, text: str, node: yaml.Node, field_name: str) -> Vec3:
        """An entity's or agent's id, or ``[x, y, z]``, written inside an event's text."""
        assert self.world is not None
        if text.startswith("["):
            try:
                value = yaml.safe_load(text)
            except yaml.YAMLError:
                value = None
            if (
                not isinstance(value, list)
                or len(value) != 3
                or not all(
                    isinstance(c, int | float) and not isinstance(c, bool) and math.isfinite(c)
                    for c in value
                )
            ):
                self.r.fail(node, field_name, f"expected [x, y, z], got {text!r}")
            return (float(value[0]), float(value[1]), float(value[2]))
        if not _ID.fullmatch(text):
            self.r.fail(node, field_name, f"expected an id or [x, y, z], got {text!r}")
        if text in self.world.objects:
            return self.world.objects[text].position
        if text in self.world.agents:
            return self.world.agents[text].head.position
        if text in self.entities or text in self.agent_specs:
            self.r.fail(node, field_name, f"the robot does not know where {text} is")
        self.r.fail(node, field_name, f"unknown entity or agent {text!r}")

    def _move(self, event: _Event) -> Frame:
        assert self.world is not None
        agent_id, state, extras = event.agent, event.state, event.extras
        text_node, text_field = event.node, event.field
        parts = event.rest.split(None, 1)
        if not parts:
            self.r.fail(text_node, text_field, "expected 'AGENT moves ENTITY to [x, y, z]'")
        moved = parts[0]
        target_text = parts[1].strip() if len(parts) > 1 else ""
        entity = self._known_entity(moved, text_node, text_field)
        if not entity.movable:
            self.r.fail(text_node, text_field, f"{moved} is not movable")
        if not state.present:
            self.r.fail(text_node, text_field, f"{agent_id} is away: it cannot move anything")
        previous = self.world.objects.get(moved)
        default = IDENTITY if previous is None else previous.orientation
        if target_text and "to" in extras:
            self.r.fail(extras["to"][0], text_field, "the target is given twice")
        if "to" in extras:
            pose = self._pose(
                extras["to"][1],
                f"{event.item_field}.to",
                self.world.objects,
                moved,
                default,
            )
        elif target_text.startswith("to "):
            where = target_text[3:].strip()
            if not where.startswith("["):
                self.r.fail(
                    text_node, text_field, "'to' takes [x, y, z] here (or use the 'to' field)"
                )
            pose = Pose(self._inline_target(where, text_node, text_field), default)
        else:
            self.r.fail(text_node, text_field, "expected 'AGENT moves ENTITY to [x, y, z]'")
        return Frame(time=event.time, objects={moved: pose})
