"""Perception frames: every refusal names the entity and the field; applying one is pure."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry.exceptions import GeometryError, InvalidFrame
from geometry.scene.frames import _check_pose_closely, _plainly_valid, apply_frame, validate_frame
from geometry.settings import GeometrySettings
from geometry.types import (
    AgentSpec,
    AgentState,
    BoxShape,
    Entity,
    Frame,
    Pose,
    Scene,
    World,
)

SETTINGS = GeometrySettings()
CUBE = BoxShape((0.12, 0.12, 0.12))


def scene() -> Scene:
    return Scene(
        entities={
            "TABLE": Entity("TABLE", "Table", BoxShape((1.6, 0.8, 0.75)), movable=False),
            "W_BOX": Entity("W_BOX", "Box", CUBE, movable=True),
            "B_BOX": Entity("B_BOX", "Box", CUBE, movable=True),
        },
        agents={"ROBOT": AgentSpec("ROBOT", "Robot"), "PATRICK": AgentSpec("PATRICK", "Human")},
        robot="ROBOT",
    )


SCENE = scene()


def at(x: float, y: float, z: float = 0.81) -> Pose:
    return Pose((x, y, z))


def standing(x: float, present: bool = True) -> AgentState:
    return AgentState(Pose((x, -0.9, 0.875)), Pose((x, -0.8, 1.6)), present)


FIRST = Frame(
    time=1.0,
    objects={"TABLE": at(0.0, 0.0, 0.375), "W_BOX": at(0.1, 0.0), "B_BOX": at(-0.1, 0.0)},
    agents={"ROBOT": standing(0.0), "PATRICK": standing(1.0)},
)


def first_world() -> World:
    return apply_frame(None, FIRST, SCENE, SETTINGS)


# -- applying -----------------------------------------------------------------------------------


def test_the_first_frame_makes_the_world() -> None:
    world = first_world()
    assert world.time == 1.0
    assert dict(world.objects) == dict(FIRST.objects)
    assert dict(world.agents) == dict(FIRST.agents)


def test_perceived_poses_replace_the_old_and_the_rest_is_carried_over() -> None:
    before = first_world()
    frame = Frame(time=2.0, objects={"W_BOX": at(0.5, 0.2)}, agents={"PATRICK": standing(1.5)})
    after = apply_frame(before, frame, SCENE, SETTINGS)
    assert after.time == 2.0
    assert after.objects["W_BOX"] == at(0.5, 0.2)
    assert after.objects["B_BOX"] == before.objects["B_BOX"]
    assert after.agents["PATRICK"] == standing(1.5)
    assert after.agents["ROBOT"] == before.agents["ROBOT"]


def test_removed_objects_drop_out() -> None:
    after = apply_frame(
        first_world(), Frame(time=2.0, removed=frozenset({"B_BOX"})), SCENE, SETTINGS
    )
    assert "B_BOX" not in after.objects
    assert "W_BOX" in after.objects
    # removing what the robot does not know is no error: nothing to forget
    again = apply_frame(after, Frame(time=3.0, removed=frozenset({"B_BOX"})), SCENE, SETTINGS)
    assert "B_BOX" not in again.objects
    # perceived again: known again
    back = apply_frame(again, Frame(time=4.0, objects={"B_BOX": at(0.0, 0.3)}), SCENE, SETTINGS)
    assert back.objects["B_BOX"] == at(0.0, 0.3)


def test_an_absent_agent_keeps_its_last_pose() -> None:
    frame = Frame(time=2.0, agents={"PATRICK": standing(1.0, present=False)})
    after = apply_frame(first_world(), frame, SCENE, SETTINGS)
    assert after.agents["PATRICK"].present is False
    assert after.agents["PATRICK"].body == standing(1.0).body


def test_applying_is_pure() -> None:
    before = first_world()
    objects, agents = dict(before.objects), dict(before.agents)
    frame = Frame(
        time=2.0,
        objects={"W_BOX": at(0.5, 0.2)},
        agents={"PATRICK": standing(2.0)},
        removed=frozenset({"B_BOX"}),
    )
    apply_frame(before, frame, SCENE, SETTINGS)
    assert dict(before.objects) == objects
    assert dict(before.agents) == agents
    assert before.time == 1.0


def test_a_refused_frame_changes_nothing() -> None:
    before = first_world()
    objects = dict(before.objects)
    bad = Frame(time=2.0, objects={"W_BOX": at(0.5, 0.2), "NOPE": at(0.0, 0.0)})
    with pytest.raises(InvalidFrame):
        apply_frame(before, bad, SCENE, SETTINGS)
    assert dict(before.objects) == objects


def test_an_equal_time_is_accepted() -> None:
    after = apply_frame(first_world(), Frame(time=1.0), SCENE, SETTINGS)
    assert after.time == 1.0


def test_quaternions_within_tolerance_are_accepted_and_normalised() -> None:
    q = (0.0, 0.0, 0.0, 1.0 + SETTINGS.quaternion_tolerance / 2)
    frame = Frame(time=2.0, objects={"W_BOX": Pose((0.1, 0.0, 0.81), q)})
    after = apply_frame(first_world(), frame, SCENE, SETTINGS)
    assert after.objects["W_BOX"].orientation == (0.0, 0.0, 0.0, 1.0)
    head = Pose((1.0, -0.8, 1.6), (0.0, 0.0, 0.0, 0.9995))
    frame = Frame(time=3.0, agents={"PATRICK": replace(standing(1.0), head=head)})
    state = apply_frame(after, frame, SCENE, SETTINGS).agents["PATRICK"]
    assert state.head.orientation == (0.0, 0.0, 0.0, 1.0)
    assert state.body == standing(1.0).body


def test_exact_unit_quaternions_are_stored_as_given() -> None:
    q = (0.0, 0.0, math.sin(0.3), math.cos(0.3))
    pose = Pose((0.1, 0.0, 0.81), q)
    after = apply_frame(first_world(), Frame(time=2.0, objects={"W_BOX": pose}), SCENE, SETTINGS)
    assert after.objects["W_BOX"] is pose


# -- refusals -----------------------------------------------------------------------------------


def refused(frame: Frame, previous_time: float | None = None) -> InvalidFrame:
    with pytest.raises(InvalidFrame) as caught:
        validate_frame(frame, SCENE, previous_time, SETTINGS)
    error = caught.value
    assert isinstance(error, GeometryError)
    assert error.kind == "invalid_frame"
    # the message names the entity and the field; so does the detail
    assert str(error.detail["entity"]) in error.message
    assert str(error.detail["field"]) in error.message
    return error


def test_unknown_object() -> None:
    error = refused(Frame(time=1.0, objects={"G_BOX": at(0.0, 0.0)}))
    assert error.detail["entity"] == "G_BOX"
    assert error.detail["field"] == "objects['G_BOX']"
    assert "unknown entity" in error.message


def test_unknown_agent() -> None:
    error = refused(Frame(time=1.0, agents={"BOB": standing(0.0)}))
    assert error.detail["entity"] == "BOB"
    assert "unknown agent" in error.message


def test_an_agents_pose_given_for_an_object_and_the_reverse() -> None:
    error = refused(Frame(time=1.0, objects={"PATRICK": at(0.0, 0.0)}))
    assert error.detail["entity"] == "PATRICK"
    assert "is an agent" in error.message
    error = refused(Frame(time=1.0, agents={"W_BOX": standing(0.0)}))
    assert error.detail["entity"] == "W_BOX"
    assert "is an object" in error.message
    error = refused(Frame(time=1.0, removed=frozenset({"PATRICK"})))
    assert error.detail["field"] == "removed['PATRICK']"
    assert "is an agent" in error.message


def test_unknown_removed() -> None:
    error = refused(Frame(time=1.0, removed=frozenset({"G_BOX"})))
    assert error.detail["field"] == "removed['G_BOX']"


def test_perceived_and_removed_at_once() -> None:
    error = refused(Frame(time=1.0, objects={"W_BOX": at(0.0, 0.0)}, removed=frozenset({"W_BOX"})))
    assert error.detail["entity"] == "W_BOX"
    assert "both" in error.message


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_positions(bad: float) -> None:
    error = refused(Frame(time=1.0, objects={"W_BOX": Pose((0.0, bad, 0.81))}))
    assert error.detail["entity"] == "W_BOX"
    assert error.detail["field"] == "objects['W_BOX'].position[1]"


def test_non_finite_agent_coordinates() -> None:
    head = Pose((0.0, 0.0, math.nan))
    error = refused(Frame(time=1.0, agents={"PATRICK": replace(standing(0.0), head=head)}))
    assert error.detail["entity"] == "PATRICK"
    assert error.detail["field"] == "agents['PATRICK'].head.position[2]"
    body = Pose((0.0, 0.0, 0.0), (0.0, 0.0, math.nan, 1.0))
    error = refused(Frame(time=1.0, agents={"PATRICK": replace(standing(0.0), body=body)}))
    assert error.detail["field"] == "agents['PATRICK'].body.orientation[2]"


def test_non_unit_quaternions() -> None:
    pose = Pose((0.0, 0.0, 0.81), (0.0, 0.0, 0.0, 1.0 + 2 * SETTINGS.quaternion_tolerance))
    error = refused(Frame(time=1.0, objects={"W_BOX": pose}))
    assert error.detail["field"] == "objects['W_BOX'].orientation"
    assert "unit quaternion" in error.message
    zero = Pose((0.0, 0.0, 0.81), (0.0, 0.0, 0.0, 0.0))
    refused(Frame(time=1.0, objects={"W_BOX": zero}))
    head = Pose((0.0, 0.0, 1.6), (0.5, 0.5, 0.5, 0.6))
    error = refused(Frame(time=1.0, agents={"PATRICK": replace(standing(0.0), head=head)}))
    assert error.detail["field"] == "agents['PATRICK'].head.orientation"


def test_the_tolerance_comes_from_the_settings() -> None:
    pose = Pose((0.0, 0.0, 0.81), (0.0, 0.0, 0.0, 1.01))
    frame = Frame(time=1.0, objects={"W_BOX": pose})
    with pytest.raises(InvalidFrame):
        validate_frame(frame, SCENE, None, SETTINGS)
    validate_frame(frame, SCENE, None, GeometrySettings(quaternion_tolerance=0.05))


def test_wrong_sizes_and_types() -> None:
    short = Pose((0.0, 0.0), (0.0, 0.0, 0.0, 1.0))  # type: ignore[arg-type]
    error = refused(Frame(time=1.0, objects={"W_BOX": short}))
    assert error.detail["field"] == "objects['W_BOX'].position"
    text = Pose((0.0, "1", 0.0))  # type: ignore[arg-type]
    error = refused(Frame(time=1.0, objects={"W_BOX": text}))
    assert error.detail["field"] == "objects['W_BOX'].position[1]"
    error = refused(Frame(time=1.0, objects={"W_BOX": (0.0, 0.0, 0.0)}))  # type: ignore[dict-item]
    assert "expected a Pose" in error.message
    error = refused(Frame(time=1.0, agents={"PATRICK": Pose((0.0, 0.0, 0.0))}))  # type: ignore[dict-item]
    assert "expected an AgentState" in error.message
    error = refused(Frame(time=1.0, agents={"PATRICK": replace(standing(0.0), present=1)}))  # type: ignore[arg-type]
    assert error.detail["field"] == "agents['PATRICK'].present"


def test_time_going_back() -> None:
    error = refused(Frame(time=1.0), previous_time=2.0)
    assert error.detail["entity"] == "frame"
    assert error.detail["field"] == "time"
    assert "goes back" in error.message
    with pytest.raises(InvalidFrame):
        apply_frame(first_world(), Frame(time=0.5), SCENE, SETTINGS)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_time(bad: float) -> None:
    error = refused(Frame(time=bad))
    assert error.detail["field"] == "time"


def test_a_valid_frame_passes() -> None:
    validate_frame(FIRST, SCENE, None, SETTINGS)
    validate_frame(FIRST, SCENE, 1.0, SETTINGS)
    validate_frame(Frame(time=5.0), SCENE, 1.0, SETTINGS)


_COORDINATE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(-2.0, 2.0),
    st.integers(-3, 3),
)


@settings(max_examples=400, deadline=None)
@given(
    position=st.tuples(_COORDINATE, _COORDINATE, _COORDINATE),
    orientation=st.one_of(
        st.tuples(_COORDINATE, _COORDINATE, _COORDINATE, _COORDINATE),
        # near-unit quaternions, around the tolerance
        st.tuples(
            st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)
        ).map(lambda q: tuple(v / (math.sqrt(sum(x * x for x in q)) or 1.0) * 1.0005 for v in q)),
    ),
)
def test_the_quick_pose_check_accepts_only_what_the_close_check_accepts(
    position: tuple[float, float, float], orientation: tuple[float, float, float, float]
) -> None:
    pose = Pose(position, orientation)
    quick = _plainly_valid(pose, GeometrySettings().quaternion_tolerance)
    try:
        _check_pose_closely(pose, 0.0, "W_BOX", "objects['W_BOX']", GeometrySettings())
        close = True
    except InvalidFrame:
        close = False
    assert not quick or close
    # and the common case (plain floats of a size a scene has) takes the quick path
    values = (*position, *orientation)
    if close and all(type(v) is float and abs(v) < 1e6 for v in values):
        assert quick
