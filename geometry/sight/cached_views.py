"""The glue between :class:`~geometry.sight.visibility.Visibility`'s queries and the occlusion cache
(:mod:`geometry.sight.occlusion_cache`): each query's view cache at the placements asked about, what
its rays depend on besides the targets and the occluders' poses, what moved between two
snapshots of what the layers hold, and the results the caches hold for the rays in view.

:class:`ViewRecall` keeps the views across frames (their own invalidation is
:meth:`~geometry.sight.occlusion_cache.ViewCache.update`); what it works out for one frame goes
in that frame's :class:`~geometry.sight.frame.SightFrame`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import rotation_matrices
from geometry.sight.frame import SightFrame
from geometry.sight.layers import Layer
from geometry.sight.occlusion_cache import (
    BOX_MARGIN_M,
    Changes,
    OcclusionCache,
    Snapshot,
    ViewCache,
    ViewState,
    moved_between,
)
from geometry.sight.queries import SightQuery
from geometry.sight.raycast import precision_frame
from geometry.types import Pose

FloatArray = NDArray[np.float64]
#: per query: its view cache, its rays' rows and columns there, their slice of the kept rays
Slots = list[tuple[ViewCache, NDArray[np.intp], NDArray[np.intp], slice]]


class ViewRecall:
    """Each view's ray results, kept across frames (the views of one scene).

    :param samples: the sample points per target
    :param size: how many views are kept, the least recently used going first
    :param half_size: half the size of an entity's or agent's mesh
    """

    def __init__(self, samples: int, size: int, half_size: Callable[[str], FloatArray]) -> None:
        self._half_size = half_size
        #: each view's ray results, kept across frames (see :mod:`geometry.sight.occlusion_cache`)
        self._occlusion = OcclusionCache(samples, size, half_size)

    @property
    def occlusion(self) -> OcclusionCache:
        """The views' caches."""
        return self._occlusion

    def views_of(
        self,
        queries: Sequence[SightQuery],
        frame: SightFrame,
        placed: Mapping[str, Pose],
        prepared: bool,
    ) -> tuple[Snapshot, list[ViewCache]]:
        """What the layers of ``placed`` (``prepared``: whether they are the frame's prepared
        placements) hold, and each query's view cache: its agent's at these placements (told
        apart from other placements by the ids placed away from the prepared ones)."""
        entry = frame.placed(placed, prepared)
        away = () if prepared else tuple(sorted(moved_between(frame.placements, placed)))
        views = [self._occlusion.view((query.agent_id, away)) for query in queries]
        return frame.snapshot(entry), views

    def _changes(
        self, moves: dict[tuple[int, int], Changes], old: Snapshot, new: Snapshot
    ) -> Changes:
        """What moved between two snapshots, with their old and new boxes: once a frame per
        pair (``moves``: the frame's, by the snapshots' serials)."""
        key = (old.serial, new.serial)
        change = moves.get(key)
        if change is None:
            ids = moved_between(old.poses, new.poses)
            poses = [
                (i, pose)
                for i in ids
                for pose in (old.poses.get(i), new.poses.get(i))
                if pose is not None
            ]
            boxes = self._world_boxes(poses) if poses else np.zeros((0, 2, 3))
            rows = self._occlusion.targets.rows
            moved = np.fromiter((rows[i] for i in ids if i in rows), dtype=np.intp)
            change = moves[key] = Changes(ids, boxes, moved)
        return change

    def _world_boxes(self, items: Sequence[tuple[str, Pose]]) -> FloatArray:
        """The world axis-aligned boxes ``(n, 2, 3)`` of meshes at poses, widened by
        :data:`~geometry.sight.occlusion_cache.BOX_MARGIN_M`."""
        rotations = rotation_matrices([pose.orientation for _, pose in items])
        centres = np.array([pose.position for _, pose in items], dtype=np.float64)
        halves = np.array([self._half_size(i) for i, _ in items], dtype=np.float64)
        extent = np.einsum("nij,nj->ni", np.abs(rotations), halves) + BOX_MARGIN_M
        return np.stack([centres - extent, centres + extent], axis=1)

    def _view_state(
        self,
        frame: SightFrame,
        query: SightQuery,
        layers: Sequence[tuple[Layer, tuple[float, ...]]],
    ) -> ViewState:
        """What the query's rays depend on besides the targets and the occluders' poses
        (``layers``: each with its precision frame, the small layers first)."""
        marks = tuple(
            (
                precision,
                query.agent_id in layer.index
                and frame.exits.box(query.agent_id, query.state, layer) is not None,
            )
            for layer, precision in layers
        )
        return ViewState(query.state.head.position, frame.bodies.get(query.agent_id), marks)

    def recall(
        self,
        frame: SightFrame,
        queries: Sequence[SightQuery],
        layers: Sequence[tuple[Layer, bool]],
        views: tuple[Snapshot, Sequence[ViewCache]],
        kept: NDArray[np.intp],
        reached: NDArray[np.bool_],
    ) -> tuple[NDArray[np.intp], Slots]:
        """The kept rays' results the views' caches hold, into ``reached`` (``False`` for the
        rays they do not know); the indices (in ``kept``) of the rays to cast, and per query
        where its rays' results go (its cache, their rows and columns there, their slice of
        ``kept``). The queries are at the same placements: the same ids, the same poses."""
        snapshot, caches = views
        count = self._occlusion.samples
        bounds = np.cumsum([0, *(len(query.ids) * count for query in queries)])
        cuts = np.searchsorted(kept, bounds).tolist()
        known = np.zeros(len(kept), dtype=bool)
        slots: Slots = []
        targets = self._occlusion.targets
        #: by the targets' ids: their rows, their centres
        placed: dict[tuple[str, ...], tuple[NDArray[np.intp], FloatArray]] = {}
        framed = [
            (layer, precision_frame(layer.caster))
            for layer, _ in sorted(layers, key=lambda lp: lp[0].static)
        ]

        def changes(old: Snapshot, new: Snapshot) -> Changes:
            return self._changes(frame.moves, old, new)

        for q, (query, cache) in enumerate(zip(queries, caches, strict=True)):
            ids = query.ids
            entry = placed.get(ids)
            if entry is None:
                centres = np.array([p.position for p in query.poses], dtype=np.float64)
                entry = placed[ids] = (targets.rows_of(query.ids), centres)
            cache.update(self._view_state(frame, query, framed), snapshot, changes)
            cache.centres[entry[0]] = entry[1]
            part = slice(cuts[q], cuts[q + 1])
            local = kept[part] - bounds[q]
            rows = entry[0][local // count]
            columns = local % count
            known[part] = cache.known[rows, columns]
            reached[part] = cache.reached[rows, columns] & known[part]
            slots.append((cache, rows, columns, part))
        return np.flatnonzero(~known), slots
