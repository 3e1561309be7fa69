"""The types shared across the knowledge core (and by its clients through ``oro_server``).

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


class ChangeKind(enum.Enum):
    """What happened to a statement in a model's timeline."""

    ADDED = "added"
    REMOVED = "removed"


class Origin(enum.Enum):
    """Where a fact in a model comes from. Asserted and inferred facts are kept apart."""

    ASSERTED = "asserted"
    INFERRED = "inferred"


class Trigger(enum.Enum):
    """ORO's event triggers."""

    #: fire with the bindings that did not match before the change
    NEW_MATCHES = "new_matches"
    #: fire when the whole pattern set starts to hold
    BECOMES_TRUE = "becomes_true"
    #: fire when the whole pattern set stops holding
    BECOMES_FALSE = "becomes_false"


class Memory(enum.Enum):
    """ORO's memory profiles: how long a statement lives unless told otherwise."""

    LONGTERM = "longterm"
    EPISODIC = "episodic"
    SHORTTERM = "shortterm"


class LookupKind(enum.Enum):
    """What a looked-up id names."""

    INSTANCE = "instance"
    CLASS = "class"
    OBJECT_PROPERTY = "object_property"
    DATATYPE_PROPERTY = "datatype_property"
    PROPERTY = "property"
    LITERAL = "literal"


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
    "ChangeKind",
    "Delta",
    "Edit",
    "Inconsistency",
    "Literal",
    "LookupKind",
    "Memory",
    "ModelChange",
    "NamedNode",
    "Origin",
    "Pattern",
    "PatternTerm",
    "Resource",
    "Revision",
    "Term",
    "Trigger",
    "Triple",
    "Variable",
]
