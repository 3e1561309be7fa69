"""Who took the CPU during a window of the viewer's benchmark: the server, the writer's
threads, Chromium's renderers and GPU process, and the machine's other programs.

:class:`Chromium` sorts the browser's processes by kind; :class:`CpuWindow` reads their CPU
time, the server's and the whole machine's at its start and at :meth:`CpuWindow.shares`, and
gives each as a share of one core over the window (:class:`Shares`). Linux only (``/proc``:
elsewhere the shares are ``None``).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

from bench import process_cpu
from bench.server import Server


@dataclass(frozen=True, slots=True)
class Chromium:
    """The browser's processes by kind: the pages' renderers, the GPU process (where
    SwiftShader draws WebGL and the frames are composited), and the others."""

    renderer: list[int]
    gpu: list[int]
    other: list[int]

    @classmethod
    def under(cls, parent: int, skip: set[int]) -> Chromium:
        """The Chromium processes under ``parent`` (the Playwright driver's and the
        ``skip`` ones left out)."""
        found = cls([], [], [])
        for pid in process_cpu.tree(parent)[1:]:
            if pid in skip or process_cpu.name(pid).startswith("node"):
                continue
            line = process_cpu.command_line(pid)
            kind = found.renderer if "--type=renderer" in line else found.other
            (found.gpu if "--type=gpu-process" in line else kind).append(pid)
        return found


@dataclass(frozen=True, slots=True)
class Shares:
    """The share of one core each part took over a window (``None``: not measured); "others":
    every process not this bench's (other programs on the machine), all cores together."""

    server: float | None = None
    writer: float | None = None
    renderer: float | None = None
    gpu: float | None = None
    others: float | None = None

    def cells(self) -> list[str]:
        parts = (self.server, self.writer, self.renderer, self.gpu, self.others)
        return ["" if s is None else f"{s:.0%}" for s in parts]

    def per_frame(self, fps: float) -> str:
        """The renderer's and the GPU process's CPU time a frame drawn: what each frame costs
        the browser, however much of a core it got."""
        if self.renderer is None or self.gpu is None or fps <= 0:
            return ""
        return f"{(self.renderer + self.gpu) / fps * 1e3:.1f} ms/frame"

    def per_update(self, rate: float) -> str:
        """The renderer's and the GPU process's CPU time an update (``rate`` a second), with
        no frame drawn for them: what following an update costs the browser."""
        if self.renderer is None or self.gpu is None or rate <= 0:
            return ""
        return f"{(self.renderer + self.gpu) / rate * 1e6:.0f} µs/update"


class CpuWindow:
    """The CPU time the server, Chromium's processes and the machine's other programs take
    from now to :meth:`shares`."""

    def __init__(self, server: Server, chromium: Chromium) -> None:
        self._groups = {
            "server": process_cpu.tree(server.pid),
            "renderer": chromium.renderer,
            "gpu": chromium.gpu,
            "bench": process_cpu.tree(os.getpid()),
        }
        self._before = {k: process_cpu.cpu_seconds(v) for k, v in self._groups.items()}
        self._busy = process_cpu.busy_seconds()
        self._start = time.perf_counter()

    def shares(self, writer_cpu: float | None = None) -> Shares:
        took = time.perf_counter() - self._start
        busy = process_cpu.busy_seconds()
        spent: dict[str, float | None] = {}
        for key, pids in self._groups.items():
            before, after = self._before[key], process_cpu.cpu_seconds(pids)
            spent[key] = None if before is None or after is None or not pids else after - before
        others = None
        if busy is not None and self._busy is not None and spent["bench"] is not None:
            others = max(busy - self._busy - spent["bench"], 0.0)
        share = {k: None if v is None else v / took for k, v in spent.items()}
        return Shares(
            share["server"],
            None if writer_cpu is None else writer_cpu / took,
            share["renderer"],
            share["gpu"],
            None if others is None else others / took,
        )
