"""What a page's main thread did, read from a Chromium trace (``Browser.start_tracing``).

:func:`main_thread` summarises the page's renderer main thread (``CrRendererMain``) over the
trace: the time in its tasks (wall, and CPU: the two differ by what it waited for, or the
time it was ready and not run), the CPU of its scripts' calls by the file they are in (a
websocket message's handler, an animation frame's callback...), of style and layout, of
paint, the style and layout a script forced (computed inside a script's call, because it
read the layout while it was out of date, rather than once in the frame's update), and how
long it waited for the GPU process (``WaitForGetOffset``: a WebGL call that
needs the GPU process's answer). Figures are per second of the trace. The trace needs the
``toplevel``, ``devtools.timeline`` and ``gpu`` categories (:data:`CATEGORIES`).
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

CATEGORIES: Final = [
    "toplevel",
    "devtools.timeline",
    "disabled-by-default-devtools.timeline",
    "gpu",
]

Event = Mapping[str, Any]


@dataclass(frozen=True, slots=True)
class ScriptCalls:
    """One source's calls (``FunctionCall`` events): how many a second, their CPU (s/s)."""

    source: str
    calls: float
    cpu: float


@dataclass(frozen=True, slots=True)
class MainThread:
    """The page's main thread over ``seconds`` of trace, each figure per second of it."""

    seconds: float
    task_wall: float
    task_cpu: float
    scripts: Sequence[ScriptCalls]
    style_layout_cpu: float
    paint_cpu: float
    gpu_wait: float
    #: style and layout computed inside a script's call: how many a second, their CPU (s/s)
    forced: float = 0.0
    forced_cpu: float = 0.0
    #: layouts and paints a second (the page's, in its frames or forced)
    layouts: float = 0.0
    paints: float = 0.0

    def describe(self) -> str:
        calls = ", ".join(
            f"{s.source} {s.calls:.0f} calls/s {s.cpu * 1e3:.0f} ms/s" for s in self.scripts
        )
        return (
            f"the page's main thread ({self.seconds:.1f} s traced): in tasks {self.task_wall:.2f}"
            f" s/s wall, {self.task_cpu:.2f} s/s CPU; its scripts' CPU: {calls or 'none'};"
            f" style and layout {self.style_layout_cpu * 1e3:.0f} ms/s ({self.layouts:.0f}"
            f" layouts/s; forced by scripts: {self.forced:.0f}/s, {self.forced_cpu * 1e3:.1f}"
            f" ms/s), paint {self.paint_cpu * 1e3:.0f} ms/s ({self.paints:.0f}/s); waiting for"
            f" the GPU process {self.gpu_wait:.2f} s/s"
        )


def events(trace: bytes) -> list[Event]:
    """The events of a trace file's JSON (an object with ``traceEvents``, or a bare list)."""
    data = json.loads(trace)
    found = data["traceEvents"] if isinstance(data, dict) else data
    if not isinstance(found, list):
        raise ValueError("not a Chromium trace: no list of events")
    return found


def _source(event: Event) -> str:
    data = event.get("args", {}).get("data", {})
    url = str(data.get("url") or "")
    return url.rsplit("/", 1)[-1] or str(data.get("functionName") or "?")


def _outermost(thread: Iterable[Event]) -> list[Event]:
    """The complete events not inside another one of the same thread."""
    ordered = sorted(thread, key=lambda e: (e["ts"], -e["dur"]))
    outer: list[Event] = []
    end = float("-inf")
    for event in ordered:
        if event["ts"] >= end:
            outer.append(event)
            end = event["ts"] + event["dur"]
    return outer


STYLE_LAYOUT: Final = frozenset({"UpdateLayoutTree", "Layout"})


def _forced(thread: Iterable[Event]) -> list[Event]:
    """The style and layout events inside a script's call (``FunctionCall``)."""
    ordered = sorted(thread, key=lambda e: (e["ts"], -e["dur"]))
    open_calls: list[float] = []  # the ends of the calls the walk is inside
    found: list[Event] = []
    for event in ordered:
        while open_calls and open_calls[-1] <= event["ts"]:
            open_calls.pop()
        if event["name"] in STYLE_LAYOUT and open_calls:
            found.append(event)
        elif event["name"] == "FunctionCall":
            open_calls.append(event["ts"] + event["dur"])
    return found


def main_thread(trace: Sequence[Event]) -> MainThread:
    """The summary of the busiest page's main thread (the one that ran the most scripts)."""
    names = {
        (e["pid"], e["tid"]): e["args"]["name"]
        for e in trace
        if e.get("ph") == "M" and e.get("name") == "thread_name"
    }
    complete = [e for e in trace if e.get("ph") == "X" and "dur" in e]
    if not complete:
        raise ValueError("the trace has no complete events")
    seconds: float = (
        max(e["ts"] + e["dur"] for e in complete) - min(e["ts"] for e in complete)
    ) / 1e6
    threads: dict[tuple[int, int], list[Event]] = defaultdict(list)
    for e in complete:
        if names.get((e["pid"], e["tid"])) == "CrRendererMain":
            threads[(e["pid"], e["tid"])].append(e)
    if not threads:
        raise ValueError("the trace has no page's main thread (CrRendererMain)")
    chosen = max(threads.values(), key=lambda t: sum(e["name"] == "FunctionCall" for e in t))
    tasks = _outermost(chosen)
    forced = _forced(chosen)
    calls: Counter[str] = Counter()
    cpu: dict[str, float] = defaultdict(float)
    for e in chosen:
        if e["name"] == "FunctionCall":
            calls[_source(e)] += 1
            cpu[_source(e)] += e.get("tdur", 0)

    def total(kinds: Collection[str], key: str = "tdur") -> float:
        return float(sum(e.get(key, 0) for e in chosen if e["name"] in kinds)) / 1e6 / seconds

    return MainThread(
        seconds=seconds,
        task_wall=sum(e["dur"] for e in tasks) / 1e6 / seconds,
        task_cpu=sum(e.get("tdur", 0) for e in tasks) / 1e6 / seconds,
        scripts=[
            ScriptCalls(source, calls[source] / seconds, cpu[source] / 1e6 / seconds)
            for source in sorted(cpu, key=lambda s: -cpu[s])
        ],
        style_layout_cpu=total(STYLE_LAYOUT),
        paint_cpu=total({"Paint"}),
        gpu_wait=total({"CommandBufferProxyImpl::WaitForGetOffset"}, "dur"),
        forced=len(forced) / seconds,
        layouts=sum(e["name"] == "Layout" for e in chosen) / seconds,
        paints=sum(e["name"] == "Paint" for e in chosen) / seconds,
        forced_cpu=sum(e.get("tdur", 0) for e in forced) / 1e6 / seconds,
    )
