"""The knowledge server's benchmark: latency and throughput over real loopback HTTP.

Run ``python -m bench.server [--quick]``. It starts ``oro serve --memory`` in its own process on
a free loopback port, seeds ``myself`` and ``PATRICK`` with the core benchmark's scene (~1k
triples each), and prints one table: p50 and p99 per row (rounds/s for the concurrent rows), the
server's own CPU time per operation and the load generator's (this process's), the target, and
whether it is met. Progress goes to stderr, the table to stdout.

Rows:

0. the round-trip floor, ``GET /health``, with each client (http.client, httpx): what any
   request costs before the knowledge base does anything;
1. add 2 statements (``X_i rdf:type Chair``, ``X_i isOn TABLE_0``: both have inferences);
2. find ``?x rdf:type Container`` (inferred: boxes are asserted), 5 results;
3. and 4. the same add and find in PATRICK's model (an agent's);
5. model creation, ``PUT /models/NEW_i``, a new name each time;
6. 10 concurrent clients, each doing rounds of add 2 + find 1 in ``myself``: rounds/s, and the
   p50/p99 of a round. 6a: 10 threads, each with its own keep-alive ``http.client``
   connection; 6b: the same with an ``httpx.Client`` each;
7. event delivery: a websocket subscriber (the ``websockets`` library) to ``?x isOn TABLE``;
   from just before the POST adding ``X_i isOn TABLE`` to the matching event's receipt. Each
   ``X_i`` is removed again (untimed) so the subscription's solutions stay as they were: none
   (7a), or 1,000 other objects on TABLE (7b), since then the stored matches are many;
8. starvation: a second server, with ~18k facts (~1k in the quick run) and a short query time
   limit; 0, 4 or 16 threads (8a, 8b, 8c) send heavy queries (a 4-way cross join, a regex over
   pairs of literals, the path ``(p|!p)*``, a 3-pattern find) that are all cut, while one
   connection sends a small ``ASK``: its p50/p99 (target p99 ≤ 1 s), and the server's CPU rate,
   its query processes included, in the second after the last cut.

The load generator is threads in this one process, not asyncio. Sync ``http.client`` costs the
least CPU per request of the clients at hand (httpx costs more per request, see row 0), and the
client process is GIL-bound to about one core, which leaves the server (one event loop, so
about one core too) the other of the two. httpx.AsyncClient costs more per request than sync
httpx, so asyncio tasks would measure the client more than the server. The server's CPU time
(``/proc/<pid>/stat``, Linux) separates what the server spends from what the client and the
scheduler add; the client's CPU time shows when the load generator, not the server, sets a rate
(with httpx, 10 threads cost about a core's worth per thousand rounds a second).
"""

from __future__ import annotations

import argparse
import contextlib
import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Final, TextIO, TypeVar

import httpx
import websockets.exceptions
import websockets.sync.client

from bench._table import (
    Summary,
    Table,
    format_duration,
    gc_paused,
    machine_line,
    reference,
    time_calls,
)
from bench.core import CONTAINERS, scene

ROOT: Final = Path(__file__).resolve().parents[1]
HOST: Final = "127.0.0.1"

#: Objects in each seeded model's scene: about 1k triples, asserted and inferred.
SCENE_OBJECTS: Final = 70
CLIENTS: Final = 10

# Targets, in seconds (and rounds per second).
ADD_TARGET: Final = 1e-3
FIND_TARGET: Final = 1e-3
CREATE_TARGET: Final = 5e-3
EVENT_P99_TARGET: Final = 5e-3
ROUNDS_TARGET: Final = 1_000.0

START_TIMEOUT_S: Final = 20.0
REQUEST_TIMEOUT_S: Final = 10.0
EVENT_TIMEOUT_S: Final = 5.0
#: The longest any client thread may take, start to end (a hung server fails the run).
THREAD_TIMEOUT_S: Final = 120.0

REFERENCES: Final = (
    "reference figures from the issue, for scale (other machines, other clients): "
    "oro-server (Java): add 22 ms, find 29 ms, 105 rounds/s; "
    "KnowledgeCore: add 49 ms, find 7 ms, 8.3 rounds/s."
)

