"""The stand-alone worker's fact sink: a knowledge server over HTTP, through :mod:`clients`.

:class:`ClientSink` is :class:`geometry.sinks.FactSink` over a
:class:`~clients.KnowledgeClient`: a push is one acknowledged revision over every model it
names (``revise_each``); a model the server does not have yet is created first (idempotent,
once per model and sink).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

from clients import KnowledgeClient
from geometry.sinks import non_empty
from geometry.types import FactChanges, Statement


class ClientSink:
    def __init__(self, client: KnowledgeClient) -> None:
        self.client = client
        self._created: set[str] = set()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        edits = {
            model: {"add": sorted(c.added), "remove": sorted(c.removed)}
            for model, c in non_empty(changes).items()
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
