"""Perception frames: checking one against the scene, and folding it into the robot's world.

:func:`validate_frame` refuses a frame whole (:class:`~geometry.exceptions.InvalidFrame`, naming
the entity and the field) when it names an id the scene does not have, gives an agent's state
for an object or an object's pose for an agent, has a NaN or infinite coordinate or time, a
quaternion whose norm is further from 1 than ``settings.quaternion_tolerance``, a time before
the previous frame's (an equal time is accepted: two reports of one instant), or reports opened
or closed what is no container, or a state that is neither.

:func:`apply_frame` validates, then builds the next :class:`~geometry.types.World`: perceived
object poses replace the old ones, ``removed`` ids drop out (the robot no longer knows where
they are), the agents listed get their new state, the containers listed theirs, everything else
is carried over. It is pure:
the previous world is never changed, so a refused frame leaves nothing changed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from geometry.exceptions import InvalidFrame
from geometry.settings import GeometrySettings
from geometry.transforms import quaternion_norm
from geometry.types import AgentState, ContainerState, Frame, Pose, Scene, World

__all__ = ["apply_frame", "validate_frame"]

#: quaternions closer to unit norm than this are stored as given, further ones re-normalised
_RENORMALISE_ABOVE = 1e-9


def _fail(frame_time: float, entity: str, field: str, reason: str) -> InvalidFrame:
    return InvalidFrame(
        f"frame at t={frame_time}: {entity}: {field}: {reason}",
        entity=entity,
        field=field,
        time=frame_time,
    )


def _check_numbers(
    values: object, size: int, frame_time: float, entity: str, field: str
) -> tuple[float, ...]:
    if not isinstance(values, Sequence) or isinstance(values, str) or len(values) != size:
        raise _fail(frame_time, entity, field, f"expected {size} numbers, got {values!r}")
    out: list[float] = []
    for i, value in enumerate(values):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _fail(frame_time, entity, f"{field}[{i}]", f"not a number: {value!r}")
        if not math.isfinite(value):
            raise _fail(frame_time, entity, f"{field}[{i}]", f"not finite: {value!r}")
        out.append(float(value))
    return tuple(out)


def _plainly_valid(pose: object, tolerance: float) -> bool:
    """The common case, cheaply: a :class:`Pose` of plain finite floats with a unit quaternion.
    ``False`` does not mean invalid: :func:`_check_pose` then looks closely (and names what is
    wrong)."""
    if type(pose) is not Pose:
        return False
    p, q = pose.position, pose.orientation
    if type(p) is not tuple or type(q) is not tuple or len(p) != 3 or len(q) != 4:
        return False
    x, y, z = p
    a, b, c, d = q
    if not (
        type(x) is float
        and type(y) is float
        and type(z) is float
        and type(a) is float
        and type(b) is float
        and type(c) is float
        and type(d) is float
    ):
        return False
    # a NaN or an infinity anywhere makes the sum NaN or infinite
    if not math.isfinite(x + y + z + a + b + c + d):
        return False
    return abs(math.sqrt(a * a + b * b + c * c + d * d) - 1.0) <= tolerance


def _check_pose(
    pose: object, frame_time: float, entity: str, field: str, settings: GeometrySettings
) -> None:
    if not _plainly_valid(pose, settings.quaternion_tolerance):
        _check_pose_closely(pose, frame_time, entity, field, settings)


def _check_pose_closely(
    pose: object, frame_time: float, entity: str, field: str, settings: GeometrySettings
) -> None:
    if not isinstance(pose, Pose):
        raise _fail(frame_time, entity, field, f"expected a Pose, got {type(pose).__name__}")
    _check_numbers(pose.position, 3, frame_time, entity, f"{field}.position")
    q = _check_numbers(pose.orientation, 4, frame_time, entity, f"{field}.orientation")
    n = quaternion_norm((q[0], q[1], q[2], q[3]))
    if abs(n - 1.0) > settings.quaternion_tolerance:
        raise _fail(
            frame_time,
            entity,
            f"{field}.orientation",
            f"not a unit quaternion: norm {n:.6g} (tolerance {settings.quaternion_tolerance})",
        )


def _check_object(
    entity_id: str, pose: object, frame_time: float, scene: Scene, settings: GeometrySettings
) -> None:
    """One of the frame's object poses, looked at closely: raises if it is refused."""
    where = f"objects[{entity_id!r}]"
    if entity_id not in scene.entities:
        reason = (
            "is an agent: its state goes in agents, not objects"
            if entity_id in scene.agents
            else "unknown entity"
        )
        raise _fail(frame_time, entity_id, where, reason)
    _check_pose(pose, frame_time, entity_id, where, settings)


