"""The fact sink seam: where the worker pushes each frame's fact changes.

- :class:`KnowledgeBaseSink`: an in-process :class:`~oro_server.kb.KnowledgeBase` (the embedded
  mode, and tests);
- :class:`ClientSink`: a knowledge server over HTTP, through :mod:`clients`;
- :class:`MemorySink`: keeps what it was given (the fake beside them).

A push is one atomic revision over every model it names; an empty push sends nothing. A model
the knowledge base does not have yet (an agent's, on the worker's first push) is created first
(``create_model``, idempotent; once per model and sink). :meth:`FactSink.held` tells what the
models hold now (their asserted statements), for a worker that takes over from an earlier one
(:meth:`~geometry.worker.Worker.take_over`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from clients import KnowledgeClient
from geometry.types import FactChanges, Statement
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.types import Edit


class FactSink(Protocol):
    def push(self, changes: Mapping[str, FactChanges]) -> None:
        """Apply each model's changes (model id -> changes) as one atomic revision."""
        ...

    def held(self, models: Collection[str]) -> dict[str, frozenset[Statement]]:
        """Each of ``models``' asserted statements now, as the worker writes them
        (``"W_BOX isOn TABLE"``); a model that does not exist holds none."""
        ...


def _non_empty(changes: Mapping[str, FactChanges]) -> dict[str, FactChanges]:
    return {model: change for model, change in changes.items() if change}


class KnowledgeBaseSink:
    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self._created: set[str] = set()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        edits = {
            model: Edit(add=sorted(c.added), remove=sorted(c.removed))
            for model, c in _non_empty(changes).items()
        }
        if not edits:
            return
        for model in sorted(edits.keys() - self._created):
            if not self.kb.has_model(model):
                self.kb.create_model(model)
            self._created.add(model)
        self.kb.revise_each(edits)

    def held(self, models: Collection[str]) -> dict[str, frozenset[Statement]]:
        return {
            model: frozenset(
                " ".join(short_name(term) for term in triple)
                for triple in self.kb.facts(model=model, inferred=False)
            )
            for model in models
            if self.kb.has_model(model)
        }


class ClientSink:
    def __init__(self, client: KnowledgeClient) -> None:
        self.client = client
        self._created: set[str] = set()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        edits = {
            model: {"add": sorted(c.added), "remove": sorted(c.removed)}
            for model, c in _non_empty(changes).items()
        }
        if not edits:
            return
        for model in sorted(edits.keys() - self._created):
            self.client.create_model(model)  # idempotent: False when it already exists
            self._created.add(model)
        self.client.revise_each(edits)

    def held(self, models: Collection[str]) -> dict[str, frozenset[Statement]]:
        existing = set(self.client.models())
        return {
            model: frozenset(self.client.model(model).facts(inferred=False))
            for model in models
            if model in existing
        }


@dataclass
class MemorySink:
    """Every push it was given, and the facts each model would hold."""

    pushes: list[dict[str, FactChanges]] = field(default_factory=list)
    models: dict[str, set[Statement]] = field(default_factory=dict)

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        kept = _non_empty(changes)
        if not kept:
            return
        self.pushes.append(kept)
        for model, change in kept.items():
            facts = self.models.setdefault(model, set())
            facts -= change.removed
            facts |= change.added

    def held(self, models: Collection[str]) -> dict[str, frozenset[Statement]]:
        return {model: frozenset(self.models[model]) for model in models if model in self.models}
