"""Statements that expire: ORO's memory profiles and explicit lifespans.

A statement added with a lifespan (``SHORTTERM``: 10 s, ``EPISODIC``: 300 s by default, or an
explicit number of seconds) is removed once its deadline passes. The :class:`ExpiryQueue` only
keeps the deadlines; the core asks it what is :meth:`~ExpiryQueue.due` and removes those
statements in a revision of its own. Times are epoch seconds, always passed in.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable

from contracts.enums import Memory
from oro_server.exceptions import InvalidArgument
from oro_server.settings import CoreSettings
from oro_server.types import Triple

#: Compact the heap once it holds this many more stale entries than live ones (and twice as many).
_COMPACT_SLACK = 64


class ExpiryQueue:
    """The deadlines of expiring statements, per model.

    A binary heap with lazy deletion: cancelling or re-scheduling a statement only updates the
    live-deadline map, and the stale heap entries are skipped when they come up (the heap is
    rebuilt when stale entries outnumber live ones). Scheduling is O(log n).
    """

    def __init__(self) -> None:
        # (deadline, sequence, model, triple); the sequence breaks ties (terms do not order) and
        # tells a live entry from a stale one.
        self._heap: list[tuple[float, int, str, Triple]] = []
        # model -> triple -> (deadline, sequence of its live heap entry)
        self._live: dict[str, dict[Triple, tuple[float, int]]] = {}
        self._count = 0
        self._sequence = 0

    def schedule(self, model: str, triples: Iterable[Triple], deadline: float) -> None:
        """Expire ``triples`` of ``model`` at ``deadline``; a triple already scheduled gets the
        new deadline (later or earlier)."""
        if not math.isfinite(deadline):
            raise InvalidArgument(
                f"deadline must be a finite time, not {deadline}", field="deadline"
            )
        live = self._live.setdefault(model, {})
        for triple in triples:
            self._sequence += 1
            if triple not in live:
                self._count += 1
            live[triple] = (deadline, self._sequence)
            heapq.heappush(self._heap, (deadline, self._sequence, model, triple))
        if not live:
            del self._live[model]
        self._maybe_compact()

    def cancel(self, model: str, triples: Iterable[Triple]) -> None:
        """Forget the deadlines of ``triples`` (removed explicitly, or re-added with no lifespan).
        Triples not scheduled are ignored."""
        live = self._live.get(model)
        if live is None:
            return
        for triple in triples:
            if live.pop(triple, None) is not None:
                self._count -= 1
        if not live:
            del self._live[model]
        self._maybe_compact()

    def drop_model(self, model: str) -> None:
        """Forget every deadline of ``model`` (the model was deleted)."""
        live = self._live.pop(model, None)
        if live is not None:
            self._count -= len(live)
            self._maybe_compact()

    def due(self, now: float) -> dict[str, set[Triple]]:
        """Pop every statement whose deadline is ``<= now``, grouped by model."""
        return {model: set(deadlines) for model, deadlines in self.pop_due(now).items()}

    def pop_due(self, now: float) -> dict[str, dict[Triple, float]]:
        """Like :meth:`due`, with each statement's deadline (to re-schedule it if the revision
        that retracts it fails)."""
        result: dict[str, dict[Triple, float]] = {}
        heap = self._heap
        while heap and heap[0][0] <= now:
            deadline, sequence, model, triple = heapq.heappop(heap)
            if self._is_live(sequence, model, triple):
                live = self._live[model]
                del live[triple]
                if not live:
                    del self._live[model]
                self._count -= 1
                result.setdefault(model, {})[triple] = deadline
        return result

    def next_deadline(self) -> float | None:
        """The earliest live deadline, or ``None`` if nothing is scheduled."""
        heap = self._heap
        while heap:
            deadline, sequence, model, triple = heap[0]
            if self._is_live(sequence, model, triple):
                return deadline
            heapq.heappop(heap)
        return None

    def deadline_of(self, model: str, triple: Triple) -> float | None:
        """When ``triple`` of ``model`` expires, or ``None`` if it is not scheduled."""
        entry = self._live.get(model, {}).get(triple)
        return None if entry is None else entry[0]

    def __len__(self) -> int:
        """How many statements are scheduled (over all models)."""
        return self._count

    def _is_live(self, sequence: int, model: str, triple: Triple) -> bool:
        entry = self._live.get(model, {}).get(triple)
        return entry is not None and entry[1] == sequence

    def _maybe_compact(self) -> None:
        if len(self._heap) > 2 * self._count + _COMPACT_SLACK:
            self._heap = [
                (deadline, sequence, model, triple)
                for model, live in self._live.items()
                for triple, (deadline, sequence) in live.items()
            ]
            heapq.heapify(self._heap)


def lifespan_for(
    memory: Memory | None, lifespan_s: float | None, settings: CoreSettings
) -> float | None:
    """How many seconds a statement lives, or ``None`` for forever.

    An explicit ``lifespan_s`` wins over the memory profile; it must be a finite number ``>= 0``
    (``InvalidArgument`` naming the field ``lifespan`` otherwise). A memory profile takes its
    lifespan from ``settings.memory_lifespans_s`` (a profile missing there lives forever); no
    profile and no lifespan is forever (``LONGTERM``).
    """
    if lifespan_s is not None:
        if isinstance(lifespan_s, bool) or not isinstance(lifespan_s, int | float):
            raise InvalidArgument(
                f"lifespan must be a number of seconds, not {lifespan_s!r}", field="lifespan"
            )
        if not math.isfinite(lifespan_s) or lifespan_s < 0:
            raise InvalidArgument(
                f"lifespan must be a finite number of seconds >= 0, not {lifespan_s!r}",
                field="lifespan",
            )
        return float(lifespan_s)
    if memory is None:
        return None
    return settings.memory_lifespans_s.get(memory)
