"""What an agent sees: the share of an object's sample points in its field of view, in range,
and not hidden behind another mesh; and what it looks at.

:meth:`Visibility.prepare` takes a frame's placements (entity id -> pose) and the agents' bodies;
every query after it is pure from the caller's view: placements passed to a query (an agent's
believed positions, say) are used for that query only, and built ray-casting scenes are cached,
keyed by the placements they hold.

The occluders live in two ray-casting layers: the static entities (furniture, ``movable=False``:
large meshes, rebuilt only when one of them moves) and the dynamic ones (movable objects and the
present agents' bodies: small, rebuilt when anything in them moves). A ray's first hit is the
nearest over the layers.

A sample point counts as seen when it lies in the agent's field of view (horizontal angle from
the gaze at most half the horizontal field of view, vertical angle at most half
``settings.vertical_fov_deg``, both in the head's frame), within range, and its ray from the eye
hits the target's own mesh first, or nothing before the point. The agent's own body is skipped
(rays pass through it: the eye is inside it).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from geometry.meshes import (
    MeshData,
    mesh_data,
    rotation_matrices,
    rotation_matrix,
    sample_count,
    sample_points_many,
)
from geometry.raycast import EmbreeRayCaster, RayCaster, first_hits_skipping
from geometry.settings import GeometrySettings
from geometry.types import AgentState, Pose, Scene

FloatArray = NDArray[np.float64]

#: how far short of a sample point a hit on another mesh may be and still not hide it, metres
_POINT_TOLERANCE = 1e-6

_LayerKey = tuple[tuple[str, Pose], ...]


def _first(item: tuple[str, Pose]) -> str:
    return item[0]


@dataclass(frozen=True, slots=True)
class _Layer:
    caster: RayCaster
    #: mesh name -> its index in the caster
    index: Mapping[str, int]


def _check(placements: Mapping[str, Pose], scene: Scene) -> None:
    unknown = sorted(i for i in placements if i not in scene.entities)
    if unknown:
        raise KeyError(f"placements name entities the scene does not know: {unknown}")


class _LayerCache:
    """Built layers by their content, the least recently used forgotten first."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._layers: OrderedDict[_LayerKey, _Layer] = OrderedDict()

    def get(self, key: _LayerKey) -> _Layer | None:
        layer = self._layers.get(key)
        if layer is not None:
            self._layers.move_to_end(key)
        return layer

    def put(self, key: _LayerKey, layer: _Layer) -> None:
        self._layers[key] = layer
        while len(self._layers) > self._size:
            self._layers.popitem(last=False)

    def clear(self) -> None:
        self._layers.clear()


