"""The knowledge server's memory under a balanced load: does its RSS stay flat?

Run ``python -m bench.memory [--minutes M] [--quick]``. For each store (the durable default in a
temporary data directory, and ``--memory``) it starts a real ``oro serve`` on a free loopback
port and drives it for ``M`` minutes with a bounded, balanced load: as many removals as
additions, of the same facts over and over, so that what the models hold stays the same size.
Every few seconds it reads the server's resident set size (``VmRSS`` in ``/proc/<pid>/status``).
It prints one table, a row per store: the RSS once warmed up, at the end, its minimum and
maximum after the warm-up, the drift (end against warm-up) and the widest excursion, the facts
and history entries held at the end, the requests done, and whether every sample after the
warm-up stayed within ±10 % of the warmed-up RSS.

The load, paced to a fixed rate (``--rate`` writes per second in all) so that two runs do the
same work whatever the machine:

- ``WRITERS`` writer threads, each over its own pool of ``POOL`` objects ``MEM_k_j``: a write adds
  ``MEM_k_j rdf:type Chair`` and ``MEM_k_j isOn TABLE_k`` (both have inferences) and removes the
  pair added ``WINDOW`` writes earlier, so a writer holds ``WINDOW`` objects at any time; every
  ``REVISION_EVERY``-th write is a ``POST /revisions`` over ``myself`` and ``PATRICK``;
- a reader thread: a find (``?x isOn TABLE_0``) and a short history listing (the last second of
  ``myself``'s) in turns;
- a websocket subscriber to ``?x isOn TABLE_0`` in ``myself``, which must receive an event for
  each of writer 0's additions there.

At the end the bench checks that the server holds exactly what the writers were told it holds
(nothing acknowledged is lost), and, for the durable store, that a restart on the same data
directory brings back the same facts and history.

``--history-retention S`` passes ``oro serve --history-retention S``; without it the server keeps
its default. ``--server-cpus`` runs the server under ``taskset -c``. Progress goes to stderr,
the table to stdout.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import IO, Final, TextIO

import websockets.exceptions
import websockets.sync.client

from bench._table import Table, machine_line
from bench.server import HOST, REQUEST_TIMEOUT_S, ROOT, Http, _wait_healthy, free_port

WRITERS: Final = 3
#: Objects in each writer's pool, reused round after round.
POOL: Final = 40
#: Objects each writer holds at a time: the one added removes the one added this many writes ago.
WINDOW: Final = 10
#: Every this many writes of a writer is a ``POST /revisions`` over two models.
REVISION_EVERY: Final = 5
#: After the warm-up, every RSS sample must stay within this fraction of the warmed-up RSS.
TOLERANCE: Final = 0.10
#: The fixed pure-Python loop timed for the machine-speed line.
REFERENCE_LOOP: Final = 3_000_000
EVENT_TIMEOUT_S: Final = 10.0
STOP_TIMEOUT_S: Final = 30.0


class StoreKind(Enum):
    DURABLE = "durable"
    MEMORY = "memory"


@dataclass(frozen=True, slots=True)
class Config:
    quick: bool = False
    minutes: float = 10.0
    #: writes per second, all writers together
    rate: float = 60.0
    #: reads per second (finds and history listings)
    read_rate: float = 10.0
    sample_every_s: float = 5.0
    #: how long the RSS is left to settle before the reference sample, in seconds
    warmup_s: float = 60.0
    stores: tuple[StoreKind, ...] = (StoreKind.DURABLE, StoreKind.MEMORY)
    history_retention_s: float | None = None
    server_cpus: str | None = None

    @property
    def duration_s(self) -> float:
        return self.minutes * 60.0


DEFAULTS: Final = Config()


def quick_config(base: Config) -> Config:
    return replace(base, quick=True, minutes=4.0 / 60.0, sample_every_s=0.25, warmup_s=1.0)


@dataclass(slots=True)
class Result:
    store: StoreKind
    #: (seconds since the load started, RSS in bytes)
    samples: list[tuple[float, int]]
    warmup_s: float
    facts: int
    history: int
    requests: int
    events: int
    elapsed_s: float
    restart: str = "—"

    @property
    def after_warmup(self) -> list[int]:
        return [rss for at, rss in self.samples if at >= self.warmup_s]

    @property
    def warm(self) -> int:
        return self.after_warmup[0]

    @property
    def end(self) -> int:
        return self.samples[-1][1]

    @property
    def drift(self) -> float:
        return (self.end - self.warm) / self.warm

    @property
    def excursion(self) -> float:
        """The widest departure of any sample after the warm-up from the warmed-up RSS."""
        return max(abs(rss - self.warm) for rss in self.after_warmup) / self.warm

    @property
    def status(self) -> str:
        return "ok" if self.excursion <= TOLERANCE else "MISSED"


def _check(condition: bool, what: str) -> None:
    if not condition:
        raise RuntimeError(f"benchmark sanity check failed: {what}")


def rss_bytes(pid: int) -> int:
    """The process's resident set size (``VmRSS``), in bytes (Linux)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise RuntimeError(f"no VmRSS for process {pid}")


