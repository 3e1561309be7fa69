"""The ray-caster seam: a scene of named triangle meshes in world space, and the first mesh each
ray hits.

Two implementations of one contract (:class:`RayCaster`):

- :class:`EmbreeRayCaster`: Intel Embree 4 (through :mod:`geometry.sight.embree`, our ctypes binding
  to the library the ``embreex`` wheel ships; in trimesh's ``ray_pyembree`` frame) over one
  concatenated mesh, with a face -> mesh index array, queried through the sight-ray kernels
  (:mod:`geometry.sight.kernels`: compiled, or their numpy twins). In single precision:
  distances are recomputed in double precision from the triangle hit.
- :class:`NumpyRayCaster`: a plain vectorised Möller–Trumbore over every (ray, triangle) pair,
  in double precision: the reference the other is tested against (every ray meets every
  triangle: for small scenes).

Contract: directions need not be unit (they are normalised; a zero direction hits nothing);
distances are along the ray, in the scene's unit, ``inf`` for a miss; triangles are two-sided,
so a ray from inside a closed mesh hits it where it leaves; a hit at distance 0 or less does not
count. A scene is rebuilt whole (:meth:`RayCaster.build`; ``dynamic=True`` asks for the
cheapest build, for a scene rebuilt every frame); large static meshes go in a caster of their
own, built once (see :mod:`geometry.sight.layers`).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Collection, Mapping, Sequence
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from geometry.sight.embree import BuildQuality, TriangleScene
from geometry.sight.kernels import first_hits, nearest_hits

if TYPE_CHECKING:  # a type the kernels' stub declares
    from geometry.sight._kernels import Caster

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.intp]

#: a hit closer than this (after the origin) is ignored: the origin lies on that surface
MIN_DISTANCE = 1e-9
#: how far past a skipped hit a ray starts again (see :func:`first_hits_skipping`)
SKIP_STEP = 1e-5
#: the most surfaces of skipped meshes a ray passes through before it is given up as a miss
MAX_SKIPS = 16

#: the diagonal of the scene in Embree's single-precision frame (trimesh's wrapper's choice)
_EMBREE_SPAN = 100.0
#: trimesh's zero: a shorter diagonal counts as none
_TRIMESH_TOL_ZERO = 1e-13


@runtime_checkable
class RayCaster(Protocol):
    """A scene of named meshes, and the nearest one each ray hits."""

    @property
    def names(self) -> tuple[str, ...]:
        """The meshes of the scene, in build order (an index in :meth:`first_hit_indices`)."""
        ...

    def build(
        self, meshes: Mapping[str, tuple[ArrayLike, ArrayLike]], *, dynamic: bool = False
    ) -> None:
        """Replace the scene with ``meshes``: name -> (vertices (n, 3) float, faces (m, 3) int),
        vertices in world space. ``dynamic``: the scene is rebuilt often, every frame: an
        implementation may trade query speed for build speed."""
        ...

    def build_joined(
        self,
        names: tuple[str, ...],
        vertices: FloatArray,
        faces: tuple[NDArray[np.int64], ...],
        starts: Sequence[int],
        *,
        dynamic: bool = False,
    ) -> None:
        """:meth:`build` with the meshes' vertices end to end in one ``(n, 3)`` array (mesh
        ``k``'s are rows ``starts[k]:starts[k + 1]``), and each mesh's faces indexing its own
        vertices: a layer that places the same meshes anew every frame builds without
        splitting and joining them again."""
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

    def nearest_hits(
        self,
        origins: FloatArray,
        directions: FloatArray,
        rows: IndexArray,
        starts: FloatArray | None,
        targets: IndexArray,
        best: FloatArray,
        best_is_target: NDArray[np.bool_],
    ) -> None:
        """Cast the rays ``rows`` of a batch ((n, 3) ``origins`` and ``directions``), each from
        ``starts[i]`` along it (``None``: from its origin), and keep each one's nearest hit so
        far: where the first hit (its distance from the origin) is nearer than ``best[row]``,
        ``best[row]`` takes that distance and ``best_is_target[row]`` whether the mesh hit is
        ``targets[i]`` (an index in :attr:`names`). ``best`` and ``best_is_target`` are
        written in place."""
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


def _column_bounds(rows: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The least and the greatest value of each column of ``(n, 3)`` rows (reduced as three
    contiguous columns)."""
    columns = rows.T.copy()
    return columns.min(axis=1), columns.max(axis=1)


