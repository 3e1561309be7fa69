"""The Embree 4 ctypes binding: a triangle scene and the first face each ray hits."""

from __future__ import annotations

import gc

import numpy as np
import pytest
import trimesh
from numpy.typing import NDArray

from geometry.sight import embree
from geometry.sight.embree import (
    PACKET,
    BuildQuality,
    EmbreeError,
    EmbreeUnavailableError,
    TriangleScene,
    device,
)

QUALITIES = list(BuildQuality)


def _box_scene() -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    return box.vertices.astype(np.float32), box.faces.astype(np.uint32)


def _rays_to_centroids(
    vertices: NDArray[np.float32], faces: NDArray[np.uint32], origin: tuple[float, float, float]
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    centroids = vertices[faces].astype(np.float64).mean(axis=1)
    origins = np.tile(np.asarray(origin, dtype=np.float64), (len(faces), 1))
    return origins.astype(np.float32), (centroids - origins).astype(np.float32)


def test_the_device_is_made_once() -> None:
    assert device() == device() != 0


@pytest.mark.parametrize("quality", QUALITIES, ids=[q.name for q in QUALITIES])
def test_a_ray_to_a_face_centroid_from_inside_hits_that_face(quality: BuildQuality) -> None:
    vertices, faces = _box_scene()
    scene = TriangleScene(vertices, faces, quality)
    origins, directions = _rays_to_centroids(vertices, faces, (0.0, 0.0, 0.0))
    hit = scene.first_faces(origins, directions)
    assert hit.dtype == np.intp
    assert hit.tolist() == list(range(len(faces)))


def test_a_ray_that_misses_is_minus_one_and_directions_need_not_be_unit() -> None:
    scene = TriangleScene(*_box_scene())
    origins = np.array([[0, 0, 5], [0, 0, 5], [0, 0, 5]], dtype=np.float32)
    directions = np.array([[0, 0, 1], [0, 0, -7], [1, 0, 0]], dtype=np.float32)
    hit = scene.first_faces(origins, directions)
    assert hit[0] == -1 and hit[2] == -1
    # straight down onto the top (z = 0.5): one of its two triangles
    top = {k for k, f in enumerate(_box_scene()[1]) if (_box_scene()[0][f][:, 2] == 0.5).all()}
    assert hit[1] in top


@pytest.mark.parametrize("count", [1, PACKET - 1, PACKET, PACKET + 1, 5 * PACKET + 3])
def test_many_rays_in_packets_with_a_partial_last_one(count: int) -> None:
    # two spheres far apart: each ray aims at one face's centroid from far outside
    sphere = trimesh.creation.uv_sphere(radius=1.0, count=[12, 12])
    vertices = np.concatenate([sphere.vertices, sphere.vertices + np.array([10.0, 0.0, 0.0])])
    faces = np.concatenate([sphere.faces, sphere.faces + len(sphere.vertices)])
    v32, f32 = vertices.astype(np.float32), faces.astype(np.uint32)
    scene = TriangleScene(v32, f32, BuildQuality.LOW)
    centroids = vertices[faces].mean(axis=1)
    normals = np.cross(
        vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]]
    )
    lengths = np.linalg.norm(normals, axis=1)
    proper = np.flatnonzero(lengths > 1e-9)  # the poles' degenerate triangles aside
    rng = np.random.default_rng(3)
    chosen = rng.choice(proper, size=count, replace=count > len(proper))
    unit = normals[chosen] / lengths[chosen, None]
    origins = centroids[chosen] + 3.0 * unit  # outside, along the face's outward normal
    directions = -unit * rng.uniform(0.5, 2.0, (count, 1))
    # every other ray from above everything, upwards: a miss
    away = np.arange(count) % 2 == 1
    origins[away] = [5.0, 0.0, 50.0]
    directions[away] = [0.0, 0.0, 1.0]
    hit = scene.first_faces(origins.astype(np.float32), directions.astype(np.float32))
    assert hit.shape == (count,)
    assert hit[~away].tolist() == chosen[~away].tolist()
    assert (hit[away] == -1).all()