def reference_loop_s() -> float:
    """The time of a fixed pure-Python loop in this process: the machine's speed, for scale."""
    start = time.perf_counter()
    total = 0
    for i in range(REFERENCE_LOOP):
        total += i * i % 7
    elapsed = time.perf_counter() - start
    _check(total > 0, "the reference loop ran")
    return elapsed


# --- the server --------------------------------------------------------------------------------


@dataclass(slots=True)
class ServerProcess:
    """``oro serve`` on a free loopback port, over one store; started and stopped at will."""

    kind: StoreKind
    data_dir: Path
    log_path: Path
    cfg: Config
    port: int = field(default_factory=free_port)
    process: subprocess.Popen[bytes] | None = None
    _log: IO[bytes] | None = None

    @property
    def pid(self) -> int:
        _check(self.process is not None, "the server is running")
        assert self.process is not None
        return self.process.pid

    def start(self) -> None:
        env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
        command = [sys.executable, "-m", "oro_server.cli", "serve", "--host", HOST]
        command += ["--port", str(self.port), "--oro-port", "0"]
        if self.kind is StoreKind.MEMORY:
            command.append("--memory")
        else:
            command += ["--data-dir", str(self.data_dir)]
        if self.cfg.history_retention_s is not None:
            command += ["--history-retention", f"{self.cfg.history_retention_s:g}"]
        if self.cfg.server_cpus is not None:
            # taskset execs the server: the process's pid is the server's
            command = ["taskset", "-c", self.cfg.server_cpus, *command]
        self._log = self.log_path.open("ab")
        self.process = subprocess.Popen(
            command, cwd=ROOT, env=env, stdout=self._log, stderr=self._log
        )
        _wait_healthy(self.process, self.port, self.log_path)

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=STOP_TIMEOUT_S)
        self.process = None
        if self._log is not None:
            self._log.close()
            self._log = None


@contextlib.contextmanager
def server_over(kind: StoreKind, cfg: Config, tmp: Path) -> Iterator[ServerProcess]:
    data_dir = tmp / f"{kind.value}-data"
    server = ServerProcess(kind, data_dir, tmp / f"{kind.value}-server.log", cfg)
    server.start()
    try:
        yield server
    finally:
        server.stop()


# --- the load ----------------------------------------------------------------------------------


class Pacer:
    """Lets a loop run ``rate`` times a second on average (it catches up after a slow call)."""

    def __init__(self, rate: float, stop: threading.Event) -> None:
        self._period = 1.0 / rate
        self._next = time.monotonic()
        self._stop = stop

    def wait(self) -> bool:
        """Wait for the next turn; ``False`` once the load is to stop."""
        self._next += self._period
        delay = self._next - time.monotonic()
        if delay > 0:
            return not self._stop.wait(delay)
        self._next = max(self._next, time.monotonic() - 1.0)  # never burst more than 1 s
        return not self._stop.is_set()


def _object(writer: int, j: int) -> str:
    return f"MEM_{writer}_{j % POOL}"


def _pair(writer: int, j: int) -> list[str]:
    name = _object(writer, j)
    return [f"{name} rdf:type Chair", f"{name} isOn TABLE_{writer}"]


