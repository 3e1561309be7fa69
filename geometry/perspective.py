"""``agent.computeFacts(objects)``: the symbolic facts of one agent's model, from its view.

The facts an agent's model holds are computed with the objects placed where *that agent*
believes they are (:class:`~geometry.beliefs.AgentView`): spatial relations between things,
directions and reach relative to every present agent, what each present agent sees and looks
at, what moves, and ``X hasKnownLocation false`` for what it knows it does not know. Static
facts (what each thing is, its colour) are in every model.

Pure, given a prepared :class:`~geometry.visibility.Visibility` (which caches built ray-casting
scenes by placements: views that agree with the robot's cost nothing more).
"""

from __future__ import annotations

from collections.abc import Mapping

from geometry.beliefs import AgentView
from geometry.boxes import Box
from geometry.meshes import mesh_data
from geometry.relations import agent_relative_facts, motion_facts, place_all, spatial_facts
from geometry.settings import GeometrySettings
from geometry.types import AgentState, MeshShape, Pose, Scene, Statement, World
from geometry.visibility import Visibility


def static_facts(scene: Scene) -> frozenset[Statement]:
    """What every model holds whatever happens: the class of each thing and agent, and the
    statements the scene gives about them."""
    facts: set[Statement] = set()
    for entity in scene.entities.values():
        facts.add(f"{entity.id} rdf:type {entity.cls}")
        facts.update(entity.facts)
    for agent in scene.agents.values():
        facts.add(f"{agent.id} rdf:type {agent.cls}")
    return frozenset(facts)


def mesh_bounds(scene: Scene) -> dict[str, Box]:
    """The local bounds of every mesh-shaped entity (box shapes need none)."""
    out: dict[str, Box] = {}
    for entity in scene.entities.values():
        if isinstance(entity.shape, MeshShape):
            vertices = mesh_data(entity.shape, entity.id).vertices
            lo, hi = vertices.min(axis=0), vertices.max(axis=0)
            out[entity.id] = (
                (float(lo[0]), float(lo[1]), float(lo[2])),
                (float(hi[0]), float(hi[1]), float(hi[2])),
            )
    return out


class VisibilityPerception:
    """The belief algorithm's :class:`~geometry.beliefs.Perception`, through ray casting."""

    def __init__(self, visibility: Visibility) -> None:
        self.visibility = visibility

    def sees_at(
        self,
        agent: str,
        state: AgentState,
        obj: str,
        pose: Pose,
        placements: Mapping[str, Pose],
    ) -> bool:
        return self.visibility.visible_at(agent, state, obj, pose, placements)


def perspective_facts(
    view: AgentView,
    world: World,
    scene: Scene,
    visibility: Visibility,
    previous: frozenset[Statement],
    previous_world: World | None,
    settings: GeometrySettings,
    bounds: Mapping[str, Box] | None = None,
) -> frozenset[Statement]:
    """Every fact of ``view.agent``'s model for this frame (``previous``: its facts of the last
    frame, for hysteresis; ``previous_world``: for motion; ``bounds``: mesh shapes' local
    bounds, see :func:`mesh_bounds`)."""
    present = {a: s for a, s in world.agents.items() if s.present}
    placements = dict(view.placements)
    placed = place_all(scene.entities, placements, bounds)
    facts: set[Statement] = set(static_facts(scene))
    facts |= spatial_facts(placed, previous, settings)
    facts |= agent_relative_facts(placed, present, scene.agents, previous, settings)
    if previous_world is not None:
        # motion is what perception saw move: only for objects this agent places where the
        # robot perceives them (a believed position elsewhere does not move)
        dt = world.time - previous_world.time
        shared = [k for k, p in placements.items() if world.objects.get(k) == p]
        before = {
            k: previous_world.objects[k].position for k in shared if k in previous_world.objects
        }
        now = {k: placements[k].position for k in shared}
        facts |= motion_facts(before, now, dt, previous, settings)
    movable = frozenset(e.id for e in scene.entities.values() if e.movable)
    facts |= _perception_facts(placements, present, visibility, previous, movable)
    facts |= {f"{obj} hasKnownLocation false" for obj in view.unknown}
    return frozenset(facts)


def _perception_facts(
    placements: Mapping[str, Pose],
    present: Mapping[str, AgentState],
    visibility: Visibility,
    previous: frozenset[Statement],
    movable: frozenset[str],
) -> set[Statement]:
    """``X isVisibleBy A`` and ``A looksAt X`` for every present agent.

    What an agent looks at is the nearest thing in the cone along its gaze among what it sees
    and the small movable objects placed in this model, seen or hidden: looking behind the grey
    box where one believes the white box is, is looking at the white box (the paper's
    ``W_BOX isLookedAtBy PATRICK`` in Patrick's model)."""
    facts: set[Statement] = set()
    targets = sorted(placements)
    for agent, state in sorted(present.items()):
        shares = visibility.visible_shares(agent, state, targets, placements)
        seen = [
            target
            for target, share in shares.items()
            if visibility.settings.visible_share.holds(
                share, f"{target} isVisibleBy {agent}" in previous
            )
        ]
        facts.update(f"{target} isVisibleBy {agent}" for target in seen)
        before = next((s.split()[2] for s in previous if s.startswith(f"{agent} looksAt ")), None)
        candidates = sorted(set(seen) | (movable & placements.keys()))
        looked = visibility.looked_at(agent, state, candidates, before, placements)
        if looked is not None:
            facts.add(f"{agent} looksAt {looked}")
    return facts
