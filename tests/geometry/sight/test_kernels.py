"""The sight-ray kernels: what the compiled ones (``geometry/sight/_kernels.c``) refuse, that
they answer as the binding does, and that their numpy twins give the same bits."""

from __future__ import annotations

import importlib
from types import ModuleType

import numpy as np
import pytest
import trimesh

from geometry.sight import numpy_kernels
from geometry.sight.raycast import EmbreeRayCaster


def _compiled() -> ModuleType | None:
    try:
        return importlib.import_module("geometry.sight._kernels")
    except ImportError:  # not built (no C compiler), or hidden from the run
        return None


COMPILED = _compiled()
needs_compiled = pytest.mark.skipif(COMPILED is None, reason="the compiled kernels are not built")


@pytest.fixture
def compiled() -> ModuleType:
    assert COMPILED is not None
    return COMPILED


def _caster() -> EmbreeRayCaster:
    caster = EmbreeRayCaster()
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    far = box.copy()
    far.apply_translation((3.0, 0.0, 0.0))
    caster.build({"near": (box.vertices, box.faces), "far": (far.vertices, far.faces)})
    return caster


def _caster_tuple(caster: EmbreeRayCaster) -> list[object]:
    assert caster._kernel is not None
    return list(caster._kernel)


def _arguments(caster: EmbreeRayCaster, rays: int) -> list[object]:
    return [
        caster._kernel,
        np.zeros((rays, 3)),
        np.tile([1.0, 0.0, 0.0], (rays, 1)),
        np.zeros(rays, dtype=np.intp),
        np.zeros(rays),
    ]


@needs_compiled
@pytest.mark.parametrize(
    ("position", "bad", "named"),
    [
        (1, np.zeros((4, 2)), "origins"),
        (2, np.zeros((3, 3)), "directions"),
        (2, np.zeros((4, 3), dtype=np.float32), "directions"),
        (3, np.zeros(4, dtype=np.int32), "index"),
        (4, np.zeros(3), "distance"),
    ],
)
def test_an_argument_of_the_wrong_type_or_shape_is_refused_by_name(
    position: int, bad: object, named: str, compiled: ModuleType
) -> None:
    arguments = _arguments(_caster(), 4)
    arguments[position] = bad
    with pytest.raises(ValueError, match=named):
        compiled.first_hits(*arguments)


@needs_compiled
@pytest.mark.parametrize(
    ("position", "bad", "named"),
    [
        (0, 0, "no intersect function or no scene"),
        (2, np.zeros(3, dtype=np.float32), "offset"),
        (5, np.zeros((12, 3), dtype=np.float64), "faces"),
        (6, np.zeros(5, dtype=np.intp), "owner"),
    ],
)
def test_a_caster_of_the_wrong_make_is_refused_by_name(
    position: int, bad: object, named: str, compiled: ModuleType
) -> None:
    caster = _caster()
    arguments = _arguments(caster, 4)
    parts = _caster_tuple(caster)
    parts[position] = bad
    arguments[0] = tuple(parts)
    with pytest.raises(ValueError, match=named):
        compiled.first_hits(*arguments)
    with pytest.raises(TypeError, match="caster"):
        compiled.first_hits((1, 2), *arguments[1:])


@needs_compiled
def test_a_read_only_output_is_refused_by_name(compiled: ModuleType) -> None:
    arguments = _arguments(_caster(), 4)
    frozen = np.zeros(4)
    frozen.flags.writeable = False
    arguments[4] = frozen
    with pytest.raises(ValueError, match="distance: not a C-contiguous writable"):
        compiled.first_hits(*arguments)


