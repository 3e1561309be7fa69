"""The ORO socket beside REST and KnowledgeCore: the same workload over each path, in one run.

Run ``taskset -c 1 python -m bench.oro_socket [--quick]``. It starts ``oro serve --memory`` in its
own process with the ORO socket on a free loopback port, and, with the ``bench`` extra installed
(Python <= 3.11), KnowledgeCore 2.8.10 itself on another (its own main loop, bound to loopback,
with the same ontology, ``ontologies/commonsense.ttl``, and its reasoner, ``reasonable``). Both
are seeded alike: 100 boxes (so ``?x rdf:type Container`` has 100 rows, each inferred: Box ⊑
Container) and PATRICK's model. Then, for each row and path, one request at a time on one
kept-alive connection:

- *robot add*: an update of two new statements in the robot's model;
- *find, inferred type*: ``?x rdf:type Container`` (100 rows);
- *agent add*: an update of two new statements in PATRICK's model;
- *agent update*: in PATRICK's model, a functional property's value replaced
  (``W_BOX hasKnownLocation``, true and false in turn) and a new statement added;
- *10 clients × mixed rounds*: 10 threads at once, each with its own connection, each round a
  robot add and a find (as ``bench.server``'s row 6).

Paths: pykb 2.5.0 over our socket (what robots run), a minimal raw socket client (the server's
own cost, without pykb's), our REST client (``clients.KnowledgeClient``, kept alive), and pykb
against KnowledgeCore. Our paths take each row's samples in ten slices, in turn, so that they
meet the machine's varying load alike; KnowledgeCore's come after, on their own. A path that
cannot start (pykb or KnowledgeCore not installed) is left out, and the output says why. It
prints the machine and a speed reference, then p50 and p99 per row and path (a round's, for the
10 clients), the requests (or rounds) per second, and each path's ratio to REST and to
KnowledgeCore: of p50 for the one-client rows, of rounds per second for the 10 clients.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import json
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any, Final, Protocol

from bench._table import Summary, Table, format_duration, gc_paused, machine_line, time_calls
from bench.server import HOST, Server, free_port, running_server
from clients import KnowledgeClient

BOXES: Final = 100
FIND: Final = ["?x rdf:type Container"]
ONTOLOGY: Final = Path(__file__).resolve().parents[1] / "ontologies" / "commonsense.ttl"
CLIENTS: Final = 10
#: how long a thread of the 10-clients row may take before the bench gives up, in seconds
THREAD_TIMEOUT_S: Final = 600.0

PYKB: Final = "pykb over our socket"
RAW: Final = "raw socket"
REST: Final = "REST (our client)"
KNOWLEDGE_CORE: Final = "KnowledgeCore 2.8.10 (pykb)"

ROBOT_ADD: Final = "robot add 2 statements"
FIND_ROW: Final = "find, inferred type (100 rows)"
AGENT_ADD: Final = "agent add 2 statements"
AGENT_UPDATE: Final = "agent update (functional value replaced)"
MIXED: Final = f"{CLIENTS} clients × rounds of robot add + find"
ONE_CLIENT_ROWS: Final = (ROBOT_ADD, FIND_ROW, AGENT_ADD, AGENT_UPDATE)

#: KnowledgeCore's own main loop, without ROS (its script's ``--no-ros`` fails), bound to
#: loopback (its server binds every interface)
_KC_LAUNCHER: Final = """
import asyncore, runpy, sys
from pathlib import Path
ns = runpy.run_path(str(Path(sys.executable).with_name("knowledge_core")), run_name="kc_script")
from knowledge_core.kb import KnowledgeCore
kb = KnowledgeCore([sys.argv[2]])
Server = ns["KnowledgeCoreServer"]
Server.handle_accept.__globals__["kb"] = kb
Server.bind = lambda self, address: asyncore.dispatcher.bind(self, ("127.0.0.1", address[1]))
Server(int(sys.argv[1]), kb)
print("ready", flush=True)
while True:
    asyncore.loop(timeout=0.02, count=1)
    kb.process()
"""


class Client(Protocol):
    """One connection of one path: the workload's calls, by row."""

    def add(self, statements: list[str]) -> object: ...
    def robot_add(self, name: str) -> object: ...
    def find(self) -> object: ...
    def agent_add(self, name: str) -> object: ...
    def agent_update(self, i: int) -> object: ...
    def close(self) -> None: ...


def _two(name: str) -> list[str]:
    return [f"{name} rdf:type Chair", f"{name} isOn TABLE"]


