"""The geometry worker's facts, frame for frame: written down once, compared after a change.

Run ``python -m bench.equivalence dump FILE [--quick]`` to run the stories below and write, for
every story, every frame and every model, what the frame changed (the facts added and removed,
sorted) and a digest of what the model holds after it, to ``FILE`` (gzip JSON). Run
``python -m bench.equivalence check FILE [--quick]`` to run the same stories again and compare:
one table row per story (frames, models, facts compared, frames differing) and, for the first
differing frame of each story, the facts only before (in the file) and only after (this run).
Exit status: 0 when every story is equal, 1 when one differs, 2 when the file cannot be
compared (not one of these files, or written in the other mode).

The stories, each from a fixed seed or a fixed file, into a :class:`MemorySink`:

- the four bench stories of :mod:`bench.geometry` (``target size``, ``distinct beliefs``,
  ``the paper's size``, ``target size, 20 of 200 moving``): its scene and its frames, every
  agent knowing the room at the start, :data:`BENCH_FRAMES` frames each
  (:data:`QUICK_BENCH_FRAMES` with ``--quick``);
- every shipped scenario (``geometry/scenarios/*.yaml``) replayed, once with each belief
  algorithm;
- scenario mode's simulated actions (:class:`Simulation`) on the paper's Fig. 1, with each
  belief algorithm: its story up to Patrick's return, then the robot tells Patrick where the
  white box is, and Patrick goes to it, picks it and throws it into the trashbin.

Each story also records the scene's static facts (what every model holds whatever happens).

``--depth N`` runs the workers with chains of beliefs ``N`` agents deep
(``GeometrySettings.belief_depth``; default 1, the first-order beliefs alone) and records the
first-order models only (``myself`` and each agent's): a file dumped at depth 1 then checks that
deeper chains leave the first-order facts as they were.

A frame's record holds, per model with changes, the sorted added and removed facts; and, per
model of the worker, how many facts it holds and the SHA-256 of their sorted texts (one a line).
The held facts of the first differing frame are rebuilt from the changes, on both sides.

Everything of the geometry package this script uses is imported in one block below, and every
fact becomes text through :func:`fact_text` alone: adapting the script to a reorganised package
touches those two places, and the file written before stays comparable.
"""

from __future__ import annotations

import argparse
import gzip
import hashlib
import json
import random
import sys
import tempfile
import time
from collections.abc import Callable, Collection, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, TextIO

from bench._table import Table, machine_line, reference
from bench.geometry import MAIN, Case, everyone_knows, make_frames, make_scene

# --- the geometry side: every import of it, here ---------------------------------------------
from contracts.facts import ModelFact
from contracts.facts import fact_text as contracts_fact_text
from geometry.beliefs import Algorithm
from geometry.relations.perspective import static_facts
from geometry.scenario.loader import SCENARIOS_DIR, Scenario, load_scenario
from geometry.settings import GeometrySettings
from geometry.simulation.actions import ActionKind, ActionRequest
from geometry.simulation.scenario_mode import Simulation
from geometry.sinks import MemorySink
from geometry.types import Frame, Scene
from geometry.worker import Worker

Fact = ModelFact


def fact_text(fact: Fact) -> str:
    """A fact as the text the file holds: ``"W_BOX isOn TABLE"``."""
    return contracts_fact_text(fact)


# ---------------------------------------------------------------------------------------------

FORMAT: Final = "oro-equivalence/1"
#: frames per bench story (the first places everything), and with ``--quick``
BENCH_FRAMES: Final = 61
QUICK_BENCH_FRAMES: Final = 3
#: the bench stories' seed (``bench.geometry``'s default)
SEED: Final = 1
BENCH_CASES: Final = (
    MAIN,
    Case("distinct beliefs", 10, 200, 20, comings_and_goings=True),
    Case("the paper's size", 3, 5, 3),
    Case("target size, 20 of 200 moving", 10, 200, 20, moving=20),
)
#: the scenario mode story: the shipped scenario, and the step after which the actions start
ACTIONS_SCENARIO: Final = "paper-fig1"
ACTIONS_AFTER_STEP: Final = "c_patrick_back"
#: at most this many facts shown per list for a differing frame
SHOWN_FACTS: Final = 20


