"""Shapes as triangle meshes: in their own frame, placed in the world, and their sample points.

A shape's mesh is centred on its axis-aligned bounds (the convention of :mod:`geometry.types`:
a pose places the centre of the shape's bounding box). A box is ``trimesh.creation.box``; a mesh
file (glTF/GLB, OBJ, STL, or any other format trimesh reads) is loaded once, scaled, centred, and
cached per shape: meshes are meant to stay small (up to some 10k triangles).

What this module hands out is plain, read-only numpy (:class:`MeshData`), so that placing a mesh
is one matrix product and nothing shared can be mutated by accident; :meth:`MeshData.trimesh`
and :func:`placed` give a fresh :class:`trimesh.Trimesh` to whoever needs one.

Sample points (for visibility rays) are, in this order, the centre of the shape's bounding box,
then for each of its 8 corners the mesh vertex nearest to that corner, pulled slightly toward the
centre (:data:`SAMPLE_SHRINK`) so that a ray aimed at it enters the shape rather than grazing it
(for a box those are its corners). The corners come in pairs of opposites, so that the first few
samples already span the shape.

The quaternion maths here (:func:`rotation_matrices`) is local on purpose, small and vectorised;
:mod:`geometry.transforms` may supersede it.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import numpy as np
import trimesh
from numpy.typing import NDArray

from geometry.exceptions import InvalidShape
from geometry.transforms import rotation_matrix as quaternion_rotation
from geometry.types import BoxShape, MeshShape, Pose, Shape

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: how far a sample point sits from the centre, as a share of its corner's distance (0 to 1)
SAMPLE_SHRINK = 0.9
#: the most sample points a shape has: its centre and its 8 corners
MAX_SAMPLES = 9

#: the orientation that turns nothing (x, y, z, w)
IDENTITY = (0.0, 0.0, 0.0, 1.0)

# corners of the unit cube [-1, 1]^3, in pairs of opposites
_CORNER_SIGNS = np.array(
    [
        [-1, -1, -1],
        [1, 1, 1],
        [1, -1, -1],
        [-1, 1, 1],
        [-1, 1, -1],
        [1, -1, 1],
        [-1, -1, 1],
        [1, 1, -1],
    ],
    dtype=np.float64,
)


_Array = TypeVar("_Array", bound=NDArray[np.generic])


def _read_only(array: _Array) -> _Array:
    array.flags.writeable = False
    return array


@dataclass(frozen=True, slots=True, eq=False)
class MeshData:
    """A shape's triangle mesh in its own frame, centred on its bounds. Arrays are read-only."""

    #: (n, 3) vertex coordinates, metres
    vertices: FloatArray
    #: (m, 3) vertex indices of each triangle
    faces: IntArray
    #: (MAX_SAMPLES, 3) the sample points, centre first (see the module's docstring)
    samples: FloatArray

    @property
    def extents(self) -> FloatArray:
        """The size of the bounding box along x, y, z, metres."""
        result: FloatArray = self.vertices.max(axis=0) - self.vertices.min(axis=0)
        return result

    def trimesh(self) -> trimesh.Trimesh:
        """A fresh (mutable) trimesh copy, in the shape's own frame."""
        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)


def mesh_data(shape: Shape, owner: str | None = None) -> MeshData:
    """The mesh of ``shape`` in its own frame (cached per shape).

    :param owner: the entity or agent it belongs to, named in the error if the shape is bad
    :raises InvalidShape: a box with a non-positive or non-finite size; a mesh file that is
        missing, unreadable, empty, or has a non-positive scale
    """
    try:
        return _mesh_data(shape)
    except InvalidShape as error:
        if owner is None:
            raise
        raise InvalidShape(f"{owner}: {error.message}", **{**error.detail, "owner": owner}) from (
            error.__cause__
        )


def clear_mesh_cache() -> None:
    """Forget every loaded mesh (a mesh file changed on disk)."""
    _mesh_data.cache_clear()


