"""Bounding-box geometry in the world frame: the boxes the spatial relations are computed on.

An entity is reduced to its world axis-aligned bounding box (AABB), ``(lo, hi)``: the AABB of its
local bounds rotated and translated by its pose (for the usual yaw-only rotation, the box that
encloses the turned footprint). Its *footprint* is that box's rectangle in the xy plane.

Scalar functions (one box, one pair) are plain Python, for clarity and tests; the ``cross_*``
and ``points_*`` functions compute the same quantities for every pair of two sets at once, on
``(N, 3)`` arrays of corners, for the worker's 30 Hz frame (200 objects: 40,000 pairs in a few
numpy calls).

Units: metres, square metres.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from geometry.exceptions import InvalidShape
from geometry.transforms import rotation_matrix
from geometry.types import BoxShape, MeshShape, Pose, Shape, Vec3

#: A box as its two opposite corners, ``(lo, hi)`` with ``lo <= hi`` on every axis.
Box = tuple[Vec3, Vec3]

Array = NDArray[np.float64]


def local_bounds(shape: Shape, entity_id: str, bounds: Mapping[str, Box]) -> Box:
    """The box of ``shape`` in its entity's own frame.

    A :class:`BoxShape` is centred on its pose: ``(-size / 2, size / 2)``. A :class:`MeshShape`'s
    bounds are not read here (no mesh loading in this module): ``bounds[entity_id]`` must give
    them, already scaled, in the entity's frame (as the mesh loader computes them).

    Raises :class:`InvalidShape` for a non-positive box size or a mesh without bounds.
    """
    if isinstance(shape, BoxShape):
        sx, sy, sz = shape.size
        if not (sx > 0 and sy > 0 and sz > 0):
            raise InvalidShape(f"{entity_id}: a box needs a positive size, got {shape.size}")
        return (-sx / 2, -sy / 2, -sz / 2), (sx / 2, sy / 2, sz / 2)
    if isinstance(shape, MeshShape):
        try:
            lo, hi = bounds[entity_id]
        except KeyError:
            raise InvalidShape(f"{entity_id}: no bounds given for its mesh {shape.path}") from None
        if not all(a <= b for a, b in zip(lo, hi, strict=True)):
            raise InvalidShape(f"{entity_id}: mesh bounds {lo} .. {hi} are inverted")
        return lo, hi
    raise InvalidShape(f"{entity_id}: unknown shape {shape!r}")  # pragma: no cover


def world_aabb(pose: Pose, local: Box) -> Box:
    """The world AABB of the local box ``local`` placed at ``pose``: the smallest axis-aligned box
    enclosing the rotated box (exact for the rotated box's eight corners)."""
    lo = np.asarray(local[0], dtype=np.float64)
    hi = np.asarray(local[1], dtype=np.float64)
    rot = rotation_matrix(pose.orientation)
    centre = np.asarray(pose.position, dtype=np.float64) + rot @ ((lo + hi) / 2)
    half = np.abs(rot) @ ((hi - lo) / 2)
    wlo, whi = centre - half, centre + half
    return (
        (float(wlo[0]), float(wlo[1]), float(wlo[2])),
        (float(whi[0]), float(whi[1]), float(whi[2])),
    )


# -- one box, one pair ---------------------------------------------------------------------------


def centre(box: Box) -> Vec3:
    lo, hi = box
    return ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2)


def footprint_area(box: Box) -> float:
    """The area of the box's xy rectangle."""
    lo, hi = box
    return (hi[0] - lo[0]) * (hi[1] - lo[1])


def footprint_overlap(a: Box, b: Box) -> float:
    """The area of the intersection of the two footprints (0 when they are apart)."""
    ox = min(a[1][0], b[1][0]) - max(a[0][0], b[0][0])
    oy = min(a[1][1], b[1][1]) - max(a[0][1], b[0][1])
    return max(ox, 0.0) * max(oy, 0.0)


def footprint_distance(a: Box, b: Box) -> float:
    """The distance between the footprints' closest points (0 when they touch or overlap)."""
    dx = max(b[0][0] - a[1][0], a[0][0] - b[1][0], 0.0)
    dy = max(b[0][1] - a[1][1], a[0][1] - b[1][1], 0.0)
    return math.hypot(dx, dy)


def footprint_protrusion(inner: Box, outer: Box) -> float:
    """How far ``inner``'s footprint sticks out of ``outer``'s, on its worst side: ``<= 0`` when
    it lies inside (then minus its clearance to the nearest side)."""
    return max(
        outer[0][0] - inner[0][0],
        outer[0][1] - inner[0][1],
        inner[1][0] - outer[1][0],
        inner[1][1] - outer[1][1],
    )


