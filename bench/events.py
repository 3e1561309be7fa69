"""The event bus's benchmark: what one write costs with many subscriptions that cannot match it.

Run ``python -m bench.events [--quick] [--wire] [--counts 0,100,1000,5000] [--samples 200]``.
For each count N, a fresh in-memory knowledge base holding the small scene gets N subscriptions
whose patterns the write cannot touch (a predicate or a class of their own, ``?x watches_i ?y``
and ``?x rdf:type Kind_i`` in turn), plus one subscription that does match; then each sample
adds one statement (``X_i isOn TABLE``, a new object each time: its inference ``isAt`` is what
the matching subscription watches) and removes it again. The table gives the add's p50, p99 and
mean, and the events it delivered (one per add, from the matching subscription). Progress
goes to stderr, the tables to stdout.

With ``--wire``, a second table does the same over the wire: an ``oro serve --memory`` process,
the N subscriptions made over websockets (as many sockets as the per-socket cap requires), the
matching one on a socket of its own, and each add a ``POST /models/myself/statements`` (timed
from before the request to its answer; the matching event is then read, untimed). Client and
server share the machine: the figures include the client's own cost.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TextIO

import httpx
import websockets.sync.client

from api.settings import ServerSettings
from bench._table import Summary, Table, format_duration, machine_line, reference, time_steps
from oro_server.events import Event
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings

SCENE = [
    "TABLE rdf:type Table",
    "W_BOX rdf:type Box",
    "W_BOX isOn TABLE",
]


IN_PROCESS = "# one add with N subscriptions that cannot match it (in-process, in memory)"
WIRE = "# the same over the wire: POST the add to oro serve --memory, N subscriptions on websockets"


@dataclass(frozen=True)
class Config:
    counts: tuple[int, ...] = (0, 100, 1_000, 5_000)
    samples: int = 200
    warmup: int = 20
    wire: bool = False


@dataclass(frozen=True)
class Row:
    subscriptions: int
    setup_s: float
    add: Summary
    events: int


def non_matching(i: int) -> list[str]:
    """The ``i``-th subscription's patterns: a predicate, or a class, no write here touches."""
    if i % 2:
        return [f"?x rdf:type Kind_{i}"]
    return [f"?x watches_{i} ?y"]


def bench_count(count: int, cfg: Config) -> Row:
    events: list[Event] = []
    with KnowledgeBase(CoreSettings()) as kb:
        kb.add(SCENE)
        start = time.perf_counter()
        for i in range(count):
            kb.subscribe(non_matching(i), lambda _event: None)
        setup = time.perf_counter() - start
        kb.subscribe(["?x isAt TABLE"], events.append)

        def add(i: int) -> None:
            kb.add([f"X_{i} isOn TABLE"])

        def remove(i: int) -> None:
            kb.remove([f"X_{i} isOn TABLE"])

        adds, _ = time_steps([add, remove], samples=cfg.samples, warmup=cfg.warmup)
    if len(events) != cfg.samples + cfg.warmup:
        raise AssertionError(f"expected one event per add, got {len(events)}")
    return Row(count, setup, Summary.of(adds), len(events))