@functools.lru_cache(maxsize=1024)
def _mesh_data(shape: Shape) -> MeshData:
    if isinstance(shape, BoxShape):
        size = np.asarray(shape.size, dtype=np.float64)
        if size.shape != (3,) or not np.all(np.isfinite(size)) or np.any(size <= 0):
            raise InvalidShape(
                f"a box must have 3 positive sizes, not {shape.size}", size=shape.size
            )
        mesh = trimesh.creation.box(extents=size)
        scale = 1.0
    elif isinstance(shape, MeshShape):
        mesh = _load(shape)
        scale = shape.scale
    else:  # pragma: no cover - the Shape union is closed
        raise InvalidShape(f"unknown shape {shape!r}")
    vertices = np.array(mesh.vertices, dtype=np.float64) * scale
    faces = np.array(mesh.faces, dtype=np.int64)
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    vertices -= (low + high) / 2.0
    return MeshData(
        vertices=_read_only(vertices),
        faces=_read_only(faces),
        samples=_read_only(_samples(vertices)),
    )


def _load(shape: MeshShape) -> trimesh.Trimesh:
    path = Path(shape.path)
    detail = {"path": str(path)}
    if not (np.isfinite(shape.scale) and shape.scale > 0):
        raise InvalidShape(f"mesh {path}: the scale must be positive, not {shape.scale}", **detail)
    if not path.is_file():
        raise InvalidShape(f"mesh {path}: no such file", **detail)
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as error:  # trimesh's loaders raise anything on bad input
        raise InvalidShape(f"mesh {path}: cannot be read: {error}", **detail) from error
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InvalidShape(f"mesh {path}: holds no triangles", **detail)
    if not np.all(np.isfinite(mesh.vertices)):
        raise InvalidShape(f"mesh {path}: has non-finite vertex coordinates", **detail)
    if not mesh.area > 0:
        raise InvalidShape(f"mesh {path}: its triangles have no area", **detail)
    return mesh


def _samples(vertices: FloatArray) -> FloatArray:
    """Centre, then the vertex nearest each bounding-box corner, pulled toward the centre."""
    half = (vertices.max(axis=0) - vertices.min(axis=0)) / 2.0
    corners = _CORNER_SIGNS * half  # centred on the bounds: the centre is the origin
    nearest = np.argmin(
        np.linalg.norm(corners[:, None, :] - vertices[None, :, :], axis=2),
        axis=1,
    )
    points = np.vstack([np.zeros((1, 3)), vertices[nearest] * SAMPLE_SHRINK])
    return points


# -- placing -------------------------------------------------------------------------------------


