"""The belief algorithm: the paper's Algorithm 2 (``computeFactsWithDistinctBeliefs``), as a pure
function of the previous belief state and the robot's new view of the world.

Perception is injected (:class:`Perception`): the algorithm only ever asks "would this agent see
that object if it were at that pose, with the other objects there". Facts are computed outside,
from the :class:`AgentView` each present agent gets.

One call of :func:`update_beliefs` is one pass of Algorithm 2, for every non-robot agent of the
scene and every movable entity (``Entity.movable``: the small objects the paper tracks):

- ``hasJustDisappeared`` (present last frame, not now): ``saveCurrentSharedPositions``, every
  object the agent knows and shares gets the robot's current pose as its distinct position;
- else, present: ``hasJustAppeared`` (absent last frame) → ``previouslyUnseenAreUnknown``; then
  every object with a distinct position, or whose position the agent doesn't know, that the agent
  sees at the robot's position is shared again (``deleteDistinctPosition``,
  ``positionKnown := true``); then ``setDistinctPositionsInModel``;
- present: ``computeFacts`` (here: the returned view), then every object with a distinct position
  that the agent could see at that position is one he now knows he doesn't know
  (``positionKnown := false``, ``deleteDistinctPosition``).

Representation (see :mod:`geometry.types`):

- ``robot.positionKnown(o)`` is ``o in World.objects``. The robot has its own entry in
  :class:`BeliefState` (under ``Scene.robot``): ``position_known`` mirrors ``World.objects``, it
  never has a distinct position, and its ``seen`` is every movable object it has ever located
  (so that an object it has lost is one it *knows* it doesn't know). With it, the paper's table
  is a lookup in one structure.
- ``agent.positionKnown(o)`` / ``agent.distinctPosition(o)``: :class:`ObjectBelief`.
  ``hasDistinctPosition`` is ``distinct_position is not None``.
- The agent's believed position of ``o``: its distinct position if it has one; else, if it knows
  the position, the robot's (``World.objects[o]``); else none.
- The table's fourth case, "Patrick believes a position the robot doesn't know"
  (``robot.positionKnown = false``, ``patrick.positionKnown = true``, no distinct position), is
  taken literally: the robot does not know what Patrick believes either, so the object has no
  placement in Patrick's view and is not in his ``unknown`` (he is not known not to know): no
  facts about it in his model. It arises when the robot loses an object while Patrick is present
  (by the paper's assumption Patrick saw what happened to it). When the robot locates it again
  Patrick shares the new position (same assumption).
- A *distinct* position is one that differs from the robot's (the variable's definition): for an
  agent present in the frame, a stored distinct position at the robot's current pose (up to
  perception's noise: :func:`same_place`, ``settings.same_place_m`` and ``same_turn_deg``) is
  dropped (he shares it) right after the ``isSeenAtRobotPosition`` step. This only happens when
  an agent returns and the object did not move while he was away (or only by perception's
  noise) but he can't see it: his placement is the same (to within the noise) either way, and
  he then follows the object's later moves like every present agent. An *absent* agent's
  distinct position is the snapshot taken when he left: it may equal the robot's pose while
  nobody has moved the object (it has to be stored, the robot's pose may change before he comes
  back).
- "Seen" (for ``previouslyUnseenAreUnknown``): an object the agent sees at the robot's position,
  in any frame where he is present (and one he is told about, :func:`tell`).
- Initially (:func:`initial_beliefs`) no agent is present, knows or has seen anything: an agent
  present in the first frame just appeared, and knows what he sees.

The order of the last check: the paper computes an agent's facts *before* checking whether he
can see the place where he believes an object is. So the view returned for a frame holds the
placements used for ``computeFacts`` (the object still at its distinct position), and the state
holds the variables *after* that check: the change (the object now unknown to him) shows in the
next frame's view, or at once with :func:`agent_view` on the returned state.

Occluders: the robot-position checks run with the 3D model at the robot's positions
(``World.objects``); the distinct-position check with the model as ``setDistinctPositionsInModel``
leaves it (the robot's positions, overridden by the agent's distinct ones; objects the agent
doesn't know are still in the 3D model, at the robot's positions).

One agent's step (:func:`believe`) reads the believer's world from a :class:`ParentFrame`:
the robot's (:func:`robot_frame`) here; a chain's, for the chains one agent longer, in
:mod:`geometry.nested_beliefs`, which runs the same step at every depth. In the robot's frame,
"the robot's position" and "the agent shares it" are the paper's; in a chain's, they are where
the parent chain believes the object is and the parent's belief (which the agent comes to share,
true or false).

Not modelled: areas (an agent present in another room does not notice what happens in this one).
``AgentState`` has no area: a caller that wants it reports such an agent as not present.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Protocol

from geometry.exceptions import GeometryError
from geometry.settings import GeometrySettings
from geometry.transforms import distance
from geometry.types import (
    AgentBeliefs,
    AgentState,
    BeliefState,
    ObjectBelief,
    Pose,
    Scene,
    World,
)

__all__ = [
    "SHARED",
    "AgentView",
    "Algorithm",
    "BeliefUpdate",
    "ParentFrame",
    "Perception",
    "agent_view",
    "belief_view",
    "believe",
    "believed_placements",
    "initial_beliefs",
    "robot_frame",
    "same_place",
    "tell",
    "told_beliefs",
    "update_beliefs",
]

_SHARED = ObjectBelief(position_known=True, distinct_position=None)
#: The belief of a believer who shares its parent's position of an object (the robot's, at depth
#: 1): one object, which the algorithm's steps recognise by identity.
SHARED = _SHARED
_UNKNOWN = ObjectBelief(position_known=False, distinct_position=None)


class Perception(Protocol):
    def sees_at(
        self,
        agent: str,
        state: AgentState,
        obj: str,
        pose: Pose,
        placements: Mapping[str, Pose],
    ) -> bool:
        """Whether the agent, in that state, would see object ``obj`` if it were at ``pose``,
        with the other objects at ``placements`` (occluders). The algorithm always passes
        ``placements[obj] == pose`` (the object itself is part of the model it asks about)."""
        ...

    def sees_all(
        self,
        agent: str,
        state: AgentState,
        objects: Sequence[str],
        placements: Mapping[str, Pose],
    ) -> frozenset[str]:
        """The ``objects`` the agent would see, each at its pose in ``placements`` (which has
        them all): :meth:`sees_at` of each, asked at once (the algorithm asks so)."""
        ...


class Algorithm(enum.Enum):
    #: Algorithm 1: every present agent shares the robot's state (a returning agent is assumed
    #: to know every change)
    SIMPLE = "simple"
    #: Algorithm 2: distinct and missing beliefs of agents who were away
    DISTINCT_BELIEFS = "distinct_beliefs"


@dataclass(frozen=True, slots=True)
class AgentView:
    """What one agent believes, for computing the facts of its model.

    ``placements``: where this agent believes each entity is: the static entities and the objects
    it shares at the robot's pose, the others at its distinct position; an object whose position
    it doesn't know (or, the table's 4th case, believes at a place the robot doesn't know) is
    absent. ``unknown``: the movable objects it knows it doesn't know the position of
    (``X hasKnownLocation false`` in its model).
    """

    agent: str
    placements: Mapping[str, Pose]
    unknown: frozenset[str]


@dataclass(frozen=True, slots=True)
class BeliefUpdate:
    """The new state (the variables after the whole pass, the last check included) and one view
    per present agent, the robot included (the views used for this frame's ``computeFacts``)."""

    state: BeliefState
    views: Mapping[str, AgentView]


def _movable(scene: Scene) -> tuple[str, ...]:
    return tuple(eid for eid, entity in scene.entities.items() if entity.movable)


def _fresh(movable: Iterable[str]) -> AgentBeliefs:
    return AgentBeliefs(present=False, objects=dict.fromkeys(movable, _UNKNOWN))


def initial_beliefs(scene: Scene) -> BeliefState:
    """Before the first frame: nobody present, nothing known or seen (the robot included)."""
    movable = _movable(scene)
    return BeliefState(agents={agent: _fresh(movable) for agent in scene.agents})


def _robot_beliefs(
    before: AgentBeliefs | None, located: Sequence[str], movable: tuple[str, ...]
) -> AgentBeliefs:
    """The robot's beliefs: it knows where the ``located`` objects are (those in the world)."""
    known = frozenset(located)
    seen = known if before is None else before.seen | known
    if len(known) == len(movable):
        return AgentBeliefs(present=True, objects=dict.fromkeys(movable, _SHARED), seen=seen)
    return AgentBeliefs(
        present=True,
        objects={obj: _SHARED if obj in known else _UNKNOWN for obj in movable},
        seen=seen,
    )


def _robot_view(robot: str, beliefs: AgentBeliefs, world: World) -> AgentView:
    """The robot's view: the world as it is (``unknown``: what it has seen and lost)."""
    unknown = frozenset(
        obj for obj in beliefs.objects if obj not in world.objects and obj in beliefs.seen
    )
    return AgentView(agent=robot, placements=world.objects, unknown=unknown)


def believed_placements(beliefs: AgentBeliefs, world: World) -> dict[str, Pose]:
    """The agent's believed world: static entities and shared objects at the robot's pose,
    distinct ones at theirs, unknown ones (and the table's 4th case) absent."""
    placements = {eid: pose for eid, pose in world.objects.items() if eid not in beliefs.objects}
    for obj, belief in beliefs.objects.items():
        if not belief.position_known:
            continue
        if belief.distinct_position is not None:
            placements[obj] = belief.distinct_position
        elif obj in world.objects:
            placements[obj] = world.objects[obj]
    return placements


def _model_placements(beliefs: AgentBeliefs, parent: Mapping[str, Pose]) -> dict[str, Pose]:
    """The 3D model after ``setDistinctPositionsInModel``: the parent's model (the robot's
    positions, for a first-order agent), overridden by the agent's distinct positions."""
    placements = dict(parent)
    for obj, belief in beliefs.objects.items():
        if belief.distinct_position is not None:
            placements[obj] = belief.distinct_position
    return placements


def belief_view(agent: str, beliefs: AgentBeliefs, world: World) -> AgentView:
    """The view of an agent or chain (``agent``: its last agent) from its beliefs, as
    ``setDistinctPositionsInModel`` would give it (shared objects at the robot's pose)."""
    unknown = frozenset(obj for obj, belief in beliefs.objects.items() if not belief.position_known)
    return AgentView(agent=agent, placements=believed_placements(beliefs, world), unknown=unknown)


def agent_view(state: BeliefState, agent: str, world: World, scene: Scene) -> AgentView:
    """The view of ``agent`` (the robot included) from a belief state, as
    ``setDistinctPositionsInModel`` would give it: e.g. after :func:`tell`, or the post-check
    view of a frame (``agent_view(update.state, ...)``)."""
    if agent not in state.agents:
        raise GeometryError(f"no beliefs for agent {agent!r}")
    if agent == scene.robot:
        return _robot_view(agent, state.agents[agent], world)
    return belief_view(agent, state.agents[agent], world)


def _save_current_shared_positions(before: AgentBeliefs, world: World) -> AgentBeliefs:
    """``agent.saveCurrentSharedPositions(objects)``: the agent leaves; what he knows and shares
    is, from now on, the robot's current pose (what the robot doesn't know stays as it is: the
    table's 4th case)."""
    objects = dict(before.objects)
    for obj, belief in before.objects.items():
        if belief.position_known and belief.distinct_position is None and obj in world.objects:
            objects[obj] = ObjectBelief(position_known=True, distinct_position=world.objects[obj])
    return replace(before, present=False, objects=objects)


def _shared_placements(world: World, movable: tuple[str, ...]) -> dict[str, Pose]:
    """:func:`believed_placements` of an agent who shares every object with the robot (the same
    for every such agent of a frame, built once): the static entities, then the movable objects
    the robot locates."""
    placements = dict(world.objects)
    for obj in movable:
        placements.pop(obj, None)
    for obj in movable:
        if obj in world.objects:
            placements[obj] = world.objects[obj]
    return placements


@dataclass(frozen=True, slots=True)
class ParentFrame:
    """The believed world an agent's beliefs are updated in, for one frame: the robot's (for
    the first-order beliefs), or a chain's (for the chains one agent longer,
    :mod:`geometry.nested_beliefs`).

    ``world``: the robot's (what a shared object's position is, and what a leaving agent
    saves); ``movable``: the movable objects; ``located``: those the believer places (in the
    order of ``movable``); ``model``: the 3D model as the believer's ``setDistinctPositionsInModel``
    leaves it (the located objects at its believed poses, the others at its parent's model's);
    ``adopt``: the believer's belief about each located object, what an agent who sees it there
    comes to share (``None``: the robot's, shared by definition); ``shared``: the believed
    placements of an agent who believes what the believer believes; ``settings``: what counts
    as the same place."""

    world: World
    movable: tuple[str, ...]
    located: tuple[str, ...]
    model: Mapping[str, Pose]
    adopt: Mapping[str, ObjectBelief] | None
    shared: Mapping[str, Pose]
    settings: GeometrySettings

    def pose(self, obj: str) -> Pose | None:
        """Where the believer believes a movable object is (``None``: it places none)."""
        if self.adopt is None or obj in self.adopt:
            return self.model.get(obj)
        return None


def robot_frame(world: World, movable: tuple[str, ...], settings: GeometrySettings) -> ParentFrame:
    """The robot's world as a :class:`ParentFrame`: the first-order beliefs' parent."""
    located = tuple(obj for obj in movable if obj in world.objects)
    shared = _shared_placements(world, movable)
    return ParentFrame(world, movable, located, world.objects, None, shared, settings)


def same_place(believed: Pose, perceived: Pose | None, settings: GeometrySettings) -> bool:
    """Whether a believed pose is the robot's perceived one, up to perception's noise: its
    position within ``settings.same_place_m``, its orientation turned by at most
    ``settings.same_turn_deg`` (``None``: the robot does not know where the object is)."""
    if perceived is None:
        return False
    if believed == perceived:
        return True
    if distance(believed.position, perceived.position) > settings.same_place_m:
        return False
    a, b = believed.orientation, perceived.orientation
    cosine = abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
    turned = math.degrees(2.0 * math.acos(min(1.0, cosine)))
    return turned <= settings.same_turn_deg


def _present_agent(
    agent: str,
    state: AgentState,
    before: AgentBeliefs,
    frame: ParentFrame,
    perception: Perception,
) -> tuple[AgentBeliefs, AgentView]:
    """One present agent's pass of Algorithm 2 in the believer's world ``frame`` (the robot's,
    or a chain's: :class:`ParentFrame`): its beliefs after it, and its view for
    ``computeFacts``."""
    world, movable, adopt = frame.world, frame.movable, frame.adopt
    objects: Mapping[str, ObjectBelief] = before.objects
    if not before.present or len(objects) != len(movable) or tuple(objects) != movable:
        # (else: his beliefs as they were, unless an object below is shared again)
        copied = {obj: before.objects.get(obj, _UNKNOWN) for obj in movable}
        if not before.present:  # hasJustAppeared: previouslyUnseenAreUnknown
            for obj in movable:
                if obj not in before.seen:
                    copied[obj] = _UNKNOWN
        objects = copied
    # the objects he lacks the robot's position of (distinct, or unknown)
    pending = [
        obj
        for obj, belief in objects.items()
        if belief is not _SHARED
        and (belief.distinct_position is not None or not belief.position_known)
        and (adopt is None or adopt.get(obj) is not belief)
    ]
    # isSeenAtRobotPosition, once per object the robot knows (also the "seen" tracking): not
    # asked when nothing is pending and he has seen every object already (the answer would
    # change nothing)
    seen = before.seen
    visible: frozenset[str] = frozenset()
    if pending or not seen.issuperset(frame.located):
        visible = perception.sees_all(agent, state, frame.located, frame.model)
        seen = seen if visible <= seen else seen | visible
    if pending:
        rechecked = dict(objects)
        for obj in pending:
            belief = rechecked[obj]
            seen_there = obj in visible  # then deleteDistinctPosition, positionKnown := true
            # a "distinct" position at the robot's (up to noise) is not distinct: shared
            there = belief.distinct_position is not None and same_place(
                belief.distinct_position, frame.pose(obj), frame.settings
            )
            if seen_there or there:
                rechecked[obj] = _SHARED if adopt is None else adopt[obj]
        objects = rechecked
        if adopt is None:
            pending = [obj for obj in pending if objects[obj] is not _SHARED]
        else:
            pending = [obj for obj in pending if objects[obj] is not adopt.get(obj)]
    checked = AgentBeliefs(present=True, objects=objects, seen=seen)
    if not pending:  # he shares every object: the frame's shared view, nothing to check
        return checked, AgentView(agent=agent, placements=frame.shared, unknown=frozenset())
    # setDistinctPositionsInModel, computeFacts (the caller, from this view)
    view = belief_view(agent, checked, world)
    # isSeenAtDistinctPosition: he'd see the place, the object isn't there
    distinct = [obj for obj in pending if objects[obj].distinct_position is not None]
    if not distinct:
        return checked, view
    model = _model_placements(checked, frame.model)
    after = dict(objects)
    for obj in perception.sees_all(agent, state, distinct, model):
        after[obj] = _UNKNOWN
    return replace(checked, objects=after), view


def update_beliefs(
    previous: BeliefState,
    world: World,
    scene: Scene,
    perception: Perception,
    algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS,
    settings: GeometrySettings | None = None,
) -> BeliefUpdate:
    """One pass of the belief algorithm on a new world (see the module's docstring);
    ``settings``: what counts as the same place (:func:`same_place`; default: the defaults).

    Pure: ``previous`` is not modified; the same inputs give the same outputs. An agent of the
    scene missing from ``world.agents`` is absent; one missing from ``previous`` starts from
    :func:`initial_beliefs`. With :attr:`Algorithm.SIMPLE`, every present agent's view is the
    robot's and the agents' object beliefs are left as they were (only presence is updated).
    """
    movable = _movable(scene)
    located = tuple(obj for obj in movable if obj in world.objects)
    agents: dict[str, AgentBeliefs] = dict(previous.agents)
    robot = _robot_beliefs(previous.agents.get(scene.robot), located, movable)
    agents[scene.robot] = robot
    robot_view = _robot_view(scene.robot, robot, world)
    views: dict[str, AgentView] = {scene.robot: robot_view}
    frame = _Lazy(lambda: robot_frame(world, movable, settings or GeometrySettings()))
    for agent in scene.agents:
        if agent == scene.robot:
            continue
        before = previous.agents.get(agent)
        if before is None:
            before = _fresh(movable)
        agents[agent], view = believe(
            agent, world.agents.get(agent), before, world, frame, perception, algorithm, robot_view
        )
        if view is not None:
            views[agent] = view
    return BeliefUpdate(state=BeliefState(agents=agents), views=views)


class _Lazy:
    """A :class:`ParentFrame` made at its first use (none when nobody present needs it)."""

    def __init__(self, make: Callable[[], ParentFrame]) -> None:
        self._make = make
        self._frame: ParentFrame | None = None

    def __call__(self) -> ParentFrame:
        if self._frame is None:
            self._frame = self._make()
        return self._frame


def believe(
    agent: str,
    state: AgentState | None,
    before: AgentBeliefs,
    world: World,
    frame: Callable[[], ParentFrame],
    perception: Perception,
    algorithm: Algorithm,
    robot_view: AgentView,
) -> tuple[AgentBeliefs, AgentView | None]:
    """One agent's step of Algorithm 2 in a believer's world (the robot's, or a chain's), the
    one definition every depth uses: ``state``, the agent's as the believer perceives it
    (``None`` or not present: away from it), ``before``, its beliefs the frame before;
    ``frame``, the believer's world (made when first needed). Its beliefs after, and its view
    if it is present (with :attr:`Algorithm.SIMPLE`, the robot's)."""
    if state is None or not state.present:
        if before.present and algorithm is Algorithm.DISTINCT_BELIEFS:
            return _save_current_shared_positions(before, world), None
        return replace(before, present=False), None
    if algorithm is Algorithm.SIMPLE:
        return replace(before, present=True), replace(robot_view, agent=agent)
    return _present_agent(agent, state, before, frame(), perception)


def tell(previous: BeliefState, agent: str, obj: str, world: World) -> BeliefState:
    """``inform`` / ``contradict``: the agent's belief about ``obj`` becomes the robot's.

    He knows the position and, if he was present last frame, shares it (no distinct position); if
    he is away, he holds the robot's current pose as his distinct position, as if he had left just
    now (he won't notice later moves). ``obj`` becomes seen. The robot must know where ``obj`` is.
    """
    if agent not in previous.agents:
        raise GeometryError(f"no beliefs for agent {agent!r}")
    before = previous.agents[agent]
    if obj not in before.objects:
        raise GeometryError(f"{obj!r} is not a movable object of the scene")
    if obj not in world.objects:
        raise GeometryError(f"the robot does not know where {obj!r} is: nothing to tell")
    return BeliefState(agents={**previous.agents, agent: told_beliefs(before, obj, world)})


def told_beliefs(before: AgentBeliefs, obj: str, world: World) -> AgentBeliefs:
    """A believer's beliefs once told the robot's position of ``obj`` (:func:`tell`'s rule, for
    an agent or a chain): shared if present, else held as a distinct position; ``obj`` seen.
    The robot must know where ``obj`` is."""
    belief = (
        _SHARED
        if before.present
        else ObjectBelief(position_known=True, distinct_position=world.objects[obj])
    )
    return replace(before, objects={**before.objects, obj: belief}, seen=before.seen | {obj})
