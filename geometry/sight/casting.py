"""Casting :class:`~geometry.sight.visibility.Visibility`'s rays through its ray-casting layers
(:mod:`geometry.sight.layers`): every query's rays (:mod:`geometry.sight.queries`) in one batch per
layer, the small layers first; a ray's first hit is the nearest over the layers.

Rays pass through the observer's own body (the eye is inside it): they start where they leave its
box (:class:`BodyExits`), or, when something else overlaps that box, skip its mesh. The
furniture's layer is cast last, most rays from their sample point back to the eye.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from geometry.scene.meshes import rotation_matrix
from geometry.sight.layers import Layer
from geometry.sight.queries import SightQuery
from geometry.sight.raycast import SKIP_STEP
from geometry.sight.rays import (
    POINT_TOLERANCE,
    Rays,
    first_hits_skipping_rays,
    local_box_exit,
)
from geometry.types import AgentState, Pose

FloatArray = NDArray[np.float64]
IntpArray = NDArray[np.intp]
#: an agent's body box: its rotation, its centre, its half size
BodyBox = tuple[FloatArray, FloatArray, FloatArray]
#: the index of a target that is not in a layer
NOT_IN_LAYER = -2


class BodyExits:
    """One frame's observers whose rays may start where they leave their own body's box, by
    observer and layer, with that box, and the targets' indices in each layer (one of these per
    frame: see :class:`~geometry.sight.frame.SightFrame`). Remembered by layer serial and by
    the ids' values.

    :param half_size: half the size of an agent's mesh
    :param bodies: the frame's bodies (the present agents')
    """

    def __init__(self, half_size: Callable[[str], FloatArray], bodies: Mapping[str, Pose]) -> None:
        self._half_size = half_size
        self._bodies = bodies
        #: by observer and layer serial: the box
        self._memo: dict[tuple[str, int], BodyBox | None] = {}
        #: by layer serial: which bodies' boxes nothing else in it overlaps
        self._clear: dict[int, dict[str, bool]] = {}
        #: by layer serial and ids: the ids' indices in the layer
        self._indices: dict[tuple[int, tuple[str, ...]], IntpArray] = {}

    def box(self, observer: str, state: AgentState, layer: Layer) -> BodyBox | None:
        """The observer's body box (rotation, centre, half size) if its eye is inside it and
        nothing else in ``layer`` overlaps it (``None`` otherwise)."""
        key = (observer, layer.serial)
        if key in self._memo:
            return self._memo[key]
        box: BodyBox | None = None
        body = self._bodies.get(observer)
        if body is not None and layer.boxes is not None:
            box = self._box_of(observer, body)
            rotation, centre, half = box
            eye = (np.asarray(state.head.position) - centre) @ rotation
            if not ((np.abs(eye) < half).all() and self._clear_of(layer, layer.boxes)[observer]):
                box = None
        self._memo[key] = box
        return box

    def target_indices(self, layer: Layer, ids: tuple[str, ...]) -> IntpArray:
        """The indices of ``ids`` in ``layer`` (-2: not there), read-only."""
        key = (layer.serial, ids)
        indices = self._indices.get(key)
        if indices is not None:
            return indices
        indices = np.fromiter(
            map(layer.index.get, ids, itertools.repeat(NOT_IN_LAYER)),
            dtype=np.intp,
            count=len(ids),
        )
        indices.flags.writeable = False
        self._indices[key] = indices
        return indices

    def _clear_of(self, layer: Layer, boxes: FloatArray) -> dict[str, bool]:
        """For each body, whether nothing else in ``layer`` (its world ``boxes``) overlaps its
        box, all the bodies at once."""
        remembered = self._clear.get(layer.serial)
        if remembered is not None:
            return remembered
        names = list(self._bodies)
        rotations = np.stack([rotation_matrix(self._bodies[name]) for name in names])
        centres = _positions([self._bodies[name] for name in names])
        halves = np.array([self._half_size(name) for name in names], dtype=np.float64)
        # each body's world axis-aligned box, as :func:`geometry.sight.rays.aabb` makes it
        extent = np.matmul(np.abs(rotations), halves[:, :, None])[:, :, 0]
        lo, hi = centres - extent, centres + extent
        low, high = boxes[:, 0].T, boxes[:, 1].T  # by axis: each box along the last
        along = (low <= hi[:, :, None]) & (high >= lo[:, :, None])  # (bodies, axes, boxes)
        # overlapping along the three axes (a reduction along a short axis costs more)
        overlap = along[:, 0] & along[:, 1] & along[:, 2]
        for k, name in enumerate(names):
            own = layer.index.get(name)
            if own is not None:
                overlap[k, own] = False  # its own body
        clear = dict(zip(names, (~overlap.any(axis=1)).tolist(), strict=True))
        self._clear[layer.serial] = clear
        return clear

    def _box_of(self, agent: str, body: Pose) -> BodyBox:
        """An agent's body box: its rotation, its centre, its half size."""
        return (
            rotation_matrix(body),
            np.asarray(body.position, dtype=np.float64),
            self._half_size(agent),
        )


