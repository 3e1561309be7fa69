"""Every acknowledged write survives a SIGKILL of the real server, with its inference.

A real ``oro serve`` process on a free loopback port and a temporary data dir takes a stream of
writes (one new statement each, ``OBJ_i rdf:type Box``) from a writer thread; after about 100
acknowledgements the main thread kills it with SIGKILL while the writer is still writing. A new
server on the same data dir must then hold every acknowledged statement and its inference
(``OBJ_i rdf:type Container``: Box ⊑ Container). Writes sent but not acknowledged may or may
not be there. Everything is bounded: writes in count, waits by deadlines; the whole test takes
a few seconds.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import httpx
import pytest

ROOT = Path(__file__).resolve().parents[2]

ACKS_BEFORE_KILL = 100
#: The writer never sends more than this many writes (it stops at the kill, long before).
MAX_WRITES = 20_000
START_TIMEOUT_S = 10.0
TEST_DEADLINE_S = 25.0
POLL_TIMEOUT_S = 0.25
POLL_INTERVAL_S = 0.02
REQUEST_TIMEOUT_S = 5.0

pytestmark = pytest.mark.skipif(
    not hasattr(signal, "SIGKILL"), reason="needs POSIX signals (SIGKILL)"
)


def free_port() -> int:
    """A loopback port nothing listens on right now (bound to port 0, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


class Server:
    """One ``oro serve`` process on ``data_dir``, its output in log files beside it."""

    def __init__(self, data_dir: Path, logs: Path, name: str) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self._out: IO[bytes] = (logs / f"{name}.out").open("wb")
        self._err_path = logs / f"{name}.err"
        self._err: IO[bytes] = self._err_path.open("wb")
        env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
        command = [
            sys.executable,
            "-m",
            "oro_server.cli",
            "serve",
            "--host",
            "127.0.0.1",
            "--port",
            str(self.port),
            "--data-dir",
            str(data_dir),
            "--oro-port",
            "0",
        ]
        self.process = subprocess.Popen(
            command, cwd=ROOT, env=env, stdout=self._out, stderr=self._err
        )

    @property
    def stderr(self) -> str:
        self._err.flush()
        return self._err_path.read_text(errors="replace")

    def wait_healthy(self, deadline: float) -> dict[str, Any]:
        """Poll ``GET /health`` (short timeouts) until it answers 200; fail at ``deadline``."""
        last: Exception | str = "no attempt"
        with httpx.Client(base_url=self.url, timeout=POLL_TIMEOUT_S, trust_env=False) as client:
            while time.monotonic() < deadline:
                if self.process.poll() is not None:
                    pytest.fail(f"oro serve exited with {self.process.returncode}:\n{self.stderr}")
                try:
                    response = client.get("/health")
                except httpx.HTTPError as error:
                    last = error
                else:
                    if response.status_code == 200:
                        health: dict[str, Any] = response.json()
                        return health
                    last = f"{response.status_code} {response.text}"
                # pace the next attempt by waiting for the process to exit (it should not)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    self.process.wait(timeout=POLL_INTERVAL_S)
        pytest.fail(f"oro serve not healthy in time ({last}):\n{self.stderr}")

    def kill(self) -> None:
        os.kill(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=10)

    def stop(self) -> None:
        """Whatever state it is in: terminate, then kill if it lingers; close the logs."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=5)
        self._out.close()
        self._err.close()


@contextlib.contextmanager
def serving(data_dir: Path, logs: Path, name: str, deadline: float) -> Iterator[Server]:
    server = Server(data_dir, logs, name)
    try:
        server.wait_healthy(min(deadline, time.monotonic() + START_TIMEOUT_S))
        yield server
    finally:
        server.stop()


@dataclass
class Writer:
    """Writes ``OBJ_i rdf:type Box`` for i = 0, 1, ... and records each acknowledged i."""

    url: str
    acked: list[int] = field(default_factory=list)
    sent: int = 0
    enough: threading.Event = field(default_factory=threading.Event)
    stop: threading.Event = field(default_factory=threading.Event)
    ended_by: str = ""
    first_reply: dict[str, Any] = field(default_factory=dict)

    def run(self) -> None:
        try:
            with httpx.Client(
                base_url=self.url, timeout=REQUEST_TIMEOUT_S, trust_env=False
            ) as client:
                for i in range(MAX_WRITES):
                    if self.stop.is_set():
                        self.ended_by = "stopped"
                        return
                    self.sent = i + 1
                    try:
                        response = client.post(
                            "/models/myself/statements", json={"add": [f"OBJ_{i} rdf:type Box"]}
                        )
                    except httpx.TransportError as error:
                        self.ended_by = f"connection: {type(error).__name__}"
                        return
                    if response.status_code != 200:
                        self.ended_by = f"refused: {response.status_code} {response.text}"
                        return
                    if not self.acked:
                        self.first_reply = response.json()
                    self.acked.append(i)
                    if len(self.acked) >= ACKS_BEFORE_KILL:
                        self.enough.set()
                self.ended_by = "ran out of writes"
        finally:
            self.enough.set()  # never leave the main thread waiting


def objects(client: httpx.Client, cls: str) -> set[int]:
    response = client.post("/models/myself/find", json={"patterns": [f"?x rdf:type {cls}"]})
    assert response.status_code == 200, response.text
    found: set[int] = set()
    for row in response.json()["results"]:
        name = row["x"]
        if isinstance(name, str) and name.startswith("OBJ_"):
            found.add(int(name.removeprefix("OBJ_")))
    return found


def test_every_acknowledged_write_survives_sigkill(tmp_path: Path) -> None:
    deadline = time.monotonic() + TEST_DEADLINE_S
    data_dir = tmp_path / "data"
    writer_thread: threading.Thread | None = None
    writer: Writer | None = None
    try:
        with serving(data_dir, tmp_path, "first", deadline) as first:
            writer = Writer(first.url)
            writer_thread = threading.Thread(target=writer.run, name="writer", daemon=True)
            writer_thread.start()
            assert writer.enough.wait(max(0.0, deadline - time.monotonic())), "too slow"
            assert len(writer.acked) >= ACKS_BEFORE_KILL, writer.ended_by
            assert writer_thread.is_alive(), f"the writer stopped early: {writer.ended_by}"
            first.kill()  # SIGKILL, from the main thread, mid-stream
            writer_thread.join(REQUEST_TIMEOUT_S + 1)
            assert not writer_thread.is_alive()
            assert writer.ended_by.startswith("connection"), writer.ended_by
            assert first.process.returncode == -signal.SIGKILL

        acked = list(writer.acked)
        # acknowledged in order, each at most once, and the first reply showed the inference
        assert acked == list(range(len(acked)))
        changes = writer.first_reply["changes"]
        assert any(
            "OBJ_0 rdf:type Container" in change.get("inferred_added", [])
            for change in changes.values()
        ), writer.first_reply

        with (
            serving(data_dir, tmp_path, "second", deadline) as second,
            httpx.Client(base_url=second.url, timeout=REQUEST_TIMEOUT_S, trust_env=False) as client,
        ):
            boxes = objects(client, "Box")
            containers = objects(client, "Container")
            lost = sorted(set(acked) - boxes)
            assert not lost, f"{len(lost)} acknowledged writes lost: {lost[:10]}"
            not_inferred = sorted(set(acked) - containers)
            assert not not_inferred, f"inference lost for {not_inferred[:10]}"
            # nothing appeared that was never sent
            assert boxes <= set(range(writer.sent))
            assert containers == boxes
            check = client.post(
                "/models/myself/check",
                json={
                    "statements": [f"OBJ_{i} rdf:type Container" for i in acked]
                    + [f"OBJ_{i} rdf:type Box" for i in acked]
                },
            )
            assert check.status_code == 200, check.text
            assert check.json() == {"holds": True}
            # the recovered server takes writes again
            after = client.post(
                "/models/myself/statements", json={"add": ["AFTER_KILL rdf:type Box"]}
            )
            assert after.status_code == 200, after.text
        assert time.monotonic() < deadline
    finally:
        if writer is not None:
            writer.stop.set()
        if writer_thread is not None:
            writer_thread.join(REQUEST_TIMEOUT_S + 1)
