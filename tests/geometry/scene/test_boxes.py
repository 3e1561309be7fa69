"""Box geometry: world AABBs of placed shapes, footprint overlaps and distances, and the
whole-array versions agreeing with the one-pair functions."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry.exceptions import InvalidShape
from geometry.scene import boxes
from geometry.scene.boxes import Box
from geometry.types import BoxShape, MeshShape, Pose, Quat, Vec3


def yaw(degrees: float) -> Quat:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def assert_box(actual: Box, expected: Box) -> None:
    assert [*actual[0], *actual[1]] == pytest.approx([*expected[0], *expected[1]], abs=1e-9)


def corners_of(lo: Vec3, hi: Vec3) -> list[Vec3]:
    return [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]


# -- local bounds and world AABBs ------------------------------------------------------------------


def test_a_box_shape_is_centred_on_its_pose() -> None:
    assert boxes.local_bounds(BoxShape((0.4, 0.2, 0.1)), "B", {}) == (
        (-0.2, -0.1, -0.05),
        (0.2, 0.1, 0.05),
    )


@pytest.mark.parametrize("size", [(0.0, 1.0, 1.0), (1.0, -0.1, 1.0), (1.0, 1.0, math.nan)])
def test_a_box_without_a_positive_size_is_an_invalid_shape(size: Vec3) -> None:
    with pytest.raises(InvalidShape, match="positive size"):
        boxes.local_bounds(BoxShape(size), "B", {})


def test_a_mesh_takes_its_bounds_from_the_given_mapping() -> None:
    mesh = MeshShape(Path("chair.glb"))
    bounds: Box = ((-0.3, -0.2, 0.0), (0.3, 0.2, 0.9))
    assert boxes.local_bounds(mesh, "CHAIR", {"CHAIR": bounds}) == bounds


def test_a_mesh_without_bounds_is_an_invalid_shape() -> None:
    with pytest.raises(InvalidShape, match=r"CHAIR: no bounds"):
        boxes.local_bounds(MeshShape(Path("chair.glb")), "CHAIR", {})


def test_inverted_mesh_bounds_are_an_invalid_shape() -> None:
    with pytest.raises(InvalidShape, match="inverted"):
        boxes.local_bounds(MeshShape(Path("m.glb")), "M", {"M": ((1.0, 0, 0), (0.0, 1, 1))})


def test_an_unturned_box_is_its_local_box_moved_to_its_position() -> None:
    local: Box = ((-0.2, -0.1, -0.05), (0.2, 0.1, 0.05))
    assert_box(boxes.world_aabb(Pose((1.0, 2.0, 0.8)), local), ((0.8, 1.9, 0.75), (1.2, 2.1, 0.85)))


def test_a_box_turned_a_quarter_swaps_its_length_and_width() -> None:
    local: Box = ((-0.2, -0.1, -0.05), (0.2, 0.1, 0.05))
    assert_box(
        boxes.world_aabb(Pose((0.0, 0.0, 0.0), yaw(90)), local),
        ((-0.1, -0.2, -0.05), (0.1, 0.2, 0.05)),
    )


def test_a_square_turned_45_degrees_is_enclosed_by_its_diagonal() -> None:
    local: Box = ((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    h = math.sqrt(2) / 2
    assert_box(
        boxes.world_aabb(Pose((0.0, 0.0, 0.0), yaw(45)), local), ((-h, -h, -0.5), (h, h, 0.5))
    )


def test_bounds_off_the_origin_turn_with_the_entity() -> None:
    # a mesh whose local bounds start at its base: turned half a turn, it still stands up
    local: Box = ((0.0, 0.0, 0.0), (1.0, 0.5, 2.0))
    assert_box(
        boxes.world_aabb(Pose((0.0, 0.0, 0.0), yaw(180)), local),
        ((-1.0, -0.5, 0.0), (0.0, 0.0, 2.0)),
    )


def test_a_zero_quaternion_is_no_rotation() -> None:
    with pytest.raises(ValueError, match="zero quaternion"):
        boxes.world_aabb(Pose((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)), ((0, 0, 0), (1, 1, 1)))


quaternions = st.tuples(*(st.floats(-1.0, 1.0, allow_nan=False) for _ in range(4))).filter(
    lambda q: sum(c * c for c in q) > 0.01
)


@settings(max_examples=60, deadline=None)
@given(q=quaternions, size=st.tuples(*(st.floats(0.01, 2.0) for _ in range(3))))
def test_the_world_aabb_is_the_tightest_box_around_the_turned_corners(q: Quat, size: Vec3) -> None:
    local: Box = (
        (-size[0] / 2, -size[1] / 2, -size[2] / 2),
        (size[0] / 2, size[1] / 2, size[2] / 2),
    )
    lo, hi = boxes.world_aabb(Pose((0.5, -1.0, 2.0), q), local)
    n = math.sqrt(sum(c * c for c in q))
    x, y, z, w = (c / n for c in q)
    rot = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    turned = np.array(corners_of(*local)) @ rot.T + np.array([0.5, -1.0, 2.0])
    assert np.allclose(turned.min(axis=0), lo, atol=1e-9)
    assert np.allclose(turned.max(axis=0), hi, atol=1e-9)


# -- one pair --------------------------------------------------------------------------------------

TABLE: Box = ((-0.8, -0.4, 0.0), (0.8, 0.4, 0.75))


def test_a_box_within_a_table_overlaps_it_by_its_own_footprint() -> None:
    box: Box = ((0.0, 0.0, 0.75), (0.2, 0.1, 0.9))
    assert boxes.footprint_area(box) == pytest.approx(0.02)
    assert boxes.footprint_overlap(box, TABLE) == pytest.approx(0.02)


def test_a_box_half_over_the_edge_overlaps_by_half() -> None:
    box: Box = ((0.7, 0.0, 0.75), (0.9, 0.1, 0.9))
    assert boxes.footprint_overlap(box, TABLE) == pytest.approx(0.01)


def test_apart_footprints_do_not_overlap_and_are_at_their_gap() -> None:
    a: Box = ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    b: Box = ((1.3, 1.4, 0.0), (2.0, 2.0, 1.0))
    assert boxes.footprint_overlap(a, b) == 0.0
    assert boxes.footprint_distance(a, b) == pytest.approx(0.5)
    assert boxes.footprint_distance(a, a) == 0.0


def test_the_footprint_distance_ignores_heights() -> None:
    a: Box = ((0.0, 0.0, 0.0), (1.0, 1.0, 0.1))
    b: Box = ((1.2, 0.0, 5.0), (2.0, 1.0, 6.0))
    assert boxes.footprint_distance(a, b) == pytest.approx(0.2)
    assert boxes.box_distance(a, b) == pytest.approx(math.hypot(0.2, 4.9))


def test_protrusion_is_the_worst_side_and_negative_inside() -> None:
    outer: Box = ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert boxes.footprint_protrusion(((0.2, 0.3, 0.0), (0.7, 0.9, 1.0)), outer) == pytest.approx(
        -0.1
    )
    assert boxes.footprint_protrusion(((-0.05, 0.3, 0.0), (0.7, 1.02, 1.0)), outer) == (
        pytest.approx(0.05)
    )


def test_vertical_gap_and_overlap() -> None:
    box: Box = ((0.0, 0.0, 0.8), (0.2, 0.2, 0.95))
    assert boxes.vertical_gap(box, TABLE) == pytest.approx(0.05)
    assert boxes.vertical_overlap(box, TABLE) == pytest.approx(-0.05)
    assert boxes.vertical_overlap(box, ((0, 0, 0.9), (1, 1, 2))) == pytest.approx(0.05)


def test_a_point_inside_a_box_is_at_no_distance_and_one_outside_at_its_closest_point() -> None:
    assert boxes.point_box_distance((0.0, 0.0, 0.5), TABLE) == 0.0
    assert boxes.point_box_distance((1.1, 0.8, 0.75), TABLE) == pytest.approx(0.5)
    assert boxes.centre(TABLE) == pytest.approx((0.0, 0.0, 0.375))


# -- many at once agree with one at a time ---------------------------------------------------------

coordinate = st.floats(-2.0, 2.0, allow_nan=False)
extent = st.floats(0.01, 1.0, allow_nan=False)


@st.composite
def box_sets(draw: st.DrawFn) -> list[Box]:
    out: list[Box] = []
    for _ in range(draw(st.integers(1, 6))):
        lo = (draw(coordinate), draw(coordinate), draw(coordinate))
        size = (draw(extent), draw(extent), draw(extent))
        out.append((lo, (lo[0] + size[0], lo[1] + size[1], lo[2] + size[2])))
    return out


def arrays(bs: list[Box]) -> tuple[np.ndarray, np.ndarray]:
    return np.array([b[0] for b in bs]), np.array([b[1] for b in bs])


@settings(max_examples=60, deadline=None)
@given(a=box_sets(), b=box_sets(), point=st.tuples(coordinate, coordinate, coordinate))
def test_the_whole_array_functions_agree_with_the_one_pair_functions(
    a: list[Box], b: list[Box], point: Vec3
) -> None:
    alo, ahi = arrays(a)
    blo, bhi = arrays(b)
    pairs = {
        boxes.footprint_overlap: boxes.cross_footprint_overlap,
        boxes.footprint_distance: boxes.cross_footprint_distance,
        boxes.footprint_protrusion: boxes.cross_footprint_protrusion,
        boxes.vertical_overlap: boxes.cross_vertical_overlap,
    }
    for one, many in pairs.items():
        result = many(alo, ahi, blo, bhi)
        assert result.shape == (len(a), len(b))
        for i, x in enumerate(a):
            for j, y in enumerate(b):
                assert result[i, j] == pytest.approx(one(x, y), abs=1e-12)
    distances = boxes.points_box_distance(np.array([point]), blo, bhi)
    for j, y in enumerate(b):
        assert distances[0, j] == pytest.approx(boxes.point_box_distance(point, y), abs=1e-12)