# --- what is recorded ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Change:
    """What one frame changed in one model, as texts, sorted."""

    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Held:
    """What one model holds after a frame: how many facts, and their digest."""

    count: int
    digest: str


@dataclass(frozen=True, slots=True)
class FrameRecord:
    #: what the frame was: the scenario's step, the action, or the bench frame's number
    label: str
    time: float | None
    #: per model with changes
    changes: Mapping[str, Change]
    #: per model of the worker
    held: Mapping[str, Held]


@dataclass(slots=True)
class Story:
    name: str
    models: tuple[str, ...]
    static: tuple[str, ...]
    frames: list[FrameRecord] = field(default_factory=list)


def digest(texts: Iterable[str]) -> str:
    """The SHA-256 of the texts, sorted, one a line."""
    return hashlib.sha256("\n".join(sorted(texts)).encode()).hexdigest()


class Recorder:
    """A worker pushing into a :class:`MemorySink`, and what each frame did to its models."""

    def __init__(self, name: str, worker: Worker, sink: MemorySink, scene: Scene) -> None:
        self.worker = worker
        self.sink = sink
        self.story = Story(
            name,
            tuple(m for m in worker.models if "~" not in m),  # the first-order models
            tuple(sorted(fact_text(f) for f in static_facts(scene))),
        )

    def record(self, label: str, time: float | None, pushes_before: int) -> None:
        """After one frame (or tell): the push it made, if any, and what each model holds."""
        changes: dict[str, Change] = {}
        for push in self.sink.pushes[pushes_before:]:
            for model, change in push.items():
                if change and model in self.story.models:
                    changes[model] = Change(
                        tuple(sorted(fact_text(f) for f in change.added)),
                        tuple(sorted(fact_text(f) for f in change.removed)),
                    )
        held: dict[str, Held] = {}
        for model in self.story.models:
            texts = [fact_text(f) for f in self.sink.models.get(model, ())]
            held[model] = Held(len(texts), digest(texts))
        self.story.frames.append(FrameRecord(label, time, changes, held))

    def process(self, label: str, frame: Frame) -> None:
        before = len(self.sink.pushes)
        self.worker.process(frame)
        self.record(label, frame.time, before)


# --- the stories -----------------------------------------------------------------------------


def bench_story(case: Case, frames: int, depth: int = 1) -> Story:
    """One of :mod:`bench.geometry`'s stories, as its benchmark runs it."""
    rng = random.Random(SEED)
    with tempfile.TemporaryDirectory(prefix="oro-equivalence-") as tmp:
        bench = make_scene(case, Path(tmp), rng)
        story = make_frames(bench, case, frames, rng)
        sink = MemorySink()
        worker = Worker(bench.scene, sink, settings=GeometrySettings(belief_depth=depth))
        worker.beliefs = everyone_knows(bench.scene)
        recorder = Recorder(f"bench: {case.name}", worker, sink, bench.scene)
        for n, frame in enumerate(story):
            recorder.process(f"frame {n}", frame)
    return recorder.story


def _steps(scenario: Scenario) -> Iterator[tuple[str, Frame]]:
    for step in scenario.steps:
        for n, frame in enumerate(step.frames):
            yield f"{step.name}[{n}]", frame


def scenario_story(path: Path, algorithm: Algorithm, depth: int = 1) -> Story:
    """A scenario file replayed through a worker (as :func:`geometry.replay.replay` does)."""
    scenario = load_scenario(path)
    sink = MemorySink()
    settings = GeometrySettings(belief_depth=depth)
    worker = Worker(scenario.scene, sink, settings=settings, algorithm=algorithm)
    recorder = Recorder(f"scenario: {path.stem}, {algorithm.value}", worker, sink, scenario.scene)
    for label, frame in _steps(scenario):
        recorder.process(label, frame)
    return recorder.story


