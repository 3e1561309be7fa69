"""Facts as values: what the geometry worker computes and every sink passes on.

- :class:`Predicate`: every predicate the geometry worker computes, declared once, its value
  the ontology's name (``oro:isOn`` is ``Predicate.IS_ON``, ``"isOn"``); a test checks each
  against ``ontologies/*.ttl``.
- :data:`Fact`: one computed fact, the tuple ``(subject, predicate, object)``. Subject and
  object are each one term of ORO's statement syntax: an id (``W_BOX``) or, for the predicates
  of :data:`LITERAL_PREDICATES`, a literal (``true``, ``false``).
- :class:`SceneStatement`: a statement the scene gives about its things (their classes, a
  colour, anything a scenario says), kept as written: its predicate may be any property, and
  the knowledge base's grammar reads it where it arrives.
- :data:`ModelFact`: what a model's facts are made of, either of the two.

Facts are plain tuples: the cheapest value to make, hash and compare (hysteresis and diffs put
thousands in sets every frame), typed by their three positions. Their text,
``"W_BOX isOn TABLE"``, is made where they leave the process (:func:`fact_text`) and read back
there (:func:`parse_fact`).
"""

from __future__ import annotations

import enum
from typing import NamedTuple, TypeGuard

__all__ = [
    "GEOMETRY_PREDICATES",
    "LITERAL_PREDICATES",
    "Fact",
    "ModelFact",
    "Predicate",
    "SceneStatement",
    "fact_text",
    "is_fact",
    "parse_fact",
]


class Predicate(enum.StrEnum):
    """The predicates of the facts the geometry worker computes (the ontology's names)."""

    IS_ON = "isOn"
    IS_IN = "isIn"
    IS_NEXT_TO = "isNextTo"
    IS_LEFT_OF = "isLeftOf"
    IS_RIGHT_OF = "isRightOf"
    IS_IN_FRONT_OF = "isInFrontOf"
    IS_BEHIND = "isBehind"
    IS_REACHABLE_BY = "isReachableBy"
    IS_MOVING = "isMoving"
    IS_VISIBLE_BY = "isVisibleBy"
    LOOKS_AT = "looksAt"
    HAS_KNOWN_LOCATION = "hasKnownLocation"


#: every geometry predicate: a model's facts with one of them, about a thing of the scene, are
#: the worker's to keep current
GEOMETRY_PREDICATES: frozenset[Predicate] = frozenset(Predicate)

#: the predicates whose object is a literal (a datatype property): ``X isMoving true``,
#: ``X hasKnownLocation false``; the others relate two things (an object property)
LITERAL_PREDICATES: frozenset[Predicate] = frozenset(
    {Predicate.IS_MOVING, Predicate.HAS_KNOWN_LOCATION}
)

_BY_NAME: dict[str, Predicate] = {p.value: p for p in Predicate}


#: ``(subject, predicate, object)``: one fact the geometry computes
Fact = tuple[str, Predicate, str]


class SceneStatement(NamedTuple):
    """A statement the scene gives, as written in ORO's syntax (``W_BOX hasColor "white"``,
    ``TABLE rdf:type Table``)."""

    text: str


#: what a model's facts are made of: the computed facts and the scene's statements
ModelFact = Fact | SceneStatement


def fact_text(fact: ModelFact) -> str:
    """The statement a fact is on the wire: ``"W_BOX isOn TABLE"``."""
    if isinstance(fact, SceneStatement):
        return fact.text
    return " ".join(fact)


def is_fact(fact: ModelFact) -> TypeGuard[Fact]:
    """Whether ``fact`` is a computed :data:`Fact` (not a scene's statement)."""
    return not isinstance(fact, SceneStatement)


def parse_fact(text: str) -> Fact | None:
    """The :data:`Fact` a statement written as :func:`fact_text` writes it is (three terms,
    one space apart, the middle one a :class:`Predicate`'s name); ``None`` for any other
    statement (it is not one the geometry computes)."""
    parts = text.split(" ")
    if len(parts) != 3:
        return None
    predicate = _BY_NAME.get(parts[1])
    if predicate is None or not parts[0] or not parts[2]:
        return None
    return (parts[0], predicate, parts[2])
