"""The viewer benchmark's parts: the fact writer against a real server, the processes' CPU
and cores read from ``/proc``, and the summary of a Chromium trace's page main thread."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from bench import chromium_trace, process_cpu
from bench.cpu_shares import Shares
from bench.fact_writer import CONNECTIONS, KEPT, FactWriter
from bench.server import Server, running_server

linux_only = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    with running_server(tmp_path_factory.mktemp("logs"), name="writer") as running:
        yield running


def _model(server: Server, name: str) -> str:
    httpx.put(f"{server.url}/models/{name}", timeout=10).raise_for_status()
    return name


def _notes(server: Server, model: str) -> tuple[int, set[str]]:
    state: dict[str, Any] = httpx.get(f"{server.url}/models/{model}/state", timeout=10).json()
    return state["revision"], {s for s in state["asserted"] if s.startswith("NOTE")}


def test_the_writer_keeps_the_last_facts_it_wrote_and_reports_the_last_revision(
    server: Server,
) -> None:
    count = 3 * KEPT
    writer = FactWriter(
        server.url, rate=1000, seconds=60, tag="a", model=_model(server, "WRITTEN"), count=count
    )

    writer.start()
    writes = writer.join()

    revision, notes = _notes(server, "WRITTEN")
    assert writes.sent == count  # (each connection took every CONNECTIONS-th write)
    assert notes == {f"NOTEa_{i} isOn TABLE" for i in range(count - KEPT, count)}
    assert writes.last_revision == revision
    assert writes.rate > 0 and writes.cpu_seconds >= 0


def test_the_writer_s_threads_run_on_the_cores_it_is_given(server: Server) -> None:
    core = min(os.sched_getaffinity(0))
    model = _model(server, "PINNED")
    writer = FactWriter(server.url, 1000, 60, "b", model=model, cores={core}, count=CONNECTIONS)
    seen: list[set[int]] = []
    original = writer._write

    def write(connection: Any, i: int) -> None:
        seen.append(os.sched_getaffinity(0))  # (the calling thread's)
        original(connection, i)

    writer._write = write  # type: ignore[method-assign]
    writer.start()
    writer.join()

    assert seen == [{core}] * CONNECTIONS


def test_a_refused_write_fails_the_writer_naming_the_route_and_status(server: Server) -> None:
    writer = FactWriter(server.url, 1000, 60, "c", model="NOBODY", count=1)  # (no such model)

    writer.start()
    with pytest.raises(RuntimeError, match=r"POST /models/NOBODY/statements: HTTP 404"):
        writer.join()


def test_a_writer_needs_a_rate_and_a_duration() -> None:
    with pytest.raises(ValueError, match="a rate and a duration above 0, got 0, 1"):
        FactWriter("http://127.0.0.1:1", rate=0, seconds=1, tag="")


@pytest.fixture
def child() -> Iterator[subprocess.Popen[str]]:
    """A Python that starts a child of its own (both wait for their stdin to close)."""
    code = (
        "import subprocess, sys; c = subprocess.Popen([sys.executable, '-c',"
        " 'import sys; sys.stdin.read()'], stdin=subprocess.PIPE);"
        " print(c.pid, flush=True); sys.stdin.read(); c.stdin.close(); c.wait()"
    )
    process = subprocess.Popen(
        [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        yield process
    finally:
        assert process.stdin is not None
        process.stdin.close()
        process.wait(timeout=30)


@linux_only
def test_a_tree_holds_a_process_its_children_and_theirs(child: subprocess.Popen[str]) -> None:
    assert child.stdout is not None
    grandchild = int(child.stdout.readline())

    assert process_cpu.tree(child.pid) == [child.pid, grandchild]
    assert child.pid in process_cpu.tree(os.getpid())
    assert process_cpu.command_line(grandchild).startswith(sys.executable)
    assert process_cpu.tree(2**22 + 1) == []  # (above Linux's largest pid: no such process)


@linux_only
def test_pinning_moves_every_thread_of_the_processes(child: subprocess.Popen[str]) -> None:
    assert child.stdout is not None
    grandchild = int(child.stdout.readline())
    core = max(os.sched_getaffinity(0))

    process_cpu.pin(process_cpu.tree(child.pid), {core})

    for pid in (child.pid, grandchild):
        for task in Path(f"/proc/{pid}/task").iterdir():
            assert os.sched_getaffinity(int(task.name)) == {core}


@linux_only
def test_cpu_seconds_add_up_the_processes_and_gone_ones_count_nothing() -> None:
    mine = process_cpu.cpu_seconds([os.getpid()])
    assert mine is not None and mine > 0  # (this process imported pytest)
    both = process_cpu.cpu_seconds([os.getpid(), 2**22 + 1])
    assert both is not None and both >= mine
    assert process_cpu.cpu_seconds([]) == 0
    busy = process_cpu.busy_seconds()
    assert busy is not None and busy >= mine


def _thread(pid: int, tid: int, name: str) -> dict[str, Any]:
    return {"ph": "M", "name": "thread_name", "pid": pid, "tid": tid, "args": {"name": name}}


def _x(pid: int, name: str, ts: int, dur: int, tdur: int, **data: str) -> dict[str, Any]:
    return {
        "ph": "X", "pid": pid, "tid": 1, "name": name, "ts": ts, "dur": dur, "tdur": tdur,
        "args": {"data": data},
    }  # fmt: skip


def test_the_trace_summary_is_the_busiest_page_s_main_thread_per_second() -> None:
    # two pages' main threads over 2 s (µs); the second runs more scripts: it is the one read
    trace = [
        _thread(10, 1, "CrRendererMain"),
        _thread(20, 1, "CrRendererMain"),
        _thread(30, 1, "CrGpuMain"),
        _x(10, "RunTask", 0, 100_000, 50_000),
        _x(10, "FunctionCall", 0, 10_000, 10_000, url="http://h/other.js"),
        _x(20, "RunTask", 0, 1_000_000, 200_000),  # a task, and inside it:
        _x(20, "FunctionCall", 0, 300_000, 100_000, url="http://h/viewer/js/feed.js"),
        _x(20, "FunctionCall", 400_000, 100_000, 40_000, url="http://h/viewer/js/feed.js"),
        _x(20, "CommandBufferProxyImpl::WaitForGetOffset", 500_000, 400_000, 1_000),
        _x(20, "RunTask", 1_200_000, 400_000, 300_000),
        _x(20, "FunctionCall", 1_200_000, 200_000, 160_000, functionName="turn"),
        _x(20, "UpdateLayoutTree", 1_300_000, 8_000, 4_000),  # forced by turn's read
        _x(20, "Layout", 1_400_000, 20_000, 20_000),
        _x(20, "UpdateLayoutTree", 1_420_000, 10_000, 10_000),
        _x(20, "Paint", 1_430_000, 6_000, 6_000),
        _x(30, "RunTask", 0, 2_000_000, 1_000_000),
    ]

    summary = chromium_trace.main_thread(trace)

    assert summary.seconds == 2.0
    assert summary.task_wall == pytest.approx(0.7)  # (1.0 + 0.4 s) / 2 s; nested not twice
    assert summary.task_cpu == pytest.approx(0.25)
    assert [(s.source, s.calls) for s in summary.scripts] == [("turn", 0.5), ("feed.js", 1.0)]
    assert [s.cpu for s in summary.scripts] == pytest.approx([0.08, 0.07])
    assert summary.style_layout_cpu == pytest.approx(0.017)
    assert summary.forced == 0.5
    assert (summary.layouts, summary.paints) == (0.5, 0.5)
    assert summary.forced_cpu == pytest.approx(0.002)
    assert summary.paint_cpu == pytest.approx(0.003)
    assert summary.gpu_wait == pytest.approx(0.2)
    assert "feed.js 1 calls/s 70 ms/s" in summary.describe()


def test_a_trace_without_a_page_is_refused() -> None:
    with pytest.raises(ValueError, match=r"no page's main thread \(CrRendererMain\)"):
        chromium_trace.main_thread([_thread(30, 1, "CrGpuMain"), _x(30, "RunTask", 0, 5, 5)])
    with pytest.raises(ValueError, match="not a Chromium trace"):
        chromium_trace.events(b'{"traceEvents": 3}')


def test_shares_read_as_percentages_of_a_core_and_a_frame_s_cost() -> None:
    shares = Shares(server=0.25, writer=0.05, renderer=0.1, gpu=0.2, others=1.2)

    assert shares.cells() == ["25%", "5%", "10%", "20%", "120%"]
    assert shares.per_frame(30.0) == "10.0 ms/frame"  # (0.1 + 0.2) s/s over 30 frames/s
    assert shares.per_update(300.0) == "1000 µs/update"
    assert Shares().cells() == [""] * 5
    assert Shares().per_frame(30.0) == shares.per_frame(0.0) == shares.per_update(0.0) == ""
