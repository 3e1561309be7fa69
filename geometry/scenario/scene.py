"""A scenario file's scene: its entities, agents and areas, and the initial frame they give.

:class:`SceneReader` reads the ``entities``, ``agents`` and ``areas`` lists that
:mod:`geometry.scenario.loader` documents into a :class:`~geometry.types.Scene` and the frame at
time 0 (the initial poses and agents' states, read by :class:`~geometry.scenario.poses.PoseReader`),
and then answers the story's questions about the ids declared.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import yaml

from geometry.scenario.poses import PoseReader
from geometry.scenario.yaml_nodes import INT_TAG, Fields, NodeReader, shown, subfield
from geometry.settings import GeometrySettings
from geometry.types import (
    AgentSpec,
    AgentState,
    Area,
    BoxShape,
    ContainerState,
    Entity,
    Frame,
    MeshShape,
    Pose,
    Scene,
    Shape,
)

__all__ = ["SceneReader"]

_PREDICATE = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*(:[A-Za-z_][A-Za-z0-9_\-]*)?")
#: an agent's eyes above the ground by default, by its class (the classes allowed)
_EYE_HEIGHT = {"Human": 1.6, "Robot": 1.2}
#: what a statement's string literal escapes (Turtle's: no raw quote, backslash or line break)
_ESCAPES = str.maketrans({"\\": "\\\\", '"': '\\"', "\n": "\\n", "\r": "\\r", "\t": "\\t"})
_AGENT_FIELDS = ("shape", "fov_deg", "range_m", "reach_m", "eye_height", "body", "head", "present")


def _literal(value: Any) -> str:
    """A fact's value as a statement's object: a quoted text, or a number or boolean."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    return '"' + str(value).translate(_ESCAPES) + '"'


