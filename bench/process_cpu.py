"""Processes' CPU time and the cores they run on, read from ``/proc`` (Linux).

What a benchmark needs to say who took the CPU during a window and to place the processes it
started: :func:`tree` lists a process and its descendants, :func:`cpu_seconds` adds up their
user and system time, :func:`pin` moves every thread of processes onto a set of cores;
:func:`thread_cpu` and :func:`thread_cpu_between` say which threads of this process took it.
Off Linux (no ``/proc``) :func:`cpu_seconds` is ``None`` and the trees are empty.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Collection, Iterable, Mapping
from pathlib import Path

PROC = Path("/proc")


def _stat(pid: int) -> list[str] | None:
    """The fields of ``/proc/<pid>/stat`` after the command's name (which may hold spaces),
    ``None`` for a process that is gone."""
    try:
        text = (PROC / str(pid) / "stat").read_text()
    except OSError:
        return None
    return text.rsplit(")", 1)[1].split()


def name(pid: int) -> str:
    """The process's command name (``/proc/<pid>/comm``; ``""`` once it is gone)."""
    try:
        return (PROC / str(pid) / "comm").read_text().strip()
    except OSError:
        return ""


def command_line(pid: int) -> str:
    """The process's command line, its arguments joined by spaces (``""`` once it is gone)."""
    try:
        raw = (PROC / str(pid) / "cmdline").read_bytes()
    except OSError:
        return ""
    return raw.replace(b"\0", b" ").decode(errors="replace").strip()


def tree(root: int) -> list[int]:
    """``root`` and every process under it, as they are now (parents before their children)."""
    children: dict[int, list[int]] = {}
    if PROC.is_dir():
        for entry in PROC.iterdir():
            if not entry.name.isdigit():
                continue
            fields = _stat(int(entry.name))
            if fields is not None:
                children.setdefault(int(fields[1]), []).append(int(entry.name))
    found = [root]
    for pid in found:  # (grows as it goes: a breadth-first walk)
        found.extend(children.get(pid, ()))
    return found if _stat(root) is not None else []


def cpu_seconds(pids: Iterable[int]) -> float | None:
    """The user + system CPU time of ``pids`` so far (those gone count nothing; ``None`` off
    Linux)."""
    if not PROC.is_dir():
        return None
    ticks = 0
    for pid in pids:
        fields = _stat(pid)
        if fields is not None:
            ticks += int(fields[11]) + int(fields[12])
    return ticks / os.sysconf("SC_CLK_TCK")


def pin(pids: Iterable[int], cores: Collection[int]) -> None:
    """Run every thread of ``pids`` on ``cores`` from now on (the threads and processes they
    start later inherit it)."""
    for pid in pids:
        try:
            tasks = list((PROC / str(pid) / "task").iterdir())
        except OSError:
            continue  # (gone meanwhile)
        for task in tasks:
            try:
                os.sched_setaffinity(int(task.name), cores)
            except ProcessLookupError:
                continue


def busy_seconds() -> float | None:
    """The CPU time every core of the machine spent busy so far (``/proc/stat``: all but idle
    and waiting for I/O), whoever ran; ``None`` off Linux."""
    try:
        line = (PROC / "stat").read_text().split("\n", 1)[0]
    except OSError:
        return None
    ticks = [int(t) for t in line.split()[1:]]
    return (sum(ticks[:8]) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")


def thread_cpu() -> dict[int, tuple[str, float]]:
    """Every live thread of this process: native id -> (its name, its CPU time so far, s)."""
    times: dict[int, tuple[str, float]] = {}
    for thread in threading.enumerate():
        if thread.ident is None or thread.native_id is None:
            continue
        try:
            clock = time.pthread_getcpuclockid(thread.ident)
            times[thread.native_id] = (thread.name, time.clock_gettime(clock))
        except (OSError, ProcessLookupError):  # it ended meanwhile
            continue
    return times


def thread_kind(name: str) -> str:
    """A thread's name without a pool's numbering (``oro-query_3`` -> ``oro-query``)."""
    base, _, number = name.rpartition("_")
    return base if base and number.isdigit() else name


def thread_cpu_between(
    before: Mapping[int, tuple[str, float]], after: Mapping[int, tuple[str, float]]
) -> dict[str, float]:
    """CPU time per kind of thread (:func:`thread_kind`) between two :func:`thread_cpu` readings;
    a thread started between them counts from zero (one that ended between them is lost)."""
    spent: dict[str, float] = {}
    for tid, (name, cpu) in after.items():
        start = before.get(tid, (name, 0.0))[1]
        kind = thread_kind(name)
        spent[kind] = spent.get(kind, 0.0) + cpu - start
    return dict(sorted(spent.items(), key=lambda item: -item[1]))
