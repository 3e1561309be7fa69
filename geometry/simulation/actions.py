"""Physical actions in scenario mode: what perception would report when an agent acts.

An executive runs a shared plan (``PATRICK go_to W_BOX``, ``PATRICK pick W_BOX``, ``PATRICK
throw W_BOX PINK_TRASHBIN``); in scenario mode nobody really moves, so :func:`perform` computes
the frames a perception system would report if the agent did, and the worker takes them like any
other frame: every model changes through the normal path (frames -> worker -> fact changes).

Pure: :func:`perform` is a function of the robot's world (the truth, in a simulation), the scene,
what each agent believes (a :class:`~geometry.types.BeliefState` from Algorithm 2, see
:class:`~worker.live.LiveWorker`), what each agent holds (:class:`Actors`), the request and the
settings; it returns the frames and the new :class:`Actors`, or raises
:class:`~geometry.exceptions.InvalidAction` (nothing to undo: it changes nothing).

The actions
-----------

``GO_TO(agent, object)``
    A human walks to where *it believes* the object is (its distinct position if it has one;
    else, if it knows the position, the robot's; an object it does not know the place of is
    refused: "PATRICK does not know where W_BOX is"). It stops at a standing spot outside the
    furniture: at the edge of the table (of whatever the object stands on, down to what stands
    on the floor) nearest to the believed position, ``comfortable_reach_m`` from it horizontally
    when the edge allows (never closer to the edge than its body's front plus
    ``standing_clearance_m``), where its body overlaps no furniture and no other agent. It faces
    the believed position, its head keeps its place on the body (its height too) and its gaze
    goes to that position. What it holds goes with it. One frame for the walk, then
    ``settle_frames`` frames standing there: Algorithm 2 computes an agent's facts before it
    checks whether the agent sees the place where it believes an object is, so what the agent
    notices on arrival (the object is not there) is in its model once the walk's answer is
    back. For an object on nothing (the floor), the spot is ``comfortable_reach_m`` from it, on
    the side the agent comes from (or the next free bearing around it); ``isReachableBy``
    measures from the body centre, so a standing person does not reach the floor. The robot
    does not walk (its base does not move in these scenes): refused.

``PICK(agent, object)``
    The object, where it really is, must be within the agent's reach: the distance from the body
    centre to the object's box at most the *enter* threshold of ``isReachableBy``
    (``human_reach_m``, ``robot_reach_m`` or the agent's own ``reach_m``, as in
    :mod:`geometry.relations.agent_relative`), so a pick succeeds where the fact would appear; a
    human who does not know where the object is does not pick it, reach or not (refused: "PATRICK
    does not know where B_BOX is"). It
    then leaves its support and is in the agent's hand: ``hand_gap_m`` in front of the body's front,
    at ``hand_height_m`` above the floor, turned with the body. One object at a time. Out of
    reach, the error says where the agent looked for it ("W_BOX is not within PATRICK's reach:
    PATRICK looked for it next to GREY_BOX").

``THROW(agent, object, container)``
    The agent holds the object; it goes into the container (an entity with ``container`` set,
    open, that the object fits in), resting on its bottom, centred: ``isIn`` holds. From where
    the agent stands (no walk).

``PLACE(agent, object, support)``
    The agent holds the object; it puts it down on the support's top (an entity that is not the
    object, not a container), at the point of that top nearest to the agent's body centre (the
    object wholly on it), turned with the body. That place must be within the agent's reach (as
    for a pick: where ``isReachableBy`` would hold) and free: the object there overlaps nothing
    else. From where the agent stands (no walk); the robot places as the humans do.

Frames follow the world's last one, ``time_step_s`` apart. Invalid requests (an unknown agent,
object or container, an absent agent, not holding, holding another, not a container, the robot
walking...) raise :class:`~geometry.exceptions.InvalidAction` naming the agent, the action and
the request's ``field`` at fault.

Holding is the simulation's state, not perception's: :func:`released` drops the holds that a
perception frame contradicts (the object reported somewhere else than the holder's hand, or
gone), so that a scripted frame that moves a held object takes it out of the hand.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from contracts.facts import Predicate
from geometry.exceptions import InvalidAction
from geometry.relations.spatial import place_all, spatial_facts
from geometry.scene import boxes
from geometry.scene.boxes import Box
from geometry.scene.meshes import mesh_data
from geometry.settings import GeometrySettings
from geometry.simulation.standing_spots import overlap, standing_pose
from geometry.transforms import look_at, to_local, to_world
from geometry.types import (
    AgentSpec,
    AgentState,
    BeliefState,
    ContainerState,
    Entity,
    Frame,
    MeshShape,
    Pose,
    Scene,
    Shape,
    Vec3,
    World,
)

__all__ = [
    "ActionKind",
    "ActionRequest",
    "ActionSettings",
    "Actors",
    "Outcome",
    "Search",
    "believed_pose",
    "hand_pose",
    "perform",
    "released",
    "shape_bounds",
]

#: how far (metres) a held object may be from its holder's hand before the hold is over
_IN_HAND_M = 1e-3

#: where a thing is, in words, by the first of these relations it has with the furniture
_PLACE_WORDS = (
    (Predicate.IS_NEXT_TO, "next to"),
    (Predicate.IS_IN, "in"),
    (Predicate.IS_ON, "on"),
)


class ActionKind(enum.Enum):
    GO_TO = "go_to"
    PICK = "pick"
    THROW = "throw"
    PLACE = "place"


@dataclass(frozen=True, slots=True)
class ActionRequest:
    """``agent`` does ``kind`` with ``object``; ``target``: THROW's container, PLACE's support
    (else ``None``)."""

    agent: str
    kind: ActionKind
    object: str
    target: str | None = None


@dataclass(frozen=True, slots=True)
class ActionSettings:
    """The simulated actions' constants (metres, seconds)."""

    #: between two simulated frames, and from the world's last frame to the first, seconds
    time_step_s: float = 1.0
    #: frames standing still after a walk (so that what the agent notices shows at once)
    settle_frames: int = 1
    #: the horizontal distance from the body centre to the object's centre a walk aims for,
    #: metres (well within a person's reach, ``GeometrySettings.human_reach_m``)
    comfortable_reach_m: float = 0.45
    #: the least gap between a standing body's front and the furniture's edge, metres
    standing_clearance_m: float = 0.05
    #: the gap between the body's front and a held object, metres
    hand_gap_m: float = 0.1
    #: the height of a held object's centre above the floor (z = 0), metres
    hand_height_m: float = 1.0
    #: the relations' thresholds (the reach of ``isReachableBy``)
    geometry: GeometrySettings = field(default_factory=GeometrySettings)

    def __post_init__(self) -> None:
        if not self.time_step_s > 0:
            raise ValueError(f"time_step_s must be positive, got {self.time_step_s}")
        if self.settle_frames < 0:
            raise ValueError(f"settle_frames must not be negative, got {self.settle_frames}")
        for name in ("comfortable_reach_m", "standing_clearance_m", "hand_gap_m"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must not be negative, got {getattr(self, name)}")


@dataclass(frozen=True, slots=True)
class Search:
    """Where an agent last walked to find an object, in words (``"next to GREY_BOX"``)."""

    object: str
    place: str


@dataclass(frozen=True, slots=True)
class Actors:
    """The simulation's state: what each agent holds (agent -> object), and the search of each
    agent's last walk (for the errors of a pick that follows it)."""

    holding: Mapping[str, str] = field(default_factory=dict)
    searches: Mapping[str, Search] = field(default_factory=dict)

    def holder_of(self, obj: str) -> str | None:
        return next((agent for agent, held in self.holding.items() if held == obj), None)


@dataclass(frozen=True, slots=True)
class Outcome:
    """What an action leads to: the frames perception would report, in order, and the new
    holdings."""

    frames: tuple[Frame, ...]
    actors: Actors


# -- shapes -------------------------------------------------------------------------------------


def shape_bounds(scene: Scene) -> dict[str, Box]:
    """The local bounds of every mesh-shaped entity and agent body of the scene (by id; box
    shapes need none): the ``bounds`` :func:`perform` takes."""
    shapes: list[tuple[str, Shape]] = [(e.id, e.shape) for e in scene.entities.values()]
    shapes += [(a.id, a.shape) for a in scene.agents.values()]
    out: dict[str, Box] = {}
    for ident, shape in shapes:
        if isinstance(shape, MeshShape):
            vertices = mesh_data(shape, ident).vertices
            lo, hi = vertices.min(axis=0).tolist(), vertices.max(axis=0).tolist()
            out[ident] = ((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))
    return out


def _world_box(ident: str, shape: Shape, pose: Pose, bounds: Mapping[str, Box]) -> Box:
    return boxes.world_aabb(pose, boxes.local_bounds(shape, ident, bounds))


# -- beliefs and holdings -----------------------------------------------------------------------


def believed_pose(beliefs: BeliefState, agent: str, obj: str, world: World) -> Pose | None:
    """Where ``agent`` believes ``obj`` is: its distinct position if it has one; else the
    robot's, if the agent knows the position; else ``None``. A static entity (not
    belief-tracked) is where the robot has it."""
    agent_beliefs = beliefs.agents.get(agent)
    belief = None if agent_beliefs is None else agent_beliefs.objects.get(obj)
    if belief is None:
        return world.objects.get(obj)
    if not belief.position_known:
        return None
    if belief.distinct_position is not None:
        return belief.distinct_position
    return world.objects.get(obj)


def hand_pose(
    body: Pose,
    spec: AgentSpec,
    held: Entity,
    settings: ActionSettings,
    bounds: Mapping[str, Box] | None = None,
) -> Pose:
    """Where a held object is: ``hand_gap_m`` in front of the body's front (along the body's
    +x, its heading), at ``hand_height_m``, turned with the body."""
    given = bounds or {}
    front = boxes.local_bounds(spec.shape, spec.id, given)[1][0]
    lo, hi = boxes.local_bounds(held.shape, held.id, given)
    ahead = front + settings.hand_gap_m + (hi[0] - lo[0]) / 2
    x, y, _ = to_world(body, (ahead, 0.0, 0.0))
    return Pose((x, y, settings.hand_height_m), body.orientation)


def released(
    actors: Actors,
    world: World,
    scene: Scene,
    settings: ActionSettings,
    bounds: Mapping[str, Box] | None = None,
) -> Actors:
    """``actors`` without the holds ``world`` contradicts: a held object perceived away from its
    holder's hand (or not located at all) is not held any more."""
    kept: dict[str, str] = {}
    for agent, obj in actors.holding.items():
        state, pose = world.agents.get(agent), world.objects.get(obj)
        if state is None or pose is None:
            continue
        hand = hand_pose(state.body, scene.agents[agent], scene.entities[obj], settings, bounds)
        if math.dist(hand.position, pose.position) <= _IN_HAND_M:
            kept[agent] = obj
    if len(kept) == len(actors.holding):
        return actors
    return replace(actors, holding=kept)


# -- one action ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Act:
    """One request and everything it is checked and simulated against."""

    request: ActionRequest
    world: World
    scene: Scene
    beliefs: BeliefState
    actors: Actors
    settings: ActionSettings
    bounds: Mapping[str, Box]

    def refuse(self, field_name: str, reason: str) -> InvalidAction:
        r = self.request
        what = " ".join(filter(None, (r.agent, r.kind.value, r.object, r.target)))
        return InvalidAction(
            f"{what}: {reason}", agent=r.agent, action=r.kind.value, field=field_name
        )

    def time(self, k: int) -> float:
        """The time of the ``k``-th frame of this action (from 1)."""
        return self.world.time + k * self.settings.time_step_s

    def actor(self) -> tuple[AgentSpec, AgentState]:
        """The agent, known and present."""
        agent = self.request.agent
        spec = self.scene.agents.get(agent)
        if spec is None:
            known = ", ".join(sorted(self.scene.agents))
            raise self.refuse("agent", f"no agent {agent!r} in the scene (its agents: {known})")
        state = self.world.agents.get(agent)
        if state is None or not state.present:
            raise self.refuse("agent", f"{agent} is not here: an agent away cannot act")
        return spec, state

    def entity(self, ident: str | None, field_name: str) -> Entity:
        entity = None if ident is None else self.scene.entities.get(ident)
        if entity is None:
            raise self.refuse(field_name, f"no entity {ident!r} in the scene")
        return entity

    def reach(self, spec: AgentSpec) -> float:
        """The distance within which ``isReachableBy`` appears for this agent, metres."""
        if spec.reach_m is not None:
            return spec.reach_m
        g = self.settings.geometry
        return (g.robot_reach_m if spec.cls == "Robot" else g.human_reach_m).enter

    def place_of(self, obj: str, pose: Pose) -> str:
        """Where ``obj`` at ``pose`` is, in words, by the furniture around it (``isNextTo``,
        else ``isIn``, else ``isOn``; the spatial rules of :mod:`geometry.relations.spatial`)."""
        poses = {e: p for e, p in self.world.objects.items() if not self.scene.entities[e].movable}
        poses[obj] = pose
        placed = place_all(self.scene.entities, poses, dict(self.bounds))
        facts = spatial_facts(placed, frozenset(), self.settings.geometry)
        related: dict[Predicate, list[str]] = {p: [] for p, _ in _PLACE_WORDS}
        for subject, predicate, other in sorted(facts):
            if obj in (subject, other) and predicate in related:
                related[predicate].append(other if subject == obj else subject)
        for predicate, words in _PLACE_WORDS:
            if related[predicate]:
                return f"{words} {' and '.join(related[predicate])}"
        x, y, z = pose.position
        return f"at ({x:.2f}, {y:.2f}, {z:.2f})"


def perform(
    world: World,
    scene: Scene,
    beliefs: BeliefState,
    actors: Actors,
    request: ActionRequest,
    settings: ActionSettings | None = None,
    bounds: Mapping[str, Box] | None = None,
) -> Outcome:
    """The frames perception would report if ``request`` were done, after ``world`` (the
    robot's, taken as the truth), with ``beliefs`` (what each agent believes: Algorithm 2's
    state) and ``actors`` (who holds what); and the new :class:`Actors`. ``bounds``: the local
    bounds of mesh shapes (:func:`shape_bounds`). Raises :class:`InvalidAction`."""
    act = _Act(request, world, scene, beliefs, actors, settings or ActionSettings(), bounds or {})
    targeted = (ActionKind.THROW, ActionKind.PLACE)
    if request.kind not in targeted and request.target is not None:
        raise act.refuse("target", f"only throw and place take a target, not {request.kind.value}")
    if request.kind is ActionKind.GO_TO:
        return _go_to(act)
    if request.kind is ActionKind.PICK:
        return _pick(act)
    if request.kind is ActionKind.PLACE:
        return _place(act)
    return _throw(act)


def _go_to(act: _Act) -> Outcome:
    agent, obj = act.request.agent, act.request.object
    spec, state = act.actor()
    if spec.cls == "Robot":
        raise act.refuse("action", f"{agent} cannot walk: the robot's base does not move")
    act.entity(obj, "object")
    held = act.actors.holding.get(agent)
    if held == obj:
        raise act.refuse("object", f"{agent} holds {obj}: it is already here")
    believed = believed_pose(act.beliefs, agent, obj, act.world)
    if believed is None:
        raise act.refuse("object", f"{agent} does not know where {obj} is")
    body = _standing_spot(act, spec, state, believed.position)
    offset = to_local(state.body, state.head.position)
    hx, hy, _ = to_world(body, offset)
    head_position = (hx, hy, state.head.position[2])
    try:
        gaze = look_at(head_position, believed.position)
    except ValueError:  # the eyes on the very point: keep the body's heading
        gaze = body.orientation
    moved = AgentState(body, Pose(head_position, gaze), True)
    objects: dict[str, Pose] = {}
    if held is not None:
        objects[held] = hand_pose(body, spec, act.scene.entities[held], act.settings, act.bounds)
    frames = [Frame(time=act.time(1), objects=objects, agents={agent: moved})]
    frames += [Frame(time=act.time(1 + k)) for k in range(1, act.settings.settle_frames + 1)]
    search = Search(obj, act.place_of(obj, believed))
    return Outcome(
        tuple(frames), replace(act.actors, searches={**act.actors.searches, agent: search})
    )


def _pick(act: _Act) -> Outcome:
    agent, obj = act.request.agent, act.request.object
    spec, state = act.actor()
    entity = act.entity(obj, "object")
    if not entity.movable:
        raise act.refuse("object", f"{obj} is not movable: it cannot be picked")
    held = act.actors.holding.get(agent)
    if held == obj:
        raise act.refuse("object", f"{agent} already holds {obj}")
    if held is not None:
        raise act.refuse("agent", f"{agent} already holds {held}: one object at a time")
    holder = act.actors.holder_of(obj)
    if holder is not None:
        raise act.refuse("object", f"{obj} is in {holder}'s hand")
    pose = act.world.objects.get(obj)
    if pose is None:
        raise act.refuse("object", f"the robot does not know where {obj} is: nothing to pick")
    if spec.cls != "Robot" and believed_pose(act.beliefs, agent, obj, act.world) is None:
        # within his reach or not, he does not know where to reach for it
        raise act.refuse("object", f"{agent} does not know where {obj} is")
    distance = boxes.point_box_distance(
        state.body.position, _world_box(obj, entity.shape, pose, act.bounds)
    )
    reach = act.reach(spec)
    if distance > reach:
        search = act.actors.searches.get(agent)
        looked = (
            f"{agent} looked for it {search.place}"
            if search is not None and search.object == obj
            else f"{agent} did not go to it"
        )
        raise InvalidAction(
            f"{obj} is not within {agent}'s reach: {looked} ({distance:.2f} m from {agent}, "
            f"who reaches {reach:.2f} m)",
            agent=agent,
            action=act.request.kind.value,
            field="object",
        )
    in_hand = hand_pose(state.body, spec, entity, act.settings, act.bounds)
    frame = Frame(time=act.time(1), objects={obj: in_hand})
    return Outcome((frame,), replace(act.actors, holding={**act.actors.holding, agent: obj}))


def _throw(act: _Act) -> Outcome:
    agent, obj = act.request.agent, act.request.object
    act.actor()
    entity = act.entity(obj, "object")
    held = act.actors.holding.get(agent)
    if held != obj:
        hands = "empty-handed" if held is None else f"holding {held}"
        raise act.refuse("object", f"{agent} does not hold {obj} ({agent} is {hands})")
    if act.request.target is None:
        raise act.refuse("target", "throw needs a target: the container to throw into")
    container = act.entity(act.request.target, "target")
    if container.container is None:
        raise act.refuse("target", f"{container.id} is not a container")
    if act.world.containers.get(container.id, container.container) is ContainerState.CLOSED:
        raise act.refuse("target", f"{container.id} is closed")
    where = act.world.objects.get(container.id)
    if where is None:
        raise act.refuse("target", f"the robot does not know where {container.id} is")
    lo, hi = _world_box(container.id, container.shape, where, act.bounds)
    own_lo, own_hi = boxes.local_bounds(entity.shape, entity.id, act.bounds)
    inside = Pose(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0), where.orientation)
    own = boxes.world_aabb(inside, (own_lo, own_hi))
    if any(own[1][k] - own[0][k] >= hi[k] - lo[k] for k in range(2)):
        raise act.refuse("target", f"{obj} does not fit in {container.id}")
    resting = Pose((inside.position[0], inside.position[1], lo[2] - own[0][2]), where.orientation)
    frame = Frame(time=act.time(1), objects={obj: resting})
    holding = {a: o for a, o in act.actors.holding.items() if a != agent}
    return Outcome((frame,), replace(act.actors, holding=holding))


