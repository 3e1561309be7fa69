"""The geometry worker, this tree against another, frame by frame in one run: a paired A/B.

Run ``taskset -c 1 python -m bench.paired_geometry OTHER [--rounds N] [--per-turn K]``,
``OTHER`` a checkout of another version (with its compiled kernels built in place:
``python setup.py build_ext --inplace``), or a git revision of this repository (``main``):
that one is checked out into a temporary worktree, its kernels built there, and the worktree
removed at the end (:func:`checkout`). For each story of :mod:`bench.geometry` two processes
are started, one per tree (``PYTHONPATH`` set to it), each with the story's scene and frames made
from the same seed. They then take turns, ``K`` frames each, for ``N`` rounds (the order
alternating every round), and each reports the thread time its frames took. Because the two
sides run side by side, a drift of the machine's speed falls on both: the paired ratio (this
tree's time over the other's, round by round) is the figure to quote, with its spread.

Each side runs its tree's own :class:`~geometry.worker.Worker` into a ``MemorySink``, as
:mod:`bench.geometry` does: the story's chains of beliefs as deep as its row's (every story
here is 1 agent deep, Algorithm 2's agents alone), every agent knowing the room at the start.
Only names both trees have are used (``bench.geometry``'s ``MAIN``, ``CASES``, ``make_scene``,
``make_frames``, ``everyone_knows``, and ``geometry.settings.GeometrySettings``,
``geometry.sinks.MemorySink``, ``geometry.worker.Worker``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path
from typing import Final, TextIO

from bench._table import Table, machine_line, reference

HERE: Final = Path(__file__).resolve().parent.parent

#: the stories compared, by their name in ``bench.geometry``
STORIES: Final = (
    "the paper's size",
    "target size",
    "distinct beliefs",
    "target size, 20 of 200 moving",
)

#: one side: set up a story, then on each line of stdin run the next frames and print their
#: thread time per frame (ms); argv: story name, frames per turn, rounds
SIDE: Final = """
import gc, random, sys, tempfile, time
from pathlib import Path
from bench.geometry import CASES, MAIN, everyone_knows, make_frames, make_scene
from geometry.settings import GeometrySettings
from geometry.sinks import MemorySink
from geometry.worker import Worker
name, per, rounds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
case = next(c for c in (MAIN, *CASES) if c.name == name and c.depth == 1)
rng = random.Random(1)
bench = make_scene(case, Path(tempfile.mkdtemp()), rng)
frames = make_frames(bench, case, per * rounds + 1, rng)
# the row's depth (the default settings' chains go deeper, each deeper one then starting
# with no beliefs: another story, with a view of its own per chain)
worker = Worker(bench.scene, MemorySink(), settings=GeometrySettings(belief_depth=case.depth))
worker.beliefs = everyone_knows(bench.scene)
worker.process(frames[0])
print("ready", flush=True)
k = 1
for _ in sys.stdin:
    gc.disable()
    start = time.thread_time()
    for frame in frames[k:k + per]:
        worker.process(frame)
    took = time.thread_time() - start
    gc.enable()
    k += per
    print(f"{took * 1e3 / per:.4f}", flush=True)
