"""The geometry worker's frame-time benchmark: one perception frame in, every agent's facts out.

Run ``python -m bench.geometry [--quick]``. It prints one table: p50, p99 and mean frame time
per row, the targets, and whether they are met. Progress goes to stderr, the table to stdout.

One frame is :meth:`geometry.worker.Worker.process`: the frame checked and folded into the
robot's world, the belief algorithm (Algorithm 2) for every agent, every present agent's facts
from its own view (spatial relations, directions, reach, motion, visibility with occlusion by
ray casting, what each agent looks at), the diff against the last frame, pushed into a
:class:`~geometry.sinks.MemorySink`. The frames are made before the timing starts; the process
is pinned to one core while it runs.

The scene (:func:`make_scene`): a room with tables in a grid, and the rest of the furniture
between them: plants (a ~10k-triangle sphere each), shelves and open trashbins, every piece of
furniture a mesh file (``.stl`` / ``.glb``, written to a temporary directory) so the mesh path
is exercised. The movable objects stand on the tables in a grid, half boxes, half cups (a
64-triangle cylinder mesh). The agents stand around the room, the robot among them, each facing
the middle, looking at a table.

Every frame (30 per second) every object moves a little (a random walk on its table, 1 mm
steps: perception noise, or someone fiddling with it) and every head turns (a random walk of
its gaze, about 1.5 degrees a frame). The ``distinct beliefs`` row has a third of the humans
leave in turn for a while and come back: meanwhile someone has moved objects across their
tables (one a frame, 10 to 30 cm), so each one back holds distinct beliefs about those he
cannot see, and gets a view (and facts) of his own. The random walk alone makes no distinct
belief: a believed pose within ``same_place_m`` / ``same_turn_deg`` of the robot's is the same
place (:func:`geometry.beliefs.same_place`).
"""

from __future__ import annotations

import argparse
import math
import os
import random
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Final, TextIO

import trimesh

from bench._table import Summary, Table, format_duration, machine_line, reference, time_steps
from contracts.chains import chain_of
from geometry.nested_beliefs import ChainBeliefs, chains_of
from geometry.settings import GeometrySettings
from geometry.sinks import MemorySink
from geometry.transforms import look_at, yaw_quaternion
from geometry.types import (
    AgentBeliefs,
    AgentSpec,
    AgentState,
    BeliefState,
    BoxShape,
    ContainerState,
    Entity,
    Frame,
    MeshShape,
    ObjectBelief,
    Pose,
    Scene,
    Vec3,
)
from geometry.worker import Worker

# Targets, in seconds (the main row: 10 agents, 200 objects, 20 pieces of furniture).
P50_TARGET: Final = 10e-3
P99_TARGET: Final = 33e-3
#: the nested rows where nobody's beliefs differ: depth 2's p50 over depth 1's, at most
NESTED_RATIO_TARGET: Final = 1.2

#: perception's rate: frames per second
RATE_HZ: Final = 30.0
TABLE_SIZE: Final = (1.6, 0.8, 0.75)
#: how far an object moves per frame (standard deviation along x and y), metres
STEP_M: Final = 0.001
#: how far a gaze turns per frame (standard deviation of its yaw), degrees
TURN_DEG: Final = 1.5
ROBOT: Final = "ROBOT"
#: the distinct-beliefs row: how long a leaver is away (then as long back), frames
AWAY_FRAMES: Final = 20
#: the distinct-beliefs row: how many objects someone moves across their table each frame (the
#: random walk is perception's noise: it makes no distinct belief), and how far, metres
MOVED_PER_FRAME: Final = 1
MOVED_BY_M: Final = (0.1, 0.3)