T = TypeVar("T")


# --- configuration ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Config:
    quick: bool = False
    samples: int = 2000
    warmup: int = 200
    create_samples: int = 500
    create_warmup: int = 20
    #: rounds per client, in rows 6a and 6b
    rounds: int = 400
    round_warmup: int = 20
    event_samples: int = 1000
    event_warmup: int = 50
    #: rows 8: objects seeded (two facts each), the server's time limit (s), small queries
    heavy_facts: int = 9_000
    cut_s: float = 2.0
    small_samples: int = 100
    small_warmup: int = 5

    @classmethod
    def quick_config(cls) -> Config:
        return cls(
            quick=True,
            samples=100,
            warmup=20,
            create_samples=30,
            create_warmup=5,
            rounds=20,
            round_warmup=5,
            event_samples=50,
            event_warmup=10,
            heavy_facts=500,
            cut_s=0.5,
            small_samples=10,
            small_warmup=2,
        )


@dataclass(slots=True)
class Row:
    number: str
    operation: str
    model: str
    summary: Summary
    #: the server process's CPU time per operation (or per round), in seconds
    server_cpu: float | None
    #: a latency target on p50 (or p99 with ``on_p99``), in seconds
    target: float | None = None
    on_p99: bool = False
    #: rounds per second, with its own target
    rate: float | None = None
    rate_target: float | None = None
    #: this process's CPU time per operation (the load generator's), in seconds
    client_cpu: float | None = None
    #: rows 8: the server's CPU time per second (its query processes included) in the second
    #: after the last cut, in cores
    cpu_after_cut: float | None = None

    @property
    def target_text(self) -> str:
        if self.rate_target is not None:
            return f"≥ {self.rate_target:,.0f} rounds/s"
        if self.target is None:
            return "—"
        return f"{'p99' if self.on_p99 else 'p50'} ≤ {self.target * 1e3:g} ms"

    @property
    def status(self) -> str:
        if self.rate_target is not None:
            return "ok" if self.rate is not None and self.rate >= self.rate_target else "MISSED"
        if self.target is None:
            return "—"
        measured = self.summary.p99 if self.on_p99 else self.summary.p50
        return "ok" if measured <= self.target else "MISSED"


def _check(condition: bool, what: str) -> None:
    if not condition:
        raise RuntimeError(f"benchmark sanity check failed: {what}")


# --- the server and the clients --------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Server:
    host: str
    port: int
    pid: int

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def cpu_seconds(self) -> float | None:
        """The server process's user + system CPU time so far (``None`` off Linux)."""
        try:
            stat = Path(f"/proc/{self.pid}/stat").read_text()
        except OSError:
            return None
        fields = stat.rsplit(")", 1)[1].split()  # after the command name, which may hold spaces
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def cpu_per_op(self, ops: int, work: Callable[[], T]) -> tuple[T, CpuPerOp]:
        """``work()``'s result, and the CPU time during it divided by ``ops``: the server's,
        and this process's (the load generator's, all its threads)."""
        before, client_before = self.cpu_seconds(), time.process_time()
        result = work()
        after, client_after = self.cpu_seconds(), time.process_time()
        client = (client_after - client_before) / ops
        if before is None or after is None:
            return result, CpuPerOp(None, client)
        return result, CpuPerOp((after - before) / ops, client)


@dataclass(frozen=True, slots=True)
class CpuPerOp:
    """CPU time per operation (or per round), in seconds."""

    #: the server process's user + system time (``None`` off Linux)
    server: float | None
    #: this process's: the load generator's (when it nears a core, it is what limits a rate)
    client: float


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((HOST, 0))
        port: int = sock.getsockname()[1]
        return port


