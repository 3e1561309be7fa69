"""The embedded geometry worker's fact sink: an in-process knowledge base.

:class:`KnowledgeBaseSink` is :class:`geometry.sinks.FactSink` over the server's own
:class:`~oro_server.kb.KnowledgeBase` (``oro serve --scenario``, and tests): a push is one
atomic revision over every model it names; a model the knowledge base does not have yet is
created first (once per model and sink). The facts go in as values
(:class:`~oro_server.triple_edits.TripleEdit`: no statement text is written and read again);
the scene's statements, text, are read by the grammar. :meth:`KnowledgeBaseSink.held` makes
facts of the store's terms.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

from contracts.chains import creation_order
from contracts.facts import Fact, ModelFact, Predicate, SceneStatement, is_fact
from geometry.sinks import non_empty
from geometry.types import FactChanges
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.triple_edits import TermTriple, TripleEdit
from oro_server.types import NamedNode, Triple

_PREDICATES: dict[str, Predicate] = {p.value: p for p in Predicate}
#: sets of facts met in one push, and their facts, sorted
_Written = dict[frozenset[ModelFact], list[TermTriple]]


def _edit(change: FactChanges, written: _Written) -> TripleEdit:
    """One model's change as an edit; ``written``: the facts of the sets of facts met so far in
    the push (most models of a frame are given the same ones), each sorted once."""
    return TripleEdit(
        add=_facts(change.added, written),
        remove=_facts(change.removed, written),
        add_statements=_statements(change.added),
        remove_statements=_statements(change.removed),
    )


def _facts(facts: frozenset[ModelFact], written: _Written) -> list[TermTriple]:
    found = written.get(facts)
    if found is None:
        found = written[facts] = sorted(f for f in facts if is_fact(f))
    return found


def _statements(facts: frozenset[ModelFact]) -> list[str]:
    return sorted(f.text for f in facts if isinstance(f, SceneStatement))


def _fact(triple: Triple) -> Fact | None:
    """The fact a stored triple is, if its predicate is a geometry predicate."""
    s, p, o = triple
    if not isinstance(p, NamedNode):
        return None
    predicate = _PREDICATES.get(short_name(p))
    if predicate is None:
        return None
    return (short_name(s), predicate, short_name(o))


class KnowledgeBaseSink:
    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self._created: set[str] = set()

    def push(self, changes: Mapping[str, FactChanges]) -> None:
        written: _Written = {}
        edits = {model: _edit(c, written) for model, c in non_empty(changes).items()}
        if not edits:
            return
        for model in creation_order(edits.keys() - self._created):
            if not self.kb.has_model(model):
                self.kb.create_model(model)
            self._created.add(model)
        self.kb.revise_each(edits)

    def held(self, models: Collection[str]) -> dict[str, frozenset[Fact]]:
        held: dict[str, frozenset[Fact]] = {}
        for model in models:
            if self.kb.has_model(model):
                facts = map(_fact, self.kb.facts(model=model, inferred=False))
                held[model] = frozenset(f for f in facts if f is not None)
        return held
