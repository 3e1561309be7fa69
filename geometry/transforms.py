"""Pure rigid-transform math on the shared types: quaternions ``(x, y, z, w)``, vectors, poses.

Conventions are :mod:`geometry.types`'s: right-handed, z up, unit quaternions ``(x, y, z, w)``,
an agent's gaze along the +x axis of its head pose. The scalar helpers work on plain tuples
(fast for single points); :func:`rotation_matrix`, :func:`points_to_world` and
:func:`points_to_local` are their numpy counterparts for many points at once.

    >>> q = yaw_quaternion(math.pi / 2)      # a quarter turn to the left
    >>> tuple(round(c, 9) for c in rotate(q, (1.0, 0.0, 0.0)))
    (0.0, 1.0, 0.0)
    >>> round(math.degrees(yaw_of(look_rotation((0.0, 2.0, -1.0)))), 6)
    90.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from geometry.types import IDENTITY, Pose, Quat, Vec3

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "FloatArray",
    "add",
    "angle_between",
    "compose",
    "cross",
    "distance",
    "dot",
    "gaze_direction",
    "is_finite",
    "look_at",
    "look_rotation",
    "norm",
    "normalised",
    "pitch_of",
    "points_to_local",
    "points_to_world",
    "pose_compose",
    "pose_inverse",
    "quaternion_from_axis_angle",
    "quaternion_inverse",
    "quaternion_multiply",
    "quaternion_norm",
    "quaternion_normalised",
    "rotate",
    "rotation_matrix",
    "scale",
    "sub",
    "to_local",
    "to_world",
    "yaw_of",
    "yaw_quaternion",
]


# -- vectors -----------------------------------------------------------------------------------


def add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(v: Vec3, k: float) -> Vec3:
    return (v[0] * k, v[1] * k, v[2] * k)


def dot(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec3, b: Vec3) -> Vec3:
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def norm(v: Vec3) -> float:
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def distance(a: Vec3, b: Vec3) -> float:
    return norm(sub(a, b))


def normalised(v: Vec3) -> Vec3:
    """``v`` scaled to unit length; ``ValueError`` for the zero vector."""
    n = norm(v)
    if n == 0.0 or not math.isfinite(n):
        raise ValueError(f"cannot normalise the vector {v}")
    return (v[0] / n, v[1] / n, v[2] / n)


def angle_between(a: Vec3, b: Vec3) -> float:
    """The angle between two non-zero vectors, radians in ``[0, pi]`` (stable near 0 and pi)."""
    return math.atan2(norm(cross(a, b)), dot(a, b))


def is_finite(values: Sequence[float]) -> bool:
    """Whether every component is a finite number (no NaN, no infinity)."""
    return all(math.isfinite(c) for c in values)


# -- quaternions -------------------------------------------------------------------------------


def quaternion_norm(q: Quat) -> float:
    return math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])


def quaternion_normalised(q: Quat) -> Quat:
    """``q`` scaled to unit norm; ``ValueError`` for the zero quaternion."""
    n = quaternion_norm(q)
    if n == 0.0 or not math.isfinite(n):
        raise ValueError(f"cannot normalise the quaternion {q}")
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def quaternion_multiply(a: Quat, b: Quat) -> Quat:
    """The Hamilton product ``a * b``: rotating by it is rotating by ``b``, then by ``a``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


#: the same as :func:`quaternion_multiply`: ``compose(a, b)`` applies ``b`` first
compose = quaternion_multiply


def quaternion_inverse(q: Quat) -> Quat:
    """The inverse rotation (the conjugate, divided by the squared norm)."""
    n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]
    if n2 == 0.0:
        raise ValueError("the zero quaternion has no inverse")
    return (-q[0] / n2, -q[1] / n2, -q[2] / n2, q[3] / n2)


def quaternion_from_axis_angle(axis: Vec3, angle: float) -> Quat:
    """The rotation of ``angle`` radians about ``axis`` (right-hand rule)."""
    ux, uy, uz = normalised(axis)
    s = math.sin(angle / 2.0)
    return (ux * s, uy * s, uz * s, math.cos(angle / 2.0))


