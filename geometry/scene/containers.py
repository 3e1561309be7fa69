"""Containers, open and closed: their state in a frame, and the meshes sight sees them as.

A container's state is perceived: the scene declares the state it starts in
(:attr:`~geometry.types.Entity.container`), a frame may report it opened or closed
(:attr:`~geometry.types.Frame.containers`), and the robot's world holds what was last reported
(:attr:`~geometry.types.World.containers`: a container absent from it is in its declared state).
:func:`states` gives every container's state in a world, :func:`open_ids` the open ones.

Sight sees a container through its mesh (:func:`sight_mesh`):

- **open**: its shape's mesh without the faces that close its top (those facing up, whose
  three corners lie on the top of its bounding box): a box without its top face, a bin. Rays
  enter over the rim: an agent who sees over it sees what is inside, one whose line of sight
  meets a wall does not (too low, too far, at a grazing angle);
- **closed**: its shape's mesh, and for a mesh file a lid over the top of its bounding box as
  well (a box is closed already), so that a bin modelled hollow hides what is in it.

Both keep the shape's own sample points (:mod:`geometry.scene.meshes`), so that a container's
visible share is aimed at the same points in either state. The state is the robot's perception,
the same in every agent's view: who was away when a bin was opened sees it open on returning.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import numpy as np

from geometry.scene.meshes import MeshData, mesh_data
from geometry.types import BoxShape, ContainerState, Scene, Shape, World

__all__ = ["open_ids", "sight_mesh", "state_of", "states"]

#: how close to the top of the bounding box a face's corners must be to close it, as a share
#: of the bounding box's height; and how close to straight up its normal must point
_TOP_TOLERANCE = 1e-6
_UP = 1.0 - 1e-6


def state_of(
    entity_id: str, scene: Scene, reported: Mapping[str, ContainerState]
) -> ContainerState | None:
    """The state of ``entity_id`` (``None``: not a container), ``reported`` first (a world's
    :attr:`~geometry.types.World.containers`), else as the scene declares it."""
    declared = scene.entities[entity_id].container
    if declared is None:
        return None
    return reported.get(entity_id, declared)


def states(world: World | None, scene: Scene) -> dict[str, ContainerState]:
    """Every container of the scene, by id, in its state in ``world`` (``None``: the start)."""
    reported = {} if world is None else world.containers
    return {
        ident: reported.get(ident, entity.container)
        for ident, entity in scene.entities.items()
        if entity.container is not None
    }


def open_ids(scene: Scene, reported: Mapping[str, ContainerState] | None = None) -> frozenset[str]:
    """The scene's open containers, ``reported`` states (a world's) first."""
    reported = reported or {}
    return frozenset(
        ident
        for ident, entity in scene.entities.items()
        if entity.container is not None
        and reported.get(ident, entity.container) is ContainerState.OPEN
    )


def sight_mesh(shape: Shape, state: ContainerState, owner: str | None = None) -> MeshData:
    """The mesh sight sees a container of ``shape`` as, in ``state`` (see the module's
    docstring; cached per shape and state).

    :param owner: the container, named in the error if the shape is bad
    :raises InvalidShape: what :func:`~geometry.scene.meshes.mesh_data` raises
    """
    return _sight_mesh(mesh_data(shape, owner), isinstance(shape, BoxShape), state)


@functools.lru_cache(maxsize=256)
def _sight_mesh(mesh: MeshData, box: bool, state: ContainerState) -> MeshData:
    if state is ContainerState.OPEN:
        return _without_top(mesh)
    if box:
        return mesh
    return _with_lid(mesh)


def _top_faces(mesh: MeshData) -> np.ndarray:
    """Which faces close the mesh's top: facing up, their corners on its bounding box's top."""
    corners = mesh.vertices[mesh.faces]  # (m, 3 corners, 3)
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    up = np.zeros(len(normals), dtype=bool)
    nonzero = lengths > 0
    up[nonzero] = normals[nonzero, 2] / lengths[nonzero] >= _UP
    top = mesh.vertices[:, 2].max()
    height = top - mesh.vertices[:, 2].min()
    on_top = (np.abs(corners[:, :, 2] - top) <= _TOP_TOLERANCE * max(height, 1.0)).all(axis=1)
    result: np.ndarray = up & on_top
    return result


def _read_only(mesh: MeshData, vertices: np.ndarray, faces: np.ndarray) -> MeshData:
    vertices.flags.writeable = False
    faces.flags.writeable = False
    return MeshData(vertices=vertices, faces=faces, samples=mesh.samples)


def _without_top(mesh: MeshData) -> MeshData:
    """The mesh without the faces closing its top (its vertices and samples kept)."""
    keep = ~_top_faces(mesh)
    if keep.all():
        return mesh
    return _read_only(mesh, mesh.vertices.copy(), mesh.faces[keep].copy())


def _with_lid(mesh: MeshData) -> MeshData:
    """The mesh with two triangles over the top of its bounding box, facing up."""
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    lid = np.array(
        [[lo[0], lo[1], hi[2]], [hi[0], lo[1], hi[2]], [hi[0], hi[1], hi[2]], [lo[0], hi[1], hi[2]]]
    )
    n = len(mesh.vertices)
    faces = np.array([[n, n + 1, n + 2], [n, n + 2, n + 3]], dtype=np.int64)
    return _read_only(
        mesh, np.vstack([mesh.vertices, lid]), np.vstack([mesh.faces, faces]).astype(np.int64)
    )
