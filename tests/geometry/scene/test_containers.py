"""Containers open and closed: frames that open or close them (refusals name the field), the
meshes sight sees them as, and what an agent sees in them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from geometry.exceptions import InvalidFrame
from geometry.scene.containers import open_ids, sight_mesh, state_of, states
from geometry.scene.frames import apply_frame, validate_frame
from geometry.scene.meshes import mesh_data
from geometry.settings import GeometrySettings
from geometry.sight.raycast import EmbreeRayCaster, NumpyRayCaster, RayCaster
from geometry.sight.visibility import Visibility
from geometry.transforms import look_at
from geometry.types import (
    AgentSpec,
    AgentState,
    BoxShape,
    ContainerState,
    Entity,
    Frame,
    MeshShape,
    Pose,
    Scene,
)

OPEN, CLOSED = ContainerState.OPEN, ContainerState.CLOSED
SETTINGS = GeometrySettings()
BIN_SHAPE = BoxShape((0.4, 0.4, 0.4))

SCENE = Scene(
    entities={
        "BIN": Entity("BIN", "Trashbin", BIN_SHAPE, movable=False, container=OPEN),
        "CHEST": Entity("CHEST", "Container", BIN_SHAPE, movable=False, container=CLOSED),
        "W_BOX": Entity("W_BOX", "Box", BoxShape((0.12, 0.12, 0.12)), movable=True),
    },
    agents={"ROBOT": AgentSpec("ROBOT", "Robot"), "PATRICK": AgentSpec("PATRICK", "Human")},
    robot="ROBOT",
)
#: the bin on the floor at x = 1, the box on its bottom
PLACEMENTS = {
    "BIN": Pose((1.0, 0.0, 0.2)),
    "CHEST": Pose((1.0, 1.5, 0.2)),
    "W_BOX": Pose((1.0, 0.0, 0.06)),
}


def person(x: float, eye_height: float = 1.6) -> AgentState:
    """Someone standing at (x, 0), looking at the box on the bin's bottom."""
    target = (1.0, 0.0, 0.06)
    eye = (x, 0.0, eye_height)
    return AgentState(Pose((x, 0.0, 0.875)), Pose(eye, look_at(eye, target)))


# -- the state in a frame ----------------------------------------------------------------------


def refused(frame: Frame) -> InvalidFrame:
    with pytest.raises(InvalidFrame) as caught:
        validate_frame(frame, SCENE, None, SETTINGS)
    error = caught.value
    assert error.detail["field"] in error.message
    return error


def test_opening_what_is_no_container_is_refused_naming_the_field() -> None:
    error = refused(Frame(time=0.0, containers={"W_BOX": OPEN}))
    assert error.detail == {"entity": "W_BOX", "field": "containers['W_BOX']", "time": 0.0}
    assert "is not a container" in error.message
    error = refused(Frame(time=0.0, containers={"PATRICK": OPEN}))
    assert "is not a container" in error.message
    error = refused(Frame(time=0.0, containers={"G_BIN": OPEN}))
    assert error.detail["field"] == "containers['G_BIN']"
    assert "unknown entity" in error.message


def test_a_state_that_is_neither_open_nor_closed_is_refused() -> None:
    error = refused(Frame(time=0.0, containers={"BIN": "ajar"}))  # type: ignore[dict-item]
    assert error.detail["field"] == "containers['BIN']"
    assert "expected open or closed, got 'ajar'" in error.message


def test_a_frame_folds_the_states_it_reports_into_a_new_world() -> None:
    first = apply_frame(None, Frame(time=0.0, objects=PLACEMENTS), SCENE, SETTINGS)
    assert first.containers == {}
    assert states(first, SCENE) == {"BIN": OPEN, "CHEST": CLOSED}  # as the scene declares
    closed = apply_frame(first, Frame(time=1.0, containers={"BIN": CLOSED}), SCENE, SETTINGS)
    assert closed.containers == {"BIN": CLOSED}
    assert first.containers == {}  # the world before is left as it was
    later = apply_frame(closed, Frame(time=2.0, containers={"CHEST": OPEN}), SCENE, SETTINGS)
    assert states(later, SCENE) == {"BIN": CLOSED, "CHEST": OPEN}  # carried over
    assert open_ids(SCENE, later.containers) == {"CHEST"}
    assert state_of("W_BOX", SCENE, later.containers) is None


# -- the meshes ---------------------------------------------------------------------------------


