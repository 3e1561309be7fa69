"""A batch of visibility rays, from the agents' eyes to the targets' sample points, and the
helpers that cast them (see :mod:`geometry.sight.visibility`): where a ray leaves a box it starts
in, and first hits past the meshes a ray passes through.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from geometry.sight.kernels import box_exits
from geometry.sight.kernels import ranks_by_length as compiled_ranks_by_length
from geometry.sight.raycast import MAX_SKIPS, SKIP_STEP, RayCaster

FloatArray = NDArray[np.float64]

#: how far short of a sample point a hit on another mesh may be and still not hide it, metres
POINT_TOLERANCE = 1e-6


def local_box_exit(
    local_origins: FloatArray, local_directions: FloatArray, half: FloatArray
) -> FloatArray:
    """How far each ray, from inside a box and in the box's frame, goes before it leaves the box
    (``half``: its half size, ``(3,)`` or one row per ray), in a kernel: per axis, the
    larger of the distances to the two faces (a zero component on a face, 0 / 0: never), the
    least of the three."""
    origins = np.ascontiguousarray(local_origins, dtype=np.float64)
    halves = np.ascontiguousarray(np.broadcast_to(half, origins.shape), dtype=np.float64)
    exits = np.empty(len(origins))
    box_exits(origins, np.ascontiguousarray(local_directions, dtype=np.float64), halves, exits)
    return exits


def rays_to_reach(up_to: float, count: int) -> int:
    """How many of a target's ``count`` sample rays must reach it for its share to make
    ``up_to`` (``count + 1``: it never does); compared as the share is (``k / count``)."""
    return next((k for k in range(count + 1) if k / count >= up_to), count + 1)


def ranks_by_length(groups: NDArray[np.intp], lengths: FloatArray) -> NDArray[np.intp]:
    """Each ray's rank by length (the shortest first; equal lengths in their order) among the
    rays of its group (``groups`` sorted: each target's rays together), in a kernel (an
    insertion sort per target: a handful of rays each)."""
    ranks = np.empty(len(groups), dtype=np.intp)
    compiled_ranks_by_length(
        np.ascontiguousarray(groups, dtype=np.intp),
        np.ascontiguousarray(lengths, dtype=np.float64),
        ranks,
    )
    return ranks


def aabb(box: tuple[FloatArray, FloatArray, FloatArray]) -> tuple[FloatArray, FloatArray]:
    """The world axis-aligned box around a box (rotation, centre, half size)."""
    rotation, centre, half = box
    extent = np.abs(rotation) @ half
    return centre - extent, centre + extent


@dataclass(slots=True)
class Rays:
    """A batch of rays from the agents' eyes to sample points, and what each hits first so far."""

    origins: FloatArray
    #: unit
    directions: FloatArray
    #: from the eye to the sample point
    lengths: FloatArray
    #: the index of each ray's target among the batch's targets
    owner: NDArray[np.intp]
    #: the index of each ray's query (non-decreasing: each query's rays are together)
    query: NDArray[np.intp]
    #: how many queries
    queries: int
    best: FloatArray = field(init=False)
    best_is_target: NDArray[np.bool_] = field(init=False)
    #: query ``q``'s rays are ``bounds[q]:bounds[q + 1]``
    bounds: list[int] = field(init=False)

    def __post_init__(self) -> None:
        self.best = np.full(len(self.owner), np.inf)
        self.best_is_target = np.zeros(len(self.owner), dtype=bool)
        self.bounds = np.searchsorted(self.query, np.arange(self.queries + 1)).tolist()

    def of_query(self, q: int) -> slice:
        return slice(self.bounds[q], self.bounds[q + 1])

    def reached(self) -> NDArray[np.bool_]:
        """The rays whose first hit so far is their target, or nothing before their point."""
        reached: NDArray[np.bool_] = self.best_is_target | (
            self.best >= self.lengths - POINT_TOLERANCE
        )
        return reached


def hits_one_of(index: NDArray[np.intp], skip: NDArray[np.intp]) -> NDArray[np.bool_]:
    """Whether each ray's hit (``index``) is one of its ``skip`` meshes (a row per ray)."""
    hits: NDArray[np.bool_] = index == skip[:, 0]
    for column in range(1, skip.shape[1]):
        hits |= index == skip[:, column]
    return hits


def first_hits_skipping_rays(
    caster: RayCaster,
    origins: FloatArray,
    directions: FloatArray,
    skip: NDArray[np.intp] | None,
) -> tuple[NDArray[np.intp], FloatArray]:
    """:func:`geometry.sight.raycast.first_hits_skipping` with a skip list per ray: ``skip[r]``
    holds the mesh indices ray ``r`` passes through (padded with indices no mesh has); directions
    are unit. A ray that hits one of its skipped meshes starts again just past the hit (at most
    ``MAX_SKIPS`` times; then it counts as a miss)."""
    index, distance = caster.first_hit_indices(origins, directions)
    if skip is None or len(index) == 0:
        return index, distance
    for _ in range(MAX_SKIPS):
        again = np.flatnonzero(hits_one_of(index, skip))
        if len(again) == 0:
            return index, distance
        travelled = distance[again] + SKIP_STEP
        i, t = caster.first_hit_indices(
            origins[again] + directions[again] * travelled[:, None], directions[again]
        )
        index[again] = i
        distance[again] = travelled + t
    give_up = hits_one_of(index, skip)
    index[give_up] = -1
    distance[give_up] = np.inf
    return index, distance