class Visibility:
    """Visibility with occlusion over a :class:`~geometry.raycast.RayCaster`.

    :param caster: makes an empty ray caster (one per cached layer)
    :param cache_size: how many built layers of each kind (static, dynamic, a single object at
        a hypothetical pose) are kept, the least recently used going first
    """

    def __init__(
        self,
        settings: GeometrySettings | None = None,
        caster: Callable[[], RayCaster] = EmbreeRayCaster,
        cache_size: int = 16,
    ) -> None:
        self.settings = settings or GeometrySettings()
        self._new_caster = caster
        size = max(2, cache_size)
        self._static = _LayerCache(size)
        self._dynamic = _LayerCache(size)
        self._single = _LayerCache(4 * size)
        self._scene: Scene | None = None
        self._placements: Mapping[str, Pose] = {}
        self._bodies: dict[str, Pose] = {}
        self._meshes: dict[str, MeshData] = {}
        self._prepared: list[_Layer] = []

    # -- the frame -------------------------------------------------------------------------------

    def prepare(
        self,
        placements: Mapping[str, Pose],
        scene: Scene,
        agents: Mapping[str, AgentState] | None = None,
    ) -> None:
        """Take a frame: the entities at ``placements`` (an entity absent from it is not in the
        scene: its position is unknown) and the bodies of the present ``agents``.

        :raises KeyError: a placement or an agent the scene does not know
        """
        _check(placements, scene)
        bodies: dict[str, Pose] = {}
        for agent_id, state in (agents or {}).items():
            if agent_id not in scene.agents:
                raise KeyError(f"unknown agent {agent_id!r}")
            if state.present:
                bodies[agent_id] = state.body
        if scene is not self._scene:
            for cache in (self._static, self._dynamic, self._single):
                cache.clear()
            self._meshes.clear()
            self._scene = scene
        self._placements = dict(placements)
        self._bodies = bodies
        self._prepared = []
        self._prepared = self._layers(self._placements)  # built now, not in the first query

    # -- queries ---------------------------------------------------------------------------------

    def visible_shares(
        self,
        agent_id: str,
        state: AgentState,
        targets: Iterable[str],
        placements: Mapping[str, Pose] | None = None,
    ) -> dict[str, float]:
        """The visible share (0 to 1) of each target for the agent, all rays in one batch.

        A target is an entity or an agent (its body); one with no placement has share 0.
        :param placements: where the entities are for this query (default: the prepared ones)
        """
        placed = self._resolve(placements)
        ids = list(targets)
        shares = dict.fromkeys(ids, 0.0)
        known = [(i, pose) for i in ids if (pose := self._pose_of(i, placed)) is not None]
        if not known or not state.present:
            return shares
        computed = self._shares(
            agent_id,
            state,
            [self._shape(i) for i, _ in known],
            [pose for _, pose in known],
            [i for i, _ in known],
            [(layer, frozenset({agent_id})) for layer in self._layers(placed)],
        )
        shares.update(zip((i for i, _ in known), computed.tolist(), strict=True))
        return shares

    def visible_share(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        placements: Mapping[str, Pose] | None = None,
    ) -> float:
        """The share (0 to 1) of the target's sample points the agent sees."""
        return self.visible_shares(agent_id, state, [target_id], placements)[target_id]

    def visible_share_at(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        pose: Pose,
        placements: Mapping[str, Pose] | None = None,
    ) -> float:
        """The share of the target the agent would see if it were at ``pose``, everything else
        at ``placements`` (default: the prepared ones; the target's own placement there, if
        any, is ignored). The belief algorithm's "can the agent see the place where it believes
        the object is"."""
        placed = self._resolve(placements)
        if not state.present:
            return 0.0
        mesh = self._shape(target_id)
        layers = [(layer, frozenset({agent_id, target_id})) for layer in self._layers(placed)]
        layers.append((self._layer(((target_id, pose),), self._single), frozenset()))
        share = self._shares(agent_id, state, [mesh], [pose], [target_id], layers)
        return float(share[0])

    def visible(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        held_before: bool,
        placements: Mapping[str, Pose] | None = None,
    ) -> bool:
        """Whether the agent sees the target, with ``settings.visible_share``'s hysteresis:
        ``held_before`` is whether it saw it last frame."""
        share = self.visible_share(agent_id, state, target_id, placements)
        return self.settings.visible_share.holds(share, held_before)

    def visible_at(
        self,
        agent_id: str,
        state: AgentState,
        target_id: str,
        pose: Pose,
        placements: Mapping[str, Pose] | None = None,
        held_before: bool = False,
    ) -> bool:
        """Whether the agent would see the target at ``pose`` (see :meth:`visible_share_at`)."""
        share = self.visible_share_at(agent_id, state, target_id, pose, placements)
        return self.settings.visible_share.holds(share, held_before)

    def looked_at(
        self,
        agent_id: str,
        state: AgentState,
        candidates: Iterable[str],
        previous: str | None = None,
        placements: Mapping[str, Pose] | None = None,
    ) -> str | None:
        """What the agent looks at: of the ``candidates`` (the ids it sees), the nearest whose
        centre lies within ``settings.look_cone_half_deg`` of the gaze; ``previous`` (what it
        looked at last frame) keeps the looser threshold. ``None``: nothing."""
        placed = self._resolve(placements)
        if not state.present:
            return None
        ids: list[str] = []
        centres: list[tuple[float, float, float]] = []
        for candidate in candidates:
            pose = self._pose_of(candidate, placed)
            if pose is not None and candidate != agent_id:
                ids.append(candidate)
                centres.append(pose.position)
        if not ids:
            return None
        vectors = np.asarray(centres) - np.asarray(state.head.position)
        distances = np.linalg.norm(vectors, axis=1)
        gaze = rotation_matrix(state.head)[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            cosines = np.clip((vectors @ gaze) / distances, -1.0, 1.0)
        angles = np.degrees(np.arccos(np.where(distances > 0, cosines, 1.0)))
        cone = self.settings.look_cone_half_deg
        in_cone = [
            (float(distances[k]), i)
            for k, i in enumerate(ids)
            if cone.holds(float(angles[k]), held_before=i == previous)
        ]
        return min(in_cone)[1] if in_cone else None

    # -- the agent -------------------------------------------------------------------------------

    def fov_deg(self, agent_id: str) -> float:
        """The agent's full horizontal field of view, degrees."""
        scene = self._require_scene()
        spec = scene.agents[agent_id]
        if spec.fov_deg is not None:
            return spec.fov_deg
        robot = agent_id == scene.robot or spec.cls == "Robot"
        return self.settings.robot_fov_deg if robot else self.settings.human_fov_deg

    def range_m(self, agent_id: str) -> float:
        """How far the agent sees, metres."""
        spec = self._require_scene().agents[agent_id]
        return spec.range_m if spec.range_m is not None else self.settings.view_range_m

    # -- internals -------------------------------------------------------------------------------

    def _shares(
        self,
        agent_id: str,
        state: AgentState,
        meshes: Sequence[MeshData],
        poses: Sequence[Pose],
        target_ids: Sequence[str],
        layers: Sequence[tuple[_Layer, frozenset[str]]],
    ) -> FloatArray:
        """The visible share of each target (mesh at pose), over ``layers`` (each with the ids
        its rays pass through)."""
        count = sample_count(self.settings.visibility_samples)
        points = sample_points_many(meshes, poses, count).reshape(-1, 3)
        owner = np.repeat(np.arange(len(meshes)), count)
        eye = np.asarray(state.head.position, dtype=np.float64)
        vectors = points - eye
        lengths = np.linalg.norm(vectors, axis=1)
        local = vectors @ rotation_matrix(state.head)  # in the head's frame: x along the gaze
        horizontal = np.degrees(np.arctan2(np.abs(local[:, 1]), local[:, 0]))
        vertical = np.degrees(np.arctan2(np.abs(local[:, 2]), np.hypot(local[:, 0], local[:, 1])))
        in_view = (
            (horizontal <= self.fov_deg(agent_id) / 2.0)
            & (vertical <= self.settings.vertical_fov_deg / 2.0)
            & (lengths <= self.range_m(agent_id))
            & (lengths > 0)
        )
        rays = np.flatnonzero(in_view)
        seen = np.zeros(len(meshes))
        if len(rays) == 0:
            return seen
        directions = vectors[rays] / lengths[rays, None]
        origins = np.broadcast_to(eye, directions.shape)
        ray_owner = owner[rays]
        best = np.full(len(rays), np.inf)
        best_is_target = np.zeros(len(rays), dtype=bool)
        for layer, passing in layers:
            skip = [layer.index[i] for i in passing if i in layer.index]
            index, distance = first_hits_skipping(layer.caster, origins, directions, skip)
            target_index = np.array([layer.index.get(i, -2) for i in target_ids], dtype=np.intp)
            is_target = index == target_index[ray_owner]
            nearer = distance < best
            best = np.where(nearer, distance, best)
            best_is_target = np.where(nearer, is_target, best_is_target)
        reached = best_is_target | (best >= lengths[rays] - _POINT_TOLERANCE)
        seen += np.bincount(ray_owner[reached], minlength=len(meshes))
        result: FloatArray = seen / count
        return result

    def _require_scene(self) -> Scene:
        if self._scene is None:
            raise RuntimeError("Visibility.prepare() must be called before any query")
        return self._scene

    def _resolve(self, placements: Mapping[str, Pose] | None) -> Mapping[str, Pose]:
        self._require_scene()
        if placements is None:
            return self._placements
        _check(placements, self._require_scene())
        return placements

    def _pose_of(self, item: str, placements: Mapping[str, Pose]) -> Pose | None:
        if item in placements:
            return placements[item]
        if item in self._bodies:
            return self._bodies[item]
        scene = self._require_scene()
        if item not in scene.entities and item not in scene.agents:
            raise KeyError(f"unknown entity or agent {item!r}")
        return None

    def _shape(self, item: str) -> MeshData:
        mesh = self._meshes.get(item)
        if mesh is not None:
            return mesh
        scene = self._require_scene()
        if item in scene.entities:
            mesh = mesh_data(scene.entities[item].shape, owner=item)
        elif item in scene.agents:
            mesh = mesh_data(scene.agents[item].shape, owner=item)
        else:
            raise KeyError(f"unknown entity or agent {item!r}")
        self._meshes[item] = mesh
        return mesh

    def _layers(self, placements: Mapping[str, Pose]) -> list[_Layer]:
        if placements is self._placements and self._prepared:
            return self._prepared
        entities = self._require_scene().entities
        static = sorted(
            ((i, p) for i, p in placements.items() if not entities[i].movable), key=_first
        )
        dynamic = sorted(
            [(i, p) for i, p in placements.items() if entities[i].movable]
            + list(self._bodies.items()),
            key=_first,
        )
        return [
            self._layer(tuple(items), cache)
            for items, cache in ((static, self._static), (dynamic, self._dynamic))
            if items
        ]

    def _layer(self, items: _LayerKey, cache: _LayerCache) -> _Layer:
        layer = cache.get(items)
        if layer is not None:
            return layer
        caster = self._new_caster()
        rotations = rotation_matrices([pose.orientation for _, pose in items])
        meshes: dict[str, tuple[FloatArray, NDArray[np.int64]]] = {}
        for (item, pose), rotation in zip(items, rotations, strict=True):
            mesh = self._shape(item)
            meshes[item] = (mesh.vertices @ rotation.T + pose.position, mesh.faces)
        caster.build(meshes)
        layer = _Layer(caster, {name: k for k, name in enumerate(caster.names)})
        cache.put(items, layer)
        return layer
