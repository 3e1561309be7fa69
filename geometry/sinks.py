"""The fact sink seam: where the worker pushes each frame's fact changes.

- :class:`FactSink`: the protocol the worker pushes through;
- :class:`MemorySink`: keeps what it was given (the fake beside the real sinks).

The real sinks live at the edges, beside what they need, so that the worker imports neither the
core nor the client: :class:`api.geometry_sink.KnowledgeBaseSink` (an in-process knowledge base:
the server's embedded worker) and :class:`worker.http_sink.ClientSink` (a knowledge server over
HTTP: ``oro worker``). One contract suite runs against all three (``tests/sinks``).

A push is one atomic revision over every model it names; an empty push sends nothing. A model
the knowledge base does not have yet (an agent's, on the worker's first push) is created first
(``create_model``, idempotent; once per model and sink). :meth:`FactSink.held` tells what the
models hold now of the facts the geometry computes (their asserted statements with a
:class:`~contracts.facts.Predicate`, as :data:`~contracts.facts.Fact` tuples), for a worker that
takes over from an earlier one (:meth:`~geometry.worker.Worker.take_over`). Facts are values up
to the sink; a sink that sends text makes it there (:func:`~contracts.facts.fact_text`) and reads
what it is answered back there (:func:`~contracts.facts.parse_fact`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from contracts.facts import Fact, ModelFact, is_fact
from geometry.types import FactChanges


class FactSink(Protocol):
    def push(self, changes: Mapping[str, FactChanges]) -> None:
        """Apply each model's changes (model id -> changes) as one atomic revision."""
        ...

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        """Each of ``models``' asserted facts now whose predicate is a
        :class:`~contracts.facts.Predicate` (its other statements are not the worker's); a
        model that does not exist is left out."""
        ...


def non_empty(changes: Mapping[str, FactChanges]) -> dict[str, FactChanges]:
    return {model: change for model, change in changes.items() if change}


@dataclass
class MemorySink:
    """Every push it was given, and the facts each model would hold."""

    pushes: list[dict[str, FactChanges]] = field(default_factory=list)
    models: dict[str, set[ModelFact]] = field(default_factory=dict)

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        kept = non_empty(changes)
        if not kept:
            return
        self.pushes.append(kept)
        for model, change in kept.items():
            facts = self.models.setdefault(model, set())
            facts -= change.removed
            facts |= change.added

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        return {
            model: frozenset(f for f in self.models[model] if is_fact(f))
            for model in models
            if model in self.models
        }
