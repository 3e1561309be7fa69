"""The stand-alone worker's fact sink: a knowledge server over HTTP, through :mod:`clients`.

:class:`ClientSink` is :class:`geometry.sinks.FactSink` over a
:class:`~clients.KnowledgeClient`: a push is one acknowledged revision over every model it
names (``revise_each``); a model the server does not have yet is created first (idempotent,
once per model and sink). Facts become text here, on the way out
(:func:`~contracts.facts.fact_text`), and the statements the server answers become facts here
(:func:`~contracts.facts.parse_fact`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

from clients import KnowledgeClient
from contracts.chains import creation_order
from contracts.facts import Fact, fact_text, parse_fact
from geometry.sinks import non_empty
from geometry.types import FactChanges


class ClientSink:
    def __init__(self, client: KnowledgeClient) -> None:
        self.client = client
        self._created: set[str] = set()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        edits = {
            model: {
                "add": sorted(map(fact_text, c.added)),
                "remove": sorted(map(fact_text, c.removed)),
            }
            for model, c in non_empty(changes).items()
        }
        if not edits:
            return
        for model in creation_order(edits.keys() - self._created):
            self.client.create_model(model)  # idempotent: False when it already exists
            self._created.add(model)
        self.client.revise_each(edits)

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        existing = set(self.client.models())
        held: dict[str, frozenset[Fact]] = {}
        for model in models:
            if model in existing:
                facts = map(parse_fact, self.client.model(model).facts(inferred=False))
                held[model] = frozenset(f for f in facts if f is not None)
        return held