def validate_frame(
    frame: Frame, scene: Scene, previous_time: float | None, settings: GeometrySettings
) -> None:
    """Raise :class:`InvalidFrame` if ``frame`` cannot be applied after a frame at
    ``previous_time`` (``None``: it is the first); return quietly otherwise."""
    t = frame.time
    if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t):
        raise _fail(t, "frame", "time", f"not a finite number: {t!r}")
    if previous_time is not None and t < previous_time:
        raise _fail(t, "frame", "time", f"goes back: {t} is before the previous {previous_time}")

    entities, tolerance = scene.entities, settings.quaternion_tolerance
    for entity_id, pose in frame.objects.items():
        if entity_id not in entities or not _plainly_valid(pose, tolerance):
            _check_object(entity_id, pose, t, scene, settings)

    for agent_id, state in frame.agents.items():
        where = f"agents[{agent_id!r}]"
        if agent_id not in scene.agents:
            reason = (
                "is an object: its pose goes in objects, not agents"
                if agent_id in scene.entities
                else "unknown agent"
            )
            raise _fail(t, agent_id, where, reason)
        if not isinstance(state, AgentState):
            raise _fail(t, agent_id, where, f"expected an AgentState, got {type(state).__name__}")
        _check_pose(state.body, t, agent_id, f"{where}.body", settings)
        _check_pose(state.head, t, agent_id, f"{where}.head", settings)
        if not isinstance(state.present, bool):
            raise _fail(t, agent_id, f"{where}.present", f"not a boolean: {state.present!r}")

    for entity_id in sorted(frame.removed):
        where = f"removed[{entity_id!r}]"
        if entity_id not in scene.entities:
            reason = (
                "is an agent: agents leave with present=false, they are not removed"
                if entity_id in scene.agents
                else "unknown entity"
            )
            raise _fail(t, entity_id, where, reason)
        if entity_id in frame.objects:
            raise _fail(t, entity_id, where, "both perceived (in objects) and removed")

    for entity_id, opened in frame.containers.items():
        where = f"containers[{entity_id!r}]"
        entity = entities.get(entity_id)
        if entity is None or entity.container is None:
            reason = (
                "unknown entity"
                if entity is None and entity_id not in scene.agents
                else "is not a container: only a container opens or closes"
            )
            raise _fail(t, entity_id, where, reason)
        if not isinstance(opened, ContainerState):
            raise _fail(t, entity_id, where, f"expected open or closed, got {opened!r}")


def _normalised_pose(pose: Pose) -> Pose:
    """``pose`` itself if its quaternion is of unit norm within ``_RENORMALISE_ABOVE``, else
    with it re-normalised (the norm as :func:`~geometry.transforms.quaternion_norm` gives it)."""
    x, y, z, w = pose.orientation
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if abs(n - 1.0) <= _RENORMALISE_ABOVE:
        return pose
    return Pose(pose.position, (x / n, y / n, z / n, w / n))


def apply_frame(
    world: World | None, frame: Frame, scene: Scene, settings: GeometrySettings
) -> World:
    """The robot's world after ``frame`` (``world``: the one before, ``None`` for the first
    frame). Raises :class:`InvalidFrame`, changing nothing, if the frame is refused."""
    validate_frame(frame, scene, None if world is None else world.time, settings)
    objects = {} if world is None else dict(world.objects)
    objects.update(frame.objects)
    for entity_id, pose in frame.objects.items():
        normalised = _normalised_pose(pose)
        if normalised is not pose:
            objects[entity_id] = normalised
    for entity_id in frame.removed:
        objects.pop(entity_id, None)
    agents = {} if world is None else dict(world.agents)
    for agent_id, state in frame.agents.items():
        body, head = _normalised_pose(state.body), _normalised_pose(state.head)
        agents[agent_id] = (
            state
            if body is state.body and head is state.head
            else AgentState(body, head, state.present)
        )
    containers = {} if world is None else world.containers
    if frame.containers:
        containers = {**containers, **frame.containers}
    return World(time=float(frame.time), objects=objects, agents=agents, containers=containers)
