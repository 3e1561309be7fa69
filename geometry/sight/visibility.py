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

This module is the facade (the frame, the queries, the layers and the caches); the questions it
casts rays for, their sample points and the in-view tests are in :mod:`geometry.sight.queries`,
the casting through the layers in :mod:`geometry.sight.casting`, the use of the occlusion cache
in :mod:`geometry.sight.cached_views`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import MeshData, mesh_data, sample_count
from geometry.settings import GeometrySettings
from geometry.sight.cached_views import ViewRecall
from geometry.sight.casting import BodyExits, cast_rays
from geometry.sight.gaze import nearest_in_cones
from geometry.sight.layers import Layer, LayerBuilder, LayerCache, LayerKey
from geometry.sight.occlusion_cache import (
    ViewCache,
    mostly_moved,
    moved_between,
)
from geometry.sight.queries import SightQuery, in_view, sample_points
from geometry.sight.raycast import EmbreeRayCaster, RayCaster
from geometry.sight.rays import ranks_by_length, rays_to_reach
from geometry.types import AgentState, Pose, Scene

FloatArray = NDArray[np.float64]

#: how many rays a batch needs for a cap to cast them in two stages (see :class:`Visibility`)
STAGED_FROM = 1024

#: how many sets of placements other than the prepared ones a frame remembers the layers of
_LAYERS_MEMO_SIZE = 64


