"""A scenario's story events, each one frame: ``AGENT leaves``, ``AGENT moves ENTITY to ...``,
``AGENT opens BIN``.

:class:`EventReader` turns one event of a step (the short form, a text, or the long form, a
mapping with ``event:`` and the verb's fields) into the :class:`~geometry.types.Frame` it
stands for, given the robot's world before it; :mod:`geometry.scenario.loader` documents the verbs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import yaml

from geometry.scenario.scene import SceneReader
from geometry.scenario.yaml_nodes import IDENTIFIER, Fields, shown
from geometry.transforms import look_at
from geometry.types import IDENTITY, AgentState, ContainerState, Frame, Pose, Vec3, World

__all__ = ["EventReader"]

_VERBS = "leaves, returns, moves, looks at, opens, closes, loses, waits"
#: the fields of an event's long form, besides ``event``, by verb
_VERB_FIELDS = {"returns": ("body", "head"), "moves": ("to",)}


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
    #: the robot's world before the event
    world: World


class EventReader:
    """Reads events against the scene ``scene`` read, whose robot is ``robot``."""

    def __init__(self, scene: SceneReader, robot: str) -> None:
        self.nodes = scene.nodes
        self.scene = scene
        self.poses = scene.poses
        self.robot = robot

    def frame(self, node: yaml.Node, field_name: str, world: World, time: float) -> Frame:
        """The frame, at ``time``, of the event ``node`` in the world ``world``."""
        event = self._parse(node, field_name, world, time)
        if event.verb in ("leaves", "returns"):
            return self._presence(event, node)
        if event.verb == "moves":
            return self._move(event)
        if event.verb == "looks":
            return self._look(event)
        if event.verb in ("opens", "closes"):
            return self._open_or_close(event)
        if event.verb == "waits":
            if event.rest:
                self.nodes.fail(event.node, event.field, "'waits' takes nothing after it")
            return Frame(time=event.time)
        return self._lose(event)

    def _parse(self, node: yaml.Node, field_name: str, world: World, time: float) -> _Event:
        r = self.nodes
        extras: Fields = {}
        text_node = node
        text_field = field_name
        if isinstance(node, yaml.MappingNode):
            extras = r.mapping(
                node, field_name, required=("event",), optional=("to", "body", "head")
            )
            text_node = extras.pop("event")[1]
            text_field = f"{field_name}.event"
        text = r.string(text_node, text_field).strip()
        words = text.split(None, 2)
        if len(words) < 2:
            r.fail(text_node, text_field, f"expected 'AGENT verb ...', got {shown(text)}")
        agent_id, verb = words[0], words[1]
        if verb not in ("leaves", "returns", "moves", "looks", "opens", "closes", "loses", "waits"):
            r.fail(text_node, text_field, f"unknown verb {shown(verb)} (expected: {_VERBS})")
        if agent_id not in self.scene.agents:
            r.fail(text_node, text_field, self.scene.unknown(agent_id, agent=True))
        allowed = _VERB_FIELDS.get(verb, ())
        for key, (key_node, _) in extras.items():
            if key not in allowed:
                r.fail(key_node, f"{field_name}.{key}", f"not a field of '{verb}'")
        state = world.agents.get(agent_id)
        if state is None:
            r.fail(text_node, text_field, f"{agent_id} has no state yet (give its body)")
        rest = words[2] if len(words) > 2 else ""
        return _Event(
            agent_id, verb, rest, state, extras, text_node, text_field, field_name, time, world
        )

    # -- the verbs

    def _presence(self, event: _Event, node: yaml.Node) -> Frame:
        """``leaves`` / ``returns`` (with, in the long form, a new ``body`` and ``head``)."""
        r = self.nodes
        state = event.state
        if event.rest:
            r.fail(event.node, event.field, f"'{event.verb}' takes nothing after it")
        if event.verb == "leaves":
            if not state.present:
                r.fail(event.node, event.field, f"{event.agent} is already away")
            new_state = AgentState(state.body, state.head, False)
        else:
            if state.present:
                r.fail(event.node, event.field, f"{event.agent} is not away")
            new_state = self.poses.agent_state(
                event.agent,
                event.extras,
                event.item_field,
                state,
                event.world.objects,
                event.world.agents,
                node,
            )
            new_state = AgentState(new_state.body, new_state.head, True)
        return Frame(time=event.time, agents={event.agent: new_state})

    def _look(self, event: _Event) -> Frame:
        """``looks at TARGET``: the gaze turns, the head does not move."""
        if not event.rest.startswith("at ") or not event.rest[3:].strip():
            self.nodes.fail(event.node, event.field, "expected 'AGENT looks at TARGET'")
        target = self._inline_target(event.rest[3:].strip(), event)
        state = event.state
        try:
            orientation = look_at(state.head.position, target)
        except ValueError:
            self.nodes.fail(event.node, event.field, f"{event.agent}'s eyes are on the target")
        head = Pose(state.head.position, orientation)
        return Frame(
            time=event.time, agents={event.agent: AgentState(state.body, head, state.present)}
        )

    def _open_or_close(self, event: _Event) -> Frame:
        """``opens CONTAINER`` / ``closes CONTAINER``: who does it must be present; the
        container must be one, and not already in that state."""
        r = self.nodes
        ident = event.rest.strip()
        if not IDENTIFIER.fullmatch(ident):
            r.fail(event.node, event.field, f"expected 'AGENT {event.verb} CONTAINER'")
        entity = self.scene.known_entity(ident, event.node, event.field)
        if entity.container is None:
            r.fail(event.node, event.field, f"{ident} is not a container")
        if not event.state.present:
            r.fail(event.node, event.field, f"{event.agent} is away: it cannot open or close it")
        state = event.world.containers.get(ident, entity.container)
        wanted = ContainerState.OPEN if event.verb == "opens" else ContainerState.CLOSED
        if state is wanted:
            r.fail(event.node, event.field, f"{ident} is already {wanted.value}")
        return Frame(time=event.time, containers={ident: wanted})

    def _lose(self, event: _Event) -> Frame:
        """``ROBOT loses ENTITY``: perception reports it gone."""
        r = self.nodes
        if event.agent != self.robot:
            r.fail(
                event.node,
                event.field,
                f"only the robot ({self.robot}) loses track of objects",
            )
        lost = event.rest.strip()
        if not IDENTIFIER.fullmatch(lost):
            r.fail(event.node, event.field, "expected 'ROBOT loses ENTITY'")
        self.scene.known_entity(lost, event.node, event.field)
        if lost not in event.world.objects:
            r.fail(event.node, event.field, f"the robot does not know where {lost} is")
        return Frame(time=event.time, removed=frozenset({lost}))

    def _move(self, event: _Event) -> Frame:
        """``moves ENTITY to [x, y, z]``, or in the long form ``to:`` any pose."""
        r = self.nodes
        agent_id, state, extras = event.agent, event.state, event.extras
        text_node, text_field = event.node, event.field
        parts = event.rest.split(None, 1)
        if not parts:
            r.fail(text_node, text_field, "expected 'AGENT moves ENTITY to [x, y, z]'")
        moved = parts[0]
        target_text = parts[1].strip() if len(parts) > 1 else ""
        entity = self.scene.known_entity(moved, text_node, text_field)
        if not entity.movable:
            r.fail(text_node, text_field, f"{moved} is not movable")
        if not state.present:
            r.fail(text_node, text_field, f"{agent_id} is away: it cannot move anything")
        previous = event.world.objects.get(moved)
        default = IDENTITY if previous is None else previous.orientation
        if target_text and "to" in extras:
            r.fail(extras["to"][0], text_field, "the target is given twice")
        if "to" in extras:
            to_field = f"{event.item_field}.to"
            pose = self.poses.pose(extras["to"][1], to_field, event.world.objects, moved, default)
        elif target_text.startswith("to "):
            where = target_text[3:].strip()
            if not where.startswith("["):
                r.fail(text_node, text_field, "'to' takes [x, y, z] here (or use the 'to' field)")
            pose = Pose(self._inline_target(where, event), default)
        else:
            r.fail(text_node, text_field, "expected 'AGENT moves ENTITY to [x, y, z]'")
        return Frame(time=event.time, objects={moved: pose})

    def _inline_target(self, text: str, event: _Event) -> Vec3:
        """An entity's or agent's id, or ``[x, y, z]``, written inside an event's text."""
        node, field_name = event.node, event.field
        if text.startswith("["):
            return self.nodes.inline_vec3(text, node, field_name)
        if not IDENTIFIER.fullmatch(text):
            self.nodes.fail(node, field_name, f"expected an id or [x, y, z], got {shown(text)}")
        world = event.world
        return self.poses.position_of(text, node, field_name, world.objects, world.agents)
