"""User queries run in processes the server ends: against a real ``oro serve`` process.

A real process, because what is tested is what would otherwise kill it: a query deep enough to
overflow the engine's native stack, and queries that would keep burning CPU after their 503.
The server's query processes are its child processes, read from ``/proc``.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from api.query_process import ProcessLimits, QueryProcesses
from contracts.errors import OroError
from oro_server.exceptions import UnknownModel
from tests.e2e.test_server_durability import ROOT, free_port

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/stat").exists(), reason="reads the server's children from /proc"
)

START_TIMEOUT_S = 30.0
#: the heavy queries' time limit in these tests: short, so they are cut soon
TIMEOUT_S = 1.0
SPARQL = "/models/myself/sparql"
#: a 4-way cross join: far longer than the limit over the facts these tests add
CROSS_JOIN = "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . ?j ?k ?l }"
HEAVY_FIND = ["?a ?b ?c", "?d ?e ?f", "?g ?h ?i"]


def deep(n: int) -> str:
    return "SELECT * WHERE {" + "{" * n + "}" * n + "}"


def children(pid: int) -> set[int]:
    """The live child processes of ``pid`` (zombies count until they are reaped)."""
    found: set[int] = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        with contextlib.suppress(FileNotFoundError):
            found.update(int(c) for c in (task / "children").read_text().split())
    return found


def cpu_ticks(pid: int) -> int:
    """User and system CPU time of a process, in clock ticks (from ``/proc/<pid>/stat``)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


class Served:
    """One ``oro serve`` process (in memory, or on ``data_dir``) with some ``ORO_*`` settings."""

    def __init__(self, tmp: Path, data_dir: Path | None = None, **settings: object) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = {key: value for key, value in os.environ.items() if not key.startswith("ORO_")}
        env.update({f"ORO_{key.upper()}": str(value) for key, value in settings.items()})
        self._err_path = tmp / f"server-{self.port}.err"
        self._err = self._err_path.open("wb")
        where = ["--memory"] if data_dir is None else ["--data-dir", str(data_dir)]
        command = [sys.executable, "-m", "oro_server.cli", "serve", *where]
        command += ["--host", "127.0.0.1", "--port", str(self.port), "--oro-port", "0"]
        self.process = subprocess.Popen(
            command, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=self._err
        )
        self.http = httpx.Client(base_url=self.url, timeout=30.0, trust_env=False)

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def stderr(self) -> str:
        self._err.flush()
        return self._err_path.read_text(errors="replace")

    def wait_healthy(self) -> None:
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                pytest.fail(f"oro serve exited with {self.process.returncode}:\n{self.stderr}")
            try:
                if self.http.get("/health", timeout=0.25).status_code == 200:
                    return
            except httpx.HTTPError:
                pass
            with contextlib.suppress(subprocess.TimeoutExpired):  # paces the next attempt
                self.process.wait(timeout=0.05)
        pytest.fail(f"oro serve not healthy in time:\n{self.stderr}")

    def assert_up(self) -> None:
        assert self.process.poll() is None, f"the server died:\n{self.stderr}"
        assert self.ask() is True

    def ask(self) -> bool:
        response = self.http.get(SPARQL, params={"query": "ASK { ?s ?p ?o }"})
        assert response.status_code == 200, response.text
        answer: bool = response.json()["boolean"]
        return answer

    def sparql(self, query: str) -> httpx.Response:
        return self.http.post(
            SPARQL, content=query, headers={"Content-Type": "application/sparql-query"}
        )

    def stop(self) -> None:
        self.http.close()
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)
        self._err.close()


@contextlib.contextmanager
def serving(tmp: Path, data_dir: Path | None = None, **settings: object) -> Iterator[Served]:
    server = Served(tmp, data_dir, **settings)
    try:
        server.wait_healthy()
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    """A server with a short time limit and enough facts for a cross join to be heavy."""
    with serving(tmp_path_factory.mktemp("served"), query_timeout_s=TIMEOUT_S) as served:
        statements = [f"OBJ_{i} isAt PLACE_{i % 7}" for i in range(150)]
        response = served.http.post("/models/myself/statements", json={"add": statements})
        assert response.status_code == 200, response.text
        yield served


def error(response: httpx.Response, status: int, kind: str) -> dict[str, Any]:
    assert response.status_code == status, response.text
    body: dict[str, Any] = response.json()
    assert set(body) == {"error", "message", "detail"}, body
    assert body["error"] == kind, body
    return body


