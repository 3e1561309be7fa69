"""The questions :class:`~geometry.sight.visibility.Visibility` casts rays for: one agent's targets
(:class:`SightQuery`), their sample points, and which of them lie in the agent's field of view and
range (the rays to cast, see :mod:`geometry.sight.casting`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import MeshData, rotation_matrix, sample_points_many
from geometry.sight.kernels import in_view as compiled_in_view
from geometry.types import AgentState, Pose

FloatArray = NDArray[np.float64]


class TargetIds(tuple[str, ...]):
    """A query's target ids: a tuple that computes its hash once, as it keys the frame's memos
    (several times a frame, with a few hundred ids)."""

    _hash: int

    def __hash__(self) -> int:
        try:
            return self._hash
        except AttributeError:
            self._hash = super().__hash__()
            return self._hash


@dataclass(frozen=True, slots=True)
class SightQuery:
    """One agent's visibility question: the share of each target (its mesh at its pose)."""

    agent_id: str
    state: AgentState
    #: the targets (a tuple: it names them in memos; a :class:`TargetIds` hashes once)
    ids: tuple[str, ...]
    meshes: Sequence[MeshData]
    poses: Sequence[Pose]
    #: the ids whose meshes its rays pass through (the target, when asked about another pose)
    passing: frozenset[str]
    #: the caller's reference
    tag: int = 0


def sample_points(queries: Sequence[SightQuery], count: int) -> list[FloatArray]:
    """Each query's sample points, ``(targets x count, 3)``; each target's computed once,
    however many queries ask about it (the same id at an equal pose)."""
    firsts, run_of = _runs(queries)
    if len(firsts) == 1:  # every query asks about the same targets: no need to find them out
        only = firsts[0]
        points = sample_points_many(only.meshes, only.poses, count).reshape(-1, 3)
        return [points] * len(queries)
    meshes, poses, rows = _unique_targets(firsts)
    samples = sample_points_many(meshes, poses, count)
    of_run = [samples[np.asarray(row, dtype=np.intp)].reshape(-1, 3) for row in rows]
    return [of_run[r] for r in run_of]


def _runs(queries: Sequence[SightQuery]) -> tuple[list[SightQuery], list[int]]:
    """The first query of each run of queries that ask about the same targets (the same lists
    of ids and poses as the query before), and each query's run."""
    firsts: list[SightQuery] = []
    run_of: list[int] = []
    for q, query in enumerate(queries):
        if not (q and query.ids is queries[q - 1].ids and query.poses is queries[q - 1].poses):
            firsts.append(query)
        run_of.append(len(firsts) - 1)
    return firsts, run_of


def _unique_targets(
    queries: Sequence[SightQuery],
) -> tuple[list[MeshData], list[Pose], list[list[int]]]:
    """The distinct targets of the queries (by id and pose), their meshes and poses, and for
    each query its targets' indices among them."""
    #: by id: each pose it is asked at, and that target's index
    unique: dict[str, list[tuple[Pose, int]]] = {}
    meshes: list[MeshData] = []
    poses: list[Pose] = []
    rows: list[list[int]] = []
    for query in queries:
        row: list[int] = []
        for ident, mesh, pose in zip(query.ids, query.meshes, query.poses, strict=True):
            seen = unique.get(ident)
            k = -1
            for asked, index in seen or ():
                if asked is pose or asked == pose:
                    k = index
                    break
            if k < 0:
                k = len(meshes)
                if seen is None:
                    unique[ident] = [(pose, k)]
                else:
                    seen.append((pose, k))
                meshes.append(mesh)
                poses.append(pose)
            row.append(k)
        rows.append(row)
    return meshes, poses, rows


def in_view(
    queries: Sequence[SightQuery],
    points: Sequence[FloatArray],
    fov_deg: Callable[[str], float],
    range_m: Callable[[str], float],
    vertical_fov_deg: float,
) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """For each query's points (in order), the vectors from its agent's eye to the points in
    the agent's field of view and range, their lengths, and their indices among all the
    points, end to end."""
    half_fov = [fov_deg(q.agent_id) / 2.0 for q in queries]
    ranges = [range_m(q.agent_id) for q in queries]
    half_vertical = vertical_fov_deg / 2.0
    if max(half_fov, default=0.0) < 90.0 and half_vertical < 90.0:
        return _in_view_without_angles(queries, points, half_fov, ranges, half_vertical)
    sizes = [len(p) for p in points]
    eyes = np.array([q.state.head.position for q in queries], dtype=np.float64).reshape(-1, 3)
    vectors = (np.concatenate(points) if points else np.zeros((0, 3))) - np.repeat(
        eyes, sizes, axis=0
    )
    lengths = np.sqrt(np.einsum("ij,ij->i", vectors, vectors))
    local = np.empty_like(vectors)  # x along each agent's gaze
    start = 0
    for query, size in zip(queries, sizes, strict=True):
        local[start : start + size] = vectors[start : start + size] @ rotation_matrix(
            query.state.head
        )
        start += size
    in_range = (lengths <= np.repeat(ranges, sizes)) & (lengths > 0)
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    horizontal = np.degrees(np.arctan2(np.abs(y), x))
    vertical = np.degrees(np.arctan2(np.abs(z), np.hypot(x, y)))
    inside = (horizontal <= np.repeat(half_fov, sizes)) & (vertical <= half_vertical) & in_range
    rays = np.flatnonzero(inside)
    return vectors.take(rays, axis=0), lengths[rays], rays


def _in_view_without_angles(
    queries: Sequence[SightQuery],
    points: Sequence[FloatArray],
    half_fov: Sequence[float],
    ranges: Sequence[float],
    half_vertical: float,
) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """:func:`in_view` when every half field is under 90 degrees, in a kernel: there an
    angle test needs no angle (``atan2(|b|, a) <= h`` is ``a > 0`` and
    ``b^2 <= a^2 tan^2 h``; the vertical one, from the horizontal plane, likewise)."""
    everything = (
        np.ascontiguousarray(np.concatenate(points), dtype=np.float64)
        if points
        else np.zeros((0, 3))
    )
    n = len(everything)
    vectors, lengths, kept = np.empty((n, 3)), np.empty(n), np.empty(n, dtype=np.intp)
    count = compiled_in_view(
        np.array([q.state.head.position for q in queries], dtype=np.float64).reshape(-1, 3),
        np.array([rotation_matrix(q.state.head) for q in queries]).reshape(-1, 3),
        np.array([math.tan(math.radians(h)) ** 2 for h in half_fov], dtype=np.float64),
        np.array(ranges, dtype=np.float64),
        math.tan(math.radians(half_vertical)) ** 2,
        np.array([len(p) for p in points], dtype=np.intp),
        everything,
        vectors,
        lengths,
        kept,
    )
    return vectors[:count], lengths[:count], kept[:count]