@contextlib.contextmanager
def running_server(
    log_dir: Path,
    settings: dict[str, str] | None = None,
    name: str = "server",
    start_timeout_s: float = START_TIMEOUT_S,
) -> Iterator[Server]:
    """``oro serve --memory`` on a free loopback port (with some ``ORO_*`` settings), healthy
    within ``start_timeout_s``; stopped (then killed) after."""
    port = free_port()
    env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
    env["ORO_ORO_PORT"] = "0"  # no ORO socket unless asked (6969 may be taken)
    env.update(settings or {})
    log_path = log_dir / f"{name}.log"
    log: IO[bytes] = log_path.open("wb")
    command = [sys.executable, "-m", "oro_server.cli", "serve", "--memory"]
    command += ["--host", HOST, "--port", str(port)]
    process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=log, stderr=log)
    try:
        _wait_healthy(process, port, log_path, start_timeout_s)
        yield Server(HOST, port, process.pid)
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=10)
        log.close()


def _wait_healthy(
    process: subprocess.Popen[bytes], port: int, log_path: Path, timeout_s: float = START_TIMEOUT_S
) -> None:
    deadline = time.monotonic() + timeout_s
    last = "no attempt"
    with httpx.Client(base_url=f"http://{HOST}:{port}", timeout=0.25, trust_env=False) as client:
        while time.monotonic() < deadline:
            if process.poll() is not None:
                raise RuntimeError(f"oro serve exited: {log_path.read_text(errors='replace')}")
            try:
                if client.get("/health").status_code == 200:
                    return
            except httpx.HTTPError as error:
                last = repr(error)
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(timeout=0.02)  # paces the polls; the server should not exit
    raise RuntimeError(f"oro serve not healthy in {timeout_s:g} s ({last})")


class Http:
    """One keep-alive connection (``http.client``): JSON in, JSON out, status checked."""

    def __init__(self, host: str, port: int) -> None:
        self._connection = http.client.HTTPConnection(host, port, timeout=REQUEST_TIMEOUT_S)

    def call(self, method: str, path: str, body: object = None, expect: int = 200) -> Any:
        data = None if body is None else json.dumps(body).encode()
        headers = {"content-type": "application/json"} if data is not None else {}
        for attempt in (1, 2):
            try:
                self._connection.request(method, path, body=data, headers=headers)
                response = self._connection.getresponse()
                payload = response.read()
                break
            except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError):
                # the server closed an idle keep-alive connection: reconnect once
                self._connection.close()
                if attempt == 2:
                    raise
        if response.status != expect:
            raise RuntimeError(f"{method} {path}: {response.status} {payload[:300]!r}")
        return json.loads(payload)

    def post(self, path: str, body: object) -> Any:
        return self.call("POST", path, body)

    def close(self) -> None:
        self._connection.close()


def _add(name: str, table: str = "TABLE_0") -> dict[str, list[str]]:
    return {"add": [f"{name} rdf:type Chair", f"{name} isOn {table}"]}


FIND_CONTAINERS: Final = {"patterns": ["?x rdf:type Container"]}


# --- the rows --------------------------------------------------------------------------------


def seed(client: Http) -> dict[str, int]:
    """Both models hold the scene; returns their sizes (asserted and inferred triples)."""
    client.call("PUT", "/models/PATRICK", expect=201)
    sizes: dict[str, int] = {}
    for model in ("myself", "PATRICK"):
        client.post(f"/models/{model}/statements", {"add": scene(SCENE_OBJECTS)})
        facts = client.call("GET", f"/models/{model}/facts?inferred=true")
        sizes[model] = len(facts["statements"])
    return sizes


