"""Issue 13's mixed rounds: 10 clients × 30 rounds of add 2 + a find growing to 400 rows.

Run ``taskset -c 1 python -m bench.mixed_rounds [--quick] [--runs N]``. The workload the issue
measured oro-server and KnowledgeCore with: each of 10 clients, on its own connection, in its
own thread, all at once, does 30 rounds of an update of two statements (``X rdf:type Box``,
``X isOn TABLE``) and a find of ``?x rdf:type Container`` (inferred: Box ⊑ Container). The
server is seeded with 100 boxes, so the find's rows grow from 101 to 400 as the rounds add
theirs; the bench checks it ends at 400.

Each path gets a fresh server for each run (``oro serve --memory`` in its own process, the ORO
socket on a free loopback port; KnowledgeCore 2.8.10 from the ``bench`` extra, as
:mod:`bench.oro_socket` starts it), and the paths take their turns run after run, so that they
meet the machine's varying load alike. Paths: pykb 2.5.0 over our socket, a raw socket client,
our REST client, and pykb against KnowledgeCore; one that cannot start is left out, saying why.
oro-server 0.8.2 (Java) cannot run here: its figures are the issue's
(:data:`ORO_SERVER_QUOTED`, rounds per second), quoted, not measured.

It prints the machine, a speed reference before and after the runs, then per run and path:
rounds per second, a round's p50 and p99, the server's CPU time per round (``/proc``) and the
load generator's (this process's, every client thread), the ratios to KnowledgeCore in the same
run and to the quoted oro-server figure, and the status against the issue's targets (≥ 10×
oro-server, ≥ 30× KnowledgeCore in the same run).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Final

from bench._table import Table, format_duration, machine_line, reference
from bench.oro_socket import (
    CLIENTS,
    FIND,
    KNOWLEDGE_CORE,
    PYKB,
    RAW,
    REST,
    Client,
    Mixed,
    Pykb,
    RawSocket,
    Rest,
    Route,
    knowledge_core,
    mixed,
)
from bench.server import Server, free_port, running_server

#: boxes seeded before the rounds: the find's rows start there
SEEDED: Final = 100
ROUNDS: Final = 30
#: the find's rows after every round (each round adds one box)
FINAL_ROWS: Final = SEEDED + CLIENTS * ROUNDS
#: oro-server 0.8.2's rounds per second in the issue (two runs; it cannot run here)
ORO_SERVER_QUOTED: Final = (98.2, 83.4)
#: the bar the targets are set against: the better of the quoted runs
ORO_SERVER_BAR: Final = max(ORO_SERVER_QUOTED)
VS_ORO_SERVER_TARGET: Final = 10.0
VS_KNOWLEDGE_CORE_TARGET: Final = 30.0
OUR_PATHS: Final = (PYKB, RAW, REST)


def box_round(client: Client, name: str) -> object:
    """The issue's round: a new box and where it is, then the find (one row more each time)."""
    client.add([f"{name} rdf:type Box", f"{name} isOn TABLE"])
    return client.find()


def find_only(client: Client, name: str) -> object:
    """The warm-up: a find, which adds nothing (the rows still start at the seeded boxes)."""
    return client.find()


@dataclass(frozen=True)
class Run:
    """One path's rounds on its own fresh server."""

    path: str
    mixed: Mixed
    rounds: int
    #: the server's CPU time over the rounds, in seconds (``None``: not measured)
    server_cpu_s: float | None

    @property
    def rate(self) -> float:
        return self.mixed.result.rate


def _seed(port: int) -> None:
    seeder = RawSocket(port)
    try:
        seeder.call("update", [f"box{i} rdf:type Box" for i in range(SEEDED)])
    finally:
        seeder.close()


def _rows(port: int) -> int:
    checker = RawSocket(port)
    try:
        return len(checker.call("find", FIND))
    finally:
        checker.close()


def _rounds_on(route: Route, port: int, rounds: int) -> Mixed:
    """The rounds over ``route`` on a seeded server at ``port``, its rows checked after."""
    _seed(port)
    found = mixed(route, rounds, warmup=1, one_round=box_round, warm=find_only)
    rows, expected = _rows(port), SEEDED + CLIENTS * rounds
    if rows != expected:
        raise RuntimeError(f"{route.name}: the find ends with {rows} rows, not {expected}")
    return found


Connect = Callable[[int, str], Client]
#: each of our paths: how it connects, given the server's ORO port and URL
_OURS: Final[dict[str, Connect]] = {
    PYKB: lambda port, url: Pykb(port),
    RAW: lambda port, url: RawSocket(port),
    REST: lambda port, url: Rest(url),
}


