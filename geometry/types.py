"""The geometry worker's shared types: the scene, perception frames, placements, beliefs, facts.

Conventions (SI units, right-handed, z up):

- positions in metres, in the world frame;
- orientations as unit quaternions ``(x, y, z, w)``;
- a shape is placed by its pose at the centre of its axis-aligned bounding box in its own frame;
- an agent's gaze is the +x axis of its head pose (y to its left, z up).

Everything here is immutable: the belief algorithm and the fact computation are pure functions
of these values.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from contracts.facts import ModelFact

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

IDENTITY: Quat = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True, slots=True)
class Pose:
    position: Vec3
    orientation: Quat = IDENTITY


@dataclass(frozen=True, slots=True)
class BoxShape:
    """An axis-aligned box (in the entity's frame), ``size`` = (length x, width y, height z)."""

    size: Vec3


@dataclass(frozen=True, slots=True)
class MeshShape:
    """A mesh file (glTF, OBJ, STL; read through trimesh), scaled, centred on its bounds."""

    path: Path
    scale: float = 1.0


Shape = BoxShape | MeshShape


class ContainerState(enum.Enum):
    OPEN = "open"
    CLOSED = "closed"


@dataclass(frozen=True, slots=True)
class Entity:
    """A thing in the scene: furniture (static) or a small object (movable, belief-tracked)."""

    id: str
    #: its class in the ontology: ``Table``, ``Box``, ``Trashbin``...
    cls: str
    shape: Shape
    movable: bool
    #: ``None`` for what is not a container, else its state at the start (frames may open or
    #: close it): an open container shows what is in it, a closed one hides it
    container: ContainerState | None = None
    #: further static statements about it, ORO syntax (``W_BOX hasColor "white"``)
    facts: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class AgentSpec:
    """A human or a robot: what does not change from frame to frame."""

    id: str
    #: ``Human`` or ``Robot``
    cls: str
    #: the body, for occlusion and for directions (a box around the person)
    shape: Shape = field(default_factory=lambda: BoxShape((0.4, 0.5, 1.75)))
    #: full horizontal field of view, in degrees (``None``: the settings' default)
    fov_deg: float | None = None
    #: how far the agent sees, in metres (``None``: the settings' default)
    range_m: float | None = None
    #: how far the agent reaches from its body centre, in metres (``None``: the default)
    reach_m: float | None = None


@dataclass(frozen=True, slots=True)
class Area:
    """A region (a room): an axis-aligned box in the world frame."""

    id: str
    min_corner: Vec3
    max_corner: Vec3


@dataclass(frozen=True, slots=True)
class Scene:
    """What the worker knows a priori: entities, agents, areas, and which agent is the robot."""

    entities: Mapping[str, Entity]
    agents: Mapping[str, AgentSpec]
    robot: str
    areas: Mapping[str, Area] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class AgentState:
    """An agent as perception reports it in one frame."""

    body: Pose
    #: eye position and gaze (+x of its frame)
    head: Pose
    present: bool = True


@dataclass(frozen=True, slots=True)
class Frame:
    """One time-stamped perception report.

    ``objects``: the poses of the entities perceived in this frame (an entity not listed keeps
    the pose last perceived; one never perceived is unknown to the robot). ``agents``: the
    agents' states (an agent not listed keeps its last state). ``removed``: entities perception
    reports as gone from where they were, with no new pose (the robot no longer knows where they
    are). ``containers``: the containers perception reports opened or closed (one not listed
    keeps its state: :mod:`geometry.scene.containers`).
    """

    time: float
    objects: Mapping[str, Pose] = field(default_factory=dict)
    agents: Mapping[str, AgentState] = field(default_factory=dict)
    removed: frozenset[str] = frozenset()
    containers: Mapping[str, ContainerState] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class World:
    """The robot's view after a frame: where it believes each entity is, and each agent."""

    time: float
    #: entity id -> pose; an entity the robot does not know the position of is absent
    objects: Mapping[str, Pose]
    agents: Mapping[str, AgentState]
    #: the containers' states frames reported; a container absent from it is in the state the
    #: scene declares (:func:`geometry.scene.containers.states`)
    containers: Mapping[str, ContainerState] = field(default_factory=dict)


# -- beliefs (the paper's variables, per agent and per movable object) -------------------------


@dataclass(frozen=True, slots=True)
class ObjectBelief:
    """``agent.positionKnown(object)`` and ``agent.distinctPosition(object)``.

    ``hasDistinctPosition`` is ``distinct_position is not None``.
    """

    position_known: bool = True
    distinct_position: Pose | None = None

    @property
    def has_distinct_position(self) -> bool:
        return self.distinct_position is not None


@dataclass(frozen=True, slots=True)
class AgentBeliefs:
    """One agent's beliefs about the movable objects, and its presence last frame."""

    present: bool
    objects: Mapping[str, ObjectBelief]
    #: the movable objects this agent has ever seen
    seen: frozenset[str] = frozenset()


@dataclass(frozen=True, slots=True)
class BeliefState:
    """Every agent's beliefs (the robot's too, under ``scene.robot``: it knows where an object
    is exactly when the world has a pose for it); the input and output of the belief algorithm."""

    agents: Mapping[str, AgentBeliefs]


# -- facts ---------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class FactChanges:
    """What one model gains and loses between two frames (facts as values:
    :mod:`contracts.facts`)."""

    added: frozenset[ModelFact] = frozenset()
    removed: frozenset[ModelFact] = frozenset()

    def __bool__(self) -> bool:
        return bool(self.added or self.removed)