def _functional(i: int) -> list[str]:
    return [f"W_BOX hasKnownLocation {'true' if i % 2 else 'false'}", f"u{i} isOn TABLE"]


class RawSocket:
    """The ORO protocol by hand: one request, one reply."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=60)
        self.buffer = b""

    def call(self, method: str, *args: object) -> Any:
        lines = [method, *(json.dumps(a) for a in args), "#end#"]
        self.sock.sendall("\n".join(lines).encode())
        while b"#end#\n" not in self.buffer:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise RuntimeError("the server closed the connection")
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"#end#\n", 1)
        status, _, value = raw.decode().partition("\n")
        if status != "ok":
            raise RuntimeError(raw.decode())
        return json.loads(value) if value.strip() else None

    def add(self, statements: list[str]) -> object:
        return self.call("update", statements)

    def robot_add(self, name: str) -> object:
        return self.add(_two(name))

    def find(self) -> object:
        return self.call("find", FIND)

    def agent_add(self, name: str) -> object:
        return self.call("update", _two(name), ["PATRICK"])

    def agent_update(self, i: int) -> object:
        return self.call("update", _functional(i), ["PATRICK"])

    def close(self) -> None:
        self.sock.close()


class Pykb:
    """pykb 2.5.0 (untyped), the calls robots make."""

    def __init__(self, port: int) -> None:
        self.kb = importlib.import_module("kb").KB(host="127.0.0.1", port=port)

    def add(self, statements: list[str]) -> object:
        return self.kb.update(statements)

    def robot_add(self, name: str) -> object:
        return self.add(_two(name))

    def find(self) -> object:
        return self.kb.find(FIND)

    def agent_add(self, name: str) -> object:
        return self.kb.update(_two(name), models=["PATRICK"])

    def agent_update(self, i: int) -> object:
        return self.kb.update(_functional(i), models=["PATRICK"])

    def close(self) -> None:
        self.kb.close()


class Rest:
    """Our own client over REST (``clients.KnowledgeClient``, one kept-alive connection)."""

    def __init__(self, url: str) -> None:
        self.kb = KnowledgeClient(url)
        self.patrick = self.kb.model("PATRICK")

    def add(self, statements: list[str]) -> object:
        return self.kb.update(statements)

    def robot_add(self, name: str) -> object:
        return self.add(_two(name))

    def find(self) -> object:
        return self.kb.find(FIND)

    def agent_add(self, name: str) -> object:
        return self.patrick.update(_two(name))

    def agent_update(self, i: int) -> object:
        return self.patrick.update(_functional(i))

    def close(self) -> None:
        self.kb.close()


@dataclass(frozen=True)
class Route:
    name: str
    connect: Callable[[], Client]
    #: a prefix that keeps this path's names apart from the others' (one server, shared)
    prefix: str


@dataclass(frozen=True)
class Result:
    summary: Summary
    #: requests (or rounds, for the 10 clients) per second
    rate: float


@contextlib.contextmanager
def knowledge_core(log_dir: Path) -> Iterator[Server]:
    """KnowledgeCore on a free loopback port; :class:`LookupError` saying why it cannot start."""
    if importlib.util.find_spec("knowledge_core") is None:
        raise LookupError("KnowledgeCore is not installed (the bench extra, Python <= 3.11)")
    port = free_port()
    log = (log_dir / "knowledge_core.log").open("wb")
    command = [sys.executable, "-W", "ignore", "-c", _KC_LAUNCHER, str(port), str(ONTOLOGY)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=log)
    try:
        assert process.stdout is not None
        if process.stdout.readline().strip() != b"ready":
            log.flush()
            tail = (log_dir / "knowledge_core.log").read_text(errors="replace")[-500:]
            raise LookupError(f"KnowledgeCore did not start: {tail}")
        yield Server(HOST, port, process.pid)
    finally:
        process.kill()
        process.wait(timeout=10)
        log.close()


def _seed(port: int) -> None:
    seeder = RawSocket(port)
    seeder.call("update", [f"box{i} rdf:type Box" for i in range(BOXES)])
    seeder.call("update", ["PATRICK rdf:type Human", "W_BOX rdf:type Box"])
    seeder.call("update", ["PATRICK rdf:type Human", "W_BOX rdf:type Box"], ["PATRICK"])
    assert len(seeder.call("find", FIND)) >= BOXES
    seeder.close()


#: how many slices each one-client row's samples are taken in, the paths in turn
SLICES: Final = 10


def _one_client_row(paths: Sequence[Route], row: str, samples: int, warmup: int) -> list[Result]:
    """One row over some paths of one server, its samples taken in :data:`SLICES` slices with
    the paths in turn, so that each path meets the machine's load as it varies alike."""
    clients = [path.connect() for path in paths]
    seconds: list[list[float]] = [[] for _ in paths]
    try:
        calls = [_calls(c, path.prefix)[row] for c, path in zip(clients, paths, strict=True)]
        for call in calls:
            time_calls(call, samples=0, warmup=warmup)
        done = warmup  # fresh names in each slice: i goes on from where the last one stopped
        for k in range(SLICES):
            size = (samples - len(seconds[0])) // (SLICES - k)
            for call, kept in zip(calls, seconds, strict=True):
                kept.extend(time_calls(_from(call, done), samples=size))
            done += size
    finally:
        for client in clients:
            client.close()
    return [Result(Summary.of(kept), len(kept) / sum(kept)) for kept in seconds]