def bench_wire(count: int, cfg: Config) -> Row:
    per_socket = ServerSettings().max_ws_subscriptions_per_socket
    with _served() as port, httpx.Client(base_url=f"http://127.0.0.1:{port}") as http:
        _ok(http.post("/models/myself/statements", json={"add": SCENE}))
        url = f"ws://127.0.0.1:{port}/events"
        with contextlib.ExitStack() as sockets:
            start = time.perf_counter()
            for first in range(0, count, per_socket):
                ws = sockets.enter_context(websockets.sync.client.connect(url))
                chunk = range(first, min(count, first + per_socket))
                for i in chunk:
                    ws.send(json.dumps({"subscribe": {"patterns": non_matching(i)}}))
                for _ in chunk:
                    _check("subscribed" in json.loads(ws.recv(timeout=30)), "subscribed")
            setup = time.perf_counter() - start
            watcher = sockets.enter_context(websockets.sync.client.connect(url))
            watcher.send(json.dumps({"subscribe": {"patterns": ["?x isAt TABLE"]}}))
            _check("subscribed" in json.loads(watcher.recv(timeout=30)), "subscribed")
            events = 0

            def add(i: int) -> None:
                _ok(http.post("/models/myself/statements", json={"add": [f"X_{i} isOn TABLE"]}))

            def remove(i: int) -> None:
                nonlocal events
                message = json.loads(watcher.recv(timeout=30))
                _check(message.get("bindings") == [{"x": f"X_{i}"}], f"the event of X_{i}")
                events += 1
                _ok(http.post("/models/myself/statements", json={"remove": [f"X_{i} isOn TABLE"]}))

            adds, _ = time_steps([add, remove], samples=cfg.samples, warmup=cfg.warmup)
    return Row(count, setup, Summary.of(adds), events)


@contextlib.contextmanager
def _served() -> Iterator[int]:
    """``oro serve --memory`` on a free loopback port, for the block; yields the port."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    command = [sys.executable, "-m", "oro_server.cli", "serve", "--memory", "--port", str(port)]
    command += ["--oro-port", "0"]
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                if httpx.get(f"http://127.0.0.1:{port}/health", timeout=0.5).status_code == 200:
                    break
            except httpx.HTTPError:
                if process.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("oro serve did not start") from None
                with contextlib.suppress(subprocess.TimeoutExpired):
                    process.wait(timeout=0.05)  # paces the polls
        yield port
    finally:
        process.terminate()
        process.wait(timeout=10)


def _ok(response: httpx.Response) -> None:
    _check(response.status_code == 200, f"{response.status_code} {response.text[:200]}")


def _check(condition: bool, what: str) -> None:
    if not condition:
        raise AssertionError(what)


def render(rows: Sequence[Row], cfg: Config, title: str = IN_PROCESS) -> str:
    table = Table(
        ["non-matching subscriptions", "subscribe all", "add p50", "add p99", "add mean", "events"],
        align="rrrrrr",
    )
    for row in rows:
        table.add_row(
            row.subscriptions,
            format_duration(row.setup_s),
            format_duration(row.add.p50),
            format_duration(row.add.p99),
            format_duration(row.add.mean),
            row.events,
        )
    return "\n".join(
        [
            title,
            machine_line(["pyoxigraph", "uvicorn", "websockets"]),
            reference(),
            "caveat: timings on a shared machine are noisy; compare rows of one run",
            f"samples per row: {cfg.samples} (after {cfg.warmup} warm-up)",
            table.render(),
        ]
    )


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(prog="python -m bench.events", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="tiny counts and samples")
    parser.add_argument("--counts", help="comma-separated subscription counts")
    parser.add_argument("--samples", type=int, help="timed adds per row")
    parser.add_argument("--wire", action="store_true", help="also over HTTP and websockets")
    args = parser.parse_args(argv)
    cfg = Config(counts=(0, 10), samples=5, warmup=1) if args.quick else Config()
    counts = tuple(int(c) for c in args.counts.split(",")) if args.counts else cfg.counts
    samples = args.samples if args.samples is not None else cfg.samples
    return Config(counts=counts, samples=samples, warmup=cfg.warmup, wire=args.wire)


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    rows = []
    for count in cfg.counts:
        print(f"{count} subscriptions ...", file=sys.stderr)
        rows.append(bench_count(count, cfg))
    print(render(rows, cfg), file=out or sys.stdout)
    if cfg.wire:
        wire = []
        for count in cfg.counts:
            print(f"{count} subscriptions over websockets ...", file=sys.stderr)
            wire.append(bench_wire(count, cfg))
        print(render(wire, cfg, WIRE), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
