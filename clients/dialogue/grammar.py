"""The questions the dialogue understands: an utterance in, a typed question (or
:class:`NotUnderstood`) out. Pure: no knowledge base here.

The grammar is small and says so; anything outside it is not understood, never guessed::

    question  := "where is" reference
               | "what is" relation reference
               | "where does" NAME "think" (NAME "thinks")* reference "is"
               | "does" NAME ["think" (NAME "thinks")* NAME "knows"] "know"? "where" reference "is"
    relation  := "on" | "in" | "next to"
    reference := "the" [COLOR] NOUN+

Precisely, the last form is ``does NAME know where ... is`` or ``does NAME think NAME (thinks
NAME)* knows where ... is``; "think" and "thinks", "know" and "knows" are taken alike (``you``
is a NAME: "where does Patrick think you think ..."). ``NAME`` is one word, none of the
grammar's own ("the", "where", "is", "does", "think(s)", "know(s)"):
whom it names is for the dialogue to say, as for the noun. The names, in order, are the chain
of believers the question asks about (:mod:`contracts.chains`: ``PATRICK~BOB``).

Case does not matter, a final ``?`` is optional, extra whitespace is ignored. ``COLOR`` is one of
:data:`COLORS` (basic English colour words) and only counts as a colour when a noun follows it;
the noun is one or more plain words (``box``, ``movable object``): whether it names a class is
for the knowledge base to say (see :mod:`clients.dialogue.resolution`), so ``boxes`` parses here
and is refused there.
"""

from __future__ import annotations

import enum
import re
from dataclasses import dataclass
from typing import Final

__all__ = [
    "COLORS",
    "DoesKnow",
    "NotUnderstood",
    "Question",
    "Reference",
    "Relation",
    "WhatIs",
    "WhereIs",
    "WhereThinks",
    "parse",
]

#: The words read as a colour in front of a noun (compared with ``hasColor`` values).
COLORS: Final = frozenset(
    {
        "black",
        "blue",
        "brown",
        "gray",
        "green",
        "grey",
        "orange",
        "pink",
        "purple",
        "red",
        "white",
        "yellow",
    }
)

_WORD: Final = re.compile(r"[a-z]+(?:-[a-z]+)*")


class Relation(enum.StrEnum):
    """What a "what is ... the X?" question asks about: the predicate, in the robot's model."""

    ON = "isOn"
    IN = "isIn"
    NEXT_TO = "isNextTo"

    @property
    def words(self) -> str:
        """The relation in English: ``on``, ``in``, ``next to``."""
        return _RELATION_WORDS[self]


_RELATION_WORDS: Final = {Relation.ON: "on", Relation.IN: "in", Relation.NEXT_TO: "next to"}
_RELATIONS_BY_WORDS: Final = {tuple(words.split()): r for r, words in _RELATION_WORDS.items()}


@dataclass(frozen=True, slots=True)
class Reference:
    """A definite noun phrase the speaker uses: ``the [color] noun``."""

    #: the noun, lower case, words joined by one space (``box``, ``movable object``)
    noun: str
    #: the colour word, lower case, if one was given
    color: str | None = None

    @property
    def words(self) -> str:
        """The phrase without its article: ``white box``, ``box``."""
        return f"{self.color} {self.noun}" if self.color else self.noun


@dataclass(frozen=True, slots=True)
class WhereIs:
    """``where is the X?``"""

    reference: Reference


@dataclass(frozen=True, slots=True)
class WhatIs:
    """``what is on / in / next to the X?``"""

    relation: Relation
    reference: Reference


@dataclass(frozen=True, slots=True)
class NotUnderstood:
    """An utterance outside the grammar, with why."""

    utterance: str
    reason: str


@dataclass(frozen=True, slots=True)
class WhereThinks:
    """``where does Patrick think Bob thinks the X is?``: ``believers`` ``("patrick", "bob")``,
    the names as said (lower case)."""

    believers: tuple[str, ...]
    reference: Reference


@dataclass(frozen=True, slots=True)
class DoesKnow:
    """``does Patrick know where the X is?``, ``does Bob think Patrick knows where the X is?``:
    whether the last believer, as the others believe him, knows where it is (``believers``,
    the names as said, lower case)."""

    believers: tuple[str, ...]
    reference: Reference