def bench_latencies(
    client: Http, server: Server, cfg: Config, progress: Callable[[str], None]
) -> list[Row]:
    """Rows 0 to 5: one request at a time on one keep-alive connection."""
    rows: list[Row] = []

    def timed(
        number: str,
        operation: str,
        model: str,
        call: Callable[[int], object],
        samples: int,
        warmup: int,
        target: float | None = None,
    ) -> Row:
        durations, cpu = server.cpu_per_op(
            samples + warmup, lambda: time_calls(call, samples=samples, warmup=warmup)
        )
        summary = Summary.of(durations)
        return Row(number, operation, model, summary, cpu.server, target, client_cpu=cpu.client)

    progress("row 0: round-trip floor")
    floor = "round-trip floor: GET /health"
    rows.append(
        timed(
            "0a",
            f"{floor} (http.client)",
            "—",
            lambda i: client.call("GET", "/health"),
            cfg.samples,
            cfg.warmup,
        )
    )
    with httpx.Client(base_url=server.url, timeout=REQUEST_TIMEOUT_S, trust_env=False) as hx:
        rows.append(
            timed(
                "0b",
                f"{floor} (httpx)",
                "—",
                lambda i: hx.get("/health").raise_for_status(),
                cfg.samples,
                cfg.warmup,
            )
        )

    for number, model in (("1", "myself"), ("3", "PATRICK")):
        progress(f"rows {number} and {int(number) + 1}: add and find in {model}")
        path = f"/models/{model}"

        def add(i: int, p: str = path) -> object:
            return client.post(f"{p}/statements", _add(f"X_{i}"))

        def find(i: int, p: str = path) -> object:
            return client.post(f"{p}/find", FIND_CONTAINERS)

        operation = "add 2 statements (inference on)"
        adds = timed(number, operation, model, add, cfg.samples, cfg.warmup, ADD_TARGET)
        reply = client.post(f"{path}/statements", _add("X_PROBE"))
        inferred = [s for c in reply["changes"].values() for s in c["inferred_added"]]
        _check("X_PROBE isAt TABLE_0" in inferred, f"add infers isAt in {model}: {inferred}")
        operation = f"find ?x a Container ({CONTAINERS} inferred hits)"
        finds = timed(
            str(int(number) + 1), operation, model, find, cfg.samples, cfg.warmup, FIND_TARGET
        )
        found = client.post(f"{path}/find", FIND_CONTAINERS)["results"]
        _check(len(found) == CONTAINERS, f"find returns the {CONTAINERS} boxes: {found}")
        rows += [adds, finds]

    progress("row 5: model creation")
    creations = timed(
        "5",
        "model creation: PUT /models/NEW_i",
        "NEW_i",
        lambda i: client.call("PUT", f"/models/NEW_{i}", expect=201),
        cfg.create_samples,
        cfg.create_warmup,
        CREATE_TARGET,
    )
    rows.append(creations)
    return rows


def bench_concurrent(
    number: str, client_kind: str, server: Server, cfg: Config, progress: Callable[[str], None]
) -> Row:
    """``CLIENTS`` threads, each with its own keep-alive client, doing mixed rounds at once."""
    progress(f"row {number}: {CLIENTS} concurrent clients ({client_kind}), {cfg.rounds} rounds")
    start = threading.Barrier(CLIENTS + 1)
    latencies: list[list[float]] = [[] for _ in range(CLIENTS)]
    failures: list[Exception] = []

    def client_loop(k: int) -> None:
        post: Callable[[str, object], object]
        close: Callable[[], None]
        if client_kind == "http.client":
            lean = Http(server.host, server.port)
            post, close = lean.post, lean.close
        else:
            hx = httpx.Client(base_url=server.url, timeout=REQUEST_TIMEOUT_S, trust_env=False)

            def post(path: str, body: object) -> object:
                return hx.post(path, json=body).raise_for_status().json()

            close = hx.close
        try:
            for i in range(cfg.round_warmup):  # connect and warm up before the clock starts
                post("/models/myself/statements", _add(f"W{number}_{k}_{i}", f"TABLE_{k}"))
            start.wait(timeout=THREAD_TIMEOUT_S)
            mine = latencies[k]
            for i in range(cfg.rounds):
                begin = time.perf_counter_ns()
                post("/models/myself/statements", _add(f"C{number}_{k}_{i}", f"TABLE_{k}"))
                post("/models/myself/find", FIND_CONTAINERS)
                mine.append((time.perf_counter_ns() - begin) / 1e9)
        except Exception as error:  # noqa: BLE001 handed to the main thread, which raises it
            failures.append(error)
            start.abort()
        finally:
            close()

    threads = [
        threading.Thread(target=client_loop, args=(k,), name=f"client-{k}", daemon=True)
        for k in range(CLIENTS)
    ]
    for thread in threads:
        thread.start()

    def clients_run() -> float:
        with contextlib.suppress(threading.BrokenBarrierError):  # a client failed: see below
            start.wait(timeout=THREAD_TIMEOUT_S)
        began = time.perf_counter()
        for thread in threads:
            thread.join(timeout=THREAD_TIMEOUT_S)
        return time.perf_counter() - began

    with gc_paused():
        elapsed, cpu = server.cpu_per_op(CLIENTS * cfg.rounds, clients_run)
    if failures:
        raise RuntimeError(f"a client failed: {failures[0]!r}") from failures[0]
    _check(not any(t.is_alive() for t in threads), "every client finished")
    samples = [d for client in latencies for d in client]
    _check(len(samples) == CLIENTS * cfg.rounds, "every round was timed")
    return Row(
        number,
        f"{CLIENTS} clients, rounds of add 2 + find 1 ({client_kind}, threads)",
        "myself",
        Summary.of(samples),
        cpu.server,
        rate=len(samples) / elapsed,
        rate_target=ROUNDS_TARGET,
        client_cpu=cpu.client,
    )


