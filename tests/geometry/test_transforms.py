"""Quaternion and pose math: rotations, composition, inverses, headings, look rotations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from geometry.transforms import (
    angle_between,
    compose,
    cross,
    distance,
    dot,
    gaze_direction,
    is_finite,
    look_at,
    look_rotation,
    norm,
    normalised,
    pitch_of,
    points_to_local,
    points_to_world,
    pose_compose,
    pose_inverse,
    quaternion_from_axis_angle,
    quaternion_inverse,
    quaternion_multiply,
    quaternion_norm,
    quaternion_normalised,
    rotate,
    rotation_matrix,
    to_local,
    to_world,
    yaw_of,
    yaw_quaternion,
)
from geometry.types import IDENTITY, Pose, Quat, Vec3

coordinate = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False)
vectors = st.tuples(coordinate, coordinate, coordinate)
non_zero = vectors.filter(lambda v: norm(v) > 1e-3)
quaternions = (
    st.tuples(coordinate, coordinate, coordinate, coordinate)
    .filter(lambda q: quaternion_norm(q) > 1e-3)
    .map(quaternion_normalised)
)


def close(a: tuple[float, ...], b: tuple[float, ...], tol: float = 1e-9) -> bool:
    return len(a) == len(b) and all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))


def same_rotation(a: Quat, b: Quat, tol: float = 1e-9) -> bool:
    """q and -q are the same rotation."""
    return close(a, b, tol) or close(a, tuple(-c for c in b), tol)


# -- vectors ------------------------------------------------------------------------------------


def test_vector_helpers() -> None:
    assert dot((1.0, 2.0, 3.0), (4.0, -5.0, 6.0)) == 12.0
    assert cross((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)) == (0.0, 0.0, 1.0)
    assert norm((3.0, 4.0, 12.0)) == 13.0
    assert distance((1.0, 1.0, 1.0), (4.0, 5.0, 1.0)) == 5.0
    assert close(normalised((0.0, 3.0, 4.0)), (0.0, 0.6, 0.8))
    assert is_finite((1.0, -2.0, 0.0))
    assert not is_finite((1.0, math.nan))
    assert not is_finite((math.inf,))


def test_normalising_zero_is_refused() -> None:
    with pytest.raises(ValueError):
        normalised((0.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        quaternion_normalised((0.0, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        quaternion_inverse((0.0, 0.0, 0.0, 0.0))


def test_angle_between() -> None:
    assert angle_between((1.0, 0.0, 0.0), (0.0, 2.0, 0.0)) == pytest.approx(math.pi / 2)
    assert angle_between((1.0, 0.0, 0.0), (-3.0, 0.0, 0.0)) == pytest.approx(math.pi)
    assert angle_between((1.0, 1.0, 0.0), (2.0, 2.0, 0.0)) == pytest.approx(0.0, abs=1e-12)
    # stable for tiny angles, where acos of the dot product is not
    assert angle_between((1.0, 0.0, 0.0), (1.0, 1e-9, 0.0)) == pytest.approx(1e-9)


# -- quaternions --------------------------------------------------------------------------------


def test_identity_rotates_nothing() -> None:
    assert rotate(IDENTITY, (1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)


def test_quarter_turns() -> None:
    q = yaw_quaternion(math.pi / 2)
    assert close(rotate(q, (1.0, 0.0, 0.0)), (0.0, 1.0, 0.0))
    assert close(rotate(q, (0.0, 1.0, 0.0)), (-1.0, 0.0, 0.0))
    assert close(rotate(q, (0.0, 0.0, 1.0)), (0.0, 0.0, 1.0))
    about_x = quaternion_from_axis_angle((2.0, 0.0, 0.0), math.pi / 2)
    assert close(rotate(about_x, (0.0, 1.0, 0.0)), (0.0, 0.0, 1.0))
    about_y = quaternion_from_axis_angle((0.0, 1.0, 0.0), math.pi / 2)
    assert close(rotate(about_y, (1.0, 0.0, 0.0)), (0.0, 0.0, -1.0))


def test_compose_applies_the_right_one_first() -> None:
    yaw = yaw_quaternion(math.pi / 2)
    pitch_down = quaternion_from_axis_angle((0.0, 1.0, 0.0), math.pi / 2)
    # pitch first (x -> -z), then the yaw leaves -z alone
    assert close(rotate(compose(yaw, pitch_down), (1.0, 0.0, 0.0)), (0.0, 0.0, -1.0))
    # yaw first (x -> y), then the pitch about world y leaves y alone
    assert close(rotate(compose(pitch_down, yaw), (1.0, 0.0, 0.0)), (0.0, 1.0, 0.0))
    assert compose is quaternion_multiply


@given(quaternions, vectors)
def test_rotation_keeps_lengths(q: Quat, v: Vec3) -> None:
    assert norm(rotate(q, v)) == pytest.approx(norm(v), abs=1e-9)


@given(quaternions, quaternions, vectors)
def test_composition_is_successive_rotation(a: Quat, b: Quat, v: Vec3) -> None:
    assert close(rotate(compose(a, b), v), rotate(a, rotate(b, v)), 1e-8)


@given(quaternions, vectors)
def test_inverse_undoes(q: Quat, v: Vec3) -> None:
    assert close(rotate(quaternion_inverse(q), rotate(q, v)), v, 1e-8)
    assert same_rotation(compose(q, quaternion_inverse(q)), IDENTITY, 1e-9)


def test_inverse_of_a_non_unit_quaternion() -> None:
    q = (0.0, 0.0, 2.0, 0.0)
    assert close(quaternion_multiply(q, quaternion_inverse(q)), IDENTITY)


@given(quaternions, vectors)
def test_matrix_agrees_with_rotate(q: Quat, v: Vec3) -> None:
    assert close(tuple((rotation_matrix(q) @ np.array(v)).tolist()), rotate(q, v), 1e-8)


def test_quaternion_norm_and_normalised() -> None:
    assert quaternion_norm((0.0, 0.0, 3.0, 4.0)) == 5.0
    assert close(quaternion_normalised((0.0, 0.0, 3.0, 4.0)), (0.0, 0.0, 0.6, 0.8))


# -- headings -----------------------------------------------------------------------------------


@pytest.mark.parametrize("degrees", [0.0, 30.0, 90.0, 179.0, -45.0, -135.0])
def test_yaw_of_a_yaw(degrees: float) -> None:
    assert math.degrees(yaw_of(yaw_quaternion(math.radians(degrees)))) == pytest.approx(degrees)
    assert pitch_of(yaw_quaternion(math.radians(degrees))) == pytest.approx(0.0, abs=1e-12)


def test_yaw_and_pitch_of_a_gaze() -> None:
    q = look_rotation((-1.0, -1.0, -math.sqrt(2.0)))
    assert math.degrees(yaw_of(q)) == pytest.approx(-135.0)
    assert math.degrees(pitch_of(q)) == pytest.approx(-45.0)
    assert yaw_of(look_rotation((0.0, 0.0, -1.0))) == 0.0
    assert math.degrees(pitch_of(look_rotation((0.0, 0.0, 5.0)))) == pytest.approx(90.0)


@given(non_zero)
def test_look_rotation_points_its_x_axis_along_the_gaze_without_roll(direction: Vec3) -> None:
    q = look_rotation(direction)
    assert quaternion_norm(q) == pytest.approx(1.0)
    assert close(gaze_direction(q), normalised(direction), 1e-8)
    left = rotate(q, (0.0, 1.0, 0.0))
    up = rotate(q, (0.0, 0.0, 1.0))
    assert left[2] == pytest.approx(0.0, abs=1e-9)  # no roll: the y axis stays horizontal
    assert up[2] >= -1e-9  # and z points up, not down


def test_look_rotation_examples() -> None:
    assert same_rotation(look_rotation((3.0, 0.0, 0.0)), IDENTITY)
    assert same_rotation(look_rotation((0.0, 1.0, 0.0)), yaw_quaternion(math.pi / 2))
    down = look_rotation((0.0, 0.0, -1.0))
    assert close(gaze_direction(down), (0.0, 0.0, -1.0))
    assert close(rotate(down, (0.0, 1.0, 0.0)), (0.0, 1.0, 0.0))  # a vertical gaze keeps yaw 0
    with pytest.raises(ValueError):
        look_rotation((0.0, 0.0, 0.0))


def test_look_at() -> None:
    q = look_at((1.0, 1.0, 1.6), (1.0, 3.0, 1.6))
    assert close(gaze_direction(q), (0.0, 1.0, 0.0))
    with pytest.raises(ValueError):
        look_at((1.0, 1.0, 1.0), (1.0, 1.0, 1.0))


# -- poses --------------------------------------------------------------------------------------


def test_world_and_local_points() -> None:
    pose = Pose((1.0, 2.0, 0.5), yaw_quaternion(math.pi / 2))
    assert close(to_world(pose, (1.0, 0.0, 0.0)), (1.0, 3.0, 0.5))
    assert close(to_local(pose, (1.0, 3.0, 0.5)), (1.0, 0.0, 0.0))


@given(vectors, quaternions, vectors)
def test_local_and_world_are_inverse(position: Vec3, q: Quat, point: Vec3) -> None:
    pose = Pose(position, q)
    assert close(to_local(pose, to_world(pose, point)), point, 1e-8)
    assert close(to_world(pose, to_local(pose, point)), point, 1e-8)


@given(vectors, quaternions, vectors, quaternions, vectors)
def test_pose_composition(p1: Vec3, q1: Quat, p2: Vec3, q2: Quat, point: Vec3) -> None:
    parent, child = Pose(p1, q1), Pose(p2, q2)
    both = pose_compose(parent, child)
    assert close(to_world(both, point), to_world(parent, to_world(child, point)), 1e-7)
    inverse = pose_inverse(parent)
    assert close(to_world(inverse, point), to_local(parent, point), 1e-7)
    identity = pose_compose(parent, inverse)
    assert close(identity.position, (0.0, 0.0, 0.0), 1e-7)
    assert same_rotation(identity.orientation, IDENTITY, 1e-9)


@given(vectors, quaternions)
def test_many_points_agree_with_one(position: Vec3, q: Quat) -> None:
    pose = Pose(position, q)
    points = [(0.1, 0.2, 0.3), (-1.0, 0.0, 2.0), (0.0, 0.0, 0.0)]
    world = points_to_world(pose, points)
    assert world.shape == (3, 3)
    for row, point in zip(world.tolist(), points, strict=True):
        assert close(tuple(row), to_world(pose, point), 1e-8)
    back = points_to_local(pose, world)
    assert np.allclose(back, np.array(points), atol=1e-8)


def test_many_points_identity_fast_path() -> None:
    pose = Pose((1.0, 2.0, 3.0))
    assert points_to_world(pose, [(0.0, 0.0, 0.0)]).tolist() == [[1.0, 2.0, 3.0]]
    assert points_to_local(pose, [(1.0, 2.0, 3.0)]).tolist() == [[0.0, 0.0, 0.0]]
    assert points_to_world(pose, np.zeros((0, 3))).shape == (0, 3)