# --- configuration ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Case:
    """One row: a scene size and a story."""

    name: str
    #: every agent, the robot included
    agents: int
    objects: int
    furniture: int
    #: humans leave in turn for a while and come back (distinct beliefs)
    comings_and_goings: bool = False
    #: the row the targets apply to
    targeted: bool = False
    #: how many of the movable objects move each frame (``None``: every one); the others
    #: stay exactly where they are (a table where people fiddle with a few things)
    moving: int | None = None
    #: the targets are shown (and checked) for this row too, though it is not the main one
    shows_target: bool = False
    #: how many agents deep the chains of beliefs go (``GeometrySettings.belief_depth``; 1:
    #: Algorithm 2's agents alone, as every row but the ``nested beliefs`` ones)
    depth: int = 1
    #: every this many frames a trashbin is closed, or opened again, in turn (``None``:
    #: never): sight's caches are made for the open containers, and start afresh
    toggles_every: int | None = None

    @property
    def checked(self) -> bool:
        """Whether the row's status is checked against the targets."""
        return self.targeted or self.shows_target


MAIN: Final = Case("target size", 10, 200, 20, targeted=True)
CASES: Final = (
    Case("the paper's size", 3, 5, 3),
    MAIN,
    Case("scaling: agents", 1, 200, 20),
    Case("scaling: agents", 5, 200, 20),
    Case("scaling: agents", 20, 200, 20),
    Case("scaling: objects", 10, 10, 20),
    Case("scaling: objects", 10, 100, 20),
    Case("scaling: objects", 10, 500, 20),
    Case("distinct beliefs", 10, 200, 20, comings_and_goings=True),
    # where not recomputing what did not change pays: the target size, a few objects moving
    Case("target size, 20 of 200 moving", 10, 200, 20, moving=20, shows_target=True),
    Case("target size, none moving", 10, 200, 20, moving=0, shows_target=True),
    # chains of beliefs (PATRICK~BOB): the number of chains, and of the distinct views
    Case("nested beliefs, paper's size", 3, 5, 3, depth=1),
    Case("nested beliefs, paper's size", 3, 5, 3, depth=2),
    Case("nested beliefs, paper's size", 3, 5, 3, depth=3),
    Case("nested beliefs, paper's size, distinct", 3, 5, 3, comings_and_goings=True, depth=2),
    Case("nested beliefs, 5 x 50", 5, 50, 5, depth=1),
    Case("nested beliefs, 5 x 50", 5, 50, 5, depth=2),
    # open containers: a trashbin closed or opened again every second
    Case("target size, a bin closed or opened each second", 10, 200, 20, toggles_every=30),
)


@dataclass(frozen=True, slots=True)
class Config:
    quick: bool = False
    #: timed frames per row, after the warm-up
    frames: int = 300
    warmup: int = 30
    #: rows with more than this many objects x agents get fewer frames (``big_frames``)
    big: int = 2_500
    big_frames: int = 150
    seed: int = 1
    cases: tuple[Case, ...] = CASES

    @classmethod
    def quick_config(cls, **overrides: object) -> Config:
        quick = cls(quick=True, frames=12, warmup=3, big_frames=6)
        return replace(quick, **overrides)  # type: ignore[arg-type]

    def frames_for(self, case: Case) -> int:
        return self.big_frames if case.agents * case.objects > self.big else self.frames


# --- the scene -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Bench:
    """A scene, where its tables are, and the agents' places."""

    scene: Scene
    #: table id -> the centre of its top
    tables: dict[str, Vec3]
    #: movable object id -> its table, and its height above the table's top (its centre's)
    objects: dict[str, tuple[str, float]]
    #: every entity's initial pose
    poses: dict[str, Pose]
    agents: dict[str, AgentState]
    #: the furniture's triangles, all together
    furniture_triangles: int


def _write_meshes(directory: Path) -> dict[str, tuple[MeshShape, int]]:
    """The furniture's and the cups' meshes, as files: kind -> (shape, triangles)."""
    meshes = {
        "TABLE": (trimesh.creation.box(extents=TABLE_SIZE), "table.stl"),
        # ~10k triangles: the largest mesh the worker is meant for
        "PLANT": (trimesh.creation.uv_sphere(radius=0.35, count=[50, 52]), "plant.glb"),
        "SHELF": (trimesh.creation.box(extents=(0.4, 1.2, 1.8)), "shelf.stl"),
        "TRASHBIN": (trimesh.creation.cylinder(radius=0.18, height=0.5, sections=64), "bin.glb"),
        "CUP": (trimesh.creation.cylinder(radius=0.035, height=0.1, sections=16), "cup.stl"),
    }
    shapes: dict[str, tuple[MeshShape, int]] = {}
    for kind, (mesh, name) in meshes.items():
        path = directory / name
        mesh.export(path)
        shapes[kind] = (MeshShape(path), len(mesh.faces))
    return shapes