class TestBounds:
    def test_a_query_5000_groups_deep_is_400_naming_the_limit_and_the_server_stays_up(
        self, server: Served
    ) -> None:
        body = error(server.sparql(deep(5000)), 400, "query_too_large")

        assert body["detail"]["limit"] == "sparql_max_depth"
        assert body["detail"]["maximum"] == 128
        assert body["detail"]["measured"] > 128
        assert "sparql_max_depth" in body["message"]
        server.assert_up()

    def test_a_query_past_the_length_limit_is_400(self, server: Served) -> None:
        query = "ASK { ?s ?p ?o }" + " " * 70_000

        body = error(server.sparql(query), 400, "query_too_large")

        assert body["detail"] == {
            "limit": "sparql_max_chars",
            "maximum": 65_536,
            "measured": len(query),
            "unit": "characters",
        }
        server.assert_up()

    def test_too_many_triple_patterns_are_400(self, server: Served) -> None:
        query = "SELECT * WHERE {" + " ".join(f"?s{i} ?p ?o{i} ." for i in range(300)) + "}"

        body = error(server.sparql(query), 400, "query_too_large")

        assert body["detail"]["limit"] == "sparql_max_triple_patterns"
        server.assert_up()

    def test_a_find_with_too_many_patterns_or_a_deep_filter_is_400(self, server: Served) -> None:
        many = [f"?x p{i} ?y" for i in range(65)]
        nested = "(" * 5000 + "?y > 1" + ")" * 5000

        too_many = server.http.post("/models/myself/find", json={"patterns": many})
        too_deep = server.http.post(
            "/models/myself/find", json={"patterns": ["?x isAt ?y"], "filters": [nested]}
        )

        assert error(too_many, 400, "query_too_large")["detail"]["limit"] == "find_max_patterns"
        assert error(too_deep, 400, "query_too_large")["detail"]["limit"] == "sparql_max_depth"
        server.assert_up()


class TestCrashIsolation:
    def test_an_engine_crash_ends_the_query_process_not_the_server(self, tmp_path: Path) -> None:
        # limits raised past what the engine survives: the crash happens, in the child
        with serving(
            tmp_path,
            sparql_max_depth=100_000,
            sparql_max_tokens=1_000_000,
            sparql_max_triple_patterns=1_000_000,
        ) as unbounded:
            body = error(unbounded.sparql(deep(20_000)), 500, "query_crashed")

            assert "SIGSEGV" in body["message"]
            unbounded.assert_up()


class TestCut:
    def test_a_heavy_query_is_503_and_its_process_is_gone_afterwards(self, server: Served) -> None:
        body = error(server.sparql(CROSS_JOIN), 503, "timeout")

        assert body["detail"]["limit_s"] == TIMEOUT_S
        assert children(server.pid) == set()
        server.assert_up()

    def test_a_heavy_find_is_503_and_its_process_is_gone_afterwards(self, server: Served) -> None:
        response = server.http.post("/models/myself/find", json={"patterns": HEAVY_FIND})

        error(response, 503, "timeout")
        assert children(server.pid) == set()

    def test_the_server_uses_no_cpu_once_heavy_queries_are_cut(self, server: Served) -> None:
        with concurrent.futures.ThreadPoolExecutor(4) as pool:
            cut = list(pool.map(lambda _: server.sparql(CROSS_JOIN), range(4)))
        assert [r.status_code for r in cut] == [503] * 4
        assert children(server.pid) == set()

        # nothing is left to run: the server's CPU time moves only with what it is asked
        before = cpu_ticks(server.pid)
        with contextlib.suppress(subprocess.TimeoutExpired):
            server.process.wait(timeout=0.5)
        assert cpu_ticks(server.pid) - before <= 5  # ticks are 10 ms: at most a few

    def test_a_small_query_is_answered_while_heavy_ones_are_pending(self, server: Served) -> None:
        done = threading.Event()
        with concurrent.futures.ThreadPoolExecutor(4) as pool:
            heavy = [pool.submit(server.sparql, CROSS_JOIN) for _ in range(3)]
            heavy.append(
                pool.submit(server.http.post, "/models/myself/find", json={"patterns": HEAVY_FIND})
            )
            # wait until the server runs all four (each in its own process)
            deadline = time.monotonic() + TIMEOUT_S
            while len(children(server.pid)) < 4 and time.monotonic() < deadline:
                done.wait(0.01)
            assert len(children(server.pid)) >= 3, "the heavy queries should be running"

            answered = server.ask()
            pending = [f for f in heavy if not f.done()]

            results = [f.result() for f in heavy]
        assert answered is True
        assert pending, "the small query should have been answered before the heavy ones"
        assert [r.status_code for r in results] == [503] * 4


COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?s <http://kb.openrobots.org#isIn> ?o }"


def count(server: Served) -> int:
    response = server.http.get(SPARQL, params={"query": COUNT})
    assert response.status_code == 200, response.text
    return int(response.json()["results"]["bindings"][0]["n"]["value"])


