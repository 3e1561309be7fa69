"""The ray-caster seam: a scene of named triangle meshes in world space, and the first mesh each
ray hits.

Two implementations of one contract (:class:`RayCaster`):

- :class:`EmbreeRayCaster`: Intel Embree (through trimesh's ``ray_pyembree`` intersector) over
  one concatenated mesh, with a face -> mesh index array. Fast (millions of rays a second), in
  single precision: distances are recomputed in double precision from the triangle hit.
- :class:`NumpyRayCaster`: a plain vectorised Möller–Trumbore over every (ray, triangle) pair.
  Obviously right, slow; the reference the other is tested against.

Contract: directions need not be unit (they are normalised; a zero direction hits nothing);
distances are along the ray, in the scene's unit, ``inf`` for a miss; triangles are two-sided,
so a ray from inside a closed mesh hits it where it leaves; a hit at distance 0 or less does not
count. A scene is rebuilt whole (:meth:`RayCaster.build`): Embree's build is fast for small
meshes; keep large static meshes in a caster of their own, built once (see
:mod:`geometry.visibility`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Protocol, runtime_checkable

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.intp]

#: a hit closer than this (after the origin) is ignored: the origin lies on that surface
MIN_DISTANCE = 1e-9
#: how far past a skipped hit a ray starts again (see :func:`first_hits_skipping`)
SKIP_STEP = 1e-5
#: the most surfaces of skipped meshes a ray passes through before it is given up as a miss
MAX_SKIPS = 16


@runtime_checkable
class RayCaster(Protocol):
    """A scene of named meshes, and the nearest one each ray hits."""

    @property
    def names(self) -> tuple[str, ...]:
        """The meshes of the scene, in build order (an index in :meth:`first_hit_indices`)."""
        ...

    def build(self, meshes: Mapping[str, tuple[ArrayLike, ArrayLike]]) -> None:
        """Replace the scene with ``meshes``: name -> (vertices (n, 3) float, faces (m, 3) int),
        vertices in world space."""
        ...

    def first_hit_indices(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[IndexArray, FloatArray]:
        """For (k, 3) origins and directions: the index in :attr:`names` of the mesh each ray
        hits first (-1: none), and the distance to it (``inf``: none), both (k,)."""
        ...

    def first_hits(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[list[str | None], FloatArray]:
        """:meth:`first_hit_indices` with names: the mesh each ray hits first (``None``: none)."""
        ...


def _rays(
    origins: ArrayLike, directions: ArrayLike
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Checked (k, 3) origins, unit directions, and which rays have a usable direction."""
    o = np.asarray(origins, dtype=np.float64)
    d = np.asarray(directions, dtype=np.float64)
    if o.size == 0 and d.size == 0:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=bool)
    if o.ndim != 2 or o.shape[1] != 3 or o.shape != d.shape:
        raise ValueError(f"origins and directions must both be (k, 3), not {o.shape}, {d.shape}")
    norm = np.sqrt(np.einsum("ij,ij->i", d, d))
    valid = (norm > 0) & np.isfinite(norm + np.einsum("ij->i", o))
    if valid.all():
        return o, d / norm[:, None], valid
    unit = np.zeros_like(d)
    unit[:, 0] = 1.0  # a harmless direction for the invalid rays, whose hits are dropped
    unit[valid] = d[valid] / norm[valid, None]
    return np.where(valid[:, None], o, 0.0), unit, valid