def yaw_quaternion(yaw: float) -> Quat:
    """The rotation of ``yaw`` radians about the world's z axis (counter-clockwise seen from
    above): +x turns towards +y."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def rotate(q: Quat, v: Vec3) -> Vec3:
    """``v`` rotated by the unit quaternion ``q``."""
    qx, qy, qz, qw = q
    vx, vy, vz = v
    # t = 2 (q_vec x v); v' = v + w t + q_vec x t
    tx = 2.0 * (qy * vz - qz * vy)
    ty = 2.0 * (qz * vx - qx * vz)
    tz = 2.0 * (qx * vy - qy * vx)
    return (
        vx + qw * tx + (qy * tz - qz * ty),
        vy + qw * ty + (qz * tx - qx * tz),
        vz + qw * tz + (qx * ty - qy * tx),
    )


def gaze_direction(q: Quat) -> Vec3:
    """The +x axis of the frame ``q`` orients: where an agent whose head has ``q`` looks."""
    return rotate(q, (1.0, 0.0, 0.0))


def yaw_of(q: Quat) -> float:
    """The heading of the frame's +x axis projected on the ground, radians in ``(-pi, pi]``,
    0 along the world's +x, counter-clockwise seen from above. 0 for a frame looking straight
    up or down."""
    x, y, _ = gaze_direction(q)
    if abs(x) < 1e-12 and abs(y) < 1e-12:
        return 0.0
    return math.atan2(y, x)


def pitch_of(q: Quat) -> float:
    """How far the frame's +x axis points above the horizontal, radians in ``[-pi/2, pi/2]``
    (negative: looking down)."""
    x, y, z = gaze_direction(q)
    return math.atan2(z, math.hypot(x, y))


def look_rotation(gaze_direction: Vec3) -> Quat:
    """The orientation whose +x axis points along ``gaze_direction``, with no roll (its y axis
    stays horizontal, its z axis up-ish): a head's orientation for a scenario author.

    A vertical gaze has no heading: the frame then keeps a yaw of 0. ``ValueError`` for the
    zero vector.
    """
    dx, dy, dz = normalised(gaze_direction)
    yaw = math.atan2(dy, dx) if (abs(dx) > 1e-12 or abs(dy) > 1e-12) else 0.0
    pitch = math.atan2(dz, math.hypot(dx, dy))
    # yaw about world z, then pitch about the turned y axis; a positive turn about y takes +x
    # down towards -z, hence the minus.
    half_yaw, half_pitch = yaw / 2.0, -pitch / 2.0
    cy, sy = math.cos(half_yaw), math.sin(half_yaw)
    cp, sp = math.cos(half_pitch), math.sin(half_pitch)
    # (0, 0, sy, cy) * (0, sp, 0, cp)
    return (-sy * sp, cy * sp, sy * cp, cy * cp)


def look_at(eye: Vec3, target: Vec3) -> Quat:
    """The head orientation of an eye at ``eye`` looking at ``target`` (see
    :func:`look_rotation`); ``ValueError`` when they coincide."""
    return look_rotation(sub(target, eye))


# -- poses -------------------------------------------------------------------------------------


def to_world(pose: Pose, local: Vec3) -> Vec3:
    """A point given in the pose's frame, in world coordinates."""
    return add(rotate(pose.orientation, local), pose.position)


def to_local(pose: Pose, world: Vec3) -> Vec3:
    """A world point, in the pose's frame."""
    return rotate(quaternion_inverse(pose.orientation), sub(world, pose.position))


def pose_compose(parent: Pose, child: Pose) -> Pose:
    """``child`` given in ``parent``'s frame, as a world pose."""
    return Pose(
        to_world(parent, child.position),
        quaternion_multiply(parent.orientation, child.orientation),
    )


def pose_inverse(pose: Pose) -> Pose:
    """The pose of the world frame in ``pose``'s frame."""
    inverse = quaternion_inverse(pose.orientation)
    return Pose(rotate(inverse, scale(pose.position, -1.0)), inverse)


# -- numpy, for many points ----------------------------------------------------------------------


def rotation_matrix(q: Quat) -> FloatArray:
    """The 3x3 rotation matrix of the quaternion ``q`` (``R @ v`` rotates ``v``; its columns are
    the rotated frame's axes), normalised here (so slightly off-unit inputs are fine). The
    arithmetic of :func:`geometry.scene.meshes.rotation_matrices`, one quaternion at a time: the two
    give the same bits.

    :raises ValueError: the zero quaternion
    """
    n = quaternion_norm(q)
    if n == 0.0:
        raise ValueError("a zero quaternion is not a rotation")
    x, y, z, w = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ],
        dtype=np.float64,
    )


def points_to_world(pose: Pose, points: npt.ArrayLike) -> FloatArray:
    """An ``(n, 3)`` array of points in the pose's frame, in world coordinates."""
    local = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if pose.orientation == IDENTITY:
        return local + np.asarray(pose.position, dtype=np.float64)
    world: FloatArray = local @ rotation_matrix(pose.orientation).T + np.asarray(pose.position)
    return world


def points_to_local(pose: Pose, points: npt.ArrayLike) -> FloatArray:
    """An ``(n, 3)`` array of world points, in the pose's frame."""
    world = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    shifted = world - np.asarray(pose.position, dtype=np.float64)
    if pose.orientation == IDENTITY:
        return shifted
    # row vectors: v_local = R^T v, i.e. rows @ R
    local: FloatArray = shifted @ rotation_matrix(pose.orientation)
    return local