class TestDurableStore:
    def test_queries_while_writing_see_every_write_and_leave_the_store_intact(
        self, tmp_path: Path
    ) -> None:
        data = tmp_path / "kb"
        acked: list[int] = []
        stop = threading.Event()

        def write(server: Served) -> None:
            with httpx.Client(base_url=server.url, timeout=30.0, trust_env=False) as http:
                for i in range(10_000):
                    if stop.is_set():
                        return
                    add = {"add": [f"THING_{i} isIn ROOM"]}
                    response = http.post("/models/myself/statements", json=add)
                    assert response.status_code == 200, response.text
                    acked.append(i)

        with serving(tmp_path, data) as server:
            writer = threading.Thread(target=write, args=(server,))
            writer.start()
            try:
                seen = [count(server) for _ in range(40)]
            finally:
                stop.set()
                writer.join()
            final = count(server)
        assert seen == sorted(seen), "a query saw fewer writes than an earlier one"
        assert seen[-1] > seen[0], "the queries should have run while the writes went on"
        assert final == len(acked)

        with serving(tmp_path, data) as reopened:  # the parent's store, reopened: all there
            assert count(reopened) == len(acked)


# --- the runner itself, in this process (the calls it forks are plain functions) --------------


def limits(**changes: Any) -> ProcessLimits:
    base = {
        "timeout_s": TIMEOUT_S,
        "processes": 4,
        "per_client": 4,
        "demote_after_s": 0.05,
        "demote_nice": 19,
        "max_memory_bytes": 64 * 1024 * 1024,
    }
    return ProcessLimits(**{**base, **changes})


def run(call: Callable[[], bytes], **changes: Any) -> bytes:
    async def go() -> bytes:
        processes = QueryProcesses(contextlib.nullcontext, limits(**changes))
        try:
            return await processes.run(call, "the query", "client")
        finally:
            processes.close()

    return asyncio.run(go())


def spin() -> bytes:
    while True:
        pass


def refuse() -> bytes:
    raise UnknownModel("NOBODY")


class TestRunner:
    def test_the_answer_is_what_the_call_returned_in_the_child(self) -> None:
        assert run(lambda: str(os.getpid()).encode()) != str(os.getpid()).encode()
        assert len(run(lambda: b"x" * 1_000_000)) == 1_000_000  # more than a pipe holds

    def test_a_core_error_in_the_child_is_the_same_error(self) -> None:
        with pytest.raises(OroError) as caught:
            run(refuse)

        assert (caught.value.status, caught.value.kind) == (404, "unknown_model")
        assert caught.value.detail == {"model": "NOBODY"}

    def test_a_call_past_the_limit_is_503_and_its_process_is_reaped(self) -> None:
        async def go() -> tuple[list[int], BaseException | bytes]:
            processes = QueryProcesses(contextlib.nullcontext, limits(timeout_s=0.2))
            try:
                task = asyncio.ensure_future(processes.run(spin, "the query", "client"))
                while not processes.live and not task.done():
                    await asyncio.sleep(0)  # until the child is forked
                forked = processes.live
                answer = (await asyncio.gather(task, return_exceptions=True))[0]
                return forked, answer
            finally:
                processes.close()

        forked, answer = asyncio.run(go())

        assert isinstance(answer, OroError)
        assert (answer.status, answer.kind) == (503, "timeout")
        assert len(forked) == 1
        assert not Path(f"/proc/{forked[0]}").exists()  # killed and reaped, not a zombie

    def test_a_call_past_the_memory_limit_is_503_naming_it(self) -> None:
        with pytest.raises(OroError) as caught:
            run(lambda: b"x" * 200_000_000, max_memory_bytes=50_000_000)

        assert (caught.value.status, caught.value.kind) == (503, "query_memory")
        assert caught.value.detail["limit"] == "query_max_memory_bytes"

    def test_a_client_at_its_cap_waits_and_others_do_not(self) -> None:
        async def go() -> tuple[BaseException | bytes, ...]:
            processes = QueryProcesses(contextlib.nullcontext, limits(timeout_s=0.5, per_client=1))
            try:
                return tuple(
                    await asyncio.gather(
                        processes.run(spin, "heavy", "greedy"),
                        processes.run(lambda: b"small", "small", "greedy"),
                        processes.run(lambda: b"other", "other", "polite"),
                        return_exceptions=True,
                    )
                )
            finally:
                processes.close()

        heavy, same_client, other_client = asyncio.run(go())

        assert isinstance(heavy, OroError) and heavy.kind == "timeout"
        # it waited for the greedy client's one slot: busy, or cut once it had it, never run
        assert isinstance(same_client, OroError) and same_client.status == 503
        assert same_client.kind in {"busy", "timeout"}
        assert other_client == b"other"
