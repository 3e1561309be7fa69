"""Which sample points lie in an agent's field of view and range (the rays to cast)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry.scene.meshes import mesh_data, rotation_matrix, sample_points_many
from geometry.sight.queries import SightQuery, in_view, sample_points
from geometry.types import AgentState, BoxShape, Pose

EYE = (0.0, 0.0, 1.5)


def _looking(yaw_deg: float, pitch_deg: float) -> AgentState:
    yaw, pitch = math.radians(yaw_deg) / 2, math.radians(pitch_deg) / 2
    # yaw about z, then pitch about the new y (x, y, z, w)
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    gaze = (-sy * sp, cy * sp, sy * cp, cy * cp)
    return AgentState(Pose((0.0, 0.0, 0.9)), Pose(EYE, gaze))


def _angles(local: np.ndarray) -> tuple[float, float, float]:
    """A point's horizontal and vertical angles from the gaze (degrees) and distance."""
    x, y, z = local
    length = math.sqrt(x * x + y * y + z * z)
    horizontal = math.degrees(math.atan2(abs(y), x))
    vertical = math.degrees(math.atan2(abs(z), math.hypot(x, y)))
    return horizontal, vertical, length


def _by_angles(local: np.ndarray, half_fov: float, half_vertical: float, reach: float) -> bool:
    """The field of view by its definition: the angles from the gaze, in the head's frame."""
    horizontal, vertical, length = _angles(local)
    return horizontal <= half_fov and vertical <= half_vertical and 0 < length <= reach


def _on_an_edge(local: np.ndarray, half_fov: float, half_vertical: float, reach: float) -> bool:
    """Whether a point lies on the field's edge (within 1e-9 degrees, or metres of the range),
    where rounding decides either way (a box centred on the eye has its corners at 45 degrees)."""
    horizontal, vertical, length = _angles(local)
    return (
        abs(horizontal - half_fov) <= 1e-9
        or abs(vertical - half_vertical) <= 1e-9
        or abs(length - reach) <= 1e-9
    )


coordinate = st.floats(-6.0, 6.0, allow_nan=False)
#: how far past a field's edge, degrees (not on it: there, rounding decides either way)
_off_the_edge = st.floats(-3.0, 3.0).filter(lambda d: abs(d) > 1e-6)
#: how far from the eye, metres (not at the range of 5 m: the same)
_off_the_range = st.floats(0.5, 6.0).filter(lambda d: abs(d - 5.0) > 1e-6)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=1, max_size=20),
    st.floats(0.0, 360.0),
    st.floats(-80.0, 80.0),
    st.sampled_from([60.0, 90.0, 120.0, 179.0, 180.0, 270.0]),
    st.sampled_from([60.0, 120.0, 180.0, 200.0]),
)
def test_a_point_is_in_view_when_its_angles_from_the_gaze_are_within_the_field(
    centres: list[tuple[float, float, float]],
    yaw: float,
    pitch: float,
    fov: float,
    vertical_fov: float,
) -> None:
    state = _looking(yaw, pitch)
    mesh = mesh_data(BoxShape((0.2, 0.2, 0.2)))
    ids = tuple(f"B{k}" for k in range(len(centres)))
    poses = [Pose(c) for c in centres]
    query = SightQuery("P", state, ids, [mesh] * len(ids), poses, frozenset())
    points = np.array([p for c in centres for p in mesh.samples + np.asarray(c)])
    _, _, kept = in_view([query], [points], lambda _: fov, lambda _: 5.0, vertical_fov)
    rotation = rotation_matrix(state.head)  # its columns: the head's axes in the world
    local = [(point - np.asarray(EYE)) @ rotation for point in points]
    edges = {k for k, p in enumerate(local) if _on_an_edge(p, fov / 2, vertical_fov / 2, 5.0)}
    expected = [
        k
        for k, p in enumerate(local)
        if k not in edges and _by_angles(p, fov / 2, vertical_fov / 2, 5.0)
    ]
    assert [k for k in kept.tolist() if k not in edges] == expected


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(_off_the_edge, _off_the_edge, _off_the_range, st.booleans()),
        min_size=1,
        max_size=20,
    ),
    st.floats(0.0, 360.0),
    st.sampled_from([60.0, 90.0, 120.0, 179.0, 200.0]),
    st.sampled_from([60.0, 120.0, 170.0]),
)
def test_points_near_the_edges_of_the_field_are_told_apart_as_their_angles_are(
    offsets: list[tuple[float, float, float, bool]],
    yaw: float,
    fov: float,
    vertical_fov: float,
) -> None:
    state = _looking(yaw, 0.0)
    rotation = rotation_matrix(state.head)
    local = []
    for horizontal, vertical, distance, on_the_side in offsets:
        # just inside or outside the horizontal edge, or the vertical one
        h = math.radians(fov / 2 + horizontal if on_the_side else 20.0)
        v = math.radians(20.0 if on_the_side else vertical_fov / 2 + vertical)
        local.append(
            distance * np.array([math.cos(v) * math.cos(h), math.cos(v) * math.sin(h), math.sin(v)])
        )
    points = np.asarray(EYE) + np.array(local) @ rotation.T
    mesh = mesh_data(BoxShape((0.01, 0.01, 0.01)))
    query = SightQuery("P", state, ("B",), [mesh], [Pose(EYE)], frozenset())
    _, _, kept = in_view([query], [points], lambda _: fov, lambda _: 5.0, vertical_fov)
    expected = [
        k
        for k, point in enumerate(points)
        if _by_angles((point - np.asarray(EYE)) @ rotation, fov / 2, vertical_fov / 2, 5.0)
    ]
    assert kept.tolist() == expected