@dataclass(slots=True)
class Load:
    """The threads of the load and what they count."""

    port: int
    cfg: Config
    stop: threading.Event = field(default_factory=threading.Event)
    requests: list[int] = field(default_factory=list)
    failures: list[Exception] = field(default_factory=list)
    #: per writer, how many writes it had acknowledged
    written: list[int] = field(default_factory=list)
    #: writer 0's additions to myself (its event subscription's matches)
    expected_events: int = 0
    events: int = 0
    _threads: list[threading.Thread] = field(default_factory=list)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def start(self) -> None:
        self.requests = [0] * (WRITERS + 1)
        self.written = [0] * WRITERS
        for k in range(WRITERS):
            self._spawn(f"writer-{k}", functools.partial(self._writer, k))
        self._spawn("reader", self._reader)

    def _spawn(self, name: str, target: Callable[[], None]) -> None:
        def guarded() -> None:
            try:
                target()
            except Exception as error:  # noqa: BLE001 handed to the main thread, which raises it
                self.failures.append(error)
                self.stop.set()

        thread = threading.Thread(target=guarded, name=name, daemon=True)
        self._threads.append(thread)
        thread.start()

    def _writer(self, k: int) -> None:
        client = Http(HOST, self.port)
        pacer = Pacer(self.cfg.rate / WRITERS, self.stop)
        try:
            j = 0
            while pacer.wait():
                add = _pair(k, j)
                remove = _pair(k, j - WINDOW) if j >= WINDOW else []
                if j % REVISION_EVERY == REVISION_EVERY - 1:
                    change = {"add": add, "remove": remove}
                    body = {"changes": {"myself": change, "PATRICK": change}}
                    reply = client.post("/revisions", body)
                    models = 2
                else:
                    reply = client.post("/models/myself/statements", {"add": add, "remove": remove})
                    models = 1
                _check(len(reply["changes"]) == models, f"write {k}/{j} changed {models} models")
                j += 1
                self.written[k] = j
                self.requests[k] += 1
                if k == 0:
                    with self._lock:
                        self.expected_events += 1
        finally:
            client.close()

    def _reader(self) -> None:
        client = Http(HOST, self.port)
        pacer = Pacer(self.cfg.read_rate, self.stop)
        try:
            turn = 0
            while pacer.wait():
                if turn % 2 == 0:
                    found = client.post("/models/myself/find", {"patterns": ["?x isOn TABLE_0"]})
                    _check(len(found["results"]) <= WINDOW, f"find holds a window: {found}")
                else:
                    # a second back, or less: well inside what the retention keeps
                    retention = self.cfg.history_retention_s
                    since = time.time() - (1.0 if retention is None else min(1.0, retention / 4))
                    client.call("GET", f"/models/myself/history?since={since}")
                turn += 1
                self.requests[WRITERS] += 1
        finally:
            client.close()

    def join(self) -> None:
        self.stop.set()
        for thread in self._threads:
            thread.join(timeout=STOP_TIMEOUT_S)
        if self.failures:
            raise RuntimeError("a load thread failed") from self.failures[0]


class Subscriber:
    """A websocket subscriber to ``?x isOn TABLE_0`` that counts the events it receives."""

    def __init__(self, port: int) -> None:
        self._stack = contextlib.ExitStack()
        self._socket = self._stack.enter_context(
            websockets.sync.client.connect(
                f"ws://{HOST}:{port}/events",
                proxy=None,
                compression=None,
                open_timeout=REQUEST_TIMEOUT_S,
            )
        )
        self.events = 0
        self._seen = threading.Condition()
        self._socket.send(json.dumps({"subscribe": {"patterns": ["?x isOn TABLE_0"]}}))
        reply = json.loads(self._socket.recv(timeout=REQUEST_TIMEOUT_S))
        _check("subscribed" in reply, f"the subscription is accepted: {reply}")
        self._thread = threading.Thread(target=self._listen, name="subscriber", daemon=True)
        self._thread.start()

    def _listen(self) -> None:
        with contextlib.suppress(websockets.exceptions.ConnectionClosed):
            for message in self._socket:
                event = json.loads(message)
                _check("event" in event, f"the subscriber gets events only: {event}")
                with self._seen:
                    self.events += 1
                    self._seen.notify_all()

    def wait_for(self, count: int) -> int:
        with self._seen:
            self._seen.wait_for(lambda: self.events >= count, EVENT_TIMEOUT_S)
            return self.events

    def close(self) -> None:
        self._stack.close()
        self._thread.join(timeout=REQUEST_TIMEOUT_S)


