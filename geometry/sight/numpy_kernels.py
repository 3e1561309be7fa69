"""The sight-ray kernels in numpy: the twins of the compiled ones (``geometry/sight/_kernels.c``),
with the same signatures and the same arithmetic, operation for operation (numpy fuses no
product and sum, as the kernels are built not to), so that the same inputs give the same bits.

:mod:`geometry.sight.kernels` uses them where the compiled module was not built (no C compiler
at install). The casts go to Embree as the compiled ones do: ``rtcIntersect16`` (at the
address in the caster's tuple, called through ctypes), sixteen rays a packet, in the same
single-precision frame; the distances are computed again in double precision from the face hit.
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # a type the kernels' stub declares
    from geometry.sight._kernels import Caster

FloatArray = NDArray[np.float64]
IntpArray = NDArray[np.intp]

#: rays in a packet (``rtcIntersect16``)
_LANES = 16
#: ``RTCRayHit16``'s 4-byte fields, structure of arrays: ray org_x..z, tnear, dir_x..z, time,
#: tfar, mask, id, flags; hit Ng_x..z, u, v, primID, geomID, instID, instPrimID; 24 rows so
#: that a library built with more instance levels still writes inside
_FIELDS = 24
_ORG, _DIR, _TFAR, _MASK, _PRIM, _GEOM = 0, 4, 8, 9, 17, 18
#: the alignment Embree asks of a packet and of its valid mask, bytes
_ALIGN = 64

_Intersect16 = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p
)


@functools.cache
def _intersect16(address: int) -> Callable[[int, int, int, None], None]:
    """``rtcIntersect16`` at ``address``, callable."""
    return _Intersect16(address)


def _aligned(shape: tuple[int, ...], dtype: type[np.generic]) -> NDArray[np.generic]:
    """A zeroed C-contiguous array whose data starts on a 64-byte boundary."""
    size = int(np.prod(shape)) * np.dtype(dtype).itemsize
    raw = np.zeros(size + _ALIGN, dtype=np.uint8)
    start = -raw.ctypes.data % _ALIGN
    return raw[start : start + size].view(dtype).reshape(shape)


def _cast(
    caster: Caster, origins: FloatArray, directions: FloatArray
) -> tuple[NDArray[np.int64], FloatArray]:
    """Each ray's first mesh (-1: none) and its distance (inf: none): ``cast_lanes``."""
    intersect, scene, offset, scale, vertices, faces, owner, min_distance = caster
    if not intersect or not scene:
        raise ValueError("caster: no intersect function or no scene")
    n = len(origins)
    index = np.full(n, -1, dtype=np.int64)
    distance = np.full(n, np.inf)
    if n == 0:
        return index, distance
    o, d = origins, directions
    norm = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    with np.errstate(invalid="ignore", over="ignore"):
        valid = (norm > 0) & np.isfinite(norm + (o[:, 0] + o[:, 1] + o[:, 2]))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        unit = d / norm[:, None]
        packed_origins = ((o - offset) * scale).astype(np.float32)
    packed_directions = unit.astype(np.float32)
    count = -(-n // _LANES)
    padded = count * _LANES
    packets = _aligned((count, _FIELDS, _LANES), np.float32)
    ints = packets.view(np.int32)
    # (n, 3) rays -> per packet, per coordinate, sixteen lanes; an invalid lane stays zero
    lanes = np.zeros((padded, 3), dtype=np.float32)
    for field, rays in ((_ORG, packed_origins), (_DIR, packed_directions)):
        lanes[:n] = np.where(valid[:, None], rays, np.float32(0.0))
        packets[:, field : field + 3] = lanes.reshape(count, _LANES, 3).transpose(0, 2, 1)
    packets[:, _TFAR] = np.inf
    ints[:, _MASK] = -1
    ints[:, _PRIM] = -1
    ints[:, _GEOM] = -1
    masks = _aligned((count, _LANES), np.int32)
    masks.reshape(-1)[:n] = np.where(valid, -1, 0)
    call = _intersect16(intersect)
    packet_bytes = _FIELDS * _LANES * 4
    base, mask_base = packets.ctypes.data, masks.ctypes.data
    for k in range(count):
        call(mask_base + k * _LANES * 4, scene, base + k * packet_bytes, None)
    prim = ints[:, _PRIM].reshape(padded)[:n]
    geom = ints[:, _GEOM].reshape(padded)[:n]
    hit = np.flatnonzero(valid & (prim >= 0) & (geom >= 0))
    if len(hit) == 0:
        return index, distance
    face = prim[hit].astype(np.intp)
    t = _plane_distance(vertices, faces[face], o[hit], unit[hit])
    # Embree's single precision may report a hit a hair behind the origin
    ahead = t > min_distance
    index[hit[ahead]] = owner[face[ahead]]
    distance[hit[ahead]] = t[ahead]
    return index, distance


def _plane_distance(
    vertices: FloatArray, faces: NDArray[np.int64], o: FloatArray, d: FloatArray
) -> FloatArray:
    """Each ray's distance to the plane of its face (through the face's first vertex, normal to
    the cross product of its edges from it); along the plane, the distance to the face's
    centre instead."""
    p, p1, p2 = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    a = p1 - p
    b = p2 - p
    n0 = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    n1 = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    n2 = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        along = (p[:, 0] - o[:, 0]) * n0 + (p[:, 1] - o[:, 1]) * n1 + (p[:, 2] - o[:, 2]) * n2
        t: FloatArray = along / (d[:, 0] * n0 + d[:, 1] * n1 + d[:, 2] * n2)
    flat = np.flatnonzero(~np.isfinite(t))
    if len(flat):
        centre = (p[flat] + p1[flat] + p2[flat]) / 3.0
        of, df = o[flat], d[flat]
        t[flat] = (
            (centre[:, 0] - of[:, 0]) * df[:, 0]
            + (centre[:, 1] - of[:, 1]) * df[:, 1]
            + (centre[:, 2] - of[:, 2]) * df[:, 2]
        )
    return t


def _check_rays(origins: FloatArray, directions: FloatArray) -> None:
    if origins.ndim != 2 or origins.shape[1] != 3:
        raise ValueError(f"origins: expected a float64 array of shape (n, 3), not {origins.shape}")
    if directions.shape != origins.shape:
        raise ValueError(
            f"directions: expected a float64 array of shape {origins.shape}, not {directions.shape}"
        )


def first_hits(
    caster: Caster,
    origins: FloatArray,
    directions: FloatArray,
    index: IntpArray,
    distance: FloatArray,
) -> None:
    """Each ray's first mesh (-1: none) and distance (inf: none), written into ``index`` and
    ``distance``."""
    _check_rays(origins, directions)
    index[:], distance[:] = _cast(caster, origins, directions)


def nearest_hits(
    caster: Caster,
    origins: FloatArray,
    directions: FloatArray,
    rows: IntpArray,
    starts: FloatArray | None,
    targets: IntpArray,
    best: FloatArray,
    best_is_target: NDArray[np.bool_],
) -> None:
    """The rays of ``rows``, from ``starts`` along them (``None``: their origins); where a hit
    is nearer than ``best[row]``, ``best`` takes its distance and ``best_is_target`` whether it
    is ``targets[i]``."""
    _check_rays(origins, directions)
    n = len(origins)
    outside = np.flatnonzero((rows < 0) | (rows >= n))
    if len(outside):
        i = int(outside[0])
        raise ValueError(f"rows: row {i} is {int(rows[i])}, not one of the {n} rays")
    d = directions[rows]
    o = origins[rows] if starts is None else origins[rows] + d * starts[:, None]
    index, distance = _cast(caster, o, d)
    t = distance if starts is None else distance + starts
    nearer = t < best[rows]
    best[rows[nearer]] = t[nearer]
    best_is_target[rows[nearer]] = index[nearer] == targets[nearer]


def in_view(
    eyes: FloatArray,
    rotations: FloatArray,
    tan2: FloatArray,
    ranges: FloatArray,
    vertical_tan2: float,
    sizes: IntpArray,
    points: FloatArray,
    vectors: FloatArray,
    lengths: FloatArray,
    kept: IntpArray,
) -> int:
    """Of each query's points, those in its field of view and range (their vectors from the
    eye, lengths, indices), written to the first rows; how many."""
    if (sizes < 0).any() or int(sizes.sum()) != len(points):
        raise ValueError(
            f"sizes: they add up to {int(sizes.sum())} points, not the {len(points)} given"
        )
    eye = np.repeat(eyes, sizes, axis=0)
    r = np.repeat(rotations.reshape(-1, 9), sizes, axis=0)
    v = points - eye
    v0, v1, v2 = v[:, 0], v[:, 1], v[:, 2]
    length = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    # the vector in the head's frame (x along the gaze): v @ rotation
    x = v0 * r[:, 0] + v1 * r[:, 3] + v2 * r[:, 6]
    y = v0 * r[:, 1] + v1 * r[:, 4] + v2 * r[:, 7]
    z = v0 * r[:, 2] + v1 * r[:, 5] + v2 * r[:, 8]
    xx, yy = x * x, y * y
    inside = (
        (x > 0)
        & (yy <= xx * np.repeat(tan2, sizes))
        & (z * z <= (xx + yy) * vertical_tan2)
        & (length <= np.repeat(ranges, sizes))
        & (length > 0)
    )
    rows = np.flatnonzero(inside)
    count = len(rows)
    vectors[:count] = v[rows]
    lengths[:count] = length[rows]
    kept[:count] = rows
    return count


def segments_meet_boxes(
    start: FloatArray,
    ends: FloatArray,
    radii: FloatArray,
    boxes: FloatArray,
    meets: NDArray[np.bool_],
) -> None:
    """Whether each segment from ``start`` to ``ends[k]`` comes within ``radii[k]`` of one of
    the boxes (rows ``2j``, ``2j + 1``: lo and hi), written into ``meets``: the slab test."""
    if len(boxes) % 2:
        raise ValueError(f"boxes: {len(boxes)} rows, not a lo and a hi per box")
    pairs = boxes.reshape(-1, 2, 3)
    direction = ends - start
    widen = radii[:, None]
    near = np.zeros((len(ends), len(pairs)))
    far = np.ones((len(ends), len(pairs)))
    # a subnormal component's inverse overflows to inf, and inf times 0 is NaN: the C kernel's
    # IEEE results, without numpy's warnings
    with np.errstate(over="ignore", invalid="ignore"):
        inverse = 1.0 / np.where(direction == 0.0, 1e-300, direction)
        for axis in range(3):
            lo = (pairs[None, :, 0, axis] - widen - start[axis]) * inverse[:, axis, None]
            hi = (pairs[None, :, 1, axis] + widen - start[axis]) * inverse[:, axis, None]
            np.maximum(near, np.minimum(lo, hi), out=near)
            np.minimum(far, np.maximum(lo, hi), out=far)
    meets[:] = (near <= far).any(axis=1)


def ranks_by_length(groups: IntpArray, lengths: FloatArray, ranks: IntpArray) -> None:
    """Each ray's rank by length among its group's (the groups' rays contiguous and sorted;
    equal lengths in their order), written into ``ranks``."""
    if len(groups) == 0:
        return
    order = np.lexsort((lengths, groups))  # stable: equal lengths keep their order
    ordered = groups[order]
    first = np.searchsorted(ordered, ordered, side="left")
    ranks[order] = np.arange(len(groups)) - first


def box_exits(
    origins: FloatArray, directions: FloatArray, halves: FloatArray, exits: FloatArray
) -> None:
    """How far each ray goes from inside a box centred on the origin before it leaves it
    (a zero direction component on the box's face: never along that axis), into ``exits``."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a = (halves - origins) / directions
        b = (-halves - origins) / directions
    far = np.where(np.isnan(a), np.inf, np.maximum(a, b))
    exits[:] = np.minimum(np.minimum(far[:, 0], far[:, 1]), far[:, 2])
