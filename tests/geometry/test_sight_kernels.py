"""The compiled sight-ray kernels (``geometry/_sight_kernels.c``): what they refuse, and that
they answer as the binding and the numpy code they replaced."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from geometry._sight_kernels import first_hits
from geometry.embree import TriangleScene
from geometry.raycast import MIN_DISTANCE, EmbreeRayCaster


def _caster() -> EmbreeRayCaster:
    caster = EmbreeRayCaster()
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    far = box.copy()
    far.apply_translation((3.0, 0.0, 0.0))
    caster.build({"near": (box.vertices, box.faces), "far": (far.vertices, far.faces)})
    return caster


def _arguments(caster: EmbreeRayCaster, rays: int) -> list[object]:
    assert caster._scene is not None
    return [
        TriangleScene.intersect16_address(),
        caster._scene.handle,
        np.zeros((rays, 3)),
        np.tile([1.0, 0.0, 0.0], (rays, 1)),
        caster._offset,
        caster._scale,
        caster._vertices,
        caster._faces,
        caster._face_owner,
        caster._v0,
        caster._normals,
        MIN_DISTANCE,
        np.zeros(rays, dtype=np.intp),
        np.zeros(rays),
    ]


@pytest.mark.parametrize(
    ("position", "bad", "named"),
    [
        (2, np.zeros((4, 2)), "origins"),
        (3, np.zeros((3, 3)), "directions"),
        (3, np.zeros((4, 3), dtype=np.float32), "directions"),
        (7, np.zeros((12, 3), dtype=np.float64), "faces"),
        (8, np.zeros(5, dtype=np.intp), "owner"),
        (12, np.zeros(4, dtype=np.int32), "index"),
        (13, np.zeros(4)[::-1].copy()[:3], "distance"),
    ],
)
def test_an_argument_of_the_wrong_type_or_shape_is_refused_by_name(
    position: int, bad: object, named: str
) -> None:
    arguments = _arguments(_caster(), 4)
    arguments[position] = bad
    with pytest.raises(ValueError, match=named):
        first_hits(*arguments)  # type: ignore[arg-type]


def test_a_read_only_output_is_refused_by_name() -> None:
    arguments = _arguments(_caster(), 4)
    frozen = np.zeros(4)
    frozen.flags.writeable = False
    arguments[13] = frozen
    with pytest.raises(ValueError, match="distance: not a C-contiguous writable"):
        first_hits(*arguments)  # type: ignore[arg-type]


def test_rays_with_a_non_finite_origin_or_direction_hit_nothing() -> None:
    caster = _caster()
    origins = np.array([[-2.0, 0, 0], [np.nan, 0, 0], [-2.0, 0, 0], [-2.0, np.inf, 0]])
    directions = np.array([[1.0, 0, 0], [1.0, 0, 0], [np.inf, 0, 0], [1.0, 0, 0]])
    index, distance = caster.first_hit_indices(origins, directions)
    assert index.tolist() == [0, -1, -1, -1]
    assert distance[0] == pytest.approx(1.5) and np.isinf(distance[1:]).all()


def test_the_kernel_finds_the_faces_the_binding_finds_whatever_the_batch_size() -> None:
    caster = _caster()
    assert caster._scene is not None
    rng = np.random.default_rng(3)
    for rays in (1, 15, 16, 17, 100):
        origins = rng.uniform(-3.0, 6.0, (rays, 3))
        directions = rng.normal(size=(rays, 3))
        index, _ = caster.first_hit_indices(origins, directions)
        unit = directions / np.linalg.norm(directions, axis=1)[:, None]
        scaled = (origins - caster._offset) * caster._scale
        faces = caster._scene.first_faces(scaled.astype(np.float32), unit.astype(np.float32))
        expected = np.where(faces >= 0, caster._face_owner[faces], -1)
        assert index.tolist() == expected.tolist()