class _ConcatenatedCaster:
    """What both casters share: the scene as one mesh, with the mesh index of each face."""

    def __init__(self) -> None:
        self._names: tuple[str, ...] = ()
        self._vertices: FloatArray = np.zeros((0, 3))
        self._faces: NDArray[np.int64] = np.zeros((0, 3), dtype=np.int64)
        self._face_owner: IndexArray = np.zeros(0, dtype=np.intp)
        self._names_array: NDArray[np.object_] = np.array([None], dtype=object)

    @property
    def names(self) -> tuple[str, ...]:
        return self._names

    @property
    def triangle_count(self) -> int:
        return len(self._faces)

    def build(self, meshes: Mapping[str, tuple[ArrayLike, ArrayLike]]) -> None:
        names: list[str] = []
        vertices: list[FloatArray] = []
        faces: list[NDArray[np.int64]] = []
        owners: list[IndexArray] = []
        offset = 0
        for name, (mesh_vertices, mesh_faces) in meshes.items():
            v = np.asarray(mesh_vertices, dtype=np.float64).reshape(-1, 3)
            f = np.asarray(mesh_faces, dtype=np.int64).reshape(-1, 3)
            if len(f) and (f.min() < 0 or f.max() >= len(v)):
                raise ValueError(f"mesh {name!r}: a face indexes a vertex that does not exist")
            owners.append(np.full(len(f), len(names), dtype=np.intp))
            names.append(name)
            vertices.append(v)
            faces.append(f + offset)
            offset += len(v)
        self._names = tuple(names)
        self._names_array = np.array([*names, None], dtype=object)  # index -1 -> None
        self._vertices = np.concatenate(vertices) if vertices else np.zeros((0, 3))
        self._faces = np.concatenate(faces) if faces else np.zeros((0, 3), dtype=np.int64)
        self._face_owner = np.concatenate(owners) if owners else np.zeros(0, dtype=np.intp)
        self._commit()

    def _commit(self) -> None:
        """Prepare the concatenated arrays for queries."""

    def _first_faces(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[IndexArray, FloatArray]:
        """The face each (valid, unit) ray hits first (-1: none) and the distance to it."""
        raise NotImplementedError

    def first_hit_indices(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[IndexArray, FloatArray]:
        o, d, valid = _rays(origins, directions)
        index = np.full(len(o), -1, dtype=np.intp)
        distance = np.full(len(o), np.inf)
        if len(self._faces) == 0 or not valid.any():
            return index, distance
        face, dist = self._first_faces(o[valid], d[valid])
        hit = face >= 0
        rays = np.flatnonzero(valid)[hit]
        index[rays] = self._face_owner[face[hit]]
        distance[rays] = dist[hit]
        return index, distance

    def first_hits(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[list[str | None], FloatArray]:
        index, distance = self.first_hit_indices(origins, directions)
        names: list[str | None] = self._names_array[index].tolist()
        return names, distance


class EmbreeRayCaster(_ConcatenatedCaster):
    """Embree (trimesh's ``ray_pyembree.RayMeshIntersector``) over the concatenated scene."""

    def __init__(self) -> None:
        super().__init__()
        self._intersector: object | None = None

    def _commit(self) -> None:
        from trimesh.ray.ray_pyembree import RayMeshIntersector  # noqa: PLC0415 - optional C lib

        self._intersector = None
        if len(self._faces):
            mesh = trimesh.Trimesh(self._vertices, self._faces, process=False, validate=False)
            self._intersector = RayMeshIntersector(mesh)
            # build the BVH now, not in the first query
            self._intersector.intersects_first(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]))

    def _first_faces(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[IndexArray, FloatArray]:
        assert self._intersector is not None
        face: IndexArray = np.asarray(
            self._intersector.intersects_first(origins, directions),  # type: ignore[attr-defined]
            dtype=np.intp,
        )
        distance = np.full(len(face), np.inf)
        hit = np.flatnonzero(face >= 0)
        if len(hit):
            triangles = self._vertices[self._faces[face[hit]]]  # (h, 3, 3)
            normal = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.einsum("ij,ij->i", triangles[:, 0] - origins[hit], normal) / np.einsum(
                    "ij,ij->i", directions[hit], normal
                )
            # a ray along its triangle's plane: the distance to the triangle's centre instead
            flat = ~np.isfinite(t)
            t[flat] = np.einsum(
                "ij,ij->i", triangles[flat].mean(axis=1) - origins[hit][flat], directions[hit][flat]
            )
            distance[hit] = t
            # embree's single precision may report a hit a hair behind the origin
            behind = distance[hit] <= MIN_DISTANCE
            face[hit[behind]] = -1
            distance[hit[behind]] = np.inf
        return face, distance


class NumpyRayCaster(_ConcatenatedCaster):
    """Möller–Trumbore over every (ray, triangle) pair, in chunks of rays, in double precision."""

    #: how many (ray, triangle) pairs one chunk computes at once (memory: ~100 bytes a pair)
    pairs_per_chunk = 1_000_000

    def _commit(self) -> None:
        triangles = self._vertices[self._faces]
        self._v0 = triangles[:, 0]
        self._e1 = triangles[:, 1] - triangles[:, 0]
        self._e2 = triangles[:, 2] - triangles[:, 0]

    def _first_faces(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[IndexArray, FloatArray]:
        face = np.full(len(origins), -1, dtype=np.intp)
        distance = np.full(len(origins), np.inf)
        chunk = max(1, self.pairs_per_chunk // len(self._v0))
        for start in range(0, len(origins), chunk):
            rays = slice(start, start + chunk)
            f, t = self._chunk(origins[rays], directions[rays])
            face[rays] = f
            distance[rays] = t
        return face, distance

    def _chunk(self, o: FloatArray, d: FloatArray) -> tuple[IndexArray, FloatArray]:
        p = np.cross(d[:, None, :], self._e2[None, :, :])  # (c, m, 3)
        det = np.einsum("mj,cmj->cm", self._e1, p)
        parallel = np.abs(det) < 1e-14
        inv = 1.0 / np.where(parallel, 1.0, det)
        s = o[:, None, :] - self._v0[None, :, :]
        u = np.einsum("cmj,cmj->cm", s, p) * inv
        q = np.cross(s, self._e1[None, :, :])
        v = np.einsum("cj,cmj->cm", d, q) * inv
        t = np.einsum("mj,cmj->cm", self._e2, q) * inv
        hit = ~parallel & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > MIN_DISTANCE)
        t = np.where(hit, t, np.inf)
        nearest: IndexArray = np.argmin(t, axis=1).astype(np.intp)
        distance: FloatArray = t[np.arange(len(t)), nearest]
        nearest[~np.isfinite(distance)] = -1
        return nearest, distance


def first_hits_skipping(
    caster: RayCaster,
    origins: ArrayLike,
    directions: ArrayLike,
    skip: Collection[int],
) -> tuple[IndexArray, FloatArray]:
    """:meth:`RayCaster.first_hit_indices`, as if the meshes at the indices ``skip`` were not
    there: a ray that hits one starts again just past the hit (at most :data:`MAX_SKIPS` times;
    then it counts as a miss). Distances are from the original origins."""
    o, d, _ = _rays(origins, directions)
    index, distance = caster.first_hit_indices(o, d)
    if not skip or len(o) == 0:
        return index, distance
    skipped = np.fromiter(skip, dtype=np.intp)
    for _ in range(MAX_SKIPS):
        again = np.flatnonzero(np.isin(index, skipped))
        if len(again) == 0:
            return index, distance
        travelled = distance[again] + SKIP_STEP
        i, t = caster.first_hit_indices(o[again] + d[again] * travelled[:, None], d[again])
        index[again] = i
        distance[again] = travelled + t
    give_up = np.isin(index, skipped)
    index[give_up] = -1
    distance[give_up] = np.inf
    return index, distance