class Subscriber:
    """A websocket subscriber in its own thread: when each binding of ``x`` arrived."""

    def __init__(self, url: str) -> None:
        self._stack = contextlib.ExitStack()
        self._socket = self._stack.enter_context(
            websockets.sync.client.connect(
                url, proxy=None, compression=None, open_timeout=REQUEST_TIMEOUT_S
            )
        )
        self._arrived: dict[str, int] = {}
        self._changed = threading.Condition()
        self._error: Exception | None = None
        self._socket.send(json.dumps({"subscribe": {"patterns": ["?x isOn TABLE"]}}))
        reply = json.loads(self._socket.recv(timeout=REQUEST_TIMEOUT_S))
        _check("subscribed" in reply, f"the subscription is accepted: {reply}")
        self._thread = threading.Thread(target=self._listen, name="subscriber", daemon=True)
        self._thread.start()

    def _listen(self) -> None:
        try:
            for message in self._socket:
                received = time.perf_counter_ns()
                event = json.loads(message)
                with self._changed:
                    for binding in event.get("bindings", ()):
                        self._arrived[binding["x"]] = received
                    self._changed.notify_all()
        except websockets.exceptions.ConnectionClosed:
            pass
        except Exception as error:  # noqa: BLE001 handed to the waiting thread, which raises it
            with self._changed:
                self._error = error
                self._changed.notify_all()

    def arrival(self, name: str, timeout: float) -> int:
        """When the event binding ``x`` to ``name`` arrived (``perf_counter_ns``)."""
        with self._changed:
            done = self._changed.wait_for(
                lambda: name in self._arrived or self._error is not None, timeout
            )
            if self._error is not None:
                raise RuntimeError("the subscriber failed") from self._error
            if not done:
                raise RuntimeError(f"no event for {name} within {timeout:g} s")
            return self._arrived.pop(name)

    def close(self) -> None:
        self._stack.close()
        self._thread.join(timeout=REQUEST_TIMEOUT_S)


#: Objects already on TABLE (matching the subscription) in row 7b.
CROWD: Final = 1_000


def bench_events(
    number: str,
    crowd: int,
    client: Http,
    server: Server,
    cfg: Config,
    progress: Callable[[str], None],
) -> Row:
    """Add ``EV_i isOn TABLE``, wait for its event, remove it (untimed), with ``crowd`` other
    objects on TABLE all along (the subscription's solutions, its baseline)."""
    progress(f"row {number}: event delivery, {crowd:,} objects already on TABLE")
    if crowd:
        client.post(
            "/models/myself/statements", {"add": [f"CROWD_{j} isOn TABLE" for j in range(crowd)]}
        )
    subscriber = Subscriber(f"ws://{server.host}:{server.port}/events")
    n = cfg.event_warmup + cfg.event_samples

    def deliveries() -> list[float]:
        latencies: list[float] = []
        for i in range(n):
            statement = f"EV{number}_{i} isOn TABLE"
            begin = time.perf_counter_ns()
            client.post("/models/myself/statements", {"add": [statement]})
            arrived = subscriber.arrival(f"EV{number}_{i}", EVENT_TIMEOUT_S)
            if i >= cfg.event_warmup:
                latencies.append((arrived - begin) / 1e9)
            client.post("/models/myself/statements", {"remove": [statement]})
        return latencies

    try:
        with gc_paused():
            latencies, cpu = server.cpu_per_op(n, deliveries)
    finally:
        subscriber.close()
    if crowd:
        client.post("/models/myself/statements", {"remove": ["?x isOn TABLE"]})
    return Row(
        number,
        f"event: add X_i isOn TABLE → ws subscriber; {crowd:,} others on TABLE",
        "myself",
        Summary.of(latencies),
        cpu.server,
        EVENT_P99_TARGET,
        on_p99=True,
        client_cpu=cpu.client,
    )