def _positions(poses: Sequence[Pose]) -> FloatArray:
    """(len(poses), 3): the poses' positions."""
    return np.array([pose.position for pose in poses], dtype=np.float64).reshape(-1, 3)


def cast_rays(
    queries: Sequence[SightQuery],
    layers: Sequence[tuple[Layer, bool]],
    sizes: Sequence[int],
    vectors: FloatArray,
    lengths: FloatArray,
    ray_owner: NDArray[np.intp],
    exits: BodyExits,
) -> NDArray[np.bool_]:
    """Whether each ray (from its query's eye along ``vectors``, to its target ``ray_owner``
    among all the queries' targets) reaches its sample point."""
    query = np.repeat(np.arange(len(queries), dtype=np.intp), sizes)[ray_owner]
    eyes = _positions([q.state.head for q in queries])
    rays = Rays(
        origins=eyes.take(query, axis=0),  # (take: a row gather several times faster)
        directions=vectors / lengths[:, None],
        lengths=lengths,
        owner=ray_owner,
        query=query,
        queries=len(queries),
    )
    # the small layers first, so that the furniture's is cast for fewer rays
    for layer, passes in sorted(layers, key=lambda lp: lp[0].static):
        targets = _indices_in(layer, queries, exits)
        skip = _skip_matrix(layer, queries, rays.query) if passes else None
        if layer.static:
            _cast_static(rays, layer, targets, skip)
        else:
            _cast_past_bodies(rays, layer, queries, targets, passes, exits)
    return rays.reached()


def _cast_past_bodies(
    rays: Rays,
    layer: Layer,
    queries: Sequence[SightQuery],
    targets: NDArray[np.intp],
    passes: bool,
    exits: BodyExits,
) -> None:
    """A layer that may hold the observers' own bodies, which their rays pass through.

    An observer whose eye is inside its body's box, which nothing else in the layer
    overlaps (most, most of the time), has its rays start where they leave that box: its
    own body is then behind them, and only its own. The others' rays start at the eye and
    skip their own body's mesh (cast again past it: costlier)."""
    leaving: list[int] = []
    #: the body box of each leaving query's observer
    boxes: list[BodyBox] = []
    skipping: list[int] = []
    passing: list[frozenset[str]] = []
    for q, query in enumerate(queries):
        through = query.passing if passes else frozenset()
        own = query.agent_id in layer.index
        box = exits.box(query.agent_id, query.state, layer) if own else None
        if box is not None and not (through & layer.index.keys()):
            leaving.append(q)
            boxes.append(box)
        else:
            skipping.append(q)
        passing.append(through | {query.agent_id} if own else through)
    if skipping:
        selected = np.flatnonzero(np.isin(rays.query, skipping))
        passing_queries = [
            replace(query, passing=p) for query, p in zip(queries, passing, strict=True)
        ]
        skip = _skip_matrix(layer, passing_queries, rays.query[selected])
        _cast(rays, layer, targets, skip, selected)
    if leaving:
        _cast_leaving(rays, layer, targets, leaving, boxes)


def _cast_leaving(
    rays: Rays,
    layer: Layer,
    targets: NDArray[np.intp],
    leaving: Sequence[int],
    boxes: Sequence[BodyBox],
) -> None:
    """The ``leaving`` queries' rays, each from where it leaves its observer's body box
    (``boxes``, one per query): in the box's frame, a query's rays all start at its eye (one
    product for them all gives the same as one per ray), and go along their directions."""
    parts = [rays.of_query(q) for q in leaving]
    counts = [part.stop - part.start for part in parts]
    directions = np.empty((sum(counts), 3))
    eyes: list[FloatArray] = []
    start = 0
    for part, count, (rotation, centre, _) in zip(parts, counts, boxes, strict=True):
        if count:
            eyes.append((rays.origins[part.start] - centre) @ rotation)
            np.matmul(rays.directions[part], rotation, out=directions[start : start + count])
        else:
            eyes.append(np.zeros(3))
        start += count
    origins = np.repeat(eyes, counts, axis=0)
    # one half size per ray (repeated: contiguous, as the arithmetic is fastest on)
    halves = np.repeat([half for _, _, half in boxes], counts, axis=0)
    starts = local_box_exit(origins, directions, halves)
    _cast(rays, layer, targets, None, _concatenated(parts), starts)


