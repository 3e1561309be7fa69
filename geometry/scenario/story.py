"""A scenario file's story: its steps, each a list of raw frames or events, and their timing.

:class:`StoryReader` reads the ``steps`` list that :mod:`geometry.scenario.loader` documents into
:class:`Step`\\ s. It plays every frame on the robot's world as it goes
(:func:`geometry.scene.frames.apply_frame`, the worker's own checks), so that a frame refused names
its line, an event reads the world it changes, and each step's world is known.
"""

from __future__ import annotations

from dataclasses import dataclass

import yaml

from geometry.exceptions import InvalidFrame
from geometry.scenario.events import EventReader
from geometry.scenario.scene import SceneReader
from geometry.scenario.yaml_nodes import Fields, shown, subfield
from geometry.scene.frames import apply_frame
from geometry.settings import GeometrySettings
from geometry.types import IDENTITY, AgentState, ContainerState, Frame, Pose, Scene, World

__all__ = ["Step", "StoryReader"]

_STEP_CONTENTS = ("frame", "frames", "event", "events")


@dataclass(frozen=True, slots=True)
class Step:
    """A named point in the story: the frames that lead to it, in order."""

    name: str
    frames: tuple[Frame, ...]
    description: str = ""
    #: the step's line in the file (1-based)
    line: int | None = None