def test_nearest_hits_keep_the_nearer_hit_and_whether_it_is_the_target() -> None:
    caster = _caster()  # "near" (index 0) from x -0.5 to 0.5, "far" (1) from 2.5 to 3.5
    origins = np.tile([-2.0, 0.0, 0.0], (4, 1))
    directions = np.tile([1.0, 0.0, 0.0], (4, 1))
    best = np.array([np.inf, 1.0, np.inf, np.inf])
    is_target = np.array([False, True, False, False])
    rows = np.array([0, 1, 3], dtype=np.intp)
    # row 0 from its origin; row 1 has a nearer hit already; row 3 starts past the near box
    caster.nearest_hits(
        origins, directions, rows, np.array([0.0, 0.0, 3.0]), np.array([0, 0, 1]), best, is_target
    )
    assert best.tolist() == pytest.approx([1.5, 1.0, np.inf, 4.5])
    assert is_target.tolist() == [True, True, False, True]


@needs_compiled
def test_nearest_hits_refuse_a_row_outside_the_batch(compiled: ModuleType) -> None:
    caster = _caster()
    assert caster._kernel is not None
    with pytest.raises(ValueError, match="rows: row 1 is 7, not one of the 4 rays"):
        compiled.nearest_hits(
            caster._kernel,
            np.zeros((4, 3)),
            np.ones((4, 3)),
            np.array([0, 7], dtype=np.intp),
            None,
            np.zeros(2, dtype=np.intp),
            np.zeros(4),
            np.zeros(4, dtype=bool),
        )


def test_rays_with_a_non_finite_origin_or_direction_hit_nothing() -> None:
    caster = _caster()
    origins = np.array([[-2.0, 0, 0], [np.nan, 0, 0], [-2.0, 0, 0], [-2.0, np.inf, 0]])
    directions = np.array([[1.0, 0, 0], [1.0, 0, 0], [np.inf, 0, 0], [1.0, 0, 0]])
    index, distance = caster.first_hit_indices(origins, directions)
    assert index.tolist() == [0, -1, -1, -1]
    assert distance[0] == pytest.approx(1.5) and np.isinf(distance[1:]).all()


def test_the_caster_finds_the_faces_its_scene_finds_in_embrees_frame_for_any_batch() -> None:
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


def _in_view_arguments(points: int) -> list[object]:
    return [
        np.zeros((2, 3)),
        np.tile(np.eye(3), (2, 1)),
        np.ones(2),
        np.full(2, 5.0),
        1.0,
        np.array([points - 1, 1], dtype=np.intp),
        np.ones((points, 3)),
        np.zeros((points, 3)),
        np.zeros(points),
        np.zeros(points, dtype=np.intp),
    ]


@needs_compiled
def test_in_view_keeps_the_points_in_each_querys_view_in_order(compiled: ModuleType) -> None:
    arguments = _in_view_arguments(4)
    # the first query looks along x, the second along -x (its head turned half a turn)
    arguments[1] = np.concatenate([np.eye(3), np.diag([-1.0, -1.0, 1.0])])
    arguments[6] = np.array([[1.0, 0.2, 0.1], [-1.0, 0, 0], [2.0, 0, 0], [-1.0, 0.1, 0]])
    count = compiled.in_view(*arguments)
    kept = arguments[9]
    assert isinstance(kept, np.ndarray)
    # query 0 (points 0-2): 0 and 2 ahead, 1 behind; query 1 (point 3): ahead of it
    assert count == 3 and kept[:count].tolist() == [0, 2, 3]


@needs_compiled
@pytest.mark.parametrize(
    ("position", "bad", "named"),
    [
        (1, np.zeros((3, 3)), "rotations"),
        (5, np.array([1, 1], dtype=np.intp), "sizes: they add up to 2 points, not the 4"),
        (5, np.array([5, -1], dtype=np.intp), "sizes"),
        (7, np.zeros((3, 3)), "vectors"),
    ],
)
def test_in_view_refuses_an_argument_of_the_wrong_shape_by_name(
    position: int, bad: object, named: str, compiled: ModuleType
) -> None:
    arguments = _in_view_arguments(4)
    arguments[position] = bad
    with pytest.raises(ValueError, match=named):
        compiled.in_view(*arguments)


