"""What a frame's rays remember per layer: the observers' body exits, the targets' indices."""

from __future__ import annotations

import numpy as np

from geometry.scene.meshes import rotation_matrix
from geometry.sight.casting import BodyExits
from geometry.sight.layers import Layer
from geometry.sight.raycast import NumpyRayCaster
from geometry.sight.rays import aabb
from geometry.types import AgentState, Pose

HALF = np.array([0.3, 0.2, 0.9])


def _layer(boxes: np.ndarray, names: list[str]) -> Layer:
    return Layer(NumpyRayCaster(), {name: k for k, name in enumerate(names)}, False, boxes)


def _one_at_a_time(body: Pose, eye: Pose, layer: Layer, own: int) -> bool:
    """Whether the eye is inside the body's box and nothing else in the layer overlaps that box,
    one observer at a time."""
    box = (rotation_matrix(body), np.asarray(body.position), HALF)
    rotation, centre, half = box
    local_eye = (np.asarray(eye.position) - centre) @ rotation
    lo, hi = aabb(box)
    assert layer.boxes is not None
    low, high = layer.boxes[:, 0], layer.boxes[:, 1]
    overlap = np.all((low <= hi) & (high >= lo), axis=1)
    overlap[own] = False
    return bool(np.all(np.abs(local_eye) < half) and not overlap.any())


def test_an_observer_leaves_its_body_when_its_eye_is_inside_and_nothing_else_overlaps() -> None:
    rng = np.random.default_rng(3)
    outcomes: set[bool] = set()
    for _ in range(20):
        agents = [f"A{k}" for k in range(6)]
        bodies = {
            agent: Pose(tuple(rng.uniform(-3, 3, 3)), tuple(rng.normal(size=4))) for agent in agents
        }
        eyes = {
            agent: Pose(tuple(np.asarray(body.position) + rng.uniform(-0.4, 0.4, 3)))
            for agent, body in bodies.items()
        }
        others = rng.uniform(-3, 3, (8, 3))
        boxes = np.concatenate(
            [
                np.stack(aabb((rotation_matrix(b), np.asarray(b.position), HALF)))[None]
                for b in bodies.values()
            ]
            + [np.stack([others - 0.1, others + 0.1], axis=1)]
        )
        layer = _layer(boxes, [*agents, *(f"O{k}" for k in range(8))])
        exits = BodyExits(lambda _: HALF, bodies)
        for k, agent in enumerate(agents):
            state = AgentState(bodies[agent], eyes[agent])
            box = exits.box(agent, state, layer)
            expected = _one_at_a_time(bodies[agent], eyes[agent], layer, k)
            assert (box is not None) == expected
            outcomes.add(expected)
            assert exits.box(agent, state, layer) is box
        assert exits.box("nobody", AgentState(Pose((0.0, 0.0, 0.0)), eyes["A0"]), layer) is None
    assert outcomes == {True, False}


def test_targets_indices_in_a_layer_are_remembered_for_the_frame_by_the_ids() -> None:
    layer = _layer(np.zeros((2, 2, 3)), ["B", "A"])
    exits = BodyExits(lambda _: HALF, {})
    ids = ("A", "C", "B")
    indices = exits.target_indices(layer, ids)
    assert indices.tolist() == [1, -2, 0]
    assert exits.target_indices(layer, ids) is indices
    assert exits.target_indices(layer, tuple(list(ids))) is indices  # equal ids: the same
    assert exits.target_indices(layer, ("A", "B")).tolist() == [1, 0]
    # another layer, even with the same mapping, has its own
    assert exits.target_indices(_layer(np.zeros((1, 2, 3)), ["A"]), ids).tolist() == [0, -2, -2]
    assert exits.target_indices(_layer(np.zeros((2, 2, 3)), ["B", "A"]), ids) is not indices