def test_each_query_has_its_targets_sample_points_in_order() -> None:
    box, small = mesh_data(BoxShape((0.2, 0.4, 0.6))), mesh_data(BoxShape((0.1, 0.1, 0.1)))
    here, there = Pose((1.0, 0.0, 0.5)), Pose((0.0, 2.0, 0.5), (0.0, 0.0, 0.6, 0.8))
    state = _looking(0.0, 0.0)
    ids, meshes, poses = ("A", "B"), [box, small], [here, there]
    same = [SightQuery(agent, state, ids, meshes, poses, frozenset()) for agent in "XY"]
    elsewhere = Pose((3.0, 0.0, 0.0))
    other = SightQuery("Z", state, ("B", "C"), [small, box], [there, elsewhere], frozenset())
    for queries in (same, [*same, other]):
        points = sample_points(queries, 5)
        for query, mine in zip(queries, points, strict=True):
            expected = [
                sample_points_many([mesh], [pose], 5)[0]
                for mesh, pose in zip(query.meshes, query.poses, strict=True)
            ]
            assert mine.tobytes() == np.concatenate(expected).tobytes()
    assert sample_points([], 5) == []
    assert sample_points([SightQuery("X", state, (), [], [], frozenset())], 5)[0].shape == (0, 3)


def test_a_box_centred_on_the_eye_has_its_corners_on_the_edges_and_the_rest_decided() -> None:
    """Hypothesis's case: a box around the eye, looking straight ahead with a 90 degree field:
    the corners lie at 45 degrees, on the edge; the points straight ahead are in view, the
    centre (at the eye) and the points behind are not."""
    state = _looking(0.0, 0.0)
    mesh = mesh_data(BoxShape((0.2, 0.2, 0.2)))
    query = SightQuery("P", state, ("B",), [mesh], [Pose(EYE)], frozenset())
    points = mesh.samples + np.asarray(EYE)
    _, _, kept = in_view([query], [points], lambda _: 90.0, lambda _: 5.0, 120.0)
    local = [point - np.asarray(EYE) for point in points]
    decided = [k for k, p in enumerate(local) if not _on_an_edge(p, 45.0, 60.0, 5.0)]
    assert 0 in decided and 0 not in kept  # the centre: at the eye
    expected = [k for k in decided if _by_angles(local[k], 45.0, 60.0, 5.0)]
    assert [k for k in kept.tolist() if k in decided] == expected