def _scene_of_spheres(seed: int) -> EmbreeRayCaster:
    rng = np.random.default_rng(seed)
    meshes = {}
    for k in range(12):
        sphere = trimesh.creation.icosphere(subdivisions=2, radius=rng.uniform(0.1, 0.6))
        sphere.apply_translation(rng.uniform(-3.0, 3.0, 3))
        meshes[f"sphere {k}"] = (sphere.vertices, sphere.faces)
    caster = EmbreeRayCaster()
    caster.build(meshes)
    return caster


def _rays(seed: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    origins = rng.uniform(-4.0, 4.0, (count, 3))
    directions = rng.normal(size=(count, 3))
    directions[: count // 20] = 0.0  # a zero direction hits nothing
    origins[count // 20 : count // 10, 1] = np.nan  # nor does a non-finite origin
    return origins, directions


@needs_compiled
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_numpy_twin_finds_the_compiled_first_hits_bit_for_bit(
    seed: int, compiled: ModuleType
) -> None:
    caster = _scene_of_spheres(seed)
    origins, directions = _rays(seed, 2001)  # not a whole number of packets
    results = []
    for kernels in (compiled, numpy_kernels):
        index, distance = np.zeros(len(origins), dtype=np.intp), np.zeros(len(origins))
        kernels.first_hits(caster._kernel, origins, directions, index, distance)
        results.append((index, distance))
    (index, distance), (twin_index, twin_distance) = results
    assert (index >= 0).sum() > 50  # the rays hit something
    assert index.tolist() == twin_index.tolist()
    assert np.array_equal(distance, twin_distance)


@needs_compiled
@pytest.mark.parametrize("from_starts", [False, True])
def test_the_numpy_twin_keeps_the_nearest_hits_the_compiled_kernel_keeps(
    from_starts: bool, compiled: ModuleType
) -> None:
    caster = _scene_of_spheres(5)
    origins, directions = _rays(5, 3000)
    rng = np.random.default_rng(5)
    rows = rng.choice(len(origins), 2000, replace=False).astype(np.intp)
    starts = rng.uniform(0.0, 1.0, len(rows)) if from_starts else None
    targets = rng.integers(-1, 12, len(rows)).astype(np.intp)
    results = []
    for kernels in (compiled, numpy_kernels):
        best = np.full(len(origins), np.inf)
        best[::7] = 1.0  # a nearer hit known already
        is_target = np.zeros(len(origins), dtype=bool)
        kernels.nearest_hits(
            caster._kernel, origins, directions, rows, starts, targets, best, is_target
        )
        results.append((best, is_target))
    assert np.array_equal(results[0][0], results[1][0])
    assert results[0][1].tolist() == results[1][1].tolist()


@needs_compiled
def test_the_numpy_twin_keeps_the_points_in_view_the_compiled_kernel_keeps(
    compiled: ModuleType,
) -> None:
    rng = np.random.default_rng(9)
    eyes = rng.normal(size=(3, 3))
    rotations = np.concatenate([np.linalg.qr(rng.normal(size=(3, 3)))[0] for _ in range(3)])
    sizes = np.array([100, 0, 200], dtype=np.intp)
    points = rng.normal(size=(300, 3)) * 3.0
    tan2, ranges = np.array([0.5, 1.0, 2.0]), np.array([3.0, 4.0, 5.0])
    results = []
    for kernels in (compiled, numpy_kernels):
        vectors, lengths, kept = np.zeros((300, 3)), np.zeros(300), np.zeros(300, dtype=np.intp)
        count = kernels.in_view(
            eyes, rotations, tan2, ranges, 0.7, sizes, points, vectors, lengths, kept
        )
        results.append((count, vectors[:count], lengths[:count], kept[:count]))
    (count, *arrays), (twin_count, *twin_arrays) = results
    assert 0 < count == twin_count
    assert all(np.array_equal(a, b) for a, b in zip(arrays, twin_arrays, strict=True))
