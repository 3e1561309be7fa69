"""The glue between :class:`~geometry.sight.visibility.Visibility`'s queries and the occlusion cache
(:mod:`geometry.sight.occlusion_cache`): each query's view cache at the placements asked about, what
its rays depend on besides the targets and the occluders' poses, what moved between two
snapshots of what the layers hold, and the results the caches hold for the rays in view.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import rotation_matrices
from geometry.sight.casting import BodyExits
from geometry.sight.layers import Layer
from geometry.sight.occlusion_cache import (
    BOX_MARGIN_M,
    Changes,
    OcclusionCache,
    ViewCache,
    ViewState,
    moved_between,
)
from geometry.sight.queries import SightQuery
from geometry.sight.raycast import precision_frame
from geometry.types import Pose

FloatArray = NDArray[np.float64]


class ViewRecall:
    """Each view's ray results, kept across frames, and this frame's snapshots and moves.

    :param samples: the sample points per target
    :param size: how many views are kept, the least recently used going first
    :param half_size: half the size of an entity's or agent's mesh
    :param exits: the frame's observers whose rays start where they leave their body's box
    """

    def __init__(
        self,
        samples: int,
        size: int,
        half_size: Callable[[str], FloatArray],
        exits: BodyExits,
    ) -> None:
        self._half_size = half_size
        self._exits = exits
        self._placements: Mapping[str, Pose] = {}
        self._bodies: Mapping[str, Pose] = {}
        #: each view's ray results, kept across frames (see :mod:`geometry.sight.occlusion_cache`)
        self._occlusion = OcclusionCache(samples, size, half_size)
        #: this frame's snapshots of what the layers hold (placements and bodies), by the id of
        #: the placements (kept with them, so that the id is not reused)
        self._snapshots: dict[int, tuple[Mapping[str, Pose], dict[str, Pose]]] = {}
        #: this frame's moves between two snapshots, by their ids (kept with them)
        self._moves: dict[tuple[int, int], tuple[object, object, Changes]] = {}

    @property
    def occlusion(self) -> OcclusionCache:
        """The views' caches."""
        return self._occlusion

    def clear(self) -> None:
        """Forget every view (a new scene)."""
        self._occlusion.clear()

    def new_frame(self, placements: Mapping[str, Pose], bodies: Mapping[str, Pose]) -> None:
        """Take a frame's prepared placements and bodies, forgetting the last frame's snapshots
        and moves."""
        self._placements = placements
        self._bodies = bodies
        self._snapshots.clear()
        self._moves.clear()

    def views_of(
        self, queries: Sequence[SightQuery], placed: Mapping[str, Pose], prepared: bool
    ) -> tuple[Mapping[str, Pose], list[ViewCache]]:
        """What the layers of ``placed`` hold, and each query's view cache: its agent's at
        these placements (told apart from other placements by the ids placed away from the
        prepared ones)."""
        entry = self._snapshots.get(id(placed))
        if entry is None or entry[0] is not placed:
            entry = (placed, {**placed, **self._bodies})
            self._snapshots[id(placed)] = entry
        away = () if prepared else tuple(sorted(moved_between(self._placements, placed)))
        return entry[1], [self._occlusion.view((query.agent_id, away)) for query in queries]

    def _changes(self, old: Mapping[str, Pose], new: Mapping[str, Pose]) -> Changes:
        """What moved between two snapshots, with their old and new boxes: once a frame per
        pair."""
        key = (id(old), id(new))
        entry = self._moves.get(key)
        if entry is None or entry[0] is not old or entry[1] is not new:
            ids = moved_between(old, new)
            poses = [
                (i, pose) for i in ids for pose in (old.get(i), new.get(i)) if pose is not None
            ]
            boxes = self._world_boxes(poses) if poses else np.zeros((0, 2, 3))
            rows = self._occlusion.targets.rows
            moved = np.fromiter((rows[i] for i in ids if i in rows), dtype=np.intp)
            entry = (old, new, Changes(ids, boxes, moved))
            self._moves[key] = entry
        return entry[2]

    def _world_boxes(self, items: Sequence[tuple[str, Pose]]) -> FloatArray:
        """The world axis-aligned boxes ``(n, 2, 3)`` of meshes at poses, widened by
        :data:`~geometry.sight.occlusion_cache.BOX_MARGIN_M`."""
        rotations = rotation_matrices([pose.orientation for _, pose in items])
        centres = np.array([pose.position for _, pose in items], dtype=np.float64)
        halves = np.array([self._half_size(i) for i, _ in items], dtype=np.float64)
        extent = np.einsum("nij,nj->ni", np.abs(rotations), halves) + BOX_MARGIN_M
        return np.stack([centres - extent, centres + extent], axis=1)

    def _view_state(
        self, query: SightQuery, layers: Sequence[tuple[Layer, tuple[float, ...]]]
    ) -> ViewState:
        """What the query's rays depend on besides the targets and the occluders' poses
        (``layers``: each with its precision frame, the small layers first)."""
        marks = tuple(
            (
                frame,
                query.agent_id in layer.index
                and self._exits.box(query.agent_id, query.state, layer) is not None,
            )
            for layer, frame in layers
        )
        return ViewState(query.state.head.position, self._bodies.get(query.agent_id), marks)

    def recall(
        self,
        queries: Sequence[SightQuery],
        layers: Sequence[tuple[Layer, bool]],
        views: tuple[Mapping[str, Pose], Sequence[ViewCache]],
        points: Sequence[FloatArray],
        kept: NDArray[np.intp],
        reached: NDArray[np.bool_],
    ) -> tuple[NDArray[np.intp], list[tuple[ViewCache, NDArray[np.intp], NDArray[np.intp], slice]]]:
        """The kept rays' results the views' caches hold, into ``reached`` (``False`` for the
        rays they do not know); the indices (in
        ``kept``) of the rays to cast, and per query where its rays' results go (its cache,
        their rows and columns there, their slice of ``kept``)."""
        snapshot, caches = views
        count = self._occlusion.samples
        bounds = np.cumsum([0, *(len(query.ids) * count for query in queries)])
        cuts = np.searchsorted(kept, bounds).tolist()
        known = np.zeros(len(kept), dtype=bool)
        slots: list[tuple[ViewCache, NDArray[np.intp], NDArray[np.intp], slice]] = []
        targets = self._occlusion.targets
        placed: dict[int, tuple[Sequence[str], NDArray[np.intp], FloatArray]] = {}
        framed = [
            (layer, precision_frame(layer.caster))
            for layer, _ in sorted(layers, key=lambda lp: lp[0].static)
        ]
        for q, (query, cache) in enumerate(zip(queries, caches, strict=True)):
            entry = placed.get(id(points[q]))
            if entry is None or entry[0] is not query.ids:
                centres = np.array([p.position for p in query.poses], dtype=np.float64)
                entry = placed[id(points[q])] = (query.ids, targets.rows_of(query.ids), centres)
            cache.update(self._view_state(query, framed), snapshot, self._changes)
            cache.centres[entry[1]] = entry[2]
            part = slice(cuts[q], cuts[q + 1])
            local = kept[part] - bounds[q]
            rows = entry[1][local // count]
            columns = local % count
            known[part] = cache.known[rows, columns]
            reached[part] = cache.reached[rows, columns] & known[part]
            slots.append((cache, rows, columns, part))
        return np.flatnonzero(~known), slots
