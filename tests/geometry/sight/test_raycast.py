"""The ray-caster contract, for every implementation: nearest mesh hit by each ray, or none."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import pytest
import trimesh
from numpy.typing import ArrayLike

from geometry.sight.embree import BuildQuality
from geometry.sight.raycast import (
    EmbreeRayCaster,
    NumpyRayCaster,
    RayCaster,
    first_hits_skipping,
)

Mesh = tuple[np.ndarray, np.ndarray]


def box(centre: tuple[float, float, float], size: tuple[float, float, float] = (1, 1, 1)) -> Mesh:
    mesh = trimesh.creation.box(extents=size)
    return np.asarray(mesh.vertices) + np.asarray(centre), np.asarray(mesh.faces)


def sphere(centre: tuple[float, float, float], radius: float) -> Mesh:
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    return np.asarray(mesh.vertices) + np.asarray(centre), np.asarray(mesh.faces)


class DynamicEmbree(EmbreeRayCaster):
    """Embree, every scene built as one rebuilt each frame (its cheapest BVH)."""

    def build(
        self, meshes: Mapping[str, tuple[ArrayLike, ArrayLike]], *, dynamic: bool = True
    ) -> None:
        super().build(meshes, dynamic=dynamic)


class DynamicNumpy(NumpyRayCaster):
    """The plain caster, told its scenes are dynamic (which it ignores)."""

    def build(
        self, meshes: Mapping[str, tuple[ArrayLike, ArrayLike]], *, dynamic: bool = True
    ) -> None:
        super().build(meshes, dynamic=dynamic)


@pytest.fixture(
    params=[EmbreeRayCaster, NumpyRayCaster, DynamicEmbree, DynamicNumpy],
    ids=["embree", "numpy", "embree-dynamic", "numpy-dynamic"],
)
def caster(request: pytest.FixtureRequest) -> RayCaster:
    factory: Callable[[], RayCaster] = request.param
    return factory()


def test_each_implementation_is_a_ray_caster(caster: RayCaster) -> None:
    assert isinstance(caster, RayCaster)


def test_a_ray_toward_a_box_hits_it_at_its_near_face(caster: RayCaster) -> None:
    caster.build({"BOX": box((5, 0, 0))})
    ids, distances = caster.first_hits([[0, 0, 0]], [[1, 0, 0]])
    assert ids == ["BOX"]
    assert distances[0] == pytest.approx(4.5, abs=1e-4)


def test_a_ray_passing_beside_a_box_misses(caster: RayCaster) -> None:
    caster.build({"BOX": box((5, 0, 0))})
    ids, distances = caster.first_hits([[0, 2, 0], [0, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    assert ids == [None, None]
    assert np.all(np.isinf(distances))


def test_of_two_meshes_along_a_ray_the_nearer_is_hit(caster: RayCaster) -> None:
    caster.build({"FAR": box((8, 0, 0)), "NEAR": box((3, 0, 0))})
    ids, distances = caster.first_hits([[0, 0, 0], [10, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    assert ids == ["NEAR", "FAR"]
    assert distances == pytest.approx([2.5, 1.5], abs=1e-4)


def test_a_ray_from_inside_a_mesh_hits_it_where_it_leaves(caster: RayCaster) -> None:
    caster.build({"ROOM": box((0, 0, 0), (4, 4, 4)), "BALL": sphere((10, 0, 0), 1)})
    ids, distances = caster.first_hits([[0, 0, 0], [0, 0, 0]], [[1, 0, 0], [0, 0, 1]])
    assert ids == ["ROOM", "ROOM"]
    assert distances == pytest.approx([2.0, 2.0], abs=1e-4)


def test_directions_need_not_be_unit_and_a_zero_direction_hits_nothing(caster: RayCaster) -> None:
    caster.build({"BOX": box((5, 0, 0))})
    ids, distances = caster.first_hits([[0, 0, 0], [0, 0, 0]], [[10, 0, 0], [0, 0, 0]])
    assert ids == ["BOX", None]
    assert distances[0] == pytest.approx(4.5, abs=1e-4)
    assert np.isinf(distances[1])


def test_many_rays_at_once_answer_as_one_at_a_time(caster: RayCaster) -> None:
    rng = np.random.default_rng(7)
    meshes = {f"B{k}": box(tuple(rng.uniform(-4, 4, 3)), (0.6, 0.6, 0.6)) for k in range(30)}
    meshes["BALL"] = sphere((0, 0, 0), 0.8)
    caster.build(meshes)
    origins = np.tile([[0.0, 0.0, 6.0]], (500, 1))
    directions = rng.normal(size=(500, 3)) - [0, 0, 2.0]
    ids, distances = caster.first_hits(origins, directions)
    assert len(ids) == 500 and distances.shape == (500,)
    assert sum(i is not None for i in ids) > 50
    for k in range(0, 500, 25):
        one_id, one_distance = caster.first_hits(origins[k : k + 1], directions[k : k + 1])
        assert one_id == [ids[k]]
        assert one_distance[0] == pytest.approx(distances[k], abs=1e-6)


def test_an_empty_scene_is_missed_by_every_ray(caster: RayCaster) -> None:
    caster.build({})
    ids, distances = caster.first_hits([[0, 0, 0], [1, 1, 1]], [[1, 0, 0], [0, 1, 0]])
    assert caster.names == ()
    assert ids == [None, None]
    assert np.all(np.isinf(distances))
    no_ids, no_distances = caster.first_hits(np.zeros((0, 3)), np.zeros((0, 3)))
    assert no_ids == [] and no_distances.shape == (0,)


def test_ids_follow_the_scene_after_a_rebuild(caster: RayCaster) -> None:
    caster.build({"A": box((5, 0, 0)), "B": box((0, 5, 0))})
    caster.build({"C": box((0, 5, 0)), "B": box((5, 0, 0))})
    ids, _ = caster.first_hits([[0, 0, 0], [0, 0, 0]], [[1, 0, 0], [0, 1, 0]])
    assert ids == ["B", "C"]
    assert caster.names == ("C", "B")
    index, _ = caster.first_hit_indices([[0, 0, 0]], [[0, 1, 0]])
    assert caster.names[index[0]] == "C"


def test_mismatched_origins_and_directions_are_refused(caster: RayCaster) -> None:
    caster.build({"BOX": box((5, 0, 0))})
    with pytest.raises(ValueError, match=r"\(k, 3\)"):
        caster.first_hits([[0, 0, 0]], [[1, 0, 0], [0, 1, 0]])


def test_skipping_the_nearer_mesh_finds_the_one_behind_it(caster: RayCaster) -> None:
    caster.build({"FAR": box((8, 0, 0)), "NEAR": box((3, 0, 0))})
    near = caster.names.index("NEAR")
    index, distance = first_hits_skipping(caster, [[0, 0, 0]], [[1, 0, 0]], [near])
    assert caster.names[index[0]] == "FAR"
    assert distance[0] == pytest.approx(7.5, abs=1e-4)


def test_skipping_the_mesh_a_ray_starts_in_lets_it_out(caster: RayCaster) -> None:
    caster.build({"BODY": box((0, 0, 0), (0.4, 0.5, 1.8)), "WALL": box((3, 0, 0))})
    body = caster.names.index("BODY")
    index, distance = first_hits_skipping(caster, [[0.1, 0, 0.3]], [[1, 0, 0]], [body])
    assert caster.names[index[0]] == "WALL"
    assert distance[0] == pytest.approx(2.4, abs=1e-4)
    missed, _ = first_hits_skipping(caster, [[0.1, 0, 0.3]], [[-1, 0, 0]], [body])
    assert missed[0] == -1


@pytest.mark.parametrize("dynamic", [False, True], ids=["static", "dynamic"])
def test_embree_agrees_with_the_plain_numpy_caster(dynamic: bool) -> None:
    rng = np.random.default_rng(3)
    meshes = {
        f"B{k}": box(tuple(rng.uniform(-3, 3, 3)), tuple(rng.uniform(0.2, 1, 3))) for k in range(20)
    }
    meshes.update({f"S{k}": sphere(tuple(rng.uniform(-3, 3, 3)), 0.5) for k in range(3)})
    embree, plain = EmbreeRayCaster(), NumpyRayCaster()
    embree.build(meshes, dynamic=dynamic)
    plain.build(meshes)
    origins = rng.uniform(-5, 5, size=(400, 3))
    directions = rng.normal(size=(400, 3))
    fast_ids, fast_distances = embree.first_hits(origins, directions)
    ref_ids, ref_distances = plain.first_hits(origins, directions)
    agree = np.array([a == b for a, b in zip(fast_ids, ref_ids, strict=True)])
    assert agree.mean() > 0.99  # a ray grazing an edge may go either way in single precision
    hit = agree & np.isfinite(ref_distances)
    assert fast_distances[hit] == pytest.approx(ref_distances[hit], abs=1e-4)


def test_a_rebuild_with_the_same_meshes_moved_answers_as_a_fresh_caster() -> None:
    mesh = trimesh.creation.box(extents=(0.5, 0.5, 0.5))
    faces = np.asarray(mesh.faces)
    faces.flags.writeable = False  # the meshes' own arrays are read-only: their tables reused
    origins = np.zeros((3, 3))
    directions = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    reused = EmbreeRayCaster()
    for step in range(3):
        meshes = {
            name: (np.asarray(mesh.vertices) + centre, faces)
            for name, centre in {"A": (3.0 + step, 0, 0), "B": (0, 2.0 + step, 0)}.items()
        }
        reused.build(meshes)
        fresh = NumpyRayCaster()
        fresh.build(meshes)
        ids, distances = reused.first_hits(origins, directions)
        expected_ids, expected = fresh.first_hits(origins, directions)
        assert ids == expected_ids == ["A", "B", None]
        assert distances[:2] == pytest.approx(expected[:2], abs=1e-6)


def test_a_face_naming_a_missing_vertex_is_refused_naming_the_mesh(caster: RayCaster) -> None:
    vertices, faces = box((0, 0, 0))
    bad = faces.copy()
    bad[0, 0] = len(vertices)
    with pytest.raises(ValueError, match="'BROKEN'"):
        caster.build({"GOOD": (vertices, faces), "BROKEN": (vertices, bad)})


def test_embree_builds_a_dynamic_scene_at_its_cheapest_quality() -> None:
    built: list[BuildQuality] = []

    class Recording(EmbreeRayCaster):
        def _commit(self, dynamic: bool) -> None:
            super()._commit(dynamic)
            built.append(self.DYNAMIC_QUALITY if dynamic else self.STATIC_QUALITY)

    caster = Recording()
    caster.build({"BOX": box((5, 0, 0))}, dynamic=True)
    caster.build({"BOX": box((5, 0, 0))})
    assert built == [BuildQuality.LOW, EmbreeRayCaster.STATIC_QUALITY]
    assert EmbreeRayCaster.STATIC_QUALITY > BuildQuality.LOW
    assert caster.first_hits([[0, 0, 0]], [[1, 0, 0]])[0] == ["BOX"]


def _joined(
    meshes: Mapping[str, Mesh],
) -> tuple[tuple[str, ...], np.ndarray, tuple[np.ndarray, ...], list[int]]:
    """The meshes end to end, for :meth:`RayCaster.build_joined` (read-only faces, as a layer's)."""
    faces = []
    for _, mesh_faces in meshes.values():
        read_only = np.array(mesh_faces, dtype=np.int64)
        read_only.flags.writeable = False
        faces.append(read_only)
    starts = np.cumsum([0, *(len(v) for v, _ in meshes.values())]).tolist()
    return tuple(meshes), np.concatenate([v for v, _ in meshes.values()]), tuple(faces), starts


def test_meshes_built_end_to_end_answer_as_built_one_by_one(caster: RayCaster) -> None:
    meshes = {"NEAR": box((3, 0, 0)), "BALL": sphere((6, 0, 0), 1.0), "SIDE": box((0, 4, 0))}
    rng = np.random.default_rng(5)
    origins, directions = rng.uniform(-1, 1, (200, 3)), rng.normal(size=(200, 3))
    caster.build(meshes)
    one_by_one = caster.first_hit_indices(origins, directions)
    names, vertices, faces, starts = _joined(meshes)
    for _ in range(2):  # the second build reuses the first's face table
        caster.build_joined(names, vertices, faces, starts)
        joined = caster.first_hit_indices(origins, directions)
        assert caster.names == names
        assert joined[0].tolist() == one_by_one[0].tolist()
        assert np.array_equal(joined[1], one_by_one[1])


@pytest.mark.parametrize(
    "starts", [[0, 8], [0, 8, 16], [1, 8, 16, 24], [0, 16, 8, 24], [0, 8, 16, 25]]
)
def test_meshes_end_to_end_with_starts_that_do_not_bound_them_are_refused(
    caster: RayCaster, starts: list[int]
) -> None:
    names, vertices, faces, _ = _joined(
        {"A": box((3, 0, 0)), "B": box((6, 0, 0)), "C": box((9, 0, 0))}
    )
    with pytest.raises(ValueError, match="3 meshes need one face array each and 4"):
        caster.build_joined(names, vertices, faces, starts)


def test_a_face_of_a_joined_mesh_naming_a_vertex_past_its_block_is_refused(
    caster: RayCaster,
) -> None:
    names, vertices, faces, starts = _joined({"A": box((3, 0, 0)), "B": box((6, 0, 0))})
    bad = faces[0].copy()
    bad[0, 0] = 8  # the first vertex of B: not A's
    bad.flags.writeable = False
    with pytest.raises(ValueError, match="mesh 'A'"):
        caster.build_joined(names, vertices, (bad, faces[1]), starts)


def test_nearest_hits_keep_each_rows_nearer_hit_as_first_hit_indices_find_it(
    caster: RayCaster,
) -> None:
    meshes = {"NEAR": box((3, 0, 0)), "BALL": sphere((6, 0, 0), 1.0), "SIDE": box((0, 4, 0))}
    caster.build(meshes)
    rng = np.random.default_rng(8)
    origins = rng.uniform(-1, 1, (300, 3))
    directions = rng.normal(size=(300, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    rows = np.sort(rng.choice(300, 200, replace=False))
    starts = rng.uniform(0.0, 2.0, 200)
    targets = rng.integers(-1, 3, 200)
    best = rng.uniform(1.0, 8.0, 300)
    is_target = rng.uniform(size=300) < 0.5
    index, distance = caster.first_hit_indices(
        origins[rows] + directions[rows] * starts[:, None], directions[rows]
    )
    expected_best, expected_is_target = best.copy(), is_target.copy()
    nearer = distance + starts < best[rows]
    expected_best[rows[nearer]] = (distance + starts)[nearer]
    expected_is_target[rows[nearer]] = (index == targets)[nearer]
    caster.nearest_hits(origins, directions, rows, starts, targets, best, is_target)
    assert np.array_equal(best, expected_best)
    assert np.array_equal(is_target, expected_is_target)
    assert nearer.any() and not nearer.all()
