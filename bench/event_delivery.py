"""What delivering a frame's events costs the event bus, and what its subscriptions hold.

Run ``python -m bench.event_delivery [--frames N] [--case NAME] [--depth N]`` (pinned:
``taskset -c 1 python -m bench.event_delivery``). It replays :mod:`bench.frame_write`'s pushes
(one of :mod:`bench.geometry`'s stories, computed first, not timed) into a fresh in-memory
knowledge base with a ``?s ?p ?o`` ``new_matches`` subscription on each model, as
:mod:`bench.pipeline` and :mod:`bench.frame_write` subscribe, and times
:meth:`~oro_server.events.EventBus.notify` alone, in the committing thread's CPU time, its
callbacks doing nothing but count (a transport's own cost, such as the websocket's JSON, is
not the bus's). It also weighs what the subscriptions take when made on the story's last state
(tracemalloc: the solutions a subscription keeps, if any).
The table: per frame the events and bindings delivered, notify's CPU p50 / p99 / mean, and the
subscriptions' memory. To measure another tree, run this file from it (see
:mod:`bench.frame_write`).
"""

from __future__ import annotations

import argparse
import gc
import sys
import time
import tracemalloc
from collections.abc import Callable, Sequence
from typing import Any, TextIO

from api.geometry_sink import KnowledgeBaseSink
from bench._table import Summary, Table, format_duration, machine_line, reference
from bench.frame_write import PATTERN, WARMUP, record_pushes
from bench.geometry import MAIN
from oro_server.events import Event, EventBus
from oro_server.kb import KnowledgeBase
from oro_server.settings import CoreSettings


class _Counter:
    """A callback that counts the events and bindings it gets."""

    def __init__(self) -> None:
        self.events = 0
        self.bindings = 0

    def __call__(self, event: Event) -> None:
        self.events += 1
        self.bindings += len(event.bindings)


def _timing(bus: EventBus, spent: list[float]) -> Callable[..., Any]:
    """``bus.notify``, adding the committing thread's CPU time of each call to ``spent``."""
    notify = bus.notify

    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.thread_time()
        try:
            return notify(*args, **kwargs)
        finally:
            spent.append(time.thread_time() - start)

    return timed


def run(args: argparse.Namespace, out: TextIO) -> int:
    pushes = record_pushes(args.case, WARMUP + args.frames, args.seed, args.depth)
    with KnowledgeBase(CoreSettings(belief_depth=args.depth)) as kb:
        sink = KnowledgeBaseSink(kb)
        sink.push(pushes[0])
        counter = _Counter()
        for model in kb.models():
            kb.subscribe([PATTERN], counter, models=model)
        bus = kb._bus  # the bench times the bus inside the knowledge base
        spent: list[float] = []
        bus.notify = _timing(bus, spent)  # type: ignore[method-assign]
        gc.collect()
        cpu: list[float] = []
        events: list[int] = []
        bindings: list[int] = []
        for i, push in enumerate(pushes[1:]):
            spent.clear()
            before = (counter.events, counter.bindings)
            sink.push(push)
            if i >= WARMUP:
                cpu.append(sum(spent))
                events.append(counter.events - before[0])
                bindings.append(counter.bindings - before[1])
        models = kb.models()
        gc.collect()
        tracemalloc.start()
        start = tracemalloc.get_traced_memory()[0]
        extra = [kb.subscribe([PATTERN], _Counter(), models=model) for model in models]
        gc.collect()
        held = tracemalloc.get_traced_memory()[0] - start
        tracemalloc.stop()
        for sub in extra:
            kb.unsubscribe(sub)
    render(args, len(models), cpu, events, bindings, held, out)
    return 0


def render(
    args: argparse.Namespace,
    models: int,
    cpu: Sequence[float],
    events: Sequence[int],
    bindings: Sequence[int],
    held: int,
    out: TextIO,
) -> None:
    summary = Summary.of(cpu)
    print(machine_line(["pyoxigraph"]), file=out)
    print(f"reference: {reference()}", file=out)
    columns = ["row", "frames", "events/frame", "bindings/frame", "notify CPU p50", "p99"]
    columns += ["mean", f"{models} subscriptions hold"]
    table = Table(columns, "lrrrrrrr")
    table.add_row(
        f"{args.case}, depth {args.depth}, {PATTERN}",
        str(len(cpu)),
        f"{sum(events) / len(events):.0f}",
        f"{sum(bindings) / len(bindings):.0f}",
        format_duration(summary.p50),
        format_duration(summary.p99),
        format_duration(summary.mean),
        f"{held / 1e6:.2f} MB",
    )
    print(table.render(), file=out)


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bench.event_delivery",
        description="The event bus's CPU per frame over a story's pushes, and its memory.",
    )
    parser.add_argument("--frames", type=int, default=40, help="timed frames (after a warm-up)")
    parser.add_argument("--case", default=MAIN.name, help="one of bench.geometry's stories")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--depth", type=int, default=1, help="how many agents deep the chains of beliefs go"
    )
    args = parser.parse_args(argv)
    return run(args, out or sys.stdout)


if __name__ == "__main__":
    sys.exit(main())
