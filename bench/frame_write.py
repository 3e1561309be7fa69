"""The knowledge base's write path alone: a story's frames, already computed, pushed into it.

Run ``python -m bench.frame_write [--frames N] [--store durable|memory] [--case NAME]
[--depth N]`` (pinned: ``taskset -c 1 python -m bench.frame_write``; ``--depth``: how many agents
deep the chains of beliefs go, 1 by default: one model per agent, as the issue's targets are
set). It runs the geometry worker over one
of :mod:`bench.geometry`'s stories into a :class:`~geometry.sinks.MemorySink` first (not timed),
then replays the pushes it recorded into a fresh knowledge base through the embedded worker's
sink (:class:`~api.geometry_sink.KnowledgeBaseSink`), with a subscriber per model on
``?s ?p ?o`` (``new_matches``, its callback making the websocket's message), and times each
push: what :mod:`bench.pipeline` calls the knowledge base's time, without the server around it
(the collector set as ``oro serve`` sets it).
It prints one table: per frame p50 / p99 / mean, per fact change, and the process's CPU time per
frame (every thread's: the store's too), which a busy machine disturbs less.

``--dump FILE`` writes, frame after frame, what every model holds (asserted and inferred apart,
as digests of their sorted N-Triples lines), the events in delivery order, and at the end every
model's history and every graph of the store, reopened (gzip JSON); ``--check FILE`` runs the
same and compares: ``differing 0`` when everything is the same. Exit status 1 when it differs.
``--profile FILE`` profiles the timed pushes (cProfile, pstats).
To dump an earlier version's, run this file from that tree, whose code it then imports:
``cd OTHER && PYTHONPATH=OTHER python -c "import runpy, sys; sys.argv[1:] = ['--dump', 'F'];
runpy.run_path('THIS/bench/frame_write.py', run_name='__main__')"``.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import gzip
import hashlib
import json
import random
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, Final, TextIO

from api import terms
from api.geometry_sink import KnowledgeBaseSink
from api.settings import ServerSettings
from bench._table import Summary, Table, format_duration, machine_line, reference
from bench.geometry import CASES, MAIN, everyone_knows_chains, make_frames, make_scene
from geometry.settings import GeometrySettings
from geometry.sinks import MemorySink
from geometry.types import FactChanges
from geometry.worker import Worker
from oro_server.events import Event
from oro_server.history import Entry, decode_timeline
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
from oro_server.store import asserted_graph, history_graph, inferred_graph

PATTERN: Final = "?s ?p ?o"
WARMUP: Final = 10


def _digest(lines: Sequence[str]) -> str:
    return hashlib.sha256("\n".join(sorted(lines)).encode()).hexdigest()[:16]


def _lines(triples: Any) -> list[str]:
    return [f"{s} {p} {o} ." for s, p, o in triples]


def _entry_lines(entries: Sequence[Entry]) -> list[str]:
    return [f"{e.revision} {e.kind.value} {e.expires_at} {_lines([e.triple])[0]}" for e in entries]


def record_pushes(
    case_name: str, frames: int, seed: int, depth: int = 1
) -> list[dict[str, FactChanges]]:
    """The worker's pushes over the story's first frame and ``frames`` more, its chains of
    beliefs ``depth`` agents deep (1: one model per agent)."""
    case = next(c for c in (MAIN, *CASES) if c.name == case_name)
    rng = random.Random(seed)
    with tempfile.TemporaryDirectory(prefix="oro-bench-frame-write-") as tmp:
        bench = make_scene(case, Path(tmp), rng)
        story = make_frames(bench, case, frames + 1, rng)
        sink = MemorySink()
        worker = Worker(bench.scene, sink, settings=GeometrySettings(belief_depth=depth))
        worker.chains = everyone_knows_chains(bench.scene, depth)
        for frame in story:
            before = len(sink.pushes)
            worker.process(frame)
            if len(sink.pushes) == before:
                sink.pushes.append({})
        return sink.pushes


class Recorder:
    """The events as the websocket would send them, and their order."""

    def __init__(self) -> None:
        self.messages: list[dict[str, Any]] = []

    def deliver(self, event: Event) -> None:
        self.messages.append(
            {
                "model": event.model,
                "revision": event.revision,
                "trigger": event.trigger.value,
                "bindings": [terms.binding(b) for b in event.bindings],
            }
        )


def state_of(kb: KnowledgeBase) -> dict[str, list[str]]:
    """Per model: the digest of its asserted facts and of its inferred ones."""
    out = {}
    for model in kb.models():
        asserted = kb.facts(model=model, inferred=False)
        every = kb.facts(model=model)
        held = set(asserted)
        inferred = [t for t in every if t not in held]
        out[model] = [
            f"{len(asserted)}:{_digest(_lines(asserted))}",
            f"{len(inferred)}:{_digest(_lines(inferred))}",
        ]
    return out


def final_state(kb: KnowledgeBase, data_dir: Path | None) -> dict[str, Any]:
    """Every model's history, and the store's graphs as a reopened knowledge base sees them."""
    out: dict[str, Any] = {"revision": kb.revision, "history": {}, "store": {}}
    for model in kb.models():
        entries = kb.history(model=model)
        lines = _entry_lines(entries)
        out["history"][model] = f"{len(lines)}:{_digest(lines)}"
    store = kb._store  # the bench reads the store's graphs directly
    for model in kb.models():
        for graph in (asserted_graph(model), inferred_graph(model)):
            lines = _lines(store.triples(graph))
            out["store"][graph.value] = f"{len(lines)}:{_digest(lines)}"
        # the store's history as a reopened store reads it (its times differ from run to run)
        decoded = decode_timeline(store.triples(history_graph(model))).entries()
        lines = _entry_lines(decoded)
        out["store"][history_graph(model).value] = f"{len(lines)}:{_digest(lines)}"
    return out


def render(
    args: argparse.Namespace,
    times: Sequence[float],
    cpu: Sequence[float],
    changes: Sequence[int],
    out: TextIO,
) -> None:
    """The table: the pushes' wall and CPU times."""
    frame = Summary.of(times)
    per_change = [t / max(1, n) for t, n in zip(times, changes, strict=True)]
    change = Summary.of(per_change)
    print(machine_line(["pyoxigraph"]), file=out)
    print(f"reference: {reference()}", file=out)
    columns = ["row", "frames", "changes/frame", "p50", "p99", "mean", "per change p50"]
    columns += ["CPU p50", "CPU mean"]
    table = Table(columns, "lrrrrrrrr")
    cpu_summary = Summary.of(cpu)
    table.add_row(
        f"{args.case}, depth {args.depth}, {args.store}",
        str(len(times)),
        f"{sum(changes) / len(changes):.0f}",
        format_duration(frame.p50),
        format_duration(frame.p99),
        format_duration(frame.mean),
        format_duration(change.p50),
        format_duration(cpu_summary.p50),
        format_duration(cpu_summary.mean),
    )
    print(table.render(), file=out)