def _place(act: _Act) -> Outcome:
    agent, obj = act.request.agent, act.request.object
    spec, state = act.actor()
    entity = act.entity(obj, "object")
    held = act.actors.holding.get(agent)
    if held != obj:
        hands = "empty-handed" if held is None else f"holding {held}"
        raise act.refuse("object", f"{agent} does not hold {obj} ({agent} is {hands})")
    if act.request.target is None:
        raise act.refuse("target", "place needs a target: what to put it on")
    support = act.entity(act.request.target, "target")
    if support.id == obj:
        raise act.refuse("target", f"{obj} cannot be put on itself")
    if support.container is not None:
        raise act.refuse("target", f"{support.id} is a container: throw into it")
    where = act.world.objects.get(support.id)
    if where is None:
        raise act.refuse("target", f"the robot does not know where {support.id} is")
    lo, hi = _world_box(support.id, support.shape, where, act.bounds)
    own_lo, own_hi = boxes.local_bounds(entity.shape, entity.id, act.bounds)
    turned = Pose((0.0, 0.0, 0.0), state.body.orientation)
    own = boxes.world_aabb(turned, (own_lo, own_hi))
    if any(own[1][k] - own[0][k] > hi[k] - lo[k] for k in range(2)):
        raise act.refuse("target", f"{obj} does not fit on {support.id}")
    body = state.body.position
    # the nearest point of the top where the whole object rests on it
    xy = [min(max(body[k], lo[k] - own[0][k]), hi[k] - own[1][k]) for k in range(2)]
    pose = Pose((xy[0], xy[1], hi[2] - own[0][2]), state.body.orientation)
    placed = _world_box(obj, entity.shape, pose, act.bounds)
    distance = boxes.point_box_distance(body, placed)
    reach = act.reach(spec)
    if distance > reach:
        raise act.refuse(
            "target",
            f"no place on {support.id} within {agent}'s reach (the nearest is {distance:.2f} m "
            f"from {agent}, who reaches {reach:.2f} m)",
        )
    for other, other_pose in act.world.objects.items():
        if other in (obj, support.id):
            continue
        shape = act.scene.entities[other].shape
        if overlap(placed, _world_box(other, shape, other_pose, act.bounds)):
            raise act.refuse(
                "target", f"the place on {support.id} within reach is taken by {other}"
            )
    frame = Frame(time=act.time(1), objects={obj: pose})
    holding = {a: o for a, o in act.actors.holding.items() if a != agent}
    return Outcome((frame,), replace(act.actors, holding=holding))


# -- where to stand -----------------------------------------------------------------------------


def _standing_spot(act: _Act, spec: AgentSpec, state: AgentState, target: Vec3) -> Pose:
    """The body's pose at the first free standing spot near ``target``, facing it
    (:mod:`geometry.simulation.standing_spots`)."""
    furniture = [
        _world_box(ident, act.scene.entities[ident].shape, pose, act.bounds)
        for ident, pose in act.world.objects.items()
        if not act.scene.entities[ident].movable
    ]
    people = [
        _world_box(other, act.scene.agents[other].shape, s.body, act.bounds)
        for other, s in act.world.agents.items()
        if other != spec.id and s.present
    ]
    pose = standing_pose(
        target,
        boxes.local_bounds(spec.shape, spec.id, act.bounds),
        state.body.position,
        furniture,
        people,
        act.settings.comfortable_reach_m,
        act.settings.standing_clearance_m,
    )
    if pose is None:
        where = f"where {spec.id} believes {act.request.object} is"
        raise act.refuse("object", f"no free place to stand near {where}")
    return pose