def vertical_gap(upper: Box, lower: Box) -> float:
    """The height of ``upper``'s bottom above ``lower``'s top (negative when it sinks into it)."""
    return upper[0][2] - lower[1][2]


def vertical_overlap(a: Box, b: Box) -> float:
    """The length of the intersection of the two vertical extents (negative: the gap between)."""
    return min(a[1][2], b[1][2]) - max(a[0][2], b[0][2])


def point_box_distance(point: Vec3, box: Box) -> float:
    """The distance from ``point`` to the closest point of ``box`` (0 inside it)."""
    lo, hi = box
    d = [max(lo[k] - point[k], point[k] - hi[k], 0.0) for k in range(3)]
    return math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


def box_distance(a: Box, b: Box) -> float:
    """The distance between the two boxes' closest points (0 when they touch or overlap)."""
    d = [max(b[0][k] - a[1][k], a[0][k] - b[1][k], 0.0) for k in range(3)]
    return math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


# -- many boxes at once: every box of a set ``a`` against every box of a set ``b`` -----------------
#
# ``lo``, ``hi`` are ``(N, 3)`` arrays of corners; a result ``[i, j]`` is for the pair
# ``(a[i], b[j])``, as the scalar function of the same name gives it.


def interval_overlaps(a_lo: Array, a_hi: Array, b_lo: Array, b_hi: Array) -> Array:
    """``[i, j]``: the length of the intersection of the intervals ``a_lo[i] .. a_hi[i]`` and
    ``b_lo[j] .. b_hi[j]`` (1-D inputs); negative, it is minus the gap between them."""
    result: Array = np.minimum.outer(a_hi, b_hi) - np.maximum.outer(a_lo, b_lo)
    return result


def cross_footprint_overlap(a_lo: Array, a_hi: Array, b_lo: Array, b_hi: Array) -> Array:
    """``[i, j]``: :func:`footprint_overlap` of ``a[i]`` and ``b[j]``."""
    ox = interval_overlaps(a_lo[:, 0], a_hi[:, 0], b_lo[:, 0], b_hi[:, 0])
    oy = interval_overlaps(a_lo[:, 1], a_hi[:, 1], b_lo[:, 1], b_hi[:, 1])
    result: Array = np.maximum(ox, 0.0) * np.maximum(oy, 0.0)
    return result


def cross_footprint_distance(a_lo: Array, a_hi: Array, b_lo: Array, b_hi: Array) -> Array:
    """``[i, j]``: :func:`footprint_distance` of ``a[i]`` and ``b[j]``."""
    ox = interval_overlaps(a_lo[:, 0], a_hi[:, 0], b_lo[:, 0], b_hi[:, 0])
    oy = interval_overlaps(a_lo[:, 1], a_hi[:, 1], b_lo[:, 1], b_hi[:, 1])
    result: Array = np.hypot(np.maximum(-ox, 0.0), np.maximum(-oy, 0.0))
    return result


def cross_footprint_protrusion(
    inner_lo: Array, inner_hi: Array, outer_lo: Array, outer_hi: Array
) -> Array:
    """``[i, j]``: :func:`footprint_protrusion` of ``inner[i]`` out of ``outer[j]``."""
    result: Array = np.maximum(
        np.maximum(
            np.subtract.outer(inner_hi[:, 0], outer_hi[:, 0]),
            np.subtract.outer(inner_hi[:, 1], outer_hi[:, 1]),
        ),
        np.maximum(
            -np.subtract.outer(inner_lo[:, 0], outer_lo[:, 0]),
            -np.subtract.outer(inner_lo[:, 1], outer_lo[:, 1]),
        ),
    )
    return result


def cross_vertical_overlap(a_lo: Array, a_hi: Array, b_lo: Array, b_hi: Array) -> Array:
    """``[i, j]``: :func:`vertical_overlap` of ``a[i]`` and ``b[j]``."""
    return interval_overlaps(a_lo[:, 2], a_hi[:, 2], b_lo[:, 2], b_hi[:, 2])


def points_box_distance(points: Array, lo: Array, hi: Array) -> Array:
    """``[p, i]``: :func:`point_box_distance` of ``points[p]`` (``points`` is ``(M, 3)``) to
    box ``i``."""
    d = np.maximum(lo[None, :, :] - points[:, None, :], points[:, None, :] - hi[None, :, :])
    np.maximum(d, 0.0, out=d)
    result: Array = np.sqrt((d * d).sum(axis=-1))
    return result