def pin(pid: int, cpus: frozenset[int] | None) -> None:
    """Keep every thread of process ``pid`` on ``cpus`` (``None``: leave it where it is)."""
    if cpus is None:
        return
    for task in Path(f"/proc/{pid}/task").iterdir():
        os.sched_setaffinity(int(task.name), cpus)


def _timed(server: Server, route: Route, port: int, rounds: int) -> Run:
    before = server.cpu_seconds()
    found = _rounds_on(route, port, rounds)
    after = server.cpu_seconds()
    cpu = None if before is None or after is None else after - before
    return Run(route.name, found, rounds, cpu)


def _ours(path: str, logs: Path, rounds: int, cpus: frozenset[int] | None) -> Run:
    oro_port = free_port()
    with running_server(logs, {"ORO_ORO_PORT": str(oro_port)}, name=f"server-{path}") as server:
        pin(server.pid, cpus)
        connect = _OURS[path]
        route = Route(path, lambda: connect(oro_port, server.url), "x")
        return _timed(server, route, oro_port, rounds)


def _knowledge_core(logs: Path, rounds: int, cpus: frozenset[int] | None) -> Run:
    with knowledge_core(logs) as server:
        pin(server.pid, cpus)
        route = Route(KNOWLEDGE_CORE, lambda: Pykb(server.port), "x")
        return _timed(server, route, server.port, rounds)


#: the short names ``--paths`` takes, for each path
PATH_NAMES: Final = {"pykb": PYKB, "raw": RAW, "rest": REST, "kc": KNOWLEDGE_CORE}


def run(
    rounds: int,
    runs: int,
    server_cpus: frozenset[int] | None = None,
    only: frozenset[str] | None = None,
) -> str:
    """Every path's rounds (or those of ``only``), ``runs`` times over, each on a fresh server
    (its threads kept on ``server_cpus``, if given); the table."""
    skipped: list[str] = []
    wanted = set(PATH_NAMES.values()) if only is None else only
    has_pykb = importlib.util.find_spec("kb") is not None
    paths = [p for p in OUR_PATHS if p in wanted and (p != PYKB or has_pykb)]
    if PYKB in wanted and not has_pykb:
        skipped.append(f"{PYKB}: pykb is not installed (it needs Python <= 3.11)")
    with_kc = KNOWLEDGE_CORE in wanted and has_pykb
    if KNOWLEDGE_CORE in wanted and not has_pykb:
        skipped.append(f"{KNOWLEDGE_CORE}: pykb is not installed")
    elif KNOWLEDGE_CORE not in wanted:
        skipped.append(f"{KNOWLEDGE_CORE}: not asked for (--paths)")
    done: list[list[Run]] = []
    before = reference()
    with TemporaryDirectory() as directory:
        logs = Path(directory)
        for number in range(1, runs + 1):
            this: list[Run] = []
            for path in paths:
                print(f"run {number}: {path}", file=sys.stderr, flush=True)
                this.append(_ours(path, logs, rounds, server_cpus))
            if with_kc:
                print(f"run {number}: {KNOWLEDGE_CORE}", file=sys.stderr, flush=True)
                try:
                    this.append(_knowledge_core(logs, rounds, server_cpus))
                except LookupError as why:
                    skipped.append(f"{KNOWLEDGE_CORE}: {why}")
                    with_kc = False
            done.append(this)
    return render(done, skipped, rounds, server_cpus, before)


def status(rate: float, kc_rate: float | None) -> str:
    """Against the targets: ≥ 10× oro-server's quoted rate, ≥ 30× KnowledgeCore's (same run)."""
    wanted = VS_ORO_SERVER_TARGET * ORO_SERVER_BAR
    short = []
    if rate < wanted:
        short.append(
            f"{rate:,.0f} of {wanted:,.0f} rounds/s"
            f" ({VS_ORO_SERVER_TARGET:g}× oro-server's {ORO_SERVER_BAR:g})"
        )
    if kc_rate is None:
        short.append("KnowledgeCore not measured")
    elif rate < VS_KNOWLEDGE_CORE_TARGET * kc_rate:
        short.append(f"{rate / kc_rate:.1f}× of {VS_KNOWLEDGE_CORE_TARGET:g}× KnowledgeCore")
    return "met" if not short else "MISSED: " + ", ".join(short)


def _per_round(seconds: float | None, rounds: int) -> str:
    return "—" if seconds is None else format_duration(seconds / rounds)


def _cpus(cpus: Iterable[int]) -> str:
    return ",".join(str(c) for c in sorted(cpus))