def _settings(args: argparse.Namespace, data_dir: Path | None) -> CoreSettings:
    settings = CoreSettings(data_dir=data_dir, belief_depth=args.depth)
    if args.flush_every is not None:
        settings = replace(settings, store_flush_every_commits=args.flush_every)
    if args.flush_every_quads is not None:
        settings = replace(settings, store_flush_every_quads=args.flush_every_quads or None)
    return settings


class Timings:
    """Each timed push's wall and CPU time and fact changes; the profile of them, if asked."""

    def __init__(self, profile: bool) -> None:
        self.times: list[float] = []
        self.cpu: list[float] = []
        self.changes: list[int] = []
        self.profile = cProfile.Profile() if profile else None


def _frame_record(kb: KnowledgeBase, events: Sequence[dict[str, Any]]) -> dict[str, Any]:
    return {
        "state": state_of(kb),
        "events": _digest([json.dumps(e, sort_keys=True) for e in events]) + f":{len(events)}",
        "order": [[e["model"], e["revision"]] for e in events],
    }


def replay(
    kb: KnowledgeBase,
    pushes: Sequence[dict[str, FactChanges]],
    timings: Timings,
    checking: bool,
) -> list[dict[str, Any]]:
    """Push every frame after the first (already pushed) into ``kb``, timing those after the
    warm-up; what every frame did when ``checking``."""
    sink = KnowledgeBaseSink(kb)
    recorder = Recorder()
    sink.push(pushes[0])
    for model in kb.models():
        kb.subscribe([PATTERN], recorder.deliver, models=model)
    print("first push done, subscribed", file=sys.stderr, flush=True)
    # the collector as `oro serve` runs it
    gc.collect()
    gc.freeze()
    gc.set_threshold(*ServerSettings().gc_thresholds)
    frames: list[dict[str, Any]] = []
    profile = timings.profile
    for i, push in enumerate(pushes[1:]):
        before = len(recorder.messages)
        timed = i >= WARMUP
        if profile is not None and timed:
            profile.enable()
        start, cpu_start = time.perf_counter(), time.process_time()
        sink.push(push)
        elapsed = time.perf_counter() - start
        cpu = time.process_time() - cpu_start
        if profile is not None:
            profile.disable()
        if timed:
            timings.times.append(elapsed)
            timings.cpu.append(cpu)
            timings.changes.append(sum(len(c.added) + len(c.removed) for c in push.values()))
        if checking:
            frames.append(_frame_record(kb, recorder.messages[before:]))
    return frames


