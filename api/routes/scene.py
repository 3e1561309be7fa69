"""The embedded geometry worker's scene as data: what it holds, where everything is, and where
each agent believes each object is (mounted under ``/geometry`` with a scenario, by
:func:`api.geometry.router`; without one these routes do not exist: 404).

    GET /geometry/scene   the scene's shapes: furniture and objects (boxes, or meshes as
                          vertices and faces), the agents with their fields of view, the areas
    GET /geometry/world   the last frame's world: every pose the robot perceives, each
                          agent's body and head, and per model each movable object's belief

A belief is one of :class:`~geometry.belief_trail.BeliefKind`'s cases with the position it
implies; ``last_position`` is where the agent last believed the object was (what a lack of
belief is drawn at). Poses are ``{"position": [x, y, z], "orientation": [x, y, z, w]}`` in
metres, z up (:mod:`geometry.types`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict
from starlette.requests import HTTPConnection

from api.responses import errors
from geometry.belief_trail import BeliefKind, BeliefTrail, believed
from geometry.scene.meshes import mesh_data
from geometry.types import BoxShape, Pose, Scene, Shape
from geometry.worker import Worker
from worker.live import LiveWorker

__all__ = ["SceneWatch", "scene_router"]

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
    #: the last frame's time (``None``: no frame yet)
    time: float | None
    frames: int
    #: every entity the robot locates, at its perceived pose
    objects: dict[str, PoseOut]
    agents: dict[str, AgentStateOut]
    #: per model, each movable object's belief
    beliefs: dict[str, dict[str, BeliefOut]]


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


class SceneWatch:
    """The trail of believed poses of the live worker's frames (a
    :attr:`LiveWorker.observers` entry, on the worker's thread); a new worker (a replay)
    starts a new trail."""

    def __init__(self) -> None:
        self.trail = BeliefTrail()
        self._worker: Worker | None = None

    def observe(self, worker: Worker) -> None:
        if worker is not self._worker:
            self.trail.clear()
            self._worker = worker
        if worker.world is not None:
            self.trail.observe(worker.beliefs, worker.world, worker.scene)

    def world_out(self, worker: Worker, frames: int) -> WorldOut:
        """The worker's last world and beliefs (call on the worker's thread)."""
        world = worker.world
        if world is None:
            return WorldOut(time=None, frames=frames, objects={}, agents={}, beliefs={})
        scene: Scene = worker.scene
        trail = self.trail if worker is self._worker else BeliefTrail()
        movable = [eid for eid, e in scene.entities.items() if e.movable]
        beliefs: dict[str, dict[str, BeliefOut]] = {}
        for agent in scene.agents:
            per_object = {}
            for obj in movable:
                belief = believed(worker.beliefs, world, scene, agent, obj)
                last = belief.pose if belief.pose is not None else trail.last(agent, obj)
                per_object[obj] = BeliefOut(
                    kind=belief.kind,
                    position=None if belief.pose is None else list(belief.pose.position),
                    orientation=None if belief.pose is None else list(belief.pose.orientation),
                    last_position=None if last is None else list(last.position),
                )
            beliefs[worker.model_of(agent)] = per_object
        return WorldOut(
            time=world.time,
            frames=frames,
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
        summary="The last frame's poses, and where each model believes each movable object is",
        responses=unavailable,
    )
    async def get_world(request: HTTPConnection) -> WorldOut:
        live, watch, _ = embedded(request)
        return await live.run(lambda worker: watch.world_out(worker, live.frames))

    return routes