def _up_faces_on_top(vertices: np.ndarray, faces: np.ndarray) -> int:
    corners = vertices[faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    top = vertices[:, 2].max()
    on_top = np.isclose(corners[:, :, 2], top).all(axis=1)
    return int(((normals[:, 2] > 0) & on_top).sum())


def test_an_open_box_has_no_top_and_a_closed_one_is_the_box() -> None:
    box = mesh_data(BIN_SHAPE)
    opened = sight_mesh(BIN_SHAPE, OPEN)
    assert len(box.faces) == 12 and len(opened.faces) == 10
    assert _up_faces_on_top(box.vertices, box.faces) == 2
    assert _up_faces_on_top(opened.vertices, opened.faces) == 0
    assert sight_mesh(BIN_SHAPE, CLOSED) is box
    # the same sample points either way: the bin's share is aimed at the same places
    assert np.array_equal(opened.samples, box.samples)
    assert not opened.faces.flags.writeable


def test_a_hollow_mesh_file_gets_a_lid_when_closed(tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=(0.4, 0.4, 0.4))
    up = box.face_normals[:, 2] > 0.99
    hollow = trimesh.Trimesh(box.vertices, box.faces[~up], process=False)
    path = tmp_path / "bin.obj"
    hollow.export(path)
    shape = MeshShape(path)
    assert len(sight_mesh(shape, OPEN).faces) == 10
    closed = sight_mesh(shape, CLOSED)
    assert len(closed.faces) == 12
    assert _up_faces_on_top(closed.vertices, closed.faces) == 2


# -- what an agent sees in it --------------------------------------------------------------------


@pytest.fixture(params=[EmbreeRayCaster, NumpyRayCaster], ids=["embree", "numpy"])
def visibility(request: pytest.FixtureRequest) -> Visibility:
    caster: type[RayCaster] = request.param
    return Visibility(SETTINGS, caster)


def test_one_metre_away_patrick_sees_into_the_open_bin_and_not_into_the_closed_one(
    visibility: Visibility,
) -> None:
    """The issue's example: Patrick 1 m from an open 0.4 m bin, looking at it, sees the box on
    its bottom over the near rim; closed, the lid hides it; opened again, he sees it again
    (the same :class:`Visibility`, its caches following the state)."""
    patrick = {"PATRICK": person(0.0)}
    for state, seen in [(OPEN, True), (CLOSED, False), (OPEN, True)]:
        visibility.prepare(PLACEMENTS, SCENE, patrick, {"BIN": state})
        share = visibility.visible_share("PATRICK", patrick["PATRICK"], "W_BOX")
        assert SETTINGS.visible_share.holds(share, False) is seen, (state, share)
        # the bin itself is seen either way
        assert visibility.visible_share("PATRICK", patrick["PATRICK"], "BIN") == 1.0


@pytest.mark.parametrize(
    ("x", "eye_height", "seen"),
    [
        (0.2, 1.6, True),  # 0.8 m away: well over the rim
        (-3.0, 1.6, False),  # 4 m away: the line of sight grazes the rim and meets the wall
        (0.2, 0.5, False),  # eyes 0.5 m high: just over the rim, too low to see the bottom
    ],
)
def test_seeing_over_the_rim_depends_on_the_angle(
    visibility: Visibility, x: float, eye_height: float, seen: bool
) -> None:
    state = person(x, eye_height)
    visibility.prepare(PLACEMENTS, SCENE, {"PATRICK": state})
    share = visibility.visible_share("PATRICK", state, "W_BOX")
    assert SETTINGS.visible_share.holds(share, False) is seen, share
    # the geometry of it: how high the ray from the eye to the box's farthest top sample point
    # (its corner pulled 0.9 of the way in: 1.054 m, 0.114 m high) passes the near rim (0.8 m)
    eye_to_rim, eye_to_corner = 0.8 - x, 1.054 - x
    height_at_rim = eye_height + (0.114 - eye_height) * eye_to_rim / eye_to_corner
    assert (height_at_rim > 0.4) is seen


def test_nothing_in_a_closed_chest_is_seen_from_above(visibility: Visibility) -> None:
    inside = {**PLACEMENTS, "W_BOX": Pose((1.0, 1.5, 0.06))}
    above = (1.0, 1.5 - 0.3, 1.6)
    state = AgentState(Pose((1.0, 1.2, 0.875)), Pose(above, look_at(above, (1.0, 1.5, 0.06))))
    for chest, seen in [(CLOSED, False), (OPEN, True)]:
        visibility.prepare(inside, SCENE, {"PATRICK": state}, {"CHEST": chest})
        share = visibility.visible_share("PATRICK", state, "W_BOX")
        assert (share >= SETTINGS.visible_share.enter) is seen, (chest, share)