class StoryReader:
    """Reads the story of ``scene`` (as ``reader`` read it), a frame every ``time_step``
    seconds unless a raw frame gives its time."""

    def __init__(
        self,
        reader: SceneReader,
        scene: Scene,
        settings: GeometrySettings,
        time_step: float,
    ) -> None:
        self.nodes = reader.nodes
        self.reader = reader
        self.poses = reader.poses
        self.scene = scene
        self.settings = settings
        self.time_step = time_step
        self.events = EventReader(reader, scene.robot)
        self._world: World | None = None
        #: the names of the steps read so far
        self._names: set[str] = set()
        self.time = 0.0

    @property
    def world(self) -> World:
        """The robot's world after the last frame read (the initial frame comes first)."""
        assert self._world is not None
        return self._world

    def read(self, steps: yaml.Node, initial: Frame) -> tuple[list[Step], dict[str, World]]:
        """The steps, ``initial`` (the scene's frame) first, and the world after each."""
        step_nodes = self.nodes.sequence(steps, "steps")
        if not step_nodes:
            self.nodes.fail(steps, "steps", "a scenario needs at least one step")
        self._apply(initial, steps, "steps")
        done: list[Step] = []
        worlds: dict[str, World] = {}
        for i, node in enumerate(step_nodes):
            step = self._step(node, f"steps[{i}]", initial if i == 0 else None)
            done.append(step)
            worlds[step.name] = self.world
        return done, worlds

    # -- timing: every frame goes through the worker's checks

    def _apply(self, frame: Frame, node: yaml.Node, field_name: str) -> None:
        try:
            self._world = apply_frame(self._world, frame, self.scene, self.settings)
        except InvalidFrame as error:
            self.nodes.fail(node, field_name, f"the frame is refused: {error.message}")
        self.time = frame.time

    def _next_time(self) -> float:
        return self.time + self.time_step

    # -- steps

    def _step(self, node: yaml.Node, field_name: str, initial: Frame | None) -> Step:
        r = self.nodes
        fields = r.mapping(
            node, field_name, required=("name",), optional=("description", *_STEP_CONTENTS)
        )
        name_node = fields["name"][1]
        name = r.string(name_node, f"{field_name}.name")
        if not name.strip():
            r.fail(name_node, f"{field_name}.name", "empty")
        if name in self._names:
            r.fail(name_node, f"{field_name}.name", f"another step is named {shown(name)}")
        self._names.add(name)
        description = (
            r.string(fields["description"][1], f"{field_name}.description")
            if "description" in fields
            else ""
        )
        given = [key for key in _STEP_CONTENTS if key in fields]
        if len(given) > 1:
            r.fail(fields[given[1]][0], field_name, f"give one of {', '.join(given)}, not several")
        frames: list[Frame] = [] if initial is None else [initial]
        if given:
            frames.extend(self._step_frames(given[0], fields[given[0]][1], field_name))
        elif initial is None:
            r.fail(node, field_name, "a step needs a frame, frames, an event or events")
        return Step(name, tuple(frames), description, node.start_mark.line + 1)

    def _step_frames(self, key: str, value: yaml.Node, field_name: str) -> list[Frame]:
        """The frames of a step's ``key``: ``frame``, ``frames``, ``event`` or ``events``."""
        sub = f"{field_name}.{key}"
        if key in ("frame", "event"):
            return [self._frame_or_event(key == "frame", value, sub)]
        items = self.nodes.sequence(value, sub)
        if not items:
            self.nodes.fail(value, sub, "an empty list")
        return [
            self._frame_or_event(key == "frames", item, f"{sub}[{i}]")
            for i, item in enumerate(items)
        ]

    def _frame_or_event(self, raw: bool, node: yaml.Node, field_name: str) -> Frame:
        if raw:
            frame = self._raw_frame(node, field_name)
        else:
            frame = self.events.frame(node, field_name, self.world, self._next_time())
        self._apply(frame, node, field_name)
        return frame

    # -- raw frames

    def _raw_frame(self, node: yaml.Node, field_name: str) -> Frame:
        fields = self.nodes.mapping(
            node, field_name, optional=("time", "objects", "agents", "removed", "containers")
        )
        time = self._frame_time(fields, field_name)
        known = dict(self.world.objects)
        objects = self._frame_objects(fields, field_name, known)
        agents = self._frame_agents(fields, field_name, known)
        removed = self._frame_removed(fields, field_name, objects)
        containers = self._frame_containers(fields, field_name)
        return Frame(
            time=time,
            objects=objects,
            agents=agents,
            removed=frozenset(removed),
            containers=containers,
        )

    def _frame_time(self, fields: Fields, field_name: str) -> float:
        if "time" not in fields:
            return self._next_time()
        time_node = fields["time"][1]
        time = self.nodes.number(time_node, f"{field_name}.time")
        if time < self.time:
            self.nodes.fail(
                time_node, f"{field_name}.time", f"goes back: {time} is before {self.time}"
            )
        return time

    def _frame_objects(
        self, fields: Fields, field_name: str, known: dict[str, Pose]
    ) -> dict[str, Pose]:
        """``objects``, id: pose; ``known``: the poses so far, updated."""
        objects: dict[str, Pose] = {}
        if "objects" not in fields:
            return objects
        sub = f"{field_name}.objects"
        for ident, (key_node, value_node) in self.nodes.mapping(fields["objects"][1], sub).items():
            item = subfield(sub, ident)
            self.reader.known_entity(ident, key_node, item)
            previous = known.get(ident)
            default = IDENTITY if previous is None else previous.orientation
            pose = self.poses.pose(value_node, item, known, ident, default)
            objects[ident] = pose
            known[ident] = pose
        return objects

    def _frame_agents(
        self, fields: Fields, field_name: str, known: dict[str, Pose]
    ) -> dict[str, AgentState]:
        """``agents``, id: ``body``, ``head``, ``present`` (what is omitted is carried over)."""
        agents: dict[str, AgentState] = {}
        if "agents" not in fields:
            return agents
        r = self.nodes
        sub = f"{field_name}.agents"
        for ident, (key_node, value_node) in r.mapping(fields["agents"][1], sub).items():
            item = subfield(sub, ident)
            if ident not in self.reader.agents:
                r.fail(key_node, item, self.reader.unknown(ident, agent=True))
            state_fields = r.mapping(value_node, item, optional=("body", "head", "present"))
            agents[ident] = self.poses.agent_state(
                ident,
                state_fields,
                item,
                self.world.agents.get(ident),
                known,
                {**self.world.agents, **agents},
                value_node,
            )
        return agents

    def _frame_containers(self, fields: Fields, field_name: str) -> dict[str, ContainerState]:
        """``containers``, id: ``open`` or ``closed``."""
        containers: dict[str, ContainerState] = {}
        if "containers" not in fields:
            return containers
        r = self.nodes
        sub = f"{field_name}.containers"
        for ident, (key_node, value_node) in r.mapping(fields["containers"][1], sub).items():
            item = subfield(sub, ident)
            entity = self.reader.known_entity(ident, key_node, item)
            if entity.container is None:
                r.fail(key_node, item, f"{ident} is not a container")
            containers[ident] = self.reader.container_state(value_node, item)
        return containers

    def _frame_removed(self, fields: Fields, field_name: str, objects: dict[str, Pose]) -> set[str]:
        removed: set[str] = set()
        if "removed" not in fields:
            return removed
        r = self.nodes
        sub = f"{field_name}.removed"
        for i, item_node in enumerate(r.sequence(fields["removed"][1], sub)):
            ident = r.identifier(item_node, f"{sub}[{i}]")
            self.reader.known_entity(ident, item_node, f"{sub}[{i}]")
            if ident in objects:
                r.fail(item_node, f"{sub}[{i}]", f"{ident} is also in objects")
            removed.add(ident)
        return removed