# --- starvation: small queries while heavy ones are cut ---------------------------------------

#: How many heavy clients run at once in rows 8a, 8b, 8c.
HEAVY_CLIENTS: Final = (0, 4, 16)
SMALL_P99_TARGET: Final = 1.0
ORO: Final = "http://kb.openrobots.org#"
SPARQL_PATH: Final = "/models/myself/sparql"
#: What a heavy client sends, in turn: each runs far past the limit over the seeded facts.
HEAVY: Final[tuple[tuple[str, str, str], ...]] = (
    ("sparql", "cross join", "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . ?j ?k ?l }"),
    (
        "sparql",
        "regex over every pair of literals",
        "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f"
        ' FILTER(REGEX(CONCAT(STR(?c), STR(?f)), "^(a|aa)+$")) }',
    ),
    (
        "sparql",
        "property path",
        f"SELECT (COUNT(*) AS ?n) WHERE {{ ?s (<{ORO}isAt>|!<{ORO}isAt>)* ?o }}",
    ),
    (
        "find",
        "3-pattern cross join",
        json.dumps({"patterns": ["?a ?b ?c", "?d ?e ?f", "?g ?h ?i"]}),
    ),
)
SMALL_ASK: Final = f"ASK {{ <{ORO}OBJ_1> <{ORO}isAt> ?where }}"


def tree_cpu_seconds(pid: int) -> float | None:
    """CPU time of a process and of its children (reaped: ``cutime``, ``cstime``; running:
    their own), in seconds (``None`` off Linux)."""
    tick = os.sysconf("SC_CLK_TCK")

    def fields(p: int) -> list[str]:
        return Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()

    try:
        own = fields(pid)
        total = sum(int(own[i]) for i in (11, 12, 13, 14))
        for task in Path(f"/proc/{pid}/task").iterdir():
            for child in (task / "children").read_text().split():
                with contextlib.suppress(OSError):  # it may be reaped meanwhile
                    theirs = fields(int(child))
                    total += int(theirs[11]) + int(theirs[12])
    except OSError:
        return None
    return total / tick


def _sparql_request(connection: http.client.HTTPConnection, query: str) -> int:
    connection.request(
        "POST",
        SPARQL_PATH,
        body=query.encode(),
        headers={"content-type": "application/sparql-query"},
    )
    response = connection.getresponse()
    response.read()
    return response.status


def _heavy_client(server: Server, k: int, stop: threading.Event, statuses: list[int]) -> None:
    """Send heavy queries in turn (starting at the ``k``-th) until ``stop``; record each
    answer's status."""
    connection = http.client.HTTPConnection(server.host, server.port, timeout=THREAD_TIMEOUT_S)
    try:
        i = k
        while not stop.is_set():
            kind, _, text = HEAVY[i % len(HEAVY)]
            if kind == "sparql":
                status = _sparql_request(connection, text)
            else:
                connection.request(
                    "POST",
                    "/models/myself/find",
                    body=text.encode(),
                    headers={"content-type": "application/json"},
                )
                response = connection.getresponse()
                response.read()
                status = response.status
            statuses.append(status)
            i += 1
    finally:
        connection.close()


def seed_heavy(client: Http, facts: int) -> int:
    """``facts`` objects, each somewhere and labelled; returns the model's size."""
    batch = 1000
    for start in range(0, facts, batch):
        statements = []
        for i in range(start, min(start + batch, facts)):
            statements.append(f"OBJ_{i} isAt PLACE_{i % 50}")
            statements.append(f'OBJ_{i} rdfs:label "object {i}"')
        client.post("/models/myself/statements", {"add": statements})
    return len(client.call("GET", "/models/myself/facts?inferred=true")["statements"])


