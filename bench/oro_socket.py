"""The ORO socket beside REST: the same workload over three paths against one ``oro serve``.

Run ``python -m bench.oro_socket [--quick]`` (pin it: ``taskset -c 1``). It starts
``oro serve --memory`` in its own process with the ORO socket on a free loopback port, seeds
100 boxes, then times, one request at a time on one kept-alive connection per path:

- *robot add*: two new statements into the robot's model;
- *find, inferred type*: ``?x rdf:type Container`` (100 rows, each inferred: Box ⊑ Container);
- *agent add*: two statements into PATRICK's model.

Paths: pykb 2.5.0 over the socket (what robots run, where pykb installs), a minimal raw socket
client (the server's own cost), REST (``http.client``, kept alive), and, with the ``bench``
extra installed (Python <= 3.11), pykb against KnowledgeCore 2.8.10 itself, started here on a
loopback port with the same ontology (``ontologies/commonsense.ttl``) and its reasoner
(``reasonable``). It prints the machine, then p50 and p99 per row and path, and each path's
ratio to REST and to KnowledgeCore (p50 over p50).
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
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any, Final

from bench._table import Summary, Table, format_duration, machine_line, time_calls
from bench.server import Http, free_port, running_server

BOXES: Final = 100
FIND: Final = ["?x rdf:type Container"]
ONTOLOGY: Final = Path(__file__).resolve().parents[1] / "ontologies" / "commonsense.ttl"
KNOWLEDGE_CORE: Final = "KnowledgeCore 2.8.10 (pykb)"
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


class RawSocket:
    """The ORO protocol by hand: one request, one reply."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=10)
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

    def close(self) -> None:
        self.sock.close()


Operation = Callable[[int], object]


def _pykb_operations(client: Any, prefix: str) -> dict[str, Operation]:
    return {
        "robot add 2 statements": lambda i: client.update(
            [f"{prefix}{i} rdf:type Chair", f"{prefix}{i} isOn TABLE"]
        ),
        "find, inferred type (100 rows)": lambda i: client.find(FIND),
        "agent add 2 statements": lambda i: client.update(
            [f"{prefix}a{i} rdf:type Chair", f"{prefix}a{i} isOn TABLE"], models=["PATRICK"]
        ),
    }


@contextlib.contextmanager
def knowledge_core(log_dir: Path) -> Iterator[int | None]:
    """KnowledgeCore on a free loopback port, seeded like ours; ``None`` if not installed."""
    if importlib.util.find_spec("knowledge_core") is None:
        yield None
        return
    port = free_port()
    log = (log_dir / "knowledge_core.log").open("wb")
    command = [sys.executable, "-W", "ignore", "-c", _KC_LAUNCHER, str(port), str(ONTOLOGY)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=log)
    try:
        assert process.stdout is not None
        if process.stdout.readline().strip() != b"ready":
            raise RuntimeError(f"KnowledgeCore did not start (log: {log_dir})")
        yield port
    finally:
        process.kill()
        process.wait(timeout=10)
        log.close()


def _paths(port: int, oro_port: int) -> dict[str, dict[str, Operation]]:
    rest = Http("127.0.0.1", port)
    raw = RawSocket(oro_port)
    paths: dict[str, dict[str, Operation]] = {
        "raw socket": {
            "robot add 2 statements": lambda i: raw.call(
                "update", [f"r{i} rdf:type Chair", f"r{i} isOn TABLE"]
            ),
            "find, inferred type (100 rows)": lambda i: raw.call("find", FIND),
            "agent add 2 statements": lambda i: raw.call(
                "update", [f"a{i} rdf:type Chair", f"a{i} isOn TABLE"], ["PATRICK"]
            ),
        },
        "REST": {
            "robot add 2 statements": lambda i: rest.post(
                "/models/myself/statements", {"add": [f"h{i} rdf:type Chair", f"h{i} isOn TABLE"]}
            ),
            "find, inferred type (100 rows)": lambda i: rest.post(
                "/models/myself/find", {"patterns": FIND}
            ),
            "agent add 2 statements": lambda i: rest.post(
                "/models/PATRICK/statements",
                {"add": [f"p{i} rdf:type Chair", f"p{i} isOn TABLE"]},
            ),
        },
    }
    try:  # pykb installs on Python <= 3.11 only; untyped
        pykb = importlib.import_module("kb")
    except ImportError:
        return paths
    paths["pykb over the socket"] = _pykb_operations(pykb.KB(host="127.0.0.1", port=oro_port), "k")
    return paths


def _seed(call: Callable[..., Any]) -> None:
    call("update", [f"box{i} rdf:type Box" for i in range(BOXES)])
    call("update", ["PATRICK rdf:type Human"])
    call("update", ["PATRICK rdf:type Human"], ["PATRICK"])
    assert len(call("find", FIND)) >= BOXES


def run(samples: int, warmup: int) -> str:
    oro_port = free_port()
    with (
        TemporaryDirectory() as logs,
        running_server(Path(logs), {"ORO_ORO_PORT": str(oro_port)}) as server,
        knowledge_core(Path(logs)) as kc_port,
    ):
        seeder = RawSocket(oro_port)
        _seed(seeder.call)
        seeder.close()
        paths = _paths(server.port, oro_port)
        if kc_port is not None:
            reference = RawSocket(kc_port)
            _seed(reference.call)
            reference.close()
            pykb = importlib.import_module("kb")
            client = pykb.KB(host="127.0.0.1", port=kc_port)
            paths[KNOWLEDGE_CORE] = _pykb_operations(client, "c")
        results: dict[tuple[str, str], Summary] = {}
        rows = list(next(iter(paths.values())))
        for row in rows:
            for path, operations in paths.items():
                samples_s = time_calls(operations[row], samples=samples, warmup=warmup)
                results[(row, path)] = Summary.of(samples_s)
    columns = ["operation", "path", "p50", "p99", "p50 vs REST", "p50 vs KnowledgeCore"]
    table = Table(columns, align="llrrrr")
    for row in rows:
        rest = results[(row, "REST")].p50
        kc = results[(row, KNOWLEDGE_CORE)].p50 if KNOWLEDGE_CORE in paths else None
        for path in paths:
            s = results[(row, path)]
            table.add_row(
                row,
                path,
                format_duration(s.p50),
                format_duration(s.p99),
                f"{rest / s.p50:.1f}×",
                "—" if kc is None else f"{kc / s.p50:.1f}×",
            )
    return "\n".join(
        [
            machine_line(["pyoxigraph", "fastapi", "uvicorn", "pykb", "KnowledgeCore", "rdflib"]),
            f"{samples} samples per row and path ({warmup} warm-up), one connection each",
            table.render(),
        ]
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.oro_socket", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a few samples (seconds)")
    args = parser.parse_args(argv)
    samples, warmup = (30, 5) if args.quick else (300, 30)
    print(run(samples, warmup))
    return 0


if __name__ == "__main__":
    sys.exit(main())