class SceneReader:
    """Reads the scene of the file ``nodes`` reads; keeps what it declared, by id."""

    def __init__(self, nodes: NodeReader, settings: GeometrySettings) -> None:
        self.nodes = nodes
        self.entities: dict[str, Entity] = {}
        self.agents: dict[str, AgentSpec] = {}
        self.eye_heights: dict[str, float] = {}
        self.areas: dict[str, Area] = {}
        self.poses = PoseReader(nodes, settings, self.entities, self.agents, self.eye_heights)

    def read(
        self, entities: yaml.Node, agents: yaml.Node, areas: yaml.Node | None
    ) -> tuple[Scene, Frame]:
        """The scene from its three lists (``areas`` optional), and its initial frame."""
        r = self.nodes
        initial_objects: dict[str, Pose] = {}
        for i, node in enumerate(r.sequence(entities, "entities")):
            self._entity(node, f"entities[{i}]", initial_objects)
        initial_agents: dict[str, AgentState] = {}
        for i, node in enumerate(r.sequence(agents, "agents")):
            self._agent(node, f"agents[{i}]", initial_objects, initial_agents)
        if areas is not None:
            for i, node in enumerate(r.sequence(areas, "areas")):
                self._area(node, f"areas[{i}]")
        robots = [a.id for a in self.agents.values() if a.cls == "Robot"]
        if len(robots) != 1:
            r.fail(agents, "agents", f"expected exactly one Robot agent, found {len(robots)}")
        scene = Scene(
            entities=dict(self.entities),
            agents=dict(self.agents),
            robot=robots[0],
            areas=dict(self.areas),
        )
        return scene, Frame(time=0.0, objects=initial_objects, agents=initial_agents)

    # -- what the story asks about ids

    def unknown(self, ident: str, agent: bool) -> str:
        """Why ``ident`` is not an agent (``agent``) or not an entity: the error's reason."""
        if agent:
            if ident in self.entities:
                return f"{ident} is an entity, not an agent"
            return f"unknown agent {shown(ident)}"
        if ident in self.agents:
            return f"{ident} is an agent, not an entity"
        return f"unknown entity {shown(ident)}"

    def known_entity(self, ident: str, node: yaml.Node, field_name: str) -> Entity:
        entity = self.entities.get(ident)
        if entity is None:
            self.nodes.fail(node, field_name, self.unknown(ident, agent=False))
        return entity

    # -- the declarations

    def _new_id(self, node: yaml.Node, field_name: str) -> str:
        ident = self.nodes.identifier(node, field_name)
        if ident in self.entities or ident in self.agents or ident in self.areas:
            self.nodes.fail(node, field_name, f"the id {shown(ident)} is already used")
        return ident

    def _entity(self, node: yaml.Node, field_name: str, objects: dict[str, Pose]) -> None:
        r = self.nodes
        fields = r.mapping(
            node,
            field_name,
            required=("id", "class", "shape"),
            optional=("pose", "movable", "container", "facts"),
        )
        ident = self._new_id(fields["id"][1], f"{field_name}.id")
        cls = r.identifier(fields["class"][1], f"{field_name}.class")
        shape = self._shape(fields["shape"][1], f"{field_name}.shape")
        movable = (
            r.boolean(fields["movable"][1], f"{field_name}.movable")
            if "movable" in fields
            else False
        )
        container = (
            self.container_state(fields["container"][1], f"{field_name}.container")
            if "container" in fields
            else None
        )
        facts = (
            self._facts(ident, fields["facts"][1], f"{field_name}.facts")
            if "facts" in fields
            else ()
        )
        self.entities[ident] = Entity(ident, cls, shape, movable, container, facts)
        if "pose" in fields:
            pose = self.poses.pose(fields["pose"][1], f"{field_name}.pose", objects, ident)
            objects[ident] = pose

    def container_state(self, node: yaml.Node, field_name: str) -> ContainerState:
        """A container's state: ``open`` or ``closed``."""
        text = self.nodes.string(node, field_name)
        try:
            return ContainerState(text)
        except ValueError:
            self.nodes.fail(node, field_name, f"expected open or closed, got {shown(text)}")

    def _shape(self, node: yaml.Node, field_name: str) -> Shape:
        r = self.nodes
        fields = r.mapping(node, field_name, optional=("box", "mesh", "scale"))
        if ("box" in fields) == ("mesh" in fields):
            r.fail(node, field_name, "give exactly one of 'box' or 'mesh'")
        if "box" in fields:
            if "scale" in fields:
                r.fail(fields["scale"][0], f"{field_name}.scale", "only for a mesh")
            box_node = fields["box"][1]
            size = r.vec3(box_node, f"{field_name}.box")
            for i, value in enumerate(size):
                if value <= 0.0:
                    r.fail(box_node, f"{field_name}.box[{i}]", f"must be positive: {value}")
            return BoxShape(size)
        mesh_node = fields["mesh"][1]
        relative = r.string(mesh_node, f"{field_name}.mesh")
        if "\x00" in relative:
            r.fail(mesh_node, f"{field_name}.mesh", f"not a file name: {shown(relative)}")
        try:
            mesh_path = (r.path.parent / relative).resolve()
            found = mesh_path.is_file()
        except OSError as error:
            r.fail(mesh_node, f"{field_name}.mesh", f"cannot read {shown(relative)}: {error}")
        if not found:
            r.fail(mesh_node, f"{field_name}.mesh", f"no such file: {mesh_path}")
        scale = 1.0
        if "scale" in fields:
            scale = r.number(fields["scale"][1], f"{field_name}.scale", positive=True)
        return MeshShape(mesh_path, scale)

    def _facts(self, ident: str, node: yaml.Node, field_name: str) -> tuple[str, ...]:
        r = self.nodes
        facts: list[str] = []
        for key, (key_node, value_node) in r.mapping(node, field_name).items():
            sub = subfield(field_name, key)
            if not _PREDICATE.fullmatch(key):
                r.fail(key_node, sub, f"not a valid predicate: {shown(key)}")
            values = (
                r.sequence(value_node, sub)
                if isinstance(value_node, yaml.SequenceNode)
                else [value_node]
            )
            for i, item in enumerate(values):
                item_field = f"{sub}[{i}]" if len(values) > 1 else sub
                facts.append(f"{ident} {key} {_literal(self._fact_value(item, item_field))}")
        return tuple(facts)

    def _fact_value(self, item: yaml.Node, field_name: str) -> Any:
        """A fact's value: an unquoted number or boolean is one, anything else a text."""
        r = self.nodes
        if not isinstance(item, yaml.ScalarNode) or item.tag == "tag:yaml.org,2002:null":
            r.fail(item, field_name, f"expected a value, got {r.kind(item)}")
        if item.style is None and item.tag in (INT_TAG, "tag:yaml.org,2002:float"):
            number = r.number(item, field_name)  # a finite double: an integer exactly
            return int(r.scalar(item)) if item.tag == INT_TAG else number
        if item.style is None and item.value in ("true", "false"):
            return item.value == "true"
        return item.value

    def _agent(
        self,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        agents: dict[str, AgentState],
    ) -> None:
        r = self.nodes
        fields = r.mapping(node, field_name, required=("id", "class"), optional=_AGENT_FIELDS)
        ident = self._new_id(fields["id"][1], f"{field_name}.id")
        spec = self._agent_spec(ident, fields, field_name)
        self.agents[ident] = spec
        self.eye_heights[ident] = (
            r.number(fields["eye_height"][1], f"{field_name}.eye_height", positive=True)
            if "eye_height" in fields
            else _EYE_HEIGHT[spec.cls]
        )
        if "body" in fields:
            agents[ident] = self.poses.agent_state(
                ident, fields, field_name, None, objects, agents, node
            )
            return
        for key in ("head", "present"):
            if key in fields:
                r.fail(fields[key][0], f"{field_name}.{key}", "an initial state needs a body")

    def _agent_spec(self, ident: str, fields: Fields, field_name: str) -> AgentSpec:
        """An agent's ``class``, ``shape``, and its ``fov_deg``, ``range_m``, ``reach_m``."""
        r = self.nodes
        class_node = fields["class"][1]
        cls = r.string(class_node, f"{field_name}.class")
        if cls not in _EYE_HEIGHT:
            r.fail(class_node, f"{field_name}.class", f"expected Human or Robot, got {shown(cls)}")
        shape = (
            self._shape(fields["shape"][1], f"{field_name}.shape")
            if "shape" in fields
            else AgentSpec(ident, cls).shape
        )
        options: dict[str, float | None] = {"fov_deg": None, "range_m": None, "reach_m": None}
        for key in options:
            if key in fields:
                options[key] = r.number(fields[key][1], f"{field_name}.{key}", positive=True)
        fov = options["fov_deg"]
        if fov is not None and fov > 360.0:
            r.fail(fields["fov_deg"][1], f"{field_name}.fov_deg", f"more than 360: {fov}")
        return AgentSpec(
            ident,
            cls,
            shape=shape,
            fov_deg=fov,
            range_m=options["range_m"],
            reach_m=options["reach_m"],
        )

    def _area(self, node: yaml.Node, field_name: str) -> None:
        r = self.nodes
        fields = r.mapping(node, field_name, required=("id", "min", "max"))
        ident = self._new_id(fields["id"][1], f"{field_name}.id")
        low = r.vec3(fields["min"][1], f"{field_name}.min")
        high = r.vec3(fields["max"][1], f"{field_name}.max")
        for axis, (a, b) in zip("xyz", zip(low, high, strict=True), strict=True):
            if a >= b:
                r.fail(fields["max"][1], f"{field_name}.max", f"{axis} {b} is not above {a}")
        self.areas[ident] = Area(ident, low, high)