Question = WhereIs | WhatIs | WhereThinks | DoesKnow

_THINK: Final = frozenset({"think", "thinks"})
_KNOW: Final = frozenset({"know", "knows"})
#: the words no NAME is
_NOT_NAMES: Final = _THINK | _KNOW | {"the", "where", "is", "does"}


def _words(utterance: str) -> list[str] | None:
    text = utterance.strip().lower()
    if text.endswith("?"):
        text = text[:-1]
    words = text.split()
    return words if all(_WORD.fullmatch(w) for w in words) else None


def _reference(words: list[str]) -> Reference | str:
    """The reference these words make, or why they make none."""
    if not words or words[0] != "the":
        return "a question names its object with 'the': 'the box'"
    rest = words[1:]
    if not rest:
        return "'the' without a noun"
    if len(rest) > 1 and rest[0] in COLORS:
        return Reference(noun=" ".join(rest[1:]), color=rest[0])
    return Reference(noun=" ".join(rest))


def _where_thinks(utterance: str, words: list[str]) -> Question | NotUnderstood:
    """``NAME think (NAME thinks)* the X is`` (after "where does")."""
    usage = "'where does' takes NAME think (NAME thinks)* the X is"
    if len(words) < 4 or words[-1] != "is" or words[1] not in _THINK or words[0] in _NOT_NAMES:
        return NotUnderstood(utterance, usage)
    believers = [words[0]]
    i = 2
    while i < len(words) - 1 and words[i] != "the":
        if i + 1 >= len(words) - 1 or words[i + 1] not in _THINK or words[i] in _NOT_NAMES:
            return NotUnderstood(utterance, usage)
        believers.append(words[i])
        i += 2
    reference = _reference(words[i:-1])
    if isinstance(reference, str):
        return NotUnderstood(utterance, reference)
    return WhereThinks(tuple(believers), reference)


def _does_know(utterance: str, words: list[str]) -> Question | NotUnderstood:
    """``NAME know where the X is``, ``NAME think NAME (thinks NAME)* knows where the X is``
    (after "does")."""
    usage = "'does' takes NAME know where the X is, or NAME think NAME knows where the X is"
    if len(words) < 4 or words[-1] != "is" or words[0] in _NOT_NAMES:
        return NotUnderstood(utterance, usage)
    believers = [words[0]]
    i = 1
    if words[i] in _THINK:
        i += 1
        while True:
            if i + 1 >= len(words) or words[i] in _NOT_NAMES:
                return NotUnderstood(utterance, usage)
            believers.append(words[i])
            if words[i + 1] in _KNOW:
                i += 1
                break
            if words[i + 1] not in _THINK:
                return NotUnderstood(utterance, usage)
            i += 2
    if words[i] not in _KNOW or i + 1 >= len(words) or words[i + 1] != "where":
        return NotUnderstood(utterance, usage)
    reference = _reference(words[i + 2 : -1])
    if isinstance(reference, str):
        return NotUnderstood(utterance, reference)
    return DoesKnow(tuple(believers), reference)


def parse(utterance: str) -> Question | NotUnderstood:
    """The question ``utterance`` asks, or :class:`NotUnderstood` (with the reason)."""
    words = _words(utterance)
    if words is None:
        return NotUnderstood(utterance, "only plain words and a final '?' are understood")
    match words:
        case ["where", "does", *rest]:
            return _where_thinks(utterance, rest)
        case ["does", *rest]:
            return _does_know(utterance, rest)
        case ["where", "is", *rest]:
            reference = _reference(rest)
            if isinstance(reference, str):
                return NotUnderstood(utterance, reference)
            return WhereIs(reference)
        case ["what", "is", *rest]:
            for relation_words, relation in _RELATIONS_BY_WORDS.items():
                if tuple(rest[: len(relation_words)]) == relation_words:
                    reference = _reference(rest[len(relation_words) :])
                    if isinstance(reference, str):
                        return NotUnderstood(utterance, reference)
                    return WhatIs(relation, reference)
            return NotUnderstood(utterance, "'what is' takes 'on', 'in' or 'next to' the X")
        case _:
            return NotUnderstood(
                utterance,
                "the questions understood: where is the X, what is on/in/next to the X, "
                "where does NAME think the X is, does NAME know where the X is",
            )