class _FaceTable:
    """A scene's faces, concatenated (each mesh's vertex indices offset by the vertices before
    it), with the index of each face's mesh."""

    def __init__(self, faces: NDArray[np.int64], owner: IndexArray) -> None:
        faces.flags.writeable = False
        owner.flags.writeable = False
        self.faces = faces
        self.owner = owner
        self._uint32: NDArray[np.uint32] | None = None
        self._unreferenced: NDArray[np.bool_] | None = None

    @classmethod
    def of(
        cls, names: Sequence[str], faces: Sequence[ArrayLike], counts: Sequence[int]
    ) -> _FaceTable:
        """The table of meshes with these ``faces`` and vertex ``counts``.

        :raises ValueError: a face indexes a vertex its mesh does not have (named)
        """
        parts: list[NDArray[np.int64]] = []
        offset = 0
        for name, mesh_faces, count in zip(names, faces, counts, strict=True):
            f = np.asarray(mesh_faces, dtype=np.int64).reshape(-1, 3)
            if len(f) and (f.min() < 0 or f.max() >= count):
                raise ValueError(f"mesh {name!r}: a face indexes a vertex that does not exist")
            parts.append(f + offset)
            offset += count
        counts = [len(f) for f in parts]
        return cls(
            np.concatenate(parts) if parts else np.zeros((0, 3), dtype=np.int64),
            np.repeat(np.arange(len(parts), dtype=np.intp), counts),
        )

    def referenced(self, vertices: int) -> NDArray[np.bool_] | None:
        """Which of the ``vertices`` the faces use; ``None`` when they use every one (most
        scenes). Made once per table."""
        if self._unreferenced is None or len(self._unreferenced) != vertices:
            used = np.zeros(vertices, dtype=bool)
            used[self.faces] = True
            self._unreferenced = ~used
        return None if not self._unreferenced.any() else ~self._unreferenced

    def uint32(self) -> NDArray[np.uint32]:
        """The faces as Embree's index buffer, read-only (so that a scene shares it rather than
        copying it). Made once per table."""
        if self._uint32 is None:
            faces = self.faces.astype(np.uint32)
            faces.flags.writeable = False
            self._uint32 = faces
        return self._uint32


class _FaceTables:
    """The face tables of recent builds, by the meshes' names, face arrays and vertex counts:
    a scene rebuilt with the same meshes moved (every frame's movable objects) reuses its
    table. Only read-only face arrays (the meshes' own, see :mod:`geometry.scene.meshes`) are
    remembered, by identity; the table holds them, so that an identity stays theirs."""

    def __init__(self, size: int) -> None:
        self._size = size
        #: key -> (the table, the face arrays it was made of: held, so that their identities
        #: stay theirs)
        self._tables: OrderedDict[tuple[object, ...], tuple[_FaceTable, Sequence[ArrayLike]]] = (
            OrderedDict()
        )

    def get(
        self, names: tuple[str, ...], faces: Sequence[ArrayLike], counts: Sequence[int]
    ) -> _FaceTable:
        """The table of meshes with these ``faces`` and vertex ``counts``, remembered if every
        face array is read-only (by the arrays' identities and the counts)."""
        cacheable = all(isinstance(f, np.ndarray) and not f.flags.writeable for f in faces)
        if not cacheable:
            return _FaceTable.of(names, faces, counts)
        key = (names, *(id(f) for f in faces), *counts)
        return self._remembered(key, names, faces, counts)

    def get_joined(
        self, names: tuple[str, ...], faces: tuple[NDArray[np.int64], ...], starts: Sequence[int]
    ) -> _FaceTable:
        """:meth:`get` for meshes given by a tuple of face arrays (remembered by the tuple's
        identity, when its arrays are read-only) and their vertices' offsets ``starts``."""
        counts = np.diff(np.asarray(starts, dtype=np.intp)).tolist()
        if not all(not f.flags.writeable for f in faces):
            return _FaceTable.of(names, faces, counts)
        key = (names, id(faces), *starts)
        return self._remembered(key, names, faces, counts)

    def _remembered(
        self,
        key: tuple[object, ...],
        names: tuple[str, ...],
        faces: Sequence[ArrayLike],
        counts: Sequence[int],
    ) -> _FaceTable:
        entry = self._tables.get(key)
        if entry is not None:
            self._tables.move_to_end(key)
            return entry[0]
        table = _FaceTable.of(names, faces, counts)
        self._tables[key] = (table, faces)
        while len(self._tables) > self._size:
            self._tables.popitem(last=False)
        return table


_FACE_TABLES = _FaceTables(size=32)


