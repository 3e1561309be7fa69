"""Every threshold of the geometry worker, with its unit, in one typed object.

Relations have hysteresis (:class:`Below`, :class:`Above`): a looser threshold to leave a
relation than to enter it, so that noisy perception does not make facts flap. The defaults
follow established situation-assessment systems (SPARK and its successors) where they give one.
"""

from __future__ import annotations

from dataclasses import dataclass

from contracts.chains import DEFAULT_DEPTH


@dataclass(frozen=True, slots=True)
class Below:
    """A relation that holds while a value is small enough (a distance, a gap, an angle):
    ``value <= enter`` to enter it, ``value <= leave`` (looser) to stay in it."""

    enter: float
    leave: float

    def __post_init__(self) -> None:
        if self.leave < self.enter:
            raise ValueError(f"leave ({self.leave}) must not be below enter ({self.enter})")

    def holds(self, value: float, held_before: bool) -> bool:
        return value <= (self.leave if held_before else self.enter)


@dataclass(frozen=True, slots=True)
class Above:
    """A relation that holds while a value is large enough (a share, a speed):
    ``value >= enter`` to enter it, ``value >= leave`` (looser) to stay in it."""

    enter: float
    leave: float

    def __post_init__(self) -> None:
        if self.leave > self.enter:
            raise ValueError(f"leave ({self.leave}) must not be above enter ({self.enter})")

    def holds(self, value: float, held_before: bool) -> bool:
        return value >= (self.leave if held_before else self.enter)


@dataclass(frozen=True, slots=True)
class GeometrySettings:
    # -- isOn: footprints overlap and the bottom of one rests on the top of the other
    #: vertical gap between the object's bottom and the support's top, metres
    on_gap_m: Below = Below(0.04, 0.08)
    #: how deep the object may sink into its support (penetration), metres
    on_penetration_m: float = 0.03
    #: the least share of the object's footprint that must overlap the support's (0 to 1)
    on_min_overlap: float = 0.3

    # -- isIn: footprint inside the container's, bottom between its bottom and top
    #: how far outside the container's footprint the object's footprint may stick out, metres
    in_margin_m: Below = Below(0.01, 0.03)

    # -- isNextTo: vertical overlap and a distance <= factor x the larger dimension, capped
    #: distance between the footprints' closest points, as a multiple of the larger dimension
    next_to_factor: float = 2.0
    #: the absolute cap on that distance, metres
    next_to_cap_m: Below = Below(0.30, 0.36)

    # -- directions relative to an agent: four 90-degree sectors around it
    #: the half-width of the front and back sectors, degrees (90 degrees sectors)
    sector_half_deg: float = 45.0
    #: how far past a sector's edge a direction is kept before it switches, degrees
    sector_hysteresis_deg: float = 5.0

    # -- perception
    #: full horizontal field of view of a person, degrees
    human_fov_deg: float = 120.0
    #: full horizontal field of view of the robot's cameras, degrees
    robot_fov_deg: float = 90.0
    #: full vertical field of view of every agent, degrees (generous: people tilt their head,
    #: and a robot's pan-tilt unit its cameras)
    vertical_fov_deg: float = 120.0
    #: how far an agent sees, metres
    view_range_m: float = 8.0
    #: sample points per object for occlusion rays (corners and centre of its box, at most)
    visibility_samples: int = 9
    #: the share of sample rays that must reach the object for it to be visible (0 to 1)
    visible_share: Above = Above(0.2, 0.1)
    #: looksAt: half-angle of the cone along the gaze, degrees
    look_cone_half_deg: Below = Below(10.0, 15.0)

    # -- action
    #: how far a person reaches from the body centre, metres
    human_reach_m: Below = Below(0.75, 0.85)
    #: how far the robot reaches, metres
    robot_reach_m: Below = Below(0.80, 0.90)
    #: isMoving: speed above which an object moves, metres per second
    moving_speed_m_s: Above = Above(0.05, 0.02)

    # -- beliefs: a believed pose this close to the robot's perceived one is the same place
    #: (Algorithm 2's distinct position is one that *differs* from the robot's: perception's
    #: noise, a few millimetres from one frame to the next, makes no false belief)
    #: how far the believed position may be from the robot's, metres
    same_place_m: float = 0.02
    #: how far the believed orientation may be turned from the robot's, degrees
    same_turn_deg: float = 5.0
    #: how many agents deep the chains of beliefs go (1: each human's own beliefs, Algorithm 2;
    #: 2: also what each believes each other agent believes, ``PATRICK~BOB``;
    #: :mod:`geometry.nested_beliefs`), in agents
    belief_depth: int = DEFAULT_DEPTH
    #: how far from the robot (body to body) a present agent hears what it says to another,
    #: metres: he overhears a public announcement (:mod:`geometry.announcements`)
    hearing_m: float = 5.0

    # -- input checks
    #: how far from 1 a quaternion's norm may be, before the frame is refused
    quaternion_tolerance: float = 1e-3
    #: how deep a scenario file's YAML may nest lists and mappings (its root is level 0):
    #: a file nested deeper is refused while it is read, before any reader's stack runs out
    scenario_max_depth: int = 64
    #: the largest scenario file read, bytes (a larger one is refused before it is parsed)
    scenario_max_bytes: int = 16 * 1024 * 1024