"""


@dataclass(frozen=True)
class Pair:
    story: str
    other: list[float]
    this: list[float]

    @property
    def ratios(self) -> list[float]:
        return [b / a for a, b in zip(self.other, self.this, strict=True)]


class Side:
    """One tree's process for one story."""

    def __init__(self, tree: Path, story: str, per: int, rounds: int) -> None:
        env = {**os.environ, "PYTHONPATH": str(tree)}
        self.process = subprocess.Popen(
            [sys.executable, "-c", SIDE, story, str(per), str(rounds)],
            cwd=tree,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        ready = self._line()
        if ready != "ready":
            raise RuntimeError(f"{tree}: the side for {story!r} did not start ({ready!r})")

    def _line(self) -> str:
        assert self.process.stdout is not None
        return self.process.stdout.readline().strip()

    def turn(self) -> float:
        assert self.process.stdin is not None
        self.process.stdin.write("go\n")
        self.process.stdin.flush()
        return float(self._line())

    def close(self) -> None:
        assert self.process.stdin is not None
        self.process.stdin.close()
        self.process.wait()


def compare(other: Path, story: str, per: int, rounds: int) -> Pair:
    a, b = Side(other, story, per, rounds), Side(HERE, story, per, rounds)
    times: dict[Side, list[float]] = {a: [], b: []}
    try:
        for r in range(rounds):
            for side in (a, b) if r % 2 == 0 else (b, a):
                times[side].append(side.turn())
    finally:
        a.close()
        b.close()
    return Pair(story, times[a], times[b])


class CheckoutError(RuntimeError):
    """A revision could not be checked out, or its kernels not built (the git or build
    output says why)."""


@contextlib.contextmanager
def checkout(other: str) -> Iterator[Path]:
    """The tree to compare with: ``other`` itself if it is a directory; else ``other`` as a
    git revision of this repository, checked out (detached) into a temporary worktree with its
    compiled kernels built in place, removed when the block ends.

    :raises CheckoutError: not a revision git knows, or its kernels fail to build (this tree's
        are compiled: the two sides would not cast with the same kernels)
    """
    if Path(other).is_dir():
        yield Path(other).resolve()
        return
    with tempfile.TemporaryDirectory(prefix="oro-paired-") as parent:
        tree = Path(parent) / "tree"
        added = _run(["git", "-C", str(HERE), "worktree", "add", "--detach", str(tree), other])
        if added.returncode != 0:
            raise CheckoutError(f"{other!r}: not a directory nor a revision: {added.stderr}")
        try:
            built = _run([sys.executable, "setup.py", "-q", "build_ext", "--inplace"], cwd=tree)
            if built.returncode != 0 or (_compiled(HERE) and not _compiled(tree)):
                # (an optional extension that fails to build leaves the exit status 0)
                raise CheckoutError(f"{other!r}: its kernels did not build: {built.stderr}")
            yield tree
        finally:
            _run(["git", "-C", str(HERE), "worktree", "remove", "--force", str(tree)])


def _compiled(tree: Path) -> bool:
    """Whether a tree has its compiled sight kernels built in place."""
    sight = tree / "geometry" / "sight"
    return any((sight / f"_kernels{suffix}").exists() for suffix in EXTENSION_SUFFIXES)


def _run(command: list[str], cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, check=False)


def render(pairs: Sequence[Pair], other: Path | str, per: int, rounds: int) -> str:
    table = Table(
        ["story", "turns", "other p50 (min)", "this p50 (min)", "ratio p50", "ratio IQR"],
        "lrrrrr",
    )
    for pair in pairs:
        q1, _, q3 = statistics.quantiles(pair.ratios, n=4)
        table.add_row(
            pair.story,
            f"{rounds} x {per}",
            f"{statistics.median(pair.other):.2f} ms ({min(pair.other):.2f})",
            f"{statistics.median(pair.this):.2f} ms ({min(pair.this):.2f})",
            f"{statistics.median(pair.ratios):.3f}",
            f"{q1:.3f}-{q3:.3f}",
        )
    return "\n".join(
        [
            f"oro-shoes geometry A/B: this tree ({HERE}) against {other}",
            machine_line(["numpy", "embreex"]),
            reference(),
            "thread time per frame; ratio = this / other, round by round (below 1: this is faster)",
            "",
            table.render(),
        ]
    )


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.paired_geometry")
    parser.add_argument("other", help="the other source tree, or a git revision (main)")
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--per-turn", type=int, default=3)
    parser.add_argument("--only", metavar="TEXT", help="only the stories whose name holds TEXT")
    args = parser.parse_args(argv)
    stories = [s for s in STORIES if args.only is None or args.only in s]
    if not stories:
        parser.error(f"--only {args.only!r}: no story holds it (stories: {', '.join(STORIES)})")
    pairs = []
    with checkout(args.other) as tree:
        for story in stories:
            print(f"comparing {story} ...", file=sys.stderr, flush=True)
            pairs.append(compare(tree, story, args.per_turn, args.rounds))
    print(render(pairs, args.other, args.per_turn, args.rounds), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