def actions_story(algorithm: Algorithm, depth: int = 1) -> Story:
    """Scenario mode on Fig. 1: its story up to Patrick's return, a tell, and three actions."""
    scenario = load_scenario(SCENARIOS_DIR / f"{ACTIONS_SCENARIO}.yaml")
    sink = MemorySink()
    settings = GeometrySettings(belief_depth=depth)
    worker = Worker(scenario.scene, sink, settings=settings, algorithm=algorithm)
    simulation = Simulation.of(worker)
    name = f"actions: {ACTIONS_SCENARIO}, {algorithm.value}"
    recorder = Recorder(name, worker, sink, scenario.scene)
    label = ""

    def apply(frame: Frame) -> None:
        recorder.process(label, frame)
        simulation.observe(worker, frame)

    for step in scenario.steps:
        for n, frame in enumerate(step.frames):
            label = f"{step.name}[{n}]"
            apply(frame)
        if step.name == ACTIONS_AFTER_STEP:
            break
    before = len(sink.pushes)
    worker.tell("PATRICK", "W_BOX")
    simulation.told("PATRICK", "W_BOX")
    recorder.record("tell PATRICK W_BOX", None, before)
    for kind, target in (
        (ActionKind.GO_TO, None),
        (ActionKind.PICK, None),
        (ActionKind.THROW, "PINK_TRASHBIN"),
    ):
        outcome = simulation.plan(worker, ActionRequest("PATRICK", kind, "W_BOX", target))
        for n, frame in enumerate(outcome.frames):
            label = f"PATRICK {kind.value} W_BOX[{n}]"
            apply(frame)
        simulation.actors = outcome.actors
    return recorder.story


def scenario_files() -> list[Path]:
    return sorted(SCENARIOS_DIR.glob("*.yaml"))


def stories(quick: bool, progress: Callable[[str], None], depth: int = 1) -> Iterator[Story]:
    """Every story, in a fixed order (the workers' chains ``depth`` agents deep)."""
    frames = QUICK_BENCH_FRAMES if quick else BENCH_FRAMES
    for case in BENCH_CASES:
        progress(f"bench: {case.name}, {frames} frames")
        yield bench_story(case, frames, depth)
    for path in scenario_files():
        for algorithm in Algorithm:
            progress(f"scenario: {path.stem}, {algorithm.value}")
            yield scenario_story(path, algorithm, depth)
    for algorithm in Algorithm:
        progress(f"actions: {ACTIONS_SCENARIO}, {algorithm.value}")
        yield actions_story(algorithm, depth)


# --- the file --------------------------------------------------------------------------------


class UnreadableFile(ValueError):
    """The file is not one this script wrote, or was written in the other mode."""


def to_json(recorded: Sequence[Story], quick: bool) -> dict[str, object]:
    return {
        "format": FORMAT,
        "quick": quick,
        "stories": [
            {
                "name": s.name,
                "models": list(s.models),
                "static": list(s.static),
                "frames": [
                    {
                        "label": f.label,
                        "time": f.time,
                        "changes": {
                            m: {"added": list(c.added), "removed": list(c.removed)}
                            for m, c in sorted(f.changes.items())
                        },
                        "held": {m: [h.count, h.digest] for m, h in sorted(f.held.items())},
                    }
                    for f in s.frames
                ],
            }
            for s in recorded
        ],
    }


