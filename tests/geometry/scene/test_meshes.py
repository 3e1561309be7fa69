"""Shapes as meshes in their own frame, placed in the world, and their sample points."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from geometry.exceptions import InvalidShape
from geometry.scene.meshes import (
    IDENTITY,
    MAX_SAMPLES,
    mesh_data,
    placed,
    placed_vertices,
    pose_matrix,
    rotation_matrices,
    rotation_matrix,
    sample_points,
    sample_points_many,
)
from geometry.types import BoxShape, MeshShape, Pose

YAW_90 = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))


def off_centre_box(path: Path) -> Path:
    mesh = trimesh.creation.box(extents=(0.2, 0.4, 0.6))
    mesh.apply_translation((3.0, -1.0, 2.0))
    mesh.export(path)
    return path


def test_a_box_is_a_mesh_of_its_size_centred_on_its_frame() -> None:
    data = mesh_data(BoxShape((0.2, 0.4, 0.6)))
    assert data.faces.shape == (12, 3)
    assert data.extents == pytest.approx([0.2, 0.4, 0.6])
    assert data.vertices.min(axis=0) == pytest.approx([-0.1, -0.2, -0.3])


def test_a_shape_is_loaded_once_and_cannot_be_mutated() -> None:
    shape = BoxShape((1.0, 2.0, 3.0))
    data = mesh_data(shape)
    assert mesh_data(BoxShape((1.0, 2.0, 3.0))) is data
    with pytest.raises(ValueError, match="read-only"):
        data.vertices[0, 0] = 5.0
    copy = data.trimesh()
    copy.apply_translation((1, 0, 0))
    assert data.vertices.min(axis=0)[0] == pytest.approx(-0.5)


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".glb"])
def test_a_mesh_file_is_loaded_scaled_and_centred_on_its_bounds(
    tmp_path: Path, suffix: str
) -> None:
    path = off_centre_box(tmp_path / f"box{suffix}")
    data = mesh_data(MeshShape(path, scale=2.0))
    assert data.faces.shape == (12, 3)
    assert data.extents == pytest.approx([0.4, 0.8, 1.2])
    assert (data.vertices.min(axis=0) + data.vertices.max(axis=0)) == pytest.approx([0, 0, 0])


def test_a_missing_mesh_file_is_an_invalid_shape_naming_the_file_and_its_owner(
    tmp_path: Path,
) -> None:
    missing = tmp_path / "nowhere.glb"
    with pytest.raises(InvalidShape, match=r"TABLE: mesh .*nowhere\.glb: no such file") as error:
        mesh_data(MeshShape(missing), owner="TABLE")
    assert error.value.detail["path"] == str(missing)
    assert error.value.detail["owner"] == "TABLE"


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".glb", ".nonsense"])
def test_a_file_that_is_not_a_mesh_is_an_invalid_shape(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"garbage{suffix}"
    path.write_text("this is not a mesh\n")
    with pytest.raises(InvalidShape, match=rf"garbage\{suffix}"):
        mesh_data(MeshShape(path))


def test_a_box_of_non_positive_size_or_a_non_positive_scale_is_an_invalid_shape(
    tmp_path: Path,
) -> None:
    with pytest.raises(InvalidShape, match="positive sizes"):
        mesh_data(BoxShape((1.0, 0.0, 1.0)))
    path = off_centre_box(tmp_path / "box.stl")
    with pytest.raises(InvalidShape, match="scale must be positive"):
        mesh_data(MeshShape(path, scale=-1.0))


def test_placing_rotates_then_translates_the_mesh() -> None:
    data = mesh_data(BoxShape((2.0, 1.0, 1.0)))
    pose = Pose((1.0, 2.0, 3.0), YAW_90)
    world = placed_vertices(data, pose)
    assert world.min(axis=0) == pytest.approx([0.5, 1.0, 2.5])
    assert world.max(axis=0) == pytest.approx([1.5, 3.0, 3.5])
    homogeneous = np.c_[data.vertices, np.ones(len(data.vertices))] @ pose_matrix(pose).T
    assert homogeneous[:, :3] == pytest.approx(world)
    assert placed(data, pose).bounds == pytest.approx(np.array([world.min(0), world.max(0)]))


def test_box_samples_are_its_centre_then_its_corners_pulled_slightly_inward() -> None:
    data = mesh_data(BoxShape((1.0, 1.0, 1.0)))
    points = sample_points(data, Pose((10.0, 0.0, 0.0)))
    assert points.shape == (MAX_SAMPLES, 3)
    assert points[0] == pytest.approx([10, 0, 0])
    corners = np.abs(points[1:] - [10, 0, 0])
    assert np.all((corners > 0.4) & (corners < 0.5))
    # the first corners are opposite: a few samples already span the box
    assert points[1] == pytest.approx(2 * points[0] - points[2])
    assert len(sample_points(data, Pose((0, 0, 0)), count=3)) == 3
    assert len(sample_points(data, Pose((0, 0, 0)), count=50)) == MAX_SAMPLES


def test_mesh_samples_lie_on_the_mesh_not_in_the_empty_corners_of_its_box(tmp_path: Path) -> None:
    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(subdivisions=3, radius=1.0).export(path)
    data = mesh_data(MeshShape(path))
    radii = np.linalg.norm(data.samples[1:], axis=1)
    assert radii == pytest.approx(np.full(8, 0.9), abs=0.02)


def test_samples_of_many_placed_meshes_are_those_of_each() -> None:
    meshes = [mesh_data(BoxShape((1.0, 2.0, 3.0))), mesh_data(BoxShape((0.1, 0.1, 0.1)))]
    poses = [Pose((1.0, 0.0, 0.0), YAW_90), Pose((0.0, 5.0, 1.0))]
    many = sample_points_many(meshes, poses, count=5)
    assert many.shape == (2, 5, 3)
    for k in range(2):
        assert many[k] == pytest.approx(sample_points(meshes[k], poses[k], count=5))


def test_samples_of_many_placed_meshes_are_bit_for_bit_one_product_for_them_all() -> None:
    """Unturned poses are not rotated and shared meshes are stacked once: the same numbers as
    rotating every mesh's samples, turned or not, in one product."""
    rng = np.random.default_rng(7)
    shapes = [mesh_data(BoxShape((0.1 + k / 10, 0.3, 0.2 + k / 7))) for k in range(3)]
    meshes = [shapes[k % 3] for k in range(12)]
    turned = rng.normal(size=(12, 4))
    poses = [
        Pose(tuple(rng.uniform(-5, 5, 3)), tuple(turned[k]) if k % 4 else IDENTITY)
        for k in range(12)
    ]
    for count in (1, 4, MAX_SAMPLES):
        local = np.stack([mesh.samples[:count] for mesh in meshes])
        rotations = rotation_matrices([pose.orientation for pose in poses])
        positions = np.array([pose.position for pose in poses])
        expected = np.einsum("nij,nkj->nki", rotations, local) + positions[:, None, :]
        many = sample_points_many(meshes, poses, count)
        assert many.tobytes() == expected.tobytes()
    assert sample_points_many([], [], 3).shape == (0, 3, 3)


def test_many_rotations_at_once_are_one_at_a_times_to_the_bit() -> None:
    """The rays' meshes (many at once) and the relations' boxes (one at a time) turn alike:
    the norm summed in one order in both (numpy's own reduction of four numbers sums them in
    another, which differs in the last bit for about one quaternion in seven)."""
    rng = np.random.default_rng(11)
    quaternions = rng.normal(size=(5000, 4)) * rng.uniform(0.5, 2.0, (5000, 1))
    many = rotation_matrices(quaternions)
    for k in range(len(quaternions)):
        one = rotation_matrix(Pose((0.0, 0.0, 0.0), tuple(quaternions[k].tolist())))
        assert np.array_equal(one, many[k]), k
    with pytest.raises(ValueError, match="zero quaternion"):
        rotation_matrices([(0.0, 0.0, 0.0, 0.0)])
