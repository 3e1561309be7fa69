"""The embedded geometry worker's fact sink: an in-process knowledge base.

:class:`KnowledgeBaseSink` is :class:`geometry.sinks.FactSink` over the server's own
:class:`~oro_server.kb.KnowledgeBase` (``oro serve --scenario``, and tests): a push is one
atomic revision over every model it names; a model the knowledge base does not have yet is
created first (once per model and sink).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

from geometry.sinks import non_empty
from geometry.types import FactChanges, Statement
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.types import Edit


class KnowledgeBaseSink:
    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self._created: set[str] = set()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        edits = {
            model: Edit(add=sorted(c.added), remove=sorted(c.removed))
            for model, c in non_empty(changes).items()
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
