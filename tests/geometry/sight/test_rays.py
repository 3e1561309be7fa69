"""The helpers of a batch of sight rays: how many must reach a target for a share, the order
rays are cast in, where a ray leaves a box it starts in."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from geometry.sight.rays import local_box_exit, ranks_by_length, rays_to_reach


def test_the_rays_to_reach_a_share_are_the_fewest_whose_share_makes_it() -> None:
    assert rays_to_reach(0.2, 9) == 2  # 2 / 9 = 0.22
    assert rays_to_reach(1.0, 9) == 9
    assert rays_to_reach(0.0, 9) == 0
    assert rays_to_reach(2 / 9, 9) == 2  # compared as the share is
    assert rays_to_reach(1.5, 9) == 10  # never


def test_rays_are_ranked_by_length_within_each_target() -> None:
    targets = np.array([0, 0, 0, 3, 3, 7], dtype=np.intp)
    lengths = np.array([2.0, 1.0, 3.0, 0.5, 0.25, 9.0])
    assert ranks_by_length(targets, lengths).tolist() == [1, 0, 2, 1, 0, 0]
    assert ranks_by_length(np.zeros(0, dtype=np.intp), np.zeros(0)).tolist() == []


def _ranks_reference(groups: NDArray[np.intp], lengths: NDArray[np.float64]) -> list[int]:
    """Each ray's rank by its length and then its place, among its group's: by the definition."""
    ranks = [0] * len(groups)
    for k, (group, length) in enumerate(zip(groups.tolist(), lengths.tolist(), strict=True)):
        ranks[k] = sum(
            1
            for j, (other, other_length) in enumerate(
                zip(groups.tolist(), lengths.tolist(), strict=True)
            )
            if other == group and (other_length < length or (other_length == length and j < k))
        )
    return ranks


@settings(max_examples=80, deadline=None)
@given(
    st.lists(
        st.lists(st.sampled_from([0.5, 1.0, 1.5, 2.0]), min_size=1, max_size=9),
        min_size=1,
        max_size=30,
    )
)
def test_ranks_by_length_are_those_of_the_definition_ties_in_order(
    targets: list[list[float]],
) -> None:
    # a few distinct lengths: ties are frequent
    groups = np.repeat(np.arange(len(targets), dtype=np.intp), [len(t) for t in targets])
    lengths = np.array([length for target in targets for length in target])
    assert ranks_by_length(groups, lengths).tolist() == _ranks_reference(groups, lengths)


def test_a_ray_from_a_box_centre_leaves_it_at_its_nearest_face_along_the_way() -> None:
    origins = np.zeros((2, 3))
    directions = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    exits = local_box_exit(origins, directions, np.array([0.3, 0.2, 0.9]))
    assert exits.tolist() == [0.3, 0.9]


def _exits_reference(
    origins: NDArray[np.float64], directions: NDArray[np.float64], half: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Where rays leave a box, in numpy: per axis the larger distance to its two faces (NaN,
    0 / 0 on a face: never), the least of the three."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (half - origins) / directions
        b = (-half - origins) / directions
    far = np.where(np.isnan(a), np.inf, np.maximum(a, b))
    least: NDArray[np.float64] = np.minimum(np.minimum(far[:, 0], far[:, 1]), far[:, 2])
    return least


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_box_exits_are_those_of_the_arithmetic_in_numpy_zeros_and_faces_too(
    seed: int, count: int
) -> None:
    rng = np.random.default_rng(seed)
    half = rng.uniform(0.05, 1.0, 3)
    origins = rng.uniform(-1.0, 1.0, (count, 3)) * half
    directions = rng.normal(size=(count, 3))
    directions[rng.uniform(size=(count, 3)) < 0.15] = 0.0  # along a face's plane
    on_face = rng.uniform(size=(count, 3)) < 0.1
    origins[on_face] = np.broadcast_to(half, (count, 3))[on_face]  # on a face: 0 / 0 there
    expected = _exits_reference(origins, directions, half)
    exits = local_box_exit(origins, directions, half)
    assert np.array_equal(exits, expected, equal_nan=True)