def from_json(data: object, quick: bool) -> list[Story]:
    """The stories of a file's JSON (:class:`UnreadableFile` if it is not one of ours)."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise UnreadableFile(f"not a {FORMAT} file")
    if data.get("quick") is not quick:
        mode = "--quick" if data.get("quick") else "full"
        raise UnreadableFile(f"the file holds a {mode} run: check it in the same mode")
    try:
        return [
            Story(
                name=s["name"],
                models=tuple(s["models"]),
                static=tuple(s["static"]),
                frames=[
                    FrameRecord(
                        label=f["label"],
                        time=f["time"],
                        changes={
                            m: Change(tuple(c["added"]), tuple(c["removed"]))
                            for m, c in f["changes"].items()
                        },
                        held={m: Held(h[0], h[1]) for m, h in f["held"].items()},
                    )
                    for f in s["frames"]
                ],
            )
            for s in data["stories"]
        ]
    except (KeyError, TypeError, IndexError) as error:
        raise UnreadableFile(f"a story is malformed: {error!r}") from error


def write(path: Path, recorded: Sequence[Story], quick: bool) -> None:
    with gzip.open(path, "wt", encoding="utf-8") as out:
        json.dump(to_json(recorded, quick), out, separators=(",", ":"))


def read(path: Path, quick: bool) -> list[Story]:
    try:
        with gzip.open(path, "rt", encoding="utf-8") as source:
            data = json.load(source)
    except (OSError, EOFError, json.JSONDecodeError) as error:
        raise UnreadableFile(f"{path}: {error}") from error
    return from_json(data, quick)


# --- comparing -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Comparison:
    name: str
    frames: int
    models: int
    #: facts added and removed, over every frame and model of this run, plus those held
    facts: int
    #: the frames that differ (label, changes, held facts), a frame only on one side included
    differing: int
    #: the first difference, described (empty when equal)
    first: tuple[str, ...] = ()

    @property
    def equal(self) -> bool:
        return self.differing == 0 and not self.first


def _held_after(frames: Sequence[FrameRecord], index: int) -> dict[str, set[str]]:
    """Each model's facts after ``frames[index]``, rebuilt from the changes."""
    held: dict[str, set[str]] = {}
    for frame in frames[: index + 1]:
        for model, change in frame.changes.items():
            facts = held.setdefault(model, set())
            facts.difference_update(change.removed)
            facts.update(change.added)
    return held


def _listed(title: str, texts: Collection[str]) -> list[str]:
    if not texts:
        return []
    shown = sorted(texts)[:SHOWN_FACTS]
    more = len(texts) - len(shown)
    lines = [f"    {title} ({len(texts)}):", *(f"      {t}" for t in shown)]
    return lines + ([f"      ... and {more} more"] if more else [])


def _first_difference(before: Story, after: Story, index: int) -> list[str]:
    lines = [f"  {after.name}: first differing frame #{index}"]
    if index >= len(before.frames) or index >= len(after.frames):
        side = "before" if index < len(before.frames) else "after"
        label = (before.frames if side == "before" else after.frames)[index].label
        return [*lines, f"    frame {label!r} only {side}"]
    b, a = before.frames[index], after.frames[index]
    if (b.label, b.time) != (a.label, a.time):
        lines.append(f"    frame before {b.label!r} at {b.time}, after {a.label!r} at {a.time}")
    held_b, held_a = _held_after(before.frames, index), _held_after(after.frames, index)
    for model in sorted(set(before.models) | set(after.models)):
        cb, ca = b.changes.get(model, Change()), a.changes.get(model, Change())
        hb, ha = held_b.get(model, set()), held_a.get(model, set())
        if cb == ca and hb == ha and b.held.get(model) == a.held.get(model):
            continue
        lines.append(f"  model {model} ({b.label}):")
        lines += _listed("held only before", hb - ha)
        lines += _listed("held only after", ha - hb)
        lines += _listed("added only before", set(cb.added) - set(ca.added))
        lines += _listed("added only after", set(ca.added) - set(cb.added))
        lines += _listed("removed only before", set(cb.removed) - set(ca.removed))
        lines += _listed("removed only after", set(ca.removed) - set(cb.removed))
        if hb == ha and b.held.get(model) != a.held.get(model):
            lines.append(f"    held digest before {b.held.get(model)}, after {a.held.get(model)}")
    return lines


