"""The visible shares of queries' targets (:class:`~geometry.sight.queries.SightQuery`): each
target's sample points in its agent's view (:func:`~geometry.sight.queries.in_view`), the rays
to them cast through the layers (:func:`~geometry.sight.casting.cast_rays`), the results the
views' caches hold reused (:class:`~geometry.sight.cached_views.ViewRecall`), and the share of
the rays that reach their points.

A share may be asked up to a cap (``up_to``): ``min(share, up_to)``, for which a target's rays
are cast in two stages, first as many of its shortest as would make the cap, then the rest only
for the targets those did not decide.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from geometry.sight.cached_views import Slots, ViewRecall
from geometry.sight.casting import cast_rays
from geometry.sight.frame import SightFrame
from geometry.sight.layers import Layer
from geometry.sight.occlusion_cache import Snapshot, ViewCache
from geometry.sight.queries import SightQuery, in_view, sample_points
from geometry.sight.rays import ranks_by_length, rays_to_reach

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Sight:
    """What every share is computed with: the sample points per target, each agent's field
    and range, the vertical field, and from how many rays a capped batch is cast in two
    stages."""

    samples: int
    fov_deg: Callable[[str], float]
    range_m: Callable[[str], float]
    vertical_fov_deg: float
    staged_from: int


def cast_shares(
    sight: Sight,
    frame: SightFrame,
    queries: Sequence[SightQuery],
    layers: Sequence[tuple[Layer, bool]],
    recall: tuple[ViewRecall, Snapshot, Sequence[ViewCache]] | None = None,
    up_to: float = 1.0,
) -> list[FloatArray]:
    """The visible share of each query's targets (meshes at poses) over ``layers``, up to
    ``up_to``, all the queries' rays in one batch per layer and stage; in a layer marked
    ``True`` a query's rays pass through the meshes of its ``passing`` ids. ``recall``: the
    views' caches, what the layers hold and each query's view cache (queries passing through
    nothing but their own body): the rays whose results it keeps are not cast again, and the
    results of those cast are kept.

    With a cap below 1 (and at least ``sight.staged_from`` rays), rays are cast in two stages:
    first, for each target, as many of its rays in view as would make the cap, the shortest
    (to the points on its side that faces the eye, the likeliest seen), then the rest of the
    targets those did not decide. The shares are the same either way."""
    count = sight.samples
    sizes = [len(query.ids) for query in queries]
    offset = sum(sizes)
    points = sample_points(queries, count)
    vectors, lengths, kept = in_view(
        queries, points, sight.fov_deg, sight.range_m, sight.vertical_fov_deg
    )
    owner = kept // count  # each ray's target, among all the queries' targets
    reached = np.zeros(len(kept), dtype=bool)
    pending = np.arange(len(kept), dtype=np.intp)  # the rays whose result is not known
    slots: Slots = []
    if recall is not None and len(kept):
        views, snapshot, caches = recall
        pending, slots = views.recall(frame, queries, layers, (snapshot, caches), kept, reached)
    needed = rays_to_reach(up_to, count)
    cast: list[NDArray[np.intp]] = []

    def cast_now(rays: NDArray[np.intp]) -> None:
        if len(rays):
            reached[rays] = cast_rays(
                queries,
                layers,
                sizes,
                vectors.take(rays, axis=0),  # (a row gather: several times faster than [rays])
                lengths[rays],
                owner[rays],
                frame.exits,
            )
            cast.append(rays)

    if needed < count and len(pending) >= sight.staged_from:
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
        _keep(slots, len(kept), pending, cast, reached)
    seen = np.bincount(owner[reached], minlength=offset)
    shares = np.where(seen >= needed, up_to, seen / count)
    bounds = np.cumsum([0, *sizes])
    return [shares[bounds[q] : bounds[q + 1]] for q in range(len(queries))]


def _keep(
    slots: Slots,
    rays: int,
    pending: NDArray[np.intp],
    cast: Sequence[NDArray[np.intp]],
    reached: NDArray[np.bool_],
) -> None:
    """Into each query's view cache, the results of its rays known now (known before, or cast
    now: the staging may leave some of ``pending`` uncast)."""
    done = np.ones(rays, dtype=bool)
    done[pending] = False
    for rays_cast in cast:
        done[rays_cast] = True
    for cache, rows, columns, part in slots:
        mine = done[part]
        cache.known[rows[mine], columns[mine]] = True
        cache.reached[rows[mine], columns[mine]] = reached[part][mine]
