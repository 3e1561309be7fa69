"""Ray-casting layers: meshes placed where their items say, named, with their world boxes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.scene.meshes import MeshData, mesh_data
from geometry.sight.layers import LayerBuilder, LayerCache, LayerKey
from geometry.sight.raycast import EmbreeRayCaster, NumpyRayCaster
from geometry.types import BoxShape, Pose

SHAPES = {"LONG": BoxShape((1.0, 0.2, 0.2)), "CUBE": BoxShape((0.2, 0.2, 0.2))}


def shape(item: str) -> MeshData:
    return mesh_data(SHAPES[item], owner=item)


def half_size(item: str) -> np.ndarray:
    return shape(item).extents / 2.0


def turned(degrees: float) -> tuple[float, float, float, float]:
    half = math.radians(degrees) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


@pytest.mark.parametrize("caster", [EmbreeRayCaster, NumpyRayCaster], ids=["embree", "numpy"])
def test_each_mesh_is_where_its_pose_puts_it(caster: type[EmbreeRayCaster]) -> None:
    builder = LayerBuilder(caster, shape, half_size)
    items: LayerKey = (("CUBE", Pose((3.0, 0.0, 0.0))), ("LONG", Pose((0.0, 3.0, 0.0), turned(90))))
    layer = builder.build(items)
    ids, distances = layer.caster.first_hits([[0, 0, 0], [0, 0, 0]], [[1, 0, 0], [0, 1, 0]])
    assert ids == ["CUBE", "LONG"]
    # the long box is turned a quarter: its 1 m runs along y, its near face at y = 2.5
    assert distances == pytest.approx([2.9, 2.5], abs=1e-6)
    assert layer.index == {"CUBE": 0, "LONG": 1}


def test_each_mesh_gets_its_turned_world_box() -> None:
    builder = LayerBuilder(NumpyRayCaster, shape, half_size)
    layer = builder.build((("LONG", Pose((1.0, 2.0, 3.0), turned(90))),))
    assert layer.boxes is not None
    lo, hi = layer.boxes[0]
    assert lo == pytest.approx([0.9, 1.5, 2.9])
    assert hi == pytest.approx([1.1, 2.5, 3.1])


def test_moving_the_same_meshes_builds_a_layer_of_the_new_places() -> None:
    builder = LayerBuilder(NumpyRayCaster, shape, half_size)
    for x in (2.0, 4.0):
        layer = builder.build((("CUBE", Pose((x, 0.0, 0.0))), ("LONG", Pose((0.0, 5.0, 0.0)))))
        _, distances = layer.caster.first_hits([[0, 0, 0]], [[1, 0, 0]])
        assert distances[0] == pytest.approx(x - 0.1, abs=1e-9)


def test_the_cache_forgets_the_least_recently_used_layer_first() -> None:
    builder = LayerBuilder(NumpyRayCaster, shape, half_size)
    cache = LayerCache(2)
    keys: list[LayerKey] = [(("CUBE", Pose((x, 0.0, 0.0))),) for x in (1.0, 2.0, 3.0)]
    for key in keys[:2]:
        cache.put(key, builder.build(key))
    assert cache.get(keys[0]) is not None  # now the most recently used
    cache.put(keys[2], builder.build(keys[2]))
    assert cache.get(keys[1]) is None
    assert cache.get(keys[0]) is not None
    assert cache.get(keys[2]) is not None
