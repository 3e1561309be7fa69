"""Ray-casting layers: meshes placed in the world, in one ray caster, with each mesh's index and
world box (see :mod:`geometry.sight.visibility`, which casts its rays over a few of them).

A layer is built from its items, ``(id, pose)`` pairs in id order, and cached by them
(:class:`LayerCache`). What does not depend on the poses (each mesh's vertices in its own frame,
concatenated, and half size) is kept per set of ids (:class:`LayerBuilder`): the layer of the
movable objects, rebuilt every frame as they move, only adds each one's position to its
vertices (and turns those that are turned).
"""

from __future__ import annotations

import itertools
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import MeshData, float_table, rotation_matrices
from geometry.sight.raycast import RayCaster
from geometry.types import Pose

FloatArray = NDArray[np.float64]

#: a layer's content: ``(id, pose)`` pairs, in id order
LayerKey = tuple[tuple[str, Pose], ...]

#: the orientation that turns nothing (x, y, z, w)
_IDENTITY = (0.0, 0.0, 0.0, 1.0)


#: the next layer's serial
_next_serial = itertools.count().__next__


@dataclass(frozen=True, slots=True)
class Layer:
    """Meshes placed in one ray caster."""

    caster: RayCaster
    #: mesh name -> its index in the caster
    index: Mapping[str, int]
    #: the furniture's layer (cast last, from the sample points back to the eyes)
    static: bool = False
    #: each mesh's world axis-aligned box, ``(n, 2, 3)``: lo and hi, in index order
    boxes: FloatArray | None = None
    #: the layer's name for memos: unique in the process, never reused
    serial: int = field(default_factory=_next_serial)


class _HashedKey(tuple[tuple[str, Pose], ...]):
    """A layer's content that computes its hash once: a layer of a few hundred poses is looked
    up, then stored or moved to the end, under one key (equal to the plain tuple)."""

    _hash: int

    def __hash__(self) -> int:
        try:
            return self._hash
        except AttributeError:
            self._hash = super().__hash__()
            return self._hash


class LayerCache:
    """Built layers by their content, the least recently used forgotten first."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._layers: OrderedDict[LayerKey, Layer] = OrderedDict()

    def get(self, key: LayerKey) -> Layer | None:
        layer = self._layers.get(key)
        if layer is not None:
            self._layers.move_to_end(key)
        return layer

    def put(self, key: LayerKey, layer: Layer) -> None:
        self._layers[key] = layer
        while len(self._layers) > self._size:
            self._layers.popitem(last=False)

    def get_or_build(self, key: LayerKey, build: Callable[[LayerKey], Layer]) -> Layer:
        """The layer of ``key``, built by ``build`` (and kept) when it is not remembered; the
        key's content hashed once."""
        hashed = key if isinstance(key, _HashedKey) else _HashedKey(key)
        layer = self.get(hashed)
        if layer is None:
            layer = build(hashed)
            self.put(hashed, layer)
        return layer

    def clear(self) -> None:
        self._layers.clear()


@dataclass(frozen=True, slots=True)
class _Composition:
    """What a layer of some ids keeps whatever their poses: their meshes, their vertices in
    their own frames end to end, where each one's start, and their half sizes."""

    meshes: list[MeshData]
    #: each mesh's faces (read-only, the meshes' own: a caster remembers its face table by them)
    faces: tuple[NDArray[np.int64], ...]
    local: FloatArray
    #: vertex offsets: mesh ``k``'s vertices are rows ``starts[k]:starts[k + 1]``
    starts: list[int]
    counts: NDArray[np.intp]
    halves: FloatArray


class LayerBuilder:
    """Builds layers of the meshes given by ``shape`` (an id's mesh, in its own frame) and
    ``half_size`` (half its size), each in a new caster made by ``new_caster``.

    :param compositions: how many sets of ids are remembered (the least recently used first)
    """

    def __init__(
        self,
        new_caster: Callable[[], RayCaster],
        shape: Callable[[str], MeshData],
        half_size: Callable[[str], FloatArray],
        compositions: int = 64,
    ) -> None:
        self._new_caster = new_caster
        self._shape = shape
        self._half_size = half_size
        self._size = compositions
        self._compositions: OrderedDict[tuple[str, ...], _Composition] = OrderedDict()

    def clear(self) -> None:
        """Forget the remembered sets of ids (the meshes changed)."""
        self._compositions.clear()

    def build(self, items: LayerKey, static: bool = False) -> Layer:
        """A layer of the items' meshes, each at its pose."""
        ids = tuple(item for item, _ in items)
        composition = self._composition(ids)
        orientations = [pose.orientation for _, pose in items]
        rotations = rotation_matrices(float_table(orientations, 4))
        centres = float_table([pose.position for _, pose in items], 3)
        world = composition.local + np.repeat(centres, composition.counts, axis=0)
        starts = composition.starts
        for k, orientation in enumerate(orientations):
            if orientation != _IDENTITY:  # the product would give the vertices back
                mesh = composition.meshes[k]
                world[starts[k] : starts[k + 1]] = mesh.vertices @ rotations[k].T + centres[k]
        caster = self._new_caster()
        caster.build_joined(ids, world, composition.faces, starts, dynamic=not static)
        # each mesh's box, rotated (the caster names the meshes in the order given)
        extent = np.einsum("nij,nj->ni", np.abs(rotations), composition.halves)
        boxes = np.stack([centres - extent, centres + extent], axis=1)
        index = {name: k for k, name in enumerate(caster.names)}
        return Layer(caster, index, static, boxes)

    def _composition(self, ids: tuple[str, ...]) -> _Composition:
        composition = self._compositions.get(ids)
        if composition is not None:
            self._compositions.move_to_end(ids)
            return composition
        meshes = [self._shape(i) for i in ids]
        counts = np.array([len(mesh.vertices) for mesh in meshes], dtype=np.intp)
        composition = _Composition(
            meshes=meshes,
            faces=tuple(mesh.faces for mesh in meshes),
            local=(
                np.concatenate([mesh.vertices for mesh in meshes]) if meshes else np.zeros((0, 3))
            ),
            starts=[0, *np.cumsum(counts).tolist()],
            counts=counts,
            halves=np.array([self._half_size(i) for i in ids], dtype=np.float64).reshape(-1, 3),
        )
        self._compositions[ids] = composition
        while len(self._compositions) > self._size:
            self._compositions.popitem(last=False)
        return composition