# --- one store's run ---------------------------------------------------------------------------


def held_by_writers(load: Load) -> set[str]:
    """What the writers' acknowledged writes leave in ``myself``: each one's last window."""
    held: set[str] = set()
    for k, count in enumerate(load.written):
        for j in range(max(0, count - WINDOW), count):
            held.update(_pair(k, j))
    return held


def state(client: Http) -> tuple[set[str], int]:
    """``myself``'s asserted ``MEM_`` statements, and the history entries of both models."""
    facts = client.call("GET", "/models/myself/facts?inferred=false")["statements"]
    history = sum(
        len(client.call("GET", f"/models/{model}/history")["entries"])
        for model in ("myself", "PATRICK")
    )
    return {s for s in facts if s.startswith("MEM_")}, history


def run_store(kind: StoreKind, cfg: Config, tmp: Path, progress: Callable[[str], None]) -> Result:
    with server_over(kind, cfg, tmp) as server:
        progress(f"{kind.value}: server up (pid {server.pid}, port {server.port}); loading")
        setup = Http(HOST, server.port)
        setup.call("PUT", "/models/PATRICK", expect=201)
        subscriber = Subscriber(server.port)
        load = Load(server.port, cfg)
        samples: list[tuple[float, int]] = []
        started = time.monotonic()
        load.start()
        try:
            next_report = 60.0
            while (at := time.monotonic() - started) < cfg.duration_s and not load.stop.is_set():
                samples.append((at, rss_bytes(server.pid)))
                if at >= next_report:
                    progress(f"{kind.value}: {at:.0f} s, RSS {samples[-1][1] / 2**20:.1f} MB")
                    next_report += 60.0
                load.stop.wait(cfg.sample_every_s)
            load.join()
            elapsed = time.monotonic() - started
            samples.append((elapsed, rss_bytes(server.pid)))
        finally:
            load.stop.set()
        events = subscriber.wait_for(load.expected_events)
        subscriber.close()
        _check(
            events == load.expected_events,
            f"{events} events for {load.expected_events} additions on TABLE_0",
        )
        held, history = state(setup)
        expected = held_by_writers(load)
        _check(held == expected, f"the server holds what was acknowledged: {held ^ expected}")
        setup.close()
        result = Result(
            kind,
            samples,
            cfg.warmup_s,
            facts=len(held),
            history=history,
            requests=sum(load.requests),
            events=events,
            elapsed_s=elapsed,
        )
        if kind is StoreKind.DURABLE:
            progress(f"{kind.value}: restarting on the same data directory")
            server.stop()
            server.start()
            again = Http(HOST, server.port)
            held_again, history_again = state(again)
            again.close()
            _check(held_again == held, "a restart brings back the same facts")
            _check(history_again == history, f"history {history_again} after restart, {history}")
            result.restart = "same facts and history"
    return result


# --- the report --------------------------------------------------------------------------------


def _mb(n: int) -> str:
    return f"{n / 2**20:.1f}"


