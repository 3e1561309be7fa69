"""Casting :class:`~geometry.visibility.Visibility`'s rays through its ray-casting layers
(:mod:`geometry.layers`): every query's rays (:mod:`geometry.sight_queries`) in one batch per
layer, the small layers first; a ray's first hit is the nearest over the layers.

Rays pass through the observer's own body (the eye is inside it): they start where they leave its
box (:class:`BodyExits`), or, when something else overlaps that box, skip its mesh. The
furniture's layer is cast last, most rays from their sample point back to the eye.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from geometry.layers import Layer
from geometry.meshes import rotation_matrix
from geometry.raycast import SKIP_STEP
from geometry.rays import (
    POINT_TOLERANCE,
    Rays,
    aabb,
    first_hits_skipping_rays,
    local_box_exit,
)
from geometry.sight_queries import SightQuery
from geometry.types import AgentState, Pose

FloatArray = NDArray[np.float64]
#: an agent's body box: its rotation, its centre, its half size
BodyBox = tuple[FloatArray, FloatArray, FloatArray]


class BodyExits:
    """The observers whose rays may start where they leave their own body's box, by observer and
    layer, with that box: remembered for one frame (until :meth:`new_frame`).

    :param half_size: half the size of an agent's mesh
    """

    def __init__(self, half_size: Callable[[str], FloatArray]) -> None:
        self._half_size = half_size
        self._bodies: Mapping[str, Pose] = {}
        self._memo: dict[str, BodyBox | None] = {}

    def new_frame(self, bodies: Mapping[str, Pose]) -> None:
        """Take a frame's bodies (the present agents'), forgetting the last frame's boxes."""
        self._bodies = bodies
        self._memo.clear()

    def box(self, observer: str, state: AgentState, layer: Layer) -> BodyBox | None:
        """The observer's body box (rotation, centre, half size) if its eye is inside it and
        nothing else in ``layer`` overlaps it (``None`` otherwise)."""
        key = f"{observer}@{id(layer)}"
        if key in self._memo:
            return self._memo[key]
        box: BodyBox | None = None
        body = self._bodies.get(observer)
        if body is not None and layer.boxes is not None:
            box = self._box_of(observer, body)
            rotation, centre, half = box
            eye = (np.asarray(state.head.position) - centre) @ rotation
            lo, hi = aabb(box)
            low, high = layer.boxes[:, 0], layer.boxes[:, 1]
            overlap = (low[:, 0] <= hi[0]) & (high[:, 0] >= lo[0])
            for axis in (1, 2):
                overlap &= (low[:, axis] <= hi[axis]) & (high[:, axis] >= lo[axis])
            overlap[layer.index[observer]] = False  # its own body
            if not (np.all(np.abs(eye) < half) and not overlap.any()):
                box = None
        self._memo[key] = box
        return box

    def _box_of(self, agent: str, body: Pose) -> BodyBox:
        """An agent's body box: its rotation, its centre, its half size."""
        return (
            rotation_matrix(body),
            np.asarray(body.position, dtype=np.float64),
            self._half_size(agent),
        )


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
    query_of_target = np.repeat(np.arange(len(queries), dtype=np.intp), sizes)
    eyes = np.array([q.state.head.position for q in queries], dtype=np.float64)
    rays = Rays(
        origins=eyes[query_of_target[ray_owner]],
        directions=vectors / lengths[:, None],
        lengths=lengths,
        owner=ray_owner,
        query=query_of_target[ray_owner],
        queries=len(queries),
    )
    # the small layers first, so that the furniture's is cast for fewer rays
    for layer, passes in sorted(layers, key=lambda lp: lp[0].static):
        targets = _indices_in(layer, queries)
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
    leaving: list[NDArray[np.intp]] = []
    #: the leaving rays of each observer, in its body's frame, and its body's half size
    local: list[BodyBox] = []
    skipping: list[int] = []
    passing: list[frozenset[str]] = []
    for q, query in enumerate(queries):
        through = query.passing if passes else frozenset()
        own = query.agent_id in layer.index
        box = exits.box(query.agent_id, query.state, layer) if own else None
        if box is not None and not (through & layer.index.keys()):
            mine = rays.of_query(q)
            rotation, centre, half = box
            leaving.append(np.arange(mine.start, mine.stop, dtype=np.intp))
            local.append(
                (
                    (rays.origins[mine] - centre) @ rotation,
                    rays.directions[mine] @ rotation,
                    half,
                )
            )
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
        origins = np.concatenate([o for o, _, _ in local])
        directions = np.concatenate([d for _, d, _ in local])
        # one half size per ray (repeated: contiguous, as the arithmetic is fastest on)
        halves = np.repeat([h for _, _, h in local], [len(o) for o, _, _ in local], axis=0)
        starts = local_box_exit(origins, directions, halves)
        _cast(rays, layer, targets, None, np.concatenate(leaving), starts)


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
    origins, directions = rays.origins[selected], rays.directions[selected]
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
    points = rays.origins[back] + rays.directions[back] * lengths[:, None]
    index, distance = layer.caster.first_hit_indices(points, -rays.directions[back])
    between = (index >= 0) & (distance < lengths)
    at = lengths - distance  # from the eye
    hidden = between & (at < np.minimum(rays.best[back], lengths - POINT_TOLERANCE))
    rays.best[back[hidden]] = at[hidden]
    rays.best_is_target[back[hidden]] = False
    again = back[between & ~hidden]
    _cast(rays, layer, targets, None, again)


def _indices_in(layer: Layer, queries: Sequence[SightQuery]) -> NDArray[np.intp]:
    """Every query's targets' indices in ``layer`` (-2: not there), queries in order."""
    done: dict[int, NDArray[np.intp]] = {}
    parts: list[NDArray[np.intp]] = []
    for query in queries:
        part = done.get(id(query.ids))
        if part is None:
            part = done[id(query.ids)] = np.array(
                [layer.index.get(i, -2) for i in query.ids], dtype=np.intp
            )
        parts.append(part)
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