def render(
    runs: Sequence[Sequence[Run]],
    skipped: Sequence[str],
    rounds: int,
    server_cpus: frozenset[int] | None = None,
    before: str | None = None,
) -> str:
    """The table; ``before`` is the speed reference taken before the runs (the machine's load
    may change during them: the other one is taken now)."""
    columns = [
        "run",
        "path",
        "rounds/s",
        "round p50",
        "round p99",
        "server CPU/round",
        "client CPU/round",
        "vs KnowledgeCore",
        f"vs oro-server ({ORO_SERVER_BAR:g}, quoted)",
        "status",
    ]
    table = Table(columns, align="llrrrrrrrl")
    for number, this in enumerate(runs, start=1):
        kc = next((r.rate for r in this if r.path == KNOWLEDGE_CORE), None)
        for found in this:
            timed = CLIENTS * found.rounds
            summary = found.mixed.result.summary
            ours = found.path != KNOWLEDGE_CORE
            table.add_row(
                number,
                found.path,
                f"{found.rate:,.1f}",
                format_duration(summary.p50),
                format_duration(summary.p99),
                _per_round(found.server_cpu_s, timed),
                _per_round(found.mixed.client_cpu_s, timed),
                "—" if kc is None else f"{found.rate / kc:.1f}×",
                f"{found.rate / ORO_SERVER_BAR:.2f}×",
                status(found.rate, kc) if ours else "—",
            )
    lines = [
        machine_line(["pyoxigraph", "fastapi", "uvicorn", "pykb", "KnowledgeCore"]),
        *([] if before is None else [f"before the runs, {before}"]),
        f"after the runs, {reference()}" if before is not None else reference(),
        f"{CLIENTS} clients × {rounds} rounds at once, each round an update of 2 statements"
        f" (a new Box) and the find {FIND[0]!r}: {SEEDED + 1} rows at the first round,"
        f" {SEEDED + CLIENTS * rounds} after the last (checked); a fresh server per path and run",
        f"CPUs: the load generator (10 client threads) on {_cpus(os.sched_getaffinity(0))},"
        f" each server on {_cpus(os.sched_getaffinity(0) if server_cpus is None else server_cpus)}",
        table.render(),
        f"oro-server 0.8.2 (Java) cannot run here: the issue measured it at"
        f" {' and '.join(f'{r:g}' for r in ORO_SERVER_QUOTED)} rounds/s beside KnowledgeCore's"
        f" 7.0 and 6.4; the targets: ≥ {VS_ORO_SERVER_TARGET:g}× {ORO_SERVER_BAR:g}"
        f" = {VS_ORO_SERVER_TARGET * ORO_SERVER_BAR:,.0f} rounds/s and"
        f" ≥ {VS_KNOWLEDGE_CORE_TARGET:g}× KnowledgeCore in the same run",
    ]
    lines += [f"left out: {why}" for why in skipped]
    return "\n".join(lines)


def cpu_set(text: str) -> frozenset[int]:
    """``0`` or ``0,1``: CPUs of this machine (``argparse`` says what is wrong otherwise)."""
    try:
        cpus = frozenset(int(c) for c in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"CPU numbers joined by commas, not {text!r}") from None
    known = os.sched_getaffinity(0) | set(range(os.cpu_count() or 1))
    if not cpus or not cpus <= known:
        raise argparse.ArgumentTypeError(f"{text!r}: this machine's CPUs are {_cpus(known)}")
    return cpus


def path_set(text: str) -> frozenset[str]:
    """``rest,pykb``: the paths to run, by their short names (:data:`PATH_NAMES`)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in PATH_NAMES]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"{text!r}: paths are {', '.join(PATH_NAMES)}, joined by commas"
        )
    return frozenset(PATH_NAMES[n] for n in names)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.mixed_rounds", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="3 rounds per client, one run")
    parser.add_argument("--runs", type=int, default=None, help="runs of every path (default 2)")
    parser.add_argument(
        "--server-cpus",
        type=cpu_set,
        default=None,
        help="the CPUs every server's threads are kept on, e.g. 0 or 0,1 (default: this"
        " process's, which taskset sets)",
    )
    parser.add_argument(
        "--paths",
        type=path_set,
        default=None,
        help=f"only these paths, e.g. rest,pykb (of {', '.join(PATH_NAMES)}; default: all)",
    )
    args = parser.parse_args(argv)
    rounds = 3 if args.quick else ROUNDS
    runs = args.runs if args.runs is not None else (1 if args.quick else 2)
    if runs < 1:
        parser.error(f"--runs must be at least 1, got {runs}")
    print(run(rounds, runs, args.server_cpus, args.paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
