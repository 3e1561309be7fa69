"""The find benchmark: what ``KnowledgeBase.find`` costs per result row, in process, and an A/B.

Run ``taskset -c 1 python -m bench.find [--quick] [--baseline OTHER_TREE] [--rounds N]``. For
each size (a model whose finds answer 100 and 10,000 rows; ``--quick``: 100 and 1,000) a process
per code tree (this one, and with ``--baseline`` a checkout of another version, such as
``/work/main``; ``PYTHONPATH`` set to it) builds the same model in its own in-memory knowledge
base. The processes then take turns: for each query, a batch of finds in one, the same batch in
the other (the order alternating every round), so that a drift of the machine's speed falls on
both. Each find is timed whole (parse, checks, lock, join, result rows), the garbage collector
paused, by its thread time (what the machine's other processes take is left out: the wall time
of the median find is shown beside); a row's figure is the find's time over its rows. Both
trees must give the same answers, row for row and in the same order (checked, and said in the
table; the exit status is 1 when they do not).

The model of size R: 20 tables, R boxes (``BOX_i rdf:type Box``, on a table, next to the next
box) and R chairs (``CHAIR_i rdf:type Chair``, next to a box). The queries, each R rows:

- ``?x rdf:type Container``: an inferred type (a box is a container);
- ``?x rdf:type Container . ?x isOn ?t``: the inferred type joined;
- ``?x isAt ?t . ?t rdf:type Table . * isNextTo ?x``: an inferred property (``isOn`` is an
  ``isAt``), a join on its object, and a ``*`` projected out.

Only what both trees have is used: ``KnowledgeBase(CoreSettings())``, ``add`` and ``find``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, TextIO

from bench._table import Summary, Table, format_duration, machine_line, reference

HERE: Final = Path(__file__).resolve().parent.parent
#: The target: a find's time over its rows, at the median.
TARGET_PER_ROW_S: Final = 3e-6

QUERIES: Final = (
    ("inferred type", ["?x rdf:type Container"]),
    ("inferred type, joined", ["?x rdf:type Container", "?x isOn ?t"]),
    (
        "inferred property, joined, * projected",
        ["?x isAt ?t", "?t rdf:type Table", "* isNextTo ?x"],
    ),
)

#: one side: build the model of the size given in argv, then answer commands on stdin, one a
#: line: ``time Q K`` (K finds of query Q, each one's thread time and wall time in ns, as JSON)
#: and ``answer Q`` (query Q's rows, each term as N-Triples text, as JSON)
SIDE: Final = """
import gc, json, sys, time
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings
size, queries = int(sys.argv[1]), json.loads(sys.argv[2])
statements = [f"TABLE_{k} rdf:type Table" for k in range(20)]
for i in range(size):
    statements += [
        f"BOX_{i} rdf:type Box",
        f"BOX_{i} isOn TABLE_{i % 20}",
        f"BOX_{i} isNextTo BOX_{(i + 1) % size}",
        f"CHAIR_{i} rdf:type Chair",
        f"CHAIR_{i} isNextTo BOX_{i}",
    ]
kb = KnowledgeBase(CoreSettings())
kb.add(statements)
for patterns in queries:
    found = len(kb.find(patterns))
    if found != size:
        raise SystemExit(f"{patterns} gives {found} rows, not {size}")
print("ready", flush=True)
wall, cpu = time.perf_counter_ns, time.thread_time_ns
for line in sys.stdin:
    command, q, *rest = line.split()
    patterns = queries[int(q)]
    if command == "answer":
        rows = [{k: str(v) for k, v in row.items()} for row in kb.find(patterns)]
        print(json.dumps(rows), flush=True)
        continue
    took = []
    gc.collect()
    gc.disable()
    for _ in range(int(rest[0])):
        start, start_cpu = wall(), cpu()
        kb.find(patterns)
        took.append((cpu() - start_cpu, wall() - start))
    gc.enable()
    print(json.dumps(took), flush=True)