def _first(item: tuple[str, Pose]) -> str:
    return item[0]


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
        self._staged_from = staged_from
        self._new_caster = caster
        size = max(2, cache_size)
        self._cache_size = size
        self._builder = LayerBuilder(caster, self._shape, self._half_size)
        self._static = LayerCache(size)
        self._dynamic = LayerCache(size)
        self._single = LayerCache(4 * size)
        self._scene: Scene | None = None
        self._placements: Mapping[str, Pose] = {}
        self._bodies: dict[str, Pose] = {}
        self._present: dict[str, AgentState] = {}
        self._meshes: dict[str, MeshData] = {}
        self._halves: dict[str, FloatArray] = {}
        self._prepared: list[Layer] = []
        #: this frame's observers whose rays may start where they leave their own body's box
        self._exits = BodyExits(self._half_size)
        #: this frame's visible shares against the prepared placements: (agent, the cap they
        #: were computed up to) -> (its state, target -> share)
        self._shares_memo: dict[tuple[str, float], tuple[AgentState, dict[str, float]]] = {}
        #: this frame's layers of other placements: (a copy of the placements, their layers)
        self._layers_memo: list[tuple[dict[str, Pose], list[Layer]]] = []
        #: each view's ray results, kept across frames (see :mod:`geometry.sight.cached_views`)
        self._recall = ViewRecall(
            sample_count(self.settings.visibility_samples), 8 * size, self._half_size, self._exits
        )
        #: what the layers held last frame (placements and bodies)
        self._held: Mapping[str, Pose] = {}
        #: whether this frame's views at the prepared placements use their caches (not when
        #: most of what the layers hold moved since the last frame: they would drop it all; the
        #: first frame of a scene keeps its results)
        self._recalling = True

    # -- the frame -------------------------------------------------------------------------------

    def prepare(
        self,
        placements: Mapping[str, Pose],
        scene: Scene,
        agents: Mapping[str, AgentState] | None = None,
    ) -> None:
        """Take a frame: the entities at ``placements`` (an entity absent from it is not in the
        scene: its position is unknown) and the bodies of the present ``agents``.

        :raises KeyError: a placement or an agent the scene does not know
        """
        _check(placements, scene)
        bodies: dict[str, Pose] = {}
        present: dict[str, AgentState] = {}
        for agent_id, state in (agents or {}).items():
            if agent_id not in scene.agents:
                raise KeyError(f"unknown agent {agent_id!r}")
            if state.present:
                bodies[agent_id] = state.body
                present[agent_id] = state
        if scene is not self._scene:
            for cache in (self._static, self._dynamic, self._single):
                cache.clear()
            self._recall.clear()
            self._held = {}
            self._meshes.clear()
            self._halves.clear()
            self._builder.clear()
            self._scene = scene
        held, last = {**placements, **bodies}, self._prepared
        self._recalling = not self._held or not mostly_moved(self._held, held)
        kept = self._kept_layers(last, self._held, held) if self._recalling else []
        self._held = held
        self._placements = dict(placements)
        self._bodies = bodies
        self._present = present
        self._prepared = []
        self._shares_memo.clear()
        self._layers_memo.clear()
        self._exits.new_frame(bodies)
        self._recall.new_frame(self._placements, bodies)
        # built now, not in the first query; last frame's of a kind none of whose items moved
        self._prepared = self._build_layers(self._placements, kept)

    @property
    def scene(self) -> Scene:
        """The prepared scene."""
        return self._require_scene()

    @property
    def placements(self) -> Mapping[str, Pose]:
        """The prepared placements."""
        self._require_scene()
        return self._placements

    @property
    def present(self) -> Mapping[str, AgentState]:
        """The prepared agents that are present, with their states."""
        self._require_scene()
        return self._present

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
        the same list of targets share the work of resolving them."""
        placed = self._resolve(placements)
        prepared = self._is_prepared(placed)
        results: list[dict[str, float]] = []
        queries: list[SightQuery] = []
        #: per request asked: its shares, what was computed for it (``None``: all of them), its
        #: memo
        pending: list[tuple[dict[str, float], list[str] | None, dict[str, float] | None]] = []
        resolved: dict[int, tuple[list[str], list[MeshData], list[Pose]]] = {}
        for agent_id, state, targets in requests:
            ids = targets if isinstance(targets, list) else list(targets)
            memo = self._memo_of(agent_id, state, prepared, up_to) if state.present else None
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
            entry = resolved.get(id(todo))
            if entry is None:
                entry = self._targets(todo, placed)
                if todo is ids:  # the caller's list: others may pass it too
                    resolved[id(todo)] = entry
            if entry[0]:
                queries.append(SightQuery(agent_id, state, *entry, frozenset(), len(pending) - 1))
        if queries:
            layers = [(layer, True) for layer in self._layers(placed, prepared)]
            views = (
                self._recall.views_of(queries, placed, prepared)
                if self._recalling or not prepared
                else None
            )
            computed_all = self._shares(queries, layers, views, up_to)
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

    def _targets(
        self, ids: Sequence[str], placements: Mapping[str, Pose]
    ) -> tuple[list[str], list[MeshData], list[Pose]]:
        """The targets among ``ids`` that have a pose (the others have share 0), their meshes
        and their poses."""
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
            meshes.append(self._shape(i))
            poses.append(pose)
        return known, meshes, poses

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
        placed = self._resolve(placements)
        if not state.present:
            return 0.0
        query = SightQuery(
            agent_id,
            state,
            [target_id],
            [self._shape(target_id)],
            [pose],
            frozenset({target_id}),
        )
        layers = [(layer, True) for layer in self._layers(placed)]
        layers.append((self._layer(((target_id, pose),), self._single), False))
        (share,) = self._shares([query], layers, up_to=up_to)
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
        scene = self._require_scene()
        spec = scene.agents[agent_id]
        if spec.fov_deg is not None:
            return spec.fov_deg
        robot = agent_id == scene.robot or spec.cls == "Robot"
        return self.settings.robot_fov_deg if robot else self.settings.human_fov_deg

    def range_m(self, agent_id: str) -> float:
        """How far the agent sees, metres."""
        spec = self._require_scene().agents[agent_id]
        return spec.range_m if spec.range_m is not None else self.settings.view_range_m

    # -- internals -------------------------------------------------------------------------------

    def _shares(
        self,
        queries: Sequence[SightQuery],
        layers: Sequence[tuple[Layer, bool]],
        views: tuple[Mapping[str, Pose], Sequence[ViewCache]] | None = None,
        up_to: float = 1.0,
    ) -> list[FloatArray]:
        """The visible share of each query's targets (meshes at poses) over ``layers``, up to
        ``up_to`` (see :meth:`visible_shares`), all the queries' rays in one batch per layer
        and stage; in a layer marked ``True`` a query's rays pass through the meshes of its
        ``passing`` ids. ``views``: what the layers hold and each query's view cache (queries
        passing through nothing but their own body): the rays whose results it keeps are not
        cast again.

        With a cap below 1 (and at least ``staged_from`` rays), rays are cast in two stages:
        first, for each target, as many of its rays in view as would make the cap, the shortest
        (to the points on its side that faces the eye, the likeliest seen), then the rest of the
        targets those did not decide."""
        count = sample_count(self.settings.visibility_samples)
        sizes = [len(query.ids) for query in queries]
        offset = sum(sizes)
        points = sample_points(queries, count)
        vectors, lengths, kept = in_view(
            queries, points, self.fov_deg, self.range_m, self.settings.vertical_fov_deg
        )
        owner = kept // count  # each ray's target, among all the queries' targets
        reached = np.zeros(len(kept), dtype=bool)
        pending = np.arange(len(kept), dtype=np.intp)  # the rays whose result is not known
        slots: list[tuple[ViewCache, NDArray[np.intp], NDArray[np.intp], slice]] = []
        if views is not None and len(kept):
            pending, slots = self._recall.recall(queries, layers, views, points, kept, reached)
        needed = rays_to_reach(up_to, count)
        cast: list[NDArray[np.intp]] = []

        def cast_now(rays: NDArray[np.intp]) -> None:
            if len(rays):
                reached[rays] = cast_rays(
                    queries, layers, sizes, vectors[rays], lengths[rays], owner[rays], self._exits
                )
                cast.append(rays)

        if needed < count and len(pending) >= self._staged_from:
            # how many more of its rays each target needs to reach, then its pending rays' ranks
            want = np.maximum(needed - np.bincount(owner[reached], minlength=offset), 0)
            wanted = want[owner[pending]]
            rank = ranks_by_length(owner[pending], lengths[pending])
            cast_now(pending[rank < wanted])
            seen = np.bincount(owner[reached], minlength=offset)
            cast_now(pending[(rank >= wanted) & (seen[owner[pending]] < needed)])
        else:
            cast_now(pending)
        if slots:
            done = np.ones(len(kept), dtype=bool)  # known before, or cast now
            done[pending] = False
            for rays in cast:
                done[rays] = True
            for cache, rows, columns, part in slots:
                mine = done[part]
                cache.known[rows[mine], columns[mine]] = True
                cache.reached[rows[mine], columns[mine]] = reached[part][mine]
        seen = np.bincount(owner[reached], minlength=offset)
        shares = np.where(seen >= needed, up_to, seen / count)
        bounds = np.cumsum([0, *sizes])
        return [shares[bounds[q] : bounds[q + 1]] for q in range(len(queries))]

    def _half_size(self, item: str) -> FloatArray:
        """Half the size of an entity's or agent's mesh (centred on its bounds)."""
        half = self._halves.get(item)
        if half is None:
            half = self._halves[item] = self._shape(item).extents / 2.0
        return half

    def _is_prepared(self, placements: Mapping[str, Pose]) -> bool:
        """Whether ``placements`` are the prepared ones (the same object, or equal)."""
        return placements is self._placements or placements == self._placements

    def _memo_of(
        self, agent_id: str, state: AgentState, prepared: bool, up_to: float
    ) -> dict[str, float] | None:
        """This frame's remembered shares (computed up to ``up_to``) for the agent in that state,
        when the placements asked about are the ``prepared`` ones (``None`` otherwise: nothing
        is remembered for others)."""
        if not prepared:
            return None
        key = (agent_id, up_to)
        entry = self._shares_memo.get(key)
        if entry is None or not (entry[0] is state or entry[0] == state):
            entry = (state, {})
            self._shares_memo[key] = entry
        return entry[1]

    def _require_scene(self) -> Scene:
        if self._scene is None:
            raise RuntimeError("Visibility.prepare() must be called before any query")
        return self._scene

    def _resolve(self, placements: Mapping[str, Pose] | None) -> Mapping[str, Pose]:
        self._require_scene()
        if placements is None:
            return self._placements
        _check(placements, self._require_scene())
        return placements

    def _pose_of(self, item: str, placements: Mapping[str, Pose]) -> Pose | None:
        if item in placements:
            return placements[item]
        if item in self._bodies:
            return self._bodies[item]
        scene = self._require_scene()
        if item not in scene.entities and item not in scene.agents:
            raise KeyError(f"unknown entity or agent {item!r}")
        return None

    def _shape(self, item: str) -> MeshData:
        mesh = self._meshes.get(item)
        if mesh is not None:
            return mesh
        scene = self._require_scene()
        if item in scene.entities:
            mesh = mesh_data(scene.entities[item].shape, owner=item)
        elif item in scene.agents:
            mesh = mesh_data(scene.agents[item].shape, owner=item)
        else:
            raise KeyError(f"unknown entity or agent {item!r}")
        self._meshes[item] = mesh
        return mesh

    def _layers(self, placements: Mapping[str, Pose], prepared: bool | None = None) -> list[Layer]:
        """The layers of ``placements`` (``prepared``: whether they are the prepared ones, if
        known)."""
        if prepared is None:
            prepared = self._is_prepared(placements)
        if self._prepared and prepared:
            return self._prepared
        for snapshot, layers in self._layers_memo:
            if snapshot == placements:
                return layers
        layers = self._build_layers(placements)
        if self._prepared:  # not while preparing: the prepared layers are kept apart
            self._layers_memo.append((dict(placements), layers))
            del self._layers_memo[:-_LAYERS_MEMO_SIZE]
        return layers

    def _kept_layers(
        self, last: Sequence[Layer], old: Mapping[str, Pose], new: Mapping[str, Pose]
    ) -> list[Layer]:
        """Of last frame's prepared layers (``old``: what they held), those none of whose items
        moved, appeared or went away in ``new``: the same layer (its precision frame too)."""
        if not last or not old:
            return []
        entities = self._require_scene().entities
        # a kind: whether static (a body is dynamic)
        moved = {i in entities and not entities[i].movable for i in moved_between(old, new)}
        return [layer for layer in last if layer.static not in moved]

    def _build_layers(
        self, placements: Mapping[str, Pose], kept: Sequence[Layer] = ()
    ) -> list[Layer]:
        """The layers of ``placements`` (and the bodies): static first, then dynamic; those of
        ``kept`` (by kind) as they are."""
        reused = {layer.static: layer for layer in kept}
        layers: list[Layer] = []
        for static, cache in ((True, self._static), (False, self._dynamic)):
            layer = reused.get(static)
            if layer is None:
                items = self._items_of(placements, static)
                layer = self._layer(tuple(items), cache, static=static) if items else None
            if layer is not None:
                layers.append(layer)
        return layers

    def _items_of(self, placements: Mapping[str, Pose], static: bool) -> list[tuple[str, Pose]]:
        """The ``(id, pose)`` pairs of one kind of layer, in id order: the furniture, or the
        movable objects and the bodies."""
        entities = self._require_scene().entities
        if static:
            return sorted(
                ((i, p) for i, p in placements.items() if not entities[i].movable), key=_first
            )
        return sorted(
            [(i, p) for i, p in placements.items() if entities[i].movable]
            + list(self._bodies.items()),
            key=_first,
        )

    def _layer(self, items: LayerKey, cache: LayerCache, static: bool = False) -> Layer:
        layer = cache.get(items)
        if layer is None:
            layer = self._builder.build(items, static)
            cache.put(items, layer)
        return layer
