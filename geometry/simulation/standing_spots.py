"""Where a person stands to reach a point: a free spot outside the furniture, facing it.

Pure geometry for the simulated walks of :mod:`geometry.simulation.actions`. The point stands on its
*ground support*: of the furniture whose footprint holds the point and whose bottom is below it,
the lowest (then the largest): the table under a box, also under a box on a box. The candidate
spots are at that support's four edges, the edge nearest to the point first (as near: the one
nearest to where the person stands now), each on the line through the point perpendicular to
the edge, ``comfortable`` metres from it horizontally when the edge allows and never closer to the
edge than ``least`` (the body's front plus a clearance). A point on nothing (the floor) gets
spots ``comfortable`` from it, on the side the person comes from first, then around it. The first
candidate where the body, facing the point, overlaps no obstacle is the one.

Units: metres, radians; positions in the world frame (z up).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from geometry.scene import boxes
from geometry.scene.boxes import Box
from geometry.transforms import yaw_quaternion
from geometry.types import Pose, Vec3

__all__ = ["ground_support", "overlap", "spot_candidates", "standing_pose"]

#: the bearings tried around a point on nothing (the floor), from the person's side, degrees
_RING_DEG = (0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0, 180.0)


def overlap(a: Box, b: Box) -> bool:
    """Whether two boxes share a volume (touching is not overlapping)."""
    return all(min(a[1][k], b[1][k]) - max(a[0][k], b[0][k]) > 1e-9 for k in range(3))


def ground_support(point: Vec3, furniture: Sequence[Box]) -> Box | None:
    """The box ``point`` stands on, down to the floor (see the module's docstring); ``None``:
    on nothing."""
    best: tuple[float, float, Box] | None = None
    for lo, hi in furniture:
        holds = lo[0] <= point[0] <= hi[0] and lo[1] <= point[1] <= hi[1]
        if holds and lo[2] < point[2]:
            key = (lo[2], -(hi[0] - lo[0]) * (hi[1] - lo[1]), (lo, hi))
            if best is None or key[:2] < best[:2]:
                best = key
    return None if best is None else best[2]


def spot_candidates(
    point: Vec3, support: Box | None, here: Vec3, comfortable: float, least: float
) -> list[Vec3]:
    """Standing spots (body centres, at ``here``'s height), best first (see the module's
    docstring); ``here``: where the body is now."""
    z = here[2]
    if support is None:
        radius = max(comfortable, least)
        toward = math.atan2(here[1] - point[1], here[0] - point[0])
        return [
            (
                point[0] + radius * math.cos(toward + math.radians(a)),
                point[1] + radius * math.sin(toward + math.radians(a)),
                z,
            )
            for a in _RING_DEG
        ]
    lo, hi = support
    px, py = min(max(point[0], lo[0]), hi[0]), min(max(point[1], lo[1]), hi[1])
    sides: list[tuple[float, Vec3]] = []
    for depth, edge, normal in (
        (px - lo[0], (lo[0], py), (-1.0, 0.0)),
        (hi[0] - px, (hi[0], py), (1.0, 0.0)),
        (py - lo[1], (px, lo[1]), (0.0, -1.0)),
        (hi[1] - py, (px, hi[1]), (0.0, 1.0)),
    ):
        d = max(least, comfortable - depth)
        sides.append((depth, (edge[0] + d * normal[0], edge[1] + d * normal[1], z)))
    sides.sort(key=lambda s: (round(s[0], 9), math.dist(s[1], here)))
    return [spot for _, spot in sides]


def standing_pose(
    point: Vec3,
    body: Box,
    here: Vec3,
    furniture: Sequence[Box],
    obstacles: Sequence[Box],
    comfortable: float,
    clearance: float,
) -> Pose | None:
    """The body's pose (turned about z to face ``point``) at the first free spot, or ``None``.

    :param body: the body's box in its own frame (its front is ``body[1][0]``, along +x)
    :param furniture: the world boxes of the furniture (supports, and obstacles)
    :param obstacles: other world boxes the body must not overlap (other people)
    """
    support = ground_support(point, furniture)
    least = body[1][0] + clearance
    for spot in spot_candidates(point, support, here, comfortable, least):
        pose = Pose(spot, yaw_quaternion(math.atan2(point[1] - spot[1], point[0] - spot[0])))
        placed = boxes.world_aabb(pose, body)
        if not any(overlap(placed, other) for other in (*furniture, *obstacles)):
            return pose
    return None
