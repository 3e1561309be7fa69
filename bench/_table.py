"""What every benchmark shares: timing loops, percentiles, durations in ms/µs, an aligned table.

Kept tiny and free of the knowledge core, so the server and geometry benchmarks can reuse it::

    samples = time_calls(lambda i: kb.find(["?x a Box"]), samples=1000, warmup=100)
    table = Table(["operation", "p50", "p99", "mean"], align="lrrr")
    s = Summary.of(samples)
    table.add_row("find", format_duration(s.p50), format_duration(s.p99), format_duration(s.mean))
    print(machine_line())
    print(table.render())

Durations are seconds (``float``) everywhere; :func:`time_calls` measures with
:func:`time.perf_counter_ns` and converts.
"""

from __future__ import annotations

import gc
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import metadata

import numpy as np

__all__ = [
    "Summary",
    "Table",
    "format_duration",
    "gc_paused",
    "machine_line",
    "percentile",
    "reference",
    "time_calls",
    "time_steps",
]


def percentile(samples: Sequence[float], q: float) -> float:
    """The ``q``-th percentile (0 to 100), interpolated linearly between the closest ranks.

    The same definition as ``numpy.percentile``'s default: with ``n`` sorted samples, the
    percentile sits at rank ``q / 100 * (n - 1)``.
    """
    if not samples:
        raise ValueError("no samples")
    if not 0 <= q <= 100:
        raise ValueError(f"a percentile is between 0 and 100, got {q}")
    ordered = sorted(samples)
    rank = q / 100 * (len(ordered) - 1)
    low = math.floor(rank)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (rank - low)


@dataclass(frozen=True, slots=True)
class Summary:
    """The median, the 99th percentile and the mean of some durations, in seconds."""

    n: int
    p50: float
    p99: float
    mean: float

    @classmethod
    def of(cls, seconds: Sequence[float]) -> Summary:
        if not seconds:
            raise ValueError("no samples")
        return cls(
            n=len(seconds),
            p50=percentile(seconds, 50),
            p99=percentile(seconds, 99),
            mean=math.fsum(seconds) / len(seconds),
        )


def format_duration(seconds: float | None) -> str:
    """``12.3 µs``, ``1.23 ms``, ``45.6 ms``, ``2.10 s``; ``—`` for ``None``."""
    if seconds is None:
        return "—"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    if seconds < 10e-3:
        return f"{seconds * 1e3:.2f} ms"
    if seconds < 1.0:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds:.2f} s"


@contextmanager
def gc_paused() -> Iterator[None]:
    """Collect, then keep the cyclic garbage collector off for the block (timed loops)."""
    was_enabled = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def time_steps(
    steps: Sequence[Callable[[int], object]],
    *,
    samples: int,
    warmup: int = 0,
    pause_gc: bool = True,
) -> list[list[float]]:
    """Run ``step(i)`` for each step in turn, for ``i`` in ``range(warmup + samples)``.

    Each step is timed on its own (an add then the remove that undoes it, say); the warm-up
    iterations are dropped. Returns one list of durations (seconds) per step, in step order.
    ``i`` lets each iteration use fresh names.
    """
    durations: list[list[float]] = [[] for _ in steps]
    clock = time.perf_counter_ns

    def loop() -> None:
        for i in range(warmup + samples):
            for step, kept in zip(steps, durations, strict=True):
                start = clock()
                step(i)
                elapsed = clock() - start
                if i >= warmup:
                    kept.append(elapsed / 1e9)

    if pause_gc:
        with gc_paused():
            loop()
    else:
        loop()
    return durations


def time_calls(
    call: Callable[[int], object],
    *,
    samples: int,
    warmup: int = 0,
    pause_gc: bool = True,
) -> list[float]:
    """Time ``call(i)`` for ``i`` in ``range(warmup + samples)``; the warm-up calls are dropped."""
    return time_steps([call], samples=samples, warmup=warmup, pause_gc=pause_gc)[0]


def reference() -> str:
    """The machine's speed now, one line: a fixed pure-Python loop and a fixed numpy product,
    so tables from different machines (or moments) can be compared."""
    start = time.perf_counter()
    total = 0
    for i in range(2_000_000):
        total += i
    python_ms = (time.perf_counter() - start) * 1e3
    m = np.random.default_rng(0).random((300, 300))
    start = time.perf_counter()
    for _ in range(20):
        m = m @ m
        m /= m.max()
    numpy_ms = (time.perf_counter() - start) * 1e3
    return (
        f"reference: 2M Python additions {python_ms:.0f} ms, "
        f"20 numpy 300x300 products {numpy_ms:.0f} ms"
    )


def machine_line(packages: Sequence[str] = ()) -> str:
    """One line naming the machine: CPUs, OS, Python and the given packages' versions."""
    parts = [
        f"{os.cpu_count() or '?'} CPUs ({platform.machine() or 'unknown'})",
        f"{platform.system()} {platform.release()}",
        f"{platform.python_implementation()} {sys.version.split()[0]}",
    ]
    for name in packages:
        try:
            parts.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{name} (not installed)")
    return "machine: " + ", ".join(parts)


class Table:
    """A markdown-like table, its columns padded to line up.

    ``align`` holds one letter per column: ``l`` (left, the default) or ``r`` (right).
    """

    def __init__(self, columns: Sequence[str], align: str = "") -> None:
        if not columns:
            raise ValueError("a table needs columns")
        if len(align) > len(columns) or set(align) - {"l", "r"}:
            raise ValueError(f"align must be up to {len(columns)} letters l or r, got {align!r}")
        self.columns = list(columns)
        self.align = align.ljust(len(columns), "l")
        self.rows: list[list[str]] = []

    def add_row(self, *cells: object) -> None:
        if len(cells) != len(self.columns):
            raise ValueError(f"a row has {len(self.columns)} cells, got {len(cells)}")
        self.rows.append(["" if c is None else str(c) for c in cells])

    def render(self) -> str:
        widths = [
            max(len(header), *(len(row[i]) for row in self.rows), 3)
            for i, header in enumerate(self.columns)
        ]

        def line(cells: Sequence[str]) -> str:
            padded = (
                cell.rjust(width) if how == "r" else cell.ljust(width)
                for cell, width, how in zip(cells, widths, self.align, strict=True)
            )
            return "| " + " | ".join(padded) + " |"

        rule = (
            "|"
            + "|".join(
                "-" * (width + 1) + ":" if how == "r" else "-" * (width + 2)
                for width, how in zip(widths, self.align, strict=True)
            )
            + "|"
        )
        return "\n".join([line(self.columns), rule, *(line(row) for row in self.rows)])
