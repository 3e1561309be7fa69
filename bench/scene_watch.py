"""What the scene watch costs the worker per frame: the trail of believed poses and the moment
kept for the timeline (:class:`api.scene_watch.SceneWatch`), at the target size with chains
two agents deep.

    taskset -c 1 python -m bench.scene_watch [--frames N]

Each row's story is run once through a real :class:`~geometry.worker.Worker` (its own time is
not counted); then each frame's state is folded in two ways, in turn frame by frame: "every
pair" walks every (believer, object) pair of the frame, the baseline a watch that reads every
belief each frame costs (:func:`walk_every_pair`), "what changed" is the watch itself. Both must
give the same lacks of belief, or the bench stops. The table gives the mean and the 99th
percentile per frame, with the machine's speed reference line.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from api.scene_watch import SceneWatch
from bench._table import Summary, reference
from bench.geometry import MAIN, Case, _worker, make_frames, make_scene, one_core
from contracts.chains import Chain
from geometry.belief_trail import believers, movable_objects, unknown_pairs
from geometry.nested_beliefs import ChainBeliefs
from geometry.sinks import MemorySink
from geometry.types import AgentBeliefs, BeliefState, Pose, Scene, World
from geometry.worker import Worker

CASES = (
    Case("target size, depth 2, every object moving", 10, 200, 20, depth=2),
    Case("target size, depth 2, 20 of 200 moving", 10, 200, 20, moving=20, depth=2),
    Case(
        "target size, depth 2, comings and goings",
        10,
        200,
        20,
        comings_and_goings=True,
        moving=20,
        depth=2,
    ),
)
assert all(case.agents == MAIN.agents and case.objects == MAIN.objects for case in CASES)

State = tuple[BeliefState, World, Mapping[Chain, AgentBeliefs]]


def walk_every_pair(
    last: dict[tuple[Chain, str], Pose], state: State, scene: Scene
) -> dict[tuple[Chain, str], Pose]:
    """One frame folded by walking every (believer, object) pair, twice: the last pose believed
    of each, then the unknown pairs at theirs."""
    beliefs, world, deeper = state
    poses = world.objects
    movable = movable_objects(scene)
    for chain, held in believers(beliefs, scene, deeper):
        for obj in movable:
            if not chain:
                pose = poses.get(obj)
            else:
                belief = None if held is None else held.objects.get(obj)
                if belief is None or not belief.position_known:
                    continue
                pose = belief.distinct_position
                if pose is None:
                    pose = poses.get(obj)
            if pose is not None:
                last[chain, obj] = pose
    return {
        pair: last[pair] for pair in unknown_pairs(beliefs, world, scene, deeper) if pair in last
    }


@dataclass(frozen=True, slots=True)
class Row:
    case: Case
    chains: int
    every_pair: list[float]
    what_changed: list[float]


def _states(case: Case, frames: int, seed: int) -> tuple[Worker, list[State]]:
    rng = random.Random(seed)
    with tempfile.TemporaryDirectory(prefix="oro-bench-watch-") as tmp:
        bench = make_scene(case, Path(tmp), rng)
        story = make_frames(bench, case, frames, rng)
        worker = _worker(bench.scene, MemorySink(), case.depth)
        states: list[State] = []
        for frame in story:
            worker.process(frame)
            assert worker.world is not None
            states.append((worker.beliefs, worker.world, worker.chains.deeper))
    return worker, states


def bench_case(case: Case, frames: int, seed: int) -> Row:
    worker, states = _states(case, frames, seed)
    watch = SceneWatch()
    last: dict[tuple[Chain, str], Pose] = {}
    every: list[float] = []
    changed: list[float] = []
    for beliefs, world, deeper in states:
        start = time.perf_counter()
        walked = walk_every_pair(last, (beliefs, world, deeper), worker.scene)
        every.append(time.perf_counter() - start)
        worker.world = world
        worker.chains = ChainBeliefs(first=beliefs, deeper=deeper)
        start = time.perf_counter()
        watch.observe(worker)
        changed.append(time.perf_counter() - start)
        if dict(watch.moments()[-1].unknown_last) != walked:
            raise SystemExit(f"{case.name}: the watch and the walk differ at t={world.time}")
    return Row(case, len(worker.models), every[1:], changed[1:])


def _ms(samples: Sequence[float]) -> str:
    summary = Summary.of(samples)
    return f"{summary.mean * 1e3:.2f} / {summary.p99 * 1e3:.2f}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60, help="frames per row (default 60)")
    args = parser.parse_args(argv)
    with one_core() as pinned:
        rows = []
        for case in CASES:
            print(f"{case.name} ...", file=sys.stderr, flush=True)
            rows.append(bench_case(case, args.frames, seed=1))
        ref = reference()
    print(f"scene watch per frame, mean / p99 ms ({args.frames} frames a row; {pinned})")
    print()
    print("| row | chains | every pair | what changed | ratio |")
    print("|---|---:|---:|---:|---:|")
    for row in rows:
        ratio = statistics.fmean(row.every_pair) / statistics.fmean(row.what_changed)
        print(
            f"| {row.case.name} | {row.chains} | {_ms(row.every_pair)} | "
            f"{_ms(row.what_changed)} | {ratio:.1f}x |"
        )
    print()
    print(ref)
    return 0


if __name__ == "__main__":
    sys.exit(main())