def _from(call: Callable[[int], object], offset: int) -> Callable[[int], object]:
    return lambda i: call(offset + i)


def _calls(client: Client, prefix: str) -> dict[str, Callable[[int], object]]:
    return {
        ROBOT_ADD: lambda i: client.robot_add(f"{prefix}r{i}"),
        FIND_ROW: lambda i: client.find(),
        AGENT_ADD: lambda i: client.agent_add(f"{prefix}a{i}"),
        AGENT_UPDATE: client.agent_update,
    }


#: one round of one client: its connection and a fresh name for what it adds
Round = Callable[[Client, str], object]


def robot_round(client: Client, name: str) -> object:
    """This bench's round: a robot add (two new statements), then the find (100 rows)."""
    client.robot_add(name)
    return client.find()


@dataclass(frozen=True)
class Mixed:
    """What the 10-clients row measured: rounds per second and each round's latency, and the
    CPU time the load generator (this process) spent in it."""

    result: Result
    #: this process's CPU time over the timed rounds, in seconds
    client_cpu_s: float


def mixed(
    path: Route,
    rounds: int,
    warmup: int,
    one_round: Round = robot_round,
    warm: Round | None = None,
) -> Mixed:
    """``CLIENTS`` threads at once, each on its own connection, each doing ``warmup`` rounds of
    ``warm`` (``one_round`` unless given), then, all together, ``rounds`` timed rounds."""
    start = threading.Barrier(CLIENTS + 1)
    latencies: list[list[float]] = [[] for _ in range(CLIENTS)]
    failures: list[BaseException] = []
    warm_round = one_round if warm is None else warm

    # connected one after another, as robots connect at start-up (KnowledgeCore's listen
    # backlog of 5 refuses a storm: the ORO socket's tests cover that one)
    clients = [path.connect() for _ in range(CLIENTS)]

    def loop(k: int) -> None:
        client = clients[k]
        try:
            for i in range(warmup):
                warm_round(client, f"{path.prefix}w{k}_{i}")
            start.wait(THREAD_TIMEOUT_S)
            for i in range(rounds):
                began = time.perf_counter_ns()
                one_round(client, f"{path.prefix}m{k}_{i}")
                latencies[k].append((time.perf_counter_ns() - began) / 1e9)
        except BaseException as error:  # noqa: BLE001 - handed to the main thread, which raises
            failures.append(error)
            start.abort()
        finally:
            client.close()

    threads = [threading.Thread(target=loop, args=(k,), daemon=True) for k in range(CLIENTS)]
    for thread in threads:
        thread.start()
    with gc_paused():
        with contextlib.suppress(threading.BrokenBarrierError):
            start.wait(THREAD_TIMEOUT_S)
        began, cpu_began = time.perf_counter(), time.process_time()
        for thread in threads:
            thread.join(THREAD_TIMEOUT_S)
        elapsed, cpu = time.perf_counter() - began, time.process_time() - cpu_began
    if failures:
        raise RuntimeError(f"{path.name}: a client failed: {failures[0]!r}") from failures[0]
    samples = [d for mine in latencies for d in mine]
    if len(samples) != CLIENTS * rounds:
        raise RuntimeError(f"{path.name}: {len(samples)} rounds of {CLIENTS * rounds} timed")
    return Mixed(Result(Summary.of(samples), len(samples) / elapsed), cpu)