class _ConcatenatedCaster:
    """What both casters share: the scene as one mesh, with the mesh index of each face."""

    def __init__(self) -> None:
        self._names: tuple[str, ...] = ()
        self._vertices: FloatArray = np.zeros((0, 3))
        self._faces: NDArray[np.int64] = np.zeros((0, 3), dtype=np.int64)
        self._face_owner: IndexArray = np.zeros(0, dtype=np.intp)
        self._table = _FaceTable(self._faces, self._face_owner)
        self._names_array: NDArray[np.object_] = np.array([None], dtype=object)

    @property
    def names(self) -> tuple[str, ...]:
        return self._names

    @property
    def triangle_count(self) -> int:
        return len(self._faces)

    def build(
        self, meshes: Mapping[str, tuple[ArrayLike, ArrayLike]], *, dynamic: bool = False
    ) -> None:
        names = tuple(meshes)
        vertices = [np.asarray(v, dtype=np.float64).reshape(-1, 3) for v, _ in meshes.values()]
        counts = [len(v) for v in vertices]
        table = _FACE_TABLES.get(names, [f for _, f in meshes.values()], counts)
        joined = np.concatenate(vertices) if vertices else np.zeros((0, 3))
        self._install(names, joined, table, dynamic)

    def build_joined(
        self,
        names: tuple[str, ...],
        vertices: FloatArray,
        faces: tuple[NDArray[np.int64], ...],
        starts: Sequence[int],
        *,
        dynamic: bool = False,
    ) -> None:
        """:raises ValueError: the vertices are not ``(n, 3)``, or ``starts`` do not bound one
        block of them per mesh"""
        joined = np.ascontiguousarray(vertices, dtype=np.float64)
        if joined.ndim != 2 or joined.shape[1] != 3:
            raise ValueError(f"vertices must be (n, 3), not {joined.shape}")
        bounds = list(starts)
        if (
            len(bounds) != len(names) + 1
            or len(faces) != len(names)
            or (bounds and (bounds[0] != 0 or bounds[-1] != len(joined)))
            or any(b > a for a, b in zip(bounds[1:], bounds[:-1], strict=False))
        ):
            raise ValueError(
                f"{len(names)} meshes need one face array each and {len(names) + 1} "
                f"non-decreasing starts from 0 to {len(joined)}"
            )
        table = _FACE_TABLES.get_joined(names, faces, bounds)
        self._install(names, joined, table, dynamic)

    def _install(
        self, names: tuple[str, ...], vertices: FloatArray, table: _FaceTable, dynamic: bool
    ) -> None:
        self._names = names
        self._names_array = np.array([*names, None], dtype=object)  # index -1 -> None
        self._vertices = vertices
        self._faces = table.faces
        self._face_owner = table.owner
        self._table = table
        self._commit(dynamic)

    def _commit(self, dynamic: bool) -> None:
        """Prepare the concatenated arrays for queries (``dynamic``: see
        :meth:`RayCaster.build`)."""

    def _first_faces(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[IndexArray, FloatArray]:
        """The face each (valid, unit) ray hits first (-1: none) and the distance to it."""
        raise NotImplementedError

    def first_hit_indices(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[IndexArray, FloatArray]:
        o, d, valid = _rays(origins, directions)
        if len(self._faces) and valid.all():  # most batches: no copies
            face, distance = self._first_faces(o, d)
            index = np.where(face >= 0, self._face_owner[face], -1)
            return index, distance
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

    def nearest_hits(
        self,
        origins: FloatArray,
        directions: FloatArray,
        rows: IndexArray,
        starts: FloatArray | None,
        targets: IndexArray,
        best: FloatArray,
        best_is_target: NDArray[np.bool_],
    ) -> None:
        o, d = origins[rows], directions[rows]
        if starts is not None:
            o = o + d * starts[:, None]
        index, distance = self.first_hit_indices(o, d)
        if starts is not None:
            distance = distance + starts
        nearer = distance < best[rows]
        best[rows] = np.where(nearer, distance, best[rows])
        best_is_target[rows] = np.where(nearer, index == targets, best_is_target[rows])


class EmbreeRayCaster(_ConcatenatedCaster):
    """Embree 4 (:class:`geometry.sight.embree.TriangleScene`) over the concatenated scene.

    The scene is handed to Embree in the single-precision frame trimesh's ``ray_pyembree``
    wrapper uses (translated to the scene's lowest corner, scaled so that its diagonal is
    :data:`_EMBREE_SPAN`); the rays' origins go into it from double precision, their (unit)
    directions as they are. Embree only tells which face each ray hits first: the distance is
    computed again in double precision from the face's plane (for the faces hit only). A query
    runs whole in one kernel call (:mod:`geometry.sight.kernels`: the rays packed sixteen at a
    time for ``rtcIntersect16``, the distances, the faces' meshes).

    Build quality: :data:`DYNAMIC_QUALITY` for a scene rebuilt every frame (``dynamic=True``:
    the cheapest build, built and queried once), else :data:`STATIC_QUALITY` (a BVH that
    answers queries as fast as the best build's, for a scene queried many frames).
    """

    #: the BVH of a scene rebuilt every frame: the cheapest to build
    DYNAMIC_QUALITY = BuildQuality.LOW
    #: the BVH of a scene built once and queried many frames
    STATIC_QUALITY = BuildQuality.MEDIUM

    def __init__(self) -> None:
        super().__init__()
        self._scene: TriangleScene | None = None
        self._offset: FloatArray = np.zeros(3)
        self._scale = 1.0
        self._intersect = TriangleScene.intersect16_address()
        #: the scene as the compiled kernels take it (``None``: no faces)
        self._kernel: Caster | None = None

    def _commit(self, dynamic: bool) -> None:
        self._scene = None
        self._kernel = None
        if not len(self._faces):
            return
        referenced = self._table.referenced(len(self._vertices))
        self._offset, high = _column_bounds(self._vertices)
        low = self._offset
        if referenced is not None:  # the frame spans the vertices the faces use
            low, high = _column_bounds(self._vertices[referenced])
        diagonal = float(((high - low) ** 2).sum() ** 0.5)
        self._scale = _EMBREE_SPAN / diagonal if diagonal >= _TRIMESH_TOL_ZERO else _EMBREE_SPAN
        scaled = ((self._vertices - self._offset) * self._scale).astype(np.float32)
        quality = self.DYNAMIC_QUALITY if dynamic else self.STATIC_QUALITY
        self._scene = TriangleScene(scaled, self._table.uint32(), quality)
        self._kernel = (
            self._intersect,
            self._scene.handle,
            self._offset,
            self._scale,
            np.ascontiguousarray(self._vertices),
            self._faces,
            self._face_owner,
            MIN_DISTANCE,
        )

    def first_hit_indices(
        self, origins: ArrayLike, directions: ArrayLike
    ) -> tuple[IndexArray, FloatArray]:
        o = np.ascontiguousarray(origins, dtype=np.float64)
        d = np.ascontiguousarray(directions, dtype=np.float64)
        if o.size == 0 and d.size == 0:
            return np.zeros(0, dtype=np.intp), np.zeros(0)
        if o.ndim != 2 or o.shape[1] != 3 or o.shape != d.shape:
            raise ValueError(
                f"origins and directions must both be (k, 3), not {o.shape}, {d.shape}"
            )
        index = np.full(len(o), -1, dtype=np.intp)
        distance = np.full(len(o), np.inf)
        if self._kernel is None:  # no faces
            return index, distance
        # the whole query in one kernel call: the rays into Embree's single-precision frame,
        # sixteen at a time through rtcIntersect16, each hit's distance again in double
        # precision from its face's plane (the distance to the face's centre for a ray along
        # it), a hit at MIN_DISTANCE or nearer dropped; zero or non-finite rays hit nothing
        first_hits(self._kernel, o, d, index, distance)
        return index, distance

    def nearest_hits(
        self,
        origins: FloatArray,
        directions: FloatArray,
        rows: IndexArray,
        starts: FloatArray | None,
        targets: IndexArray,
        best: FloatArray,
        best_is_target: NDArray[np.bool_],
    ) -> None:
        if self._kernel is None:  # no faces: nothing is hit
            return
        # in one kernel call, as first_hit_indices, with the rows' gathering and keeping
        nearest_hits(self._kernel, origins, directions, rows, starts, targets, best, best_is_target)


def precision_frame(caster: RayCaster) -> tuple[float, ...]:
    """What a caster's hits depend on besides the rays and the meshes: Embree's single-precision
    frame (its offset and scale, from the whole scene's extent), so that a ray's hit may change
    when a far mesh moves; nothing for the others (``()``: each hit depends on the ray and the
    meshes only)."""
    if isinstance(caster, EmbreeRayCaster):
        return (*caster._offset.tolist(), caster._scale)
    return ()


class NumpyRayCaster(_ConcatenatedCaster):
    """Möller–Trumbore over every (ray, triangle) pair, in chunks of rays, in double precision."""

    #: how many (ray, triangle) pairs one chunk computes at once (memory: ~100 bytes a pair)
    pairs_per_chunk = 1_000_000

    def _commit(self, dynamic: bool) -> None:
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
