"""Reading, from one model, what naming a thing needs: its label, its colour, its class's label.

The I/O side of :mod:`clients.dialogue.phrases`. A thing's class, for naming, is the most
specific of its direct classes (the one with the most superclasses: ``W_BOX`` is a ``Box`` and a
``MovableObject``, and ``Box ⊑ Container ⊑ PhysicalObject`` is the deeper, so "box"); ties go
to the first by name. A :class:`Describer` remembers the classes it has looked at (make one per
reply: the ontology may change between replies, not within one).
"""

from __future__ import annotations

from clients.dialogue.phrases import Description, noun_phrase
from clients.knowledge import KnowledgeClient

__all__ = ["Describer"]


class Describer:
    """Describes things as ``kb`` (one model's view) knows them."""

    def __init__(self, kb: KnowledgeClient) -> None:
        self._kb = kb
        self._classes: dict[str, tuple[int, str]] = {}  # class -> (its depth, its label)
        self._described: dict[str, Description] = {}

    def _class(self, cls: str) -> tuple[int, str]:
        known = self._classes.get(cls)
        if known is None:
            known = (len(self._kb.superclasses_of(cls)), self._kb.label(cls))
            self._classes[cls] = known
        return known

    def class_label(self, term: str) -> str | None:
        """The label of ``term``'s most specific class, if it has a class."""
        classes = sorted(self._kb.classes_of(term, direct=True))
        if not classes:
            return None
        best = max(classes, key=lambda c: self._class(c)[0])  # max keeps the first of a tie
        return self._class(best)[1]

    def describe(self, term: str) -> Description:
        """What names ``term``: its label, its colour, its class's label."""
        known = self._described.get(term)
        if known is not None:
            return known
        has_label = bool(self._kb.find([f"{term} rdfs:label ?label"]))
        colors = sorted(str(b["color"]) for b in self._kb.find([f"{term} hasColor ?color"]))
        description = Description(
            term=term,
            label=self._kb.label(term) if has_label else None,
            color=colors[0] if colors else None,
            class_label=self.class_label(term),
        )
        self._described[term] = description
        return description

    def name(self, term: str) -> str:
        """``term``'s noun phrase: ``the pink trashbin``."""
        return noun_phrase(self.describe(term))