def run(args: argparse.Namespace, out: TextIO) -> int:
    t0 = time.perf_counter()
    pushes = record_pushes(args.case, WARMUP + args.frames, args.seed, args.depth)
    print(f"{len(pushes)} pushes recorded in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    checking = args.dump is not None or args.check is not None
    timings = Timings(args.profile is not None)
    with tempfile.TemporaryDirectory(prefix="oro-bench-frame-write-kb-") as tmp:
        data_dir = Path(tmp) / "kb" if args.store == "durable" else None
        kb = KnowledgeBase(_settings(args, data_dir))
        record: dict[str, Any] = {"frames": replay(kb, pushes, timings, checking)}
        if checking:
            record["final"] = final_state(kb, data_dir)
        kb.close()
        if checking and data_dir is not None:
            with KnowledgeBase(_settings(args, data_dir)) as again:
                record["reopened"] = state_of(again)
                record["reopened_final"] = final_state(again, data_dir)
    render(args, timings.times, timings.cpu, timings.changes, out)
    if timings.profile is not None:
        timings.profile.dump_stats(args.profile)
        print(f"profile of the timed pushes written to {args.profile} (pstats)", file=out)
    if args.dump is not None:
        with gzip.open(args.dump, "wt", encoding="utf-8") as f:
            json.dump(record, f)
        print(f"dumped to {args.dump}", file=out)
    if args.check is not None:
        with gzip.open(args.check, "rt", encoding="utf-8") as f:
            baseline = json.load(f)
        return _compare(baseline, record, out)
    return 0


def _compare(before: Mapping[str, Any], after: Mapping[str, Any], out: TextIO) -> int:
    differing = 0
    for i, (a, b) in enumerate(zip(before["frames"], after["frames"], strict=True)):
        if a != b:
            if differing < 3:
                for key in a:
                    if a[key] != b[key]:
                        print(f"frame {i}: {key} differs: {a[key]} != {b[key]}", file=out)
            differing += 1
    for key in ("final", "reopened", "reopened_final"):
        if before.get(key) != after.get(key):
            differing += 1
            a, b = before.get(key) or {}, after.get(key) or {}
            shown = {k: (a.get(k), b.get(k)) for k in a.keys() | b.keys() if a.get(k) != b.get(k)}
            print(f"{key} differs: {shown}", file=out)
    print(f"frames compared {len(after['frames'])}, differing {differing}", file=out)
    return 1 if differing else 0


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bench.frame_write",
        description="A story's pushes replayed into a knowledge base, each timed.",
    )
    parser.add_argument("--frames", type=int, default=60, help="timed frames (after a warm-up)")
    parser.add_argument("--store", choices=("durable", "memory"), default="durable")
    parser.add_argument("--case", default=MAIN.name, help="one of bench.geometry's stories")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--depth", type=int, default=1, help="how many agents deep the chains of beliefs go"
    )
    parser.add_argument(
        "--flush-every", type=int, help="the store's flush_every_commits (default: the setting's)"
    )
    parser.add_argument(
        "--flush-every-quads", type=int, help="the store's flush_every_quads (0: none)"
    )
    parser.add_argument(
        "--profile", type=Path, help="profile the timed pushes (cProfile) into FILE (pstats)"
    )
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--dump", type=Path, help="write what every frame did to FILE")
    group.add_argument("--check", type=Path, help="compare with what FILE holds")
    args = parser.parse_args(argv)
    return run(args, out or sys.stdout)


if __name__ == "__main__":
    sys.exit(main())