def rotation_matrices(quaternions: NDArray[np.floating] | Sequence[Sequence[float]]) -> FloatArray:
    """(n, 4) quaternions ``(x, y, z, w)`` (normalised here) to (n, 3, 3) rotation matrices:
    :func:`geometry.transforms.rotation_matrix`'s arithmetic for many at once (the norm summed
    in the same order, not by a reduction whose order numpy picks), so that the boxes the
    relations see and the meshes the rays meet turn alike, to the bit.

    :raises ValueError: a zero quaternion
    """
    q = np.asarray(quaternions, dtype=np.float64).reshape(-1, 4)
    x, y, z, w = q.T
    norm = np.sqrt(x * x + y * y + z * z + w * w)
    if np.any(norm == 0.0):
        raise ValueError("a zero quaternion is not a rotation")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    result = np.empty((len(q), 3, 3))
    result[:, 0, 0] = 1 - 2 * (y * y + z * z)
    result[:, 0, 1] = 2 * (x * y - z * w)
    result[:, 0, 2] = 2 * (x * z + y * w)
    result[:, 1, 0] = 2 * (x * y + z * w)
    result[:, 1, 1] = 1 - 2 * (x * x + z * z)
    result[:, 1, 2] = 2 * (y * z - x * w)
    result[:, 2, 0] = 2 * (x * z - y * w)
    result[:, 2, 1] = 2 * (y * z + x * w)
    result[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return result


def rotation_matrix(pose: Pose) -> FloatArray:
    """The (3, 3) rotation of ``pose``: its columns are its x, y, z axes in the world
    (read-only: remembered for the orientations met lately)."""
    return _rotation_of(pose.orientation)


@functools.lru_cache(maxsize=4096)
def _rotation_of(orientation: tuple[float, float, float, float]) -> FloatArray:
    return _read_only(quaternion_rotation(orientation))


def pose_matrix(pose: Pose) -> FloatArray:
    """The (4, 4) homogeneous transform from the pose's frame to the world."""
    matrix = np.eye(4)
    matrix[:3, :3] = rotation_matrix(pose)
    matrix[:3, 3] = pose.position
    return matrix


def transform_points(points: FloatArray, pose: Pose) -> FloatArray:
    """(n, 3) points in the pose's frame, in the world frame."""
    result: FloatArray = points @ rotation_matrix(pose).T + np.asarray(pose.position)
    return result


def placed_vertices(mesh: MeshData, pose: Pose) -> FloatArray:
    """The mesh's vertices, placed at ``pose``, in the world frame."""
    return transform_points(mesh.vertices, pose)


def placed(mesh: MeshData, pose: Pose) -> trimesh.Trimesh:
    """A fresh trimesh of the mesh placed at ``pose`` (for one-off uses; rays use the arrays)."""
    return trimesh.Trimesh(placed_vertices(mesh, pose), mesh.faces.copy(), process=False)


def sample_count(requested: int) -> int:
    """How many sample points a request for ``requested`` gives: 1 to :data:`MAX_SAMPLES`."""
    return max(1, min(MAX_SAMPLES, requested))


def sample_points(mesh: MeshData, pose: Pose, count: int = MAX_SAMPLES) -> FloatArray:
    """The first ``count`` sample points of the mesh placed at ``pose``, in the world frame
    (``count`` is clamped to 1 ... :data:`MAX_SAMPLES`)."""
    return transform_points(mesh.samples[: sample_count(count)], pose)


def sample_points_many(
    meshes: Sequence[MeshData], poses: Sequence[Pose], count: int = MAX_SAMPLES
) -> FloatArray:
    """(len(meshes), count, 3): the sample points of several placed meshes: each mesh's own
    samples plus its position, those of the turned poses rotated first, in one product (the
    product by an identity rotation would give the samples back, so none is made; a rotation
    is :func:`rotation_matrix`'s, remembered)."""
    n = sample_count(count)
    if not meshes:
        return np.zeros((0, n, 3))
    local = _stacked_samples(meshes, n)
    positions = _positions(poses)
    result: FloatArray = local + positions[:, None, :]
    turned = [k for k, pose in enumerate(poses) if pose.orientation != IDENTITY]
    if turned:
        rotations = np.stack([rotation_matrix(poses[k]) for k in turned])
        result[turned] = (
            np.einsum("nij,nkj->nki", rotations, local[turned]) + positions[turned, None, :]
        )
    return result


def _stacked_samples(meshes: Sequence[MeshData], n: int) -> FloatArray:
    """(len(meshes), n, 3): each mesh's first ``n`` samples, in its own frame (each distinct
    mesh's stacked once)."""
    slots: dict[MeshData, int] = {}
    which = [slots.setdefault(mesh, len(slots)) for mesh in meshes]
    table = np.stack([mesh.samples[:n] for mesh in slots])
    stacked: FloatArray = table.take(np.fromiter(which, dtype=np.intp, count=len(which)), axis=0)
    return stacked


def _positions(poses: Sequence[Pose]) -> FloatArray:
    """(len(poses), 3): the poses' positions."""
    return float_table([pose.position for pose in poses], 3)


def float_table(rows: Sequence[Sequence[float]], width: int) -> FloatArray:
    """``(len(rows), width)``: the rows (each of ``width`` numbers) as ``np.array(rows)`` gives
    them, through one flat iterator (numpy does not look at each tuple: a few hundred poses'
    positions or orientations, several times a frame)."""
    flat = itertools.chain.from_iterable(rows)
    return np.fromiter(flat, dtype=np.float64, count=width * len(rows)).reshape(-1, width)