def compare_story(before: Story | None, after: Story) -> Comparison:
    facts = sum(
        len(c.added) + len(c.removed) for f in after.frames for c in f.changes.values()
    ) + sum(h.count for f in after.frames for h in f.held.values())
    if before is None:
        return Comparison(
            after.name,
            len(after.frames),
            len(after.models),
            facts,
            len(after.frames),
            (f"  {after.name}: not in the file",),
        )
    differing = [
        i
        for i in range(max(len(before.frames), len(after.frames)))
        if i >= len(before.frames) or i >= len(after.frames) or before.frames[i] != after.frames[i]
    ]
    first: list[str] = []
    if before.models != after.models:
        first.append(f"  {after.name}: models before {before.models}, after {after.models}")
    if before.static != after.static:
        first.append(f"  {after.name}: static facts differ")
        first += _listed("static only before", set(before.static) - set(after.static))
        first += _listed("static only after", set(after.static) - set(before.static))
    if differing:
        first += _first_difference(before, after, differing[0])
    return Comparison(
        after.name, len(after.frames), len(after.models), facts, len(differing), tuple(first)
    )


def compare(before: Sequence[Story], after: Sequence[Story]) -> list[Comparison]:
    """Every story of this run against the file's; a story only in the file is a difference."""
    by_name = {s.name: s for s in before}
    result = [compare_story(by_name.get(s.name), s) for s in after]
    names = {s.name for s in after}
    for story in before:
        if story.name not in names:
            result.append(
                Comparison(
                    story.name,
                    len(story.frames),
                    len(story.models),
                    0,
                    len(story.frames),
                    (f"  {story.name}: only in the file",),
                )
            )
    return result


def render(comparisons: Sequence[Comparison]) -> str:
    table = Table(
        ["story", "frames", "models", "facts compared", "frames differing"], align="lrrrr"
    )
    for c in comparisons:
        table.add_row(c.name, c.frames, c.models, f"{c.facts:,}", c.differing)
    lines = [
        table.render(),
        "facts compared: the facts added and removed, and those held (by their digest), over",
        "every frame and model of this run.",
    ]
    for c in comparisons:
        if not c.equal:
            lines += ["", *c.first]
    equal = all(c.equal for c in comparisons)
    lines += ["", "equal: the same facts, frame for frame" if equal else "DIFFERENT"]
    return "\n".join(lines)


# --- the command line ------------------------------------------------------------------------


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m bench.equivalence",
        description="The geometry worker's facts, frame for frame: dump them, or check them.",
    )
    parser.add_argument("command", choices=("dump", "check"))
    parser.add_argument("file", type=Path, help="the facts file (gzip JSON)")
    parser.add_argument(
        "--quick", action="store_true", help=f"{QUICK_BENCH_FRAMES} frames per bench story"
    )
    parser.add_argument(
        "--depth",
        type=int,
        default=1,
        help="the workers' belief depth (the first-order models are recorded; default 1)",
    )
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    args = parse_args(argv)
    out = out or sys.stdout
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    path: Path = args.file
    quick: bool = args.quick
    mode = "quick" if quick else "full"
    print(f"oro-shoes facts equivalence ({mode} run, belief depth {args.depth})", file=out)
    print(machine_line(["numpy", "trimesh", "embreex"]), file=out)
    print(reference(), file=out)
    before: list[Story] | None = None
    if args.command == "check":
        try:
            before = read(path, quick)
        except UnreadableFile as error:
            print(f"cannot check {path}: {error}", file=out)
            return 2
    loaded = time.perf_counter()
    recorded = list(stories(quick, progress, args.depth))
    ran = time.perf_counter() - loaded
    if before is None:
        write(path, recorded, quick)
        frames = sum(len(s.frames) for s in recorded)
        print(
            f"wrote {path}: {len(recorded)} stories, {frames} frames, "
            f"{path.stat().st_size:,} bytes; the stories ran in {ran:.1f} s, "
            f"{time.perf_counter() - started:.1f} s in all",
            file=out,
        )
        return 0
    comparisons = compare(before, recorded)
    print(render(comparisons), file=out)
    print(
        f"read {path} in {loaded - started:.1f} s, the stories ran in {ran:.1f} s, "
        f"{time.perf_counter() - started:.1f} s in all",
        file=out,
    )
    return 0 if all(c.equal for c in comparisons) else 1


if __name__ == "__main__":
    raise SystemExit(main())
