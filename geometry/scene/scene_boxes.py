"""The scene's entities as arrays of world boxes: the spatial relations' input, every frame.

:class:`SceneBoxes` holds what does not change between frames, made once per scene: each
entity's local bounds, whether it is movable, whether it is a container. :meth:`SceneBoxes.place`
gives the world axis-aligned boxes of the entities placed in one view (:class:`PlacedBoxes`,
in id order): the boxes of :func:`geometry.relations.spatial.place_all`, as arrays, without an
object per entity. :meth:`SceneBoxes.static_facts` keeps the facts that depend on the static
entities' poses alone (furniture on furniture) until one of those poses changes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from contracts.facts import Fact
from geometry.scene import boxes
from geometry.scene.boxes import Box
from geometry.scene.meshes import float_table, rotation_matrices
from geometry.types import Entity, Pose

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class PlacedBoxes:
    """The placed entities in id order, as arrays (``lo``, ``hi``: ``(N, 3)``, world AABBs);
    ``objects``: the indices of the movable ones, ``containers``: of the containers."""

    ids: list[str]
    lo: Array
    hi: Array
    objects: NDArray[np.intp]
    containers: NDArray[np.intp]


class SceneBoxes:
    """Every entity's local box, by id (``bounds``: mesh shapes' local bounds, see
    :func:`geometry.scene.boxes.local_bounds`).

    :raises InvalidShape: a box with a non-positive size, a mesh without bounds
    """

    def __init__(self, entities: Mapping[str, Entity], bounds: Mapping[str, Box] | None = None):
        self.ids = sorted(entities)
        local = [boxes.local_bounds(entities[i].shape, i, bounds or {}) for i in self.ids]
        lo = np.array([b[0] for b in local], dtype=np.float64).reshape(-1, 3)
        hi = np.array([b[1] for b in local], dtype=np.float64).reshape(-1, 3)
        self._centre = (lo + hi) / 2
        self._half = (hi - lo) / 2
        self._movable = np.array([entities[i].movable for i in self.ids], dtype=bool)
        self._container = np.array(
            [entities[i].container is not None for i in self.ids], dtype=bool
        )
        self._static_ids = [i for i in self.ids if not entities[i].movable]
        #: the static entities' poses (``None``: not placed) and the facts computed from them
        self._static: tuple[tuple[Pose | None, ...], frozenset[Fact]] | None = None

    def static_facts(
        self,
        poses: Mapping[str, Pose],
        compute: Callable[[PlacedBoxes], frozenset[Fact]],
    ) -> frozenset[Fact]:
        """``compute`` of the static entities placed at their poses in ``poses`` (the movable
        ones left out), remembered until a static entity's pose differs: the facts that depend
        on the static placements alone (:func:`geometry.relations.spatial.static_spatial_facts`).
        Every view places the static entities where the robot perceives them: all of them
        find these facts remembered, every frame the furniture does not move.

        ``compute`` must give the same facts for the same static placements (its hysteresis,
        if any, settled: the facts it gave last for them)."""
        key = tuple(poses.get(i) for i in self._static_ids)
        cached = self._static
        if cached is not None and cached[0] == key:
            return cached[1]
        placed = {i: p for i, p in zip(self._static_ids, key, strict=True) if p is not None}
        facts = compute(self.place(placed))
        self._static = (key, facts)
        return facts

    def place(self, poses: Mapping[str, Pose]) -> PlacedBoxes:
        """The entities that have a pose in ``poses``, at it (the others are left out; poses of
        ids that are not entities are ignored).

        :raises ValueError: a zero quaternion
        """
        rows = [k for k, i in enumerate(self.ids) if i in poses]
        ids = [self.ids[k] for k in rows]
        if not ids:
            empty = np.zeros((0, 3))
            none = np.zeros(0, dtype=np.intp)
            return PlacedBoxes(ids, empty, empty, none, none)
        index = np.asarray(rows, dtype=np.intp)
        placed = [poses[i] for i in ids]
        rot = rotation_matrices(float_table([pose.orientation for pose in placed], 4))
        position = float_table([pose.position for pose in placed], 3)
        centre = position + np.einsum("nij,nj->ni", rot, self._centre[index])
        half = np.einsum("nij,nj->ni", np.abs(rot), self._half[index])
        return PlacedBoxes(
            ids=ids,
            lo=centre - half,
            hi=centre + half,
            objects=np.flatnonzero(self._movable[index]).astype(np.intp),
            containers=np.flatnonzero(self._container[index]).astype(np.intp),
        )
