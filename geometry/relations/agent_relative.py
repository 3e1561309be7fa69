"""Symbolic facts relative to an agent and over time: the directions (``isLeftOf``,
``isRightOf``, ``isInFrontOf``, ``isBehind``), ``isReachableBy``, ``isMoving`` (SPARK-like rules).

Every function is pure: the scene comes in as boxes (the :class:`~geometry.relations.spatial.Placed`
boxes of :mod:`geometry.relations.spatial`, or their arrays,
:func:`~geometry.relations.spatial.placed_boxes`), the agents as their states, the facts go out as
:data:`~contracts.facts.Fact` tuples (``("W_BOX", Predicate.IS_LEFT_OF, "PATRICK")``).
Hysteresis is decided per fact, as for the spatial relations: a fact in ``previous`` (the facts
the same model held last frame) is kept with the looser *leave* threshold of its
:class:`~geometry.settings.Below` / :class:`~geometry.settings.Above` setting, a new one needs the
stricter *enter* threshold. Only the measure a rule has such a setting
for (an angle, a distance, a speed) has hysteresis; its other conditions are plain tests. Outputs do
not depend on the order of the inputs. The facts of the directions, which come for every agent
and object, are made once per set of ids and kept in the caller's memos, if it passes them
(:meth:`~geometry.relations.memos.FactMemos.fact_grid`): the next frames find them made.

Who the facts are about
-----------------------

The *subjects* of the directions and ``isReachableBy`` are movable objects only: furniture is
static, so its place relative to the agents only changes when they move, and nobody asks where
the table is relative to Patrick. Agents that are not present get no direction nor reachability
facts.

The rules
---------

Directions, ``OBJ isLeftOf AGENT`` (the object is on the agent's left)
    The bearing of the object's centre seen from the agent's body position, relative to the
    body's heading (the yaw of its orientation), in the xy plane: ``isInFrontOf`` within
    ``±sector_half_deg`` (45°), ``isBehind`` within ``±sector_half_deg`` of the back,
    ``isLeftOf`` / ``isRightOf`` the sectors between (exact boundaries go to front and back). An
    object keeps the sector it had in ``previous`` while it stays within
    ``sector_hysteresis_deg`` past that sector's edges. An object directly above or below the
    body centre (closer than 1 mm horizontally) has no direction. One direction per object and
    agent.

``OBJ isReachableBy AGENT``
    The distance from the agent's body centre (its body pose's position) to the closest point of
    the object's box is at most the agent's reach: ``robot_reach_m`` for an agent of class
    ``Robot``, ``human_reach_m`` otherwise; an :class:`~geometry.types.AgentSpec` with its own
    ``reach_m`` enters at that distance and leaves with the default's margin
    (``leave - enter``) on top.

``OBJ isMoving true``
    Its speed between two frames, ``|p - p_prev| / dt``, is at least ``moving_speed_m_s``. Only
    ``true`` is ever emitted (the paper's ``(BOX isMoving true)``): a still object has no
    ``isMoving`` fact, and the worker's fact diff removes ``true`` when it stops.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from contracts.facts import Fact, ModelFact, Predicate
from geometry.relations.memos import FactMemos
from geometry.relations.spatial import Placed, float_rows, held_below, only_held, placed_boxes
from geometry.scene import boxes
from geometry.scene.scene_boxes import PlacedBoxes
from geometry.settings import Above, Below, GeometrySettings
from geometry.types import AgentSpec, AgentState, Pose, Quat, Vec3

__all__ = [
    "agent_relative_facts",
    "agent_relative_facts_of",
    "agent_relative_statements",
    "motion_facts",
]

Array = NDArray[np.float64]

#: the direction predicates, by sector: front, left, back, right (counter-clockwise from the
#: heading, as angles grow in a right-handed frame with z up)
_SECTORS = (
    Predicate.IS_IN_FRONT_OF,
    Predicate.IS_LEFT_OF,
    Predicate.IS_BEHIND,
    Predicate.IS_RIGHT_OF,
)
_SECTOR_CENTRES_DEG = (0.0, 90.0, 180.0, -90.0)

#: below this horizontal distance from the body centre, an object has no direction, metres
_NO_DIRECTION_M = 1e-3


# -- helpers -----------------------------------------------------------------------------------


def _yaw(q: Quat) -> float:
    """The heading, radians, of a rotation's +x axis in the xy plane (private: quaternion math
    belongs to :mod:`geometry.transforms`)."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _wrap_deg(a: Array) -> Array:
    """Angles in degrees, wrapped to ``[-180, 180)``."""
    result: Array = (a + 180.0) % 360.0 - 180.0
    return result


def _reach(spec: AgentSpec, settings: GeometrySettings) -> Below:
    default = settings.robot_reach_m if spec.cls == "Robot" else settings.human_reach_m
    if spec.reach_m is None:
        return default
    return Below(spec.reach_m, spec.reach_m + (default.leave - default.enter))


# -- directions and reachability ------------------------------------------------------------


def agent_relative_facts(
    placed: Sequence[Placed],
    agents: Mapping[str, AgentState],
    specs: Mapping[str, AgentSpec],
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
) -> frozenset[Fact]:
    """``isInFrontOf``, ``isLeftOf``, ``isBehind``, ``isRightOf`` and ``isReachableBy`` of every
    movable object relative to every present agent (rules: module docstring). ``specs`` must
    have every agent of ``agents``."""
    return agent_relative_facts_of(placed_boxes(placed), agents, specs, previous, settings)


