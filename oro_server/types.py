"""The types shared across the knowledge core (the enums it shares with the wire and the client
are :mod:`contracts.enums`'s).

A *term* is a pyoxigraph ``NamedNode``, ``BlankNode`` or ``Literal``; a *triple* is a plain tuple of
three terms (hashable and cheap, which the reasoner's indexes need). A *pattern* may hold
``Variable``s in any position.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from pyoxigraph import BlankNode, Literal, NamedNode, Variable

Resource = NamedNode | BlankNode
Term = NamedNode | BlankNode | Literal
Triple = tuple[Term, Term, Term]
PatternTerm = Term | Variable
Pattern = tuple[PatternTerm, PatternTerm, PatternTerm]
#: One solution of a find: variable name (without ``?``) to term.
Binding = Mapping[str, Term]


class Origin(enum.Enum):
    """Where a fact in a model comes from. Asserted and inferred facts are kept apart."""

    ASSERTED = "asserted"
    INFERRED = "inferred"


@dataclass(frozen=True, slots=True)
class Delta:
    """A set of triples added to and removed from one graph (asserted or inferred)."""

    added: frozenset[Triple] = frozenset()
    removed: frozenset[Triple] = frozenset()

    def __bool__(self) -> bool:
        return bool(self.added or self.removed)


@dataclass(frozen=True, slots=True)
class ModelChange:
    """What one revision changed in one model: asserted and inferred facts apart."""

    model: str
    asserted: Delta = field(default_factory=Delta)
    inferred: Delta = field(default_factory=Delta)

    def __bool__(self) -> bool:
        return bool(self.asserted or self.inferred)

    @property
    def visible_added(self) -> frozenset[Triple]:
        """Facts that now hold and did not before (asserted or inferred)."""
        return (self.asserted.added | self.inferred.added) - (
            self.asserted.removed | self.inferred.removed
        )

    @property
    def visible_removed(self) -> frozenset[Triple]:
        """Facts that no longer hold at all."""
        return (self.asserted.removed | self.inferred.removed) - (
            self.asserted.added | self.inferred.added
        )


@dataclass(frozen=True, slots=True)
class Revision:
    """One atomic change of the knowledge base, over one or more models."""

    number: int
    time: float
    changes: tuple[ModelChange, ...]
    created_models: tuple[str, ...] = ()

    def change_for(self, model: str) -> ModelChange | None:
        for change in self.changes:
            if change.model == model:
                return change
        return None


@dataclass(frozen=True, slots=True)
class Edit:
    """What to do to one model: statements to add, patterns to remove, statements to update."""

    add: Sequence[str] = ()
    remove: Sequence[str] = ()
    update: Sequence[str] = ()


@dataclass(frozen=True, slots=True)
class Inconsistency:
    """One OWL RL inconsistency found in a model, with the facts that cause it."""

    rule: str
    message: str
    triples: tuple[Triple, ...]


__all__ = [
    "Binding",
    "BlankNode",
    "Delta",
    "Edit",
    "Inconsistency",
    "Literal",
    "ModelChange",
    "NamedNode",
    "Origin",
    "Pattern",
    "PatternTerm",
    "Resource",
    "Revision",
    "Term",
    "Triple",
    "Variable",
]