def test_no_rays_no_faces() -> None:
    scene = TriangleScene(*_box_scene())
    assert scene.first_faces(np.zeros((0, 3)), np.zeros((0, 3))).shape == (0,)


def test_an_empty_scene_is_missed_by_every_ray() -> None:
    scene = TriangleScene(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.uint32))
    assert scene.triangle_count == 0
    hit = scene.first_faces(np.zeros((20, 3)), np.tile([1.0, 0.0, 0.0], (20, 1)))
    assert hit.tolist() == [-1] * 20


def test_invalid_input_is_refused() -> None:
    vertices, faces = _box_scene()
    with pytest.raises(ValueError, match="does not exist"):
        TriangleScene(vertices, np.array([[0, 1, len(vertices)]]))
    with pytest.raises(ValueError, match="does not exist"):
        TriangleScene(vertices, np.array([[0, 1, -1]]))
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        TriangleScene(vertices[:, :2], faces)
    scene = TriangleScene(vertices, faces)
    with pytest.raises(ValueError, match=r"\(k, 3\)"):
        scene.first_faces(np.zeros((4, 3)), np.zeros((3, 3)))
    scene.release()
    with pytest.raises(EmbreeError, match="released"):
        scene.first_faces(np.zeros((1, 3)), np.ones((1, 3)))


def test_the_buffers_stay_valid_after_the_caller_drops_its_arrays() -> None:
    vertices, faces = _box_scene()
    origins, directions = _rays_to_centroids(vertices, faces, (0.0, 0.0, 0.0))
    shared = faces.copy()
    shared.flags.writeable = False  # read-only uint32: the scene uses this very array
    scene = TriangleScene(vertices.copy(), shared)
    del shared
    # memory the dropped arrays had is reused and scribbled over
    for _ in range(20):
        np.full((len(faces), 3), 0xFFFFFF, dtype=np.uint32)
        np.full((len(vertices) + 1, 3), np.nan, dtype=np.float32)
    gc.collect()
    assert scene.first_faces(origins, directions).tolist() == list(range(len(faces)))


def test_a_writeable_face_array_is_copied() -> None:
    vertices, faces = _box_scene()
    origins, directions = _rays_to_centroids(vertices, faces, (0.0, 0.0, 0.0))
    scene = TriangleScene(vertices, faces)
    faces[:] = 0  # the caller's array changes; the scene's does not
    vertices[:] = 0
    assert scene.first_faces(origins, directions).tolist() == list(range(len(faces)))


def test_many_scenes_come_and_go() -> None:
    vertices, faces = _box_scene()
    origins, directions = _rays_to_centroids(vertices, faces, (0.0, 0.0, 0.0))
    for _ in range(200):
        scene = TriangleScene(vertices, faces, BuildQuality.LOW)
        assert scene.first_faces(origins, directions)[3] == 3
    del scene
    gc.collect()


def test_an_error_embree_reports_while_building_is_raised() -> None:
    vertices, faces = _box_scene()
    refit = 3  # RTC_BUILD_QUALITY_REFIT: refused for a scene
    with pytest.raises(EmbreeError, match="invalid build quality"):
        TriangleScene(vertices, faces, refit)  # type: ignore[arg-type]
    # the error was cleared: the next scene builds
    assert TriangleScene(vertices, faces).triangle_count == len(faces)


def test_a_missing_library_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("importlib.util.find_spec", lambda name: None)
    monkeypatch.setattr("ctypes.util.find_library", lambda name: None)
    with pytest.raises(EmbreeUnavailableError, match=r"no embreex package.*libembree4") as error:
        embree._library_path()
    assert isinstance(error.value, ImportError)


def test_the_library_is_the_one_embreex_ships() -> None:
    assert "embreex.libs" in embree._library_path() or ".dylibs" in embree._library_path()