def agent_relative_facts_of(
    b: PlacedBoxes,
    agents: Mapping[str, AgentState],
    specs: Mapping[str, AgentSpec],
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
) -> frozenset[Fact]:
    """:func:`agent_relative_facts` of entities placed as arrays (ids unique, in id order)."""
    return frozenset(agent_relative_statements(b, agents, specs, previous, settings))


def agent_relative_statements(
    b: PlacedBoxes,
    agents: Mapping[str, AgentState],
    specs: Mapping[str, AgentSpec],
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
    *,
    memos: FactMemos | None = None,
) -> list[Fact]:
    """:func:`agent_relative_facts_of` as a list (each fact once), to be joined with other
    facts without a set of its own; ``memos``: where the facts of the directions are kept from
    frame to frame (without: made for this call)."""
    if not len(b.objects):
        return []
    ids = [b.ids[k] for k in b.objects.tolist()]
    lo, hi = b.lo[b.objects], b.hi[b.objects]
    mid_xy = (lo[:, :2] + hi[:, :2]) / 2
    present = [agent for agent in sorted(agents) if agents[agent].present]
    if not present:
        return []
    bodies = [agents[agent].body for agent in present]
    if memos is None:
        memos = FactMemos()
    facts = _direction_facts(ids, mid_xy, present, bodies, previous, settings, memos)
    positions = np.array([body.position for body in bodies], dtype=np.float64)
    distances = boxes.points_box_distance(positions, lo, hi)  # (agents, objects)
    for agent, distance in zip(present, distances, strict=True):
        reach = _reach(specs[agent], settings)
        for k in np.nonzero(distance <= reach.leave)[0].tolist():
            fact = (ids[k], Predicate.IS_REACHABLE_BY, agent)
            if held_below(float(distance[k]), reach, fact, previous):
                facts.append(fact)
    return facts


def _direction_facts(
    ids: list[str],
    mid_xy: Array,
    agents: list[str],
    bodies: list[Pose],
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
    memos: FactMemos,
) -> list[Fact]:
    """One direction fact per object (centres ``mid_xy``, ``(M, 2)``) relative to each agent
    (its body ``bodies[a]``), for every agent at once (``(agents, M)`` arrays); the facts
    from ``memos``' grids."""
    front = settings.sector_half_deg
    halves = (front, 90.0 - front, front, 90.0 - front)
    widen = settings.sector_hysteresis_deg
    body_xy = float_rows([body.position[:2] for body in bodies], 2)
    dx = mid_xy[:, 0][None, :] - body_xy[:, 0][:, None]  # (agents, M)
    dy = mid_xy[:, 1][None, :] - body_xy[:, 1][:, None]
    far = np.hypot(dx, dy) >= _NO_DIRECTION_M
    heading = np.array([math.degrees(_yaw(body.orientation)) for body in bodies])
    bearing = _wrap_deg(np.degrees(np.arctan2(dy, dx)) - heading[:, None])
    off = np.abs(bearing)
    sector = np.where(
        off <= front, 0, np.where(off >= 180.0 - front, 2, np.where(bearing > 0, 1, 3))
    )
    # only near a sector's edge can the previous sector differ from the plain one and be kept
    edge = (np.abs(off - front) <= widen) | (np.abs(off - (180.0 - front)) <= widen)
    grid = memos.fact_grid(tuple(ids), _SECTORS, tuple(agents))
    rows, cols = np.nonzero(far & edge)
    plain, near_edge = sector[rows, cols], bearing[rows, cols]
    kept = np.full(len(rows), -1)  # the first other sector held before and still near enough
    for t, centre in enumerate(_SECTOR_CENTRES_DEG):
        within = np.abs((near_edge - centre + 180.0) % 360.0 - 180.0) <= halves[t] + widen
        ask = np.flatnonzero((kept < 0) & (plain != t) & within)
        held = [s in previous for s in grid[rows[ask], t, cols[ask]].tolist()]
        kept[ask[np.array(held, dtype=bool).reshape(-1)]] = t
    sector[rows, cols] = np.where(kept < 0, plain, kept)
    rows, cols = np.nonzero(far)
    chosen: list[Fact] = grid[rows, sector[rows, cols], cols].tolist()
    return chosen


# -- motion -------------------------------------------------------------------------------------


def motion_facts(
    previous_positions: Mapping[str, Vec3],
    positions: Mapping[str, Vec3],
    dt: float,
    previous: frozenset[ModelFact],
    settings: GeometrySettings,
) -> frozenset[Fact]:
    """``X isMoving true`` for every ``X`` in both position maps whose speed over ``dt`` seconds
    reaches ``moving_speed_m_s`` (rules: module docstring). An id in only one map has no speed:
    no fact. With ``dt <= 0`` (two frames at the same time) no speed can be measured: the
    ``isMoving`` facts of ``previous`` are kept for the ids in both maps."""
    common = sorted(set(previous_positions) & set(positions))
    moving = Predicate.IS_MOVING
    if not common:
        return frozenset()
    if dt <= 0:
        return frozenset(f for f in ((i, moving, "true") for i in common) if f in previous)
    before = float_rows([previous_positions[i] for i in common], 3)
    now = float_rows([positions[i] for i in common], 3)
    speed = np.linalg.norm(now - before, axis=1) / dt
    threshold: Above = settings.moving_speed_m_s
    fast = np.flatnonzero(speed >= threshold.leave)
    facts = [(common[k], moving, "true") for k in fast.tolist()]
    held = speed[fast] >= threshold.enter  # Above.holds: the others held before
    for k in np.flatnonzero(~held).tolist():
        held[k] = facts[k] in previous
    return frozenset(only_held(facts, held))