def _reference_s() -> float:
    """A fixed pure-Python loop in this process: the machine's speed, for scale."""
    began = time.perf_counter()
    total = 0
    for i in range(2_000_000):
        total += i
    return time.perf_counter() - began


def _paths(url: str, oro_port: int, skipped: list[str]) -> list[Route]:
    paths: list[Route] = []
    if importlib.util.find_spec("kb") is not None:
        paths.append(Route(PYKB, lambda: Pykb(oro_port), "k"))
    else:
        skipped.append(f"{PYKB}: pykb is not installed (it needs Python <= 3.11)")
    paths.append(Route(RAW, lambda: RawSocket(oro_port), "s"))
    paths.append(Route(REST, lambda: Rest(url), "h"))
    return paths


def run(samples: int, warmup: int, rounds: int) -> str:
    skipped: list[str] = []
    results: dict[tuple[str, str], Result] = {}
    oro_port = free_port()
    with contextlib.ExitStack() as stack:
        logs = Path(stack.enter_context(TemporaryDirectory()))
        server = stack.enter_context(running_server(logs, {"ORO_ORO_PORT": str(oro_port)}))
        _seed(oro_port)
        paths = _paths(server.url, oro_port, skipped)
        try:
            kc_port = stack.enter_context(knowledge_core(logs)).port
        except LookupError as why:
            skipped.append(f"{KNOWLEDGE_CORE}: {why}")
        else:
            if importlib.util.find_spec("kb") is None:
                skipped.append(f"{KNOWLEDGE_CORE}: pykb is not installed")
            else:
                _seed(kc_port)
                paths.append(Route(KNOWLEDGE_CORE, lambda: Pykb(kc_port), "c"))
        # our paths in turn (one server); KnowledgeCore on its own, after: what a server does
        # after its reply (KnowledgeCore's reasoner) would land on the other's samples
        groups = [[p for p in paths if p.name != KNOWLEDGE_CORE]]
        groups += [[p] for p in paths if p.name == KNOWLEDGE_CORE]
        for row in ONE_CLIENT_ROWS:
            for group in groups:
                found = _one_client_row(group, row, samples, warmup)
                results.update(((row, p.name), r) for p, r in zip(group, found, strict=True))
        for path in paths:
            results[(MIXED, path.name)] = mixed(path, rounds, warmup=max(1, rounds // 10)).result
    return render(results, [p.name for p in paths], skipped, samples, warmup, rounds)


def _speed(results: dict[tuple[str, str], Result], row: str, path: str) -> float | None:
    """What the ratios compare: 1 / p50 for one client, rounds per second for the 10."""
    found = results.get((row, path))
    if found is None:
        return None
    return found.rate if row == MIXED else 1 / found.summary.p50


def render(
    results: dict[tuple[str, str], Result],
    paths: Sequence[str],
    skipped: Sequence[str],
    samples: int,
    warmup: int,
    rounds: int,
) -> str:
    columns = ["operation", "path", "p50", "p99", "per s", "vs REST", "vs KnowledgeCore"]
    table = Table(columns, align="llrrrrr")
    for row in (*ONE_CLIENT_ROWS, MIXED):
        rest, kc = _speed(results, row, REST), _speed(results, row, KNOWLEDGE_CORE)
        for path in paths:
            result = results[(row, path)]
            mine = _speed(results, row, path)
            assert mine is not None
            table.add_row(
                row,
                path,
                format_duration(result.summary.p50),
                format_duration(result.summary.p99),
                f"{result.rate:,.0f}",
                "—" if rest is None else f"{mine / rest:.1f}×",
                "—" if kc is None else f"{mine / kc:.1f}×",
            )
    lines = [
        machine_line(["pyoxigraph", "fastapi", "uvicorn", "pykb", "KnowledgeCore", "rdflib"]),
        f"reference: a 2M-step Python loop takes {format_duration(_reference_s())}",
        f"{samples} samples per row and path ({warmup} warm-up), one connection each;"
        f" {CLIENTS} clients × {rounds} rounds each",
        table.render(),
        "vs: p50 over p50 (one client); rounds per second over rounds per second (10 clients)",
    ]
    lines += [f"left out: {why}" for why in skipped]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.oro_socket", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a few samples (seconds)")
    args = parser.parse_args(argv)
    samples, warmup, rounds = (30, 5, 5) if args.quick else (300, 30, 40)
    print(run(samples, warmup, rounds))
    return 0


if __name__ == "__main__":
    sys.exit(main())