def _furniture_kinds(count: int) -> list[str]:
    tables = max(1, math.ceil(count / 2))
    others = ("PLANT", "SHELF", "TRASHBIN")
    return ["TABLE"] * tables + [others[k % len(others)] for k in range(count - tables)]


@dataclass(frozen=True, slots=True)
class _Grid:
    """Where the tables stand: ``columns`` x ``rows``, ``pitch`` metres apart (centres)."""

    columns: int
    rows: int
    pitch: tuple[float, float] = (2.6, 2.0)

    @classmethod
    def of(cls, tables: int) -> _Grid:
        columns = max(1, math.ceil(math.sqrt(tables * 2)))
        return cls(columns, math.ceil(tables / columns))

    def table(self, k: int) -> tuple[float, float]:
        return (
            (k % self.columns - (self.columns - 1) / 2) * self.pitch[0],
            (k // self.columns - (self.rows - 1) / 2) * self.pitch[1],
        )

    def between(self, k: int) -> tuple[float, float]:
        """The ``k``-th place between the tables (their grid's corners, in a shuffled order)."""
        corners = (self.columns + 1) * (self.rows + 1)
        step = next(s for s in (7, 5, 11, 13, 1) if math.gcd(s, corners) == 1)
        c = (k * step) % corners
        return (
            (c % (self.columns + 1) - self.columns / 2) * self.pitch[0],
            (c // (self.columns + 1) - self.rows / 2) * self.pitch[1],
        )


_CLASSES: Final = {"TABLE": "Table", "PLANT": "Plant", "SHELF": "Shelf", "TRASHBIN": "Trashbin"}
_HEIGHTS: Final = {"PLANT": 0.7, "SHELF": 1.8, "TRASHBIN": 0.5}


def make_scene(case: Case, directory: Path, rng: random.Random) -> Bench:
    """The room for ``case`` (see the module's documentation), its meshes written to
    ``directory``."""
    shapes = _write_meshes(directory)
    kinds = _furniture_kinds(case.furniture)
    grid = _Grid.of(kinds.count("TABLE"))
    entities: dict[str, Entity] = {}
    poses: dict[str, Pose] = {}
    tables: dict[str, Vec3] = {}
    counters: dict[str, int] = {}
    for n, kind in enumerate(kinds):
        k = counters.get(kind, 0)
        counters[kind] = k + 1
        ident = f"{kind}_{k}"
        container = ContainerState.OPEN if kind == "TRASHBIN" else None
        entities[ident] = Entity(ident, _CLASSES[kind], shapes[kind][0], False, container)
        if kind == "TABLE":
            x, y = grid.table(k)
            poses[ident] = Pose((x, y, TABLE_SIZE[2] / 2))
            tables[ident] = (x, y, TABLE_SIZE[2])
        else:  # between the tables, on the floor
            x, y = grid.between(n - len(tables))
            turn = yaw_quaternion(rng.uniform(0.0, 2 * math.pi))
            poses[ident] = Pose((x, y, _HEIGHTS[kind] / 2), turn)
    objects = _place_objects(case.objects, tables, shapes["CUP"][0], entities, poses)
    specs, agents = _place_agents(case.agents, grid, list(tables.values()))
    return Bench(
        scene=Scene(entities=entities, agents=specs, robot=ROBOT),
        tables=tables,
        objects=objects,
        poses=poses,
        agents=agents,
        furniture_triangles=sum(shapes[kind][1] for kind in kinds),
    )


def _place_objects(
    count: int,
    tables: Mapping[str, Vec3],
    cup: MeshShape,
    entities: dict[str, Entity],
    poses: dict[str, Pose],
) -> dict[str, tuple[str, float]]:
    """``count`` objects on the tables in turn, in a grid on each: boxes and cups."""
    objects: dict[str, tuple[str, float]] = {}
    table_ids = list(tables)
    per_table = math.ceil(count / len(table_ids))
    grid_x = max(1, math.ceil(math.sqrt(per_table * 2)))
    grid_y = max(1, math.ceil(per_table / grid_x))
    for j in range(count):
        table = table_ids[j % len(table_ids)]
        slot = j // len(table_ids)
        is_cup = j % 2 == 1
        ident = f"{'CUP' if is_cup else 'BOX'}_{j}"
        shape: MeshShape | BoxShape = cup if is_cup else BoxShape((0.07, 0.07, 0.07))
        height = 0.1 if is_cup else 0.07
        entities[ident] = Entity(ident, "Cup" if is_cup else "Box", shape, movable=True)
        tx, ty, tz = tables[table]
        x = tx + ((slot % grid_x + 0.5) / grid_x - 0.5) * (TABLE_SIZE[0] - 0.2)
        y = ty + ((slot // grid_x + 0.5) / grid_y - 0.5) * (TABLE_SIZE[1] - 0.2)
        poses[ident] = Pose((x, y, tz + height / 2))
        objects[ident] = (table, height / 2)
    return objects


def _place_agents(
    count: int, grid: _Grid, tables: Sequence[Vec3]
) -> tuple[dict[str, AgentSpec], dict[str, AgentState]]:
    """The robot and ``count - 1`` humans around the room, each facing its middle and looking
    at a table."""
    specs: dict[str, AgentSpec] = {}
    agents: dict[str, AgentState] = {}
    extent_x = grid.columns * grid.pitch[0] / 2 + 1.0
    extent_y = grid.rows * grid.pitch[1] / 2 + 1.0
    for a in range(count):
        robot = a == 0
        ident = ROBOT if robot else f"HUMAN_{a}"
        specs[ident] = (
            AgentSpec(ident, "Robot", shape=BoxShape((0.6, 0.6, 1.3)))
            if robot
            else AgentSpec(ident, "Human")
        )
        angle = 2 * math.pi * a / count + 0.3
        x, y = extent_x * math.cos(angle), extent_y * math.sin(angle)
        body = Pose((x, y, (1.3 if robot else 1.75) / 2), yaw_quaternion(math.atan2(-y, -x)))
        eye = (x, y, 1.2 if robot else 1.6)
        head = Pose(eye, look_at(eye, tables[a % len(tables)]))
        agents[ident] = AgentState(body, head, True)
    return specs, agents


# --- the story -------------------------------------------------------------------------------


def make_frames(bench: Bench, case: Case, count: int, rng: random.Random) -> list[Frame]:
    """The first frame (everything where the scene puts it) and ``count - 1`` more, each with
    every object a step further on its random walk and every head turned a little."""
    half_x = TABLE_SIZE[0] / 2 - 0.05
    half_y = TABLE_SIZE[1] / 2 - 0.05
    positions = {i: bench.poses[i].position for i in bench.objects}
    gaze = {}
    for agent, state in bench.agents.items():
        hx, hy, hz = _gaze(state)
        gaze[agent] = (math.atan2(hy, hx), math.atan2(hz, math.hypot(hx, hy)))
    humans = [a for a in sorted(bench.agents) if a != ROBOT]
    leaving = humans[::3] if case.comings_and_goings else []
    walkers = _walkers(list(bench.objects), case.moving)
    period = AWAY_FRAMES  # away, then as many frames present
    toggled = _toggles(bench.scene, case.toggles_every)
    frames: list[Frame] = []
    for f in range(count):
        t = f / RATE_HZ
        # the first frame places everything; then only the objects move
        objects: dict[str, Pose] = dict(bench.poses) if f == 0 else {}
        if f > 0 and case.comings_and_goings:
            for ident in rng.sample(sorted(bench.objects), MOVED_PER_FRAME):
                table, lift = bench.objects[ident]
                tx, ty, tz = bench.tables[table]
                x, y, _ = positions[ident]
                angle, reach = rng.uniform(0.0, 2 * math.pi), rng.uniform(*MOVED_BY_M)
                x = min(max(x + reach * math.cos(angle), tx - half_x), tx + half_x)
                y = min(max(y + reach * math.sin(angle), ty - half_y), ty + half_y)
                positions[ident] = (x, y, tz + lift)
        for ident, (table, lift) in bench.objects.items():
            if f == 0:
                continue
            if ident not in walkers:  # still: perceived again where it is
                objects[ident] = Pose(positions[ident])
                continue
            tx, ty, tz = bench.tables[table]
            x, y, _ = positions[ident]
            x = min(max(x + rng.gauss(0.0, STEP_M), tx - half_x), tx + half_x)
            y = min(max(y + rng.gauss(0.0, STEP_M), ty - half_y), ty + half_y)
            positions[ident] = (x, y, tz + lift)
            objects[ident] = Pose(positions[ident])
        agents: dict[str, AgentState] = {}
        for agent, state in bench.agents.items():
            yaw, pitch = gaze[agent]
            if f > 0:
                yaw += math.radians(rng.gauss(0.0, TURN_DEG))
                pitch = min(max(pitch + math.radians(rng.gauss(0.0, TURN_DEG / 3)), -0.9), 0.2)
                gaze[agent] = (yaw, pitch)
            eye = state.head.position
            target = (
                eye[0] + math.cos(yaw) * math.cos(pitch),
                eye[1] + math.sin(yaw) * math.cos(pitch),
                eye[2] + math.sin(pitch),
            )
            present = True
            if agent in leaving:
                # each leaver away for `period` frames in turn, staggered
                phase = (f + leaving.index(agent) * period // max(1, len(leaving))) % (2 * period)
                present = f < period // 2 or phase < period
            agents[agent] = AgentState(state.body, Pose(eye, look_at(eye, target)), present)
        frames.append(Frame(time=t, objects=objects, agents=agents, containers=toggled(f)))
    return frames


def _toggles(scene: Scene, every: int | None) -> Callable[[int], dict[str, ContainerState]]:
    """Frame number -> the containers it closes or opens: every ``every`` frames (never for
    ``None``) one of the scene's containers, in turn, each closed then opened again."""
    bins = sorted(i for i, e in scene.entities.items() if e.container is not None)
    states = {i: scene.entities[i].container for i in bins}

    def toggled(f: int) -> dict[str, ContainerState]:
        if not every or not bins or f == 0 or f % every:
            return {}
        which = bins[(f // every - 1) // 2 % len(bins)]
        closed = states[which] is ContainerState.CLOSED
        now = states[which] = ContainerState.OPEN if closed else ContainerState.CLOSED
        return {which: now}

    return toggled


def _walkers(objects: Sequence[str], moving: int | None) -> frozenset[str]:
    """The objects that move each frame: all of them, or ``moving`` spread over the tables."""
    if moving is None:
        return frozenset(objects)
    return frozenset(objects[k * len(objects) // moving] for k in range(moving))


def _gaze(state: AgentState) -> Vec3:
    x, y, z, w = state.head.orientation
    # the head's +x axis in the world
    return (1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w))


# --- running ---------------------------------------------------------------------------------


@dataclass(slots=True)
class Row:
    case: Case
    summary: Summary
    #: facts in the robot's model after the last frame
    facts: int
    #: the most distinct views in a frame (each computed once: the agents that share the
    #: robot's beliefs share its facts)
    views: int
    #: mean facts added + removed per frame, over every model
    churn: float
    triangles: int
    #: the chains (models) the worker writes, the robot's included
    chains: int = 0
    #: the frame times of its twin (:func:`twin_of`), a second worker taking each frame beside
    #: it (a drift of the machine falls on both); ``None``: the row has none
    twin: Summary | None = None

    def status(self) -> str:
        if not self.case.checked:
            return "—"
        ok = self.summary.p50 <= P50_TARGET and self.summary.p99 <= P99_TARGET
        return "ok" if ok else "MISSED"


def nested_targets(rows: Sequence[Row]) -> dict[int, tuple[str, str]]:
    """The rows measured against a twin, and the nested ones, by row index: their targets and
    status. A deeper row where nobody's beliefs differ against depth 1 (its p50 over its
    depth-1 twin's, else over the depth-1 row of the same name: the target at depth 2, the
    ratio alone deeper); the distinct row at depth 2 against the 30 Hz budget (p99); the row
    closing and opening bins, its p50 and p99 over its twin's, which has none (no target)."""
    firsts = {r.case.name: r for r in rows if r.case.depth == 1}
    out: dict[int, tuple[str, str]] = {}
    for k, r in enumerate(rows):
        c = r.case
        if c.toggles_every and r.twin is not None and r.twin.p50 > 0 and r.twin.p99 > 0:
            p50, p99 = r.summary.p50 / r.twin.p50, r.summary.p99 / r.twin.p99
            out[k] = ("—", f"p50 {p50:.2f}×, p99 {p99:.2f}× none")
            continue
        if c.depth < 2:
            continue
        if c.comings_and_goings:
            if c.depth == 2:
                ok = r.summary.p99 <= P99_TARGET
                out[k] = (f"p99 ≤ {P99_TARGET * 1e3:g} ms", "ok" if ok else "MISSED")
            continue
        base = None if r.twin is None else r.twin.p50
        if base is None and c.name in firsts:
            base = firsts[c.name].summary.p50
        if not base:
            continue
        ratio = r.summary.p50 / base
        if c.depth == 2:
            ok = ratio <= NESTED_RATIO_TARGET
            verdict = "ok" if ok else "MISSED"
            out[k] = (f"p50 ≤ {NESTED_RATIO_TARGET:g}× depth 1", f"{verdict} ({ratio:.2f}×)")
        else:
            out[k] = ("—", f"{ratio:.2f}× depth 1")
    return out


@contextmanager
def one_core() -> Iterator[str]:
    """Pin the process to one core for the block (Linux); yields what was done."""
    getter = getattr(os, "sched_getaffinity", None)
    setter = getattr(os, "sched_setaffinity", None)
    if getter is None or setter is None:
        yield "not pinned (no sched_setaffinity here)"
        return
    before = getter(0)
    core = min(before)
    setter(0, {core})
    try:
        yield f"pinned to core {core}"
    finally:
        setter(0, before)


def bench_case(case: Case, cfg: Config, progress: Callable[[str], None]) -> Row:
    rng = random.Random(cfg.seed)
    frames_n = cfg.frames_for(case)
    with tempfile.TemporaryDirectory(prefix="oro-bench-geometry-") as tmp:
        bench = make_scene(case, Path(tmp), rng)
        frames = make_frames(bench, case, cfg.warmup + frames_n + 1, rng)
        sink = MemorySink()
        sides = [(_worker(bench.scene, sink, case.depth), frames)]
        twin = twin_of(case)
        if twin is not None:  # the same frames, without what the row adds
            plain = [replace(frame, containers={}) for frame in frames]
            sides.append((_worker(bench.scene, MemorySink(), twin.depth), plain))
        progress(
            f"{case.name}: {case.agents} agents, {case.objects} objects, {case.furniture} "
            f"furniture, depth {case.depth}, {frames_n} frames"
            + ("" if twin is None else ", beside a twin")
        )
        for side, its_frames in sides:
            side.process(its_frames[0])  # the first frame: every fact is new
        worker = sides[0][0]
        churn_before = _churn(sink)
        views: list[int] = []

        def count_views(i: int) -> None:
            views.append(_views(worker))

        samples = _timed(sides, count_views, frames_n, cfg.warmup)
        churn = (_churn(sink) - churn_before) / (cfg.warmup + frames_n)
        return Row(
            case,
            Summary.of(samples[0]),
            facts=len(worker.facts.get("myself", frozenset())),
            views=max(views[cfg.warmup :]),
            churn=churn,
            triangles=bench.furniture_triangles,
            chains=len(worker.models),
            twin=Summary.of(samples[1]) if twin is not None else None,
        )


def twin_of(case: Case) -> Case | None:
    """What a row is measured against, frame by frame beside it: a deeper row where nobody's
    beliefs differ against depth 1; the row closing and opening bins against the same frames
    with none; ``None`` for the others."""
    if case.toggles_every:
        return replace(case, toggles_every=None)
    if case.depth > 1 and not case.comings_and_goings:
        return replace(case, depth=1)
    return None


def _timed(
    sides: Sequence[tuple[Worker, Sequence[Frame]]],
    after: Callable[[int], None],
    samples: int,
    warmup: int,
) -> list[list[float]]:
    """Each side's frame times, its worker taking its frames; with two sides, they take each
    frame in turn, who goes first alternating (what one warms for the other, process-wide
    caches, falls on both alike). ``after(i)`` runs after each frame, untimed for the row."""

    def side(i: int, turn: int) -> tuple[Worker, Sequence[Frame]] | None:
        order = sides if i % 2 == 0 else sides[::-1]
        return order[turn] if turn < len(order) else None

    def step(turn: int) -> Callable[[int], None]:
        def run(i: int) -> None:
            taken = side(i, turn)
            if taken is not None:
                taken[0].process(taken[1][i + 1])

        return run

    firsts, seconds, _ = time_steps([step(0), step(1), after], samples=samples, warmup=warmup)
    # the k-th timed frame is frame warmup + k: on the odd ones the sides went in reverse
    odd = [len(sides) > 1 and (warmup + k) % 2 == 1 for k in range(samples)]
    mine = [b if o else a for a, b, o in zip(firsts, seconds, odd, strict=True)]
    theirs = [a if o else b for a, b, o in zip(firsts, seconds, odd, strict=True)]
    return [mine, theirs]


def _worker(scene: Scene, sink: MemorySink, depth: int) -> Worker:
    """A worker with chains ``depth`` agents deep, every one of them knowing the room."""
    worker = Worker(scene, sink, settings=GeometrySettings(belief_depth=depth))
    worker.chains = everyone_knows_chains(scene, depth)
    return worker


def _views(worker: Worker) -> int:
    """How many distinct fact sets the present chains' models got in the last frame (a chain
    is present when each of its agents is)."""
    world = worker.world
    assert world is not None
    present = {a for a, s in world.agents.items() if s.present}
    models = [m for m in worker.models if set(chain_of(m)) <= present]
    return len({id(worker.facts[m]) for m in models if m in worker.facts})


def everyone_knows(scene: Scene) -> BeliefState:
    """Every agent present and knowing where every object is (the story's start: they have
    watched the room being set up)."""
    movable = [e.id for e in scene.entities.values() if e.movable]
    known = AgentBeliefs(
        present=True, objects=dict.fromkeys(movable, ObjectBelief()), seen=frozenset(movable)
    )
    return BeliefState(agents=dict.fromkeys(scene.agents, known))


def everyone_knows_chains(scene: Scene, depth: int) -> ChainBeliefs:
    """:func:`everyone_knows`, for every chain up to ``depth`` agents: each believes every
    object where the robot does."""
    first = everyone_knows(scene)
    known = next(iter(first.agents.values()))
    deeper = {chain: known for chain in chains_of(scene, depth) if len(chain) > 1}
    return ChainBeliefs(first=first, deeper=deeper)


def _churn(sink: MemorySink) -> int:
    return sum(len(c.added) + len(c.removed) for push in sink.pushes for c in push.values())


def run(cfg: Config, progress: Callable[[str], None]) -> list[Row]:
    return [bench_case(case, cfg, progress) for case in cfg.cases]


# --- the report ------------------------------------------------------------------------------


def render(rows: Sequence[Row], cfg: Config, elapsed: float, pinned: str) -> str:
    table = Table(
        [
            "row",
            "agents",
            "objects",
            "furniture (triangles)",
            "frames",
            "p50",
            "p99",
            "mean",
            "facts/model",
            "views",
            "depth",
            "chains",
            "changes/frame",
            "target",
            "status",
        ],
        align="lrrrrrrrrrrrrll",
    )
    nested = nested_targets(rows)
    for k, r in enumerate(rows):
        s, c = r.summary, r.case
        target, status = nested.get(
            k,
            (
                f"p50 ≤ {P50_TARGET * 1e3:g} ms, p99 ≤ {P99_TARGET * 1e3:g} ms"
                if c.checked
                else "—",
                r.status(),
            ),
        )
        table.add_row(
            c.name,
            c.agents,
            c.objects,
            f"{c.furniture} ({r.triangles:,})",
            s.n,
            format_duration(s.p50),
            format_duration(s.p99),
            format_duration(s.mean),
            f"{r.facts:,}",
            r.views,
            c.depth,
            r.chains,
            f"{r.churn:,.0f}",
            target,
            status,
        )
    mode = "quick" if cfg.quick else "full"
    lines = [
        f"oro-shoes geometry benchmark ({mode} run, {RATE_HZ:g} frames/s story; "
        f"took {elapsed:.0f} s; {pinned})",
        machine_line(["numpy", "trimesh", "embreex"]),
        reference(),
        f"caveat: wall-clock timings on a shared {os.cpu_count() or '?'}-core machine are "
        "noisy; compare medians across runs, not single numbers. status: ok when p50 and p99 "
        "both meet the target. GC paused in timed loops.",
        "",
        table.render(),
        "",
        "notes: one frame = Worker.process: check + apply the frame, Algorithm 2 for every agent,",
        "  every present agent's facts from its own view, diff, push into a MemorySink.",
        "  agents include the robot; every head turns every frame, and every object moves",
        "  (the worst case), except in the rows 'N of 200 moving': N objects move, the others",
        "  are perceived again where they are (a table where people fiddle with a few things);",
        "  those rows show the same targets, the main row stays the one they apply to.",
        "  views: the most distinct views in one frame (each computed once; the agents sharing",
        "  the robot's beliefs share its facts); facts/model: the robot's; changes/frame: facts",
        "  added + removed, summed over the models. depth: how many agents deep the chains",
        "  of beliefs go (PATRICK~BOB: 2); chains: the models written (the robot's included);",
        "  at depth 1 (every row but the nested ones) Algorithm 2's agents alone. The nested",
        f"  rows' targets: where nobody's beliefs differ, depth 2's p50 ≤ {NESTED_RATIO_TARGET:g}×",
        "  depth 1's, a depth-1 twin of the worker taking each frame beside it (deeper:",
        "  the ratio alone); with one distinct belief a frame, depth 2's p99 ≤ "
        f"{P99_TARGET * 1e3:g} ms.",
        "  a bin closed or opened: every second one of the trashbins (open meshes, so what is",
        "  in them shows) is closed, or opened again: sight's caches start afresh then; its",
        "  status: its p50 and p99 over a twin's taking the same frames beside it, with none.",
        f"  distinct beliefs: a third of the humans leave in turn for {AWAY_FRAMES} frames and",
        "  come back, holding distinct beliefs about what someone moved meanwhile out of their",
        f"  sight ({MOVED_PER_FRAME} object a frame, 10-30 cm; the random walk is perception's",
        "  noise, no belief); while away they cost nothing: fewer agents are present than in",
        "  the target-size row.",
    ]
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(
        prog="python -m bench.geometry",
        description="Frame time of the geometry worker: perception in, every agent's facts out.",
    )
    parser.add_argument("--quick", action="store_true", help="a few frames a row (seconds)")
    parser.add_argument(
        "--only", metavar="TEXT", help="only the rows whose name holds TEXT ('nested')"
    )
    args = parser.parse_args(argv)
    cfg = Config.quick_config() if args.quick else Config()
    if args.only:
        cfg = replace(cfg, cases=tuple(c for c in cfg.cases if args.only in c.name))
    return cfg


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    with one_core() as pinned:
        rows = run(cfg, progress)
    print(render(rows, cfg, time.perf_counter() - started, pinned), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
