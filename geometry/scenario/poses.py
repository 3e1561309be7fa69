"""Where things are in a scenario file: poses, placements ``on:`` / ``at:``, agents' states.

A :class:`PoseReader` reads, for :mod:`geometry.scenario.scene` and
:mod:`geometry.scenario.story`, the pose forms that :mod:`geometry.scenario.loader` documents:
``[x, y, z]``, ``{position, orientation | yaw_deg}``, an object resting ``on`` a support ``at``
``[x, y]`` (its height from both bounding boxes), and an agent's ``body`` / ``head`` /
``present``, where a head's gaze may ``look_at`` an entity, an agent or a point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import trimesh
import yaml

from geometry.scenario.yaml_nodes import NodeReader, shown
from geometry.settings import GeometrySettings
from geometry.transforms import look_at, quaternion_norm, rotation_matrix, yaw_quaternion
from geometry.types import (
    IDENTITY,
    AgentSpec,
    AgentState,
    BoxShape,
    Entity,
    Pose,
    Quat,
    Shape,
    Vec3,
)

__all__ = ["PoseReader", "half_extents_in_world"]

_Fields = Mapping[str, tuple[yaml.Node, yaml.Node]]


def half_extents_in_world(half: Vec3, orientation: Quat) -> Vec3:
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


class PoseReader:
    """Poses and agents' states; ``entities``, ``agents`` and ``eye_heights`` are the scene's
    declarations so far (read, not copied: they grow as the scene is read)."""

    def __init__(
        self,
        nodes: NodeReader,
        settings: GeometrySettings,
        entities: Mapping[str, Entity],
        agents: Mapping[str, AgentSpec],
        eye_heights: Mapping[str, float],
    ) -> None:
        self.nodes = nodes
        self.settings = settings
        self._entities = entities
        self._agents = agents
        self._eye_heights = eye_heights
        self._extents_cache: dict[str, Vec3] = {}

    # -- poses

    def orientation(self, fields: _Fields, field_name: str, default: Quat) -> Quat:
        """``orientation: [x, y, z, w]`` or ``yaw_deg``, at most one; ``default`` without."""
        r = self.nodes
        if "orientation" in fields and "yaw_deg" in fields:
            r.fail(fields["yaw_deg"][0], field_name, "give orientation or yaw_deg, not both")
        if "orientation" in fields:
            node = fields["orientation"][1]
            x, y, z, w = r.numbers(node, f"{field_name}.orientation", 4)
            n = quaternion_norm((x, y, z, w))
            if abs(n - 1.0) > self.settings.quaternion_tolerance:
                r.fail(node, f"{field_name}.orientation", f"not a unit quaternion (norm {n:.6g})")
            return (x, y, z, w)
        if "yaw_deg" in fields:
            yaw = r.number(fields["yaw_deg"][1], f"{field_name}.yaw_deg")
            return yaw_quaternion(math.radians(yaw))
        return default

    def pose(
        self,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        what: str | None,
        default_orientation: Quat = IDENTITY,
    ) -> Pose:
        """A pose spec; ``what``: the entity placed (for ``on``), None for an agent's body;
        ``objects``: the poses known so far (the supports)."""
        r = self.nodes
        if isinstance(node, yaml.SequenceNode):
            return Pose(r.vec3(node, field_name), default_orientation)
        allowed = ("position", "orientation", "yaw_deg") + (("on", "at") if what else ())
        fields = r.mapping(node, field_name, optional=allowed)
        orientation = self.orientation(fields, field_name, default_orientation)
        if ("position" in fields) == ("on" in fields):
            reason = "give 'position' or 'on', one of them" if what else "missing 'position'"
            r.fail(node, field_name, reason)
        if "position" in fields:
            if "at" in fields:
                r.fail(fields["at"][0], f"{field_name}.at", "only with 'on'")
            return Pose(r.vec3(fields["position"][1], f"{field_name}.position"), orientation)
        assert what is not None
        return self._resting_on(fields, field_name, objects, what, orientation)

    # -- placements: on a support, at [x, y] over its top

    def _resting_on(
        self,
        fields: _Fields,
        field_name: str,
        objects: Mapping[str, Pose],
        what: str,
        orientation: Quat,
    ) -> Pose:
        on_node = fields["on"][1]
        support_id, support_pose, support_half = self._support(
            on_node, f"{field_name}.on", objects, what
        )
        entity = self._entities[what]
        own_half = half_extents_in_world(
            self._half_extents(what, entity.shape, on_node, f"{field_name}.on"), orientation
        )
        sx, sy, sz = support_pose.position
        if "at" in fields:
            at_node = fields["at"][1]
            x, y = self.nodes.numbers(at_node, f"{field_name}.at", 2)
            if abs(x - sx) > support_half[0] + 1e-9 or abs(y - sy) > support_half[1] + 1e-9:
                self.nodes.fail(
                    at_node,
                    f"{field_name}.at",
                    f"[{x}, {y}] is not over {support_id}'s top "
                    f"(x {sx - support_half[0]:.3f} to {sx + support_half[0]:.3f}, "
                    f"y {sy - support_half[1]:.3f} to {sy + support_half[1]:.3f})",
                )
        else:
            x, y = sx, sy
        return Pose((x, y, sz + support_half[2] + own_half[2]), orientation)

    def _support(
        self, on_node: yaml.Node, on_field: str, objects: Mapping[str, Pose], what: str
    ) -> tuple[str, Pose, Vec3]:
        """What ``on`` names: its id, its pose and its half extents along the world's axes."""
        r = self.nodes
        support_id = r.identifier(on_node, on_field)
        if support_id == what:
            r.fail(on_node, on_field, f"{what} cannot rest on itself")
        support = self._entities.get(support_id)
        if support is None:
            r.fail(
                on_node,
                on_field,
                f"unknown entity {shown(support_id)}"
                + (" (define it before what rests on it)" if support_id not in objects else ""),
            )
        support_pose = objects.get(support_id)
        if support_pose is None:
            r.fail(on_node, on_field, f"{support_id} has no known pose to rest on")
        support_half = half_extents_in_world(
            self._half_extents(support_id, support.shape, on_node, on_field),
            support_pose.orientation,
        )
        return support_id, support_pose, support_half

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
                self.nodes.fail(node, field_name, f"cannot read the mesh {shape.path}: {error}")
        half = (sx / 2.0, sy / 2.0, sz / 2.0)
        self._extents_cache[ident] = half
        return half

    # -- targets: where an id is

    def target_point(
        self,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        agents: Mapping[str, AgentState],
    ) -> Vec3:
        """``[x, y, z]`` or the id of an entity (its centre) or an agent (its eyes)."""
        if isinstance(node, yaml.SequenceNode):
            return self.nodes.vec3(node, field_name)
        ident = self.nodes.identifier(node, field_name)
        return self.position_of(ident, node, field_name, objects, agents)

    def position_of(
        self,
        ident: str,
        node: yaml.Node,
        field_name: str,
        objects: Mapping[str, Pose],
        agents: Mapping[str, AgentState],
    ) -> Vec3:
        """An entity's centre or an agent's eyes, in ``objects`` / ``agents``."""
        if ident in objects:
            return objects[ident].position
        if ident in agents:
            return agents[ident].head.position
        if ident in self._entities or ident in self._agents:
            self.nodes.fail(node, field_name, f"the robot does not know where {ident} is")
        self.nodes.fail(node, field_name, f"unknown entity or agent {shown(ident)}")

    # -- agents' states

    def agent_state(
        self,
        ident: str,
        fields: _Fields,
        field_name: str,
        previous: AgentState | None,
        objects: Mapping[str, Pose],
        agents: Mapping[str, AgentState],
        node: yaml.Node,
    ) -> AgentState:
        """An agent's state from ``body``, ``head``, ``present`` (each optional when there is a
        previous state to carry over)."""
        r = self.nodes
        if "body" in fields:
            default = IDENTITY if previous is None else previous.body.orientation
            body = self.pose(fields["body"][1], f"{field_name}.body", objects, None, default)
        elif previous is not None:
            body = previous.body
        else:
            r.fail(node, field_name, f"{ident} has no state yet: give its body")
        if previous is None or "body" in fields:
            x, y, _ = body.position
            head = Pose((x, y, self._eye_heights[ident]), body.orientation)
        else:
            head = Pose(previous.head.position, previous.head.orientation)
        if "head" in fields:
            head = self._head(fields["head"][1], f"{field_name}.head", head, objects, agents)
        present = True if previous is None else previous.present
        if "present" in fields:
            present = r.boolean(fields["present"][1], f"{field_name}.present")
        return AgentState(body, head, present)

    def _head(
        self,
        node: yaml.Node,
        field_name: str,
        default: Pose,
        objects: Mapping[str, Pose],
        agents: Mapping[str, AgentState],
    ) -> Pose:
        """A ``head``: its ``position`` and its gaze, each defaulting to ``default``'s."""
        r = self.nodes
        head = r.mapping(
            node, field_name, optional=("position", "look_at", "orientation", "yaw_deg")
        )
        position = default.position
        if "position" in head:
            position = r.vec3(head["position"][1], f"{field_name}.position")
        if "look_at" not in head:
            return Pose(position, self.orientation(head, field_name, default.orientation))
        if "orientation" in head or "yaw_deg" in head:
            r.fail(head["look_at"][0], field_name, "give look_at, orientation or yaw_deg, only one")
        target_node = head["look_at"][1]
        target = self.target_point(target_node, f"{field_name}.look_at", objects, agents)
        try:
            return Pose(position, look_at(position, target))
        except ValueError:
            r.fail(target_node, f"{field_name}.look_at", "the eyes are on the target")
