"""Reading every agent's beliefs while frames land: one request at one revision, against finds
one by one.

Run ``taskset -c 1 python -m bench.beliefs_read [--quick] [--reads N]``. The real app serves on
a loopback port in this process (:class:`~api.background.BackgroundServer`), the paper's Fig. 1
replayed into its models. A writer thread commits a frame-like revision every ``1 / rate``
seconds (the white box put elsewhere in the robot's, Bob's and Patrick's models at once, one
``revise_each``), at each rate of the table (0: none). The reader then reads the robot's and
Patrick's beliefs ``--reads`` times each way, the two ways taking turns:

- ``one request``: :func:`clients.beliefs.read_beliefs`, one ``POST /finds``;
- ``one by one``: the same finds, each its own ``POST /models/{model}/find``, with the server's
  revision (``GET /health``) read before and after them and the whole read made again when it
  moved, up to :data:`clients.beliefs.MAX_READS` times, then given up: what a reader without
  ``POST /finds`` must do to see one revision.

Each row: the reads that gave a snapshot and those given up, the requests a read took (mean),
and the wall time of a read that gave one (median, 99th percentile).
"""

from __future__ import annotations

import argparse
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Final, TextIO

import httpx

from api.app import create_app
from api.background import BackgroundServer
from api.settings import ServerSettings
from bench._table import Summary, Table, format_duration, machine_line, reference
from clients import KnowledgeClient
from clients.beliefs import MAX_READS, BeliefSnapshot, belief_finds, read_beliefs, snapshot_of
from clients.errors import Conflict
from clients.types import Found
from geometry.scenario.loader import SCENARIOS_DIR
from oro_server.kb import KnowledgeBase
from oro_server.types import Edit

#: the frame rates of the table, frames a second (0: no frame)
RATES: Final = (0.0, 30.0, 200.0)
QUICK_RATES: Final = (0.0, 30.0)
HUMANS: Final = ("PATRICK",)
#: the models every frame revises
FRAMED: Final = ("myself", "BOB", "PATRICK")


@dataclass(frozen=True, slots=True)
class Row:
    rate: float
    way: str
    #: the wall time of each read that gave a snapshot, seconds
    times: tuple[float, ...]
    given_up: int
    requests: int
    #: the frames committed while this rate's reads (both ways) ran
    frames: int


class Frames:
    """A writer thread committing a frame-like revision every ``1 / rate`` seconds."""

    def __init__(self, kb: KnowledgeBase, rate: float) -> None:
        self._kb, self._rate = kb, rate
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="frames", daemon=True)
        #: the frames committed
        self.committed = 0
        self._failed: Exception | None = None

    def __enter__(self) -> Frames:
        if self._rate > 0:
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread.ident is not None:
            self._thread.join()
        if self._failed is not None:
            raise RuntimeError("the frames' writer failed") from self._failed

    def _run(self) -> None:
        period, due = 1.0 / self._rate, time.perf_counter()
        try:
            while not self._stop.is_set():
                spot = f"W_BOX isOn SPOT_{self.committed % 2}"
                place = Edit(add=[spot], remove=["W_BOX isOn *"])
                self._kb.revise_each(dict.fromkeys(FRAMED, place))
                self.committed += 1
                due += period
                self._stop.wait(max(0.0, due - time.perf_counter()))
        except Exception as error:  # noqa: BLE001 -- raised again by __exit__
            self._failed = error


def one_by_one(kb: KnowledgeClient) -> BeliefSnapshot:
    """The read of :func:`read_beliefs`'s finds, each a request, checked against the revision
    before and after (:class:`~clients.errors.Conflict` after ``MAX_READS`` reads)."""
    finds = belief_finds(HUMANS)
    for _ in range(MAX_READS):
        before = kb.health().revision
        results = tuple(kb.model(f.model or "myself").find(f.patterns, vars=f.vars) for f in finds)
        if kb.health().revision == before:
            return snapshot_of(Found(before, results), HUMANS, HUMANS)
    raise Conflict("conflict", f"the models changed during {MAX_READS} reads")


def measure(
    kb: KnowledgeClient, counted: list[int], read: Callable[[KnowledgeClient], object]
) -> tuple[float | None, int]:
    """One read: its wall time (``None``: given up) and the requests it made."""
    start_requests = counted[0]
    start = time.perf_counter()
    try:
        read(kb)
    except Conflict:
        return None, counted[0] - start_requests
    return time.perf_counter() - start, counted[0] - start_requests


def run(rates: Sequence[float], reads: int) -> list[Row]:
    settings = ServerSettings(memory=True, scenario=SCENARIOS_DIR / "paper-fig1.yaml")
    app = create_app(settings)
    counted = [0]

    def count(_: httpx.Request) -> None:
        counted[0] += 1

    ways: dict[str, Callable[[KnowledgeClient], object]] = {
        "one request": lambda kb: read_beliefs(kb, humans=HUMANS),
        "one by one": one_by_one,
    }
    rows: list[Row] = []
    with BackgroundServer(app) as server:
        core: KnowledgeBase = app.state.kb
        http = httpx.Client(base_url=server.url, event_hooks={"request": [count]}, timeout=30)
        with http, KnowledgeClient(http=http) as kb:
            read_beliefs(kb, humans=HUMANS)  # warm: the connection, the compiled joins
            for rate in rates:
                times: dict[str, list[float]] = {way: [] for way in ways}
                given_up = dict.fromkeys(ways, 0)
                requests = dict.fromkeys(ways, 0)
                with Frames(core, rate) as frames:
                    for i in range(reads):
                        order = list(ways) if i % 2 == 0 else list(reversed(ways))
                        for way in order:
                            took, made = measure(kb, counted, ways[way])
                            requests[way] += made
                            if took is None:
                                given_up[way] += 1
                            else:
                                times[way].append(took)
                rows += [
                    Row(
                        rate, way, tuple(times[way]), given_up[way], requests[way], frames.committed
                    )
                    for way in ways
                ]
    return rows


def render(rows: Sequence[Row], reads: int) -> str:
    table = Table(
        ["frames/s", "frames", "read", "snapshots", "given up", "requests/read", "p50", "p99"],
        align="rrlrrrrr",
    )
    for row in rows:
        summary = Summary.of(row.times) if row.times else None
        table.add_row(
            f"{row.rate:g}",
            row.frames,
            row.way,
            len(row.times),
            row.given_up,
            f"{row.requests / reads:.1f}",
            "-" if summary is None else format_duration(summary.p50),
            "-" if summary is None else format_duration(summary.p99),
        )
    head = (
        f"read_beliefs of the robot and {', '.join(HUMANS)} on paper-fig1, {reads} reads each"
        " way per rate, over loopback HTTP"
    )
    return "\n".join([head, machine_line(["httpx", "pyoxigraph"]), reference(), table.render()])


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.beliefs_read", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="rates 0 and 30 only")
    parser.add_argument("--reads", type=int, default=200, help="reads each way per rate")
    args = parser.parse_args(argv)
    if args.reads < 1:
        parser.error("--reads must be at least 1")
    rows = run(QUICK_RATES if args.quick else RATES, args.reads)
    print(render(rows, args.reads), file=out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
