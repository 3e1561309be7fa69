"""The client's own types: what the server's answers are parsed into.

The client does not import the server package; the enums it shares with the server (``Trigger``,
``Memory``, ``ChangeKind``, ``LookupKind``) are :mod:`contracts.enums`'s, ``StrEnum``s of the
wire's strings (``Trigger.NEW_MATCHES == "new_matches"``; plain strings are accepted wherever an
enum is).

Terms in results are :data:`Value`s: short names for resources (``"W_BOX"``, ``"rdf:type"``,
``"<http://...>"``) and JSON values for literals (``True``, ``42``, ``1.5``, ``"white"``).
Statements in results are strings in ORO's short syntax (``"W_BOX isOn TABLE"``), sorted.

Every result record is a frozen dataclass; its collections are tuples and read-only mappings.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TypeAlias, Union

from contracts.enums import ChangeKind, LookupKind, Trigger

#: A term in a result: a resource's short name, or a literal's JSON value.
Value: TypeAlias = str | int | float | bool
#: One solution of a find: variable name (without ``?``) to value.
Binding: TypeAlias = dict[str, Value]
#: Any JSON document, as :func:`json.loads` returns it.
JSON: TypeAlias = Union[bool, int, float, str, list["JSON"], dict[str, "JSON"], None]  # noqa: UP007


@dataclass(frozen=True, slots=True)
class Change:
    """What one revision changed in one model: asserted and inferred statements apart."""

    model: str
    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()
    inferred_added: tuple[str, ...] = ()
    inferred_removed: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.added or self.removed or self.inferred_added or self.inferred_removed)


@dataclass(frozen=True, slots=True)
class Revision:
    """One atomic change of the knowledge base, over one or more models."""

    #: the revision number (the knowledge base's counter after this change)
    number: int
    #: model -> what changed in it
    changes: Mapping[str, Change] = field(default_factory=dict)
    #: the models this change created (agents that appeared in the robot's model)
    created_models: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class LookupResult:
    """One thing a :meth:`~clients.KnowledgeClient.lookup` found."""

    id: Value
    kind: LookupKind
    #: its label, when it has one
    label: str | None = None


@dataclass(frozen=True, slots=True)
class Similarity:
    """A ``(property, value)`` pair two resources share."""

    property: str
    value: Value


@dataclass(frozen=True, slots=True)
class Difference:
    """A property two resources both have, with different values: resource -> its values."""

    property: str
    values: Mapping[str, tuple[Value, ...]]


@dataclass(frozen=True, slots=True)
class Discrimination:
    """Which properties tell candidates apart.

    ``complete``: each alone names every candidate. ``partial``: splits them, not completely,
    best first. ``values``: property -> candidate -> its values.
    """

    complete: tuple[str, ...]
    partial: tuple[str, ...]
    values: Mapping[str, Mapping[str, tuple[Value, ...]]]


@dataclass(frozen=True, slots=True)
class Inconsistency:
    """One OWL RL inconsistency in a model, with the statements that cause it."""

    rule: str
    message: str
    statements: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Consistency:
    """A model's consistency report."""

    consistent: bool
    inconsistencies: tuple[Inconsistency, ...] = ()

    def __bool__(self) -> bool:
        return self.consistent


@dataclass(frozen=True, slots=True)
class HistoryEntry:
    """One asserted statement added to or removed from a model, at one revision."""

    revision: int
    #: when (epoch seconds)
    time: float
    change: ChangeKind
    statement: str
    #: when an added statement expires (epoch seconds); ``None`` for forever and for removals
    expires_at: float | None = None


@dataclass(frozen=True, slots=True)
class Health:
    """``GET /health``."""

    status: str
    models: int
    revision: int
    version: str


@dataclass(frozen=True, slots=True)
class Event:
    """One firing of a subscription, in one model, after one revision."""

    subscription: str
    model: str
    revision: int
    trigger: Trigger
    #: the new solutions (``NEW_MATCHES``), all of them (``BECOMES_TRUE``) or none
    #: (``BECOMES_FALSE``)
    bindings: tuple[Binding, ...] = ()


@dataclass(frozen=True, slots=True)
class Find:
    """One find of :meth:`~clients.KnowledgeClient.find_each`: its patterns (one string, or
    several), the variables to answer (``None``: every named one), SPARQL FILTER constraints,
    and the model it asks (``None``: the client view's own)."""

    patterns: str | Sequence[str]
    vars: Sequence[str] | None = None
    filters: str | Sequence[str] = ()
    model: str | None = None


@dataclass(frozen=True, slots=True)
class Found:
    """What :meth:`~clients.KnowledgeClient.find_each` answers: every find's solutions, in
    the order asked, all at one revision of the server (``POST /finds``)."""

    #: the revision every answer is at: the server's last when it answered
    revision: int
    #: each find's solutions, as :meth:`~clients.KnowledgeClient.find` gives them
    results: tuple[list[Binding], ...]


__all__ = [
    "JSON",
    "Binding",
    "Change",
    "Consistency",
    "Difference",
    "Discrimination",
    "Event",
    "Find",
    "Found",
    "Health",
    "HistoryEntry",
    "Inconsistency",
    "LookupResult",
    "Revision",
    "Similarity",
    "Value",
]
