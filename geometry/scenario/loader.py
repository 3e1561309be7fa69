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
      - name: lid
        events:
          - PATRICK closes BIN               # and PATRICK opens BIN
      - name: raw_lid
        frame: {containers: {BIN: open}}     # a raw frame may open or close containers too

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
  z]`` (turns the head's gaze to the target, the head does not move); ``AGENT opens CONTAINER``
  / ``AGENT closes CONTAINER`` (who does it must be present; an open container shows what is
  in it to whoever sees over its rim, a closed one hides it); ``ROBOT loses ENTITY``
  (perception reports it gone: the robot no longer knows where it is); ``AGENT waits`` (a frame
  where nothing changes: time passes). Who moves must be present, what is moved must be
  movable.
- **a raw frame**: ``time`` (optional), ``objects`` (id: pose), ``agents`` (id: ``body``,
  ``head``, ``present``, each optional: what is omitted is carried over), ``removed`` (ids),
  ``containers`` (id: ``open`` or ``closed``).

Every frame is checked as the worker would check it (:func:`geometry.scene.frames.validate_frame`).

What no part of a file may be, refused before the parts are read: not UTF-8 text, larger than
:attr:`~geometry.settings.GeometrySettings.scenario_max_bytes`, lists and mappings nested deeper
than :attr:`~geometry.settings.GeometrySettings.scenario_max_depth`, a text or a key holding a
character YAML does not allow in a file (only an escape can write one: a lone surrogate
``"\\ud800"``, a control character ``"\\0"``). A number is a finite double: ``.nan``, ``.inf`` and
integers past about 1.8e308 are refused where they stand.

The reading, one concept a module: :mod:`geometry.scenario.yaml_nodes` (typed access to the YAML
nodes, the errors' file, line and field), :mod:`geometry.scenario.scene` (entities, agents, areas,
shapes, facts), :mod:`geometry.scenario.poses` (poses, placements ``on:`` / ``at:``, agents'
states), :mod:`geometry.scenario.story` (steps, raw frames, timing) and
:mod:`geometry.scenario.events` (the events' verbs).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from geometry.scenario.scene import SceneReader
from geometry.scenario.story import Step, StoryReader
from geometry.scenario.yaml_nodes import NodeReader
from geometry.settings import GeometrySettings
from geometry.types import Frame, Scene, World

__all__ = [
    "SCENARIOS_DIR",
    "Scenario",
    "Step",
    "load_scenario",
    "paper_scenario",
    "shipped_scenario",
]

#: the scenarios shipped with the package (the paper's figures)
SCENARIOS_DIR = Path(__file__).resolve().parent / "shipped"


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


def shipped_scenario(name: str) -> Path | None:
    """The shipped scenario file a bare name (``paper-fig1``: no folder, no suffix) names, if
    there is one; ``None`` otherwise."""
    if Path(name).parent != Path():
        return None
    candidate = SCENARIOS_DIR / f"{name}.yaml"
    return candidate if candidate.is_file() else None


def paper_scenario(name: str, settings: GeometrySettings | None = None) -> Scenario:
    """One of the shipped scenarios by its name: ``"paper-fig1"``, ``"paper-fig2"``..."""
    return load_scenario(SCENARIOS_DIR / f"{name}.yaml", settings)


def load_scenario(path: str | Path, settings: GeometrySettings | None = None) -> Scenario:
    """Read a scenario file (see the module's documentation for the format)."""
    path = Path(path)
    settings = settings or GeometrySettings()
    nodes = NodeReader(path, settings)
    top = nodes.mapping(
        nodes.compose(),
        "",
        required=("entities", "agents", "steps"),
        optional=("name", "description", "time_step", "areas"),
    )
    name = nodes.string(top["name"][1], "name") if "name" in top else path.stem
    description = nodes.string(top["description"][1], "description") if "description" in top else ""
    time_step = 1.0
    if "time_step" in top:
        time_step = nodes.number(top["time_step"][1], "time_step", positive=True)
    reader = SceneReader(nodes, settings)
    scene, initial = reader.read(
        top["entities"][1], top["agents"][1], top["areas"][1] if "areas" in top else None
    )
    steps, worlds = StoryReader(reader, scene, settings, time_step).read(top["steps"][1], initial)
    return Scenario(
        path=path,
        name=name,
        scene=scene,
        steps=tuple(steps),
        description=description,
        worlds=worlds,
    )
