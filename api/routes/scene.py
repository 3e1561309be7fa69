"""The embedded geometry worker's scene as data: what it holds, where everything is, and where
each agent believes each object is (mounted under ``/geometry`` with a scenario, by
:func:`api.geometry.router`; without one these routes do not exist: 404).

    GET /geometry/scene   the scene's shapes: furniture and objects (boxes, or meshes as
                          vertices and faces), the agents with their fields of view, the areas
    GET /geometry/world   the last frame's world: every pose the robot perceives, each
                          agent's body and head, and per model each movable object's belief
                          (the robot's, each agent's, each chain's: ``PATRICK~BOB``, what the
                          robot believes Patrick believes Bob believes; ``?models=`` some);
                          ``?time=t``: the world after the last frame applied at or before t
                          (epoch seconds, the clock of the models' history: with
                          ``/models/{model}/state?time=t``, the scene and the facts as they were)
    GET /geometry/timeline  the frames kept for that (:data:`api.scene_watch.MOMENTS_KEPT`)

A belief is one of :class:`~geometry.belief_trail.BeliefKind`'s cases with the position it
implies; ``last_position`` is where the agent last believed the object was (what a lack of
belief is drawn at). Poses are ``{"position": [x, y, z], "orientation": [x, y, z, w]}`` in
metres, z up (:mod:`geometry.types`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Annotated, Any

from fastapi import APIRouter, Query
from pydantic import BaseModel, ConfigDict
from starlette.requests import HTTPConnection

from api import terms
from api.responses import errors
from api.scene_watch import Moment, SceneWatch
from contracts.chains import model_id
from geometry.belief_trail import BeliefKind, believed_by, believers, movable_objects
from geometry.scene.meshes import mesh_data
from geometry.types import BoxShape, Pose, Shape
from geometry.worker import Worker
from oro_server.exceptions import InvalidArgument
from worker.live import LiveWorker

__all__ = ["scene_router", "world_out"]

Vector = list[float]


class PoseOut(BaseModel):
    position: Vector
    orientation: Vector


class MeshOut(BaseModel):
    vertices: list[Vector]
    faces: list[list[int]]


class ShapeOut(BaseModel):
    model_config = ConfigDict(extra="forbid")

    #: a box's size (x, y, z), metres; or ``None`` and a mesh
    box: Vector | None = None
    mesh: MeshOut | None = None


class EntityOut(BaseModel):
    id: str
    cls: str
    movable: bool
    #: ``open``, ``closed``, or ``None`` for what is no container
    container: str | None
    shape: ShapeOut


class AgentOut(BaseModel):
    id: str
    cls: str
    #: the model its beliefs go to (``myself`` for the robot)
    model: str
    shape: ShapeOut
    #: full horizontal and vertical fields of view, degrees; how far it sees, metres
    fov_deg: float
    vertical_fov_deg: float
    range_m: float


class AreaOut(BaseModel):
    id: str
    min_corner: Vector
    max_corner: Vector


class SceneOut(BaseModel):
    scenario: str
    robot: str
    entities: list[EntityOut]
    agents: list[AgentOut]
    areas: list[AreaOut]


class AgentStateOut(BaseModel):
    body: PoseOut
    head: PoseOut
    present: bool


class BeliefOut(BaseModel):
    kind: BeliefKind
    #: the pose the agent believes (``None``: unknown, or unlocated)
    position: Vector | None
    orientation: Vector | None
    #: where the agent last believed it was (for an unknown one: where it is drawn)
    last_position: Vector | None


class WorldOut(BaseModel):
    #: the frame's time (``None``: no frame yet)
    time: float | None
    #: when the server applied it (epoch seconds: the clock of the models' history)
    applied_at: float | None = None
    #: the frames the server had applied then
    frames: int
    #: every entity the robot locates, at its perceived pose
    objects: dict[str, PoseOut]
    agents: dict[str, AgentStateOut]
    #: per model (the robot's, each agent's, each chain's), each movable object's belief
    beliefs: dict[str, dict[str, BeliefOut]]


class FrameMoment(BaseModel):
    #: the frames applied, this one included
    frames: int
    #: when the server applied it (epoch seconds): ``/world?time=`` and the models' ``state``
    applied_at: float
    #: the frame's own time
    time: float


class TimelineOut(BaseModel):
    #: oldest first, at most the last 1000
    frames: list[FrameMoment]


def _pose(pose: Pose) -> PoseOut:
    return PoseOut(position=list(pose.position), orientation=list(pose.orientation))


def _shape(shape: Shape, owner: str) -> ShapeOut:
    if isinstance(shape, BoxShape):
        return ShapeOut(box=list(shape.size))
    mesh = mesh_data(shape, owner)
    return ShapeOut(
        mesh=MeshOut(vertices=mesh.vertices.tolist(), faces=mesh.faces.tolist()),
    )


def scene_out(worker: Worker, scenario: str) -> SceneOut:
    """The scene of ``worker`` as the route answers it."""
    scene, settings = worker.scene, worker.settings
    agents = []
    for spec in scene.agents.values():
        robot = spec.id == scene.robot or spec.cls == "Robot"
        default_fov = settings.robot_fov_deg if robot else settings.human_fov_deg
        agents.append(
            AgentOut(
                id=spec.id,
                cls=spec.cls,
                model=worker.model_of(spec.id),
                shape=_shape(spec.shape, spec.id),
                fov_deg=spec.fov_deg if spec.fov_deg is not None else default_fov,
                vertical_fov_deg=settings.vertical_fov_deg,
                range_m=spec.range_m if spec.range_m is not None else settings.view_range_m,
            )
        )
    return SceneOut(
        scenario=scenario,
        robot=scene.robot,
        entities=[
            EntityOut(
                id=e.id,
                cls=e.cls,
                movable=e.movable,
                container=None if e.container is None else e.container.value,
                shape=_shape(e.shape, e.id),
            )
            for e in scene.entities.values()
        ],
        agents=agents,
        areas=[
            AreaOut(id=a.id, min_corner=list(a.min_corner), max_corner=list(a.max_corner))
            for a in scene.areas.values()
        ],
    )


def world_out(moment: Moment | None, models: frozenset[str] | None = None) -> WorldOut:
    """A moment of the worker as the route answers it (``None``: before the first frame), with
    the beliefs of ``models`` (``None``: every believer's)."""
    if moment is None:
        return WorldOut(time=None, frames=0, objects={}, agents={}, beliefs={})
    world, scene = moment.world, moment.scene
    movable = movable_objects(scene)
    beliefs: dict[str, dict[str, BeliefOut]] = {}
    for chain, held in believers(moment.beliefs, scene, moment.deeper):
        model = model_id(chain)
        if models is not None and model not in models:
            continue
        per_object = {}
        for obj in movable:
            belief = believed_by(chain, held, world, obj)
            last = belief.pose if belief.pose is not None else moment.unknown_last.get((chain, obj))
            per_object[obj] = BeliefOut(
                kind=belief.kind,
                position=None if belief.pose is None else list(belief.pose.position),
                orientation=None if belief.pose is None else list(belief.pose.orientation),
                last_position=None if last is None else list(last.position),
            )
        beliefs[model] = per_object
    return WorldOut(
        time=world.time,
        applied_at=moment.time,
        frames=moment.frames,
        objects={eid: _pose(pose) for eid, pose in world.objects.items()},
        agents={
            aid: AgentStateOut(body=_pose(s.body), head=_pose(s.head), present=s.present)
            for aid, s in world.agents.items()
        },
        beliefs=beliefs,
    )


def scene_router(
    embedded: Callable[[HTTPConnection], tuple[LiveWorker, SceneWatch, str]],
    dependencies: Sequence[Any] = (),
) -> APIRouter:
    """The two routes; ``embedded(request)``: the live worker, its watch and the scenario's
    name (503 when the worker is not running)."""
    routes = APIRouter(tags=["geometry"], dependencies=list(dependencies))
    unavailable = errors((503, "the geometry worker is not running"))
    with_time = errors(
        (400, "no frame kept at or before `time`, or a name in `models` no model can have"),
        (404, "a model in `models` that the server has not"),
        422,
        (503, "the geometry worker is not running"),
    )

    @routes.get(
        "/scene",
        summary="The scene's shapes: furniture, objects, agents and their fields of view, areas",
        responses=unavailable,
    )
    async def get_scene(request: HTTPConnection) -> SceneOut:
        live, _, scenario = embedded(request)
        return await live.run(lambda worker: scene_out(worker, scenario))

    @routes.get(
        "/world",
        summary="A frame's poses, and where each model believes each movable object is: the last"
        " frame's, or the last applied at or before `time`",
        responses=with_time,
    )
    async def get_world(
        request: HTTPConnection,
        time: Annotated[
            float | None,
            Query(allow_inf_nan=False, description="epoch seconds (default: the last frame)"),
        ] = None,
        models: Annotated[
            str | None,
            Query(
                description="the models whose beliefs to give, comma-separated (`PATRICK,"
                "PATRICK~BOB`; default: every one's), each a model of the server (else 404, or"
                " 400, as on the model's own routes); one with no beliefs in the scene is left"
                " out"
            ),
        ] = None,
    ) -> WorldOut:
        live, watch, _ = embedded(request)
        asked = terms.models_known(models, request.app.state.kb)
        if time is None:
            return await live.run(
                lambda worker: world_out(None if worker.world is None else watch.now(worker), asked)
            )
        at = time
        moment = await live.run(lambda _: watch.at(at))
        if moment is None:
            kept = watch.moments()
            raise InvalidArgument(
                f"no frame kept at or before {at}"
                + (f" (the oldest kept: {kept[0].time})" if kept else " (none applied yet)"),
                field="time",
                oldest=kept[0].time if kept else None,
            )
        return world_out(moment, asked)

    @routes.get(
        "/timeline",
        summary="The frames kept for `/world?time=`: when each was applied, and its time",
        responses=unavailable,
    )
    async def get_timeline(request: HTTPConnection) -> TimelineOut:
        live, watch, _ = embedded(request)
        moments = await live.run(lambda _: watch.moments())
        return TimelineOut(
            frames=[
                FrameMoment(frames=m.frames, applied_at=m.time, time=m.world.time) for m in moments
            ]
        )

    return routes