def _concatenated(parts: Sequence[slice]) -> NDArray[np.intp]:
    """The indices in the slices (with unit steps), end to end."""
    if all(a.stop == b.start for a, b in itertools.pairwise(parts)):
        return np.arange(parts[0].start, parts[-1].stop, dtype=np.intp)
    return np.concatenate([np.arange(part.start, part.stop, dtype=np.intp) for part in parts])


def _cast(
    rays: Rays,
    layer: Layer,
    targets: NDArray[np.intp],
    skip: NDArray[np.intp] | None,
    selected: NDArray[np.intp],
    starts: FloatArray | None = None,
) -> None:
    """The ``selected`` rays' first hits in ``layer``, from the eyes (or from ``starts``
    along them): each ray's nearest hit so far, and whether it is its target (``targets``:
    each target's index in the layer; ``skip``: per selected ray, the meshes it passes
    through)."""
    if len(selected) == 0:
        return
    travelled = None if starts is None else starts + SKIP_STEP
    if skip is None:  # most casts: in one call to the caster
        layer.caster.nearest_hits(
            rays.origins,
            rays.directions,
            selected,
            travelled,
            targets[rays.owner[selected]],
            rays.best,
            rays.best_is_target,
        )
        return
    origins = rays.origins.take(selected, axis=0)
    directions = rays.directions.take(selected, axis=0)
    if travelled is not None:
        origins = origins + directions * travelled[:, None]
    index, distance = first_hits_skipping_rays(layer.caster, origins, directions, skip)
    if travelled is not None:
        distance = distance + travelled
    is_target = index == targets[rays.owner[selected]]
    nearer = distance < rays.best[selected]
    rays.best[selected] = np.where(nearer, distance, rays.best[selected])
    rays.best_is_target[selected] = np.where(nearer, is_target, rays.best_is_target[selected])


def _cast_static(
    rays: Rays,
    layer: Layer,
    targets: NDArray[np.intp],
    skip: NDArray[np.intp] | None,
) -> None:
    """The furniture's layer, cast last. A ray already hidden by something else stays so,
    unless its target is furniture (then it may be entered before what hides it): those,
    and the rays that pass through something here, are cast from the eye. The others are
    cast from their sample point back to the eye: a hit between the two (nearer the eye than
    what the ray reaches first so far) hides the point, a miss leaves it seen. Most miss,
    and misses cost less than hits; the rare ray whose hit from the point is not nearer is
    cast again from the eye (a surface may lie before it)."""
    forward = targets[rays.owner] >= 0
    if skip is not None:
        forward |= (skip >= 0).any(axis=1)
    _cast(rays, layer, targets, None if skip is None else skip[forward], np.flatnonzero(forward))
    back = np.flatnonzero(rays.reached() & ~forward)
    if len(back) == 0:
        return
    lengths = rays.lengths[back]
    directions = rays.directions.take(back, axis=0)
    points = rays.origins.take(back, axis=0) + directions * lengths[:, None]
    index, distance = layer.caster.first_hit_indices(points, -directions)
    between = (index >= 0) & (distance < lengths)
    at = lengths - distance  # from the eye
    hidden = between & (at < np.minimum(rays.best[back], lengths - POINT_TOLERANCE))
    rays.best[back[hidden]] = at[hidden]
    rays.best_is_target[back[hidden]] = False
    again = back[between & ~hidden]
    _cast(rays, layer, targets, None, again)


def _indices_in(layer: Layer, queries: Sequence[SightQuery], exits: BodyExits) -> NDArray[np.intp]:
    """Every query's targets' indices in ``layer`` (-2: not there), queries in order."""
    parts = [exits.target_indices(layer, query.ids) for query in queries]
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.intp)


def _skip_matrix(
    layer: Layer, queries: Sequence[SightQuery], ray_query: NDArray[np.intp]
) -> NDArray[np.intp] | None:
    """For each ray, the indices in ``layer`` of the meshes it passes through (padded with
    -3, which no hit has); ``None`` when no ray passes through anything here."""
    per_query = [[layer.index[i] for i in q.passing if i in layer.index] for q in queries]
    width = max(len(p) for p in per_query)
    if width == 0:
        return None
    table = np.full((len(queries), width), -3, dtype=np.intp)
    for q, indices in enumerate(per_query):
        table[q, : len(indices)] = indices
    skip: NDArray[np.intp] = table[ray_query]
    return skip
