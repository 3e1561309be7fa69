"""What :class:`~geometry.sight.visibility.Visibility` keeps across the frames of one scene
(:class:`SceneCaches`): each item's mesh and half size, the built ray-casting layers by their
content, and the views' ray results. Made for a scene and its open containers, dropped with
them: a new scene, or a container opened or closed, starts from a new one.

The layers (:mod:`geometry.sight.layers`) are keyed by their content (``(id, pose)`` pairs), the
views by agent and placements (:mod:`geometry.sight.cached_views`); nothing by an object's
identity.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from geometry.scene.containers import sight_mesh
from geometry.scene.meshes import MeshData, mesh_data
from geometry.sight.cached_views import ViewRecall
from geometry.sight.layers import Layer, LayerBuilder, LayerCache, LayerKey
from geometry.sight.occlusion_cache import moved_between
from geometry.sight.raycast import RayCaster
from geometry.types import ContainerState, Pose, Scene

FloatArray = NDArray[np.float64]


def _first(item: tuple[str, Pose]) -> str:
    return item[0]


class SceneCaches:
    """One scene's meshes, layers and views.

    :param new_caster: makes an empty ray caster (one per built layer)
    :param samples: the sample points per target
    :param size: how many built layers of each kind (static, dynamic) are kept, the least
        recently used going first; four times as many single objects at hypothetical poses,
        eight times as many views
    :param opened: the open containers (the others are closed): each container's mesh is the
        one sight sees it as in its state (:func:`geometry.scene.containers.sight_mesh`)
    """

    def __init__(
        self,
        scene: Scene,
        new_caster: Callable[[], RayCaster],
        samples: int,
        size: int,
        opened: frozenset[str] = frozenset(),
    ) -> None:
        self.scene = scene
        self.opened = opened
        self._meshes: dict[str, MeshData] = {}
        self._halves: dict[str, FloatArray] = {}
        self._builder = LayerBuilder(new_caster, self.shape, self.half_size)
        self._static = LayerCache(size)
        self._dynamic = LayerCache(size)
        self._single = LayerCache(4 * size)
        #: each view's ray results, kept across frames
        self.recall = ViewRecall(samples, 8 * size, self.half_size)
        #: what the layers held last frame (placements and bodies)
        self.held: Mapping[str, Pose] = {}
        #: last frame's layers of the prepared placements
        self.last: list[Layer] = []

    def shape(self, item: str) -> MeshData:
        """An entity's or agent's mesh, in its own frame.

        :raises KeyError: not an entity nor an agent of the scene
        """
        mesh = self._meshes.get(item)
        if mesh is not None:
            return mesh
        entity = self.scene.entities.get(item)
        if entity is not None and entity.container is not None:
            state = ContainerState.OPEN if item in self.opened else ContainerState.CLOSED
            mesh = sight_mesh(entity.shape, state, owner=item)
        elif entity is not None:
            mesh = mesh_data(entity.shape, owner=item)
        elif item in self.scene.agents:
            mesh = mesh_data(self.scene.agents[item].shape, owner=item)
        else:
            raise KeyError(f"unknown entity or agent {item!r}")
        self._meshes[item] = mesh
        return mesh

    def half_size(self, item: str) -> FloatArray:
        """Half the size of an entity's or agent's mesh (centred on its bounds)."""
        half = self._halves.get(item)
        if half is None:
            half = self._halves[item] = self.shape(item).extents / 2.0
        return half

    def kept_layers(self, new: Mapping[str, Pose]) -> list[Layer]:
        """Of last frame's prepared layers, those none of whose items moved, appeared or went
        away in ``new`` (what the layers will hold): the same layer (its precision frame too)."""
        if not self.last or not self.held:
            return []
        entities = self.scene.entities
        # a kind: whether static (a body is dynamic)
        moved = {i in entities and not entities[i].movable for i in moved_between(self.held, new)}
        return [layer for layer in self.last if layer.static not in moved]

    def build_layers(
        self,
        placements: Mapping[str, Pose],
        bodies: Mapping[str, Pose],
        kept: Sequence[Layer] = (),
    ) -> list[Layer]:
        """The layers of ``placements`` and the ``bodies``: static first, then dynamic; those of
        ``kept`` (by kind) as they are."""
        reused = {layer.static: layer for layer in kept}
        layers: list[Layer] = []
        for static, cache in ((True, self._static), (False, self._dynamic)):
            layer = reused.get(static)
            if layer is None:
                items = self._items_of(placements, bodies, static)
                layer = self._layer(tuple(items), cache, static=static) if items else None
            if layer is not None:
                layers.append(layer)
        return layers

    def single_layer(self, item: str, pose: Pose) -> Layer:
        """A layer of one item at ``pose`` (a hypothetical one)."""
        return self._layer(((item, pose),), self._single)

    def _items_of(
        self, placements: Mapping[str, Pose], bodies: Mapping[str, Pose], static: bool
    ) -> list[tuple[str, Pose]]:
        """The ``(id, pose)`` pairs of one kind of layer, in id order: the furniture, or the
        movable objects and the bodies."""
        entities = self.scene.entities
        if static:
            return sorted(
                ((i, p) for i, p in placements.items() if not entities[i].movable), key=_first
            )
        return sorted(
            [(i, p) for i, p in placements.items() if entities[i].movable] + list(bodies.items()),
            key=_first,
        )

    def _layer(self, items: LayerKey, cache: LayerCache, static: bool = False) -> Layer:
        return cache.get_or_build(items, lambda key: self._builder.build(key, static))