def render(results: Sequence[Result], cfg: Config, reference_s: float, elapsed: float) -> str:
    table = Table(
        [
            "store",
            "RSS warm MB",
            "RSS end MB",
            "min MB",
            "max MB",
            "drift",
            "widest",
            "facts",
            "history",
            "requests",
            "req/s",
            "events",
            "restart",
            "status",
        ],
        align="lrrrrrrrrrrrll",
    )
    for r in results:
        after = r.after_warmup
        table.add_row(
            r.store.value,
            _mb(r.warm),
            _mb(r.end),
            _mb(min(after)),
            _mb(max(after)),
            f"{r.drift:+.1%}",
            f"{r.excursion:.1%}",
            f"{r.facts:,}",
            f"{r.history:,}",
            f"{r.requests:,}",
            f"{r.requests / r.elapsed_s:,.0f}",
            f"{r.events:,}",
            r.restart,
            r.status,
        )
    mode = "quick" if cfg.quick else "full"
    retention = (
        "server default" if cfg.history_retention_s is None else f"{cfg.history_retention_s:g} s"
    )
    pinned = "unpinned" if cfg.server_cpus is None else f"taskset -c {cfg.server_cpus}"
    lines = [
        f"oro-shoes memory benchmark ({mode} run; {cfg.duration_s:g} s per store; oro serve on "
        f"loopback, {pinned}; history retention: {retention}; took {elapsed:.0f} s)",
        machine_line(["pyoxigraph", "fastapi", "uvicorn", "websockets"]),
        f"speed: a fixed pure-Python loop ({REFERENCE_LOOP:,} steps) took "
        f"{reference_s * 1e3:.0f} ms in the load generator",
        f"caveat: RSS is sampled every {cfg.sample_every_s:g} s, the warmed-up one at "
        f"{cfg.warmup_s:g} s; the load generator shares the machine with the server (and with "
        "whatever else runs on it), which slows the load but does not change its work.",
        "",
        table.render(),
        "",
        f"load: {WRITERS} writers at {cfg.rate:g} writes/s in all, each adding 2 statements "
        f"and removing the 2 added {WINDOW} writes before, over a pool of {POOL} objects;",
        f"  every {REVISION_EVERY}th write a POST /revisions over myself and PATRICK; a reader "
        f"at {cfg.read_rate:g}/s (find, history of the last second); a websocket subscriber.",
        "  drift: the last RSS sample against the warmed-up one; widest: the largest departure "
        "of any sample after the warm-up;",
        f"  status: ok when that stays within ±{TOLERANCE:.0%}. facts: myself's asserted MEM_ "
        "statements (checked against the acknowledged writes); history: entries of both models.",
    ]
    return "\n".join(lines)


def default_warmup_s(args: argparse.Namespace) -> float:
    """60 s (a fifth of a shorter run); with a retention, the history fills for that long
    first, so the warm-up lasts at least the retention and 30 s more."""
    warmup = min(DEFAULTS.warmup_s, args.minutes * 60.0 / 5)
    if args.history_retention is not None:
        warmup = max(warmup, args.history_retention + 30.0)
    return warmup


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(
        prog="python -m bench.memory",
        description="The RSS of `oro serve` under a balanced load (as many removals as adds).",
    )
    parser.add_argument("--minutes", type=float, default=DEFAULTS.minutes, help="per store")
    parser.add_argument("--quick", action="store_true", help="a few seconds per store")
    parser.add_argument(
        "--store", choices=["durable", "memory", "both"], default="both", help="which store(s)"
    )
    parser.add_argument("--rate", type=float, default=DEFAULTS.rate, help="writes per second")
    parser.add_argument(
        "--history-retention", type=float, metavar="S", help="passed to oro serve, in seconds"
    )
    parser.add_argument(
        "--warmup",
        type=float,
        metavar="S",
        help="seconds before the reference RSS sample (default: 60, or a fifth of the run;"
        " with a retention, at least the retention plus 30 s)",
    )
    parser.add_argument("--server-cpus", metavar="LIST", help="run the server under taskset -c")
    args = parser.parse_args(argv)
    stores = (
        (StoreKind.DURABLE, StoreKind.MEMORY) if args.store == "both" else (StoreKind(args.store),)
    )
    if args.server_cpus is not None and shutil.which("taskset") is None:
        parser.error("--server-cpus needs taskset")
    cfg = Config(
        minutes=args.minutes,
        rate=args.rate,
        stores=stores,
        history_retention_s=args.history_retention,
        server_cpus=args.server_cpus,
        warmup_s=args.warmup if args.warmup is not None else default_warmup_s(args),
    )
    return quick_config(cfg) if args.quick else cfg


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    reference = reference_loop_s()
    with tempfile.TemporaryDirectory(prefix="oro-bench-memory-") as tmp:
        results = [run_store(kind, cfg, Path(tmp), progress) for kind in cfg.stores]
    print(render(results, cfg, reference, time.perf_counter() - started), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