"""


@dataclass(frozen=True, slots=True)
class Config:
    sizes: tuple[int, ...] = (100, 10_000)
    rounds: int = 15
    #: finds per turn, by size: a turn lasts about as long at every size
    finds_per_turn: dict[int, int] = field(default_factory=lambda: {100: 100, 1_000: 20, 10_000: 3})
    baseline: Path | None = None

    @classmethod
    def quick(cls, baseline: Path | None = None) -> Config:
        return cls(
            sizes=(100, 1_000), rounds=3, finds_per_turn={100: 5, 1_000: 2}, baseline=baseline
        )

    def per_turn(self, size: int) -> int:
        return self.finds_per_turn.get(size, max(1, 30_000 // size))


class Side:
    """One tree's process holding the model of one size."""

    def __init__(self, tree: Path, size: int) -> None:
        self.tree = tree
        env = {**os.environ, "PYTHONPATH": str(tree)}
        self.process = subprocess.Popen(
            [sys.executable, "-c", SIDE, str(size), json.dumps([q for _, q in QUERIES])],
            cwd=tree,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        ready = self._line()
        if ready != "ready":
            self.process.kill()
            raise RuntimeError(f"{tree}: the side of size {size} did not start ({ready!r})")

    def _ask(self, command: str) -> str:
        assert self.process.stdin is not None
        self.process.stdin.write(command + "\n")
        self.process.stdin.flush()
        return self._line()

    def _line(self) -> str:
        assert self.process.stdout is not None
        return self.process.stdout.readline().strip()

    def time(self, query: int, finds: int) -> list[tuple[float, float]]:
        """(thread time, wall time) in seconds of each of ``finds`` finds of query ``query``."""
        return [
            (cpu / 1e9, wall / 1e9) for cpu, wall in json.loads(self._ask(f"time {query} {finds}"))
        ]

    def answer(self, query: int) -> list[dict[str, str]]:
        rows: list[dict[str, str]] = json.loads(self._ask(f"answer {query}"))
        return rows

    def close(self) -> None:
        assert self.process.stdin is not None
        self.process.stdin.close()
        self.process.wait()


@dataclass(slots=True)
class Row:
    size: int
    query: str
    #: (thread time, wall time) of each find, in seconds: this tree's and the baseline's
    this: list[tuple[float, float]]
    other: list[tuple[float, float]] | None
    same_answers: bool | None


def run(cfg: Config, progress: TextIO) -> list[Row]:
    rows: list[Row] = []
    for size in cfg.sizes:
        print(f"size {size}: building the models", file=progress, flush=True)
        this = Side(HERE, size)
        other: Side | None = None
        try:
            if cfg.baseline is not None:
                other = Side(cfg.baseline, size)
            sides = [s for s in (this, other) if s is not None]
            for q, (name, _) in enumerate(QUERIES):
                print(f"size {size}: {name}", file=progress, flush=True)
                times: dict[int, list[tuple[float, float]]] = {id(s): [] for s in sides}
                for side in sides:
                    side.time(q, 1)  # warm-up: caches, compiled plans
                for r in range(cfg.rounds):
                    for side in sides if r % 2 == 0 else sides[::-1]:
                        times[id(side)] += side.time(q, cfg.per_turn(size))
                same = None if other is None else this.answer(q) == other.answer(q)
                rows.append(
                    Row(
                        size,
                        name,
                        times[id(this)],
                        times[id(other)] if other is not None else None,
                        same,
                    )
                )
        finally:
            for opened in (this, other):
                if opened is not None:
                    opened.close()
    return rows


def _per_row(seconds: float, size: int) -> str:
    return f"{seconds / size * 1e6:.2f} µs"


def render(rows: Sequence[Row], cfg: Config, elapsed: float) -> str:
    table = Table(
        [
            "rows",
            "query",
            "finds",
            "per row p50",
            "per row p99",
            "find p50",
            "find p50 wall",
            "target",
            "status",
            "baseline per row p50",
            "baseline find p50",
            "baseline/this",
            "same answers",
        ],
        "rlrrrrrrlrrrl",
    )
    for row in rows:
        s = Summary.of([cpu for cpu, _ in row.this])
        wall = Summary.of([w for _, w in row.this])
        base = Summary.of([cpu for cpu, _ in row.other]) if row.other is not None else None
        table.add_row(
            f"{row.size:,}",
            row.query,
            s.n,
            _per_row(s.p50, row.size),
            _per_row(s.p99, row.size),
            format_duration(s.p50),
            format_duration(wall.p50),
            f"≤ {TARGET_PER_ROW_S * 1e6:g} µs",
            "ok" if s.p50 / row.size <= TARGET_PER_ROW_S else "MISSED",
            _per_row(base.p50, row.size) if base else "—",
            format_duration(base.p50) if base else "—",
            f"×{base.p50 / s.p50:.1f}" if base else "—",
            {None: "—", True: "yes", False: "NO"}[row.same_answers],
        )
    baseline = str(cfg.baseline) if cfg.baseline is not None else "none (--baseline OTHER_TREE)"
    return "\n".join(
        [
            "# find: µs per result row, in process (KnowledgeBase.find, in-memory store)",
            machine_line(["pyoxigraph"]),
            reference(),
            f"this tree: {HERE}; baseline: {baseline}",
            f"{cfg.rounds} rounds, the two trees' turns interleaved, gc paused in each turn;"
            " times are the find's thread time (CPU; a shared machine's waits left out),"
            " but 'find p50 wall'",
            "",
            table.render(),
            "",
            f"took {elapsed:.1f} s",
        ]
    )


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(
        prog="python -m bench.find", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--quick", action="store_true", help="sizes 100 and 1,000, 3 rounds")
    parser.add_argument("--baseline", type=Path, help="another checkout to compare with")
    parser.add_argument("--rounds", type=int, help="turns of each tree per query")
    args = parser.parse_args(argv)
    baseline = args.baseline.resolve() if args.baseline is not None else None
    if baseline is not None and not (baseline / "oro_server" / "kb.py").is_file():
        parser.error(f"--baseline {baseline}: not a checkout of this project (no oro_server/kb.py)")
    cfg = Config.quick(baseline) if args.quick else Config(baseline=baseline)
    if args.rounds is not None:
        if args.rounds < 1:
            parser.error("--rounds must be at least 1")
        cfg = Config(cfg.sizes, args.rounds, cfg.finds_per_turn, baseline)
    return cfg


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    started = time.perf_counter()
    rows = run(cfg, sys.stderr)
    print(render(rows, cfg, time.perf_counter() - started), file=out or sys.stdout)
    return 0 if all(row.same_answers is not False for row in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