def bench_starvation(cfg: Config, log_dir: Path, progress: Callable[[str], None]) -> list[Row]:
    """Rows 8a-8c: one client's small ASK, one at a time, while N clients send heavy queries
    that are cut at the server's time limit; then the server's CPU rate (its process and its
    query processes) in the second after the last cut."""
    rows: list[Row] = []
    env = {"ORO_QUERY_TIMEOUT_S": str(cfg.cut_s)}
    with running_server(log_dir, env, name="starvation") as server:
        client = Http(server.host, server.port)
        try:
            progress(f"rows 8: seeding {cfg.heavy_facts:,} objects (time limit {cfg.cut_s:g} s)")
            size = seed_heavy(client, cfg.heavy_facts)
            small = http.client.HTTPConnection(server.host, server.port, timeout=THREAD_TIMEOUT_S)
            for letter, n in zip("abc", HEAVY_CLIENTS, strict=True):
                progress(f"row 8{letter}: small ASK while {n} heavy queries are cut")
                rows.append(_starvation_row(f"8{letter}", n, size, server, small, cfg))
            small.close()
        finally:
            client.close()
    return rows


def _starvation_row(
    number: str,
    n: int,
    size: int,
    server: Server,
    small: http.client.HTTPConnection,
    cfg: Config,
) -> Row:
    stop = threading.Event()
    statuses: list[int] = []
    threads = [
        threading.Thread(target=_heavy_client, args=(server, k, stop, statuses), daemon=True)
        for k in range(n)
    ]
    for thread in threads:
        thread.start()
    # the heavy queries are under way once the server runs a process for most of them
    started = time.perf_counter()
    while (len(_children(server.pid)) < n * 3 // 4) and time.perf_counter() - started < cfg.cut_s:
        stop.wait(0.01)

    refused: list[int] = []

    def ask(_: int) -> object:
        status = _sparql_request(small, SMALL_ASK)
        if status != 200:  # what starvation looks like: counted, and the row MISSED
            refused.append(status)
        return status

    durations = time_calls(ask, samples=cfg.small_samples, warmup=cfg.small_warmup)
    stop.set()
    for thread in threads:
        thread.join(THREAD_TIMEOUT_S)
    _check(not any(t.is_alive() for t in threads), "a heavy client hung")
    _check(set(statuses) <= {200, 503}, f"heavy queries answered {sorted(set(statuses))}")
    # the second after the last cut (every heavy client has had its last answer)
    window_start, before_cpu = time.perf_counter(), tree_cpu_seconds(server.pid)
    threading.Event().wait(1.0)  # the one-second window
    after_cpu = tree_cpu_seconds(server.pid)
    rate = None
    if before_cpu is not None and after_cpu is not None:
        rate = (after_cpu - before_cpu) / (time.perf_counter() - window_start)
    cuts = statuses.count(503)
    operation = f"small ASK, {n} heavy clients ({cuts} of {len(statuses)} cut)"
    if refused:
        operation += f", {len(refused)} ASK refused ({'/'.join(map(str, sorted(set(refused))))})"
    return Row(
        number,
        operation,
        f"myself ({size:,})",
        Summary.of(durations),
        None,
        # an ASK refused misses the target whatever its latency
        SMALL_P99_TARGET if not refused else 0.0,
        on_p99=True,
        cpu_after_cut=rate,
    )


def _children(pid: int) -> list[str]:
    found: list[str] = []
    with contextlib.suppress(OSError):
        for task in Path(f"/proc/{pid}/task").iterdir():
            found += (task / "children").read_text().split()
    return found


# --- the report ------------------------------------------------------------------------------


def render(rows: Sequence[Row], sizes: dict[str, int], cfg: Config, elapsed: float) -> str:
    table = Table(
        [
            "#",
            "operation",
            "model",
            "n",
            "p50",
            "p99",
            "rounds/s",
            "server CPU",
            "client CPU",
            "CPU after cut",
            "target",
            "status",
        ],
        align="lllrrrrrrrll",
    )
    for r in rows:
        table.add_row(
            r.number,
            r.operation,
            r.model,
            r.summary.n,
            format_duration(r.summary.p50),
            format_duration(r.summary.p99),
            "—" if r.rate is None else f"{r.rate:,.0f}",
            format_duration(r.server_cpu),
            format_duration(r.client_cpu),
            "—" if r.cpu_after_cut is None else f"{r.cpu_after_cut * 100:.1f} %",
            r.target_text,
            r.status,
        )
    cores = os.cpu_count() or "?"
    mode = "quick" if cfg.quick else "full"
    seeded = ", ".join(f"{model} {count:,} triples" for model, count in sizes.items())
    lines = [
        f"oro-shoes server benchmark ({mode} run; oro serve --memory on loopback; seeded: "
        f"{seeded}; took {elapsed:.0f} s)",
        machine_line(["pyoxigraph", "fastapi", "uvicorn", "httpx", "websockets"]),
        reference(),
        f"caveat: the load generator (this process) shares the {cores} cores with the server; "
        "every latency includes the client's own cost (row 0). Wall-clock timings are noisy; "
        "compare medians across runs. status: ok when the named percentile meets the target.",
        "",
        table.render(),
        "",
        "notes: rows 0-5 and 7 use one keep-alive http.client connection, one request at a time.",
        f"  6a/6b: {CLIENTS} threads in this process (not asyncio: sync clients cost the least "
        "client CPU), each with its own keep-alive connection;",
        "      a round = POST statements + POST find; rounds/s = all rounds / wall time.",
        "  7: from just before the POST to the subscriber thread's receipt of the matching event;",
        "      each X_i is removed after its event (untimed), so the subscription's solutions stay",
        f"      at 0 (7a) or {CROWD:,} (7b) other objects on TABLE.",
        "  server CPU: the server process's user + system time per operation (per round in 6,",
        "      per add + delivery + removal in 7), warm-up included: what the server spends.",
        "  client CPU: the same for this process, the load generator (all its threads): a rate",
        "      is the load generator's as much as the server's once it nears one core (GIL).",
        "  targets of rows 3-5 are those of rows 1-2 and the core's create_model.",
        f"  8a-8c: a second server (time limit {cfg.cut_s:g} s, {cfg.heavy_facts:,} objects"
        f" seeded); {'/'.join(map(str, HEAVY_CLIENTS))} threads each send heavy queries in turn",
        "      (a 4-way cross join, a regex over pairs of literals, the path (p|!p)*, a 3-pattern"
        " find), all cut (503);",
        "      one connection sends the small ASK meanwhile. CPU after cut: the server's and its"
        " query processes'",
        "      CPU time in the second after the last cut, in % of one core (idle: about 0).",
        f"  {REFERENCES}",
    ]
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> Config:
    parser = argparse.ArgumentParser(
        prog="python -m bench.server",
        description="Latency and throughput of `oro serve` over loopback HTTP and websocket.",
    )
    parser.add_argument("--quick", action="store_true", help="a tiny configuration (seconds)")
    args = parser.parse_args(argv)
    return Config.quick_config() if args.quick else Config()


def run(cfg: Config, progress: Callable[[str], None]) -> tuple[list[Row], dict[str, int]]:
    with (
        tempfile.TemporaryDirectory(prefix="oro-bench-server-") as tmp,
        running_server(Path(tmp)) as server,
    ):
        progress(f"server up on {server.url} (pid {server.pid}); seeding")
        client = Http(server.host, server.port)
        try:
            sizes = seed(client)
            rows = bench_latencies(client, server, cfg, progress)
            rows.append(bench_concurrent("6a", "http.client", server, cfg, progress))
            rows.append(bench_concurrent("6b", "httpx", server, cfg, progress))
            rows.append(bench_events("7a", 0, client, server, cfg, progress))
            rows.append(bench_events("7b", CROWD, client, server, cfg, progress))
        finally:
            client.close()
        rows += bench_starvation(cfg, Path(tmp), progress)
    return rows, sizes


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    cfg = parse_args(argv)
    started = time.perf_counter()

    def progress(message: str) -> None:
        print(f"[{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr, flush=True)

    rows, sizes = run(cfg, progress)
    print(render(rows, sizes, cfg, time.perf_counter() - started), file=out or sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
