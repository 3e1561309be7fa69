"""The corpus's server: one ``oro serve`` subprocess on a free loopback port, and its fingerprint.

The server runs ``--memory`` with a token (so that auth cases can be sent) and an embedded
geometry worker on the shipped ``paper-fig1`` scenario (so that the ``/geometry`` routes exist),
and is seeded with a small scene of its own. It is a subprocess so that a crash (a native parser's
SIGSEGV) is a failed entry, not the end of pytest: :meth:`HostileServer.ensure_running` starts a
new one when the last died, and reports how the old one ended.

A :class:`Fingerprint` is what a refused input must leave as it was: the last revision and the
models (``/health``, ``/models``), every model's facts, inferred ones included, and the geometry
worker's state (``/geometry/state``).
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any
from urllib.parse import quote

import httpx

ROOT = Path(__file__).resolve().parents[3]

TOKEN = "corpus-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
SCENARIO = "paper-fig1"
#: the scene the corpus adds to the scenario's: a model of its own, and facts in two models
SEED_MODEL = "CORPUS_AGENT"
SEED_STATEMENTS = (
    "CORPUS_BOX rdf:type Box",
    'CORPUS_BOX hasColor "red"',
    "CORPUS_BOX isOn TABLE",
    'CORPUS_BOX hasKnownLocation "true"^^xsd:boolean',
)

START_TIMEOUT_S = 30.0
POLL_TIMEOUT_S = 0.5
POLL_INTERVAL_S = 0.05
#: a request's timeout: longer than the server's query time limit (5 s), so that a query cut at
#: its limit is answered (503) rather than taken for silence
REQUEST_TIMEOUT_S = 15.0
STOP_TIMEOUT_S = 5.0


def free_port() -> int:
    """A loopback port nothing listens on right now (bound to port 0, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


@dataclass(frozen=True)
class Fingerprint:
    """What a refused input must not change."""

    revision: int
    models: tuple[str, ...]
    #: model -> its facts (inferred ones included), or the answer that stood in for them
    facts: dict[str, frozenset[str]]
    geometry: dict[str, Any]

    def changes_since(self, before: Fingerprint) -> list[str]:
        """What differs from ``before``, readably (nothing: the same)."""
        changed: list[str] = []
        if self.revision != before.revision:
            changed.append(f"revision {before.revision} -> {self.revision}")
        if self.models != before.models:
            gained = sorted(set(self.models) - set(before.models))
            lost = sorted(set(before.models) - set(self.models))
            changed.append(f"models: gained {gained!r}, lost {lost!r}")
        for model in sorted(set(self.facts) & set(before.facts)):
            now, then = self.facts[model], before.facts[model]
            if now != then:
                changed.append(
                    f"facts of {model!r}: gained {sorted(now - then)[:5]!r},"
                    f" lost {sorted(then - now)[:5]!r}"
                )
        if self.geometry != before.geometry:
            changed.append(f"geometry worker: {before.geometry!r} -> {self.geometry!r}")
        return changed


class HostileServer:
    """``oro serve --memory --token ... --scenario paper-fig1`` on a free loopback port."""

    def __init__(self, logs: Path) -> None:
        self.logs = logs
        self.starts = 0
        self.process: subprocess.Popen[bytes] | None = None
        self.url = ""
        self.baseline: Fingerprint | None = None
        self._clients: dict[bool, httpx.Client] = {}
        self._err_path = logs / "server-0.err"
        self._files: list[IO[bytes]] = []

    # --- the process ----------------------------------------------------------------------------

    def start(self) -> None:
        """A new server process, healthy and seeded; its fingerprint the baseline."""
        self.starts += 1
        port = free_port()
        self.url = f"http://127.0.0.1:{port}"
        name = f"server-{self.starts}"
        out = (self.logs / f"{name}.out").open("wb")
        self._err_path = self.logs / f"{name}.err"
        err = self._err_path.open("wb")
        self._files = [out, err]
        env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
        command = [
            sys.executable,
            "-m",
            "oro_server.cli",
            "serve",
            "--memory",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--token",
            TOKEN,
            "--scenario",
            SCENARIO,
            "--oro-port",
            "0",
        ]
        self.process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=out, stderr=err)
        self._wait_healthy(time.monotonic() + START_TIMEOUT_S)
        self._seed()
        self.baseline = self.fingerprint()

    def _wait_healthy(self, deadline: float) -> None:
        last = "no attempt"
        with httpx.Client(
            base_url=self.url, headers=AUTH, timeout=POLL_TIMEOUT_S, trust_env=False
        ) as client:
            while time.monotonic() < deadline:
                if self.exit_code() is not None:
                    raise RuntimeError(f"oro serve exited with {self.exit_code()}: {self.stderr()}")
                try:
                    response = client.get("/health")
                except httpx.HTTPError as error:
                    last = repr(error)
                else:
                    if response.status_code == 200:
                        return
                    last = f"{response.status_code} {response.text}"
                # pace the next attempt by waiting for the process to exit (it should not)
                assert self.process is not None
                with contextlib.suppress(subprocess.TimeoutExpired):
                    self.process.wait(timeout=POLL_INTERVAL_S)
        raise RuntimeError(f"oro serve not healthy in time ({last}): {self.stderr()}")

    def _seed(self) -> None:
        client = self.client()
        created = client.put(f"/models/{SEED_MODEL}")
        assert created.status_code == 201, created.text
        added = client.post(
            f"/models/myself,{SEED_MODEL}/statements", json={"add": list(SEED_STATEMENTS)}
        )
        assert added.status_code == 200, added.text

    def exit_code(self) -> int | None:
        return None if self.process is None else self.process.poll()

    def stderr(self, tail: int = 2_000) -> str:
        for file in self._files:
            file.flush()
        text = self._err_path.read_text(errors="replace") if self._err_path.exists() else ""
        return text[-tail:]

    def ensure_running(self) -> str | None:
        """Start a new server if the last one died; how it ended (``None``: it is running)."""
        code = self.exit_code()
        if code is None and self.process is not None:
            return None
        ended = "never started" if self.process is None else f"exit {code}: {self.stderr()}"
        self.restart()
        return ended

    def restart(self) -> None:
        self.stop()
        self.start()

    def stop(self) -> None:
        self.reset_client()
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=STOP_TIMEOUT_S)
        for file in self._files:
            file.close()
        self._files = []

    # --- requests -------------------------------------------------------------------------------

    def client(self, token: bool = True) -> httpx.Client:
        """A shared client (its connections reused), with the token or without it."""
        if token not in self._clients:
            self._clients[token] = httpx.Client(
                base_url=self.url,
                headers=AUTH if token else {},
                timeout=REQUEST_TIMEOUT_S,
                trust_env=False,
            )
        return self._clients[token]

    def reset_client(self) -> None:
        """Drop the shared clients' connections (after an answer that may have left one
        half-closed: a 5xx, a dropped connection), so the next entry starts afresh."""
        for client in self._clients.values():
            client.close()
        self._clients.clear()

    @property
    def ws_url(self) -> str:
        return "ws" + self.url.removeprefix("http")

    def fingerprint(self) -> Fingerprint:
        client = self.client()
        health = client.get("/health")
        health.raise_for_status()
        listed = client.get("/models")
        listed.raise_for_status()
        models = tuple(str(m) for m in listed.json()["models"])
        facts: dict[str, frozenset[str]] = {}
        for model in models:
            answer = client.get(f"/models/{quote(model, safe='')}/facts")
            if answer.status_code == 200:
                facts[model] = frozenset(str(s) for s in answer.json()["statements"])
            else:  # a model the API cannot even read back (it should not exist)
                facts[model] = frozenset({f"<{answer.status_code} {answer.text[:200]}>"})
        state = client.get("/geometry/state")
        state.raise_for_status()
        return Fingerprint(
            revision=int(health.json()["revision"]),
            models=models,
            facts=facts,
            geometry=dict(state.json()),
        )
