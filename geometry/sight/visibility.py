"""What an agent sees: the share of an object's sample points in its field of view, in range,
and not hidden behind another mesh; and what it looks at.

:meth:`Visibility.prepare` takes a frame's placements (entity id -> pose) and the agents' bodies;
every query after it is pure from the caller's view: placements passed to a query (an agent's
believed positions, say) are used for that query only, and built ray-casting scenes are cached,
keyed by the placements they hold. Within a frame (until the next :meth:`Visibility.prepare`),
the visible shares computed against the prepared placements are remembered per agent and state,
so that the belief algorithm's checks and the facts of every view that agrees with the robot's
cast each ray once.

The occluders live in ray-casting layers (:mod:`geometry.sight.layers`): the static entities
(furniture, ``movable=False``: large meshes, rebuilt only when one of them moves) and the dynamic
ones (the movable objects and the present agents' bodies: small, rebuilt when one of them
moves). A ray's first hit is the nearest over the layers; every agent's rays are cast together,
one batch per layer.

A sample point counts as seen when it lies in the agent's field of view (horizontal angle from
the gaze at most half the horizontal field of view, vertical angle at most half
``settings.vertical_fov_deg``, both in the head's frame), within range, and its ray from the eye
hits the target's own mesh first, or nothing before the point. Rays pass through the agent's
own body (the eye is inside it): they start where they leave its box, or, when something else
overlaps that box, skip its mesh.

A share may be asked up to a cap (``up_to``): ``min(share, up_to)``, for which a target's rays
are cast in two stages, first as many of its shortest as would make the cap, then the rest only
for the targets those did not decide. The worker asks up to the visible threshold's ``enter``
(``settings.visible_share``): every decision of the threshold (and of its looser ``leave``) is
the exact share's, for about half the rays.

This module is the facade: the frame and the queries. Its state is in two objects, each
replaced whole when it no longer holds: what it keeps across the frames of one scene
(:class:`~geometry.sight.scene_caches.SceneCaches`: meshes, built layers, the views' ray results)
and what it remembers for one frame (:class:`~geometry.sight.frame.SightFrame`: the placements,
the bodies, the shares, the exits from the bodies). The questions it casts rays for are in
:mod:`geometry.sight.queries`, the shares they get in :mod:`geometry.sight.shares`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from geometry.scene.containers import open_ids
from geometry.scene.meshes import MeshData, sample_count
from geometry.settings import GeometrySettings
from geometry.sight.frame import SightFrame
from geometry.sight.gaze import nearest_in_cones
from geometry.sight.layers import Layer
from geometry.sight.occlusion_cache import mostly_moved
from geometry.sight.queries import SightQuery, TargetIds
from geometry.sight.raycast import EmbreeRayCaster, RayCaster
from geometry.sight.scene_caches import SceneCaches
from geometry.sight.shares import Sight, cast_shares
from geometry.types import AgentState, ContainerState, Pose, Scene

FloatArray = NDArray[np.float64]

#: how many rays a batch needs for a cap to cast them in two stages (see :class:`Visibility`)
STAGED_FROM = 1024

#: per request: its shares, what was computed for it (``None``: all of them), its memo
_Pending = tuple[dict[str, float], list[str] | None, dict[str, float] | None]


def _every_one_of(memo: dict[str, float], ids: Sequence[str]) -> dict[str, float] | None:
    """The remembered share of each of ``ids``, in their order; ``None`` if one is missing."""
    if isinstance(ids, list) and len(memo) == len(ids) and list(memo) == ids:
        return memo.copy()  # what the frame's queries mostly ask: the memo as it was filled
    try:
        return {i: memo[i] for i in ids}
    except KeyError:  # not all remembered: the caller computes the others
        return None


def _check(placements: Mapping[str, Pose], scene: Scene) -> None:
    if placements.keys() <= scene.entities.keys():  # the usual case, tested without a loop
        return
    unknown = sorted(i for i in placements if i not in scene.entities)
    if unknown:
        raise KeyError(f"placements name entities the scene does not know: {unknown}")


class Visibility:
    """Visibility with occlusion over a :class:`~geometry.sight.raycast.RayCaster`.

    :param caster: makes an empty ray caster (one per cached layer)
    :param cache_size: how many built layers of each kind (static, dynamic, a single object at
        a hypothetical pose) are kept, the least recently used going first (of the other agents'
        bodies: at least two per agent of the scene)
    :param staged_from: how many rays a batch needs for shares asked up to a cap to be cast in
        two stages (see :meth:`visible_shares`; below, one pass). The shares are the same
        either way; only the rays cast differ
    """

    def __init__(
        self,
        settings: GeometrySettings | None = None,
        caster: Callable[[], RayCaster] = EmbreeRayCaster,
        cache_size: int = 16,
        staged_from: int = STAGED_FROM,
    ) -> None:
        self.settings = settings or GeometrySettings()
        self._new_caster = caster
        self._cache_size = max(2, cache_size)
        self._sight = Sight(
            sample_count(self.settings.visibility_samples),
            self.fov_deg,
            self.range_m,
            self.settings.vertical_fov_deg,
            staged_from,
        )
        #: the prepared scene's caches (``None``: nothing prepared yet)
        self._caches: SceneCaches | None = None
        #: the prepared frame (``None``: nothing prepared yet)
        self._frame: SightFrame | None = None

    # -- the frame -------------------------------------------------------------------------------

    def prepare(
        self,
        placements: Mapping[str, Pose],
        scene: Scene,
        agents: Mapping[str, AgentState] | None = None,
        containers: Mapping[str, ContainerState] | None = None,
    ) -> None:
        """Take a frame: the entities at ``placements`` (an entity absent from it is not in the
        scene: its position is unknown), the bodies of the present ``agents``, and the
        containers' states (``containers``: a world's, those not in it as the scene declares;
        an open container's mesh has no top, :mod:`geometry.scene.containers`). Last frame's
        memos go; what holds for the scene stays (all of it goes with a new scene, or when a
        container opens or closes).

        :raises KeyError: a placement or an agent the scene does not know
        """
        _check(placements, scene)
        opened = open_ids(scene, containers)
        bodies: dict[str, Pose] = {}
        present: dict[str, AgentState] = {}
        for agent_id, state in (agents or {}).items():
            if agent_id not in scene.agents:
                raise KeyError(f"unknown agent {agent_id!r}")
            if state.present:
                bodies[agent_id] = state.body
                present[agent_id] = state
        caches = self._caches
        if caches is None or caches.scene is not scene or caches.opened != opened:
            caches = self._caches = SceneCaches(
                scene, self._new_caster, self._sight.samples, self._cache_size, opened
            )
        held = {**placements, **bodies}
        #: whether this frame's views at the prepared placements use their caches (not when
        #: most of what the layers hold moved since the last frame: they would drop it all; the
        #: first frame of a scene keeps its results)
        recalling = not caches.held or not mostly_moved(caches.held, held)
        kept = caches.kept_layers(held) if recalling else []
        frame = SightFrame(placements, bodies, present, caches.half_size, recalling)
        # built now, not in the first query; last frame's of a kind none of whose items moved
        layers = caches.build_layers(frame.placements, bodies, kept)
        frame.take_layers(layers)
        caches.held = held
        caches.last = layers
        self._frame = frame

    @property
    def scene(self) -> Scene:
        """The prepared scene."""
        return self._require()[0].scene

    @property
    def placements(self) -> Mapping[str, Pose]:
        """The prepared placements."""
        return self._require()[1].placements

    @property
    def present(self) -> Mapping[str, AgentState]:
        """The prepared agents that are present, with their states."""
        return self._require()[1].present

    # -- queries ---------------------------------------------------------------------------------

    def visible_shares(
        self,
        agent_id: str,
        state: AgentState,
        targets: Iterable[str],
        placements: Mapping[str, Pose] | None = None,
        *,
        up_to: float = 1.0,
    ) -> dict[str, float]:
        """The visible share (0 to 1) of each target for the agent, all rays in one batch.

        A target is an entity or an agent (its body); one with no placement has share 0.
        :param placements: where the entities are for this query (default: the prepared ones)
        :param up_to: each share is computed up to this cap, ``min(share, up_to)``: once enough
            of a target's rays reach it to make the cap, its others are not cast. With
            ``settings.visible_share.enter``, every decision of that threshold's
            :meth:`~geometry.settings.Above.holds` is the one the exact share gives, for fewer
            rays (most targets in view are decided by their first two).
        """
        return self.visible_shares_many([(agent_id, state, targets)], placements, up_to=up_to)[0]

    def visible_shares_many(
        self,
        requests: Sequence[tuple[str, AgentState, Iterable[str]]],
        placements: Mapping[str, Pose] | None = None,
        *,
        up_to: float = 1.0,
    ) -> list[dict[str, float]]:
        """:meth:`visible_shares` for several ``(agent, state, targets)`` at once, every ray of
        every agent in one batch per layer (the same placements for all). Requests that pass
        equal lists of targets share the work of resolving them."""
        caches, frame = self._require()
        placed = self._resolve(placements)
        prepared = frame.is_prepared(placed)
        results: list[dict[str, float]] = []
        queries: list[SightQuery] = []
        pending: list[_Pending] = []
        resolved: dict[tuple[str, ...], tuple[tuple[str, ...], list[MeshData], list[Pose]]] = {}
        #: the last request's targets and their resolution (most requests pass the same list)
        last: tuple[list[str] | None, tuple[tuple[str, ...], list[MeshData], list[Pose]] | None]
        last = (None, None)
        for agent_id, state, targets in requests:
            ids = targets if isinstance(targets, list) else list(targets)
            memo = frame.shares_memo(agent_id, state, up_to) if state.present and prepared else None
            remembered = _every_one_of(memo, ids) if memo else None
            if remembered is not None:
                results.append(remembered)
                continue
            shares = dict.fromkeys(ids, 0.0)
            results.append(shares)
            if not state.present:
                continue
            todo = ids if not memo else [i for i in ids if i not in memo]
            pending.append((shares, None if todo is ids else todo, memo))
            entry = last[1] if last[0] is todo else None
            if entry is None:
                key = tuple(todo)
                entry = resolved.get(key)
                if entry is None:
                    entry = resolved[key] = self._targets(todo, placed)
                last = (todo, entry)
            if entry[0]:
                queries.append(SightQuery(agent_id, state, *entry, frozenset(), len(pending) - 1))
        if queries:
            entry_layers = [(layer, True) for layer in self._layers(placed, prepared)]
            recall = None
            if frame.recalling or not prepared:
                snapshot, views = caches.recall.views_of(queries, frame, placed, prepared)
                recall = (caches.recall, snapshot, views)
            computed_all = cast_shares(self._sight, frame, queries, entry_layers, recall, up_to)
            for query, computed in zip(queries, computed_all, strict=True):
                pending[query.tag][0].update(zip(query.ids, computed.tolist(), strict=True))
        for shares, part, memo in pending:
            if memo is None:
                continue
            if part is None:
                memo.update(shares)
            else:
                memo.update({i: shares[i] for i in part})
                shares.update({i: memo[i] for i in shares})
        return results

    def visible_share(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        placements: Mapping[str, Pose] | None = None,
        *,
        up_to: float = 1.0,
    ) -> float:
        """The share (0 to 1) of the target's sample points the agent sees (``up_to``: see
        :meth:`visible_shares`)."""
        return self.visible_shares(agent_id, state, [target_id], placements, up_to=up_to)[target_id]

    def visible_share_at(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        pose: Pose,
        placements: Mapping[str, Pose] | None = None,
        *,
        up_to: float = 1.0,
    ) -> float:
        """The share of the target the agent would see if it were at ``pose``, everything else
        at ``placements`` (default: the prepared ones; the target's own placement there, if
        any, is ignored). The belief algorithm's "can the agent see the place where it believes
        the object is". ``up_to``: see :meth:`visible_shares`."""
        caches, frame = self._require()
        placed = self._resolve(placements)
        if not state.present:
            return 0.0
        query = SightQuery(
            agent_id,
            state,
            (target_id,),
            [caches.shape(target_id)],
            [pose],
            frozenset({target_id}),
        )
        layers = [(layer, True) for layer in self._layers(placed)]
        layers.append((caches.single_layer(target_id, pose), False))
        (share,) = cast_shares(self._sight, frame, [query], layers, up_to=up_to)
        return float(share[0])

    def visible(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        held_before: bool,
        placements: Mapping[str, Pose] | None = None,
    ) -> bool:
        """Whether the agent sees the target, with ``settings.visible_share``'s hysteresis:
        ``held_before`` is whether it saw it last frame."""
        threshold = self.settings.visible_share
        share = self.visible_share(agent_id, state, target_id, placements, up_to=threshold.enter)
        return threshold.holds(share, held_before)

    def visible_at(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        pose: Pose,
        placements: Mapping[str, Pose] | None = None,
        held_before: bool = False,
    ) -> bool:
        """Whether the agent would see the target at ``pose`` (see :meth:`visible_share_at`)."""
        threshold = self.settings.visible_share
        share = self.visible_share_at(
            agent_id, state, target_id, pose, placements, up_to=threshold.enter
        )
        return threshold.holds(share, held_before)

    def looked_at(
        self,
        agent_id: str,
        state: AgentState,
        candidates: Iterable[str],
        previous: str | None = None,
        placements: Mapping[str, Pose] | None = None,
    ) -> str | None:
        """What the agent looks at: of the ``candidates`` (the ids it sees), the nearest whose
        centre lies within ``settings.look_cone_half_deg`` of the gaze; ``previous`` (what it
        looked at last frame) keeps the looser threshold. ``None``: nothing."""
        placed = self._resolve(placements)
        if not state.present:
            return None
        ids: list[str] = []
        centres: list[tuple[float, float, float]] = []
        for candidate in candidates:
            pose = placed.get(candidate)
            if pose is None:
                pose = self._pose_of(candidate, placed)
            if pose is not None and candidate != agent_id:
                ids.append(candidate)
                centres.append(pose.position)
        return self.nearest_in_cone(state, ids, np.asarray(centres, dtype=np.float64), previous)

    def nearest_in_cone(
        self,
        state: AgentState,
        ids: Sequence[str],
        centres: FloatArray,
        previous: str | None = None,
    ) -> str | None:
        """:meth:`looked_at` of candidates given with their centres (``(len(ids), 3)``), none
        of them the agent itself."""
        if not ids:
            return None
        candidates = np.ones((1, len(ids)), dtype=bool)
        cone = self.settings.look_cone_half_deg
        return nearest_in_cones([state], ids, centres, candidates, [previous], cone)[0]

    # -- the agent -------------------------------------------------------------------------------

    def fov_deg(self, agent_id: str) -> float:
        """The agent's full horizontal field of view, degrees."""
        scene = self._require()[0].scene
        spec = scene.agents[agent_id]
        if spec.fov_deg is not None:
            return spec.fov_deg
        robot = agent_id == scene.robot or spec.cls == "Robot"
        return self.settings.robot_fov_deg if robot else self.settings.human_fov_deg

    def range_m(self, agent_id: str) -> float:
        """How far the agent sees, metres."""
        spec = self._require()[0].scene.agents[agent_id]
        return spec.range_m if spec.range_m is not None else self.settings.view_range_m

    # -- internals -------------------------------------------------------------------------------

    def _require(self) -> tuple[SceneCaches, SightFrame]:
        if self._caches is None or self._frame is None:
            raise RuntimeError("Visibility.prepare() must be called before any query")
        return self._caches, self._frame

    def _resolve(self, placements: Mapping[str, Pose] | None) -> Mapping[str, Pose]:
        caches, frame = self._require()
        if placements is None:
            return frame.placements
        _check(placements, caches.scene)
        return placements

    def _targets(
        self, ids: Sequence[str], placements: Mapping[str, Pose]
    ) -> tuple[tuple[str, ...], list[MeshData], list[Pose]]:
        """The targets among ``ids`` that have a pose (the others have share 0), their meshes
        and their poses."""
        caches = self._require()[0]
        known: list[str] = []
        meshes: list[MeshData] = []
        poses: list[Pose] = []
        for i in ids:
            pose = placements.get(i)
            if pose is None:
                pose = self._pose_of(i, placements)
                if pose is None:
                    continue
            known.append(i)
            meshes.append(caches.shape(i))
            poses.append(pose)
        return TargetIds(known), meshes, poses

    def _pose_of(self, item: str, placements: Mapping[str, Pose]) -> Pose | None:
        caches, frame = self._require()
        if item in placements:
            return placements[item]
        if item in frame.bodies:
            return frame.bodies[item]
        if item not in caches.scene.entities and item not in caches.scene.agents:
            raise KeyError(f"unknown entity or agent {item!r}")
        return None

    def _layers(self, placements: Mapping[str, Pose], prepared: bool | None = None) -> list[Layer]:
        """The layers of ``placements`` (``prepared``: whether they are the prepared ones, if
        known), built once a frame."""
        caches, frame = self._require()
        entry = frame.placed(placements, prepared)
        if entry.layers is None:
            entry.layers = caches.build_layers(entry.placements, frame.bodies)
        return entry.layers
